"""`python -m solver sweep MODEL --from 0.5 --to 2.0 --points 200 --direction forward [--json OUT] [--csv OUT]`."""
from __future__ import annotations

import sys

import numpy as np

from ..fileio import write_atomic, write_json
from ._model_args import add_model_arguments, check_output_paths, check_steps, csv_text, model_from_args
from .outputs import write_all

NAME = "sweep"
HELP = "speed sweep with continuation (forward or backward): max/min/rms, Poincaré points, period per speed"
DESCRIPTION = (HELP + ". Each speed starts from the previous one's final state, the first from the static "
               "equilibrium. JSON keys: speed, direction, max, min, rms (of x̄ = x/2b), poincare (list per speed of "
               "x̄ samples), poincare_dx, period (int or null), contact_fraction ([drive, free, backside] per "
               "speed), transient_periods, status (periodic, not_periodic, unbounded, diverged or beyond_validity), invalid_ranges, final_state, steps_per_period, model. CSV: one row per speed.")


def add_arguments(p) -> None:
    add_model_arguments(p)
    p.add_argument("--from", dest="start", type=float, required=True, metavar="OMEGA", help="first speed Ω (> 0)")
    p.add_argument("--to", dest="stop", type=float, required=True, metavar="OMEGA", help="last speed Ω (> 0)")
    p.add_argument("--points", type=int, default=200, help="number of speeds (default 200)")
    p.add_argument("--direction", choices=("forward", "backward"), default="forward",
                   help="forward: increasing Ω; backward: decreasing Ω (default forward)")


def run(args) -> int:
    from ..sweep import speed_grid, sweep

    check_output_paths(args)
    speeds = speed_grid(args.start, args.stop, args.points)
    model = model_from_args(args)
    check_steps(model, speeds, "--from" if speeds[0] <= speeds[-1] else "--to")
    res = sweep(model, speeds, args.direction)

    def csv_out(path):
        width = res.poincare.shape[1]
        header = (["speed", "max", "min", "rms", "period", "transient_periods", "status", "contact_drive",
                   "contact_free", "contact_backside"] + [f"poincare_{k}" for k in range(width)])
        rows = []
        for i in range(res.speed.size):
            pts = [float(v) if v == v else None for v in res.poincare[i]]
            rows.append([float(res.speed[i]), float(res.max[i]), float(res.min[i]), float(res.rms[i]),
                         int(res.period[i]) or None, int(res.transient_periods[i]), str(res.status[i]),
                         *[float(c) for c in res.contact_fraction[i]], *pts])
        write_atomic(path, csv_text(header, rows))
    from ..analysis.validity import sweep_spans

    # status per speed says unbounded / beyond_validity; the ranges in plain words (solver/analysis/validity.py)
    data = {**res.to_dict(), "invalid_ranges": [sp.to_dict() for sp in sweep_spans(res)], "model": model.to_dict()}
    write_all([("--json", args.json, lambda p: write_json(p, data)), ("--csv", args.csv, csv_out)])
    n_per = int((res.period > 0).sum())
    bad = np.isin(res.status, ("diverged", "unbounded"))
    n_div = int(bad.sum())
    peak = f"{np.nanmax(res.max):.6g}" if n_div < res.speed.size else "none (all diverged)"
    print(f"{res.speed.size} speeds {res.direction} from {res.speed[0]:g} to {res.speed[-1]:g}: {n_per} periodic, "
          f"max x̄ over the sweep {peak}")
    if n_div:
        print(f"warning: the response grows without bound at {n_div} speed(s): "
              f"{', '.join(f'{s:g}' for s in res.speed[bad])}", file=sys.stderr)
    return 0
