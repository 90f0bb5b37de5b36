"""`python -m solver montecarlo PRESET`: sweeps over many error realisations, the statistics of the response."""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from ._model_args import INDEPENDENT_HELP, MESH_HARMONICS_HELP
from .errors import add_error_arguments, error_options, tolerances

NAME = "montecarlo"
HELP = "Monte Carlo over manufacturing-error realisations: bands of max x, contact-loss probability"
DESCRIPTION = (HELP + ". Realisation i uses seed SEED+i (what `errors --seed SEED+i` shows). Writes mean_of_maxima, "
               "max_of_maxima and maxima (units of 2b), and per speed the mean and 5/50/95% bands of max x, the "
               "probability of contact loss and of backside impact.")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("preset", metavar="PRESET", help="preset name or physical preset TOML")
    p.add_argument("--realizations", type=int, default=100, help="number of error sets N (default 100)")
    p.add_argument("--seed", type=int, help="first seed (default: the preset's)")
    p.add_argument("--from", dest="speed_from", type=float, default=0.5, help="first speed omega_m/omega_n")
    p.add_argument("--to", dest="speed_to", type=float, default=2.0, help="last speed")
    p.add_argument("--points", dest="speed_points", type=int, default=200, help="speeds in the sweep (default 200)")
    p.add_argument("--direction", choices=("both", "forward", "backward"), default="both",
                   help="sweep direction(s) (default both)")
    p.add_argument("--torque", type=float, help="pinion torque override (N m)")
    p.add_argument("--damping", type=float, help="damping ratio override")
    p.add_argument("--workers", type=int, help="local processes (default: all cores; 1: in this process)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the sweeps on this Dask scheduler")
    p.add_argument("--connect-timeout-s", type=float, default=10.0, metavar="S",
                   help="--scheduler: time allowed to connect and get the scheduler's answer (default 10 s)")
    p.add_argument("--mesh-harmonics-only", action="store_true", help=MESH_HARMONICS_HELP)
    p.add_argument("--independent-directions", action="store_true", help=INDEPENDENT_HELP)
    p.add_argument("--json", metavar="OUT", help="write the results as JSON")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_error_arguments(p, points_flag="--profile-points")


def reference(base, speeds, directions) -> dict:
    """The same sweeps without manufacturing errors (the paper's thick line in Fig. 7): max x̄ per speed."""
    from ..sweep import sweep

    out = {}
    for d in directions:
        r = sweep(base.without_errors(), speeds, d)
        order = np.argsort(r.speed, kind="stable")
        out[d] = np.asarray(r.max)[order].tolist()
    out["maximum"] = float(max(max(out[d]) for d in directions))
    return out


def run(args) -> int:
    from ..case_io import load_case
    from ..manufacturing.generate import generate_errors
    from ..manufacturing.montecarlo import monte_carlo
    from ..validation import InputError, in_range, integer
    from ..fileio import write_json
    from .outputs import check_output, write_all

    check_output("--json", args.json)
    n = integer("--realizations", args.realizations, lo=1, hi=1_000_000)
    lo = in_range("--from", args.speed_from, lo=0.0, lo_open=True)
    hi = in_range("--to", args.speed_to, lo=0.0, lo_open=True)
    points = integer("--points", args.speed_points, lo=1, hi=100_000)
    scheduler = None
    if args.scheduler is not None:
        from .scheduler_check import check_scheduler

        timeout_s = in_range("--connect-timeout-s", args.connect_timeout_s, lo=0.1, hi=600.0, unit="s")
        scheduler = check_scheduler(args.scheduler, timeout_s)
    case = load_case(args.preset)
    changes = {k: v for k, v in (("torque_Nm", args.torque), ("damping_ratio", args.damping)) if v is not None}
    if changes:
        case = case.replace(**changes)
    seed = args.seed if args.seed is not None else (getattr(case, "seed", 0) or 0)
    if seed < 0:
        raise InputError("--seed", f"must be an integer >= 0, got {seed}")
    tol = tolerances(args, case)
    opts = error_options(args, case)
    base = case.replace(errors_enabled=False).to_model()
    pair = case.pair
    speeds = np.linspace(lo, hi, points)
    directions = ("forward", "backward") if args.direction == "both" else (args.direction,)

    bar = None
    if not args.no_progress:
        from tqdm import tqdm

        bar = tqdm(total=n * len(directions), unit="sweep", desc="montecarlo", file=sys.stderr)

    def progress(done, total):  # jobs: a sweep each, or both directions of an error set
        if bar is not None:
            bar.n = done * (n * len(directions)) // max(total, 1)
            bar.refresh()

    t0 = time.perf_counter()
    try:
        res = monte_carlo(base, lambda s: generate_errors(pair, tol, s, options=opts), realizations=n, seed=seed,
                          speeds=speeds, directions=directions, workers=args.workers, scheduler=scheduler,
                          full_spectrum=not args.mesh_harmonics_only and case.full_spectrum(True), progress=progress,
                          join_directions=not args.independent_directions)
    except OSError as err:
        if scheduler is None:
            raise
        raise InputError("--scheduler", f"lost the scheduler at {scheduler}: {err}") from None
    finally:
        if bar is not None:
            bar.close()
    elapsed = time.perf_counter() - t0
    out = res.to_dict()
    out["reference_without_errors"] = reference(base, speeds, directions)
    out.update(preset=args.preset, elapsed_s=elapsed,
               tolerance_m=[[t.involute_tolerance_m, t.relief_tolerance_m] for t in tol])
    write_all([("--json", args.json, lambda p: write_json(p, out))])
    rms = res.rms_m
    print(f"{n} realisations x {len(directions)} direction(s) x {points} speeds in {elapsed:.1f} s")
    print(f"composite error rms: mean {rms.mean() * 1e3:.4f} mm, std {rms.std() * 1e3:.2e} mm")
    print(f"max of max x over the speed range (x 2b): mean {res.mean_of_maxima:.3f}, max {res.max_of_maxima:.3f} "
          f"(without errors: {out['reference_without_errors']['maximum']:.3f})")
    return 0
