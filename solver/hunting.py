"""Errors with a long forcing period (the full hunting-cycle spectrum, N_e = lcm(Z1, Z2) mesh cycles): per-speed
tables that cost O(N·N_e) multiply-adds, and a transient that converges in about one forcing period.

Tables (prepare_long). Within a regime one coarse step is s ↦ A s + b with A periodic in the mesh period and b
linear in the forcing samples f = F ± κ/2 − ē'' at the 2m + 1 half-sub-step points of the step:
b = b_κ[k mod N] − Σ_j C_j[k mod N]·ē''_j. A, C and b_κ are computed for one mesh period. Each sample ē''_j is
the quintic Hermite interpolation of the six node values of d²ē, d³ē, d⁴ē at the step's ends, so the offset is
six multiply-adds per component from the node table, b = b_κ − Ω²·Σ_c D_c·e2t_c with D_c = Σ_j C_j·h_c(j/2m)
(prepare_long). Those of drive contact are tabulated for the N·N_e steps; those of free
flight and backside contact are computed when a step needs them (switching.coarse_offset), and so are the
sub-step offsets that only the crossing and turning-point code needs (rk4.sub_offset, from the weights W).

Transient (hunting_solve). With the damping of gears (ζ ~ 0.01) a forcing period of N_e ~ 10³ mesh periods damps
a disturbance by e^(−2πζN_e/Ω) ~ 1e-30: one period from any start is the transient, and the next one is already
the steady orbit. Less than one period does: a lead-in of K mesh periods ending at forcing phase 0 (lead_periods,
K ≈ 440·Ω for ζ = 0.01) brings any start within tol, so the first record usually closes. Every forcing period
is integrated as a steady record, with its tangent J: if the period map's residual g = P(s) − s is below tol,
and so is the affine estimate of the start's distance from the fixed point, (I − J)⁻¹g, the record is the
steady response. Where damping is weak (a multiplier near the unit circle, inside it: the record's tangent
contracts) Newton's iteration s ← s + (I − J)⁻¹g is run on the side, accepted only if a record closes within tol
and is stable; the plain trajectory goes on otherwise, so a response that never settles is recorded exactly as the
plain transient would have (after `cap` mesh periods). Assumption: a periodic response has the forcing period
N_e; multiples of it (a subharmonic of the hunting cycle) are reported as not periodic.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .coefficients import _quintic_basis, regime_of
from .jit import HOT, JIT
from .rk4 import _weights, rk4_affine
from .steady import DIVERGENCE_BOUND, record
from .smooth import step_smooth
from .switching import step_exact

# Forcing periods of at least this many mesh periods get the tables and the transient of this module (with many
# harmonics: integrator.shared_tables). Shorter ones keep the per-period Poincaré test of runner.transient, whose
# record is at least options.nonperiodic_samples (64) mesh periods long.
LONG_PERIOD = 64
NEWTON_PERIODS = 4  # forcing periods one Newton attempt may integrate (one per iteration)
LEAD_MARGIN = 1e-3  # the lead-in damps an O(1) start to this fraction of tol (lead_periods)
# A sweep's lead-in that comes within JOIN_TOL (scaled as the closure test) of the periodic orbit the other sweep
# direction found at this speed, and still approaching it, takes that orbit's record (hunting_solve); checked every
# JOIN_EVERY mesh periods.
JOIN_TOL = 1e-5
JOIN_EVERY = 8
JOINED = 5  # hunting_solve's status code of a lead-in that joined the other direction's orbit


@njit(**JIT)
def prepare_long(par, ipar, kd, kb, e2t, g0, g1, s2, s1, drive=True):
    """Tables of a long forcing period from speed-independent ones (integrator.base_for with step_samples: ē'' =
    s2·(the node interpolation of e2t), coefficients.node_second_derivative; ē = g0, ē' = s1·g1; s2 = Ω², as
    switching.coarse_offset assumes): A (3, N(m+1), 4) as prepare_from; B (3, N·N_e, 2) the coarse offsets of drive
    contact only (B[2]); E (N·N_e, 2) = (ē, ē') on the coarse grid; W (3, N·m, 6) the sub-step offset weights
    (rk4._weights); F (3, 7N, 2) the factors of every regime's coarse offsets: b_κ in rows 0…N−1, then D_c for
    c = 0…5 step by step (switching.coarse_offset). A step's offset is linear in its 2m + 1 samples of ē'',
    b = b_κ − Σ_j C_j ē''_j, and each sample is the quintic Hermite combination of the six node values around the
    step, so b = b_κ − s2·Σ_c D_c·e2t_c with D_c = Σ_j C_j·h_c(j/2m): six multiply-adds from the node table.
    drive=False leaves B[2] to be filled a block of mesh periods at a time (_drive_block, hunting_solve's
    `pending`): a sweep's lead-in that joins the other direction's orbit needs a few dozen of its N_e mesh
    periods."""
    c, load, h, psi = par[0], par[1], par[3], par[5]
    n, ne, m = ipar[0], ipar[1], ipar[2]
    nf = n * ne
    hs = h / m
    E = np.empty((nf, 2))
    E[:, 0] = g0
    E[:, 1] = s1 * g1
    if par[4] > 0.0:  # tanh smoothing integrates the nonlinear equation directly: no regime maps needed
        return np.zeros((3, 1, 4)), np.zeros((3, 1, 2)), E, np.zeros((3, 1, 6)), np.zeros((3, 1, 2))
    A = np.empty((3, n * (m + 1), 4))
    W = np.empty((3, n * m, 6))
    C = np.zeros((3, n, 2 * m + 1, 2))
    bk = np.zeros((3, n, 2))
    af = rk4_affine(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, hs, c)
    wf = _weights(0.0, 0.0, 0.0, hs, c)
    for kk in range(n):
        for i in range(m):
            jk = 2 * (kk * m + i)
            ad = rk4_affine(kd[jk], kd[jk + 1], kd[jk + 2], 0.0, 0.0, 0.0, hs, c)
            wd = _weights(kd[jk], kd[jk + 1], kd[jk + 2], hs, c)
            if psi == 0.0:
                ab, wb = ad, wd
            else:
                ab = rk4_affine(kb[jk], kb[jk + 1], kb[jk + 2], 0.0, 0.0, 0.0, hs, c)
                wb = _weights(kb[jk], kb[jk + 1], kb[jk + 2], hs, c)
            q = n + kk * m + i
            for r in range(3):
                a, w = (ab, wb) if r == 0 else ((af, wf) if r == 1 else (ad, wd))
                A[r, q, 0], A[r, q, 1], A[r, q, 2], A[r, q, 3] = a[0], a[1], a[2], a[3]
                for col in range(6):
                    W[r, kk * m + i, col] = w[col]
        for r in range(3):
            # C_j = Σ over the sub-steps touching sample j of (product of the later sub-step matrices)·W column
            p0, p1, p2, p3 = 1.0, 0.0, 0.0, 1.0
            for i in range(m - 1, -1, -1):
                q = n + kk * m + i
                for col in range(3):
                    wz, wv = W[r, kk * m + i, 2 * col], W[r, kk * m + i, 2 * col + 1]
                    C[r, kk, 2 * i + col, 0] += p0 * wz + p1 * wv
                    C[r, kk, 2 * i + col, 1] += p2 * wz + p3 * wv
                a0, a1, a2, a3 = A[r, q, 0], A[r, q, 1], A[r, q, 2], A[r, q, 3]
                p0, p1, p2, p3 = p0 * a0 + p1 * a2, p0 * a1 + p1 * a3, p2 * a0 + p3 * a2, p2 * a1 + p3 * a3
            A[r, kk, 0], A[r, kk, 1], A[r, kk, 2], A[r, kk, 3] = p0, p1, p2, p3
            for j in range(2 * m + 1):
                f = load if r == 1 else (load + 0.5 * kd[2 * kk * m + j] if r == 2 else load - 0.5 * kb[2 * kk * m + j])
                bk[r, kk, 0] += C[r, kk, j, 0] * f
                bk[r, kk, 1] += C[r, kk, j, 1] * f
    # The drive-contact offsets are tabulated (most steps of a gear's response are in contact); the free-flight
    # and backside ones are computed when a step needs them (switching.coarse_offset) from their factors F: b_κ in
    # rows 0…N−1, then D_c step by step. A table of all 3·N·N_e offsets took 3-5 ms a speed, more than the record's
    # steps; computing every offset at its step instead made a contact step 4x slower (a chain of multiply-adds).
    F = np.zeros((3, 7 * n, 2))
    for j in range(2 * m + 1):
        h = _quintic_basis(j / (2 * m))
        for r in range(3):
            for kk in range(n):
                for c in range(6):
                    F[r, n + 6 * kk + c, 0] += C[r, kk, j, 0] * h[c]
                    F[r, n + 6 * kk + c, 1] += C[r, kk, j, 1] * h[c]
    for r in range(3):
        for kk in range(n):
            F[r, kk, 0], F[r, kk, 1] = bk[r, kk, 0], bk[r, kk, 1]
    B = np.empty((3, nf, 2))  # rows of regimes 0 and 1 (backside, free flight) are not filled: see F
    if drive:
        _drive_block(B, _drive_columns(F, n), F, e2t, n, ne, s2, 0, ne)
    return A, B, E, W, F


@njit(**JIT)
def _drive_columns(F, n):
    """(2, 6, N): drive contact's factors D_c of every step of a mesh period, node value by node value
    (_drive_block)."""
    c = np.empty((2, 6, n))
    for kk in range(n):
        for j in range(6):
            c[0, j, kk] = F[2, n + 6 * kk + j, 0]
            c[1, j, kk] = F[2, n + 6 * kk + j, 1]
    return c


@njit(**JIT)
def _drive_block(B, cols, F, e2t, n, ne, s2, p0, p1):
    """B[2] ← the drive-contact coarse offsets of mesh periods p0 … p1 − 1 from their factors F (cols:
    _drive_columns) and the node rows e2t, a mesh period at a time: for each of the six node values, the N steps'
    products are added side by side (a loop that vectorises), each step's sum in the order switching.coarse_offset
    uses (the same bits). One step after the other, the table took ~12 ns a step of waiting on each sum's chain of
    dependent multiply-adds."""
    cz, cv = cols[0], cols[1]
    az = np.empty(n)
    av = np.empty(n)
    for p in range(p0, p1):
        base = p * n
        az[:] = 0.0
        av[:] = 0.0
        for j in range(6):  # node values: d²ē, d³ē, d⁴ē at the step's start (j < 3), then at its end
            off = (j % 3) * (n * ne + 1) + base + (1 if j >= 3 else 0)
            gj = e2t[off:off + n]
            czj = cz[j]
            cvj = cv[j]
            for kk in range(n):
                az[kk] += czj[kk] * gj[kk]
                av[kk] += cvj[kk] * gj[kk]
        for kk in range(n):
            B[2, base + kk, 0] = F[2, kk, 0] - s2 * az[kk]
            B[2, base + kk, 1] = F[2, kk, 1] - s2 * av[kk]


@njit(**JIT)
def _scales(px, pv, om):
    """(sx, sv): the scales of x̄ and x̄' in the closure and join tests, from a record's Poincaré samples."""
    sx = max(np.max(np.abs(px)), 1e-12)
    return sx, max(np.max(np.abs(pv)), 1e-3 * sx * om)


@njit(**JIT)
def _closure(z0, v0, z1, v1, J, sx, sv):
    """(scaled residual |P(s) − s|, scaled affine distance |(I − J)⁻¹(P(s) − s)|, spectral radius of J, and the
    Newton step (dz, dv) = (I − J)⁻¹(P(s) − s))."""
    gz, gv = z1 - z0, v1 - v0
    a, b, c, d = 1.0 - J[0], -J[1], -J[2], 1.0 - J[3]
    det = a * d - b * c
    res = max(abs(gz) / sx, abs(gv) / sv)
    if det == 0.0 or not math.isfinite(det):
        return res, np.inf, np.inf, 0.0, 0.0
    dz = (d * gz - b * gv) / det
    dv = (-c * gz + a * gv) / det
    tr, dt = J[0] + J[3], J[0] * J[3] - J[1] * J[2]
    disc = tr * tr - 4.0 * dt
    rho = 0.5 * (abs(tr) + math.sqrt(disc)) if disc >= 0.0 else math.sqrt(abs(dt))
    return res, max(abs(dz) / sx, abs(dv) / sv), rho, dz, dv


@njit(**HOT)
def lead_periods(A, par, ipar, tol, rate):
    """Mesh periods of the lead-in before the first record (0: none, the first record starts at once).

    The lead-in must take an O(1) start to LEAD_MARGIN·tol of the orbit, so that the record that follows closes
    within tol at the first check: K mesh periods and one forcing period in all, instead of two forcing periods.
    The decay per mesh period is the spectral radius ρ of the drive-contact regime's mesh-period map (the product
    of the coarse-step matrices A[2, 0…N−1]): e^(−πc/Ω) from the damping alone, slower near a parametric
    resonance, where one multiplier grows as the other shrinks (K ≈ 440·Ω for ζ = 0.01, tol = 1e-9, away from
    it). With contact loss the period map contracts more slowly (free flight has no stiffness): ``rate``, the
    decay per mesh period measured on a neighbouring speed's record (a sweep's previous speed; 0: none), is used
    when it is slower. Assumption: these two bound the decay; where they do not, the first record does not close
    and the forcing periods go on as without a lead-in."""
    n, ne = ipar[0], ipar[1]
    if par[0] <= 0.0:  # undamped: no lead-in
        return 0
    if par[4] > 0.0:
        # the smoothed equation has no regime tables: the damping's own decay e^(−πc/Ω) a mesh period, the drive
        # regime's away from a parametric resonance (assumption; where it is slower the first record does not
        # close and the next one does, as without a lead-in)
        rho = math.exp(-math.pi * par[0] / par[2])
    else:
        p0, p1, p2, p3 = 1.0, 0.0, 0.0, 1.0
        for kk in range(n):
            a0, a1, a2, a3 = A[2, kk, 0], A[2, kk, 1], A[2, kk, 2], A[2, kk, 3]
            p0, p1, p2, p3 = a0 * p0 + a1 * p2, a0 * p1 + a1 * p3, a2 * p0 + a3 * p2, a2 * p1 + a3 * p3
        tr, det = p0 + p3, p0 * p3 - p1 * p2
        disc = tr * tr - 4.0 * det
        rho = 0.5 * (abs(tr) + math.sqrt(disc)) if disc >= 0.0 else math.sqrt(abs(det))
    rho = max(rho, rate)
    if not 0.0 < rho < 1.0:
        return 0
    k = math.ceil(math.log(LEAD_MARGIN * tol) / math.log(rho))
    return int(k) if k < ne else 0


@njit(**HOT)
def _lead_in(z, v, r, first, periods, A, B, J, dur, par, ipar, ka, kp, ea, ep, lz):
    """(z, v, r) after `periods` mesh periods from the start of mesh period `first` (no record; J, dur only as work
    space; hunting_solve runs the lead-in in blocks of mesh periods through this)."""
    n = ipar[0]
    kf = first * n
    smooth = par[4] > 0.0
    for _ in range(periods * n):
        if smooth:
            z, v = step_smooth(z, v, kf, False, J, dur, par, ipar, ka, kp, ea, ep, lz)
            r = regime_of(z)
        else:
            z, v, r, nc = step_exact(z, v, r, kf, A, B, False, J, dur, par, ipar, ka, kp, ea, ep, lz)
        kf += 1
    return z, v, r


@njit(**JIT)
def _join_distance(z, v, k, E, n, join_px, join_pv, sx, sv):
    """Scaled distance of (z, v) at the start of mesh period k from the orbit of join_px, join_pv (as _closure)."""
    return max(abs(z + E[k * n, 0] - join_px[k]) / sx, abs(v + E[k * n, 1] - join_pv[k]) / sv)


# Where the lead-in starts (hunting_solve's lead_from): nowhere (the given state is at forcing phase 0 and is kept:
# a chosen start, which basin it lies in matters), the given state (the static equilibrium, a start from rest: any
# phase is as good), or the previous speed's record at the lead-in's phase (a sweep: the continuation keeps the
# phase, so it follows the same branch as a start from the previous final state does).
LEAD_NONE, LEAD_GIVEN, LEAD_RECORD = 0, 1, 2


@njit(**JIT)
def hunting_solve(z, v, A, B, E, par, ipar, ka, kp, ea, ep, lz, cap, tol, newton, newton_start, hist, hz, hv, hc,
                  px, pv, stats, dur, decay, lead_from, lead_px, lead_pv, lead_om, join_px, join_pv, pending, kgrid):
    """Transient and steady record of a long forcing period (module docstring).

    Fills the record (px, pv: N_e + 1 Poincaré samples; hz, hv, hc when hist; stats; dur) and returns
    (z, v, transient mesh periods before the record, period (N_e or 0), status code as runner.transient).
    decay[0]: in, a neighbouring speed's decay per mesh period (0: unknown); out, this record's (from its
    tangent), for the next speed's lead-in. lead_from: LEAD_NONE, LEAD_GIVEN or LEAD_RECORD (lead_px, lead_pv:
    x̄, x̄' at the N_e mesh-period starts of the previous speed's record, at speed lead_om).

    join_px, join_pv: the periodic orbit the other sweep direction found at this speed (its record's x̄, x̄' at the
    N_e mesh-period starts; fewer samples: none). A lead-in that comes within JOIN_TOL of it and is still
    approaching it returns at once with status JOINED and nothing recorded: the response is that orbit, whose
    record the caller has. Assumption: a trajectory within 1e-5 (scaled) of a periodic orbit that a plain
    transient reached, and approaching it, converges to it (the orbit attracts; no other attractor lies that
    close). Where the two directions' responses differ (hysteresis) the distance stays O(1) and the speed is
    solved as without it. pending: B[2] is not filled yet (prepare_long(drive=False)); its blocks are filled as the
    lead-in reaches them, the rest before the first record. kgrid: κ on one mesh period's grid for the record's peak
    mesh force in stats[3] (steady.record), or (2, 0)."""
    n, ne = ipar[0], ipar[1]
    om = par[2]
    J = np.empty(4)
    fails = 0
    next_newton = 0
    start = 0
    pre = lead_periods(A, par, ipar, tol, decay[0]) if lead_from != LEAD_NONE else 0
    cols = _drive_columns(lz[5], n) if pending else np.empty((2, 1, 1))
    if pre > 0:  # the lead-in: `pre` mesh periods ending at forcing phase 0, then the record
        if lead_from == LEAD_RECORD:
            k = ne - pre  # the mesh period it starts at; E[:, 1] = Ω·(ē' per unit Ω) (prepare_long)
            zk = lead_px[k] - E[k * n, 0]
            vk = lead_pv[k] - E[k * n, 1] * lead_om / om
            if math.isfinite(zk) and math.isfinite(vk):
                z, v = zk, vk
        first = ne - pre
        check = join_px.size >= ne
        sx, sv = _scales(join_px[:ne], join_pv[:ne], om) if check else (1.0, 1.0)
        r, done, last = regime_of(z), 0, np.inf
        while done < pre:  # in blocks of JOIN_EVERY mesh periods where a block matters (its offsets, a join test)
            block = min(JOIN_EVERY if (check or pending) else pre, pre - done)
            if pending:
                _drive_block(B, cols, lz[5], lz[1], n, ne, om * om, first + done, first + done + block)
            z, v, r = _lead_in(z, v, r, first + done, block, A, B, J, dur, par, ipar, ka, kp, ea, ep, lz)
            done += block
            if check and block == JOIN_EVERY:
                dist = _join_distance(z, v, (first + done) % ne, E, n, join_px, join_pv, sx, sv)
                if dist < JOIN_TOL and dist < last:
                    dur[:] = 0.0
                    return z, v, done, ne, JOINED
                last = dist
        dur[:] = 0.0
        if pending:
            _drive_block(B, cols, lz[5], lz[1], n, ne, om * om, 0, first)
        start = pre
    elif pending:
        _drive_block(B, cols, lz[5], lz[1], n, ne, om * om, 0, ne)
    while True:
        J[0], J[1], J[2], J[3] = 1.0, 0.0, 0.0, 1.0
        dur[:] = 0.0
        z1, v1 = record(z, v, ne, A, B, E, par, ipar, ka, kp, ea, ep, lz, hist, hz, hv, hc, px, pv, stats, dur,
                        True, J, kgrid)
        if start >= cap or not (abs(z1) < DIVERGENCE_BOUND and abs(v1) < DIVERGENCE_BOUND):
            return z1, v1, start, 0, 3
        sx, sv = _scales(px, pv, om)
        res, dist, rho, dz, dv = _closure(z, v, z1, v1, J, sx, sv)
        decay[0] = rho ** (1.0 / ne) if 0.0 < rho < 1.0 else 0.0
        if res < tol and dist < tol:
            return z1, v1, start, ne, 1
        # Newton on the side, where the plain trajectory would not close within tol over the next period and the
        # record's tangent contracts (ρ < 1: near a stable orbit it is that orbit's; a chaotic trajectory's is huge,
        # and Newton from there could only find an unstable orbit, which is rejected: a quarter of a light-load
        # map torque's time went into such attempts)
        if newton and rho < 1.0 and dist < newton_start and rho * dist >= tol and start >= next_newton:
            zn, vn, prev = z + dz, v + dv, dist
            for _ in range(NEWTON_PERIODS):
                J[0], J[1], J[2], J[3] = 1.0, 0.0, 0.0, 1.0
                dur[:] = 0.0
                z2, v2 = record(zn, vn, ne, A, B, E, par, ipar, ka, kp, ea, ep, lz, hist, hz, hv, hc, px, pv, stats,
                                dur, True, J, kgrid)
                res2, dist2, rho2, dz2, dv2 = _closure(zn, vn, z2, v2, J, sx, sv)
                if res2 < tol and dist2 < tol and rho2 < 1.0:
                    return z2, v2, start + ne, ne, 2
                if not dist2 < 0.25 * prev:
                    break  # not converging (quadratically): the plain transient goes on
                zn, vn, prev = zn + dz2, vn + dv2, dist2
            fails += 1
            next_newton = start + ne * (1 + fails)  # back off: let the plain transient approach further
        z, v = z1, v1
        start += ne
