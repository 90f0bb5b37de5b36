"""Glue from the gear geometry (solver.gears.pair.GearPair) and the Case to the error generator's plain numbers."""
from __future__ import annotations

from ..validation import InputError
from .kchart import KChart, kcharts_for_path
from .path import MeshPath


def path_for_pair(pair) -> MeshPath:
    """The :class:`MeshPath` of a GearPair (same conventions: s from T1, roll angles ξ = tan α_y)."""
    try:
        return MeshPath(teeth=(pair.pinion.teeth, pair.gear.teeth), base_radius_m=tuple(pair.base_radii_m),
                        line_of_action_m=pair.line_of_action_m, start_m=pair.path_start_m, end_m=pair.path_end_m,
                        base_pitch_m=pair.base_pitch_m, backlash_m=pair.backlash_loa_m,
                        tip_roll_deg=tuple(pair.tip_roll_deg))
    except AttributeError as err:
        raise InputError("pair", f"must be a solver.gears.pair.GearPair ({err})") from None


def reliefs_for_pair(pair):
    """(pinion relief, gear relief) of a GearPair."""
    return pair.pinion.relief, pair.gear.relief


def kcharts_for_pair(pair, tolerances, *, band: str = "above") -> tuple[KChart, KChart]:
    """The two K-charts of a GearPair for (pinion, gear) tolerances."""
    return kcharts_for_path(path_for_pair(pair), reliefs_for_pair(pair), tolerances, band=band)
