"""`simulate(model, speed)`: the steady response at one speed.

From the initial state (default: static equilibrium z = 1/2 + F, z' = 0 at τ = 0) the transient runs until the
Poincaré section at τ = 2πn/Ω converges to a periodic orbit (see solver.runner.transient), or the cap; then a
steady record of a whole number of periods is integrated and measured. A response that grows without bound is a
result, not an error: status "diverged", max/min/rms NaN, and the message says where |x̄| passed the bound (the
same status a sweep gives such a speed).
"""
from __future__ import annotations

import math

import numpy as np

from .integrator import long_forcing, tables
from .model import Model
from .options import DEFAULT_OPTIONS, SolverOptions, transient_cap
from .periodicity import minimal_period
from .results import Response
from .hunting import LEAD_GIVEN, LEAD_NONE, hunting_solve
from .runner import DIVERGENCE_BOUND, record, transient
from .steady import NO_FORCE
from .spectrum import amplitude_spectrum
from .validation import InputError, in_range, real

PERIOD_TOL = 1e-6  # relative: two Poincaré samples closer than this are the same point (period detection)
MIN_RECORD_PERIODS = 64  # mesh periods in a simulate() record at least (spectral resolution 1/64 of ω_m)


def check_speed(speed, field: str = "speed") -> float:
    return in_range(field, speed, lo=0.0, lo_open=True, hi=1e4)


def initial(model: Model, initial_state) -> tuple[float, float]:
    """(z, z') to start from: the given state, or the static equilibrium on the drive side."""
    if initial_state is None:
        return model.static_equilibrium(), 0.0
    try:
        z, v = initial_state
    except (TypeError, ValueError):
        raise InputError("initial_state", f"must be (z, z'), got {initial_state!r}") from None
    return real("initial_state[0]", z), real("initial_state[1]", v)


def status_text(code: int, period: int, periods: int, cap: int, max_period: int, ne: int) -> tuple[str, str]:
    if period:
        how = ("the Poincaré section converged" if code == 1 else
               "a nearly converged orbit was polished by Newton's method and found stable")
        return "periodic", f"period {period} mesh period(s) after {periods} transient mesh periods ({how})"
    return "not_periodic", (f"no period up to {max_period * ne} mesh periods found within the cap of {cap} mesh "
                            f"periods (chaotic, quasi-periodic or a very slow transient)")


def growth_text(speed: float, px: np.ndarray, x: np.ndarray, tau: np.ndarray) -> str:
    """Where a diverged response passed the bound and the largest finite |x̄| sampled (Poincaré samples of the
    transient `px`, then the record `x` at times `tau`)."""
    beyond = ~(np.abs(px) < DIVERGENCE_BOUND)  # NaN counts as beyond
    if beyond.any():
        k = int(np.argmax(beyond))
        where = f"|x̄| passed {DIVERGENCE_BOUND:g} backlashes within the first {k + 1} mesh periods of the transient"
    else:
        k = int(np.argmax(~(np.abs(x) < DIVERGENCE_BOUND)))
        where = f"|x̄| passed {DIVERGENCE_BOUND:g} backlashes in the steady record at τ = {tau[k]:.6g}"
    tau_px = 2 * math.pi * np.arange(1, px.size + 1) / speed
    samples, times = np.concatenate([px, x]), np.concatenate([tau_px, tau])
    finite = np.isfinite(samples)
    if finite.any():
        i = int(np.argmax(np.where(finite, np.abs(samples), -1.0)))
        where += f"; largest finite |x̄| sampled {abs(samples[i]):.3g} at τ = {times[i]:.6g}"
    return (f"the response grows without bound at speed {speed:g}: {where} (an instability: raise damping_ratio "
            "or lower the stiffness variation)")


def _record_more(z, v, ne, nrec, A, B, E, par, ipar, ka, kp, ea, ep, lz, hz, hv, hc, rpx, rpv, stats, dur):
    """Record mesh periods ne … nrec − 1 after a first forcing period (filled by hunting_solve) into the same
    arrays; stats (max, min, rms of x̄) and dur (time per regime) cover the whole record. Returns the final (z, v)."""
    n = int(ipar[0])
    more = nrec - ne
    st, du = np.zeros(3), np.zeros(3)
    zf, vf = record(z, v, more, A, B, E, par, ipar, ka, kp, ea, ep, lz, True, hz[ne * n:], hv[ne * n:], hc[ne * n:],
                    rpx[ne:], rpv[ne:], st, du, False, np.zeros(4), NO_FORCE)
    stats[2] = math.sqrt((stats[2] ** 2 * ne + st[2] ** 2 * more) / nrec)
    stats[0], stats[1] = max(stats[0], st[0]), min(stats[1], st[1])
    dur += du
    return zf, vf


def simulate(model: Model, speed: float, *, initial_state=None, options: SolverOptions | None = None) -> Response:
    """The steady response at Ω = speed.

    Args:
        model: the dimensionless model.
        speed: Ω = ω_m/ω_n (> 0).
        initial_state: (z, z') at τ = 0; default the static equilibrium (1/2 + F, 0).
        options: SolverOptions; the defaults choose the step and the transient length from the model.
    Returns:
        Response (see solver.results.Response); status "diverged" when the response grows without bound.
    """
    if not isinstance(model, Model):
        raise InputError("model", f"must be a solver.model.Model, got {type(model).__name__}")
    speed = check_speed(speed)
    options = options or DEFAULT_OPTIONS
    z, v = initial(model, initial_state)
    par, ipar, ka, kp, ea, ep, A, B, E, lz = tables(model, speed, options)
    n, ne = int(ipar[0]), int(ipar[1])
    cap = transient_cap(model, speed, options)
    stats, dur = np.zeros(3), np.zeros(3)
    if long_forcing((par, ipar, ka, kp, ea, ep), options):
        # a long forcing period (solver.hunting): transient and record in one kernel, as in a sweep (the smoothed
        # equation too: before, its records went through runner.transient's sample-by-sample period test)
        # the record is one forcing period, or options.record_periods rounded up to whole forcing periods
        nrec = int(math.ceil((options.record_periods or ne) / ne) * ne)
        px = np.empty(0)
        hz, hv, hc = np.empty(nrec * n), np.empty(nrec * n), np.empty(nrec * n, dtype=np.int8)
        rpx, rpv = np.empty(nrec + 1), np.empty(nrec + 1)
        zf, vf, nt, p, code = hunting_solve(z, v, A, B, E, par, ipar, ka, kp, ea, ep, lz, cap, options.tol,
                                            options.newton, options.newton_start, True, hz, hv, hc, rpx, rpv, stats,
                                            dur, np.zeros(1), LEAD_NONE if initial_state is not None else LEAD_GIVEN,
                                            rpx, rpv, speed, px, px, False, NO_FORCE)  # nothing to join; B filled
        p, code = int(p), int(code)
        if nrec > ne:  # the rest of a longer record: the forcing periods after the first, from its end
            zf, vf = _record_more(zf, vf, ne, nrec, A, B, E, par, ipar, ka, kp, ea, ep, lz, hz, hv, hc, rpx, rpv,
                                  stats, dur)
    else:
        px, pv = np.empty(cap), np.empty(cap)
        z, v, nt, p, code = transient(z, v, A, B, E, par, ipar, ka, kp, ea, ep, lz, cap, options.tol,
                                      options.max_period, options.newton, options.newton_start, px, pv)
        p, code = int(p), int(code)
        want = options.record_periods or max(MIN_RECORD_PERIODS, options.nonperiodic_samples)
        unit = p if p else ne  # a whole number of periods (periodic) or of forcing periods
        nrec = int(math.ceil(want / unit) * unit)
        hz, hv, hc = np.empty(nrec * n), np.empty(nrec * n), np.empty(nrec * n, dtype=np.int8)
        rpx, rpv = np.empty(nrec + 1), np.empty(nrec + 1)
        zf, vf = record(z, v, nrec, A, B, E, par, ipar, ka, kp, ea, ep, lz, True, hz, hv, hc, rpx, rpv, stats, dur,
                        False, np.zeros(4), NO_FORCE)
    diverged = not (abs(zf) < DIVERGENCE_BOUND and abs(vf) < DIVERGENCE_BOUND
                    and np.all(np.abs(stats) < DIVERGENCE_BOUND))  # NaN fails the comparisons too
    if diverged:
        p = 0
    elif p:
        sx = max(float(np.abs(rpx).max()), 1e-12)
        sv = max(float(np.abs(rpv).max()), 1e-3 * sx * speed)
        p = int(minimal_period(rpx, rpv, nrec + 1, ne, options.max_period, PERIOD_TOL, sx, sv)) or p
    h = float(par[3])
    # the record starts at forcing phase 0, nt mesh periods after the start; τ is counted so that it starts at a
    # whole number of forcing periods (τ mod the forcing period is the forcing phase, as the model's harmonics
    # give ē(τ)): a lead-in of K < N_e mesh periods (solver.hunting) began at τ = (N_e − K)·2π/Ω
    start = int(math.ceil(nt / ne) * ne) * n
    tau = (start + np.arange(nrec * n)) * h
    idx = np.arange(nrec * n) % (n * ne)
    err, derr = E[idx, 0], E[idx, 1]
    x = hz + err
    with np.errstate(invalid="ignore", over="ignore"):  # a diverged record holds inf/NaN: its spectrum is NaN
        freq, amp = amplitude_spectrum(x, n)
    total = dur.sum()
    if diverged:
        status, message = "diverged", growth_text(float(speed), px[:int(nt)], x, tau)
        stats[:] = math.nan
    else:
        status, message = status_text(code, p, int(nt), cap, options.max_period, ne)
        if not p:  # the growth-rate test (solver/analysis/validity.py): a growing envelope with λ∞ > 0 is unbounded
            from .analysis.validity import UNBOUNDED, envelope_grows, large_amplitude_growth

            if envelope_grows(rpx) and (lam := large_amplitude_growth(model, speed, options=options)) > 0:
                status, message = UNBOUNDED, (f"the response grows without bound (parametric instability of the "
                                              f"mesh stiffness, growth {lam:.3g} per mesh period at large "
                                              "amplitude): outside the model's validity")
    return Response(
        speed=float(speed), tau=tau, x=x, dx=hv + derr, z=hz.copy(), error=err.copy(), contact=hc,
        contact_fraction=np.array([dur[2], dur[1], dur[0]]) / total,
        poincare_x=rpx[:nrec].copy(), poincare_dx=rpv[:nrec].copy(),
        max=float(stats[0]), min=float(stats[1]), rms=float(stats[2]), peak_to_peak=float(stats[0] - stats[1]),
        period=p or None, spectrum_frequency=freq, spectrum_amplitude=amp, transient_periods=int(nt),
        status=status, message=message, final_state=np.array([zf, vf]), steps_per_period=n, record_periods=nrec)
