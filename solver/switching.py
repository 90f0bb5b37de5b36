"""The exact switching step: a coarse step from the tables, split at every crossing of z = ±1/2 (see integrator)."""
from __future__ import annotations

import math

from numba import njit

from .jit import HOT
from .coefficients import node_second_derivative, regime_coefs
from .rk4 import affine_from, sub_offset


@njit(**HOT)
def _hermite(theta, p0, m0, p1, m1):
    t2 = theta * theta
    t3 = t2 * theta
    return (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + theta) * m0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * m1


@njit(**HOT)
def _tangent(a0, a1, a2, a3, J):
    """J ← M·J for the linear part M = [[a0, a1], [a2, a3]] of a step map (J: 2x2 tangent, row-major 4-array)."""
    j0 = a0 * J[0] + a1 * J[2]
    j1 = a0 * J[1] + a1 * J[3]
    j2 = a2 * J[0] + a3 * J[2]
    j3 = a2 * J[1] + a3 * J[3]
    J[0], J[1], J[2], J[3] = j0, j1, j2, j3


@njit(**HOT)
def _graze(p0, m0, p1, m1, lo_b, hi_b):
    """θ of a Hermite turning point inside (0, 1) lying beyond a boundary (−1 if none)."""
    qa = 6 * p0 + 3 * m0 - 6 * p1 + 3 * m1
    qb = -6 * p0 - 4 * m0 + 6 * p1 - 2 * m1
    qc = m0
    best = -1.0
    if abs(qa) < 1e-300:
        roots = (-qc / qb if qb != 0.0 else -1.0, -1.0)
    else:
        disc = qb * qb - 4 * qa * qc
        if disc < 0.0:
            return -1.0
        sq = math.sqrt(disc)
        roots = ((-qb - sq) / (2 * qa), (-qb + sq) / (2 * qa))
    for th in roots:
        if 0.0 < th < 1.0:
            zt = _hermite(th, p0, m0, p1, m1)
            if zt > hi_b or zt < lo_b:
                if best < 0.0 or th < best:
                    best = th
    return best


@njit(**HOT)
def _hermite_root(p0, m0, p1, m1, zb, hi):
    """θ in (0, hi) where the Hermite cubic crosses zb (it does at θ = 0 → hi by construction)."""
    lo = 0.0
    g_lo = p0 - zb
    th = (p0 - zb) / (p0 - p1) if p0 != p1 else 0.5 * hi
    if not (0.0 < th < hi):
        th = 0.5 * hi
    for _ in range(40):
        g = _hermite(th, p0, m0, p1, m1) - zb
        if (g > 0.0) == (g_lo > 0.0):
            lo = th
        else:
            hi = th
        t2 = th * th
        dg = (6 * t2 - 6 * th) * p0 + (3 * t2 - 4 * th + 1) * m0 + (-6 * t2 + 6 * th) * p1 + (3 * t2 - 2 * th) * m1
        new = th - g / dg if dg != 0.0 else 0.5 * (lo + hi)
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        if abs(new - th) < 1e-13 or hi - lo < 1e-13:
            return new
        th = new
    return th


@njit(inline="always", **HOT)
def coarse_offset(r, kf, F, e2t, n, nf, s2):
    """Offset (b_z, b_v) of coarse step kf in regime r − 1 from the factors F of a long forcing period
    (hunting.prepare_long: b_κ in rows 0…N−1, then D_c step by step) and the speed-independent node rows e2t
    (integrator.base_for: ē'' = s2·their quintic Hermite interpolation): b = b_κ − s2·Σ_c D_c·e2t_c over the six
    node values around the step, in hunting._drive_block's order (the same bits as its table); nf + 1 values a
    row of e2t."""
    kk = kf % n
    q = n + 6 * kk
    sz = node_second_derivative(e2t, nf + 1, kf, F[r, q, 0], F[r, q + 1, 0], F[r, q + 2, 0], F[r, q + 3, 0],
                                F[r, q + 4, 0], F[r, q + 5, 0])
    sv = node_second_derivative(e2t, nf + 1, kf, F[r, q, 1], F[r, q + 1, 1], F[r, q + 2, 1], F[r, q + 3, 1],
                                F[r, q + 4, 1], F[r, q + 5, 1])
    return F[r, kk, 0] - s2 * sz, F[r, kk, 1] - s2 * sv


# inline="always": numba inlines this at its callers (the record and the transient loops). A call passing the
# ~16 arguments (a dozen arrays) of the common crossing-free step cost 2-4x the step itself (measured on the
# full hunting-cycle spectrum: 150 -> 40-60 ns a step at load 12, the same bits); the crossing path stays a call.
@njit(inline="always", **HOT)
def step_exact(z, v, r, kf, A, B, jac, J, dur, par, ipar, ka, kp, ea, ep, lz):
    """One coarse step from grid index kf (mod N·N_e) in regime r, locating every crossing of z = ±1/2.

    Updates J (2x2 tangent, row-major 4-array) in place when jac, adds the time spent in each regime to dur[3].
    Returns (z, v, r, number of crossings). The common crossing-free step is a short function of its own (the
    crossing code in the same function made numba/LLVM slow the whole step down ~50x).
    """
    ki = kf % ipar[0]
    rr = r + 1
    a0, a1, a2, a3 = A[rr, ki, 0], A[rr, ki, 1], A[rr, ki, 2], A[rr, ki, 3]
    if rr == 2 or lz[5].shape[1] == 1:
        bz, bv = B[rr, kf, 0], B[rr, kf, 1]
    else:  # a long forcing period tabulates drive contact only (hunting.prepare_long)
        bz, bv = coarse_offset(rr, kf, lz[5], lz[1], ipar[0], ipar[0] * ipar[1], par[2] * par[2])
    z1 = a0 * z + a1 * v + bz
    v1 = a2 * z + a3 * v + bv
    inside = (r == 1 and z1 > 0.5) or (r == -1 and z1 < -0.5) or (r == 0 and -0.5 <= z1 <= 0.5)
    if inside and v * v1 < 0.0:
        # a turning point inside the step: a graze is possible only near a boundary (the Hermite cubic cannot
        # overshoot its end values by more than h·(|z'_0| + |z'_1|)/4; twice that is the margin used)
        margin = par[3] * (abs(v) + abs(v1)) * 0.5
        lo_z, hi_z = min(z, z1), max(z, z1)
        if r == 1:
            inside = lo_z - 0.5 > margin
        elif r == -1:
            inside = -0.5 - hi_z > margin
        else:
            inside = lo_z + 0.5 > margin and 0.5 - hi_z > margin
    elif inside:
        inside = True
    if inside:
        if jac:
            _tangent(a0, a1, a2, a3, J)
        dur[rr] += par[3]
        return z1, v1, r, 0
    return _step_crossing(z, v, r, kf, A, B, jac, J, dur, par, ipar, ka, kp, ea, ep, lz)


@njit(**HOT)
def _step_crossing(z, v, r, kf, A, B, jac, J, dur, par, ipar, ka, kp, ea, ep, lz):
    """step_exact's slow path: a possible crossing or graze inside the coarse step. Its m RK4 sub-steps are taken
    one by one from the sub-step tables; only a sub-step holding a crossing is split (and evaluated directly)."""
    h = par[3]
    n, m = ipar[0], ipar[2]
    hs = h / m
    ncross = 0
    for i in range(m):
        qa = n + (kf % n) * m + i
        rr = r + 1
        bz, bv = sub_offset(rr, kf, i, B, lz, par, ipar)
        a = (A[rr, qa, 0], A[rr, qa, 1], A[rr, qa, 2], A[rr, qa, 3], bz, bv)
        z, v, r, nc = _substep(z, v, r, kf * h + i * hs, hs, a, jac, J, dur, par, ipar, ka, kp, ea, ep, lz[4])
        ncross += nc
    return z, v, r, ncross


@njit(**HOT)
def _substep(z, v, r, t, length, a, jac, J, dur, par, ipar, ka, kp, ea, ep, et):
    """One RK4 sub-step of `length` from local time t with its tabulated map `a`, split at every crossing (off-grid
    coefficients: solver.rk4.affine_from)."""
    h = length
    ne = ipar[1]
    om, psi = par[2], par[5]
    rr = r + 1
    ncross = 0
    # the coefficients at t, once a crossing needs them; then each partial step's end gives the next one's start
    co = (0.0, 0.0)
    have_co = False
    while True:
        z1 = a[0] * z + a[1] * v + a[4]
        v1 = a[2] * z + a[3] * v + a[5]
        hi_b = r + 0.5  # upper boundary of regime r (drive: +inf)
        lo_b = r - 0.5
        if r == 1:
            hi_b = 1e300
        if r == -1:
            lo_b = -1e300
        cross_hi = -1.0
        # the outer regimes have one boundary only: a diverging z (±inf) must not "cross" the ±1e300 sentinel
        # into a regime index outside −1..1 (that wrote out of the tables' bounds)
        if (r != 1 and z1 > hi_b) or (r != -1 and z1 < lo_b):
            cross_hi = 1.0
        elif v * v1 < 0.0 and ncross < 8:
            cross_hi = _graze(z, length * v, z1, length * v1, lo_b, hi_b)
        if cross_hi < 0.0 or ncross >= 8:
            if jac:
                _tangent(a[0], a[1], a[2], a[3], J)
            dur[rr] += length
            return z1, v1, r, ncross
        # which boundary: the one the trajectory reaches first (beyond hi_b or below lo_b at cross_hi)
        zc = z1 if cross_hi >= 1.0 else _hermite(cross_hi, z, length * v, z1, length * v1)
        zb = hi_b if zc > hi_b else lo_b
        # Hermite-cubic root on [0, cross_hi] (safeguarded Newton on the cubic, no coefficient evaluations), then
        # Newton on the RK4 sub-step itself: from an O(h^4) guess one or two iterations reach round-off.
        g_lo = z - zb
        th = _hermite_root(z, length * v, z1, length * v1, zb, cross_hi)
        lo, hi = 0.0, cross_hi
        if not have_co:
            co = regime_coefs(r, t, om, ka, kp, psi, ea, ep, ne, et)
            have_co = True
        for _ in range(12):
            th_sub = th
            sub, end = affine_from(t, th * length, r, co, par, ka, kp, ea, ep, ne, et)
            zt = sub[0] * z + sub[1] * v + sub[4]
            vt = sub[2] * z + sub[3] * v + sub[5]
            g = zt - zb
            if abs(g) < 1e-13:
                break
            if (g > 0.0) == (g_lo > 0.0):
                lo = th
            else:
                hi = th
            new = th - g / (length * vt) if vt != 0.0 else 0.5 * (lo + hi)
            if not (lo < new < hi):
                new = 0.5 * (lo + hi)
            if abs(new - th) < 1e-15:
                break
            th = new
        zt = sub[0] * z + sub[1] * v + sub[4]
        vt = sub[2] * z + sub[3] * v + sub[5]
        if jac:
            _tangent(sub[0], sub[1], sub[2], sub[3], J)
        dur[rr] += th * length
        # enter the neighbouring regime on the side the trajectory is heading to
        z, v = zb, vt
        r = r + 1 if zb == hi_b else r - 1
        rr = r + 1
        t += th * length
        length *= 1.0 - th
        ncross += 1
        if length <= 1e-15 * h:
            return z, v, r, ncross
        # t is now t + θ·length, where the last Newton map ended if it was taken at this θ (the same bits); its ē''
        # serves free flight, a flank needs its own κ
        if th_sub == th and r == 0:
            co = (0.0, end[1])
        else:
            co = regime_coefs(r, t, om, ka, kp, psi, ea, ep, ne, et)
        a, end = affine_from(t, length, r, co, par, ka, kp, ea, ep, ne, et)
