"""The tanh-smoothed equation (Eq. 6 of the paper) by plain RK4, with the variational equation for the tangent."""
from __future__ import annotations

import math

from numba import njit

from .coefficients import coefs_at, regime_of
from .jit import HOT


@njit(**HOT)
def _smooth_rhs(z, v, kd, kb, e2, c, load, alpha):
    """Eq. (6) smoothing: z'' and ∂z''/∂z (∂z''/∂z' = −c)."""
    a1 = alpha * (z - 0.5)
    a2 = -alpha * (z + 0.5)
    t1 = math.tanh(a1)
    t2 = math.tanh(a2)
    g1 = 0.5 * (z - 0.5) * (1.0 + t1)
    g2 = 0.5 * (z + 0.5) * (1.0 + t2)
    d1 = 0.5 * (1.0 + t1) + 0.5 * a1 * (1.0 - t1 * t1)
    d2 = 0.5 * (1.0 + t2) + 0.5 * a2 * (1.0 - t2 * t2)
    return -c * v - kd * g1 - kb * g2 + load - e2, -(kd * d1 + kb * d2)


@njit(**HOT)
def step_smooth(z, v, kf, jac, J, dur, par, ipar, ka, kp, ea, ep, lz):
    """One coarse step (m RK4 sub-steps) of the tanh-smoothed equation; J updated by the variational RK4 (the
    error from the node table lz[4] when it has one)."""
    c, load, om, h, alpha, psi = par[0], par[1], par[2], par[3], par[4], par[5]
    ne, m = ipar[1], ipar[2]
    hs = h / m
    t0 = kf * h
    et = lz[4]
    dur[regime_of(z) + 1] += h
    for i in range(m):
        t = t0 + i * hs
        kd, kb, e2 = coefs_at(t, om, ka, kp, psi, ea, ep, ne, et)
        a1, dz1 = _smooth_rhs(z, v, kd, kb, e2, c, load, alpha)
        kd, kb, e2 = coefs_at(t + 0.5 * hs, om, ka, kp, psi, ea, ep, ne, et)
        z2, v2 = z + 0.5 * hs * v, v + 0.5 * hs * a1
        a2, dz2 = _smooth_rhs(z2, v2, kd, kb, e2, c, load, alpha)
        z3, v3 = z + 0.5 * hs * v2, v + 0.5 * hs * a2
        a3, dz3 = _smooth_rhs(z3, v3, kd, kb, e2, c, load, alpha)
        kd, kb, e2 = coefs_at(t + hs, om, ka, kp, psi, ea, ep, ne, et)
        z4, v4 = z + hs * v3, v + hs * a3
        a4, dz4 = _smooth_rhs(z4, v4, kd, kb, e2, c, load, alpha)
        if jac:
            # variational RK4: stage tangents dY (2x2) and dK = Df(Y) dY, Df = [[0, 1], [dz, -c]]
            for col in range(2):
                y0, y1 = J[col], J[2 + col]
                k1z, k1v = y1, dz1 * y0 - c * y1
                q0, q1 = y0 + 0.5 * hs * k1z, y1 + 0.5 * hs * k1v
                k2z, k2v = q1, dz2 * q0 - c * q1
                q0, q1 = y0 + 0.5 * hs * k2z, y1 + 0.5 * hs * k2v
                k3z, k3v = q1, dz3 * q0 - c * q1
                q0, q1 = y0 + hs * k3z, y1 + hs * k3v
                k4z, k4v = q1, dz4 * q0 - c * q1
                J[col] = y0 + hs / 6.0 * (k1z + 2 * k2z + 2 * k3z + k4z)
                J[2 + col] = y1 + hs / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        z, v = z + hs / 6.0 * (v + 2 * v2 + 2 * v3 + v4), v + hs / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
    return z, v
