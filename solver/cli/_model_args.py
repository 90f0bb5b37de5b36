"""Arguments shared by `simulate` and `sweep`: the model and its command-line overrides, and the outputs."""
from __future__ import annotations

import argparse
import csv
import io

from ..validation import InputError, in_range


MESH_HARMONICS_HELP = ("generated errors: keep only their mesh harmonics (the paper's reduction: the error repeats "
                       "every mesh cycle, as if all teeth were alike) instead of the whole hunting-cycle spectrum "
                       "with its shaft-order sidebands (default, unless the case's errors.spectrum says \"mesh\"; "
                       "the tooth-to-tooth differences)")
INDEPENDENT_HELP = ("run each backward sweep on its own (default: joined to the forward sweep of the same model, "
                    "taking the forward record at the speeds where its lead-in reaches the forward orbit)")


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", metavar="MODEL", help="a preset name (`python -m solver presets`) or a TOML file, "
                   "physical or with a [dimensionless] table (damping_ratio, load, stiffness, error, ...)")
    p.add_argument("--damping", type=float, metavar="ZETA", help="override the damping ratio ζ (>= 0)")
    p.add_argument("--errors", choices=("on", "off"), default="on",
                   help="'off' drops the manufacturing-error harmonics (default on)")
    p.add_argument("--mesh-harmonics-only", action="store_true", help=MESH_HARMONICS_HELP)
    p.add_argument("--torque", type=float, metavar="NM", help="pinion torque in N m (physical presets only)")
    p.add_argument("--smoothing", type=float, metavar="ALPHA_2B",
                   help="use the paper's tanh smoothing (Eq. 6) with α·2b instead of the exact dead zone "
                        "(the paper: 1e8 /m × 0.312e-3 m ≈ 3.1e4); slower, for comparison")
    p.add_argument("--json", metavar="OUT", help="write the result as JSON (atomically)")
    p.add_argument("--csv", metavar="OUT", help="write the result as CSV (atomically)")


def model_from_args(args):
    from ..model_source import load_model

    if args.torque is not None:
        in_range("--torque", args.torque, lo=0.0, lo_open=True, unit="N m")
    if args.damping is not None:
        in_range("--damping", args.damping, lo=0.0)
    model = load_model(args.model, torque_Nm=args.torque, damping_ratio=args.damping, errors=args.errors == "on",
                       full_spectrum=False if args.mesh_harmonics_only else None)
    if args.smoothing is not None:
        model = model.replace(smoothing=in_range("--smoothing", args.smoothing, lo=0.0, lo_open=True))
    return model


MAX_STEPS_PER_PERIOD = 2_000_000  # why: simulate's record holds >= 64 mesh periods at 17 B a step and its tables
# ~10 doubles a step: ~4 GB at this bound. The exact dead zone needs 329 at Ω = 0.05. The tanh smoothing uses the
# same coarse grid (solver/smooth.py steps adaptively inside each coarse step), so only the speed can exceed it.


def check_steps(model, speeds, speed_flag: str) -> None:
    """InputError (naming the speed flag, with the allowed range) when a speed needs more integration steps per
    mesh period than MAX_STEPS_PER_PERIOD (a tiny speed); otherwise the solver's tables alone would not fit in
    memory (a MemoryError traceback)."""
    import numpy as np

    from ..options import DEFAULT_OPTIONS, steps_per_period

    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    n = steps_per_period(model, speeds, DEFAULT_OPTIONS)
    if int(n.max()) <= MAX_STEPS_PER_PERIOD:
        return
    worst = float(speeds[int(np.argmax(n))])
    lo = 1.0 / _largest(lambda inv: steps_per_period(model, 1.0 / inv, DEFAULT_OPTIONS)[0], 1.0 / worst)
    raise InputError(speed_flag, f"must be at least {lo:.3g} for this model (Ω = {worst:g} needs "
                     f"{int(n.max()):.3g} integration steps per mesh period, at most {MAX_STEPS_PER_PERIOD:.0e} "
                     f"allowed)")


def _largest(steps, upper: float) -> float:
    """The largest x in (0, upper] with steps(x) <= MAX_STEPS_PER_PERIOD (steps grows with x), by bisection."""
    lo, hi = 0.0, upper
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if steps(mid) <= MAX_STEPS_PER_PERIOD:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-6 * hi:
            break
    return lo


def csv_text(header: list[str], rows) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for row in rows:
        w.writerow(["" if v is None else (repr(float(v)) if isinstance(v, float) else v) for v in row])
    return buf.getvalue()


def check_output_paths(args) -> None:
    """Before any work: every output path can be written (solver/cli/outputs.py)."""
    from .outputs import check_outputs

    check_outputs((f"--{flag}", getattr(args, flag)) for flag in ("json", "csv"))
