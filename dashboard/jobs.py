"""What the solver process runs for the dashboard: point solves and progressive sweeps (no viser here).

A request carries the full input by value (a ``solver.case.Case`` or a dimensionless ``Model``), so the same
request gives the same result in any process and its value is the cache key. The Model of a Case (mesh stiffness
by loaded tooth contact analysis, errors from tolerance and seed) is built here, in the worker, and kept in a
small cache: moving the speed slider does not rebuild it.
"""
from __future__ import annotations

import collections
import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from solver.cancel import Cancelled
from solver.model import Model, PhysicalScale

_MODEL_CACHE: collections.OrderedDict = collections.OrderedDict()
_MODEL_CACHE_SIZE = 16


@dataclass(frozen=True)
class PointRequest:
    spec: object  # Case or Model
    speed: float
    initial_state: tuple | None = None  # (z, z') at τ = 0; None: the static equilibrium (rest)


@dataclass(frozen=True)
class SweepRequest:
    spec: object  # Case or Model
    start: float
    stop: float
    points: int
    direction: str = "both"  # forward | backward | both
    reference: bool = True  # also sweep the same gears without errors (when the model has errors)
    coarse_points: int = 0  # first pass (0: about a quarter of points, at least 8); 0 < points skips it if >=


@dataclass
class PointResult:
    response: object  # solver.results.Response
    scale: PhysicalScale | None
    load: float
    model_seconds: float  # building the model (0 when cached)
    solve_seconds: float
    warnings: list[str] = field(default_factory=list)
    model: Model | None = None
    lyapunov: float = float("nan")  # λ₁ per mesh period of the attractor (dashboard.chaos.point_chaos)
    lyapunov_error: float = float("nan")
    zero_one: float = float("nan")  # the 0-1 test's K
    error_rms: float = 0.0  # rms of the composite error ē of the solved model, × 2b (error_rms_um: in µm)
    chaos_pending: bool = False  # the plots' answer sent ahead of λ₁ and K (point: the final result follows)

    @property
    def error_rms_um(self) -> float | None:
        """The rms in µm (None for a dimensionless model: no 2b to scale by)."""
        return None if self.scale is None else self.error_rms * self.scale.backlash_m * 1e6


@dataclass
class SweepBundle:
    """All sweeps of one request at one refinement level."""

    runs: list  # [(label, SweepResult, is_reference)]
    level: int  # 0 coarse, 1 full
    final: bool
    seconds: float
    warnings: list[str] = field(default_factory=list)


def is_heavy(fn: str, request) -> bool:
    """A job's predicted cost class: True for the kinds that take minutes and gigabytes.

    Named assumption: the tanh smoothing (Eq. 6) is the only such kind today. Its adaptive Dormand–Prince steps
    (solver/smooth.py) record on the exact dead zone's grid (no larger results) but cost 25–30x a step: measured on
    cnh-28-43 (this 2-core machine, load 5–7) a point job at Ω = 1.25 takes 0.6 s against 0.04 s exact (most of it
    the λ₁ badge's 300 periods), a 40-speed sweep job (both directions, the no-error reference, the chaos
    analysis) 32 s against 2.6 s. So it still goes to the heavy scheduler, where it cannot hold up the cheap jobs
    of other clients. Everything else (exact dead zone) is a cheap job of a second or less.
    """
    spec = getattr(request, "spec", None)
    if spec is None:
        return False
    if isinstance(spec, Model):
        return spec.smoothing is not None
    return getattr(spec, "smoothing_alpha_per_m", None) is not None


def _model_key(spec):
    return spec if isinstance(spec, Model) else ("case", _case_text(spec))


def _case_text(case) -> str:
    return case.to_toml() if hasattr(case, "to_toml") else repr(case)


def model_of(spec) -> tuple[Model, float]:
    """(Model, seconds spent building it) for a Model or a Case; cached by value."""
    if isinstance(spec, Model):
        return spec, 0.0
    key = _model_key(spec)
    hit = _MODEL_CACHE.get(key)
    if hit is not None:
        _MODEL_CACHE.move_to_end(key)
        return hit, 0.0
    t0 = time.perf_counter()
    model = spec.to_model(full_spectrum=spec.full_spectrum(True))  # the dashboard's default: the whole spectrum
    dt = time.perf_counter() - t0
    _MODEL_CACHE[key] = model
    while len(_MODEL_CACHE) > _MODEL_CACHE_SIZE:
        _MODEL_CACHE.popitem(last=False)
    return model, dt


def warmup() -> None:
    """Compile (or load from numba's cache) the kernels the dashboard uses: the same set the install step caches."""
    from solver.precompile import warm_kernels

    warm_kernels()


def response_warnings(resp) -> list[str]:
    out = []
    status = str(resp.status)
    if status != "periodic" and not status.startswith("periodic"):
        out.append(f"{status.replace('_', ' ')} at Ω = {float(resp.speed):.4g}: {resp.message}")
    if status != "diverged" and not np.all(np.isfinite(resp.x)):  # a diverged status already says so
        out.append(f"diverged at Ω = {float(resp.speed):.4g} (non-finite response)")
    return out


def point(req: PointRequest, ctx=None) -> PointResult:
    from solver.simulate import simulate

    from .chaos import point_chaos
    from .job_budget import check_point_budget

    model, t_model = model_of(req.spec)
    check_point_budget(model, float(req.speed))  # refused before it allocates (dashboard/job_budget.py)
    t0 = time.perf_counter()

    resp = simulate(model, float(req.speed), initial_state=req.initial_state)
    answer = PointResult(resp, model.scale, model.load, t_model, time.perf_counter() - t0, response_warnings(resp),
                         model, error_rms=error_rms(model))
    if resp.status == "unbounded":
        return answer
    if ctx is not None:
        # the plots go out now; λ₁ and K (300 mesh periods iterated: 12-25 ms on a quiet machine, 30-70 ms under
        # load, as long as the solve or longer) follow in the final result, which changes only the badge
        ctx.partial(dataclasses.replace(answer, chaos_pending=True))
    lam, err, k = point_chaos(model, resp)
    return dataclasses.replace(answer, solve_seconds=time.perf_counter() - t0, lyapunov=lam, lyapunov_error=err,
                               zero_one=k)


def error_rms(model: Model) -> float:
    """rms of ē = Σ E_j cos(jΩτ/N_e − γ_j) over its period: √(Σ E_j²/2) (harmonics of distinct frequency)."""
    return float(np.sqrt(sum(a * a for a, _ in model.error) / 2.0))


def section(req, ctx=None):
    """A dense Poincaré section (dashboard.chaos.SectionRequest) with progress, cancellable."""
    from .chaos import dense_section
    from .job_budget import check_section_budget

    model, _ = model_of(req.spec)
    check_section_budget(model, float(req.speed), int(req.points))  # refused before it runs (job_budget.py)
    return dense_section(model, req, ctx)


def _levels(req: SweepRequest) -> list[int]:
    coarse = req.coarse_points or max(8, req.points // 4)
    return [coarse, req.points] if coarse < req.points else [req.points]


def sweep(req: SweepRequest, ctx) -> SweepBundle:
    """Coarse grid first (published as a partial result), then the requested grid; cancellable throughout."""
    from solver.sweep import sweep as run_sweep

    t0 = time.perf_counter()
    model, _ = model_of(req.spec)
    variants = [("", model, False)]
    if req.reference and model.error:
        variants.append((", no errors", model.without_errors(), True))
    directions = ["forward", "backward"] if req.direction == "both" else [req.direction]
    levels = _levels(req)
    total = sum(n for n in levels) * len(variants) * len(directions)
    total += levels[-1] * len(directions)  # the chaos analysis of the final with-error runs reports progress too
    done = 0
    bundle = None
    for level, n in enumerate(levels):
        speeds = np.linspace(req.start, req.stop, n)
        runs, warnings = [], []
        for label, m, is_ref in variants:
            for d in directions:
                if ctx is not None and ctx.should_stop():
                    raise Cancelled()
                base = done

                def progress(k, _t, base=base):
                    if ctx is not None:
                        ctx.progress(base + k, total)

                res = run_sweep(m, speeds, d, progress=progress,  # raises Cancelled when superseded
                                should_stop=(ctx.should_stop if ctx is not None else None))
                done += n
                runs.append((f"{d}{label}", res, is_ref))  # e.g. "backward, no errors"
                bad = int(np.sum(np.asarray(res.period) == 0))
                if bad and not is_ref:
                    warnings.append(f"{d}: {bad} of {n} speeds not periodic")
        final = level == len(levels) - 1
        if final:  # the chaotic class, on the final pass and the with-error runs only (cost: dashboard/chaos.py)
            from .chaos import classify

            stop = ctx.should_stop if ctx is not None else None
            classified = []
            for lab, res, ref in runs:
                if not ref:
                    base = done

                    def progress(k, _t, base=base):  # the status keeps moving while λ₁ is computed
                        if ctx is not None:
                            ctx.progress(base + k, total)

                    res = classify(model, res, should_stop=stop, progress=progress)
                    done += len(res.speed)
                classified.append((lab, res, ref))
            runs = classified
            if stop is not None and stop():
                raise Cancelled()
        bundle = SweepBundle(runs, level, final, time.perf_counter() - t0, warnings)
        if not final and ctx is not None:
            ctx.partial(bundle)
    return bundle
