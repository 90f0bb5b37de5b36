"""Period-level numba kernels: advance, transient (with Poincaré convergence and Newton polishing), steady record.

Status codes (options.STATUS_NAMES): 0 not periodic, 1 periodic (the Poincaré section converged), 2 periodic (a
nearly converged orbit polished by Newton and found stable), 3 capped (the transient cap was reached without
convergence: not periodic within max_period, e.g. chaotic, quasi-periodic or a very slow transient).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .coefficients import regime_of
from .hunting import JOINED, LEAD_GIVEN, LEAD_RECORD, hunting_solve, prepare_long
from .jit import HOT, JIT, drop_stale_cache
from .periodicity import minimal_period, residual
from .rk4 import prepare, prepare_from
from .smooth import step_smooth
from .steady import DIVERGENCE_BOUND, record  # noqa: F401  (record re-exported: simulate's steady record)
from .switching import step_exact


@njit(**JIT)
def no_lazy():
    """The lazy-table bundle (W, e2t, κ_d, κ_b, et, F) of tables that store their sub-step rows and every coarse
    offset, and sum the error's harmonics off the grid (rk4.sub_offset, coefficients.error_interp,
    switching.coarse_offset): empty arrays of the right types."""
    return np.zeros((3, 1, 6)), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros((1, 5)), np.zeros((3, 1, 2))


@njit(**HOT)
def advance(z, v, r, kf, nsteps, A, B, jac, J, dur, par, ipar, ka, kp, ea, ep, lz):
    """nsteps coarse steps from grid index kf. Returns (z, v, r, kf)."""
    nf = ipar[0] * ipar[1]
    smooth = par[4] > 0.0
    for _ in range(nsteps):
        if smooth:
            z, v = step_smooth(z, v, kf, jac, J, dur, par, ipar, ka, kp, ea, ep, lz)
            r = regime_of(z)
        else:
            z, v, r, nc = step_exact(z, v, r, kf, A, B, jac, J, dur, par, ipar, ka, kp, ea, ep, lz)
        kf += 1
        if kf == nf:
            kf = 0
    return z, v, r, kf


@njit(**HOT)
def advance_period(z, v, r, kf, A, B, E, dur, par, ipar, ka, kp, ea, ep, lz, scales, J):
    """One mesh period (N steps) from grid index kf, tracking scales = [max |x̄|, max |x̄'|] on the grid."""
    n = ipar[0]
    nf = n * ipar[1]
    smooth = par[4] > 0.0
    sx, sv = scales[0], scales[1]
    for _ in range(n):
        if smooth:
            z, v = step_smooth(z, v, kf, False, J, dur, par, ipar, ka, kp, ea, ep, lz)
            r = regime_of(z)
        else:
            z, v, r, nc = step_exact(z, v, r, kf, A, B, False, J, dur, par, ipar, ka, kp, ea, ep, lz)
        kf += 1
        if kf == nf:
            kf = 0
        sx = max(sx, abs(z + E[kf, 0]))
        sv = max(sv, abs(v + E[kf, 1]))
    scales[0], scales[1] = sx, sv
    return z, v, r, kf


@njit(**JIT)
def newton_orbit(z0, v0, p, A, B, par, ipar, ka, kp, ea, ep, lz, sx, sv, tol):
    """Newton on s ↦ Φ_p(s) − s from (z0, v0) at forcing phase 0.

    Returns (ok, z, v, iterations (−1: no convergence), J); ok only if converged, stable (both multipliers inside the unit circle)
    and within 5 % of the response size from the start.
    """
    n = ipar[0]
    z, v = z0, v0
    J = np.empty(4)
    dur = np.zeros(3)
    prev = np.inf
    for it in range(8):
        J[0], J[1], J[2], J[3] = 1.0, 0.0, 0.0, 1.0
        zp, vp, rp, kf = advance(z, v, regime_of(z), 0, p * n, A, B, True, J, dur, par, ipar, ka, kp, ea, ep, lz)
        gz, gv = zp - z, vp - v
        err = max(abs(gz) / sx, abs(gv) / sv)
        if err < tol:
            tr = J[0] + J[3]
            det = J[0] * J[3] - J[1] * J[2]
            stable = abs(det) < 1.0 and abs(tr) < 1.0 + det
            return stable, z, v, it + 1, J
        if it >= 2 and err > 0.25 * prev:
            break  # not converging (quadratically): give up early, the plain transient goes on
        prev = err
        a, b, c, d = J[0] - 1.0, J[1], J[2], J[3] - 1.0
        det2 = a * d - b * c
        if det2 == 0.0 or not math.isfinite(det2):
            break
        z += (-gz * d + gv * b) / det2
        v += (c * gz - a * gv) / det2
        if abs(z - z0) / sx > 0.05 or abs(v - v0) / sv > 0.05 or not (math.isfinite(z) and math.isfinite(v)):
            break
    return False, z0, v0, -1, J


@njit(**JIT)
def transient(z, v, A, B, E, par, ipar, ka, kp, ea, ep, lz, cap, tol, max_mult, newton, newton_start, px, pv):
    """Integrate until the Poincaré section converges to a period-p orbit (p = q·N_e, q ≤ max_mult) or `cap`.

    px, pv (≥ cap) receive the Poincaré samples. Returns (z, v, periods, period, status).
    """
    n, ne = ipar[0], ipar[1]
    om = par[2]
    J = np.zeros(4)
    dur = np.zeros(3)
    r = regime_of(z)
    kf = 0
    rprev = np.full(max_mult + 1, np.inf)
    rprev2 = np.full(max_mult + 1, np.inf)
    next_try = np.zeros(max_mult + 1, dtype=np.int64)
    fails = np.zeros(max_mult + 1, dtype=np.int64)
    scales = np.zeros(2)
    newton_tol = max(1e-2 * tol, 1e-13)
    for per in range(cap):
        z, v, r, kf = advance_period(z, v, r, kf, A, B, E, dur, par, ipar, ka, kp, ea, ep, lz, scales, J)
        px[per] = z + E[kf, 0]
        pv[per] = v + E[kf, 1]
        if (per + 1) % ne != 0:
            continue
        sx = max(scales[0], 1e-12)
        sv = max(scales[1], 1e-3 * sx * om)
        scales[0], scales[1] = 0.0, 0.0
        npts = per + 1
        for q in range(1, max_mult + 1):
            p = q * ne
            res = residual(px, pv, npts, p, sx, sv)
            if res == np.inf:
                break
            rho = 0.0
            if 0.0 < rprev[q] < np.inf:
                rho = max(rho, res / rprev[q])
            if 0.0 < rprev2[q] < np.inf:
                rho = max(rho, rprev[q] / rprev2[q])
            rho_p = min(rho ** q, 0.999)  # contraction over p mesh periods (checks are N_e apart)
            rprev2[q] = rprev[q]
            rprev[q] = res
            if res < tol * (1.0 - rho_p):
                return z, v, npts, p, 1
            if newton and res < newton_start and npts >= next_try[q]:
                ok, zs, vs, it, Jn = newton_orbit(z, v, p, A, B, par, ipar, ka, kp, ea, ep, lz, sx, sv, newton_tol)
                if ok:
                    return zs, vs, npts, p, 2
                if it > 0:  # converged to an unstable orbit of this period: not the attractor, skip p from now
                    next_try[q] = cap
                    continue
                # no convergence yet: back off (longer each time) and let the transient approach further
                fails[q] += 1
                next_try[q] = npts + max(4 * ne, 2 * p) * fails[q]
                break
    return z, v, cap, 0, 3


@njit(**JIT)
def solve_speed(z, v, par, ipar, ka, kp, ea, ep, shared, long, base, cap, tol, period_tol, max_mult, newton, newton_start,
                nonper, out_px, out_pv, stats, dur, decay, lead_from, lead_px, lead_pv, lead_om, join_px, join_pv, kgrid):
    """Transient then steady record at one speed (used by sweeps; simulate calls the parts itself). decay,
    lead_from, lead_px, lead_pv, lead_om, join_px, join_pv: a long forcing period's lead-in (hunting.hunting_solve;
    status hunting.JOINED: nothing recorded, the response is the orbit of join_px, join_pv); kgrid: κ on one mesh
    period's grid for the record's peak mesh force in stats[3] (steady.record), or (2, 0).

    Returns (z, v, transient periods, period (0 = none), status, record periods).
    """
    ne = ipar[1]
    om = par[2]
    hz = np.empty(1)
    hv = np.empty(1)
    hc = np.empty(1, dtype=np.int8)
    if long:  # a long forcing period: coarse tables, transient of about one period
        # the drive offsets are filled as the lead-in and the record reach them (hunting_solve's pending)
        A, B, E, W, F = prepare_long(par, ipar, base[0], base[1], base[2], base[3], base[4], om * om, om, False)
        lz = (W, base[2], base[0], base[1], base[5], F)
        nrec = ne
        rpx = np.empty(nrec + 1)
        rpv = np.empty(nrec + 1)
        z, v, nt, p, status = hunting_solve(z, v, A, B, E, par, ipar, ka, kp, ea, ep, lz, cap, tol, newton,
                                            newton_start, False, hz, hv, hc, rpx, rpv, stats, dur, decay,
                                            lead_from, lead_px, lead_pv, lead_om, join_px, join_pv, True, kgrid)
        if status == JOINED:
            return z, v, nt, p, status, nrec
    else:
        if shared:  # speed-independent tables of a many-harmonic model, scaled (see integrator.base_for)
            A, B, E = prepare_from(par, ipar, base[0], base[1], base[2], base[3], base[4], om * om, om)
        else:
            A, B, E = prepare(par, ipar, ka, kp, ea, ep)
        lz = no_lazy()
        px = np.empty(cap)
        pv = np.empty(cap)
        z, v, nt, p, status = transient(z, v, A, B, E, par, ipar, ka, kp, ea, ep, lz, cap, tol, max_mult, newton,
                                        newton_start, px, pv)
        if p > 0:
            nrec = p
        else:
            nrec = ((nonper + ne - 1) // ne) * ne
        rpx = np.empty(nrec + 1)
        rpv = np.empty(nrec + 1)
        z, v = record(z, v, nrec, A, B, E, par, ipar, ka, kp, ea, ep, lz, False, hz, hv, hc, rpx, rpv, stats, dur,
                      False, np.zeros(4), kgrid)
    if p > 0:
        sx = max(np.max(np.abs(rpx)), 1e-12)
        sv = max(np.max(np.abs(rpv)), 1e-3 * sx * om)
        pm = minimal_period(rpx, rpv, nrec + 1, ne, max_mult, period_tol, sx, sv)
        if pm > 0:
            p = pm
    k = min(p if p > 0 else nrec, out_px.size)
    out_px[:k] = rpx[:k]
    out_pv[:k] = rpv[:k]
    return z, v, nt, p, status, nrec


DIVERGED = 4  # sweep status code of a speed whose response grew without bound


@njit(**JIT)
def lead_after(status, px, pv, speed, om):
    """Where a sweep speed's lead-in starts, from the speed before it (hunting.hunting_solve's lead_from, lead_px,
    lead_pv, lead_om): that speed's record (status, its Poincaré samples px, pv, its speed), or the given state
    after a diverged one (the sweep restarted it from static equilibrium). The sweep kernel and, between its
    calls, solver.sweep use this one rule."""
    if status != DIVERGED:
        return LEAD_RECORD, px, pv, speed
    return LEAD_GIVEN, px, pv, om


@njit(**JIT)
def sweep_kernel(speeds, n, caps, z, v, base_par, ne, m, ka, kp, ea, ep, shared, long, base, tol, period_tol, max_mult, newton,
                 newton_start, nonper, o_max, o_min, o_rms, o_period, o_trans, o_status, o_cf, o_px, o_pv, o_final,
                 decay, lead0, lead0_px, lead0_pv, lead0_om, j_ok, j_max, j_min, j_rms, j_period, j_cf, j_px, j_pv,
                 j_final, kgrid, o_force, j_force):
    """Continuation over `speeds` in the given order: each speed starts from the previous final state. All speeds
    of one call have n coarse steps a mesh period; with `shared` they use the speed-independent `base` tables
    (many-harmonic models), otherwise each speed builds its own; with `long` (a long forcing period,
    integrator.long_forcing) the tables and the transient of solver.hunting; decay: its lead-in hint, carried
    from speed to speed and from call to call; lead0, lead0_px, lead0_pv, lead0_om: where the first speed's
    lead-in starts (hunting.hunting_solve's lead_from …; the next speeds start from their previous one's record);
    j_*: the same speeds swept in the other direction (j_ok[i]: speed i's response there is a periodic record,
    which speed i's lead-in may join: hunting.hunting_solve), copied as speed i's result when it does; kgrid: κ on
    one mesh period's grid (2, n): o_force[i] is then speed i's peak mesh force over its record (steady.record), or
    (2, 0): o_force[i] is NaN."""
    for i in range(speeds.size):
        om = speeds[i]
        par = base_par.copy()
        par[2] = om
        par[3] = 2.0 * math.pi / (om * n)
        ipar = np.array([n, ne, m], dtype=np.int64)
        stats = np.zeros(4)
        dur = np.zeros(3)
        if i == 0:  # the caller's choice (the previous call's last speed, a start from rest, or none)
            lead_from, lead_px, lead_pv, lead_om = lead0, lead0_px, lead0_pv, lead0_om
        else:
            lead_from, lead_px, lead_pv, lead_om = lead_after(o_status[i - 1], o_px[i - 1], o_pv[i - 1],
                                                              speeds[i - 1], om)
        jx, jv = (j_px[i], j_pv[i]) if j_ok[i] else (j_px[i, :0], j_pv[i, :0])
        z, v, nt, p, status, nrec = solve_speed(z, v, par, ipar, ka, kp, ea, ep, shared, long, base, caps[i], tol, period_tol,
                                                max_mult, newton, newton_start, nonper, o_px[i], o_pv[i], stats, dur,
                                                decay, lead_from, lead_px, lead_pv, lead_om, jx, jv, kgrid)
        if status == JOINED:  # the other direction's record of the orbit this lead-in joined
            o_max[i], o_min[i], o_rms[i] = j_max[i], j_min[i], j_rms[i]
            o_period[i], o_trans[i], o_status[i] = j_period[i], nt, 1
            o_cf[i, :] = j_cf[i, :]
            o_px[i, :] = j_px[i, :]
            o_pv[i, :] = j_pv[i, :]
            z, v = j_final[i, 0], j_final[i, 1]
            o_final[i, 0], o_final[i, 1] = z, v
            o_force[i] = j_force[i]
            continue
        o_max[i], o_min[i], o_rms[i] = stats[0], stats[1], stats[2]
        o_period[i], o_trans[i], o_status[i] = p, nt, status
        tot = dur[0] + dur[1] + dur[2]
        o_cf[i, 0], o_cf[i, 1], o_cf[i, 2] = dur[2] / tot, dur[1] / tot, dur[0] / tot
        o_final[i, 0], o_final[i, 1] = z, v
        o_force[i] = stats[3] if kgrid.shape[1] > 0 else np.nan
        if not (abs(z) < DIVERGENCE_BOUND and abs(v) < DIVERGENCE_BOUND and abs(stats[0]) < DIVERGENCE_BOUND
                and abs(stats[1]) < DIVERGENCE_BOUND):  # NaN fails the comparisons too
            # diverged (e.g. a parametric instability with double-sided impacts): mark it and restart the next
            # speed from static equilibrium, so one unbounded speed does not lose the rest of the sweep
            o_status[i] = DIVERGED
            o_max[i], o_min[i], o_rms[i] = np.nan, np.nan, np.nan
            o_period[i] = 0
            o_force[i] = np.nan
            z, v = 0.5 + base_par[1], 0.0
            decay[0] = 0.0
    return z, v


drop_stale_cache(advance)
