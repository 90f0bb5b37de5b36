"""Loaded tooth contact analysis (LTCA) of a spur pair, quasi-static, rigid bodies plus tooth compliances.

At mesh position u (fraction of a base pitch; u = 0 when a pinion flank crosses T1) the pairs j sit at
s_j = (u + j)·p_b along the line of action. Each has a compliance d_j(F) (compliance.PairCompliance) and an initial
separation e_j: the relief of both flanks at their contact points plus, outside the path A..E, the exact rigid gap
between the mating tip corner and the flank it meets ("corner contact"). For an approach δ (the static transmission
error along the line of action) pair j carries F_j with d_j(F_j) = max(δ − e_j, 0); δ solves Σ F_j = F.
The global body torsion (compliance.py, "coupled") adds F·λ_t in series: STE = δ + F λ_t.

Geometry-only work (positions, compliances, separations) is tabulated once in :class:`MeshTable`; `solve` then costs
a few vectorised Newton iterations per torque.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import InputError, in_range, integer
from .compliance import pair_compliance, torsion_compliance
from .pair import GearPair


# Weber's and Hertz's line-contact formulas hold for a contact band narrow against the tooth thickness.
MAX_HALF_WIDTH_RATIO = 0.5


def _u(angle):
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def _t(angle):
    return np.stack([-np.sin(angle), np.cos(angle)], axis=-1)


def _inv_of_radius(rb: float, rho: np.ndarray) -> np.ndarray:
    a = np.arccos(np.clip(rb / rho, -1.0, 1.0))
    return np.tan(a) - a


def corner_gap(pair: GearPair, s_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rigid gap (m, along the line of action) of a pair whose conjugate position s lies outside the path A..E.

    Frame: pinion centre O1 at the origin, line of action y = −r_b1 from T1 = (0, −r_b1) towards +x, gear centre
    O2 = (T1T2, −r_b1 − r_b2). Every flank of the drive side is an involute of the family that crosses the line of
    action at one position; a point Q lies on the flank of the mating gear that crosses at s_Q(Q). The gap is the
    distance along the line of action the mating flank must still travel to reach the tip corner: |s_Q − s|.

    Returns:
        (gap_m, receiving_roll_deg, receiving_radius_m): 0 / NaN inside the path; the receiving flank is the gear's
        beyond E (the pinion tip corner touches it) and the pinion's before A.
    """
    s = np.asarray(s_m, dtype=float)
    p, g = pair.pinion, pair.gear
    rb1, rb2, L = p.base_radius_m, g.base_radius_m, pair.line_of_action_m
    o2 = np.array([L, -rb1 - rb2])
    gap = np.zeros_like(s)
    roll = np.full_like(s, np.nan)
    rad = np.full_like(s, np.nan)
    # beyond E: the pinion flank crossing the line at s ends at its tip corner (roll ξ_a1 = s_E/r_b1)
    hi = s > pair.path_end_m
    if np.any(hi):
        xa = pair.path_end_m / rb1
        beta = -0.5 * math.pi + s[hi] / rb1
        k = rb1 * (_u(beta - xa) + xa * _t(beta - xa))
        q = k - o2
        rho = np.hypot(q[:, 0], q[:, 1])
        chi = np.arctan2(q[:, 1], q[:, 0])
        s_q = L - rb2 * (chi + _inv_of_radius(rb2, rho) - 0.5 * math.pi)
        gap[hi] = np.abs(s_q - s[hi])
        rad[hi] = rho
        roll[hi] = np.degrees(np.sqrt(np.maximum(rho**2 / rb2**2 - 1.0, 0.0)))
    lo = s < pair.path_start_m
    if np.any(lo):
        xa = (L - pair.path_start_m) / rb2
        beta2 = 0.5 * math.pi + (L - s[lo]) / rb2
        k = o2 + rb2 * (_u(beta2 - xa) + xa * _t(beta2 - xa))
        rho = np.hypot(k[:, 0], k[:, 1])
        chi = np.arctan2(k[:, 1], k[:, 0])
        s_q = rb1 * (chi + _inv_of_radius(rb1, rho) + 0.5 * math.pi)
        gap[lo] = np.abs(s_q - s[lo])
        rad[lo] = rho
        roll[lo] = np.degrees(np.sqrt(np.maximum(rho**2 / rb1**2 - 1.0, 0.0)))
    return gap, roll, rad


def separations(pair: GearPair, s_m: np.ndarray, *, corner_contact: bool = True) -> np.ndarray:
    """Initial separation e(s) (m): relief of both flanks, plus the rigid corner gap outside the path.

    Outside the path with corner_contact=False the pair cannot touch (e = +inf).
    """
    s = np.asarray(s_m, dtype=float)
    p, g = pair.pinion, pair.gear
    inside = (s >= pair.path_start_m) & (s <= pair.path_end_m)
    xi1 = pair.roll_deg(s, 0)
    xi2 = pair.roll_deg(s, 1)
    e = np.where(inside, p.relief.amount_m(xi1, p.tip_roll_deg) + g.relief.amount_m(xi2, g.tip_roll_deg), np.inf)
    if corner_contact and np.any(~inside):
        gap, roll, rad = corner_gap(pair, s)
        hi = s > pair.path_end_m
        lo = s < pair.path_start_m
        # beyond E: the pinion's tip corner (its full tip relief) meets the gear flank low on its profile
        ok_hi = hi & (rad >= g.form_radius_m)
        e_hi = gap + p.relief.amount_m(np.full_like(s, p.tip_roll_deg), p.tip_roll_deg) + \
            g.relief.amount_m(np.nan_to_num(roll), g.tip_roll_deg)
        ok_lo = lo & (rad >= p.form_radius_m)
        e_lo = gap + g.relief.amount_m(np.full_like(s, g.tip_roll_deg), g.tip_roll_deg) + \
            p.relief.amount_m(np.nan_to_num(roll), p.tip_roll_deg)
        e = np.where(ok_hi, e_hi, e)
        e = np.where(ok_lo, e_lo, e)
    return e


@dataclass(frozen=True)
class MeshTable:
    """Everything the LTCA needs that depends on geometry only, at `positions` mesh positions."""

    mesh_position: np.ndarray  # u (N,), fraction of a mesh cycle
    s_m: np.ndarray  # (N, J) pair positions on the line of action
    log_const: np.ndarray  # (N, J) Λ of d(F) = F(Λ − c ln F)
    log_slope: float  # c
    separation_m: np.ndarray  # (N, J) e_j (inf: cannot touch)
    series_compliance: float  # λ_t in series with the whole mesh (m/N)
    half_width_coeff: np.ndarray  # (N, J) a²/F of the Hertz contact
    centre_distance_min: np.ndarray  # (N, J) min(h1, h2): the Weber law's length scale


def mesh_table(pair: GearPair, *, positions: int = 240, contact: str = "weber", plane_strain: bool = True,
               body_torsion: str = "coupled", corner_contact: bool = True,
               corner_extent_pitches: float = 0.5) -> MeshTable:
    """Tabulate the pairs of every mesh position (geometry only).

    Args:
        positions: mesh positions per cycle (the paper used 15 for Table 2).
        corner_extent_pitches: how far beyond each path end (in base pitches) corner contact is looked for.
    """
    n = integer("stiffness.positions_per_cycle", positions, lo=4, hi=100_000)
    ext = in_range("corner_extent_pitches", corner_extent_pitches, lo=0.0, hi=1.0) * pair.base_pitch_m
    pb = pair.base_pitch_m
    lo, hi = pair.path_start_m - (ext if corner_contact else 0.0), pair.path_end_m + (ext if corner_contact else 0.0)
    u = np.arange(n) / n
    j = np.arange(math.floor(lo / pb) - 1, math.ceil(hi / pb) + 1)
    s = (u[:, None] + j[None, :]) * pb
    keep = (s >= lo) & (s <= hi)
    cols = np.any(keep, axis=0)
    s, keep = s[:, cols], keep[:, cols]
    s_eval = np.where(keep, s, pair.pitch_point_m)
    pc = pair_compliance(pair, s_eval.ravel(), contact=contact, plane_strain=plane_strain, body_torsion=body_torsion)
    sep = separations(pair, s_eval.ravel(), corner_contact=corner_contact).reshape(s.shape)
    sep = np.where(keep, sep, np.inf)
    b = min(pair.pinion.face_width_m, pair.gear.face_width_m)
    series = torsion_compliance(pair.pinion, b) + torsion_compliance(pair.gear, b) if body_torsion == "coupled" else 0.0
    return MeshTable(mesh_position=u, s_m=s, log_const=pc.log_const.reshape(s.shape), log_slope=pc.log_slope,
                     separation_m=sep, series_compliance=series,
                     half_width_coeff=pc.half_width_coeff.reshape(s.shape),
                     centre_distance_min=pc.centre_distance_min.reshape(s.shape))


def _pair_force(target: np.ndarray, lam: np.ndarray, c: float, f_scale: float) -> tuple[np.ndarray, np.ndarray]:
    """F ≥ 0 with F(Λ − c ln F) = target (target ≥ 0), and d'(F) = Λ − c(ln F + 1). Vectorised Newton.

    d is increasing and concave, so after the first step the iterates approach the root from below.
    """
    if c == 0.0:
        return target / lam, lam
    f = target / np.maximum(lam - c * math.log(f_scale), 0.2 * lam)
    f = np.maximum(f, 1e-30)
    for _ in range(12):
        lnf = np.log(f)
        val = f * (lam - c * lnf) - target
        der = lam - c * (lnf + 1.0)
        f_new = f - val / der
        f = np.where(f_new > 1e-3 * f, f_new, 1e-3 * f)
    f = np.where(target > 0, f, 0.0)
    der = lam - c * (np.log(np.maximum(f, 1e-30)) + 1.0)
    return f, der


def solve(table: MeshTable, force_N: float, *, tol: float = 1e-13, max_iter: int = 60):
    """Approach δ (N,), pair loads (N, J) for the normal force F along the line of action.

    Returns:
        (ste_m, pair_force_N): STE = δ + F λ_t (m) and F_j (N) per position and pair.
    """
    force = in_range("force_N", force_N, lo=0.0, lo_open=True, unit="N")
    lam, c, e = table.log_const, table.log_slope, table.separation_m
    finite = np.isfinite(e)
    e0 = np.where(finite, e, 0.0)
    # upper bound: the approach at which the best single pair alone carries F (Σ F_j ≥ F there)
    d_single = force * (lam - c * math.log(force))
    delta = np.min(np.where(finite, e0 + d_single, np.inf), axis=1)
    for _ in range(max_iter):  # Newton from the right on a convex increasing Σ F_j(δ): monotone convergence
        target = np.where(finite, np.maximum(delta[:, None] - e0, 0.0), 0.0)
        fj, der = _pair_force(target, lam, c, force)
        active = target > 0
        g = fj.sum(axis=1) - force
        gp = np.where(active, 1.0 / der, 0.0).sum(axis=1)
        step = g / gp
        delta = delta - step
        if np.all(np.abs(step) <= tol * np.abs(delta) + 1e-18):
            break
    target = np.where(finite, np.maximum(delta[:, None] - e0, 0.0), 0.0)
    fj, _ = _pair_force(target, lam, c, force)
    # the line-contact laws assume a contact band narrow against the tooth: a < h/2 (MAX_HALF_WIDTH_RATIO)
    ratio = np.sqrt(table.half_width_coeff * fj) / table.centre_distance_min
    if np.max(ratio) > MAX_HALF_WIDTH_RATIO:
        raise InputError("torque_Nm", f"too large for these teeth: the Hertz contact half-width reaches "
                         f"{np.max(ratio):.2f} of its distance to the tooth centre line (the contact laws need < "
                         f"{MAX_HALF_WIDTH_RATIO:g}); tooth force {force:.4g} N")
    return delta + force * table.series_compliance, fj
