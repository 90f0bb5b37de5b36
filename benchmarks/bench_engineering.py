"""Benchmark: the in-process Monte Carlo per speed (solver/analysis/mc_speed.py, what a dashboard solver lane runs)
and the dynamic-factor curve, on the Table 1 preset.

Monte Carlo: 100 realisations × a 200-speed sweep forward and backward, in one process with progress and
cancellation checks (chunk = 8 speeds). Baseline in the same run: one realisation (the same sweeps), so the ratio
says how the cost scales with N; the statistics are printed so a run can be compared with another.
K_v: dynamic_factor_curve over 50 speeds (one simulate per speed) and the ISO method-B curve beside it.

    .venv/bin/python benchmarks/bench_engineering.py [--realizations 100] [--points 200]
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(__file__).resolve().parents[1] / ".numba_cache"))

import numpy as np  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="cnh-28-43")
    ap.add_argument("--realizations", type=int, default=100)
    ap.add_argument("--points", type=int, default=200)
    args = ap.parse_args()

    from solver.analysis.dynamic_factor import dynamic_factor_curve, static_force_N
    from solver.analysis.iso6336_case import inputs_from_case, iso_kv_at_speed
    from solver.analysis.mc_speed import run, statistics
    from solver.case_io import load_case
    from solver.manufacturing.generate import generate_errors
    from solver.sweep import sweep

    case = load_case(args.preset)
    base = case.replace(errors_enabled=False).to_model()
    pair, tol = case.pair, case.tolerance
    speeds = np.linspace(0.5, 2.0, args.points)
    make = lambda s: generate_errors(pair, tol, s)  # noqa: E731
    sweep(base.replace(error=make(0).harmonics), speeds[:2])  # load the compiled kernels (numba cache)
    ticks = []

    t = time.perf_counter()
    run(base, make, realizations=1, speeds=speeds, should_stop=lambda: False)
    t_one = time.perf_counter() - t
    t = time.perf_counter()
    res = run(base, make, realizations=args.realizations, speeds=speeds, should_stop=lambda: False,
              progress=lambda d, n: ticks.append(time.perf_counter()))
    t_all = time.perf_counter() - t
    st = statistics(res)
    gaps = np.diff([t] + ticks)
    print(f"Monte Carlo in one process: {args.realizations} realisations x {args.points} speeds x 2 directions: "
          f"{t_all:.2f} s; one realisation {t_one:.3f} s; ratio {t_all / t_one:.1f} (N = {args.realizations}); "
          f"{len(ticks)} progress calls, longest gap {gaps.max() * 1e3:.0f} ms")
    print(f"  mean of maxima {res.mean_of_maxima:.4f}, max {res.max_of_maxima:.4f} (x2b); "
          f"P(contact loss) max over speed {st.p_contact_loss.max():.2f}, P(backside) max {st.p_backside_impact.max():.2f}")

    model = case.to_model()
    kv_speeds = np.linspace(0.5, 2.0, 50)
    t = time.perf_counter()
    curve = dynamic_factor_curve(model, kv_speeds, static_force_N=static_force_N(case))
    t_kv = time.perf_counter() - t
    inp = inputs_from_case(case, accuracy_grade=5)
    iso = [iso_kv_at_speed(inp, s, model.scale) for s in kv_speeds]
    i = int(np.nanargmax([c.k_v for c in curve]))
    print(f"K_v curve, 50 speeds: {t_kv:.2f} s; peak K_v {curve[i].k_v:.3f} at Omega {kv_speeds[i]:.3f} "
          f"(max force {curve[i].max_force_N:.0f} N); ISO method B there {iso[i].k_v:.3f} ({iso[i].range})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
