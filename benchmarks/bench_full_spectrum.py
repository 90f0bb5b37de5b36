"""Benchmark: the full hunting-cycle error spectrum against the paper's mesh harmonics, and the long-forcing-period
path (solver/hunting.py) against the general one it replaces (docs/errors.md, "Mesh harmonics only, or the full
spectrum?").

In the same process: (1) the forward sweep with the mesh harmonics of the gear set (N_e = 1): the baseline, which
must not regress; (2) the general path (SolverOptions(long_period="poincare"), the solver before the fast path) on
`--reference-points` of the speeds, per speed; (3) the fast path on all speeds, and simulations from rest of three
fresh realisations (their tables included; the median), measured before (2). Prints times, ratios, and the
agreement with the general path.

    .venv/bin/python benchmarks/bench_full_spectrum.py [--preset cnh-28-43] [--seed 0] [--points 200]
        [--reference-points 4]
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


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="cnh-28-43")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--points", type=int, default=200, help="speeds of the forward sweep over Ω = 0.5 … 2.0")
    ap.add_argument("--reference-points", type=int, default=4, help="speeds run by the general path (~1-3 s each)")
    args = ap.parse_args()

    from solver.case_io import load_case
    from solver.manufacturing.generate import generate_errors
    from solver.options import SolverOptions
    from solver.simulate import simulate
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
    sweep(full_model, speeds[:1], "forward")

    mesh, t_mesh = _timed(lambda: sweep(mesh_model, speeds, "forward"))
    wide, t_full = _timed(lambda: sweep(full_model, speeds, "forward"))
    # simulations from rest of new realisations (their tables included), before the general path's runs leave
    # their hundreds of MB of tables behind (measured after them: 94 ms against 40-50 ms): the median of three
    fresh_runs = []
    for k in range(1, 4):
        fresh = base.replace(error=generate_errors(case.pair, case.tolerance, args.seed + k).model_error(
            full_spectrum=True)[0], error_period_mesh_cycles=n_e)
        fresh_runs.append(_timed(lambda fresh=fresh: simulate(fresh, 1.0)))
    one, t_one = sorted(fresh_runs, key=lambda run: run[1])[1]
    pick = np.unique(np.linspace(0, args.points - 1, max(1, args.reference_points)).astype(int))
    general = SolverOptions(long_period="poincare")
    ref = [_timed(lambda s=s: simulate(full_model, float(s), options=general)) for s in speeds[pick]]
    t_ref = float(np.mean([t for _, t in ref]))
    fast_pts = [simulate(full_model, float(s)) for s in speeds[pick]]

    nonzero = sum(1 for a, _ in full if a > 0)
    print(f"{args.preset}, seed {args.seed}: {len(full)} harmonics of the {n_e}-mesh-cycle hunting period "
          f"({nonzero} non-zero) against {len(errors.harmonics)} mesh harmonics; load average "
          f"{os.getloadavg()[0]:.1f}")
    print(f"mesh harmonics, forward sweep of {args.points} speeds: {t_mesh * 1e3:.1f} ms (baseline; target ≤ 15 ms)")
    print(f"full spectrum, general path: {t_ref:.2f} s a speed from rest (mean of {len(pick)}), "
          f"{t_ref * args.points:.0f} s for {args.points} speeds (extrapolated)")
    print(f"full spectrum, fast path: sweep {t_full:.3f} s ({t_full / args.points * 1e3:.1f} ms a speed; target "
          f"≤ 1.0 s), {t_ref * args.points / t_full:.0f}x the general path, {t_full / t_mesh:.0f}x the mesh "
          f"harmonics; one simulation from rest of a new realisation (tables included, median of 3) {t_one * 1e3:.0f} ms "
          f"(target ≤ 50 ms; general path {t_ref / t_one:.0f}x longer), status {one.status}")
    rel = [abs(f.max - r.max) / abs(r.max) for f, (r, _) in zip(fast_pts, ref)]
    print(f"fast vs general path at {len(pick)} speeds from rest: max relative difference of max x̄ {max(rel):.1e}")
    print(f"max x̄ over the sweep: {np.nanmax(mesh.max):.3f} (mesh harmonics), {np.nanmax(wide.max):.3f} "
          f"(full spectrum); statuses {sorted(set(map(str, wide.status)))}; transient periods "
          f"{sorted(set(int(t) for t in wide.transient_periods))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
