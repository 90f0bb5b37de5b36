"""`python -m solver errors PRESET`: generate one set of manufacturing errors from the preset's tolerances."""
from __future__ import annotations

import argparse
import sys

NAME = "errors"
HELP = "random tooth profiles from the tolerance (K-chart) and the composite error over the hunting cycle"
DESCRIPTION = (HELP + ". Writes the mesh harmonics (E_j/2b, gamma_j), the composite error rms (m), the hunting "
               "cycle, the composite error samples and every tooth's simulated profile measurements.")


def add_error_arguments(p: argparse.ArgumentParser, *, points_flag: str = "--points") -> None:
    """Options shared by `errors` and `montecarlo`: tolerance overrides and the generator's open choices.

    `points_flag`: the name of the profile-points option (montecarlo's --points is the sweep's speed count)."""
    g = p.add_argument_group("tolerance (overrides the preset's)")
    g.add_argument("--grade", type=int, help="ISO 1328-1 accuracy grade: sets both gears' involute tolerance "
                   "(F_alpha) from module and reference diameter")
    g.add_argument("--edition", type=int, default=1995, help="ISO 1328-1 edition for --grade: 1995 (grades 0-12, "
                   "default) or 2013 (classes 1-11)")
    g.add_argument("--involute-tolerance-um", type=float, help="involute tolerance of both gears (um)")
    g.add_argument("--relief-tolerance-um", type=float, help="relief tolerance of both gears (um)")
    o = p.add_argument_group("generator choices (docs/errors.md gives each default's reason)")
    o.add_argument(points_flag, dest="points", type=int, help="measurement points per tooth (default 20)")
    o.add_argument("--touch", choices=("shift", "pin"), help="how a point is put on the lower curve")
    o.add_argument("--expansion", choices=("fourier", "cosine", "linear"), help="profile between the points")
    o.add_argument("--combine", choices=("paper", "sum", "min"), help="pairs in contact: one pair per mesh "
                   "cycle (paper), plain sum, or the pair sticking out most (min)")
    o.add_argument("--band", choices=("above", "centred"), help="K-chart band: above the design flank or centred")
    o.add_argument("--samples", type=int, help="samples per mesh cycle (default 10)")
    o.add_argument("--harmonics", type=int, help="mesh harmonics kept (default: the preset's, else 4)")
    o.add_argument("--include-relief", action="store_true", help="put the design relief into e(t) too")


def error_options(args, case=None):
    from ..manufacturing.generate import ErrorOptions

    d = {}
    for key, arg in (("points", "points"), ("touch", "touch"), ("expansion", "expansion"), ("combine", "combine"),
                     ("band", "band"), ("samples_per_mesh_cycle", "samples"), ("harmonics", "harmonics")):
        if getattr(args, arg, None) is not None:
            d[key] = getattr(args, arg)
    if "harmonics" not in d and case is not None and getattr(case, "n_error_harmonics", None):
        d["harmonics"] = int(case.n_error_harmonics)
    if getattr(args, "include_relief", False):
        d["include_relief"] = True
    return ErrorOptions.from_dict(d)


def tolerances(args, case):
    """The preset's (pinion, gear) tolerances with the command-line overrides applied."""
    from ..manufacturing.iso1328 import involute_tolerance_m
    from ..manufacturing.tolerance import GearTolerance
    from ..validation import InputError

    gears = (case.pair.pinion, case.pair.gear)
    if args.grade is not None and args.involute_tolerance_um is not None:
        raise InputError("--grade", "and --involute-tolerance-um both set the involute tolerance: give one")
    tol = list(case.tolerance) if case.tolerance is not None else [None, None]
    for i, gear in enumerate(gears):
        if tol[i] is None:  # the preset gives no tolerance: the command line must
            if args.grade is None and args.involute_tolerance_um is None:
                raise InputError("--grade", "or --involute-tolerance-um is required: the preset has no tolerance")
            if gear.relief.is_modified and args.relief_tolerance_um is None:
                raise InputError("--relief-tolerance-um", "is required: the preset has relief but no tolerance")
            inv = rel = None
        else:
            inv, rel = tol[i].involute_tolerance_m, tol[i].relief_tolerance_m
        if args.grade is not None:
            m_mm = gear.module_m * 1e3
            inv = involute_tolerance_m(args.grade, m_mm, m_mm * gear.teeth, args.edition)
        if args.involute_tolerance_um is not None:
            inv = args.involute_tolerance_um * 1e-6
        if args.relief_tolerance_um is not None:
            rel = args.relief_tolerance_um * 1e-6
        if rel is None:  # an unmodified flank has no relief segment: the value is never used
            rel = inv
        tol[i] = GearTolerance(inv, rel)
    return tuple(tol)


def statistics(sets) -> dict:
    """Mean, std and 5/95% percentiles over error sets of the composite rms (m) and of E_j/2b and γ_j.

    γ_j statistics are circular (mean direction, circular std sqrt(-2 ln R)): phases wrap at ±π."""
    import numpy as np

    rms = np.array([s.rms_m for s in sets])
    h = np.array([s.harmonics for s in sets])  # (N, J, 2)
    e, g = h[:, :, 0], h[:, :, 1]
    z = np.exp(1j * g).mean(axis=0)
    return {"count": len(sets),
            "rms_m": {"mean": float(rms.mean()), "std": float(rms.std()), "var": float(rms.var())},
            "std_m": {"mean": float(np.mean([s.std_m for s in sets]))},
            "E": {"mean": e.mean(0).tolist(), "std": e.std(0).tolist(), "p5": np.percentile(e, 5, 0).tolist(),
                  "p95": np.percentile(e, 95, 0).tolist()},
            "gamma": {"mean": np.angle(z).tolist(), "std": np.sqrt(-2 * np.log(np.abs(z))).tolist()}}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("preset", metavar="PRESET", help="preset name or physical preset TOML")
    p.add_argument("--seed", type=int, help="random seed (default: the preset's)")
    p.add_argument("--count", type=int, default=1, help="generate COUNT sets, seeds SEED … SEED+COUNT-1, and report "
                   "the statistics of rms and E_j over them (JSON: `statistics`; samples of the first set only)")
    p.add_argument("--json", metavar="OUT", help="write the error set as JSON")
    add_error_arguments(p)


def run(args) -> int:
    from ..case_io import load_case
    from ..manufacturing.generate import generate_errors
    from ..validation import InputError, integer
    from ..fileio import write_json
    from .outputs import check_output, write_all

    check_output("--json", args.json)
    case = load_case(args.preset)
    seed = args.seed if args.seed is not None else getattr(case, "seed", 0)
    if seed is None or seed < 0:
        raise InputError("--seed", f"must be an integer >= 0, got {seed}")
    count = integer("--count", args.count, lo=1, hi=100_000)
    tol = tolerances(args, case)
    opts = error_options(args, case)
    sets = [generate_errors(case.pair, tol, seed + i, options=opts) for i in range(count)]
    es = sets[0]
    out = es.to_dict()
    out["preset"] = args.preset
    out["tolerance_m"] = [[t.involute_tolerance_m, t.relief_tolerance_m] for t in tol]
    if count > 1:
        out["statistics"] = statistics(sets)
    write_all([("--json", args.json, lambda p: write_json(p, out))])
    print(f"seed {seed}: hunting cycle {es.hunting_cycles} mesh cycles, composite error rms {es.rms_m * 1e6:.3f} um "
          f"(mean {es.mean_m * 1e6:.3f}, std {es.std_m * 1e6:.3f}), {100 * es.spectrum.mesh_fraction():.1f}% of "
          f"its AC energy at mesh harmonics")
    for j, (e, g) in enumerate(es.harmonics, start=1):
        print(f"  E_{j}/2b = {e:.4e}   gamma_{j} = {g:+.4f} rad")
    if count > 1:
        st = out["statistics"]
        print(f"over {count} seeds: rms mean {st['rms_m']['mean'] * 1e3:.4f} mm, std {st['rms_m']['std'] * 1e3:.2e} mm")
        for j, (m, sd, p5, p95) in enumerate(zip(st["E"]["mean"], st["E"]["std"], st["E"]["p5"], st["E"]["p95"]), 1):
            print(f"  E_{j}/2b mean {m:.4e} std {sd:.2e} [5%, 95%] = [{p5:.4e}, {p95:.4e}]   gamma_{j} mean "
                  f"{st['gamma']['mean'][j - 1]:+.3f} std {st['gamma']['std'][j - 1]:.3f} rad")
    sys.stdout.flush()
    return 0
