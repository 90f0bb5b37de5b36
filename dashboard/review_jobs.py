"""Solver-process jobs of the design review: the point solve with the engineer's quantities, and Monte Carlo.

``point``: dashboard.jobs.point plus, for a Case, the mesh stiffness k/STE over a mesh cycle at the torque (the same
``case.stiffness()`` the model was built from: cached in this process) and the dynamic factor K_v of the response
(solver.analysis.dynamic_factor, damping force "in_contact") and, for generated errors, the drawn tooth profiles of
both gears (what the K-chart plots). They ride with the point result, so a gear-data change gives the stiffness
plot, the K-chart, the 3D gears and the time history from one request.

``monte_carlo``: N error realisations from the tolerance (solver.analysis.mc_speed.run), progress per chunk of
speeds, cancellable; the answer is the per-speed statistics (bands, P(contact loss), P(backside impact)).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .jobs import PointResult, model_of
from .jobs import point as plain_point

DAMPING_FORCE = "in_contact"  # the dynamic factor's damping term (docs/engineering.md: the model choice and why)


@dataclass
class ReviewPointResult(PointResult):
    stiffness: object = None  # solver.gears.stiffness.MeshStiffness of the Case (None: a dimensionless model)
    dynamic: object = None  # solver.analysis.dynamic_factor.DynamicFactor (None: not defined, see dynamic_note)
    dynamic_note: str = ""
    drawn: object = None  # DrawnProfiles of generated errors (None: the case's errors are not generated)


@dataclass(frozen=True)
class DrawnProfiles:
    """The generated tooth profiles of both gears (ToothProfiles with their K-charts) and their seed: the part of
    an ErrorSet the K-chart draws (13 kB pickled for 28/43 teeth; the hunting-cycle samples stay behind)."""

    seed: int
    profiles: tuple


def drawn_profiles(case) -> DrawnProfiles | None:
    """The profiles the case's generated errors are drawn from; None for table errors or errors off."""
    if not (case.errors_enabled and case.error_source == "generated" and case.tolerance is not None):
        return None
    return _drawn(case.pair, case.tolerance, int(case.seed), case.n_error_harmonics)


@lru_cache(maxsize=8)  # a speed change solves the same pair again: 3-5 ms of drawing saved per point
def _drawn(pair, tolerance, seed: int, n_harmonics: int) -> DrawnProfiles:
    from solver.manufacturing.generate import ErrorOptions, generate_errors

    options = ErrorOptions(harmonics=n_harmonics)  # as Case.error_harmonics draws them
    es = generate_errors(pair, tolerance, seed, options=options)
    return DrawnProfiles(es.seed, es.profiles)


def point(req, ctx=None) -> ReviewPointResult:
    from solver.analysis.dynamic_factor import dynamic_factor, static_force_N

    spec = req.spec
    early = None if ctx is None else _EarlyReview(ctx, spec)
    res = plain_point(req, early)
    out = _review(res, spec)
    if out.stiffness is None or out.dynamic_note:
        return out
    out.dynamic = dynamic_factor(res.model, res.response, damping=DAMPING_FORCE, static_force_N=static_force_N(spec))
    return out


def _review(res, spec) -> ReviewPointResult:
    """The point's result with the review's quantities except K_v (its note says why there is none)."""
    out = ReviewPointResult(**res.__dict__)
    if not hasattr(spec, "stiffness"):
        out.dynamic_note = "a dimensionless model: no gear pair, no physical forces"
        return out
    out.stiffness = spec.stiffness()
    out.drawn = drawn_profiles(spec)
    if res.model.smoothing is not None:
        out.dynamic_note = "K_v is defined for the exact dead zone (smoothing is on)"
    elif res.response.status in ("diverged", "unbounded"):
        out.dynamic_note = f"no K_v: the response is {res.response.status}"
    return out


class _EarlyReview:
    """The job context for jobs.point: its early answer (the plots, ahead of λ₁ and K) goes out as a review
    result too, K_v still to come (its note says so), so the session holds one kind of result throughout."""

    def __init__(self, ctx, spec):
        self._ctx, self._spec = ctx, spec

    def partial(self, res) -> None:
        out = _review(res, self._spec)
        if out.stiffness is not None and not out.dynamic_note:
            out.dynamic_note = "computing…"
        self._ctx.partial(out)

    def __getattr__(self, name):  # should_stop, progress: the lane's own
        return getattr(self._ctx, name)


@dataclass(frozen=True)
class MonteCarloRequest:
    spec: object  # the Case (errors generated from its tolerance)
    realizations: int
    seed: int
    start: float
    stop: float
    points: int


def monte_carlo(req: MonteCarloRequest, ctx=None):
    """SpeedStatistics (envelope of forward and backward) of N realisations; progress(done, total) per chunk."""
    from solver.analysis.mc_speed import run, statistics
    from solver.manufacturing.generate import ErrorOptions, generate_errors

    case = req.spec
    if case.tolerance is None:
        from solver.validation import InputError

        raise InputError("Monte Carlo", "needs the gears' tolerances (generated errors): this case has none")
    base, _ = model_of(case.replace(errors_enabled=False))

    def make_errors(seed):
        return generate_errors(case.pair, case.tolerance, int(seed),
                               options=ErrorOptions(harmonics=case.n_error_harmonics))

    speeds = np.linspace(req.start, req.stop, req.points)
    result = run(base, make_errors, realizations=req.realizations, seed=req.seed, speeds=speeds,
                 progress=None if ctx is None else ctx.progress,
                 should_stop=None if ctx is None else ctx.should_stop,
                 full_spectrum=case.full_spectrum(True))  # the "Error spectrum" choice, as the point and sweeps
    return statistics(result)
