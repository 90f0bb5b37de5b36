"""`python -m solver simulate MODEL --speed 1.2 [--json OUT] [--csv OUT]`: the steady response at one speed."""
from __future__ import annotations

import sys

from ..fileio import write_atomic, write_json
from ._model_args import add_model_arguments, check_output_paths, check_steps, csv_text, model_from_args
from .outputs import write_all

NAME = "simulate"
HELP = "steady response at one speed: time history, Poincaré samples, max/min/rms, period, spectrum"
DESCRIPTION = (HELP + ". JSON keys: speed, tau, x (x̄ = x/2b), dx (x̄'), z (x̄ − ē), error (ē), contact (+1 drive, "
               "0 free, -1 backside), contact_fraction, poincare (x̄ at τ = 2πn/Ω), poincare_dx, max, min, rms, "
               "peak_to_peak, period (mesh periods, null = not periodic), spectrum_frequency (× mesh frequency), "
               "spectrum_amplitude, transient_periods, status, message, final_state, model. CSV: one row per time "
               "sample (tau, x, dx, z, error, contact). A response that grows without bound is written with status "
               "'diverged' (max, min, rms null) and a one-line warning on stderr; the exit code is still 0.")


def add_arguments(p) -> None:
    add_model_arguments(p)
    p.add_argument("--speed", type=float, required=True, metavar="OMEGA", help="Ω = ω_m/ω_n (> 0)")


def run(args) -> int:
    from ..simulate import check_speed, simulate

    check_output_paths(args)
    speed = check_speed(args.speed, "--speed")
    model = model_from_args(args)
    check_steps(model, speed, "--speed")
    res = simulate(model, speed)

    def csv_out(path):
        rows = zip(res.tau.tolist(), res.x.tolist(), res.dx.tolist(), res.z.tolist(), res.error.tolist(),
                   res.contact.astype(int).tolist())
        write_atomic(path, csv_text(["tau", "x", "dx", "z", "error", "contact"], rows))
    write_all([("--json", args.json, lambda p: write_json(p, {**res.to_dict(), "model": model.to_dict()})),
               ("--csv", args.csv, csv_out)])
    if res.status == "diverged":  # a result, not an input error: the files hold it, exit code 0 (docs/solver.md)
        print(f"warning: {res.message}", file=sys.stderr)
        return 0
    period = res.period if res.period else "none"
    print(f"speed {res.speed:g}: {res.status}, period {period}, max {res.max:.6g}, min {res.min:.6g}, "
          f"rms {res.rms:.6g}, contact [drive free backside] = {res.contact_fraction.round(4).tolist()}")
    return 0
