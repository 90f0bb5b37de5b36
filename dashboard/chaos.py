"""Chaos for the dashboard: the sweeps' chaotic class, the point solve's λ₁ / K badge, and a dense Poincaré section
(thousands of points, as the paper's Figs. 9–10), all computed in the solver lane (dashboard.jobs).

Cost (benchmarks/bench_chaos.py): the analysis iterates the mesh-period map `CHAOS_ITERATIONS` times per speed in
Python, ~30–80× a 120-speed sweep; so it runs on the final pass only (never the coarse one), on the with-error
runs only, and stops when the sweep is superseded.

Two kinds of model cost far more to iterate (`_costly`): a long forcing period (the whole error spectrum, N_e =
1204 mesh periods for cnh-28-43) is iterated in whole forcing periods, at least 10 of them
(solver.analysis.sweep_analysis): 379 s for a 120-speed bundle; the tanh smoothing (Eq. 6) takes adaptive steps,
~1 ms a mesh period (solver/smooth.py): a 120-speed bundle did not finish in 10 minutes. There a speed whose
response the solver found periodic is regular without iterating: a period is accepted only for an attracting
orbit (the forward transient settled on it, or Newton's orbit had both multipliers inside the unit circle:
solver/hunting.py, solver/runner.newton_orbit), so λ₁ < 0. Only the other speeds are iterated; the point solve's
λ₁ likewise. The exact dead zone with the mesh harmonics (the default) iterates every speed: it is cheap there.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from solver.analysis.lyapunov import CHAOS_THRESHOLD, lyapunov_exponents
from solver.analysis.maps import mesh_map, section_x_bar
from solver.analysis.zero_one import zero_one_test
from solver.results import SweepResult
from solver.validation import InputError

# Mesh periods per speed for λ₁ and K: with 300 the standard error of a periodic λ₁ is ~1/300 and the 0-1 test
# has 300 samples (≥ 100 needed); the chaotic band of cnh-28-43-chaos is found with it as with 500.
CHAOS_ITERATIONS = 300
# The point solve's badge, from the response's final state: 300 periods cost ~10 ms warm, 5× the solve itself (1000
# cost 27 ms and slowed the point lane under the classroom load test); λ₁ of a periodic orbit is ≤ −0.02 ≫ 1/300.
BADGE_ITERATIONS = 300
# A dense section: this many mesh periods after the response's final state (the paper's Figs. 9–10 show a few
# thousand points).
SECTION_POINTS = 5000


@dataclass(frozen=True, eq=False)
class ClassifiedSweep(SweepResult):
    """A SweepResult with its chaos analysis per speed (NaN where not computed: flagged or stopped speeds); the
    export writes the three arrays with the sweep (JSON null for NaN)."""

    _KINDS = {**SweepResult._KINDS, "lyapunov": "a", "zero_one": "a", "chaotic": "ia"}
    lyapunov: np.ndarray = field(default=None)
    zero_one: np.ndarray = field(default=None)
    chaotic: np.ndarray = field(default=None)


def classify(model, res: SweepResult, *, should_stop=None, progress=None,
             iterations: int = CHAOS_ITERATIONS) -> ClassifiedSweep:
    """λ₁, K and the chaotic flag per speed of one sweep (the data speeds only); progress(done, total) per speed."""
    from solver.analysis.sweep_analysis import analyze_sweep

    data = np.array([str(s) in ("periodic", "not_periodic") for s in res.status])
    # flagged speeds: no analysis; where iterating is costly a periodic speed is regular (module docstring)
    iterate = data & ~(_costly(model) & np.array([str(s) == "periodic" for s in res.status], dtype=bool))
    fs = np.where(iterate[:, None], np.asarray(res.final_state, float), np.nan)
    an = analyze_sweep(model, dataclasses.replace(res, final_state=fs), iterations=iterations,
                       should_stop=should_stop, progress=progress)
    base = {f.name: getattr(res, f.name) for f in dataclasses.fields(SweepResult)}
    return ClassifiedSweep(**base, lyapunov=an.lyapunov, zero_one=an.zero_one, chaotic=an.chaotic & data)


def _long(model) -> bool:
    from solver.hunting import LONG_PERIOD

    return model.error_period_mesh_cycles >= LONG_PERIOD


def _costly(model) -> bool:
    """Whether a periodic speed is taken as regular without iterating (module docstring)."""
    return _long(model) or model.smoothing is not None


def point_chaos(model, resp, *, iterations: int = BADGE_ITERATIONS) -> tuple[float, float, float]:
    """(λ₁ per mesh period, its standard error, K) of the point solve's attractor (NaN if it diverged, or if it
    is periodic where iterating is costly: regular without iterating, see the module docstring)."""
    ne = model.error_period_mesh_cycles
    if _costly(model) and resp.period:
        return math.nan, math.nan, math.nan
    step = mesh_map(model, float(resp.speed), cycle=ne > 1)
    try:
        lya = lyapunov_exponents(step, np.asarray(resp.final_state, float), iterations=iterations, both=False)
    except InputError:
        return math.nan, math.nan, math.nan
    if lya.diverged:
        return math.nan, math.nan, math.nan
    section = lya.orbit[ne - 1::ne]
    k = zero_one_test(section_x_bar(model, float(resp.speed), section, 0)) if len(section) >= 100 else math.nan
    return float(lya.largest), float(lya.standard_error), float(k)


def chaos_badge(result) -> str:
    """'chaotic: λ₁ = +0.031 /T, K = 0.99' or 'regular: λ₁ = −0.021 /T, K = 0.02' for a PointResult (with λ₁, K)."""
    lam, err, k = (getattr(result, n, math.nan) for n in ("lyapunov", "lyapunov_error", "zero_one"))
    if getattr(result, "chaos_pending", False):
        return "λ₁: computing…"
    if lam is None or not math.isfinite(lam):
        model, resp = getattr(result, "model", None), getattr(result, "response", None)
        if model is not None and resp is not None and _costly(model) and getattr(resp, "period", None):
            if _long(model):
                return f"regular: periodic over the hunting cycle ({resp.period} T)"
            return f"regular: periodic ({resp.period} T), an attracting orbit (not iterated)"
        return "λ₁: not computed"
    chaotic = lam > max(CHAOS_THRESHOLD, 3.0 * (err if math.isfinite(err) else 0.0))
    ktxt = f", K = {k:.2f}" if k is not None and math.isfinite(k) else ""
    return f"{'chaotic' if chaotic else 'regular'}: λ₁ = {lam:+.3f} /T{ktxt}"


@dataclass(frozen=True)
class SectionRequest:
    """A dense Poincaré section at one speed, from the point solve's final state."""

    spec: object  # Case or Model
    speed: float
    state: tuple  # (z, z') at a forcing-period boundary
    points: int = SECTION_POINTS


@dataclass
class SectionResult:
    speed: float
    x_bar: np.ndarray  # x̄ at τ = k·T_mesh
    dx_bar: np.ndarray
    seconds: float


def dense_section(model, req: SectionRequest, ctx=None) -> SectionResult:
    """`points` Poincaré samples (x̄, x̄') of ``model`` (the request's, built by the job) once a mesh period, in
    chunks with progress; cancellable."""
    import time

    from solver.integrator import period_map

    from solver.cancel import Cancelled

    t0 = time.perf_counter()
    ne = model.error_period_mesh_cycles
    state = np.asarray(req.state, float)
    out = np.empty((int(req.points), 2))
    chunk = 100
    for i in range(int(req.points)):
        if ctx is not None and i % chunk == 0:
            if ctx.should_stop():
                raise Cancelled()
            ctx.progress(i, int(req.points))
        state, _ = period_map(model, float(req.speed), state, n_periods=1, with_jacobian=False,
                              start_period=i % ne)
        out[i] = state
    idx = (np.arange(out.shape[0]) + 1) % ne
    x = section_x_bar(model, float(req.speed), out, idx)
    tau = 2.0 * math.pi * idx / float(req.speed)
    dx = out[:, 1] + model.error_value(tau, float(req.speed), derivative=1)
    return SectionResult(float(req.speed), x, dx, time.perf_counter() - t0)
