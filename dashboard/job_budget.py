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
