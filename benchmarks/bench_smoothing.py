"""Benchmark of the tanh smoothing (Eq. 6): the adaptive Dormand–Prince point solve against the paper's own method.

Cases: (a) bench_core's dimensionless example (ζ = 0.02, F = 0.125, three stiffness and the four Table 3 error
harmonics) with α·2b = 1e8 /m × 0.312e-3 m, at Ω = 1.0 and 1.5; (b) the cnh-28-43 preset (the paper's pair,
Table 1) with its own α·2b = 1e8 /m × 2b, at Ω = 1.25.

Baseline (the paper's method, measured in this run): bench_core.baseline_speed, scipy solve_ivp LSODA on the same
smoothed equation, rtol 1e-6, atol 1e-9, from the same start (static equilibrium) and cap, mesh period by mesh
period until its Poincaré section repeats to 1e-6, then the period recorded.

Accuracy: max x̄ and the periodic point (x̄, x̄' at τ = 2πk/Ω) of the smoothed solve against the exact dead zone
(the target: within 1e-3; tests/test_smoothing.py asserts it). Also printed: the rates the dashboard's job budget
uses (dashboard/job_budget.py), and the exact 200-speed sweep of bench_core (it must not regress).

One core: the process is pinned to CPU 0 (os.sched_setaffinity). Target: smoothed point solve ≤ 2 s.

Run: .venv/bin/python benchmarks/bench_smoothing.py
"""
from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))

from benchmarks.bench_core import ALPHA_2B, MODEL, SPEEDS, baseline_speed  # noqa: E402
from solver.model_source import load_model  # noqa: E402
from solver.options import DEFAULT_OPTIONS, steps_per_period, transient_cap  # noqa: E402
from solver.simulate import simulate  # noqa: E402
from solver.sweep import sweep  # noqa: E402


def _median_time(fn, k=3, clock=time.perf_counter):
    times, out = [], None
    for _ in range(k):
        t0 = clock()
        out = fn()
        times.append(clock() - t0)
    return float(np.median(times)), out


def _point_distance(model, speed, xs, dxs, ys) -> float:
    """Smallest max-norm distance between the periodic points (x̄, x̄') xs, dxs and baseline states (z, z') ys."""
    e0 = float(model.error_value(0.0, speed))
    e1 = float(model.error_value(0.0, speed, derivative=1))
    return min(max(abs(x - (z + e0)), abs(dx - (v + e1))) for x, dx in zip(xs, dxs) for z, v in ys)


def point_case(label, model, alpha_2b, speed) -> None:
    smooth = model.replace(smoothing=alpha_2b)
    exact = simulate(model, speed)
    t_ours, res = _median_time(lambda: simulate(smooth, speed))
    cpu_ours, _ = _median_time(lambda: simulate(smooth, speed), clock=time.process_time)
    p = res.period or 1
    d_max = abs(res.max - exact.max)
    d_pt = max(abs(res.poincare_x[:p] - exact.poincare_x[:p]).max(), abs(res.poincare_dx[:p] - exact.poincare_dx[:p]).max())
    n = int(steps_per_period(smooth, speed, DEFAULT_OPTIONS)[0])
    print(f"{label}, Ω = {speed}: smoothed point solve (α·2b = {alpha_2b:.4g}) median {t_ours:.3f} s wall, "
          f"{cpu_ours:.3f} s CPU of 3 "
          f"({res.transient_periods} + {res.record_periods} mesh periods, {n} coarse steps each, period {res.period}, "
          f"status {res.status}); |Δmax x̄| vs exact dead zone {d_max:.1e}, periodic point {d_pt:.1e} "
          f"(target <= 1e-3)")
    keep: list = []
    cap = transient_cap(smooth, speed, DEFAULT_OPTIONS)
    c0 = time.process_time()
    t_base, periods, p_base = baseline_speed(smooth, speed, (smooth.static_equilibrium(), 0.0), cap,
                                             alpha_2b=alpha_2b, keep=keep)
    cpu_base = time.process_time() - c0
    d_base = _point_distance(model, speed, exact.poincare_x[:p], exact.poincare_dx[:p], keep[-max(p_base, 1):])
    print(f"  baseline LSODA rtol 1e-6: {t_base:.2f} s wall, {cpu_base:.2f} s CPU ({periods} mesh periods, period "
          f"{p_base}; its periodic point {d_base:.1e} from the exact one); ratio baseline / ours {t_base / t_ours:.0f}x "
          f"wall, {cpu_base / cpu_ours:.0f}x CPU; target ours <= 2 s: {'met' if t_ours <= 2.0 else 'NOT met'}")


def rates() -> None:
    """Seconds a coarse step of the smoothed path and a RK4 sub-step of the exact path take in a dense section (the
    dashboard's job: one period_map call a mesh period), cnh-28-43 at Ω = 1.25 and 1.7."""
    from dashboard.chaos import SectionRequest, dense_section

    model = load_model("cnh-28-43")
    smooth = model.replace(smoothing=1e8 * model.scale.backlash_m)
    m = DEFAULT_OPTIONS.substeps
    for speed in (1.25, 1.7):
        n = int(steps_per_period(model, speed, DEFAULT_OPTIONS)[0])
        out = []
        for mod, pts in ((model, 2000), (smooth, 300)):
            state = tuple(simulate(mod, speed).final_state)
            dense_section(mod, SectionRequest(mod, speed, state, 5))  # tables cached
            t, _ = _median_time(lambda: dense_section(mod, SectionRequest(mod, speed, state, pts)), k=1)
            out.append(t / pts)
        print(f"dense section, cnh-28-43, Ω = {speed} (N = {n}): exact {out[0] * 1e3:.3f} ms a mesh period "
              f"({out[0] / (n * m) * 1e9:.0f} ns a RK4 sub-step, call included), smoothed {out[1] * 1e3:.2f} ms "
              f"({out[1] / n * 1e6:.2f} µs a coarse step), ratio {out[1] / out[0]:.0f}x")


def main() -> None:
    try:
        os.sched_setaffinity(0, {0})
        cores = "pinned to CPU 0"
    except (AttributeError, OSError):
        cores = "not pinned"
    print(f"machine: {os.cpu_count()} cores ({cores}), load average {os.getloadavg()[0]:.2f} at start")
    t0 = time.perf_counter()
    simulate(MODEL.replace(smoothing=50.0), 1.0)
    sweep(MODEL, SPEEDS[:3])
    print(f"JIT warm-up (compile or load cache): {time.perf_counter() - t0:.2f} s")

    a = np.linspace(-40.0, 40.0, 800001)
    th = np.tanh(a)
    gp = 0.5 * (1 + th) + 0.5 * a * (1 - th * th)
    kmax = 1.0 + sum(x for x, _ in MODEL.stiffness)
    print(f"stiffness check: g'(z) of Eq. 6 in [{gp.min():.3f}, {gp.max():.3f}] for any α; |λ| of the Jacobian "
          f"<= sqrt({gp.max():.2f}·{kmax:.2f}) = {math.sqrt(gp.max() * kmax):.2f}: not stiff")

    point_case("bench_core example", MODEL, ALPHA_2B, 1.0)
    point_case("bench_core example", MODEL, ALPHA_2B, 1.5)
    cnh = load_model("cnh-28-43")
    point_case("cnh-28-43 (Table 1 pair)", cnh, 1e8 * cnh.scale.backlash_m, 1.25)

    sub = SPEEDS[::4]
    t_s, res = _median_time(lambda: sweep(MODEL.replace(smoothing=ALPHA_2B), sub, progress=lambda d, t: None), k=1)
    ex = sweep(MODEL, sub)
    print(f"smoothed sweep, {sub.size} speeds 0.5-2 forward, with progress: {t_s:.2f} s; max |Δmax x̄| vs exact "
          f"{np.nanmax(np.abs(res.max - ex.max)):.1e}; periods equal at {int(np.sum(res.period == ex.period))}/{sub.size}")

    rates()

    wall, _ = _median_time(lambda: sweep(MODEL, SPEEDS, "forward"), k=15)
    cpu, _ = _median_time(lambda: sweep(MODEL, SPEEDS, "forward"), k=15, clock=time.process_time)
    print(f"exact switching solver, 200-speed forward sweep (bench_core's, must not regress): median of 15 "
          f"{wall * 1e3:.1f} ms wall, {cpu * 1e3:.1f} ms CPU")
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
