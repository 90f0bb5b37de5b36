"""Contact intervals and the contact readout of a point solve, on the variable contact is decided on.

The teeth touch on the drive flank while z̄ = x̄ − ē ≥ ½, lose contact for −½ < z̄ < ½ and hit the back flank for
z̄ ≤ −½ (the dead zone of half-width ½). The solver records the state per sample (``Response.contact``: +1, 0, −1)
and the exact time fractions (``Response.contact_fraction``: drive, free, back). Here the sampled state becomes
intervals on the time axis; each edge is placed where z̄ crosses ±½ by linear interpolation between the two
samples, so the shaded length agrees with the solver's fraction to O(h²) rather than one sample (1 % at 96
samples a period).
"""
from __future__ import annotations

import numpy as np

FREE, BACK = 0, -1


def _edge(t: np.ndarray, z: np.ndarray, i: int, level: float) -> float:
    """The time between samples i−1 and i where z crosses ``level`` (the midpoint if z does not cross it)."""
    z0, z1 = z[i - 1], z[i]
    if (z0 - level) * (z1 - level) <= 0 and z1 != z0:
        return float(t[i - 1] + (level - z0) / (z1 - z0) * (t[i] - t[i - 1]))
    return float(0.5 * (t[i - 1] + t[i]))  # the smoothed model: the flag and z̄ need not cross together


def intervals(t, z, contact, state: int) -> list[tuple[float, float]]:
    """[(t0, t1)] where ``contact == state`` (FREE or BACK), clipped to [t[0], t[-1]]."""
    t, z, c = np.asarray(t, float), np.asarray(z, float), np.asarray(contact)
    if len(c) == 0:
        return []
    inside = c == state
    change = np.flatnonzero(np.diff(inside.astype(np.int8))) + 1
    level = 0.5 if state == FREE else -0.5
    out, start = [], (float(t[0]) if inside[0] else None)
    for i in change:
        if inside[i]:  # entering: from drive (z crosses +½) or, for FREE, up from the back flank (−½)
            lvl = level if state == BACK or c[i - 1] == 1 else -0.5
            start = _edge(t, z, i, lvl)
        else:  # leaving: to drive (+½) or, for FREE, down to the back flank (−½)
            lvl = level if state == BACK or c[i] == 1 else -0.5
            out.append((start, _edge(t, z, i, lvl)))
            start = None
    if start is not None:
        out.append((start, float(t[-1])))
    return out


def fraction(spans: list[tuple[float, float]], t0: float, t1: float) -> float:
    """The part of [t0, t1] the spans cover."""
    return sum(b - a for a, b in spans) / (t1 - t0) if t1 > t0 else 0.0


NOT_DATA = ("diverged", "unbounded", "beyond_validity")  # a point solve's statuses that are not data


def readout(resp, period: str) -> str:
    """"contact lost 32 % of the time · no backside impact · period 1T", from the solver's contact record; for a
    response that grows without bound, that (its contact record is not data)."""
    if str(getattr(resp, "status", "")) in NOT_DATA:
        return f"Ω = {float(resp.speed):.3f}: {str(resp.status).replace('_', ' ')}: {resp.message}"
    drive, free, back = (float(v) for v in np.asarray(resp.contact_fraction, float))
    # "lost": neither flank touches (the free flight); the back flank's share is named on its own
    lost = "teeth always in contact" if free == 0 else f"contact lost {_pct(free)} of the time"
    side = "no backside impact" if back == 0 else f"backside impact {_pct(back)} of the time"
    return f"{lost} · {side} · {period}"


def _pct(f: float) -> str:
    """Whole percent, but never "0 %" for a short event that did happen."""
    return f"{100 * f:.0f} %" if f >= 0.005 else f"{100 * f:.1g} %"
