"""Engineering figures (dashboard/figures_engineering.py) and contact zones (solver/gears/zones.py)."""
import math

import numpy as np
import pytest

from dashboard import figures_engineering as fe
from solver.case_io import load_case
from solver.gears.zones import (contact_zones, loaded_pairs, pairs_in_contact, relief_marks, roll_angle_deg,
                                zone_fraction)
from solver.manufacturing.generate import generate_errors


def _arr(v):
    return np.asarray(v, dtype=float)


@pytest.mark.parametrize("preset", ["cnh-28-43", "kahraman-blankenship-50-50"])
def test_single_contact_share_is_two_minus_epsilon(preset):
    pair = load_case(preset).pair
    eps = pair.contact_ratio
    assert 1.0 < eps < 2.0
    assert zone_fraction(pair, 1) == pytest.approx(2.0 - eps, abs=1e-12)
    assert zone_fraction(pair, 2) == pytest.approx(eps - 1.0, abs=1e-12)
    zones = contact_zones(pair)
    assert zones[0][0] == 0.0 and zones[-1][1] == 1.0
    assert all(a[1] == b[0] for a, b in zip(zones[:-1], zones[1:]))


def test_zone_count_agrees_with_the_ltca_pair_positions():
    # independent of the floor/ceil formula: count the LTCA's own pair positions that lie on the path A..E
    case = load_case("cnh-28-43")
    pair, st = case.pair, case.stiffness()
    s = st.pair_position_m
    on_path = ((s >= pair.path_start_m) & (s <= pair.path_end_m)).sum(axis=1)
    assert np.array_equal(pairs_in_contact(pair, st.mesh_position), on_path)
    # under load the corner contact can only add pairs
    assert np.all(loaded_pairs(st.load_share) >= on_path)


def test_stiffness_figure_plots_the_solver_arrays_and_shades_the_zones():
    case = load_case("cnh-28-43")
    pair, st = case.pair, case.stiffness()
    fig = fe.stiffness_ste(pair, st)
    k = next(t for t in fig.data if t.get("name") == "k")
    ste = next(t for t in fig.data if t.get("name") == "STE")
    assert np.allclose(_arr(k["y"]), st.k * 1e-6, rtol=1e-6)
    assert np.allclose(_arr(ste["y"]), st.ste * 1e6, rtol=1e-6)
    cycle_deg = 360.0 / pair.pinion.teeth
    assert np.allclose(_arr(k["x"]), st.mesh_position * cycle_deg, rtol=1e-6)
    rects = [s for s in fig.layout["shapes"] if s["type"] == "rect"]
    single = sum(r["x1"] - r["x0"] for r in rects if r["name"] == "1 pair(s)")
    double = sum(r["x1"] - r["x0"] for r in rects if r["name"] == "2 pair(s)")
    assert single / cycle_deg == pytest.approx(2.0 - pair.contact_ratio, abs=1e-9)
    assert (single + double) == pytest.approx(cycle_deg)
    fig.to_json()  # serialisable for the wire


def test_relief_marks_sit_at_the_relief_start_roll_angles():
    case = load_case("cnh-28-43")
    pair = case.pair
    marks = relief_marks(pair)
    labels = [m[1] for m in marks]
    assert labels == ["pinion tip relief start", "pinion root relief start", "gear tip relief start",
                      "gear root relief start"]
    pb = pair.base_pitch_m
    # a mark at u: some pair s = (u + j) p_b has the named roll angle (GearPair.roll_deg, the forward map)
    for (u, label), which, start in ((marks[0], 0, pair.pinion.relief.tip_start_roll_deg),
                                     (marks[2], 1, pair.gear.relief.tip_start_roll_deg)):
        s = (u + np.arange(-3, 6)) * pb
        assert np.min(np.abs(pair.roll_deg(s, which) - start)) < 1e-9
    fig = fe.stiffness_ste(pair, case.stiffness())
    lines = [s for s in fig.layout["shapes"] if s["type"] == "line"]
    assert sorted(s["x0"] for s in lines) == pytest.approx(sorted(float(roll_angle_deg(pair, u)) for u, _ in marks))
    unmodified = load_case("cnh-28-43-unmodified").pair
    assert relief_marks(unmodified) == []


def test_load_sharing_figure_equals_the_ltca_shares():
    case = load_case("cnh-28-43")
    st = case.stiffness()
    fig = fe.load_sharing(case.pair, st)
    traces = [t for t in fig.data if str(t.get("name", "")).startswith("pair ")]
    loaded_cols = [j for j in range(st.load_share.shape[1]) if np.any(st.load_share[:, j] > 0)]
    assert len(traces) == len(loaded_cols)
    for t, j in zip(traces, loaded_cols):
        assert np.allclose(_arr(t["y"]), st.load_share[:, j], atol=1e-7)
    total = sum(_arr(t["y"]) for t in traces)
    assert np.allclose(total, 1.0, atol=1e-6)


def test_kchart_figure_draws_the_band_and_the_profiles():
    case = load_case("cnh-28-43")
    es = generate_errors(case.pair, case.tolerance, 3)
    fig = fe.kchart(es, 1, teeth_shown=2, points=120)
    byname = {t["name"]: t for t in fig.data}
    c = es.profiles[1].chart.curves(120)
    assert np.allclose(_arr(byname["lower allowance"]["y"]), c["lower_m"] * 1e6, rtol=1e-6, atol=1e-6)
    assert np.allclose(_arr(byname["upper allowance"]["y"]), c["upper_m"] * 1e6, rtol=1e-6, atol=1e-6)
    assert np.allclose(_arr(byname["tooth 1 points"]["y"]), es.profiles[1].deviation_m[1] * 1e6, rtol=1e-6)
    # the measured points lie inside the band the figure shades
    prof = es.profiles[1]
    lo, hi = prof.chart.lower_m(prof.roll_deg), prof.chart.upper_m(prof.roll_deg)
    assert np.all(prof.deviation_m[1] >= lo - 1e-15) and np.all(prof.deviation_m[1] <= hi + 1e-15)
    fig.to_json()


def test_speed_figures_plot_their_inputs():
    from solver.analysis.mc_speed import run, statistics
    from test_errors_montecarlo import BASE, make_errors

    speeds = np.linspace(0.8, 1.2, 4)
    st = statistics(run(BASE, make_errors, realizations=3, speeds=speeds, directions=("forward",)), "forward")
    fig = fe.monte_carlo_bands(st, speeds * 1000.0, axis_title="pinion speed (rpm)")
    byname = {t["name"]: t for t in fig.data}
    for name, values in (("median", st.median), ("5 %", st.p5), ("5–95 %", st.p95),
                         ("P(contact loss)", st.p_contact_loss), ("P(backside impact)", st.p_backside_impact)):
        assert np.allclose(_arr(byname[name]["y"]), values, rtol=1e-6), name
        assert np.allclose(_arr(byname[name]["x"]), speeds * 1000.0)
    # the probability axis has its own ticks from 0 to 1, and the band one legend entry
    y2 = fig.to_dict()["layout"]["yaxis2"]
    assert y2["tickvals"][0] == 0.0 and y2["tickvals"][-1] == 1.0 and y2["range"][0] <= 0.0 <= 1.0 <= y2["range"][1]
    assert [t.get("showlegend", True) for t in fig.data if t["name"] == "5 %"] == [False]
    kv = fe.dynamic_factor_speed([1000.0, 2000.0], [1.2, 1.5], [1.1, 1.3], resonance_rpm=1500.0)
    assert np.allclose(_arr(kv.data[0]["y"]), [1.2, 1.5]) and np.allclose(_arr(kv.data[1]["y"]), [1.1, 1.3])
    kv.to_json()
    fig.to_json()


def test_stiffness_cli_writes_the_zones(tmp_path):
    import json

    from solver.cli import main

    out = tmp_path / "k.json"
    assert main(["stiffness", "cnh-28-43", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    single = sum(u1 - u0 for u0, u1, n in data["contact_zones"] if n == 1)
    assert single == pytest.approx(2.0 - data["contact_ratio"], abs=1e-12)
    assert len(data["loaded_pairs"]) == len(data["k"]) and max(data["loaded_pairs"]) >= 2
    assert [m[1] for m in data["relief_marks"]][0] == "pinion tip relief start"
