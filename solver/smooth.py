"""The tanh-smoothed equation (Eq. 6 of the paper): an adaptive Dormand–Prince 5(4) integration inside each coarse
step, with the variational equation for the tangent.

Named assumption, measured (docs/solver.md, "Tanh smoothing"): the smoothed equation is NOT stiff. ∂z''/∂z =
−κ(τ)·g'(z) with g'(z) = ½(1 + tanh a) + ½·a·(1 − tanh² a) ∈ [−0.100, 1.100] for any α (a = α(z ∓ b)), so the
eigenvalues of the 2x2 Jacobian stay within |λ| ≤ sqrt(1.1·max κ) ≈ 1.2 for the Table 1 pair: no fast decaying
mode, stiffness ratio ~1 (scipy's LSODA, which switches to BDF when it detects stiffness, stays in its
non-stiff Adams mode: 0 Jacobian evaluations over 40 mesh periods at Ω = 1 and 1.5). What is hard is the kink:
g''(z) reaches α·2b (3.1e4 at the paper's α = 1e8 /m) in a band |z ∓ 1/2| ≲ 20/(α·2b). z'' stays continuous
across it, so for a step much longer than the band the crossing is a jump of z''' (by κ·z'), whose local error
O(h³·κ|z'|) limits the step there whatever α is: measured 582–625 steps a mesh period (Ω = 1) for α·2b = 10 to
1e12. A fixed step fine enough for the band everywhere (the former plain RK4: 193,938 steps a mesh period at
Ω = 1) spends almost all its work where the equation is linear. An implicit or Rosenbrock method would buy
nothing (its step is limited by the same local error at the kink, at a higher cost a step), so the integrator
made for this problem is an explicit embedded pair with error control: large steps where the equation is
linear, short ones only around the kinks.

Structure: the solver's coarse grid (N steps a mesh period, the exact path's N: solver.options.steps_per_period)
stays the output grid; each coarse step is integrated adaptively from its start. Every coarse step starts with
the whole step as its first trial, without memory of the previous step's size, so the coarse-step map depends on
(z, z', grid index) alone: the Poincaré map is a function of the state (the period test and Newton need that).
The tangent is the variational equation integrated by the same accepted steps (the exact derivative of the
discrete map for that step sequence; the step choice itself is not differentiated).
"""
from __future__ import annotations

import math

from numba import njit

from .coefficients import coefs_at, regime_of
from .jit import HOT

# Error control on (z, z'), both O(1) in units of the backlash. Why 1e-12: Newton on the period map (runner) needs
# the tangent to be the derivative of the map it iterates; the step choice depends on the state, so the two differ
# by ~ tolerance × (its sensitivity at the kink). Measured (Ω = 1.5, period 2): at 1e-10 they differed by 0.14 and
# Newton converged only linearly (transient 217 mesh periods against 51 exact), at 1e-12 by 1e-4 (51, as exact);
# 1e-12 costs 613 steps a mesh period at Ω = 1 against 280 at 1e-10.
SMOOTH_RTOL = 1e-12
SMOOTH_ATOL = 1e-12
_MIN_STEP_FRACTION = 1e-13  # of the coarse step: a step this small is accepted as is (no endless rejection)

# Dormand–Prince 5(4) coefficients (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Table II.5.2)
_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63, _A64, _A65 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0
_B1, _B3, _B4, _B5, _B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
_E1, _E3, _E4, _E5, _E6, _E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0,
                                -1.0 / 40.0)


@njit(**HOT)
def _smooth_rhs(z, v, kd, kb, e2, c, load, alpha):
    """Eq. (6) smoothing: z'' and ∂z''/∂z (∂z''/∂z' = −c)."""
    a1 = alpha * (z - 0.5)
    a2 = -alpha * (z + 0.5)
    t1 = math.tanh(a1)
    t2 = math.tanh(a2)
    g1 = 0.5 * (z - 0.5) * (1.0 + t1)
    g2 = 0.5 * (z + 0.5) * (1.0 + t2)
    s1, s2 = 1.0 - t1 * t1, 1.0 - t2 * t2
    # outside the band tanh is ±1 to the last bit: the a·(1 − tanh²) term is 0 there, also when a is huge (no ∞·0)
    d1 = 0.5 * (1.0 + t1) + (0.5 * a1 * s1 if s1 > 0.0 else 0.0)
    d2 = 0.5 * (1.0 + t2) + (0.5 * a2 * s2 if s2 > 0.0 else 0.0)
    return -c * v - kd * g1 - kb * g2 + load - e2, -(kd * d1 + kb * d2)


@njit(**HOT)
def _accel(t, z, v, par, ka, kp, ea, ep, ne, et):
    """(z'', ∂z''/∂z) at local time t."""
    kd, kb, e2 = coefs_at(t, par[2], ka, kp, par[5], ea, ep, ne, et)
    return _smooth_rhs(z, v, kd, kb, e2, par[0], par[1], par[4])


@njit(**HOT)
def _tangent_column(y0, y1, hs, c, d1, d2, d3, d4, d5, d6):
    """One column (δz, δz') of the tangent carried over a DP5 step: the same stages on δ' = (δz', d·δz − c·δz'),
    d the stage's ∂z''/∂z."""
    l1z, l1v = y1, d1 * y0 - c * y1
    q0, q1 = y0 + hs * _A21 * l1z, y1 + hs * _A21 * l1v
    l2z, l2v = q1, d2 * q0 - c * q1
    q0, q1 = y0 + hs * (_A31 * l1z + _A32 * l2z), y1 + hs * (_A31 * l1v + _A32 * l2v)
    l3z, l3v = q1, d3 * q0 - c * q1
    q0 = y0 + hs * (_A41 * l1z + _A42 * l2z + _A43 * l3z)
    q1 = y1 + hs * (_A41 * l1v + _A42 * l2v + _A43 * l3v)
    l4z, l4v = q1, d4 * q0 - c * q1
    q0 = y0 + hs * (_A51 * l1z + _A52 * l2z + _A53 * l3z + _A54 * l4z)
    q1 = y1 + hs * (_A51 * l1v + _A52 * l2v + _A53 * l3v + _A54 * l4v)
    l5z, l5v = q1, d5 * q0 - c * q1
    q0 = y0 + hs * (_A61 * l1z + _A62 * l2z + _A63 * l3z + _A64 * l4z + _A65 * l5z)
    q1 = y1 + hs * (_A61 * l1v + _A62 * l2v + _A63 * l3v + _A64 * l4v + _A65 * l5v)
    l6z, l6v = q1, d6 * q0 - c * q1
    return (y0 + hs * (_B1 * l1z + _B3 * l3z + _B4 * l4z + _B5 * l5z + _B6 * l6z),
            y1 + hs * (_B1 * l1v + _B3 * l3v + _B4 * l4v + _B5 * l5v + _B6 * l6v))


@njit(**HOT)
def step_smooth(z, v, kf, jac, J, dur, par, ipar, ka, kp, ea, ep, lz):
    """One coarse step of the tanh-smoothed equation by adaptive Dormand–Prince 5(4) (error control on z, z' to
    SMOOTH_RTOL/ATOL); J updated by the variational equation on the accepted steps when jac; dur gets each accepted
    step's time in the regime of its start. The error from the node table lz[4] when it has one."""
    c, h = par[0], par[3]
    ne = ipar[1]
    et = lz[4]
    t0 = kf * h
    hmin = _MIN_STEP_FRACTION * h
    done = 0.0
    hs = h  # first trial: the whole coarse step (no memory of the previous step: see the module docstring)
    a1, d1 = _accel(t0, z, v, par, ka, kp, ea, ep, ne, et)
    rejected = False
    while True:
        last = done + hs >= h or h - done - hs < hmin
        if last:
            hs = h - done  # land on the grid point
        t = t0 + done
        v1 = v
        z2, v2 = z + hs * _A21 * v1, v + hs * _A21 * a1
        a2, d2 = _accel(t + _C2 * hs, z2, v2, par, ka, kp, ea, ep, ne, et)
        z3, v3 = z + hs * (_A31 * v1 + _A32 * v2), v + hs * (_A31 * a1 + _A32 * a2)
        a3, d3 = _accel(t + _C3 * hs, z3, v3, par, ka, kp, ea, ep, ne, et)
        z4 = z + hs * (_A41 * v1 + _A42 * v2 + _A43 * v3)
        v4 = v + hs * (_A41 * a1 + _A42 * a2 + _A43 * a3)
        a4, d4 = _accel(t + _C4 * hs, z4, v4, par, ka, kp, ea, ep, ne, et)
        z5 = z + hs * (_A51 * v1 + _A52 * v2 + _A53 * v3 + _A54 * v4)
        v5 = v + hs * (_A51 * a1 + _A52 * a2 + _A53 * a3 + _A54 * a4)
        a5, d5 = _accel(t + _C5 * hs, z5, v5, par, ka, kp, ea, ep, ne, et)
        z6 = z + hs * (_A61 * v1 + _A62 * v2 + _A63 * v3 + _A64 * v4 + _A65 * v5)
        v6 = v + hs * (_A61 * a1 + _A62 * a2 + _A63 * a3 + _A64 * a4 + _A65 * a5)
        a6, d6 = _accel(t + hs, z6, v6, par, ka, kp, ea, ep, ne, et)
        zn = z + hs * (_B1 * v1 + _B3 * v3 + _B4 * v4 + _B5 * v5 + _B6 * v6)
        vn = v + hs * (_B1 * a1 + _B3 * a3 + _B4 * a4 + _B5 * a5 + _B6 * a6)
        a7, d7 = _accel(t + hs, zn, vn, par, ka, kp, ea, ep, ne, et)  # FSAL: the next step's first stage
        ez = hs * (_E1 * v1 + _E3 * v3 + _E4 * v4 + _E5 * v5 + _E6 * v6 + _E7 * vn)
        ev = hs * (_E1 * a1 + _E3 * a3 + _E4 * a4 + _E5 * a5 + _E6 * a6 + _E7 * a7)
        err = max(abs(ez) / (SMOOTH_ATOL + SMOOTH_RTOL * max(abs(z), abs(zn))),
                  abs(ev) / (SMOOTH_ATOL + SMOOTH_RTOL * max(abs(v), abs(vn))))
        if not math.isfinite(err):  # a diverged state: hand it on (the callers detect divergence)
            return zn, vn
        if err <= 1.0 or hs <= hmin:
            if jac:
                for col in range(2):
                    J[col], J[2 + col] = _tangent_column(J[col], J[2 + col], hs, c, d1, d2, d3, d4, d5, d6)
            dur[regime_of(z) + 1] += hs
            done += hs
            z, v, a1, d1 = zn, vn, a7, d7
            fac = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err ** -0.2))
            if rejected:
                fac = min(fac, 1.0)
            rejected = False
            if last:
                break
        else:
            fac = max(0.2, 0.9 * err ** -0.2)
            rejected = True
        hs *= fac
    return z, v
