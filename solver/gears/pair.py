"""Two involute spur gears in mesh: centre distance and backlash, the path of contact, contact ratio, roll angles.

The conventions (path coordinate s from T1, roll angles, A and E) are those of solver/gears/geometry.py.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from ..validation import InputError, in_range
from .geometry import Gear, inv, inv_inverse


def _ratio_check(name: str, pinion: Gear, gear: Gear):
    for attr in ("module_m", "pressure_angle_deg"):
        if not math.isclose(getattr(pinion, attr), getattr(gear, attr), rel_tol=1e-9):
            raise InputError(f"{name}.{attr}", f"must be the same on pinion and gear (spur pair), got "
                             f"{getattr(pinion, attr):g} and {getattr(gear, attr):g}")


@dataclass(frozen=True)
class GearPair:
    """A pinion (driver) and gear in mesh. Give the centre distance, or the backlash 2b to solve it from."""

    pinion: Gear
    gear: Gear
    centre_distance_m: float | None = None  # operating centre distance a
    backlash_m: float | None = None  # 2b along the line of action; the centre distance is solved from it

    def __post_init__(self):
        for name in ("pinion", "gear"):
            if not isinstance(getattr(self, name), Gear):
                raise InputError(name, f"must be a Gear, got {type(getattr(self, name)).__name__}")
        _ratio_check("gear", self.pinion, self.gear)
        if (self.centre_distance_m is None) == (self.backlash_m is None):
            raise InputError("centre_distance_m", "or backlash_m must be given, exactly one of them")
        rb = self.pinion.base_radius_m + self.gear.base_radius_m
        if self.centre_distance_m is not None:
            in_range("centre_distance_m", self.centre_distance_m, lo=rb, lo_open=True, unit="m")
        else:
            in_range("backlash_m", self.backlash_m, lo=0.0, hi=self.pinion.base_pitch_m, unit="m")
        a = self.a_m
        if self._backlash_at(a) < -self.backlash_tolerance_m:
            raise InputError("centre_distance_m", f"too small: the teeth overlap (backlash on the line of action "
                             f"{self.backlash_loa_m * 1e3:.4g} mm < 0) at a = {a * 1e3:.6g} mm")
        clearance = a - self.pinion.tip_radius_m - self.gear.root_radius_m
        clearance2 = a - self.gear.tip_radius_m - self.pinion.root_radius_m
        for which, c in (("pinion", clearance), ("gear", clearance2)):
            if c <= 0:
                raise InputError(f"{which}.tip_diameter_m", f"too large: the tip circle reaches the mating root "
                                 f"circle (radial clearance {c * 1e3:.4g} mm) at a = {a * 1e3:.6g} mm")
        if self.path_start_m < self.pinion_form_roll_m - 1e-12:
            raise InputError("gear.tip_diameter_m", f"interferes with the pinion's fillet: contact would start at "
                             f"roll angle {math.degrees(self.path_start_m / self.pinion.base_radius_m):.4g} deg, "
                             f"below the pinion's form circle ({self.pinion.form_roll_deg:.4g} deg)")
        if self.line_of_action_m - self.path_end_m < self.gear_form_roll_m - 1e-12:
            raise InputError("pinion.tip_diameter_m", f"interferes with the gear's fillet: contact would end at "
                             f"gear roll angle {math.degrees((self.line_of_action_m - self.path_end_m) / self.gear.base_radius_m):.4g} "
                             f"deg, below the gear's form circle ({self.gear.form_roll_deg:.4g} deg)")
        if self.contact_ratio < 1.0:
            raise InputError("contact_ratio", f"must be >= 1 for continuous transmission, got "
                             f"{self.contact_ratio:.4g} (tip diameters or centre distance)")

    # --- centre distance and backlash ---
    def _backlash_at(self, a: float) -> float:
        p, g = self.pinion, self.gear
        aw = math.acos((p.base_radius_m + g.base_radius_m) / a)
        # j_n = p_b − s_b1 − s_b2 + 2(r_b1 + r_b2) inv α_w   (s_b = 2 r_b · base half angle)
        return (p.base_pitch_m - 2 * p.base_radius_m * p.base_half_angle - 2 * g.base_radius_m * g.base_half_angle
                + 2 * (p.base_radius_m + g.base_radius_m) * inv(aw))

    @cached_property
    def a_m(self) -> float:
        """The operating centre distance (given, or solved from the backlash 2b)."""
        if self.centre_distance_m is not None:
            return float(self.centre_distance_m)
        p, g = self.pinion, self.gear
        rb = p.base_radius_m + g.base_radius_m
        target = self.backlash_m
        # j_n(a) = const + 2 rb inv(acos(rb/a)) is increasing in a: invert inv() directly.
        const = p.base_pitch_m - 2 * p.base_radius_m * p.base_half_angle - 2 * g.base_radius_m * g.base_half_angle
        value = (target - const) / (2 * rb)
        if value <= 0:
            raise InputError("backlash_m", f"too small for these tooth thicknesses: {target * 1e3:.4g} mm needs "
                             f"the base circles to overlap")
        return rb / math.cos(inv_inverse(value))

    @property
    def operating_pressure_angle_rad(self) -> float:
        return math.acos((self.pinion.base_radius_m + self.gear.base_radius_m) / self.a_m)

    @property
    def operating_pressure_angle_deg(self) -> float:
        return math.degrees(self.operating_pressure_angle_rad)

    @property
    def backlash_tolerance_m(self) -> float:
        """Round-off allowance on 2b: the backlash formula subtracts lengths of the order of the base pitch, so a
        zero-backlash pair (backlash_m = 0, or an unshifted pair at its standard centre distance) evaluates to
        ±1e-15 m; 1e-9 of the module is far below any manufactured clearance and far above that round-off."""
        return 1e-9 * self.pinion.module_m

    @property
    def backlash_loa_m(self) -> float:
        """2b: the normal backlash, the gap between the coast flanks along the line of action (m); a value within
        the round-off allowance (backlash_tolerance_m) of zero is zero."""
        value = self._backlash_at(self.a_m)
        return 0.0 if abs(value) <= self.backlash_tolerance_m else value

    @property
    def circular_backlash_m(self) -> float:
        """Circumferential backlash on the operating pitch circle: 2b / cos α_w."""
        return self.backlash_loa_m / math.cos(self.operating_pressure_angle_rad)

    # --- path of contact ---
    @property
    def base_radii_m(self) -> tuple[float, float]:
        return (self.pinion.base_radius_m, self.gear.base_radius_m)

    @property
    def base_pitch_m(self) -> float:
        return self.pinion.base_pitch_m

    @property
    def line_of_action_m(self) -> float:
        """T1T2 = a sin α_w."""
        return self.a_m * math.sin(self.operating_pressure_angle_rad)

    @property
    def path_start_m(self) -> float:
        """s_A: the gear tip circle on the line of action (from T1)."""
        g = self.gear
        return self.line_of_action_m - math.sqrt(g.tip_radius_m**2 - g.base_radius_m**2)

    @property
    def path_end_m(self) -> float:
        """s_E: the pinion tip circle on the line of action (from T1)."""
        p = self.pinion
        return math.sqrt(p.tip_radius_m**2 - p.base_radius_m**2)

    @property
    def pitch_point_m(self) -> float:
        return self.pinion.base_radius_m * math.tan(self.operating_pressure_angle_rad)

    @property
    def pinion_form_roll_m(self) -> float:
        p = self.pinion
        return math.sqrt(max(p.form_radius_m**2 - p.base_radius_m**2, 0.0))

    @property
    def gear_form_roll_m(self) -> float:
        g = self.gear
        return math.sqrt(max(g.form_radius_m**2 - g.base_radius_m**2, 0.0))

    @property
    def path_length_m(self) -> float:
        return self.path_end_m - self.path_start_m

    @property
    def contact_ratio(self) -> float:
        return self.path_length_m / self.base_pitch_m

    def roll_deg(self, s_m, which: int):
        """Roll angle ξ (deg) of the pinion (which=0) or the gear (1) at path positions s (m)."""
        if which == 0:
            return s_m / self.pinion.base_radius_m * (180.0 / math.pi)
        return (self.line_of_action_m - s_m) / self.gear.base_radius_m * (180.0 / math.pi)

    @property
    def sap_roll_deg(self) -> tuple[float, float]:
        """Start of active profile (lowest contact) on (pinion, gear), roll angle in degrees."""
        return (self.roll_deg(self.path_start_m, 0), self.roll_deg(self.path_end_m, 1))

    @property
    def eap_roll_deg(self) -> tuple[float, float]:
        """End of active profile (highest contact) on (pinion, gear), roll angle in degrees."""
        return (self.roll_deg(self.path_end_m, 0), self.roll_deg(self.path_start_m, 1))

    @property
    def tip_roll_deg(self) -> tuple[float, float]:
        return (self.pinion.tip_roll_deg, self.gear.tip_roll_deg)

    @property
    def ratio(self) -> float:
        """Transmission ratio z1/z2 (Table 1's 0.65)."""
        return self.pinion.teeth / self.gear.teeth

    def summary(self) -> dict:
        """The derived quantities a gear engineer checks first (SI units)."""
        return {
            "centre_distance_m": self.a_m, "operating_pressure_angle_deg": self.operating_pressure_angle_deg,
            "base_radii_m": list(self.base_radii_m), "base_pitch_m": self.base_pitch_m,
            "line_of_action_m": self.line_of_action_m, "path_start_m": self.path_start_m,
            "path_end_m": self.path_end_m, "contact_ratio": self.contact_ratio, "backlash_loa_m": self.backlash_loa_m,
            "circular_backlash_m": self.circular_backlash_m, "sap_roll_deg": list(self.sap_roll_deg),
            "eap_roll_deg": list(self.eap_roll_deg), "tip_roll_deg": list(self.tip_roll_deg),
            "form_roll_deg": [self.pinion.form_roll_deg, self.gear.form_roll_deg],
        }
