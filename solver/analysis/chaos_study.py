"""The paper's chaos at 100 N m (Section 5.2, Fig. 8) under each reading of the paper, every reading a named option.

    python -m solver.analysis.chaos_study [--points 200] [--periods 500] [--json OUT] [--md OUT]

The paper reports wide chaotic regions with the Table 4 errors and only a very narrow one without, and a chaotic
time history at Ω = 1.7021. What it leaves open, each an option of `Reading` (nothing else is changed, nothing
fitted):
- psi: the coast-side stiffness phase ψ: "derived" from the coast-side geometry (docs/stiffness.md, ≈ π) or
  "printed", Table 1's 1.5942 rad.
- stiffness: the harmonics of k(θ) from the potential-energy method ("pe") or the finite-element one ("fe").
- error_sign: e(t) of Eq. (9) with Table 4's phases "as_printed", "reversed" (e → −e: a lack of material read
  with the other sign) or "conjugate" (cos(jΩτ + γ_j): the other sign convention of the DFT's phase).
- phase_origin: which mesh position Table 4's phases are referred to (Case.error_table_origin): spurdyn's
  stiffness origin "stiffness_origin" (u = 0 when a pinion flank crosses T1, a point off the path of contact),
  "start_of_contact" (A, where a tooth pair's combined error begins: the paper builds e(t) pair by pair from the
  first contact) or "pitch_point". The paper states the origin neither of its Calyx DFT nor of Table 4.
- stiffness_shift_cycles: the stiffness origin moved by a fraction of a mesh cycle (the scan over the unknown
  relative origin of the two series).
- damping_factor: ζ times this (the paper states ζ = 0.01 for Table 1; 0.5 shows how close chaos is).
- speed_convention: Ω taken as spurdyn's (Eq. 2, base diameters) or as the paper's figures' (pitch diameters:
  Ω_paper = 1.7021 is Ω = 1.7021·ω_n,pitch/ω_n in spurdyn's convention, docs/stiffness.md). Only the speed checked
  for the time history depends on it; both are reported.
Chaos: the largest Lyapunov exponent per mesh period above max(5e-3, 3σ) (analysis.sweep_analysis), with the 0-1
test's agreement.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

PRESET = "cnh-28-43-low-torque"
PRINTED_PSI_RAD = 1.5942
PAPER_SPEED = 1.7021
SPEED_RANGE = (0.5, 2.0)


@dataclass(frozen=True)
class Reading:
    psi: str = "derived"  # "derived" | "printed"
    stiffness: str = "pe"  # "pe" | "fe"
    error_sign: str = "as_printed"  # "as_printed" | "reversed"
    phase_origin: str = "stiffness_origin"  # case.TABLE_ORIGINS
    damping_factor: float = 1.0
    stiffness_shift_cycles: float = 0.0  # added to the stiffness time origin (cycles)

    def label(self) -> str:
        base = Reading()
        parts = [f"{f.name}={getattr(self, f.name)}" for f in dataclasses.fields(self)
                 if getattr(self, f.name) != getattr(base, f.name)]
        return ", ".join(parts) or "spurdyn defaults"


READINGS = (Reading(), Reading(psi="printed"), Reading(stiffness="fe"), Reading(error_sign="reversed"),
            Reading(phase_origin="pitch_point"), Reading(phase_origin="start_of_contact"),
            Reading(phase_origin="start_of_contact", psi="printed", stiffness="fe"), Reading(damping_factor=0.5),
            Reading(psi="printed", stiffness="fe"), Reading(psi="printed", stiffness="fe", error_sign="reversed"),
            Reading(psi="printed", stiffness="fe", phase_origin="pitch_point"), Reading(error_sign="conjugate"))
# the unknown relative time origin of stiffness and error, scanned in eighths of a mesh cycle (with errors only:
# without them a shift of the stiffness alone is a shift of time)
ORIGIN_SCAN = tuple(Reading(stiffness_shift_cycles=k / 8) for k in range(1, 8))


def reading_model(reading: Reading, case=None):
    """The Model of the preset under `reading` (with the Table 4 errors; .without_errors() for the other)."""
    from ..case_io import load_case

    case = (case or load_case(PRESET)).replace(error_table_origin=reading.phase_origin)
    if reading.stiffness == "fe":
        from ..gears.fe_stiffness import fe_mesh_stiffness

        model = case.to_model(fe_mesh_stiffness(case.pair, case.torque_Nm, case.stiffness_options))
    elif reading.stiffness == "pe":
        model = case.to_model()
    else:
        raise ValueError(f"stiffness reading {reading.stiffness!r}")
    changes = {}
    if reading.psi == "printed":
        changes["backside_phase"] = PRINTED_PSI_RAD
    if reading.error_sign == "reversed":
        changes["error"] = tuple((e, g + math.pi) for e, g in model.error)
    elif reading.error_sign == "conjugate":
        changes["error"] = tuple((e, -g) for e, g in model.error)
    elif reading.error_sign != "as_printed":
        raise ValueError(f"error_sign reading {reading.error_sign!r}")
    u0 = reading.stiffness_shift_cycles
    if u0 != 0.0:
        # k(u + u0) = k0 + Σ k_i cos(2π i u − (φ_i − 2π i u0))
        changes["stiffness"] = tuple((k, phi - 2 * math.pi * (i + 1) * u0) for i, (k, phi) in enumerate(model.stiffness))
    if reading.damping_factor != 1.0:
        changes["damping_ratio"] = model.damping_ratio * reading.damping_factor
    return model.replace(**changes) if changes else model


def _job(args) -> dict:
    from ..sweep import sweep
    from .sweep_analysis import analyze_sweep

    model, speeds, direction, periods, checks = args
    sw = sweep(model, speeds, direction)
    an = analyze_sweep(model, sw, iterations=periods)
    sp = np.asarray(an.speed, float)
    at = {f"{c:.4f}": bool(an.chaotic[int(np.argmin(np.abs(sp - c)))]) for c in checks}
    return {"chaotic_share": an.chaotic_share(*SPEED_RANGE), "agreement": an.agreement(), "chaotic_at": at,
            "bands": _bands(sp, np.asarray(an.chaotic, bool))}


def _bands(speed: np.ndarray, flag: np.ndarray) -> list[list[float]]:
    out, start = [], None
    order = np.argsort(speed)
    s, f = speed[order], flag[order]
    for i in range(len(s)):
        if f[i] and start is None:
            start = s[i]
        if start is not None and (i == len(s) - 1 or not f[i + 1]):
            out.append([float(start), float(s[i])])
            start = None
    return out


def run_study(points: int = 200, periods: int = 500, workers: int = 2, readings=READINGS) -> list[dict]:
    """Forward and backward sweeps over SPEED_RANGE with and without errors for each reading."""
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing as mp

    from ..case_io import load_case

    case = load_case(PRESET)
    pitch_ratio = case.stiffness().omega_n_pitch / case.stiffness().omega_n
    checks = (PAPER_SPEED, PAPER_SPEED * pitch_ratio)
    speeds = np.union1d(np.linspace(*SPEED_RANGE, points), np.array(checks))
    jobs, keys = [], []
    for r in readings:
        model = reading_model(r, case)
        for errors in (True, False):
            # without errors the sign and origin of the error do not exist: the default-reading run stands for them
            if not errors and (r.error_sign != "as_printed" or r.phase_origin != "stiffness_origin"
                               or r.stiffness_shift_cycles != 0.0):
                continue
            m = model if errors else model.without_errors()
            for direction in ("forward", "backward"):
                jobs.append((m, speeds, direction, periods, checks))
                keys.append((r, errors, direction))
    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        results = list(pool.map(_job, jobs))
    out = []
    for (r, errors, direction), res in zip(keys, results):
        out.append({"reading": dataclasses.asdict(r), "label": r.label(), "errors": errors, "direction": direction,
                    **res})
    return out


def markdown(rows: list[dict], points: int, periods: int, checks: tuple[float, float]) -> str:
    head = [f"# The paper's chaos at 100 N m under each reading ({PRESET})", "",
            f"Generated by `python -m solver.analysis.chaos_study --points {points} --periods {periods}`; do not edit.",
            f"Ω ∈ [{SPEED_RANGE[0]}, {SPEED_RANGE[1]}] in spurdyn's Eq. (2) convention, {points} speeds (plus the two "
            f"checked speeds), {periods} mesh periods per speed for λ1; chaotic share = fraction of the speeds with "
            "λ1 > max(5e-3, 3σ). 'Ω 1.7021' is the paper's speed read in spurdyn's convention, 'Ω "
            f"{checks[1]:.4f}' the same speed read in the paper's pitch-diameter convention.", "",
            f"| reading | errors | direction | chaotic share | chaotic at Ω {checks[0]:.4f} | at Ω {checks[1]:.4f} | "
            "0-1 agreement | chaotic bands |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        at = r["chaotic_at"]
        bands = "; ".join(f"{a:.3f}–{b:.3f}" for a, b in r["bands"][:6]) + (" …" if len(r["bands"]) > 6 else "")
        head.append(f"| {r['label']} | {'Table 4' if r['errors'] else 'none'} | {r['direction']} | "
                    f"{100 * r['chaotic_share']:.1f} % | {'yes' if at[f'{checks[0]:.4f}'] else 'no'} | "
                    f"{'yes' if at[f'{checks[1]:.4f}'] else 'no'} | {100 * r['agreement']:.0f} % | {bands or '—'} |")
    return "\n".join(head) + "\n"


def main(argv=None) -> int:
    import argparse
    import json

    from ..case_io import load_case
    from ..fileio import write_atomic, write_json
    from ..validation import integer

    p = argparse.ArgumentParser(prog="python -m solver.analysis.chaos_study", description=__doc__.split("\n")[0])
    p.add_argument("--points", type=int, default=200)
    p.add_argument("--periods", type=int, default=500)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--json", metavar="OUT")
    p.add_argument("--md", metavar="OUT", default="docs/chaos-study.md")
    a = p.parse_args(argv)
    integer("--points", a.points, lo=10, hi=2000)
    integer("--periods", a.periods, lo=100, hi=20000)
    integer("--workers", a.workers, lo=1, hi=8)
    st = load_case(PRESET).stiffness()
    checks = (PAPER_SPEED, PAPER_SPEED * st.omega_n_pitch / st.omega_n)
    rows = run_study(a.points, a.periods, a.workers, READINGS + ORIGIN_SCAN)
    write_atomic(a.md, markdown(rows, a.points, a.periods, checks))
    if a.json:
        write_json(a.json, {"points": a.points, "periods": a.periods, "rows": rows})
    print(json.dumps([[r["label"], r["errors"], r["direction"], round(r["chaotic_share"], 4)] for r in rows]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
