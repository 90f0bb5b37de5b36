"""Coexisting orbits: where a point solve starts from, and whether it settled where the swept branches did.

A sweep runs each speed from the previous speed's settled state (continuation), so its branches follow one orbit
as far as it exists; a point solve from rest (the static equilibrium) can fall into another basin at the same
speed (Ω = 1.7 of the default preset: period 2 from rest, period 1 on both branches). The "Start from" choice
takes the branch's settled state (z, z') at the nearest swept speed (``SweepResult.final_state``, at a forcing-
period boundary, so it is a valid state at τ = 0) as the point solve's initial state.
"""
from __future__ import annotations

import numpy as np

REST, FORWARD, BACKWARD = "rest", "forward branch", "backward branch"
SAME_AMPLITUDE = 0.02  # × 2b: max and min within this of the branch's are the same orbit (with the same period)


def branch_run(runs, direction: str):
    """The with-error sweep of that direction ("forward"/"backward") among (label, SweepResult, is_reference)."""
    for label, res, ref in runs:
        if not ref and str(res.direction) == direction:
            return res
    return None


def nearest(res, speed: float) -> int | None:
    """The row of the swept speed nearest ``speed``, if it lies within one grid step (else None)."""
    sp = np.asarray(res.speed, float)
    if sp.size == 0:
        return None
    i = int(np.argmin(np.abs(sp - speed)))
    step = float(np.max(np.abs(np.diff(np.sort(sp))))) if sp.size > 1 else 0.0
    return i if abs(sp[i] - speed) <= step + 1e-12 and str(res.status[i]) != "diverged" else None


def start_state(runs, start_from: str, speed: float):
    """(initial state or None, the note saying where it came from). None: start from rest."""
    if start_from == REST:
        return None, ""
    direction = "forward" if start_from == FORWARD else "backward"
    res = branch_run(runs, direction)
    i = None if res is None else nearest(res, speed)
    if i is None:
        return None, f"no {direction} sweep at this speed yet: solved from rest"
    z, v = (float(a) for a in res.final_state[i])
    return (z, v), f"started from the {direction} branch's state at Ω = {float(res.speed[i]):.3f}"


def same_orbit(resp, res, i: int) -> bool:
    period = int(resp.period or 0)
    if period != int(res.period[i]):
        return False
    return abs(resp.max - res.max[i]) <= SAME_AMPLITUDE and abs(resp.min - res.min[i]) <= SAME_AMPLITUDE


def comparison(resp, runs, start_from: str) -> str:
    """A note when the point solve settled on another orbit than the swept branches at that speed (else "")."""
    speed = float(resp.speed)
    others = []
    for direction in ("forward", "backward"):
        res = branch_run(runs, direction)
        i = None if res is None else nearest(res, speed)
        if i is not None and f"{direction} branch" != start_from:
            others.append((direction, res, i))
    if not others:
        return ""
    differ = [d for d, res, i in others if not same_orbit(resp, res, i)]
    if not differ:
        return ""
    where = "from rest" if start_from == REST else f"from the {start_from}"
    which = "the swept branches" if len(differ) == 2 else f"the {differ[0]} branch"
    periods = ", ".join(f"{d} {_period(res.period[i])}" for d, res, i in others if d in differ)
    return (f"{where} this speed settles on another attractor than {which} (coexisting orbits: here "
            f"{_period(resp.period or 0)}, {periods})")


def _period(p) -> str:
    return f"period {int(p)}T" if int(p) else "no period"
