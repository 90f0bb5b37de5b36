"""The path of contact in the plain numbers the error generator needs (no dependency on the geometry module).

Positions s are measured along the line of action from T1, the point where it touches the pinion's base circle,
towards T2 (the gear's). A pair of teeth in contact at s has the pinion roll angle ξ1 = s/r_b1 and the gear roll
angle ξ2 = (T1T2 − s)/r_b2 (radians; in degrees in the API), ξ = tan(α_y) the profile angle's tangent at the
contact radius. Contact runs from A (s_A: the gear's tip circle cuts the line of action; the pinion's lowest point
of contact) to E (s_E: the pinion's tip circle; the gear's lowest point of contact). Consecutive pairs are one base
pitch p_b apart, so A→D (D = A + p_b, the highest point of single contact of the pinion) is one mesh cycle.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..validation import InputError, in_range, integer

MAX_TEETH = 1000


@dataclass(frozen=True)
class MeshPath:
    """Path of contact of a spur pair (SI units). Validated: A before E, contact ratio at least 1."""

    teeth: tuple[int, int]  # Z1 (pinion), Z2 (gear)
    base_radius_m: tuple[float, float]  # r_b1, r_b2
    line_of_action_m: float  # T1T2 = a·sin(α_w)
    start_m: float  # s_A (from T1)
    end_m: float  # s_E (from T1)
    base_pitch_m: float  # p_b = 2π r_b / Z (the same on both gears)
    backlash_m: float  # 2b along the line of action (the normalisation of Tables 3 and 4)
    tip_roll_deg: tuple[float, float] | None = None  # ξ at the tip circles; None = the highest points of contact

    def __post_init__(self):
        z1 = integer("teeth[0]", self.teeth[0], lo=3, hi=MAX_TEETH)
        z2 = integer("teeth[1]", self.teeth[1], lo=3, hi=MAX_TEETH)
        object.__setattr__(self, "teeth", (z1, z2))
        for i in (0, 1):
            in_range(f"base_radius_m[{i}]", self.base_radius_m[i], lo=0.0, lo_open=True, unit="m")
        length = in_range("line_of_action_m", self.line_of_action_m, lo=0.0, lo_open=True, unit="m")
        a = in_range("start_m", self.start_m, lo=0.0, hi=length, unit="m")
        e = in_range("end_m", self.end_m, lo=a, lo_open=True, hi=length, unit="m")
        pb = in_range("base_pitch_m", self.base_pitch_m, lo=0.0, lo_open=True, unit="m")
        in_range("backlash_m", self.backlash_m, lo=0.0, lo_open=True, unit="m")
        if e - a < pb * (1.0 - 1e-9):
            raise InputError("end_m", f"gives a contact ratio (s_E - s_A)/p_b = {(e - a) / pb:.4g}, it must be >= 1")
        if self.tip_roll_deg is not None:
            hi = self.active_roll_deg()
            for i in (0, 1):
                in_range(f"tip_roll_deg[{i}]", self.tip_roll_deg[i], lo=hi[i][1] - 1e-9, hi=90.0, unit="deg")

    @property
    def contact_ratio(self) -> float:
        return (self.end_m - self.start_m) / self.base_pitch_m

    def roll_deg(self, s_m, gear: int):
        """Roll angle ξ (deg) of gear 0 (pinion) or 1 at path positions s (m, scalar or array)."""
        if gear == 0:
            return s_m / self.base_radius_m[0] * (180.0 / math.pi)
        return (self.line_of_action_m - s_m) / self.base_radius_m[1] * (180.0 / math.pi)

    def active_roll_deg(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(lowest, highest) roll angle of contact on each gear's flank: the active profile."""
        p = (self.roll_deg(self.start_m, 0), self.roll_deg(self.end_m, 0))
        g = (self.roll_deg(self.end_m, 1), self.roll_deg(self.start_m, 1))
        return p, g

    def tip_roll(self, gear: int) -> float:
        return self.active_roll_deg()[gear][1] if self.tip_roll_deg is None else float(self.tip_roll_deg[gear])


def path_from_geometry(*, teeth, base_radius_m, center_distance_m, tip_radius_m, backlash_m,
                       form_radius_m=None) -> MeshPath:
    """A :class:`MeshPath` from the basic dimensions of a standard spur pair (no tip rounding).

    Args:
        teeth: (Z1, Z2). base_radius_m: (r_b1, r_b2). center_distance_m: operating centre distance a.
        tip_radius_m: (r_a1, r_a2). backlash_m: 2b on the line of action.
        form_radius_m: (r_F1, r_F2) where each involute starts; contact cannot start below it (None: base circle).
    """
    rb1, rb2 = (in_range(f"base_radius_m[{i}]", r, lo=0.0, lo_open=True) for i, r in enumerate(base_radius_m))
    a = in_range("center_distance_m", center_distance_m, lo=rb1 + rb2, lo_open=True, unit="m")
    ra1, ra2 = tip_radius_m
    in_range("tip_radius_m[0]", ra1, lo=rb1, lo_open=True, unit="m")
    in_range("tip_radius_m[1]", ra2, lo=rb2, lo_open=True, unit="m")
    length = math.sqrt(a * a - (rb1 + rb2) ** 2)
    s_e = math.sqrt(ra1 * ra1 - rb1 * rb1)
    s_a = length - math.sqrt(ra2 * ra2 - rb2 * rb2)
    if form_radius_m is not None:  # contact below the form circle is impossible: it limits the path
        s_a = max(s_a, math.sqrt(max(form_radius_m[0] ** 2 - rb1 * rb1, 0.0)))
        s_e = min(s_e, length - math.sqrt(max(form_radius_m[1] ** 2 - rb2 * rb2, 0.0)))
    z1, z2 = teeth
    return MeshPath(teeth=(z1, z2), base_radius_m=(rb1, rb2), line_of_action_m=length, start_m=s_a, end_m=s_e,
                    base_pitch_m=2 * math.pi * rb1 / z1, backlash_m=backlash_m)
