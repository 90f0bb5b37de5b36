"""`python -m solver map MODEL --torque 50:600:40 --from 0.5 --to 2 --points 200 --json OUT`: an operating map."""
from __future__ import annotations

import sys
import time

import numpy as np

from ._model_args import INDEPENDENT_HELP, MESH_HARMONICS_HELP

NAME = "map"
HELP = "operating map over torque x speed, forward and backward: max DTE, dynamic factor, contact regime, period"
DESCRIPTION = (HELP + " (solver/analysis/operating_map.py; docs/maps.md). JSON keys: torques_Nm, speeds, "
               "directions, regimes, backlash_m, pinion_rpm (torque x speed), hysteresis (torque x speed), and per "
               "direction max_x (x 2b), dte_um, k_v, regime, period, status (torque x speed; null = unbounded).")


def add_arguments(p) -> None:
    p.add_argument("model", metavar="MODEL", help="a physical preset name or TOML file (the torque changes the "
                   "mesh stiffness, so a dimensionless model cannot be mapped)")
    p.add_argument("--torque", required=True, metavar="START:STOP:COUNT",
                   help="pinion torques in N m, COUNT values from START to STOP (e.g. 50:600:40), or one value")
    p.add_argument("--from", dest="start", type=float, required=True, metavar="OMEGA", help="first speed Ω (> 0)")
    p.add_argument("--to", dest="stop", type=float, required=True, metavar="OMEGA", help="last speed Ω (> 0)")
    p.add_argument("--points", type=int, default=200, help="number of speeds (default 200)")
    p.add_argument("--direction", choices=("both", "forward", "backward"), default="both",
                   help="sweep direction(s) (default both: hysteresis needs both)")
    p.add_argument("--damping", type=float, metavar="ZETA", help="override the damping ratio ζ (>= 0)")
    p.add_argument("--errors", choices=("on", "off"), default="on", help="'off' drops the manufacturing errors")
    p.add_argument("--mesh-harmonics-only", action="store_true", help=MESH_HARMONICS_HELP)
    p.add_argument("--independent-directions", action="store_true", help=INDEPENDENT_HELP)
    p.add_argument("--workers", type=int, help="local processes (default: all cores; 1: in this process)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the torques on this Dask scheduler")
    p.add_argument("--connect-timeout-s", type=float, default=10.0, metavar="S",
                   help="--scheduler: time allowed to connect and get the scheduler's answer (default 10 s)")
    p.add_argument("--json", metavar="OUT", help="write the map as JSON (atomically)")


def run(args) -> int:
    from ..analysis.operating_map import REGIMES, operating_map, parse_range
    from ..case_io import load_case
    from ..fileio import write_json
    from ..sweep import speed_grid
    from ..validation import InputError, in_range, integer
    from .outputs import check_output, write_all

    check_output("--json", args.json)
    torques = parse_range("--torque", args.torque)
    if np.any(torques <= 0):
        raise InputError("--torque", f"must be torques > 0 N m, got {torques.min():g}")
    speeds = speed_grid(args.start, args.stop, args.points)
    if args.workers is not None:
        integer("--workers", args.workers, lo=1, hi=4096)
    scheduler = None
    if args.scheduler is not None:
        from .scheduler_check import check_scheduler

        timeout_s = in_range("--connect-timeout-s", args.connect_timeout_s, lo=0.1, hi=600.0, unit="s")
        scheduler = check_scheduler(args.scheduler, timeout_s)
    case = load_case(args.model)
    changes = {"errors_enabled": False} if args.errors == "off" else {}
    if args.damping is not None:
        changes["damping_ratio"] = in_range("--damping", args.damping, lo=0.0)
    if changes:
        case = case.replace(**changes)
    directions = ("forward", "backward") if args.direction == "both" else (args.direction,)
    t0 = time.perf_counter()
    try:
        res = operating_map(case, torques, speeds, directions=directions, full_spectrum=not args.mesh_harmonics_only and case.full_spectrum(True),
                            workers=args.workers, scheduler=scheduler,
                            join_directions=not args.independent_directions)
    except OSError as err:
        if scheduler is None:
            raise
        raise InputError("--scheduler", f"lost the scheduler at {scheduler}: {err}") from None
    elapsed = time.perf_counter() - t0
    data = {**res.to_dict(), "model": args.model, "elapsed_s": elapsed}
    write_all([("--json", args.json, lambda p: write_json(p, data))])
    counts = {name: int((res.regime == i).sum()) for i, name in enumerate(REGIMES)}
    print(f"{torques.size} torques x {speeds.size} speeds x {len(directions)} direction(s) in {elapsed:.1f} s; "
          f"cells per regime: {', '.join(f'{k} {v}' for k, v in counts.items())}; hysteresis at "
          f"{int(res.hysteresis.sum())} (torque, speed) points")
    if np.isfinite(res.max_x).any():
        print(f"largest DTE {np.nanmax(res.dte_um):.1f} µm ({np.nanmax(res.max_x):.3f} x 2b), largest K_v "
              f"{np.nanmax(res.k_v):.3f}", file=sys.stdout)
    return 0
