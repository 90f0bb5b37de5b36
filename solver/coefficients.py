"""Coefficients of the equation as compiled kernels: regime, κ(τ) on both flanks, ē and its derivatives, and the
regime's linear force. Harmonics are held as (C, S) = amplitude·(cos phase, sin phase) arrays (see pack()).

Off-grid values of the error (crossings, turning points, Newton on a sub-step) come either from the harmonic sums
or, for errors with thousands of harmonics (the full hunting-cycle spectrum), from a node table `et` interpolated
by quintic Hermite polynomials (error_interp): one table lookup instead of a sum over every harmonic. An `et` with
fewer than two rows means "no table: sum the harmonics"."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .jit import HOT, JIT


@njit(**HOT)
def regime_of(z):
    """+1 drive contact (z > 1/2), 0 free flight, −1 backside contact (z < −1/2)."""
    if z > 0.5:
        return 1
    if z < -0.5:
        return -1
    return 0


@njit(**HOT)
def _series(total, c1, s1, cc, ss):
    """total + Σ_i C_i cos iθ + S_i sin iθ given cos θ, sin θ (the multiples by complex rotation).

    Summed onto ``total`` term by term, not added to it at the end: the rounding then is what it always was, and
    a multistable response (which basin the transient from rest falls into) does not change with the last bit."""
    ci, si = c1, s1
    for i in range(cc.size):
        total += cc[i] * ci + ss[i] * si
        ci, si = ci * c1 - si * s1, si * c1 + ci * s1
    return total


@njit(inline="always", **HOT)
def _quintic_basis(th):
    """The quintic Hermite basis at θ in [0, 1]: weights of (value, first, second derivative) at the start, then
    at the end of the interval (derivatives in interval units)."""
    t2 = th * th
    t3 = t2 * th
    t4 = t3 * th
    t5 = t4 * th
    return (1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5, th - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
            0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5), 10.0 * t3 - 15.0 * t4 + 6.0 * t5, -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
            0.5 * (t3 - 2.0 * t4 + t5))


@njit(**HOT)
def error_interp(t, om, ne, et):
    """(ē, ē', ē'') at local time t from the node table et (rows + 1, 5): d^k ē/du^k, k = 0…4, at the nodes
    u = 0, 1, …, rows of one forcing period (u in node spacings; the last row repeats the first), by the quintic
    Hermite polynomial through (value, first, second derivative) at both ends of the node interval.

    In node units the table does not depend on the speed (the nodes are a fixed fraction of the forcing period);
    du/dτ = Ω·rows/(2π N_e) turns the derivatives back into τ ones. Interpolation error ≈ max|d⁶ē/du⁶|/46080:
    ~1e-9 of ē'' for nodes on the coarse grid of an error resolved as the step choice resolves it.
    """
    j, rate, h0, h1, h2, h3, h4, h5 = _node_place(t, om, ne, et)
    a0, a1, a2, a3, a4 = et[j, 0], et[j, 1], et[j, 2], et[j, 3], et[j, 4]
    b0, b1, b2, b3, b4 = et[j + 1, 0], et[j + 1, 1], et[j + 1, 2], et[j + 1, 3], et[j + 1, 4]
    e0 = h0 * a0 + h1 * a1 + h2 * a2 + h3 * b0 + h4 * b1 + h5 * b2
    e1 = (h0 * a1 + h1 * a2 + h2 * a3 + h3 * b1 + h4 * b2 + h5 * b3) * rate
    e2 = (h0 * a2 + h1 * a3 + h2 * a4 + h3 * b2 + h4 * b3 + h5 * b4) * (rate * rate)
    return e0, e1, e2


@njit(inline="always", **HOT)
def _node_place(t, om, ne, et):
    """(node interval j, du/dτ, the quintic Hermite weights at the place in it) of local time t in the table et."""
    rows = et.shape[0] - 1
    rate = om * rows / (2.0 * math.pi * ne)
    u = t * rate
    j = int(math.floor(u))
    h0, h1, h2, h3, h4, h5 = _quintic_basis(u - j)
    return j % rows, rate, h0, h1, h2, h3, h4, h5


@njit(inline="always", **HOT)
def _second_derivative(et, j, h0, h1, h2, h3, h4, h5):
    """d²ē/du² in node interval j of the table et at the quintic Hermite weights h (_quintic_basis)."""
    return (h0 * et[j, 2] + h1 * et[j, 3] + h2 * et[j, 4]
            + h3 * et[j + 1, 2] + h4 * et[j + 1, 3] + h5 * et[j + 1, 4])


@njit(inline="always", **HOT)
def node_second_derivative(e2t, w, k, h0, h1, h2, h3, h4, h5):
    """ē'' in node interval k at the quintic Hermite weights h (_quintic_basis) from e2t, the node table's
    d²ē/du², d³ē/du³, d⁴ē/du⁴ scaled to τ and stored as three rows of w = nodes + 1 values one after the other
    (integrator.base_for's step_samples): the tables of a long forcing period read ē'' within a step from here."""
    return (h0 * e2t[k] + h1 * e2t[w + k] + h2 * e2t[2 * w + k]
            + h3 * e2t[k + 1] + h4 * e2t[w + k + 1] + h5 * e2t[2 * w + k + 1])


@njit(inline="always", **HOT)
def second_derivative_interp(t, om, ne, et):
    """ē''(t) alone from the node table et: error_interp's third value (the same sum, so the same bits) without
    its ē and ē', which a crossing's partial RK4 steps do not use."""
    j, rate, h0, h1, h2, h3, h4, h5 = _node_place(t, om, ne, et)
    return _second_derivative(et, j, h0, h1, h2, h3, h4, h5) * (rate * rate)


@njit(**JIT)
def second_derivative_samples(et, per):
    """d²ē/du² at `per` equally spaced points in every node interval of the table et (u in node spacings; rows·per
    + 1 values, the last at the period's end), by the quintic Hermite polynomial of error_interp through
    (d²ē/du², d³ē/du³, d⁴ē/du⁴) at both ends: the solver's ē'' samples of a long forcing period, from the table
    instead of an inverse FFT of rows·per points (a length with a large prime factor: 30 ms for cnh-28-43)."""
    rows = et.shape[0] - 1
    out = np.empty(rows * per + 1)
    for i in range(per):
        th = i / per
        h0, h1, h2, h3, h4, h5 = _quintic_basis(th)
        for j in range(rows):
            out[j * per + i] = _second_derivative(et, j, h0, h1, h2, h3, h4, h5)
    out[rows * per] = et[rows, 2]
    return out


@njit(**HOT)
def coefs_at(t, om, ka, kp, psi, ea, ep, ne, et):
    """κ_drive(t), κ_back(t), ē''(t) at local time t, for off-grid points (ē'' from the table et when it has one).

    Harmonics are held as (C_i, S_i) = a_i (cos φ_i, sin φ_i) in (ka, kp) and (ea, ep), so that
    a_i cos(iθ − φ_i) = C_i cos iθ + S_i sin iθ and cos iθ, sin iθ follow by complex rotation (3 sin/cos pairs in
    all instead of one cosine per harmonic and side).
    """
    th = om * t
    kd = _flank(th, ka, kp)
    kb = kd if psi == 0.0 else _flank(th - psi, ka, kp)
    return kd, kb, _e2_at(t, om, ea, ep, ne, et)


# inline="always": a crossing evaluates these 6-7 times; as calls (a dozen arguments, five of them arrays) they
# took ~250 ns of a ~1.1 µs crossing (measured at Ω = 1 on the full hunting-cycle spectrum, the same bits)
@njit(inline="always", **HOT)
def regime_coefs(r, t, om, ka, kp, psi, ea, ep, ne, et):
    """(κ of regime r, ē'') at local time t: coefs_at's values (the same bits), with only the flank regime r
    touches (none in free flight, κ = 0): a crossing's Newton iterations and partial steps need no more."""
    k = 0.0
    th = om * t
    if r == 1 or (r == -1 and psi == 0.0):
        k = _flank(th, ka, kp)
    elif r == -1:
        k = _flank(th - psi, ka, kp)
    return k, _e2_at(t, om, ea, ep, ne, et)


@njit(inline="always", **HOT)
def _flank(th, ka, kp):
    """κ(τ) of one flank at mesh phase θ (the coast flank: θ − ψ)."""
    return _series(1.0, math.cos(th), math.sin(th), ka, kp)


@njit(inline="always", **HOT)
def _e2_at(t, om, ea, ep, ne, et):
    """ē''(t) (from the table et when it has one)."""
    e2 = 0.0
    if et.shape[0] > 1:
        e2 = second_derivative_interp(t, om, ne, et)
    elif ea.size:
        w0 = om / ne
        ce, se = math.cos(w0 * t), math.sin(w0 * t)
        ci, si = ce, se
        for j in range(ea.size):
            w = (j + 1) * w0
            e2 -= w * w * (ea[j] * ci + ep[j] * si)
            ci, si = ci * ce - si * se, si * ce + ci * se
    return e2


@njit(**HOT)
def error_at(t, om, ea, ep, ne, et):
    """ē(t), ē'(t) (from the table et when it has one)."""
    if et.shape[0] > 1:
        e0, e1, e2 = error_interp(t, om, ne, et)
        return e0, e1
    e0 = 0.0
    e1 = 0.0
    w0 = om / ne
    ce, se = math.cos(w0 * t), math.sin(w0 * t)
    ci, si = ce, se
    for j in range(ea.size):
        w = (j + 1) * w0
        e0 += ea[j] * ci + ep[j] * si
        e1 += w * (ep[j] * ci - ea[j] * si)
        ci, si = ci * ce - si * se, si * ce + ci * se
    return e0, e1


@njit(inline="always", **HOT)
def _force(r, kd, kb, e2, load):
    """(stiffness, constant part) of regime r: z'' = −2ζz' − k z + f."""
    if r == 1:
        return kd, load - e2 + 0.5 * kd
    if r == -1:
        return kb, load - e2 - 0.5 * kb
    return 0.0, load - e2


@njit(inline="always", **HOT)
def regime_force(r, co, load):
    """_force from regime_coefs' co = (κ of regime r, ē'')."""
    return _force(r, co[0], co[0], co[1], load)


@njit(**JIT)
def _harmonic_table(n_pts, dt, om, cc, ss, shift, scale_pow, ne):
    """Σ_i (w_i)^p [C_i cos(w_i t_j − i·shift) + S_i sin(w_i t_j − i·shift)], t_j = j·dt, w_i = i·Ω/N_e.

    The fundamental's phasor by rotation (one dependency chain, re-synchronised with exact cos/sin every 512
    points); harmonic i from harmonic i−1 by a complex product point by point (independent across points, so
    it vectorises); the shift folds into rotated coefficients.
    """
    out = np.zeros(n_pts)
    if cc.size == 0:
        return out
    w0 = om / ne
    c1 = np.empty(n_pts)
    s1 = np.empty(n_pts)
    cd, sd = math.cos(w0 * dt), math.sin(w0 * dt)
    for j0 in range(0, n_pts, 512):
        cr, sr = math.cos(w0 * j0 * dt), math.sin(w0 * j0 * dt)
        for j in range(j0, min(j0 + 512, n_pts)):
            c1[j], s1[j] = cr, sr
            cr, sr = cr * cd - sr * sd, sr * cd + cr * sd
    ci = c1.copy()
    si = s1.copy()
    for i in range(cc.size):
        sc = ((i + 1) * w0) ** scale_pow
        ang = (i + 1) * shift
        ca, sa = math.cos(ang), math.sin(ang)
        a = sc * (cc[i] * ca - ss[i] * sa)  # C cos(x − ang) + S sin(x − ang) = a cos x + b sin x
        b = sc * (cc[i] * sa + ss[i] * ca)
        for j in range(n_pts):
            out[j] += a * ci[j] + b * si[j]
        if i + 1 < cc.size:
            for j in range(n_pts):
                cn = ci[j] * c1[j] - si[j] * s1[j]
                si[j] = si[j] * c1[j] + ci[j] * s1[j]
                ci[j] = cn
    return out
