"""Benchmark: the cost of exciting the solver with the full hunting-cycle error spectrum instead of the paper's
mesh harmonics (docs/errors.md, "Mesh harmonics only, or the full spectrum?").

Baseline, in the same process: the same forward sweep with the mesh harmonics of the same gear set (N_e = 1).
Prints both times, their ratio, the cost per speed, and what the sidebands change (max x̄ over the sweep).

    .venv/bin/python benchmarks/bench_full_spectrum.py [--preset cnh-28-43] [--seed 0] [--points 20]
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
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--points", type=int, default=20, help="speeds of the forward sweep over Ω = 0.5 … 2.0")
    args = ap.parse_args()

    from solver.case_io import load_case
    from solver.manufacturing.generate import generate_errors
    from solver.sweep import sweep

    case = load_case(args.preset)
    if case.tolerance is None:
        print(f"preset {args.preset} has no tolerance to draw errors from", file=sys.stderr)
        return 2
    base = case.replace(errors_enabled=False).to_model()
    errors = generate_errors(case.pair, case.tolerance, args.seed)
    full, n_e = errors.model_error(full_spectrum=True)
    mesh_model = base.replace(error=errors.harmonics)
    full_model = base.replace(error=full, error_period_mesh_cycles=n_e)
    speeds = np.linspace(0.5, 2.0, args.points)
    sweep(mesh_model, speeds[:2], "forward")  # load the compiled kernels outside the timings

    t0 = time.perf_counter()
    mesh = sweep(mesh_model, speeds, "forward")
    t_mesh = time.perf_counter() - t0
    t0 = time.perf_counter()
    wide = sweep(full_model, speeds, "forward")
    t_full = time.perf_counter() - t0

    nonzero = sum(1 for a, _ in full if a > 0)
    print(f"{args.preset}, seed {args.seed}: {len(full)} harmonics of the {n_e}-mesh-cycle hunting period "
          f"({nonzero} non-zero) against {len(errors.harmonics)} mesh harmonics")
    print(f"forward sweep, {args.points} speeds: mesh harmonics {t_mesh:.3f} s (baseline), full spectrum "
          f"{t_full:.2f} s, ratio {t_full / t_mesh:.0f}x; {t_full / args.points:.2f} s per speed")
    print(f"max x̄ over the sweep: {np.nanmax(mesh.max):.3f} (mesh harmonics), {np.nanmax(wide.max):.3f} "
          f"(full spectrum); statuses {sorted(set(map(str, wide.status)))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
