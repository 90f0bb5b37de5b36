"""Arguments shared by `simulate` and `sweep`: the model and its command-line overrides, and the outputs."""
from __future__ import annotations

import argparse
import csv
import io

from ..validation import InputError, in_range


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", metavar="MODEL", help="a preset name (`python -m solver presets`) or a TOML file, "
                   "physical or with a [dimensionless] table (damping_ratio, load, stiffness, error, ...)")
    p.add_argument("--damping", type=float, metavar="ZETA", help="override the damping ratio ζ (>= 0)")
    p.add_argument("--errors", choices=("on", "off"), default="on",
                   help="'off' drops the manufacturing-error harmonics (default on)")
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
    model = load_model(args.model, torque_Nm=args.torque, damping_ratio=args.damping, errors=args.errors == "on")
    if args.smoothing is not None:
        model = model.replace(smoothing=in_range("--smoothing", args.smoothing, lo=0.0, lo_open=True))
    return model


def csv_text(header: list[str], rows) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for row in rows:
        w.writerow(["" if v is None else (repr(float(v)) if isinstance(v, float) else v) for v in row])
    return buf.getvalue()


def check_output_paths(args) -> None:
    for flag in ("json", "csv"):
        path = getattr(args, flag)
        if path is not None and not str(path).strip():
            raise InputError(f"--{flag}", "must be a file path, got an empty string")
