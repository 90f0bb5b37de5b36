"""Result objects round-trip exactly through dicts, JSON and NPZ; sweeps honour direction, callbacks, processes."""
import json

import numpy as np
import pytest

from solver.model import Model
from solver.options import SolverOptions
from solver.results import Response, SweepResult
from solver.simulate import simulate
from solver.cancel import Cancelled
from solver.sweep import sweep, sweep_many

MODEL = Model(damping_ratio=0.02, load=0.125, stiffness=((0.15, 0.0), (0.05, 0.5), (0.02, 1.0)),
              error=((0.0688, 0.935), (0.0187, 1.99)))


def _same(a, b):
    for name in a.__dataclass_fields__:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            assert x.shape == np.asarray(y).shape, name
            if x.dtype.kind in "fc":
                assert np.array_equal(x, y, equal_nan=True), name
            else:
                assert np.array_equal(x, y), name
        elif isinstance(x, float) and np.isnan(x):
            assert np.isnan(y), name
        else:
            assert x == y, name


def test_response_round_trip(tmp_path):
    res = simulate(MODEL, 1.2)
    _same(res, Response.from_dict(json.loads(json.dumps(res.to_dict()))))
    res.save_json(tmp_path / "r.json")
    _same(res, Response.load_json(tmp_path / "r.json"))
    res.save_npz(tmp_path / "r.npz")
    _same(res, Response.load_npz(tmp_path / "r.npz"))
    d = res.to_dict()
    for key in ("tau", "x", "dx", "poincare", "max", "min", "rms", "period"):
        assert key in d


def test_sweep_round_trip_with_nan_padding_and_null_periods(tmp_path):
    # max_period=1 makes the period-2 speeds "not periodic": rows of different lengths and null periods
    opts = SolverOptions(max_period=1, nonperiodic_samples=5, max_transient_periods=100)
    res = sweep(MODEL, [1.2, 1.9, 1.95], options=opts)
    assert (res.period == 0).any() and (res.period == 1).any()
    assert np.isnan(res.poincare).any()
    d = json.loads(json.dumps(res.to_dict()))
    assert None in d["period"] and 1 in d["period"]
    assert [len(r) for r in d["poincare"]] == [int(np.isfinite(r).sum()) for r in res.poincare]
    _same(res, SweepResult.from_dict(d))
    res.save_npz(tmp_path / "s.npz")
    _same(res, SweepResult.load_npz(tmp_path / "s.npz"))
    res.save_json(tmp_path / "s.json")
    _same(res, SweepResult.load_json(tmp_path / "s.json"))


def test_a_sweeps_dynamic_factor_round_trips_and_is_optional(tmp_path):
    """k_v (sweep's dynamic_factor) survives JSON and NPZ; a sweep without it, and a file written before the field
    existed, load with k_v None."""
    res = sweep(MODEL, [1.2, 1.9], dynamic_factor=True)
    assert res.k_v.shape == (2,) and np.all(res.k_v > 1.0)
    for name, data in (("with", res), ("without", sweep(MODEL, [1.2, 1.9]))):
        d = json.loads(json.dumps(data.to_dict()))
        _same(data, SweepResult.from_dict(d))
        data.save_npz(tmp_path / f"{name}.npz")
        _same(data, SweepResult.load_npz(tmp_path / f"{name}.npz"))
    d = res.to_dict()
    del d["k_v"]
    assert SweepResult.from_dict(d).k_v is None


def test_not_periodic_status_when_capped():
    res = simulate(MODEL, 1.9, options=SolverOptions(max_period=1, max_transient_periods=60))
    assert res.status == "not_periodic" and res.period is None
    assert res.transient_periods == 60
    assert "cap" in res.message


def test_sweep_direction_progress_and_cancel():
    speeds = np.linspace(0.8, 1.6, 9)
    fwd = sweep(MODEL, speeds[::-1], "forward")
    assert np.all(np.diff(fwd.speed) > 0)
    calls = []
    bwd = sweep(MODEL, speeds, "backward", progress=lambda d, t: calls.append((d, t)), chunk=2)
    assert np.all(np.diff(bwd.speed) < 0)
    assert calls[-1] == (9, 9) and len(calls) == 5
    # chunked and whole-loop runs give identical numbers
    again = sweep(MODEL, speeds, "backward")
    assert np.array_equal(again.max, bwd.max)
    with pytest.raises(Cancelled):
        sweep(MODEL, speeds, should_stop=lambda: len(calls) > 5, progress=lambda d, t: calls.append(d), chunk=1)
    # the first speed starts from the static equilibrium: same as simulate at that speed
    one = simulate(MODEL, speeds[0])
    assert fwd.max[0] == pytest.approx(one.max, rel=1e-9)


def test_sweep_many_matches_serial():
    speeds = np.linspace(0.9, 1.3, 5)
    jobs = [dict(model=MODEL, speeds=speeds, direction="forward"),
            dict(model=MODEL.without_errors(), speeds=speeds, direction="backward")]
    par = sweep_many(jobs, workers=2)
    for job, res in zip(jobs, par):
        ser = sweep(**job)
        assert np.array_equal(ser.max, res.max) and res.direction == job["direction"]


def test_chaotic_response_is_reported_not_periodic():
    """A light-load case with double-sided impacts that is chaotic at Ω = 1.5 (the analysis tests' LIGHT model):
    no period within the cap, the record's Poincaré samples do not repeat."""
    light = Model(damping_ratio=0.01, load=0.05, stiffness=((0.2, 0.0), (0.05, 0.5)),
                  error=((0.0673, 0.96), (0.0168, 2.01), (0.0168, 2.01), (0.0138, 2.97)), backside_phase=1.5942)
    res = simulate(light, 1.5)
    assert res.status == "not_periodic" and res.period is None
    from solver.options import SolverOptions as O, transient_cap
    assert res.transient_periods == transient_cap(light, 1.5, O())
    assert "cap" in res.message
    assert np.ptp(res.poincare_x) > 1e-2
    assert res.contact_fraction[1] > 0.0


def test_an_unbounded_response_is_a_diverged_result_not_an_error():
    """The same instability through simulate(): status "diverged" like the sweep's (it used to raise InputError),
    max/min/rms NaN (null in JSON), and the message names the speed and where |x̄| passed the bound."""
    import json
    import math

    from solver.model import Model
    from solver.runner import DIVERGENCE_BOUND
    from solver.simulate import simulate
    from solver.sweep import sweep

    m = Model(damping_ratio=0.005, load=0.05, stiffness=[[0.5, 0.0]])
    res = simulate(m, 1.8)
    assert res.status == "diverged" and res.period is None
    assert math.isnan(res.max) and math.isnan(res.min) and math.isnan(res.rms)
    assert "grows without bound at speed 1.8" in res.message and "mesh periods of the transient" in res.message
    assert "largest finite |x̄| sampled" in res.message
    assert not (abs(res.final_state) < DIVERGENCE_BOUND).all()
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert d["status"] == "diverged" and d["max"] is None
    assert sweep(m, [1.8]).status[0] == "diverged"  # one contract for the same event
    assert simulate(m, 2.2).status != "diverged"  # the last speeds of the sweep test below stay bounded


def test_an_unbounded_speed_is_marked_and_the_sweep_goes_on():
    """Principal parametric resonance (Ω ≈ 2) with κ_1 = 0.5 and ζ = 0.005 grows without bound through
    double-sided impacts; the sweep marks those speeds "diverged" (NaN amplitudes) and carries on from static
    equilibrium, instead of failing (or, before the fix, writing outside its tables)."""
    import numpy as np

    from solver.model import Model
    from solver.sweep import sweep

    m = Model(damping_ratio=0.005, load=0.05, stiffness=[[0.5, 0.0]])
    r = sweep(m, np.linspace(1.8, 2.2, 9), "forward")
    diverged = r.status == "diverged"
    assert diverged[:2].all() and not diverged[-4:].any()
    assert np.isnan(r.max[diverged]).all() and np.isfinite(r.max[~diverged]).all()
    assert r.to_dict()["max"][0] is None  # JSON-safe
