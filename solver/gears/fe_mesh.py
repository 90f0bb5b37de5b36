"""Plane triangle mesh of one whole gear (all teeth, rim, bore) for the finite-element stiffness (fe.py).

The outline is the generated tooth of `outline.tooth_half_profile` (involute above the form circle, trochoid fillet
below) repeated over all z teeth; the bore is a hole. Teeth within `n_side` pitches of tooth 0 (the loaded tooth
and its neighbours) get a fine boundary spacing h (the refinement parameter of the convergence study); the other
teeth, which carry no load, a coarse one. Mesher: Triangle (J. R. Shewchuk) through meshpy, quality meshing
(minimum angle 28°), no Steiner points on the boundary, so the flank vertices placed here stay where they are
and are the load points. Frame: gear centre at the origin, tooth 0 centred on +x, teeth counter-clockwise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import InputError, in_range, integer
from .geometry import Gear
from .outline import tooth_half_profile

MIN_ANGLE_DEG = 28.0


@dataclass(frozen=True)
class GearMesh:
    points_m: np.ndarray  # (2, n) vertex coordinates
    triangles: np.ndarray  # (3, n_t) vertex indices
    flank_vertices: dict  # tooth offset m (−n_side..n_side) -> vertex indices of its + side involute, root to tip
    flank_radii_m: np.ndarray  # radii of those vertices (the same for every refined tooth)
    bore_radius_m: float
    spacing_m: float  # the fine boundary spacing h


def _resample(r: np.ndarray, th: np.ndarray, step_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Points along the polar curve (r, θ) at about `step_m` arc length apart, ends kept."""
    x, y = r * np.cos(th), r * np.sin(th)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    n = max(2, int(math.ceil(arc[-1] / step_m)) + 1)
    t = np.linspace(0.0, arc[-1], n)
    return np.interp(t, arc, r), np.interp(t, arc, th)


def _half_flank(gear: Gear, step_m: float) -> tuple[np.ndarray, np.ndarray, int]:
    """One flank (root circle to tip) resampled: fillet and involute each at ~step; index of the form-circle point."""
    r, th = tooth_half_profile(gear, n_fillet=400, n_involute=400)
    k = int(np.searchsorted(r, gear.form_radius_m - 1e-12))
    rf, tf = _resample(r[:k + 1], th[:k + 1], step_m)
    ri, ti = _resample(r[k:], th[k:], step_m)
    return np.concatenate([rf, ri[1:]]), np.concatenate([tf, ti[1:]]), len(rf) - 1


def _arc(radius: float, a0: float, a1: float, step_m: float, *, endpoint: bool) -> tuple[np.ndarray, np.ndarray]:
    n = max(1, int(math.ceil(abs(a1 - a0) * radius / step_m)))
    a = np.linspace(a0, a1, n + 1 if endpoint else n, endpoint=endpoint)
    return np.full_like(a, radius), a


def gear_mesh(gear: Gear, spacing_m: float, *, n_side: int = 2, coarse_m: float | None = None) -> GearMesh:
    """Mesh of the whole gear: fine boundary spacing `spacing_m` on teeth −n_side..n_side, coarse elsewhere.

    Args:
        spacing_m: h, the boundary spacing on the refined teeth (and the size the interior there is held to).
        n_side: refined teeth on each side of tooth 0.
        coarse_m: spacing on the other teeth and the bore (default: the module / 2).
    """
    import meshpy.triangle as triangle

    m = gear.module_m
    h = in_range("fe.spacing_m", spacing_m, lo=m / 200.0, hi=m / 2.0, unit="m")
    n_side = integer("fe.n_side", n_side, lo=1, hi=max(1, (gear.teeth - 1) // 2))
    coarse = coarse_m if coarse_m is not None else 0.5 * m
    if gear.bore_diameter_m <= 0.0:
        raise InputError("bore_diameter_m", "must be > 0 for the finite-element stiffness (the bore is clamped)")
    z, pitch = gear.teeth, 2.0 * math.pi / gear.teeth
    fine = _half_flank(gear, h)
    rough = _half_flank(gear, coarse)
    rad, ang, flank_local = [], [], {}
    for tooth in range(z):
        offset = tooth if tooth <= z // 2 else tooth - z  # −z/2 < offset ≤ z/2
        refined = abs(offset) <= n_side
        step = h if refined else coarse
        r_half, th_half, k_form = fine if refined else rough
        centre = tooth * pitch
        th_root, th_tip = th_half[0], th_half[-1]
        parts = [
            _arc(gear.root_radius_m, centre - 0.5 * pitch, centre - th_root, step, endpoint=False),  # root land
            (r_half[:-1], centre - th_half[:-1]),  # − side flank, root to tip (its tip corner opens the tip land)
            _arc(gear.tip_radius_m, centre - th_tip, centre + th_tip, step, endpoint=False),  # tip land
            (r_half[::-1], centre + th_half[::-1]),  # + side flank, tip to root
            tuple(x[1:] for x in _arc(gear.root_radius_m, centre + th_root, centre + 0.5 * pitch, step,
                                      endpoint=False)),  # root land (its first point is the flank's last)
        ]
        start = sum(len(a) for a in ang)
        # + side flank vertices: the 4th part, reversed (root to tip); keep the involute ones (form circle and up)
        n_before = sum(len(p[0]) for p in parts[:3])
        plus_idx = start + n_before + np.arange(len(r_half))[::-1]
        if refined:
            flank_local[offset] = plus_idx[k_form:]
        for pr, pa in parts:
            rad.append(np.asarray(pr, dtype=float))
            ang.append(np.asarray(pa, dtype=float))
    rad_all, ang_all = np.concatenate(rad), np.concatenate(ang)
    outer = np.column_stack([rad_all * np.cos(ang_all), rad_all * np.sin(ang_all)])
    n_out = len(outer)
    rb = gear.bore_radius_m
    n_bore = max(24, int(math.ceil(2 * math.pi * rb / coarse)))
    a = np.linspace(0.0, 2 * math.pi, n_bore, endpoint=False)
    bore = np.column_stack([rb * np.cos(a), rb * np.sin(a)])
    pts = np.vstack([outer, bore])
    facets = [(i, (i + 1) % n_out) for i in range(n_out)] + [(n_out + i, n_out + (i + 1) % n_bore)
                                                            for i in range(n_bore)]
    info = triangle.MeshInfo()
    info.set_points(pts)
    info.set_facets(facets)
    info.set_holes([(0.0, 0.0)])
    zone_angle = (n_side + 0.5) * pitch
    zone_r = gear.root_radius_m - 1.5 * m
    fine_area, coarse_area = 0.5 * (2.0 * h) ** 2, 0.5 * m**2

    def refine(vertices, area):
        cx = (vertices[0][0] + vertices[1][0] + vertices[2][0]) / 3.0
        cy = (vertices[0][1] + vertices[1][1] + vertices[2][1]) / 3.0
        near = math.hypot(cx, cy) > zone_r and abs(math.atan2(cy, cx)) < zone_angle
        return area > (fine_area if near else coarse_area)

    mesh = triangle.build(info, refinement_func=refine, min_angle=MIN_ANGLE_DEG, allow_boundary_steiner=False)
    p = np.array(mesh.points, dtype=float).T
    t = np.array(mesh.elements, dtype=np.int64).T
    flank = {k: np.asarray(v, dtype=np.int64) for k, v in flank_local.items()}
    # the vertices kept their numbers (no boundary Steiner points): check the flank ones are where they were put
    if not np.allclose(p[:, flank[0]].T, outer[flank[0]], atol=1e-12 * gear.tip_radius_m):
        raise RuntimeError("the mesher moved the flank vertices")
    return GearMesh(points_m=p, triangles=t, flank_vertices=flank,
                    flank_radii_m=np.hypot(*p[:, flank[0]]), bore_radius_m=rb, spacing_m=h)
