"""Unbounded growth and beyond-validity responses are detected, flagged and never plotted as data (issue 12 item 1)."""
import json
import math

import numpy as np
import pytest

from solver.case_io import load_case
from solver.analysis.validity import UNBOUNDED, large_amplitude_growth, sweep_spans
from solver.model import Model
from solver.simulate import simulate
from solver.sweep import sweep


@pytest.fixture(scope="module")
def unmodified():
    m = load_case("cnh-28-43-unmodified").to_model()
    sp = np.linspace(0.5, 2.5, 120)  # the dashboard's default grid
    return m, sweep(m, sp, "forward"), sweep(m, sp, "backward")


def test_growth_rate_without_stiffness_variation_is_the_damped_decay():
    # no parametric excitation: a large response decays exactly as the damped free oscillator, e^{-2πζ/Ω} a period
    m = Model(damping_ratio=0.02, load=0.1, stiffness=(), error=())
    for speed in (0.7, 1.3):
        assert large_amplitude_growth(m, speed) == pytest.approx(-2 * math.pi * 0.02 / speed, rel=1e-3)


def test_unmodified_pair_is_parametrically_unstable_near_omega_one(unmodified):
    m, _, _ = unmodified
    assert large_amplitude_growth(m, 1.0) > 0.1  # the mesh stiffness pumps energy: growth per mesh period
    assert large_amplitude_growth(m, 1.6) < 0


def test_forward_sweep_flags_the_unbounded_speeds_and_keeps_them_out_of_the_data(unmodified):
    _, fw, bw = unmodified
    bad = np.isin(fw.status, ("unbounded", "diverged"))
    assert bad.any() and np.all((fw.speed[bad] > 0.88) & (fw.speed[bad] < 1.1))
    assert np.all(np.isnan(fw.max[fw.status == "unbounded"]))
    spans = sweep_spans(fw)
    assert any(s.kind == UNBOUNDED and "grows without bound" in s.text() for s in spans)
    # every speed that is data is bounded by the validity bound
    data = np.isin(fw.status, ("periodic", "not_periodic"))
    assert np.nanmax(np.abs(np.r_[fw.max[data], fw.min[data]])) <= 2.5
    assert not np.isin(bw.status, ("unbounded", "diverged")).any()  # the backward branch stays small


def test_simulate_reports_unbounded_growth():
    m = load_case("cnh-28-43-unmodified").to_model()
    fw = sweep(m, np.linspace(0.5, 0.8995, 80), "forward")
    r = simulate(m, 0.8995, initial_state=fw.final_state[-2])
    assert r.status == "unbounded" and "grows without bound" in r.message


def test_figures_keep_a_physical_range_and_name_the_unstable_range(unmodified):
    import dashboard.figures as F

    _, fw, bw = unmodified
    runs = [("forward", fw, False), ("backward", bw, False)]
    for fig in (F.amplitude_frequency(runs), F.bifurcation(runs)):
        d = json.loads(fig.to_json())  # also: no float32 overflow
        lo, hi = d["layout"]["yaxis"]["range"]
        assert -3.0 < lo and hi < 3.0
        texts = " ".join(a["text"].replace("<br>", " ") for a in d["layout"]["annotations"])  # wrapped lines
        assert "grows without bound (parametric instability of the mesh stiffness)" in texts
        assert any("grows without bound" in t.get("name", "") for t in d["data"])


def test_cli_sweep_json_has_the_flags_and_ranges(tmp_path):
    from solver.cli import main

    out = tmp_path / "s.json"
    assert main(["sweep", "cnh-28-43-unmodified", "--from", "0.5", "--to", "2.5", "--points", "120",
                 "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert "unbounded" in d["status"] or "diverged" in d["status"]
    assert any(r["kind"] == "unbounded" and 0.88 < r["from"] < 1.1 for r in d["invalid_ranges"])
