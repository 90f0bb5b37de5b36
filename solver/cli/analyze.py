"""`python -m solver analyze MODEL`: a sweep with the nonlinear analysis per speed (regime, period, λ1, 0-1 test)."""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

NAME = "analyze"
HELP = "sweep with regime, period, largest Lyapunov exponent and 0-1 test per speed"
DESCRIPTION = (HELP + ". Writes the sweep JSON extended with, per speed, `regime` (no_impact, single_sided_impact, "
               "double_sided_impact), `period` (mesh periods, null = not periodic), `lyapunov` (largest exponent of "
               "the mesh-period map, per mesh period), `lyapunov_error`, `zero_one` (0-1 test K) and `chaotic`; "
               "and `chaotic_share` over the range. See docs/analysis.md.")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", metavar="MODEL", help="preset name, physical preset TOML or dimensionless TOML")
    p.add_argument("--from", dest="speed_from", type=float, default=0.5, help="first speed omega_m/omega_n (0.5)")
    p.add_argument("--to", dest="speed_to", type=float, default=2.0, help="last speed (2.0)")
    p.add_argument("--points", type=int, default=200, help="number of speeds (200)")
    p.add_argument("--direction", choices=("forward", "backward"), default="forward",
                   help="forward: increasing speed, backward: decreasing (each speed starts from the previous state)")
    p.add_argument("--lyapunov-periods", type=int, default=500,
                   help="mesh periods iterated per speed for the Lyapunov exponent and the 0-1 test (500)")
    p.add_argument("--no-zero-one", action="store_true", help="skip the 0-1 test")
    p.add_argument("--torque", type=float, help="pinion torque override (N m, physical models)")
    p.add_argument("--damping", type=float, help="damping ratio override")
    p.add_argument("--errors", choices=("on", "off"), default="on", help="off: drop the manufacturing errors")
    p.add_argument("--json", metavar="OUT", help="write the result as JSON (default: a summary on stdout only)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args) -> int:
    from ..analysis.bifurcation import chaotic_bands
    from ..analysis.sweep_analysis import analyze_sweep
    from ..model_source import load_model
    from ..sweep import sweep
    from ..validation import InputError, in_range, integer
    from ..fileio import write_json
    from .outputs import check_output, write_all

    check_output("--json", args.json)
    lo = in_range("--from", args.speed_from, lo=0.0, lo_open=True)
    hi = in_range("--to", args.speed_to, lo=0.0, lo_open=True)
    if hi <= lo:
        raise InputError("--to", f"must be > --from ({lo:g}), got {hi:g}")
    n = integer("--points", args.points, lo=1, hi=100_000)
    iters = integer("--lyapunov-periods", args.lyapunov_periods, lo=10, hi=10_000_000)
    model = load_model(args.model, torque_Nm=args.torque, damping_ratio=args.damping, errors=args.errors == "on")
    speeds = np.linspace(lo, hi, n)
    if args.direction == "backward":
        speeds = speeds[::-1]
    bar = _Bar(2 * n, disable=args.no_progress)
    t0 = time.perf_counter()
    sw = sweep(model, speeds, direction=args.direction, progress=lambda d, t: bar.set(d))
    an = analyze_sweep(model, sw, iterations=iters, zero_one=not args.no_zero_one,
                       progress=lambda d, t: bar.set(n + d))
    bar.close()
    out = sw.to_dict()
    out.update(an.to_dict())
    out["chaotic_share"] = an.chaotic_share()
    out["chaotic_bands"] = [list(b) for b in chaotic_bands(an.speed, an.chaotic)]
    out["zero_one_agreement"] = an.agreement()
    out["model"] = model.to_dict()
    out["elapsed_s"] = time.perf_counter() - t0
    write_all([("--json", args.json, lambda p: write_json(p, out))])
    counts = {r: an.regime.count(r) for r in sorted(set(an.regime))}
    print(f"{n} speeds {lo:g}..{hi:g} {args.direction}: chaotic {100 * an.chaotic_share():.1f}% "
          f"(0-1 test agrees at {100 * an.agreement():.0f}%), regimes {counts}, "
          f"{time.perf_counter() - t0:.1f} s" + (f", wrote {args.json}" if args.json else ""))
    return 0


class _Bar:
    """tqdm on stderr when available and wanted (the CLI's progress bar)."""

    def __init__(self, total, disable=False):
        self._bar = None
        if not disable:
            try:
                from tqdm import tqdm

                self._bar = tqdm(total=total, file=sys.stderr, unit="speed", leave=False)
            except ImportError:  # tqdm is a pinned dependency; be robust anyway
                self._bar = None

    def set(self, done):
        if self._bar is not None:
            self._bar.update(done - self._bar.n)

    def close(self):
        if self._bar is not None:
            self._bar.close()
