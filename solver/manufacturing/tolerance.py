"""Profile tolerance of one gear: what its K-chart allows (Table 1: involute 0.008 mm, relief 0.020 mm).

The relief itself (design modification) is :class:`solver.gears.relief.Relief`; this holds only the allowances.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..validation import in_range


@dataclass(frozen=True)
class GearTolerance:
    involute_tolerance_m: float  # Δ_i: band width on the involute segment (m)
    relief_tolerance_m: float  # Δ_t: band width on the tip- and root-relief segments (m)

    def __post_init__(self):
        in_range("tolerance.involute_tolerance_m", self.involute_tolerance_m, lo=0.0, lo_open=True, hi=1e-3, unit="m")
        in_range("tolerance.relief_tolerance_m", self.relief_tolerance_m, lo=0.0, lo_open=True, hi=1e-3, unit="m")
