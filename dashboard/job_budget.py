"""What one dashboard point solve may allocate, predicted before it runs.

A point solve stores every integration step of its record (x̄, x̄', z̄, ē, τ, the contact state: about
``BYTES_PER_STEP``). The step count is set by the stiffest feature of the model: the tanh kink of the paper's
smoothing needs 193,938 steps a mesh period at Ω = 1 and 969,686 at Ω = 0.2 (96 without it), so a smoothing solve
at a low speed wants gigabytes in the solver process and then in the server that receives it. Such a request is
refused before it runs, naming the field and the speed from which it would fit. The CLI keeps its own, looser
bound (solver/cli/_model_args.py: the tables must fit); this one is for a server many people share.
"""
from __future__ import annotations

import math

from solver.validation import InputError

RECORD_BUDGET_BYTES = 1_000_000_000  # why: two such jobs (point and sweep lanes) stay well inside a 24 GB machine
BYTES_PER_STEP = 64  # six float64 arrays and one int8 array of the record, plus the spectrum's work arrays
SMOOTHING_FIELD = "Smoothing (tanh, Eq. 6)"


def record_bytes(model, speed: float) -> int:
    """Predicted size of a point solve's record (the longest one simulate() may keep: a non-periodic response)."""
    from solver.options import DEFAULT_OPTIONS, steps_per_period
    from solver.simulate import MIN_RECORD_PERIODS

    o = DEFAULT_OPTIONS
    want = o.record_periods or max(MIN_RECORD_PERIODS, o.nonperiodic_samples)
    ne = max(int(model.error_period_mesh_cycles), 1)
    periods = math.ceil(want / ne) * ne
    return int(steps_per_period(model, speed, o)[0]) * periods * BYTES_PER_STEP


def check_point_budget(model, speed: float) -> None:
    """InputError naming the field when a point solve at ``speed`` would exceed the record budget."""
    need = record_bytes(model, speed)
    if need <= RECORD_BUDGET_BYTES:
        return
    field = SMOOTHING_FIELD if model.smoothing is not None else "Speed Ω"
    advice = "switch it off or raise the speed" if model.smoothing is not None else "raise the speed"
    raise InputError(field, f"at Ω = {speed:g} needs about {need / 1e9:.1f} GB for its record, at most "
                            f"{RECORD_BUDGET_BYTES / 1e9:.0f} GB per dashboard solve: {advice}")


# A dense section integrates SECTION_POINTS mesh periods in one job of the sweep lane. Measured here (2 cores,
# load 10-13, /tmp script timing dashboard.jobs.section): 5000 periods of cnh-28-43 at Ω = 1.7 (1.9e6 RK4
# sub-steps) in 0.1 s, 5e-8 s a sub-step; with the tanh smoothing 3.3e-7 s a sub-step and 2.3e9 sub-steps, about
# 13 min. The bound keeps the slower rate under ~15 s, far inside the lane's 120 s time limit: a job past it is
# refused, naming what to change, instead of killed at the limit.
SECTION_STEP_BUDGET = 40_000_000
SECTION_FIELD = "Dense Poincaré section"


def section_steps(model, speed: float, points: int) -> int:
    """RK4 sub-steps a dense section of ``points`` mesh periods at ``speed`` takes."""
    from solver.options import DEFAULT_OPTIONS, steps_per_period

    o = DEFAULT_OPTIONS
    return int(steps_per_period(model, speed, o)[0]) * o.substeps * int(points)


def check_section_budget(model, speed: float, points: int) -> None:
    """InputError naming the section when it would take more than SECTION_STEP_BUDGET sub-steps."""
    need = section_steps(model, speed, points)
    if need <= SECTION_STEP_BUDGET:
        return
    why = " (the tanh smoothing needs a very fine step)" if model.smoothing is not None else ""
    advice = "switch the smoothing off" if model.smoothing is not None else "raise the speed"
    raise InputError(SECTION_FIELD, f"at Ω = {speed:g} needs about {need:.2g} integration steps{why}, at most "
                                    f"{SECTION_STEP_BUDGET:.2g} per dashboard job: {advice}")
