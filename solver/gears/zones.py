"""Where in a mesh cycle one or two tooth pairs are in contact, and where the relief starts (for the figures).

The pairs sit at s_j = (u + j)·p_b on the line of action (ltca.py), u ∈ [0, 1) the mesh position. Geometrically a
pair is in contact while s_A ≤ s_j ≤ s_E (the path of contact, length ε_α p_b). In units of p_b, with a = s_A/p_b
and e = s_E/p_b, the number of pairs inside at u is floor(e − u) − ceil(a − u) + 1; it changes only where a pair
enters (u ≡ a mod 1) or leaves (u ≡ e mod 1). For 1 < ε_α < 2 two pairs carry the load over ε_α − 1 of the cycle and
one pair over 2 − ε_α. Under load the LTCA may add corner contact just outside A..E (ltca.corner_gap): the loaded
count (`loaded_pairs`) can then exceed the geometric one; both are shown, with their names.
"""
from __future__ import annotations

import math

import numpy as np


def pairs_in_contact(pair, u) -> np.ndarray:
    """Geometric number of pairs on the path A..E at mesh positions u (cycles)."""
    pb = pair.base_pitch_m
    a, e = pair.path_start_m / pb, pair.path_end_m / pb
    u = np.asarray(u, dtype=float)
    return (np.floor(e - u) - np.ceil(a - u) + 1).astype(int)


def contact_zones(pair) -> list[tuple[float, float, int]]:
    """[(u0, u1, pairs)] covering [0, 1): the intervals of constant geometric contact count, in order."""
    pb = pair.base_pitch_m
    cuts = sorted({0.0, 1.0, math.fmod(pair.path_start_m / pb, 1.0) % 1.0, math.fmod(pair.path_end_m / pb, 1.0) % 1.0})
    zones = []
    for u0, u1 in zip(cuts[:-1], cuts[1:]):
        if u1 - u0 <= 1e-15:
            continue
        n = int(pairs_in_contact(pair, 0.5 * (u0 + u1)))
        if zones and zones[-1][2] == n:  # merge neighbours split only by the cut at 0
            zones[-1] = (zones[-1][0], u1, n)
        else:
            zones.append((u0, u1, n))
    return zones


def zone_fraction(pair, count: int) -> float:
    """Share of the mesh cycle with exactly `count` pairs on the path."""
    return float(sum(u1 - u0 for u0, u1, n in contact_zones(pair) if n == count))


def loaded_pairs(load_share: np.ndarray, threshold: float = 1e-9) -> np.ndarray:
    """Pairs that carry load at each LTCA position (share > threshold), corner contact included."""
    return (np.asarray(load_share) > threshold).sum(axis=1)


def _cycle_position(pair, s_m: float) -> float:
    return (s_m / pair.base_pitch_m) % 1.0


def relief_marks(pair) -> list[tuple[float, str]]:
    """[(u, label)]: mesh positions where a pair's contact point reaches a relief start (tip or root, each gear).

    Pinion roll ξ1 ↔ s = r_b1 ξ1; gear roll ξ2 ↔ s = T1T2 − r_b2 ξ2 (pair.GearPair.roll_deg inverted).
    """
    out = []
    for which, gear in enumerate((pair.pinion, pair.gear)):
        name = ("pinion", "gear")[which]
        r = gear.relief

        def s_of(roll_deg):
            xi = math.radians(roll_deg)
            return gear.base_radius_m * xi if which == 0 else pair.line_of_action_m - gear.base_radius_m * xi

        if r.tip_magnitude_m > 0:
            out.append((_cycle_position(pair, s_of(r.tip_start_roll_deg)), f"{name} tip relief start"))
        if r.root_magnitude_m > 0:
            out.append((_cycle_position(pair, s_of(r.root_start_roll_deg)), f"{name} root relief start"))
    return out


def roll_angle_deg(pair, u) -> np.ndarray:
    """Pinion rotation over the mesh cycle (deg) at mesh position u: θ1 = u p_b / r_b1 = u · 360°/Z1."""
    return np.asarray(u, dtype=float) * pair.base_pitch_m / pair.pinion.base_radius_m * 180.0 / math.pi
