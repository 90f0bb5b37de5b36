"""The steady record: one or more mesh periods from forcing phase 0 with the response's extremes located between
grid points (the turning points of x̄), its rms, the Poincaré samples and, optionally, the time history."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .coefficients import error_at, regime_coefs, regime_of
from .jit import HOT
from .rk4 import affine_onfly, sub_offset
from .smooth import step_smooth
from .switching import _hermite, step_exact

# |x̄| beyond a million backlashes has no physical meaning (hundreds of metres for the paper's pairs): the response
# is unbounded (a parametric instability with double-sided impacts, for instance), not a large vibration
DIVERGENCE_BOUND = 1.0e6
# record's kgrid when no mesh-force peak is wanted (κ at no grid point)
NO_FORCE = np.empty((2, 0))


@njit(**HOT)
def _turn_guess(x0, m0, x1, m1):
    """θ in (0, 1) of the turning point of the Hermite cubic through (x0, slope m0), (x1, slope m1); −1 if none."""
    qa, qb = 6 * x0 + 3 * m0 - 6 * x1 + 3 * m1, -6 * x0 - 4 * m0 + 6 * x1 - 2 * m1
    if qa == 0.0:
        return -m0 / qb if qb != 0.0 and 0.0 < -m0 / qb < 1.0 else -1.0
    disc = qb * qb - 4 * qa * m0
    if disc < 0.0:
        return -1.0
    for th in ((-qb - math.sqrt(disc)) / (2 * qa), (-qb + math.sqrt(disc)) / (2 * qa)):
        if 0.0 < th < 1.0:
            return th
    return -1.0


@njit(**HOT)
def _extremum(z, v, r, kf, x0, xd0, x1, xd1, A, B, par, ipar, ka, kp, ea, ep, lz):
    """x̄ at its turning point inside a crossing-free coarse step.

    The Hermite cubic of x̄ picks the RK4 sub-step holding the turning point; the state is carried there by the
    sub-step tables; Newton on x̄'(θ) = 0 then runs on a single partial sub-step (one RK4 step of θ·h/m).
    """
    c, load, om, h, psi = par[0], par[1], par[2], par[3], par[5]
    n, ne, m = ipar[0], ipar[1], ipar[2]
    hs = h / m
    th = _turn_guess(x0, h * xd0, x1, h * xd1)
    if th < 0.0:
        th = xd0 / (xd0 - xd1)
    i = min(m - 1, int(th * m))
    rr = r + 1
    for k in range(i):  # carry the state to the start of sub-step i
        qa = n + (kf % n) * m + k
        bz, bv = sub_offset(rr, kf, k, B, lz, par, ipar)
        z, v = A[rr, qa, 0] * z + A[rr, qa, 1] * v + bz, A[rr, qa, 2] * z + A[rr, qa, 3] * v + bv
    t = kf * h + i * hs
    u = min(max(th * m - i, 1e-6), 1.0)  # position inside the sub-step
    val = x0
    for _ in range(8):
        sub = affine_onfly(t, u * hs, r, par, ka, kp, ea, ep, ne, lz[4])
        zt = sub[0] * z + sub[1] * v + sub[4]
        vt = sub[2] * z + sub[3] * v + sub[5]
        e0, e1 = error_at(t + u * hs, om, ea, ep, ne, lz[4])
        val = zt + e0
        g = vt + e1
        kr, e2 = regime_coefs(r, t + u * hs, om, ka, kp, psi, ea, ep, ne, lz[4])
        gz = zt - 0.5 if r == 1 else (zt + 0.5 if r == -1 else 0.0)
        acc = load - c * vt - kr * gz  # x̄'' = z'' + ē''
        if acc == 0.0:
            break
        du = g / (hs * acc)
        # stay inside this sub-step (the Hermite guess is O(h^4) good: a turning point next door is rare and
        # then the value at the sub-step end, a grid-adjacent point, is kept)
        new = min(max(u - du, 0.0), 1.0)
        if abs(new - u) < 1e-12:
            break
        u = new
    return val


@njit(**HOT)
def record(z, v, nper, A, B, E, par, ipar, ka, kp, ea, ep, lz, hist, hz, hv, hc, px, pv, stats, dur, jac, J, kgrid):
    """Steady record of nper mesh periods from forcing phase 0 (J: its tangent, updated in place when jac).

    Fills px, pv (nper + 1 Poincaré samples, the last at the end), the time history hz, hv, hc (contact) on the
    coarse grid when hist, dur (time per regime) and stats = [max x̄, min x̄, rms x̄]. Returns (z, v).

    kgrid: κ (drive, backside) at the N grid points of one mesh period, (2, N), or (2, 0) for none. Given, stats[3]
    is the peak mesh force over the record, κ g(z) + c z' in contact (solver.analysis.dynamic_factor's force with
    its default in-contact damping), refined by the parabola through the largest grid sample and its neighbours
    as dynamic_factor._peak does on the time history (the record is periodic: its first sample follows its last).
    """
    n = ipar[0]
    nf = n * ipar[1]
    h = par[3]
    smooth = par[4] > 0.0
    r = regime_of(z)
    kf = 0
    x, xd = z + E[0, 0], v + E[0, 1]
    xmax, xmin, sumsq = x, x, 0.0
    force = kgrid.shape[1] > 0
    c = par[0]
    f_first = f_prev = f_before = f_after = 0.0
    f_best = -np.inf
    after = False  # the sample after the largest is still to come
    first_best = False  # the largest is the record's first sample
    for per in range(nper):
        px[per], pv[per] = x, xd
        for s in range(n):
            if hist:
                idx = per * n + s
                hz[idx], hv[idx], hc[idx] = z, v, r
            if force:
                if z > 0.5:
                    f = kgrid[0, s] * (z - 0.5) + c * v
                elif z < -0.5:
                    f = kgrid[1, s] * (z + 0.5) + c * v
                else:
                    f = 0.0
                if after:
                    f_after, after = f, False
                if per == 0 and s == 0:
                    f_first = f
                if f > f_best:  # the first of equal samples, as numpy's argmax
                    f_best, f_before, after = f, f_prev, True
                    first_best = per == 0 and s == 0
                f_prev = f
            sumsq += x * x
            if smooth:
                z1, v1 = step_smooth(z, v, kf, jac, J, dur, par, ipar, ka, kp, ea, ep, lz)
                r1, nc = regime_of(z1), 1
            else:
                z1, v1, r1, nc = step_exact(z, v, r, kf, A, B, jac, J, dur, par, ipar, ka, kp, ea, ep, lz)
            k1 = kf + 1 if kf + 1 < nf else 0
            x1, xd1 = z1 + E[k1, 0], v1 + E[k1, 1]
            if xd * xd1 < 0.0:
                if nc == 0:
                    # the sub-step Newton only where the turning point can move the record's max or min: the
                    # Hermite cubic's value there is O(h⁴) good, far inside a margin of 5 % of the step's swing
                    th = _turn_guess(x, h * xd, x1, h * xd1)
                    guess = _hermite(th if th > 0.0 else 0.5, x, h * xd, x1, h * xd1)
                    margin = 0.05 * (abs(x1 - x) + h * (abs(xd) + abs(xd1)))
                    val = x1
                    if guess + margin >= xmax or guess - margin <= xmin:
                        val = _extremum(z, v, r, kf, x, xd, x1, xd1, A, B, par, ipar, ka, kp, ea, ep, lz)
                else:  # Hermite cubic through (x, x̄') at both ends (a crossing inside: no sub-step Newton)
                    m0, m1 = h * xd, h * xd1
                    qa, qb = 6 * x + 3 * m0 - 6 * x1 + 3 * m1, -6 * x - 4 * m0 + 6 * x1 - 2 * m1
                    val = x1
                    disc = qb * qb - 4 * qa * m0
                    if qa != 0.0 and disc >= 0.0:
                        for th in ((-qb - math.sqrt(disc)) / (2 * qa), (-qb + math.sqrt(disc)) / (2 * qa)):
                            if 0.0 < th < 1.0:
                                t2 = th * th
                                val = ((2 * t2 * th - 3 * t2 + 1) * x + (t2 * th - 2 * t2 + th) * m0
                                       + (-2 * t2 * th + 3 * t2) * x1 + (t2 * th - t2) * m1)
                xmax = max(xmax, val)
                xmin = min(xmin, val)
            xmax = max(xmax, x1)
            xmin = min(xmin, x1)
            z, v, r, kf, x, xd = z1, v1, r1, k1, x1, xd1
    px[nper], pv[nper] = x, xd
    stats[0], stats[1], stats[2] = xmax, xmin, math.sqrt(sumsq / (nper * n))
    if force:
        if after:  # the largest sample is the last: its neighbour after it is the first
            f_after = f_first
        if first_best:  # … or the first: its neighbour before it is the last
            f_before = f_prev
        curv = f_before - 2.0 * f_best + f_after
        stats[3] = f_best if curv >= 0.0 else f_best - 0.125 * (f_after - f_before) ** 2 / curv
    return z, v
