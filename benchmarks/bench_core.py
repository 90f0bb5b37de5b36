"""Benchmark of the solver core (issue 2): the 200-speed forward sweep against the paper's approach.

Case: the issue's dimensionless example (ζ = 0.02, F = 0.125, κ = (0.15, 0), (0.05, 0.5), (0.02, 1.0)) with the
four error harmonics of Table 3 (E = 0.0688, 0.0187, 0.0175, 0.0160; γ = 0.935, 1.99, 2.52, 2.88), forward sweep
of 200 speeds over 0.5 ≤ Ω ≤ 2.

Baseline (the paper's approach): scipy solve_ivp LSODA on the tanh-smoothed equation (Eq. 6, α·2b = 1e8 /m ×
0.312e-3 m), rtol 1e-6, atol 1e-9, integrated mesh period by mesh period with the same continuation (each speed
from the previous speed's final state, here the exact solver's, so both start alike) until its Poincaré section
repeats with some period p ≤ 8 to 1e-6 (relative; rtol 1e-6 allows no better) or the same cap as the solver, then
p recorded periods. Timed on every 10th speed and scaled by 10.

Also: the second start of a process (numba cache warm): wall time of `python -c` doing import + first sweep
result, measured on fresh subprocesses after one that warms the cache.

Run: .venv/bin/python benchmarks/bench_core.py  [--quick: 5 baseline speeds]
"""
from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))

from solver.model import Model  # noqa: E402
from solver.options import SolverOptions, transient_cap  # noqa: E402
from solver.sweep import sweep  # noqa: E402

TABLE3 = ((0.0688, 0.935), (0.0187, 1.99), (0.0175, 2.52), (0.0160, 2.88))
MODEL = Model(damping_ratio=0.02, load=0.125, stiffness=((0.15, 0.0), (0.05, 0.5), (0.02, 1.0)), error=TABLE3)
ALPHA_2B = 1e8 * 0.312e-3
SPEEDS = np.linspace(0.5, 2.0, 200)


def baseline_speed(model, speed, y0, cap, tol=1e-6, max_p=8, alpha_2b=ALPHA_2B, keep=None):
    """The paper's approach at one speed: (seconds, periods integrated, period found). Mesh-harmonic errors
    (N_e = 1); the coast flank's stiffness phase ψ as in the solver. keep: a list that receives the Poincaré
    samples (z, z') at the mesh periods."""
    from scipy.integrate import solve_ivp

    zeta2, F = 2 * model.damping_ratio, model.load
    K = [(i + 1, a, p) for i, (a, p) in enumerate(model.stiffness)]
    E = [((j + 1) * speed, a, g) for j, (a, g) in enumerate(model.error)]
    a2, psi = alpha_2b, model.backside_phase

    def rhs(t, y):
        z, v = y
        k, kb = 1.0, 1.0
        for i, a, p in K:
            k += a * math.cos(i * speed * t - p)
            kb += a * math.cos(i * speed * t - p - i * psi)
        e2 = 0.0
        for w, a, g in E:
            e2 -= a * w * w * math.cos(w * t - g)
        gd = 0.5 * (z - 0.5) * (1 + math.tanh(a2 * (z - 0.5)))
        gb = 0.5 * (z + 0.5) * (1 + math.tanh(-a2 * (z + 0.5)))
        return [v, F - e2 - zeta2 * v - k * gd - kb * gb]

    T = 2 * math.pi / speed
    t0 = time.perf_counter()
    y = np.array(y0, float)
    pts = [y]
    period = 0
    n = 0
    while n < cap:
        sol = solve_ivp(rhs, (n * T, (n + 1) * T), y, method="LSODA", rtol=1e-6, atol=1e-9)
        y = sol.y[:, -1]
        pts.append(y)
        if keep is not None:
            keep.append(y)
        n += 1
        arr = np.array(pts[-2 * max_p - 1:])
        scale = np.abs(arr).max(axis=0) + 1e-12
        found = [p for p in range(1, max_p + 1) if len(arr) > 2 * p
                 and np.max(np.abs(arr[-p:] - arr[-2 * p:-p]) / scale) < tol]
        if found:
            period = found[0]
            break
    for k in range(max(period, 1)):  # the steady record
        sol = solve_ivp(rhs, ((n + k) * T, (n + k + 1) * T), y, method="LSODA", rtol=1e-6, atol=1e-9)
        y = sol.y[:, -1]
        if keep is not None:
            keep.append(y)
    return time.perf_counter() - t0, n + max(period, 1), period


def second_start() -> tuple[float, float]:
    """(wall s of a whole `python -c` process to its first result, s from its first import to that result)."""
    code = ("import time; t0 = time.perf_counter(); import numpy as np; from solver.model import Model; "
            "from solver.sweep import sweep; "
            "m = Model(damping_ratio=0.02, load=0.125, stiffness=((0.15, 0.0),), error=((0.0688, 0.935),)); "
            "r = sweep(m, [1.0]); print(time.perf_counter() - t0)")
    env = dict(os.environ, NUMBA_CACHE_DIR=os.environ["NUMBA_CACHE_DIR"])
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True, capture_output=True)  # warm
    walls, inner = [], []
    for _ in range(3):
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True, capture_output=True,
                             text=True)
        walls.append(time.perf_counter() - t0)
        inner.append(float(out.stdout.strip().splitlines()[-1]))
    return float(np.median(walls)), float(np.median(inner))


def main(quick: bool = False) -> None:
    load = os.getloadavg()[0]
    print(f"machine: {os.cpu_count()} cores, load average {load:.2f} at start")
    t0 = time.perf_counter()
    sweep(MODEL, SPEEDS[:3])
    print(f"JIT warm-up (compile or load cache): {time.perf_counter() - t0:.2f} s")
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        res = sweep(MODEL, SPEEDS, "forward")
        times.append(time.perf_counter() - t0)
    ours = float(np.median(times))
    print(f"exact switching solver, 200-speed forward sweep: median {ours * 1e3:.1f} ms, best {min(times) * 1e3:.1f} ms"
          f" of 5 (periodic at {int((res.period > 0).sum())}/200 speeds, mean transient "
          f"{res.transient_periods.mean():.1f} mesh periods, steps/mesh period {int(res.steps_per_period.min())}-"
          f"{int(res.steps_per_period.max())})")
    t0 = time.perf_counter()
    plain = sweep(MODEL, SPEEDS, "forward", options=SolverOptions(newton=False))
    t_plain = time.perf_counter() - t0
    print(f"  same without Newton polishing (plain transient to tol 1e-9): {t_plain * 1e3:.1f} ms, median |Δmax| "
          f"vs Newton {np.median(np.abs(plain.max - res.max)):.1e}")

    idx = list(range(0, 200, 10))[: 5 if quick else 20]
    total, periods = 0.0, 0
    for i in idx:
        y0 = res.final_state[i - 1] if i > 0 else (MODEL.static_equilibrium(), 0.0)
        cap = transient_cap(MODEL, SPEEDS[i], SolverOptions())
        dt, n, p = baseline_speed(MODEL, SPEEDS[i], y0, cap)
        total += dt
        periods += n
    scaled = total * 200 / len(idx)
    print(f"baseline LSODA tanh (α·2b = {ALPHA_2B:g}, rtol 1e-6): {total:.2f} s on {len(idx)} speeds "
          f"({periods / len(idx):.0f} mesh periods a speed), scaled to 200 speeds: {scaled:.1f} s")
    print(f"ratio baseline / exact solver: {scaled / ours:.0f}x  (target >= 2500x; sweep target <= 0.1 s)")
    wall, inner = second_start()
    print(f"second process start (warm numba cache): {wall:.2f} s wall for `python -c` to its first result, "
          f"{inner:.2f} s of it from the first import (target <= 2 s)")
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
