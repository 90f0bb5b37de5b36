"""The K-chart of one gear's flank (Fig. 3 of the paper): what profile the quality inspection accepts.

Along the active profile (roll angle ξ from the lowest to the highest point of contact) the chart has up to three
segments: the root-relief segment [ξ_r,e, ξ_r,s] and the tip-relief segment [ξ_t,s, tip] with tolerance Δ_t, and the
involute segment between them with tolerance Δ_i. Deviations are measured along the line of action, positive =
lack of material. The design relief (Relief.amount_m) is the nominal curve; the band of allowed profiles around it
is placed by `band` (see BANDS). The abscissa the paper plots is the normalised roll angle φ_n = 360 ξ/φ_p, φ_p the
roll-angle span of the active profile (lowest to highest point of contact).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..gears.relief import Relief
from ..validation import InputError, in_range
from .tolerance import GearTolerance

# Where the band lies relative to the design (nominal, relieved) profile.
#  "above":   lower curve = design profile, upper = design + Δ. The paper's rule "at least one point on the lower
#             allowance curve, to avoid the superposition of spacing errors" only makes sense if the lower curve is
#             the reference flank: a profile whose every point had extra lack of material would carry a thickness
#             (spacing) offset. Default.
#  "centred": design ± Δ/2, the symmetric reading of a tolerance band (ISO 1328 style).
BANDS = ("above", "centred")

INVOLUTE, TIP_RELIEF, ROOT_RELIEF = 0, 1, 2


@dataclass(frozen=True)
class KChart:
    """K-chart of one gear. Roll angles ξ in degrees (ξ = tan α_y · 180/π), deviations in metres.

    Validated: the active profile is ordered; relief start angles lie inside the active profile
    (root start ≤ tip start); the root-relief end may lie below the lowest point of contact (Table 1: it does on
    both gears), the chart then starts at the lowest point of contact.
    """

    relief: Relief
    tolerance: GearTolerance
    low_roll_deg: float  # lowest point of contact on this flank
    high_roll_deg: float  # highest point of contact
    tip_roll_deg: float | None = None  # ξ at the tip circle (relief reaches its magnitude there); None = high_roll
    band: str = "above"
    name: str = "gear"  # used in error messages: "pinion", "gear"

    def __post_init__(self):
        n = self.name
        if not isinstance(self.relief, Relief):
            raise InputError(f"{n}.relief", f"must be a Relief, got {type(self.relief).__name__}")
        if not isinstance(self.tolerance, GearTolerance):
            raise InputError(f"{n}.tolerance", f"must be a GearTolerance, got {type(self.tolerance).__name__}")
        lo = in_range(f"{n}.low_roll_deg", self.low_roll_deg, lo=0.0, hi=90.0, unit="deg")
        hi = in_range(f"{n}.high_roll_deg", self.high_roll_deg, lo=lo, lo_open=True, hi=90.0, unit="deg")
        if self.tip_roll_deg is not None:
            in_range(f"{n}.tip_roll_deg", self.tip_roll_deg, lo=hi - 1e-9, hi=90.0, unit="deg")
        if self.band not in BANDS:
            raise InputError(f"{n}.band", f"must be one of {BANDS}, got {self.band!r}")
        r = self.relief
        if r.tip_magnitude_m > 0:
            in_range(f"{n}.relief.tip_start_roll_deg", r.tip_start_roll_deg, lo=lo, lo_open=True, hi=hi, hi_open=True,
                     unit="deg (inside the active profile)")
        if r.root_magnitude_m > 0:
            in_range(f"{n}.relief.root_start_roll_deg", r.root_start_roll_deg, lo=lo, lo_open=True, hi=hi,
                     hi_open=True, unit="deg (inside the active profile)")
            if r.tip_magnitude_m > 0 and r.root_start_roll_deg > r.tip_start_roll_deg:
                raise InputError(f"{n}.relief.root_start_roll_deg",
                                 f"must be <= tip_start_roll_deg ({r.tip_start_roll_deg:g} deg), "
                                 f"got {r.root_start_roll_deg:g} deg")

    # --- the chart ---
    @property
    def tip(self) -> float:
        return self.high_roll_deg if self.tip_roll_deg is None else self.tip_roll_deg

    @property
    def span_deg(self) -> float:
        """φ_p: roll-angle span of the active profile."""
        return self.high_roll_deg - self.low_roll_deg

    def normalised_roll(self, roll_deg):
        """φ_n = 360 ξ/φ_p (the paper's abscissa)."""
        return 360.0 * np.asarray(roll_deg, dtype=float) / self.span_deg

    def segment(self, roll_deg) -> np.ndarray:
        """Segment code at each ξ: INVOLUTE, TIP_RELIEF or ROOT_RELIEF."""
        xi = np.asarray(roll_deg, dtype=float)
        out = np.full(xi.shape, INVOLUTE, dtype=np.int8)
        r = self.relief
        if r.tip_magnitude_m > 0:
            out[xi >= r.tip_start_roll_deg] = TIP_RELIEF
        if r.root_magnitude_m > 0:
            out[xi <= r.root_start_roll_deg] = ROOT_RELIEF
        return out

    def band_width_m(self, roll_deg) -> np.ndarray:
        """Δ(ξ): Δ_i on the involute segment, Δ_t on the relief segments."""
        seg = self.segment(roll_deg)
        return np.where(seg == INVOLUTE, self.tolerance.involute_tolerance_m, self.tolerance.relief_tolerance_m)

    def design_m(self, roll_deg) -> np.ndarray:
        """The nominal (relieved) profile: relief amount, lack of material (m)."""
        return self.relief.amount_m(roll_deg, self.tip)

    def lower_m(self, roll_deg) -> np.ndarray:
        """Lower allowance curve (least lack of material allowed)."""
        d, w = self.design_m(roll_deg), self.band_width_m(roll_deg)
        return d if self.band == "above" else d - 0.5 * w

    def upper_m(self, roll_deg) -> np.ndarray:
        """Upper allowance curve (most lack of material allowed)."""
        return self.lower_m(roll_deg) + self.band_width_m(roll_deg)

    def curves(self, points: int = 400) -> dict:
        """The chart sampled over the active profile, for plots: roll_deg, phi_n, design, lower, upper (m)."""
        xi = np.linspace(self.low_roll_deg, self.high_roll_deg, points)
        return {"roll_deg": xi, "phi_n": self.normalised_roll(xi), "design_m": self.design_m(xi),
                "lower_m": self.lower_m(xi), "upper_m": self.upper_m(xi)}


def kcharts_for_path(path, reliefs, tolerances, *, band: str = "above") -> tuple[KChart, KChart]:
    """The two K-charts of a pair from its :class:`~solver.manufacturing.path.MeshPath`.

    Args:
        path: MeshPath (active profile roll angles come from it).
        reliefs: (Relief of the pinion, Relief of the gear).
        tolerances: (GearTolerance of the pinion, of the gear).
    """
    active = path.active_roll_deg()
    return tuple(KChart(relief=reliefs[i], tolerance=tolerances[i], low_roll_deg=active[i][0],
                        high_roll_deg=active[i][1], tip_roll_deg=path.tip_roll(i), band=band,
                        name=("pinion", "gear")[i]) for i in (0, 1))
