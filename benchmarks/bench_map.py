"""Benchmark: an operating map (solver/analysis/operating_map.py), 40 torques × 200 speeds × 2 directions with the
mesh harmonics, on local worker processes (target ≤ 3 s on 2 cores); with `--full-spectrum`, of errors generated
from the preset's tolerance (`--seed`) with their whole hunting-cycle spectrum (target ≤ 60 s on 2 cores).

Baseline in the same run: one torque's two sweeps alone (no K_v), in this process, times the torque count: what
the map would cost serially without the dynamic-factor pass.

    .venv/bin/python benchmarks/bench_map.py [--preset cnh-28-43] [--torques 40] [--points 200] [--workers 2]
        [--full-spectrum [--seed 0]]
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
    ap.add_argument("--torques", type=int, default=40)
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--full-spectrum", action="store_true", help="generated errors, whole hunting-cycle spectrum")
    ap.add_argument("--seed", type=int, default=0, help="of the generated errors (--full-spectrum)")
    args = ap.parse_args()

    from solver.analysis.operating_map import REGIMES, operating_map
    from solver.case_io import load_case
    from solver.sweep import sweep

    case = load_case(args.preset)
    full = args.full_spectrum
    if full:
        if case.tolerance is None:
            print(f"preset {args.preset} has no tolerance to draw errors from", file=sys.stderr)
            return 2
        case = case.replace(error_source="generated", seed=args.seed)
    torques = np.linspace(50.0, 600.0, args.torques)
    speeds = np.linspace(0.5, 2.0, args.points)
    operating_map(case, [300.0], speeds[:3], workers=1, full_spectrum=full)  # kernels loaded outside the timings
    model = case.replace(torque_Nm=300.0).to_model(full_spectrum=full)
    t0 = time.perf_counter()
    for d in ("forward", "backward"):
        sweep(model, speeds, d)
    t_base = (time.perf_counter() - t0) * args.torques
    cpu0 = time.process_time()
    t0 = time.perf_counter()
    m = operating_map(case, torques, speeds, workers=args.workers, full_spectrum=full)
    t_map = time.perf_counter() - t0
    counts = {name: int((m.regime == i).sum()) for i, name in enumerate(REGIMES)}
    spectrum = f"whole hunting-cycle spectrum (seed {args.seed})" if full else "mesh harmonics"
    print(f"{args.preset}, {spectrum}: {args.torques} torques x {args.points} speeds x 2 directions, "
          f"{args.workers} workers, load average {os.getloadavg()[0]:.1f}")
    print(f"map {t_map:.2f} s (target ≤ {60 if full else 3} s on 2 cores; parent CPU {time.process_time() - cpu0:.2f} s); baseline "
          f"(the sweeps alone, serial, scaled from one torque) {t_base:.2f} s; ratio map/baseline {t_map / t_base:.2f}")
    print(f"cells per regime {counts}; hysteresis at {int(m.hysteresis.sum())} (torque, speed) points")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
