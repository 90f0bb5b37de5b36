"""Exact switching integrator for z'' + 2ζz' + κ(τ)g(z) = F − ē''(τ) (numba kernels).

Within one contact regime (drive z > 1/2, free |z| < 1/2, backside z < −1/2) the equation is linear,
s' = M(τ)s + f(τ) with s = (z, z'), so one fixed RK4 step is an affine map s ↦ A s + b. Per speed we precompute,
for every coarse step k of the forcing period and each regime, the affine map of `m` RK4 sub-steps (tables
``A[r, k mod N]`` and ``B[r, k mod N·N_e]``); the steady loop is then 6 multiply-adds a step whatever the number
of harmonics. When z leaves the regime inside a step (either end point on the other side of z = ±1/2, or the
Hermite cubic through the end points poking across while z' changes sign: a graze), the crossing is located by a
Hermite-cubic guess refined by Newton iterations on the RK4 sub-step (bisection safeguard), and the step is
finished from there in the new regime. The vector field is continuous at z = ±1/2 (g(±1/2) = 0 on both sides), so
the tangent of the stroboscopic map is the product of the sub-step matrices (no saltation term).

The tanh smoothing of Eq. (6) (α·2b = Model.smoothing) is integrated without switching, by adaptive Dormand–Prince
inside each coarse step (solver/smooth.py).

Array conventions: harmonics as (C, S) = amplitude·(cos phase, sin phase) arrays ``ka, kp`` (stiffness) and
``ea, ep`` (error); ``par = [2ζ, F, Ω, h, α·2b (0 = exact), ψ]``, ``ipar = [N, N_e, m]`` with h = 2π/(ΩN) the
coarse step, N steps per mesh period, N_e mesh periods per forcing period, m RK4 sub-steps per coarse step.
Regime codes r ∈ {−1, 0, +1}, stored at index r + 1.
"""

import math

import numpy as np

# noqa F401: re-exported, the kernels' public names
from .coefficients import coefs_at, error_at, regime_of, second_derivative_samples  # noqa: F401
from .jit import HOT, JIT  # noqa: F401
from .hunting import LONG_PERIOD, prepare_long
from .rk4 import affine_onfly, base_tables, prepare, prepare_from, rk4_affine  # noqa: F401
from .smooth import step_smooth  # noqa: F401
from .switching import step_exact  # noqa: F401
from .jit import drop_stale_cache

drop_stale_cache(prepare)  # before any cached kernel is loaded (see solver.jit)

# ---------------------------------------------------------------------------------------------- public (Python)
_TABLES: dict = {}
_BASE: dict = {}
BASE_CACHE_BYTES = 128_000_000  # base_for's cache (oldest out first)
FFT_HARMONICS = 32  # above this many harmonics the base tables come from an inverse FFT instead of recurrences


def _series(cc, ss, weights, n_pts):
    """Σ_j w_j (C_j cos 2πjn/P + S_j sin 2πjn/P), n = 0..P (P + 1 points, periodic), by inverse real FFT."""
    out = np.zeros(n_pts // 2 + 1, dtype=complex)
    j = np.arange(1, cc.size + 1)
    keep = j < n_pts // 2  # the grid resolves these (always true for the solver's step choice)
    out[j[keep]] = 0.5 * n_pts * weights[keep] * (cc[keep] - 1j * ss[keep])
    x = np.fft.irfft(out, n=n_pts)
    return np.append(x, x[0])


def shared_tables(packed) -> bool:
    """Whether a model has so many harmonics that speed-independent FFT tables (base_for) are used."""
    return max(packed[2].size, packed[4].size) > FFT_HARMONICS


def base_for(model, n: int, packed, step_samples: bool = False) -> tuple:
    """Speed-independent tables (κ_d, κ_b, g2, g0, g1, et) with ē'' = Ω²·g2, ē = g0, ē' = Ω·g1, for n coarse steps a
    mesh period, by inverse FFT (O(P log P) instead of O(P·harmonics): an error over the hunting cycle has
    thousands of harmonics); cached per model. On a grid that is a fixed fraction of the period the phase of
    every harmonic is independent of Ω. et: the error's node table for off-grid values (coefficients.error_interp),
    d^k ē/du^k for k = 0…4 on the coarse grid of a long forcing period (u in coarse steps), else one row (none).
    g2 is in time order (2m·N·N_e + 1 samples); with step_samples (the tables of a long forcing period,
    hunting.prepare_long) it is instead the node table's d²ē/du², d³ē/du³, d⁴ē/du⁴ in τ units (× (N/2π)²) as
    three contiguous rows of N·N_e + 1, one after the other (1-D, as g2 in time order), from which the tables
    interpolate ē'' within a step (coefficients.node_second_derivative): 2.8 MB for cnh-28-43 instead of 8.3 MB of samples, which every speed's
    tables and every free-flight step read (two sweeps on two cores slowed each other by ~30 % on them)."""
    par, ipar, ka, kp, ea, ep = packed
    m, ne = int(ipar[2]), int(ipar[1])
    key = (model, n, m, step_samples)
    hit = _BASE.get(key)
    if hit is not None:
        return hit
    nf = n * ne
    i = np.arange(1, ka.size + 1)
    psi = float(par[5])
    ca, sa = np.cos(i * psi), np.sin(i * psi)
    kd = 1.0 + _series(ka, kp, np.ones(ka.size), 2 * n * m)
    kb = kd if psi == 0.0 else 1.0 + _series(ka * ca - kp * sa, ka * sa + kp * ca, np.ones(ka.size), 2 * n * m)
    if ne >= LONG_PERIOD:
        # everything from the node table (u in coarse steps, du/dτ = Ω·n/2π): ē'' at the 2m half-sub-step points
        # by its quintic Hermite interpolation (~1e-9 of ē'', as error_interp off the grid), ē and ē' at the nodes
        et = error_nodes(ea, ep, nf)
        per_rad = n / (2.0 * np.pi)
        if step_samples:
            g2 = (et[:, 2:5] * per_rad ** 2).T.ravel()
        else:
            g2 = second_derivative_samples(et, 2 * m) * per_rad ** 2
        g0, g1 = et[:-1, 0].copy(), et[:-1, 1] * per_rad
    else:
        w = np.arange(1, ea.size + 1) / ne
        g2 = -_series(ea, ep, w * w, 2 * nf * m)
        g0 = _series(ea, ep, np.ones(ea.size), nf)[:-1]
        g1 = _series(ep, -ea, w, nf)[:-1]
        et = np.zeros((1, 5))
    hit = (kd, kb, g2, g0, g1, et)
    # at most 32 models and BASE_CACHE_BYTES: a full hunting-cycle spectrum's tables are ~15 MB (cnh-28-43), and a
    # Monte Carlo makes a new model per realisation
    while _BASE and (len(_BASE) >= 32 or sum(a.nbytes for t in _BASE.values() for a in t) + sum(
            a.nbytes for a in hit) > BASE_CACHE_BYTES):
        _BASE.pop(next(iter(_BASE)))
    _BASE[key] = hit
    return hit


def error_nodes(ea, ep, rows: int) -> np.ndarray:
    """(rows + 1, 5): d^k ē/du^k, k = 0…4, at the nodes u = 0…rows of one forcing period (u in node spacings, the
    last row a copy of the first): harmonic j turns 2πj/rows radians a node, so d/du multiplies it by 2πj/rows
    and turns (C, S) into (S, −C)."""
    wu = 2.0 * np.pi * np.arange(1, ea.size + 1) / rows
    out = np.empty((rows + 1, 5))
    coef = ((ea, ep), (ep, -ea), (-ea, -ep), (-ep, ea), (ea, ep))
    for k, (cc, ss) in enumerate(coef):
        out[:, k] = _series(cc, ss, wu ** k, rows)
    return out


def long_forcing(packed, options=None) -> bool:
    """Whether the tables and the transient of a long forcing period (solver.hunting) are used."""
    method = "hunting" if options is None else options.long_period
    return method == "hunting" and shared_tables(packed) and int(packed[1][1]) >= LONG_PERIOD


def tables(model, speed: float, options=None, *, keep: bool = True):
    """(par, ipar, ka, kp, ea, ep, A, B, E, lz) for a model at one speed, cached (a few recent speeds); lz is the
    bundle of lazily used tables (runner.no_lazy when B stores its sub-step rows). keep=False builds them without
    storing them (a caller that needs a speed's tables once: 16 retained speeds of a long forcing period hold
    ~120 MB, and each new table then fills fresh memory pages, 3-4 ms a speed on this VM)."""
    from .options import DEFAULT_OPTIONS, pack, steps_per_period
    from .runner import no_lazy

    options = options or DEFAULT_OPTIONS
    key = (model, float(speed), options)
    hit = _TABLES.get(key)
    if hit is None:
        n = int(steps_per_period(model, speed, options)[0])
        packed = pack(model, speed, n, options)
        om = float(speed)
        if long_forcing(packed, options):
            kd, kb, G, g0, g1, et = base_for(model, n, packed, step_samples=True)
            A, B, E, W, F = prepare_long(packed[0], packed[1], kd, kb, G, g0, g1, om * om, om)
            hit = packed + (A, B, E, (W, G, kd, kb, et, F))
        elif shared_tables(packed):
            hit = packed + prepare_from(packed[0], packed[1], *base_for(model, n, packed)[:5], om * om, om) + (no_lazy(),)
        else:
            hit = packed + prepare(*packed) + (no_lazy(),)
        if keep:
            if len(_TABLES) >= 16:
                _TABLES.pop(next(iter(_TABLES)))
            _TABLES[key] = hit
    return hit


def period_map(model, speed: float, state, n_periods: int = 1, with_jacobian: bool = True, *, options=None,
               start_period: int = 0):
    """The stroboscopic map over n mesh periods and its tangent.

    Args:
        model: a :class:`~solver.model.Model`.
        speed: Ω = ω_m/ω_n (> 0).
        state: (z, z') at τ = 2π·start_period/Ω, z = x̄ − ē the elastic deflection in units of 2b.
        n_periods: mesh periods to integrate (≥ 1).
        with_jacobian: also return the 2x2 tangent ∂state_after/∂state (product of the regime step maps; exact
            for the discrete map, no saltation term since the vector field is continuous at z = ±1/2).
        options: SolverOptions (step choice), default SolverOptions().
        start_period: mesh-period index of the start (only matters when N_e > 1).
    Returns:
        (state_after as a (2,) array, jacobian (2, 2) array or None).
    """
    from .runner import advance
    from .validation import InputError, integer, real

    n_periods = integer("n_periods", n_periods, lo=1)
    z0, v0 = (real("state[0]", state[0]), real("state[1]", state[1]))
    par, ipar, ka, kp, ea, ep, A, B, E, lz = tables(model, speed, options)
    n, ne = int(ipar[0]), int(ipar[1])
    J = np.array([1.0, 0.0, 0.0, 1.0])
    dur = np.zeros(3)
    kf = (int(start_period) % ne) * n
    z, v, r, kf = advance(z0, v0, regime_of(z0), kf, n_periods * n, A, B, bool(with_jacobian), J, dur, par, ipar,
                          ka, kp, ea, ep, lz)
    if not (math.isfinite(z) and math.isfinite(v)):
        raise InputError("state", f"diverged (z = {z}, z' = {v}) at speed {speed}")
    return np.array([z, v]), (J.reshape(2, 2).copy() if with_jacobian else None)
