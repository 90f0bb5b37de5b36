"""ISO 1328-1 profile tolerances from an accuracy grade (1995 and 2013 editions), in metres.

Formulas (µm, module m_n and reference diameter d in mm) as in the project's reading notes:
  1995, grade Q = 0…12: the grade-5 value times 2^((Q−5)/2), with m and d replaced by the geometric mean of the
        limits of the range they fall in (d: 5/20/50/125/280/560/1000/1600/2500/4000/6000/8000/10000 mm;
        m: 0.5/2/3.5/6/10/16/25/40/70 mm; each range includes its upper
        limit):
        F_α = 3.2√m + 0.22√d + 0.7;  f_fα = 2.5√m + 0.17√d + 0.5;  f_Hα = 2√m + 0.14√d + 0.5;
        rounded: above 10 µm to 1 µm, 5–10 µm to 0.5 µm, below 5 µm to 0.1 µm.
  2013, class A = 1…11, with the actual m and d: f_Hα = (0.4 m + 0.001 d + 4)·√2^(A−5);
        f_fα = (0.55 m + 5)·√2^(A−5); F_α = √(f_Hα² + f_fα²). Rounded (an assumption, the notes do not confirm the
        2013 rule): 10 µm and above to 1 µm, below to 0.1 µm.
The paper's involute tolerance is the total profile deviation F_α (Table 1: 0.008 mm = grade 5 of the 1995 edition
for the pinion, m = 3 mm, d = 84 mm); the relief tolerances are not in ISO 1328 and stay inputs.
"""
from __future__ import annotations

import bisect
import math

from ..validation import InputError, in_range, integer

EDITIONS = {1995: (0, 12), 2013: (1, 11)}
QUANTITIES = ("F_alpha", "f_f_alpha", "f_H_alpha")
_D_LIMITS_MM = (5, 20, 50, 125, 280, 560, 1000, 1600, 2500, 4000, 6000, 8000, 10000)
_M_LIMITS_MM = (0.5, 2, 3.5, 6, 10, 16, 25, 40, 70)
_2013_D_MM = (5.0, 15000.0)
_2013_M_MM = (0.5, 70.0)


def grade_range(edition: int) -> tuple[int, int]:
    """(lowest, highest) grade of an edition."""
    if edition not in EDITIONS:
        raise InputError("edition", f"must be one of {sorted(EDITIONS)}, got {edition!r}")
    return EDITIONS[edition]


def _range_mean(field: str, value: float, limits) -> float:
    """Geometric mean of the limits of the (lower, upper] range holding value (the first range includes its lower)."""
    v = in_range(field, value, lo=limits[0], hi=limits[-1], unit="mm")
    i = max(bisect.bisect_left(limits, v), 1)
    return math.sqrt(limits[i - 1] * limits[i])


def _round_1995(um: float) -> float:
    step = 1.0 if um > 10 else (0.5 if um >= 5 else 0.1)
    return round(um / step) * step


def _round_2013(um: float) -> float:
    step = 1.0 if um >= 10 else 0.1
    return round(um / step) * step


def profile_tolerance_um(grade: int, module_mm: float, diameter_mm: float, *, edition: int = 1995,
                         quantity: str = "F_alpha", rounded: bool = True) -> float:
    """A profile tolerance (µm) of ISO 1328-1.

    Args:
        grade: accuracy grade (1995: 0…12; 2013: 1…11).
        module_mm: normal module. diameter_mm: reference diameter d = m·z.
        edition: 1995 or 2013. quantity: "F_alpha" (total), "f_f_alpha" (form), "f_H_alpha" (slope).
        rounded: apply the edition's rounding.
    """
    lo, hi = grade_range(edition)
    grade = integer("grade", grade, lo=lo, hi=hi)
    if quantity not in QUANTITIES:
        raise InputError("quantity", f"must be one of {QUANTITIES}, got {quantity!r}")
    if edition == 1995:
        m = _range_mean("module_mm", module_mm, _M_LIMITS_MM)
        d = _range_mean("diameter_mm", diameter_mm, _D_LIMITS_MM)
        base = {"F_alpha": 3.2 * math.sqrt(m) + 0.22 * math.sqrt(d) + 0.7,
                "f_f_alpha": 2.5 * math.sqrt(m) + 0.17 * math.sqrt(d) + 0.5,
                "f_H_alpha": 2.0 * math.sqrt(m) + 0.14 * math.sqrt(d) + 0.5}[quantity]
        value = base * 2.0 ** ((grade - 5) / 2.0)
        return _round_1995(value) if rounded else value
    m = in_range("module_mm", module_mm, lo=_2013_M_MM[0], hi=_2013_M_MM[1], unit="mm")
    d = in_range("diameter_mm", diameter_mm, lo=_2013_D_MM[0], hi=_2013_D_MM[1], unit="mm")
    step = math.sqrt(2.0) ** (grade - 5)
    f_h = (0.4 * m + 0.001 * d + 4.0) * step
    f_f = (0.55 * m + 5.0) * step
    value = {"F_alpha": math.hypot(f_h, f_f), "f_f_alpha": f_f, "f_H_alpha": f_h}[quantity]
    return _round_2013(value) if rounded else value


def involute_tolerance_m(grade: int, module_mm: float, diameter_mm: float, edition: int = 1995, *,
                         quantity: str = "F_alpha") -> float:
    """The K-chart's involute tolerance Δ_i (m) for an accuracy grade: F_α by default (see module docstring)."""
    return profile_tolerance_um(grade, module_mm, diameter_mm, edition=edition, quantity=quantity) * 1e-6
