"""Each teaching preset's description holds: the regimes are measured by the solver (issue 12 item 7)."""
import numpy as np
import pytest

from solver.case_io import load_case
from solver.analysis.notable import hysteresis_jumps
from solver.analysis.regimes import classify_sweep
from solver.analysis.sweep_analysis import analyze_sweep
from solver.sweep import sweep

SPEEDS = np.linspace(0.5, 2.5, 200)  # the grid the presets were found on (presets/search_teaching.py)


def both(name):
    m = load_case(name).to_model()
    return m, sweep(m, SPEEDS, "forward"), sweep(m, SPEEDS, "backward")


def regimes(*sweeps):
    return set().union(*(classify_sweep(s.contact_fraction) for s in sweeps))


def test_linear_preset_never_loses_contact():
    _, f, b = both("kb-50-50-linear")
    assert regimes(f, b) == {"no_impact"}
    assert np.allclose(np.sort(f.max), np.sort(b.max), atol=1e-6)  # one branch: no hysteresis


def test_jump_preset_has_a_hysteresis_loop():
    _, f, b = both("kb-50-50-jump")
    jumps = hysteresis_jumps(f, b)
    assert {j.direction for j in jumps} == {"forward", "backward"}
    assert "single_sided_impact" in regimes(f, b)


def test_low_torque_preset_is_single_sided_and_not_chaotic():
    m, f, b = both("cnh-28-43-low-torque")
    assert regimes(f, b) == {"single_sided_impact"}
    assert "chaotic" not in load_case("cnh-28-43-low-torque").description.replace("not chaotic", "")
    assert not analyze_sweep(m, f, iterations=300).chaotic.any()


def test_double_sided_preset_has_backside_impacts():
    _, f, b = both("cnh-28-43-double-sided")
    assert "double_sided_impact" in regimes(f, b)
    assert np.all(np.isin(np.r_[f.status, b.status], ("periodic", "not_periodic")))


def test_chaos_preset_has_its_chaotic_band_where_named():
    m, f, b = both("cnh-28-43-chaos")
    assert "1.20-1.31" in load_case("cnh-28-43-chaos").description
    for s in (f, b):
        a = analyze_sweep(m, s, iterations=300)
        band = a.speed[a.chaotic & (a.speed > 1.0) & (a.speed < 1.5)]
        assert band.size >= 5 and band.min() < 1.23 and band.max() > 1.28
        assert np.all(a.zero_one[a.chaotic] > 0.9)


def test_unmodified_preset_is_parametrically_unstable_where_named():
    _, f, _ = both("cnh-28-43-unmodified")
    bad = f.speed[np.isin(f.status, ("unbounded", "diverged"))]
    assert bad.size and 0.89 <= bad.min() and bad.max() <= 1.09
    assert "parametric instability" in load_case("cnh-28-43-unmodified").description
