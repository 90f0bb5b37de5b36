"""Tip and root relief of one gear's flank (the design profile modification of Table 1 and Fig. 3).

Shared by the tooth contact analysis (initial separations, solver.gears) and the K-chart (solver.manufacturing).
Roll angles are ξ = tan(α_y) in degrees, α_y the profile angle at the radius r_y: ξ = sqrt(r_y²/r_b² − 1)·180/π.
Relief is a lack of material measured along the line of action (m), zero on the unmodified involute.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import InputError, in_range

KINDS = ("linear", "parabolic")


@dataclass(frozen=True)
class Relief:
    """Profile modification of one gear. Magnitudes 0 mean an unmodified flank."""

    kind: str = "linear"  # "linear" or "parabolic" variation of the relief along the roll angle
    tip_start_roll_deg: float = 0.0  # ξ where tip relief begins (towards the tip)
    tip_magnitude_m: float = 0.0  # relief at the tip (m)
    root_start_roll_deg: float = 0.0  # ξ where root relief begins (towards the root)
    root_end_roll_deg: float = 0.0  # ξ where the root relief reaches its magnitude
    root_magnitude_m: float = 0.0  # relief at root_end_roll_deg (m)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InputError("relief.kind", f"must be one of {KINDS}, got {self.kind!r}")
        for name in ("tip_magnitude_m", "root_magnitude_m"):
            in_range(f"relief.{name}", getattr(self, name), lo=0.0, unit="m")
        for name in ("tip_start_roll_deg", "root_start_roll_deg", "root_end_roll_deg"):
            in_range(f"relief.{name}", getattr(self, name), lo=0.0, hi=90.0, unit="deg")
        if self.root_magnitude_m > 0 and not self.root_end_roll_deg < self.root_start_roll_deg:
            raise InputError("relief.root_end_roll_deg",
                             f"must be below root_start_roll_deg ({self.root_start_roll_deg:g} deg), "
                             f"got {self.root_end_roll_deg:g} deg")

    @property
    def is_modified(self) -> bool:
        return self.tip_magnitude_m > 0 or self.root_magnitude_m > 0

    def amount_m(self, roll_deg: np.ndarray, tip_roll_deg: float) -> np.ndarray:
        """Relief (m, lack of material) at roll angles ξ (deg); `tip_roll_deg` is ξ at the tip circle.

        Linear: grows in proportion to the distance from the start roll angle; parabolic: with its square.
        Beyond root_end_roll_deg the root relief is held at its magnitude (the chart ends there).
        """
        xi = np.asarray(roll_deg, dtype=float)
        p = 1.0 if self.kind == "linear" else 2.0
        out = np.zeros_like(xi)
        if self.tip_magnitude_m > 0 and tip_roll_deg > self.tip_start_roll_deg:
            u = np.clip((xi - self.tip_start_roll_deg) / (tip_roll_deg - self.tip_start_roll_deg), 0.0, None)
            out += self.tip_magnitude_m * u**p
        if self.root_magnitude_m > 0:
            u = np.clip((self.root_start_roll_deg - xi) / (self.root_start_roll_deg - self.root_end_roll_deg), 0.0, 1.0)
            out += self.root_magnitude_m * u**p
        return out
