"""The tanh smoothing of Eq. (6) at the paper's α = 1e8 /m (solver/smooth.py, adaptive Dormand–Prince inside each
coarse step): as accurate as the exact dead zone to far better than 1e-3, on the exact path's grid, with a tangent
that is the derivative of the map it belongs to, and sweeps that report progress and can be cancelled. (Its
convergence to the dead zone as α grows: tests/test_core_exact.py; its cost: benchmarks/bench_smoothing.py.)"""
import numpy as np
import pytest

from solver.cancel import Cancelled
from solver.integrator import period_map
from solver.model import Model
from solver.simulate import simulate
from solver.sweep import sweep

TABLE3 = ((0.0688, 0.935), (0.0187, 1.99), (0.0175, 2.52), (0.0160, 2.88))
EXACT = Model(damping_ratio=0.02, load=0.125, stiffness=((0.15, 0.0), (0.05, 0.5), (0.02, 1.0)), error=TABLE3)
PAPER = EXACT.replace(smoothing=1e8 * 0.312e-3)  # α·2b of the paper's α on a 0.312 mm backlash


@pytest.mark.parametrize("speed", [1.0, 1.5])  # period 1 with free flight; period 2
def test_the_papers_smoothing_gives_the_exact_dead_zones_answer(speed):
    exact, smooth = simulate(EXACT, speed), simulate(PAPER, speed)
    assert exact.contact_fraction[1] > 0.05  # the kinks are crossed
    assert smooth.status == "periodic" and smooth.period == exact.period
    assert smooth.steps_per_period == exact.steps_per_period  # the record on the exact grid
    p = exact.period
    # the target is 1e-3; measured 4e-8 (max) and 2e-9 (periodic point): 1e-6 leaves room for rounding
    assert abs(smooth.max - exact.max) < 1e-6
    assert np.max(np.abs(smooth.poincare_x[:p] - exact.poincare_x[:p])) < 1e-6
    assert np.max(np.abs(smooth.poincare_dx[:p] - exact.poincare_dx[:p])) < 1e-6
    assert smooth.transient_periods <= exact.transient_periods + 5  # Newton converges as on the exact map


@pytest.mark.parametrize("speed, periods", [(1.0, 1), (1.5, 2)])
def test_the_tangent_is_the_derivative_of_the_smoothed_map(speed, periods):
    y0 = simulate(PAPER, speed).final_state
    s, jac = period_map(PAPER, speed, y0, periods)
    eps = 1e-4  # the map is smooth to ~1e-12 (the error control): a step far above that, far below the orbit's size
    fd = np.column_stack([(period_map(PAPER, speed, y0 + eps * e, periods, False)[0]
                           - period_map(PAPER, speed, y0 - eps * e, periods, False)[0]) / (2 * eps) for e in np.eye(2)])
    assert np.max(np.abs(jac - fd)) < 1e-3 * max(1.0, np.abs(fd).max())  # measured 1.3e-4 at |J| ≈ 4
    # each coarse step starts afresh (no step size carried over): the map depends on the state alone
    s1, _ = period_map(PAPER, speed, y0, 1)
    s2, _ = period_map(PAPER, speed, s1, periods - 1) if periods > 1 else (s1, None)
    assert np.array_equal(s2, s)


def test_a_huge_alpha_stays_finite_and_tends_to_the_dead_zone():
    y0 = simulate(EXACT, 1.0).final_state
    exact, _ = period_map(EXACT, 1.0, y0, 1)
    s, jac = period_map(EXACT.replace(smoothing=1.7e308), 1.0, y0, 1)  # α·(z + 1/2) overflows to −inf (z > 0.6)
    assert np.all(np.isfinite(jac))
    assert np.max(np.abs(s - exact)) < 1e-6


def test_a_smoothed_sweep_reports_progress_and_can_be_cancelled():
    speeds = np.linspace(0.8, 1.6, 12)
    calls = []
    res = sweep(PAPER, speeds, progress=lambda done, total: calls.append((done, total)), should_stop=lambda: False)
    assert calls == [(4, 12), (8, 12), (12, 12)]
    assert np.max(np.abs(res.max - sweep(EXACT, speeds).max)) < 1e-6
    asked = []

    def stop():
        asked.append(len(calls))
        return len(asked) > 1  # after the first chunk of 4 speeds

    calls.clear()
    with pytest.raises(Cancelled, match="after 4 of 12"):
        sweep(PAPER, speeds, progress=lambda done, total: calls.append((done, total)), should_stop=stop)
    assert calls == [(4, 12)]


def test_a_smoothed_point_over_the_hunting_cycle_takes_the_hunting_path():
    """The whole error spectrum of generated errors (N_e = 1204 mesh periods) with the paper's smoothing: the
    point solve closes its record over the hunting cycle after a lead-in (less than one forcing period before the
    record, instead of runner.transient's three), periodic as the exact dead zone is, and within 1e-6 of it."""
    from solver.case_io import load_case

    case = load_case("cnh-28-43").replace(error_source="generated", seed=0)
    exact_model = case.to_model(full_spectrum=True)
    ne = exact_model.error_period_mesh_cycles
    exact = simulate(exact_model, 1.5)
    smooth = simulate(case.replace(smoothing_alpha_per_m=1e8).to_model(full_spectrum=True), 1.5)
    assert exact.status == smooth.status == "periodic" and smooth.period == exact.period == ne
    assert smooth.transient_periods < ne
    assert abs(smooth.max - exact.max) < 1e-6 * abs(exact.max)
