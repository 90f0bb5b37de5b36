"""Benchmark: a 100-realisation Monte Carlo of 200-speed sweeps (forward and backward) on the Table 1 preset.

The sweeps are excited by each realisation's whole hunting-cycle spectrum (the Monte Carlo's default; target
<= 60 s on this machine's 2 cores) or, with --mesh-harmonics-only, by its mesh harmonics (the paper's reduction;
target <= 10 s). Baseline, measured in the same run: the same Monte Carlo in one process, serially, on a subset of
realisations, scaled to 100. Prints the times and their ratio, the error-generation cost, and the statistics (which
must not depend on the worker count: checked on the subset).

    .venv/bin/python benchmarks/bench_errors.py [--realizations 100] [--subset 10] [--workers N]
        [--mesh-harmonics-only]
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
    ap.add_argument("--subset", type=int, default=10, help="realisations of the serial baseline")
    ap.add_argument("--workers", type=int, default=None, help="default: all cores")
    ap.add_argument("--mesh-harmonics-only", action="store_true", help="the paper's reduction (N_e = 1)")
    args = ap.parse_args()
    full_spectrum = not args.mesh_harmonics_only
    target_s = 60.0 if full_spectrum else 10.0

    from solver.case_io import load_case
    from solver.manufacturing.generate import generate_errors
    from solver.manufacturing.montecarlo import monte_carlo
    from solver.sweep import sweep

    case = load_case(args.preset)
    base = case.replace(errors_enabled=False).to_model()
    pair, tol = case.pair, case.tolerance
    speeds = np.linspace(0.5, 2.0, 200)
    make = lambda s: generate_errors(pair, tol, s)  # noqa: E731
    sweep(base.replace(error=make(0).harmonics), speeds[:2])  # load the compiled kernels (numba cache)

    t = time.perf_counter()
    for s in range(args.realizations):
        make(s)
    t_gen = time.perf_counter() - t

    t = time.perf_counter()
    serial = monte_carlo(base, make, realizations=args.subset, speeds=speeds, workers=1, full_spectrum=full_spectrum)
    t_serial = time.perf_counter() - t
    t_baseline = t_serial * args.realizations / args.subset
    t = time.perf_counter()  # the same subset with every sweep on its own (no backward sweep joined to a forward one)
    alone = monte_carlo(base, make, realizations=args.subset, speeds=speeds, workers=1, full_spectrum=full_spectrum,
                        join_directions=False)
    t_alone = time.perf_counter() - t

    workers = args.workers or os.cpu_count() or 1
    t = time.perf_counter()
    full = monte_carlo(base, make, realizations=args.realizations, speeds=speeds, workers=workers,
                       full_spectrum=full_spectrum)
    t_full = time.perf_counter() - t
    t = time.perf_counter()
    pooled = monte_carlo(base, make, realizations=args.realizations, speeds=speeds, workers=workers,
                         pool_startup_s=0.0, full_spectrum=full_spectrum)
    t_pool = time.perf_counter() - t
    same = np.array_equal(full.max_x[:args.subset], serial.max_x) and np.array_equal(full.max_x, pooled.max_x)

    load = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print(f"error generation: {args.realizations} sets in {t_gen:.2f} s "
          f"({1e3 * t_gen / args.realizations:.1f} ms each)")
    print(f"baseline, serial in-process: {args.subset} realisations in {t_serial:.2f} s -> {t_baseline:.2f} s for "
          f"{args.realizations} (scaled)")
    n = (f"{args.realizations} realisations x 2 directions x 200 speeds, "
         f"{'whole hunting-cycle spectrum' if full_spectrum else 'mesh harmonics'}")
    diff = np.abs(alone.max_x - serial.max_x) / np.abs(alone.max_x)
    print(f"the same {args.subset} realisations serially with independent directions: {t_alone:.2f} s; ratio "
          f"independent/joined {t_alone / t_serial:.2f}x; max x̄ joined against independent: median relative "
          f"difference {np.nanmedian(diff):.1e}, {np.sum(diff > 1e-6)} of {diff.size} cells differ by more than 1e-6")
    print(f"monte carlo, default (up to {workers} workers, in-process when the pool would not pay): {n} in "
          f"{t_full:.2f} s, {t_full * 100 / args.realizations:.1f} s for 100 realisations (scaled; target <= "
          f"{target_s:g} s on 2 cores): {'OK' if t_full * 100 / args.realizations <= target_s else 'OVER'}; "
          f"ratio baseline/this {t_baseline / t_full:.2f}x")
    print(f"monte carlo, {workers} worker processes forced: {t_pool:.2f} s; ratio baseline/this "
          f"{t_baseline / t_pool:.2f}x")
    print(f"identical results (serial subset, default, forced pool): {same}")
    print(f"mean of maxima {full.mean_of_maxima:.4f} x 2b, max of maxima {full.max_of_maxima:.4f} x 2b "
          f"(paper, 10 sets: 1.45, 1.71)")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
