"""RK4 for one contact regime as affine maps s ↦ A s + b, and the per-speed tables of those maps (prepare)."""
from __future__ import annotations

import numpy as np
from numba import njit

from .coefficients import _harmonic_table, _quintic_basis, node_second_derivative, regime_coefs, regime_force
from .jit import HOT, JIT


@njit(**HOT)
def rk4_affine(k0, kh, k1, f0, fh, f1, h, c):
    """The affine map (a00, a01, a10, a11, b0, b1) of one RK4 step of s' = [[0,1],[-k,-c]]s + (0,f)."""
    hh = 0.5 * h
    # stage 1 on Y = [I | 0]; rows (p: z row, q: z' row), columns (z, z', 1)
    K1p0, K1p1, K1p2 = 0.0, 1.0, 0.0
    K1q0, K1q1, K1q2 = -k0, -c, f0
    y0, y1, y2 = 1.0 + hh * K1p0, hh * K1p1, hh * K1p2
    w0, w1, w2 = hh * K1q0, 1.0 + hh * K1q1, hh * K1q2
    K2p0, K2p1, K2p2 = w0, w1, w2
    K2q0, K2q1, K2q2 = -kh * y0 - c * w0, -kh * y1 - c * w1, -kh * y2 - c * w2 + fh
    y0, y1, y2 = 1.0 + hh * K2p0, hh * K2p1, hh * K2p2
    w0, w1, w2 = hh * K2q0, 1.0 + hh * K2q1, hh * K2q2
    K3p0, K3p1, K3p2 = w0, w1, w2
    K3q0, K3q1, K3q2 = -kh * y0 - c * w0, -kh * y1 - c * w1, -kh * y2 - c * w2 + fh
    y0, y1, y2 = 1.0 + h * K3p0, h * K3p1, h * K3p2
    w0, w1, w2 = h * K3q0, 1.0 + h * K3q1, h * K3q2
    K4p0, K4p1, K4p2 = w0, w1, w2
    K4q0, K4q1, K4q2 = -k1 * y0 - c * w0, -k1 * y1 - c * w1, -k1 * y2 - c * w2 + f1
    s = h / 6.0
    return (1.0 + s * (K1p0 + 2.0 * K2p0 + 2.0 * K3p0 + K4p0), s * (K1p1 + 2.0 * K2p1 + 2.0 * K3p1 + K4p1),
            s * (K1q0 + 2.0 * K2q0 + 2.0 * K3q0 + K4q0), 1.0 + s * (K1q1 + 2.0 * K2q1 + 2.0 * K3q1 + K4q1),
            s * (K1p2 + 2.0 * K2p2 + 2.0 * K3p2 + K4p2), s * (K1q2 + 2.0 * K2q2 + 2.0 * K3q2 + K4q2))


@njit(**HOT)
def _compose(a, b):
    """b ∘ a for affine maps stored as 6-tuples."""
    return (b[0] * a[0] + b[1] * a[2], b[0] * a[1] + b[1] * a[3],
            b[2] * a[0] + b[3] * a[2], b[2] * a[1] + b[3] * a[3],
            b[0] * a[4] + b[1] * a[5] + b[4], b[2] * a[4] + b[3] * a[5] + b[5])


@njit(**HOT)
def affine_onfly(t, length, r, par, ka, kp, ea, ep, ne, et):
    """Affine map of one RK4 step of `length` from local time t in regime r (coefficients off the grid: harmonic
    sums, the error from its node table et when it has one)."""
    co = regime_coefs(r, t, par[2], ka, kp, par[5], ea, ep, ne, et)
    return affine_from(t, length, r, co, par, ka, kp, ea, ep, ne, et)[0]


@njit(inline="always", **HOT)  # inlined at a crossing's partial steps, as regime_coefs is
def affine_from(t, length, r, co, par, ka, kp, ea, ep, ne, et):
    """affine_onfly given co = regime_coefs(r, t, …), one harmonic sum fewer. Returns the map and regime r's
    coefficients at t + length (where the next partial step of a crossing starts)."""
    c, load, om, psi = par[0], par[1], par[2], par[5]
    k0, f0 = regime_force(r, co, load)
    kh, fh = regime_force(r, regime_coefs(r, t + 0.5 * length, om, ka, kp, psi, ea, ep, ne, et), load)
    end = regime_coefs(r, t + length, om, ka, kp, psi, ea, ep, ne, et)
    k1, f1 = regime_force(r, end, load)
    return _compose((1.0, 0.0, 0.0, 1.0, 0.0, 0.0), rk4_affine(k0, kh, k1, f0, fh, f1, length, c)), end


@njit(**HOT)
def _rk4_offset(k0, kh, k1, f0, fh, f1, h, c):
    """The offset b of the RK4 map (the constant column of rk4_affine) alone."""
    hh = 0.5 * h
    p1, q1 = 0.0, f0
    y, w = hh * p1, hh * q1
    p2, q2 = w, -kh * y - c * w + fh
    y, w = hh * p2, hh * q2
    p3, q3 = w, -kh * y - c * w + fh
    y, w = h * p3, h * q3
    p4, q4 = w, -k1 * y - c * w + f1
    s = h / 6.0
    return s * (p1 + 2.0 * p2 + 2.0 * p3 + p4), s * (q1 + 2.0 * q2 + 2.0 * q3 + q4)


@njit(**HOT)
def _weights(k0, kh, k1, h, c):
    """W with b = W_0 f0 + W_½ f½ + W_1 f1 (b is linear in the forcing values): (w0z, w0v, w½z, w½v, w1z, w1v)."""
    a0, a1 = _rk4_offset(k0, kh, k1, 1.0, 0.0, 0.0, h, c)
    b0, b1 = _rk4_offset(k0, kh, k1, 0.0, 1.0, 0.0, h, c)
    c0, c1 = _rk4_offset(k0, kh, k1, 0.0, 0.0, 1.0, h, c)
    return a0, a1, b0, b1, c0, c1


@njit(**JIT)
def base_tables(par, ipar, ka, kp, ea, ep):
    """Coefficient tables at one speed by harmonic recurrences: (κ_drive, κ_back) on the 2Nm + 1 half-sub-step
    points of a mesh period, ē'' on the 2·N·N_e·m + 1 points of a forcing period, ē and ē' on the N·N_e coarse
    grid points."""
    om, h, psi = par[2], par[3], par[5]
    n, ne, m = ipar[0], ipar[1], ipar[2]
    nf = n * ne
    hs = h / m
    kd = 1.0 + _harmonic_table(2 * n * m + 1, 0.5 * hs, om, ka, kp, 0.0, 0, 1)
    kb = kd if psi == 0.0 else 1.0 + _harmonic_table(2 * n * m + 1, 0.5 * hs, om, ka, kp, psi, 0, 1)
    e2 = -_harmonic_table(2 * nf * m + 1, 0.5 * hs, om, ea, ep, 0.0, 2, ne)
    e0 = _harmonic_table(nf, h, om, ea, ep, 0.0, 0, ne)
    e1 = _harmonic_table(nf, h, om, ep, -ea, 0.0, 1, ne)  # ē' = Σ w (S cos − C sin)
    return kd, kb, e2, e0, e1


@njit(**JIT)
def prepare(par, ipar, ka, kp, ea, ep):
    """Per-speed tables (A, B, E) straight from the harmonics (see prepare_from)."""
    kd, kb, e2, e0, e1 = base_tables(par, ipar, ka, kp, ea, ep)
    return prepare_from(par, ipar, kd, kb, e2, e0, e1, 1.0, 1.0)


@njit(**JIT)
def prepare_from(par, ipar, kd, kb, g2, g0, g1, s2, s1):
    """Per-speed tables: A (3, N(m+1), 4), B (3, N·N_e(m+1), 2) affine maps (coarse steps, then sub-steps) and
    E (N·N_e, 2) = (ē, ē') at the coarse grid points.

    From coefficient tables with ē'' = s2·g2, ē = g0, ē' = s1·g1: either one speed's (s = 1, base_tables) or the
    speed-independent ones of many-harmonic models (s2 = Ω², s1 = Ω; on a grid that is a fixed fraction of the
    period each harmonic's phase does not depend on Ω; see integrator.base_for)."""
    c, load, om, h = par[0], par[1], par[2], par[3]
    psi = par[5]
    n, ne, m = ipar[0], ipar[1], ipar[2]
    nf = n * ne
    hs = h / m
    e2 = g2 if s2 == 1.0 else s2 * g2
    E = np.empty((nf, 2))
    E[:, 0] = g0
    E[:, 1] = s1 * g1
    if par[4] > 0.0:  # tanh smoothing integrates the nonlinear equation directly: no regime maps needed
        return np.zeros((3, 1, 4)), np.zeros((3, 1, 2)), E
    # rows [0, N) / [0, N·N_e): coarse-step maps; rows N + k·m + i / N·N_e + k·m + i: sub-step i of coarse step k.
    # Within a regime the RK4 map is s ↦ A s + W·(f0, f½, f1): A depends on the stiffness only, the offset is
    # linear in the forcing values. So A and W are computed once per sub-step for the drive side and reused for
    # the coast side when ψ = 0 (same κ), and once for all for free flight (κ = 0); each regime's offset is then
    # three multiply-adds.
    A = np.empty((3, n * (m + 1), 4))
    B = np.empty((3, nf * (m + 1), 2))
    af = rk4_affine(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, hs, c)
    wf = _weights(0.0, 0.0, 0.0, hs, c)
    same_back = psi == 0.0
    comp = np.empty((3, 6))
    for k in range(nf):
        for r in range(3):
            comp[r, 0], comp[r, 1], comp[r, 2], comp[r, 3], comp[r, 4], comp[r, 5] = 1.0, 0.0, 0.0, 1.0, 0.0, 0.0
        for i in range(m):
            j = 2 * (k * m + i)  # index of the sub-step start in the half-sub-step grid
            jk = j % (2 * n * m)
            ad = rk4_affine(kd[jk], kd[jk + 1], kd[jk + 2], 0.0, 0.0, 0.0, hs, c)
            wd = _weights(kd[jk], kd[jk + 1], kd[jk + 2], hs, c)
            if same_back:
                ab, wb = ad, wd
            else:
                ab = rk4_affine(kb[jk], kb[jk + 1], kb[jk + 2], 0.0, 0.0, 0.0, hs, c)
                wb = _weights(kb[jk], kb[jk + 1], kb[jk + 2], hs, c)
            for r in range(3):
                if r == 2:
                    a, w = ad, wd
                    f0, fh, f1 = (load - e2[j] + 0.5 * kd[jk], load - e2[j + 1] + 0.5 * kd[jk + 1],
                                  load - e2[j + 2] + 0.5 * kd[jk + 2])
                elif r == 0:
                    a, w = ab, wb
                    f0, fh, f1 = (load - e2[j] - 0.5 * kb[jk], load - e2[j + 1] - 0.5 * kb[jk + 1],
                                  load - e2[j + 2] - 0.5 * kb[jk + 2])
                else:
                    a, w = af, wf
                    f0, fh, f1 = load - e2[j], load - e2[j + 1], load - e2[j + 2]
                b0 = w[0] * f0 + w[2] * fh + w[4] * f1
                b1 = w[1] * f0 + w[3] * fh + w[5] * f1
                if k < n:
                    q = n + k * m + i
                    A[r, q, 0], A[r, q, 1], A[r, q, 2], A[r, q, 3] = a[0], a[1], a[2], a[3]
                q = nf + k * m + i
                B[r, q, 0], B[r, q, 1] = b0, b1
                # compose into the coarse map: new = sub ∘ comp
                c0, c1, c2, c3, c4, c5 = comp[r, 0], comp[r, 1], comp[r, 2], comp[r, 3], comp[r, 4], comp[r, 5]
                comp[r, 0], comp[r, 1] = a[0] * c0 + a[1] * c2, a[0] * c1 + a[1] * c3
                comp[r, 2], comp[r, 3] = a[2] * c0 + a[3] * c2, a[2] * c1 + a[3] * c3
                comp[r, 4], comp[r, 5] = a[0] * c4 + a[1] * c5 + b0, a[2] * c4 + a[3] * c5 + b1
        for r in range(3):
            if k < n:
                A[r, k, 0], A[r, k, 1], A[r, k, 2], A[r, k, 3] = comp[r, 0], comp[r, 1], comp[r, 2], comp[r, 3]
            B[r, k, 0], B[r, k, 1] = comp[r, 4], comp[r, 5]
    return A, B, E


@njit(inline="always", **HOT)
def _sample(e2t, w, k, th):
    """ē'' (per Ω²) at fraction th of coarse step k from the node rows e2t (w values a row)."""
    h0, h1, h2, h3, h4, h5 = _quintic_basis(th)
    return node_second_derivative(e2t, w, k, h0, h1, h2, h3, h4, h5)


@njit(**HOT)
def sub_offset(rr, kf, i, B, lz, par, ipar):
    """Offset (b_z, b_v) of RK4 sub-step i of coarse step kf in regime rr − 1.

    From B's sub-step rows when it has them (prepare_from); tables of a long forcing period keep coarse rows only
    (prepare_long) and the offset is W·(f0, f½, f1) from lz = (W, e2t, κ_d, κ_b, et, F), the ē'' samples of the
    sub-step interpolated from the node rows e2t (coefficients.node_second_derivative: the same sums as prepare_from's
    samples, from node values scaled before instead of after)."""
    n, ne, m = ipar[0], ipar[1], ipar[2]
    nf = n * ne
    if B.shape[1] > nf:
        q = nf + kf * m + i
        return B[rr, q, 0], B[rr, q, 1]
    W, e2t, kd, kb = lz[0], lz[1], lz[2], lz[3]
    w = W[rr, (kf % n) * m + i]
    jk = (2 * (kf * m + i)) % (2 * n * m)
    g0 = _sample(e2t, nf + 1, kf, (2 * i) / (2 * m))
    gh = _sample(e2t, nf + 1, kf, (2 * i + 1) / (2 * m))
    g1 = _sample(e2t, nf + 1, kf, (2 * i + 2) / (2 * m))
    s2, load = par[2] * par[2], par[1]
    if rr == 2:
        f0, fh, f1 = (load - s2 * g0 + 0.5 * kd[jk], load - s2 * gh + 0.5 * kd[jk + 1],
                      load - s2 * g1 + 0.5 * kd[jk + 2])
    elif rr == 0:
        f0, fh, f1 = (load - s2 * g0 - 0.5 * kb[jk], load - s2 * gh - 0.5 * kb[jk + 1],
                      load - s2 * g1 - 0.5 * kb[jk + 2])
    else:
        f0, fh, f1 = load - s2 * g0, load - s2 * gh, load - s2 * g1
    return w[0] * f0 + w[2] * fh + w[4] * f1, w[1] * f0 + w[3] * fh + w[5] * f1
