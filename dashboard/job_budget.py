"""What one dashboard job may cost, predicted before it runs.

A point solve stores every coarse step of its record (x̄, x̄', z̄, ē, τ, the contact state: about
``BYTES_PER_STEP``). The coarse grid is set by the model's fastest frequency (solver/options.py), the same with
the tanh smoothing of Eq. 6 (solver/smooth.py steps adaptively inside each coarse step): 96 steps a mesh period
for cnh-28-43, a record of ~0.4 MB. Only a tiny speed makes it large (below the natural frequency the grid grows
as 1/Ω); such a request is refused before it runs, naming the speed and the smallest one that fits. The CLI keeps
its own, looser bound (solver/cli/_model_args.py: the tables must fit); this one is for a server many people
share.
"""
from __future__ import annotations

import math

from solver.validation import InputError

RECORD_BUDGET_BYTES = 1_000_000_000  # why: two such jobs (point and sweep lanes) stay well inside a 24 GB machine
BYTES_PER_STEP = 64  # six float64 arrays and one int8 array of the record, plus the spectrum's work arrays
SPEED_FIELD = "Speed Ω"
SPEED_MAX = 1.0e4  # the solver's own bound on Ω (solver.simulate.check_speed)


def record_bytes(model, speed: float) -> int:
    """Predicted size of a point solve's record (the longest one simulate() may keep: a non-periodic response)."""
    from solver.options import DEFAULT_OPTIONS, steps_per_period
    from solver.simulate import MIN_RECORD_PERIODS

    o = DEFAULT_OPTIONS
    want = o.record_periods or max(MIN_RECORD_PERIODS, o.nonperiodic_samples)
    ne = max(int(model.error_period_mesh_cycles), 1)
    periods = math.ceil(want / ne) * ne
    return int(steps_per_period(model, speed, o)[0]) * periods * BYTES_PER_STEP


def lowest_speed(fits, speed: float) -> float:
    """The smallest Ω in [speed, SPEED_MAX] with fits(Ω) (the costs fall as Ω grows), by bisection; SPEED_MAX when
    none does."""
    lo, hi = float(speed), SPEED_MAX
    if not fits(hi):
        return hi
    for _ in range(100):
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if fits(mid) else (mid, hi)
        if hi - lo <= 1e-4 * hi:
            break
    return _round_up(hi)


def _round_up(x: float) -> float:
    """x rounded up to 3 significant digits (a speed said with :.3g must itself fit)."""
    unit = 10.0 ** (math.floor(math.log10(x)) - 2)
    return math.ceil(x / unit * (1 - 1e-12)) * unit


def check_point_budget(model, speed: float) -> None:
    """InputError naming the speed when a point solve at ``speed`` would exceed the record budget."""
    need = record_bytes(model, speed)
    if need <= RECORD_BUDGET_BYTES:
        return
    lo = lowest_speed(lambda s: record_bytes(model, s) <= RECORD_BUDGET_BYTES, speed)
    raise InputError(SPEED_FIELD, f"at Ω = {speed:g} needs about {need / 1e9:.1f} GB for its record, at most "
                                  f"{RECORD_BUDGET_BYTES / 1e9:.0f} GB per dashboard solve: raise it to at least "
                                  f"{lo:.3g}")


# A dense section integrates SECTION_POINTS mesh periods in one job of the sweep lane, one period_map call a mesh
# period. Its cost, predicted from the coarse steps: measured (benchmarks/bench_smoothing.py, this 2-core machine,
# the process pinned to one core, load 3-5; cnh-28-43 at Ω = 1.25 and 1.7, N = 96) the exact dead zone takes
# 31-36 µs a mesh period, 80-93 ns a RK4 sub-step with the call; the tanh smoothing (adaptive Dormand-Prince,
# solver/smooth.py) 0.90-0.96 ms a mesh period, 9.4-10 µs a coarse step (25-31x). The rates below are about twice
# the slow ends, for a loaded machine. The budget keeps a section far inside the lane's 120 s time limit: a job
# past it is refused, naming what to change, instead of killed at the limit. (5000 smoothed periods of cnh-28-43:
# ~10 s predicted, 4.5-4.8 s at the measured rate.)
EXACT_SUBSTEP_S = 2.0e-7
SMOOTH_COARSE_STEP_S = 2.0e-5
SECTION_SECONDS_BUDGET = 15.0
SECTION_FIELD = "Dense Poincaré section"


def section_seconds(model, speed: float, points: int) -> float:
    """Predicted seconds of a dense section of ``points`` mesh periods at ``speed``."""
    from solver.options import DEFAULT_OPTIONS, steps_per_period

    o = DEFAULT_OPTIONS
    n = int(steps_per_period(model, speed, o)[0])
    per_step = SMOOTH_COARSE_STEP_S if model.smoothing is not None else o.substeps * EXACT_SUBSTEP_S
    return n * per_step * int(points)


def check_section_budget(model, speed: float, points: int) -> None:
    """InputError naming the section when it would take more than SECTION_SECONDS_BUDGET."""
    need = section_seconds(model, speed, points)
    if need <= SECTION_SECONDS_BUDGET:
        return
    lo = lowest_speed(lambda s: section_seconds(model, s, points) <= SECTION_SECONDS_BUDGET, speed)
    advice = f"raise the speed to at least {lo:.3g}"
    why = ""
    if model.smoothing is not None:
        why = " (the tanh smoothing)"
        if section_seconds(model.replace(smoothing=None), speed, points) <= SECTION_SECONDS_BUDGET:
            advice += " or switch the smoothing off"
    raise InputError(SECTION_FIELD, f"at Ω = {speed:g} needs about {need:.0f} s of integration{why}, at most "
                                    f"{SECTION_SECONDS_BUDGET:.0f} s per dashboard job: {advice}")
