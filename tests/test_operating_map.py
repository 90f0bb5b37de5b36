"""Operating maps over torque × speed (solver/analysis/operating_map.py, `python -m solver map`)."""
import json

import numpy as np
import pytest

from solver.analysis.dynamic_factor import dynamic_factor
from solver.analysis.operating_map import REGIMES, operating_map, parse_range
from solver.case_io import load_case
from solver.simulate import simulate
from solver.sweep import sweep

CASE = load_case("cnh-28-43")
SPEEDS = np.linspace(0.55, 1.9, 10)


@pytest.fixture(scope="module")
def small_map():
    return operating_map(CASE, [300.0, 470.0], SPEEDS, workers=1)


def test_cells_are_the_sweeps_of_each_torque(small_map):
    m = small_map
    assert m.max_x.shape == m.k_v.shape == m.regime.shape == (2, 2, SPEEDS.size)
    model = CASE.replace(torque_Nm=470.0).to_model()
    bw = sweep(model, SPEEDS, "backward")
    order = np.argsort(bw.speed)
    assert np.array_equal(m.max_x[1, 1], bw.max[order]) and np.array_equal(m.period[1, 1], bw.period[order])
    assert np.allclose(m.dte_um[1, 1], bw.max[order] * model.scale.backlash_m * 1e6)
    assert set(np.unique(m.regime)) <= set(range(len(REGIMES)))


def test_dynamic_factor_is_that_of_the_steady_response(small_map):
    """K_v of a cell = dynamic_factor of simulate started on the cell's orbit (same force, same peak)."""
    model = CASE.replace(torque_Nm=300.0).to_model()
    fw = sweep(model, SPEEDS, "forward")
    for i in (2, 7):
        resp = simulate(model, float(fw.speed[i]), initial_state=fw.final_state[i])
        want = dynamic_factor(model, resp).k_v
        assert abs(small_map.k_v[0, 0, i] - want) < 1e-6 * want


def test_hysteresis_is_where_the_branches_differ(small_map):
    m = small_map
    f, b = m.max_x[:, 0], m.max_x[:, 1]
    assert np.array_equal(m.hysteresis, np.abs(f - b) > 0.02)
    d = m.to_dict()
    assert d["regimes"] == list(REGIMES) and len(d["forward"]["k_v"]) == 2 and len(d["backward"]["regime"][0]) == 10
    json.dumps(d, allow_nan=False)  # NaN never reaches the file: null


def test_pool_gives_the_same_map():
    one = operating_map(CASE, [250.0, 500.0], SPEEDS[:4], directions=("forward",), workers=1)
    two = operating_map(CASE, [250.0, 500.0], SPEEDS[:4], directions=("forward",), workers=2, pool_startup_s=0)
    assert np.array_equal(one.max_x, two.max_x, equal_nan=True) and np.array_equal(one.k_v, two.k_v, equal_nan=True)


def test_joined_directions_give_the_independent_map():
    """Whole spectrum: the backward sweeps joined to the forward ones (and K_v taken over where a backward speed
    ends in the forward final state) against every sweep on its own: the same statuses, max x̄ and K_v to 1e-9 at
    every cell periodic in both."""
    case = CASE.replace(error_source="generated", seed=0)
    speeds = np.linspace(0.8, 1.6, 12)
    joined = operating_map(case, [470.0], speeds, full_spectrum=True, workers=1)
    alone = operating_map(case, [470.0], speeds, full_spectrum=True, workers=1, join_directions=False)
    assert np.array_equal(joined.status, alone.status)
    periodic = alone.status == "periodic"
    assert periodic[:, 1].sum() >= 10
    for got, want in ((joined.max_x, alone.max_x), (joined.k_v, alone.k_v)):
        assert np.all(np.abs(got[periodic] - want[periodic]) <= 1e-9 * np.abs(want[periodic]))


def test_parse_range():
    assert np.allclose(parse_range("--torque", "50:600:40"), np.linspace(50, 600, 40))
    assert np.allclose(parse_range("--torque", "470"), [470.0])


@pytest.mark.parametrize("args, field", [
    (["--torque", "50:600"], "--torque"), (["--torque", "a:600:4"], "--torque"), (["--torque", "50:600:0"], "--torque"),
    (["--torque=-5:600:4"], "--torque"), (["--torque", "50:600:4", "--points", "0"], "--points"),
    (["--torque", "50:600:4", "--workers", "0"], "--workers")])
def test_cli_bad_arguments(capsys, args, field):
    from solver.cli import main

    assert main(["map", "cnh-28-43", "--from", "0.5", "--to", "2"] + args) == 2
    assert field in capsys.readouterr().err


def test_cli_writes_the_map(tmp_path):
    from solver.cli import main

    out = tmp_path / "map.json"
    assert main(["map", "cnh-28-43", "--torque", "300:470:2", "--from", "0.6", "--to", "1.8", "--points", "5",
                 "--workers", "1", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["torques_Nm"] == [300.0, 470.0] and len(d["speeds"]) == 5 and len(d["hysteresis"]) == 2
    assert set(d) >= {"forward", "backward", "pinion_rpm", "backlash_m", "elapsed_s"}
    assert not list(tmp_path.glob("*.tmp*"))


def test_a_period_that_grows_after_the_sweep_is_unbounded(monkeypatch):
    """K_v's period from a state that overflows gives no force (NaN, no overflow warning), and a not-periodic cell
    whose K_v period grows without bound is shown unbounded, its max x̄ not as data. A periodic cell takes its K_v
    from the sweep's record and integrates nothing more."""
    import warnings

    from solver.analysis import operating_map as om
    from solver.options import SolverOptions

    model = CASE.replace(torque_Nm=300.0).to_model()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(om._steady_force_peak(model, 1.0, (1e300, 1e300), 1, None))
    calls = []
    monkeypatch.setattr(om, "_steady_force_peak", lambda *a, **k: calls.append(a[1]) or float("nan"))
    periodic = operating_map(CASE, [300.0], SPEEDS[:3], directions=("forward",), workers=1)
    assert calls == [] and set(periodic.status.ravel()) == {"periodic"} and np.all(np.isfinite(periodic.k_v))
    capped = SolverOptions(max_transient_periods=1, newton=False)  # 3 mesh periods from rest: no period found
    m = operating_map(CASE, [300.0], SPEEDS[:3], directions=("forward",), workers=1, options=capped)
    assert len(calls) == 3
    assert set(m.status.ravel()) == {"unbounded"} and np.all(m.regime == REGIMES.index("unbounded"))
    assert np.all(np.isnan(m.max_x)) and np.all(np.isnan(m.k_v))


def test_a_periodic_cells_k_v_is_the_next_periods():
    """The sweep's record of a periodic orbit gives the K_v that one more period integrated from its final state
    gives (the map's K_v before it took the sweep's), to the closure tolerance; a not-periodic cell's is that
    next period's."""
    from solver.analysis import operating_map as om
    from solver.sweep import sweep

    model = CASE.replace(torque_Nm=300.0).to_model()
    res = sweep(model, SPEEDS, "forward", dynamic_factor=True)
    assert res.k_v is not None and np.all(res.period > 0)
    again = [om._steady_force_peak(model, float(s), res.final_state[i], int(res.period[i]), None)
             for i, s in enumerate(res.speed)]
    assert np.allclose(res.k_v, again, rtol=1e-8, atol=0.0) and np.all(res.k_v > 1.0)
    assert sweep(model, SPEEDS, "forward").k_v is None
