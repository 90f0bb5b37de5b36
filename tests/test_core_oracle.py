"""The solver core against an independent oracle (tests/core_oracle.py: scipy DOP853, rtol 1e-10, terminal events at
z = ±1/2 switching the regime, Newton shooting with a finite-difference Jacobian).

The sweep case is the issue's dimensionless example (tests/data/core_case.toml: ζ = 0.02, F = 0.125,
κ = (0.15, 0), (0.05, 0.5), (0.02, 1.0), E = (0.0688, 0.935), (0.0187, 1.99)). Over 0.5 ≤ Ω ≤ 2 it has
- contact loss (free flight, z < 1/2, at 120/200 speeds forward),
- jumps: forward and backward sweeps follow different branches (max x̄ differs by > 0.1 at some speeds),
- a period-2 branch (9 speeds forward, 120 backward, of 200),
all asserted below so that the test keeps meaning what it says.
"""
import numpy as np
import pytest

from core_oracle import Oracle, oracle_sweep, steady
from solver.model_source import load_model
from solver.model import Model
from solver.simulate import simulate
from solver.sweep import sweep

from pathlib import Path

CASE = Path(__file__).parent / "data" / "core_case.toml"


def _compare(n_speeds, direction):
    model = load_model(str(CASE))
    speeds = np.linspace(0.5, 2.0, n_speeds)
    res = sweep(model, speeds, direction)
    sp, mx, mn, p = oracle_sweep(model, speeds, direction)
    assert np.allclose(res.speed, sp)
    both = (res.period > 0) & (p > 0)
    rel = np.abs(res.max - mx) / np.abs(mx)
    print(f"{direction} {n_speeds}: median rel diff of max {np.median(rel[both]):.2e}, "
          f"worst periodic {rel[both].max():.2e}, periods agree at {np.mean(res.period == p):.3f}")
    assert both.mean() >= 0.95
    assert np.mean(res.period == p) >= 0.95
    assert np.median(rel[both]) <= 1e-6
    assert rel[both].max() <= 1e-3
    rel_min = np.abs(res.min - mn) / np.abs(mn)
    assert np.median(rel_min[both]) <= 1e-6
    return res


def _features(fwd, bwd):
    assert (fwd.contact_fraction[:, 1] > 0).any()  # contact loss
    assert ((fwd.period == 2).any() or (bwd.period == 2).any())  # a period-2 branch
    back = bwd.max[::-1]
    assert np.max(np.abs(fwd.max - back)) > 0.1  # jumps: the two directions follow different branches


def test_sweep_vs_oracle_fast():
    fwd = _compare(20, "forward")
    bwd = _compare(20, "backward")
    _features(fwd, bwd)


@pytest.mark.slow
def test_sweep_vs_oracle_200_speeds():
    fwd = _compare(200, "forward")
    bwd = _compare(200, "backward")
    _features(fwd, bwd)


@pytest.mark.parametrize("speed", [0.6, 1.85])
def test_double_sided_impacts_vs_oracle(speed):
    """Light load, large error: backside contact (z < −1/2) and a backside stiffness phase ψ ≠ 0."""
    model = Model(damping_ratio=0.08, load=0.05, stiffness=((0.2, 0.0), (0.05, 0.5)),
                  error=((0.3, 0.935), (0.09, 1.99)), backside_phase=1.5942)
    res = simulate(model, speed)
    assert res.contact_fraction[2] > 0.0, "the case must reach the backside"
    assert res.period is not None
    mx, mn, p, _ = steady(model, speed, res.final_state)
    assert p == res.period
    assert abs(res.max - mx) / abs(mx) < 1e-6
    assert abs(res.min - mn) / abs(mn) < 1e-6


def test_error_period_of_several_mesh_cycles_vs_oracle():
    """N_e = 3: the forcing period is 3 mesh periods; the period is found in mesh periods (a multiple of 3)."""
    model = Model(damping_ratio=0.03, load=0.1, stiffness=((0.15, 0.0),),
                  error=((0.01, 0.3), (0.02, 1.0), (0.06, 0.935)), error_period_mesh_cycles=3)
    res = simulate(model, 1.1)
    assert res.period is not None and res.period % 3 == 0
    assert res.record_periods % 3 == 0
    mx, mn, p, y = steady(model, 1.1, res.final_state, max_p=12)
    assert p == res.period
    assert abs(res.max - mx) / abs(mx) < 1e-6


def test_period_map_vs_oracle_flow():
    """The stroboscopic map through crossings against the event-switching DOP853 flow."""
    from solver.integrator import period_map

    model = load_model(str(CASE))
    o = Oracle(model, 1.3)
    y0 = np.array([0.9, -0.4])
    ref = o.flow(y0, 0.0, 3 * o.T)
    got, jac = period_map(model, 1.3, y0, 3)
    assert np.max(np.abs(got - ref)) < 1e-8
