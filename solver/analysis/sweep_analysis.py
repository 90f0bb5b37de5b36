"""Per-speed nonlinear analysis of a sweep: regime, period, largest Lyapunov exponent, 0-1 test.

For every speed of a :class:`solver.sweep.SweepResult` the steady state on the Poincaré section (the sweep's final
state) is iterated by the mesh-period map with its tangent (:func:`solver.analysis.maps.mesh_map`) for
`iterations` periods: the Benettin estimate of λ1 (per mesh period) and, from the same iterates, the 0-1 test on x̄.
The regime comes from the sweep's contact fractions, the period from its Poincaré samples (solver.periodicity).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import Model
from ..validation import InputError
from .lyapunov import CHAOS_THRESHOLD, lyapunov_exponents
from .maps import mesh_map, section_state, section_x_bar
from .periods import period_label, periods_of_sweep
from .regimes import classify_sweep
from .zero_one import zero_one_test
from ..periodicity import detect_period

# Samples at the end of the analysis run used to detect the period again, and the tolerance (relative, as the
# solver's period test): 64 samples see periods up to 32; 1e-6 accepts round-off-level repetition only.
TAIL = 64
PERIOD_TOL = 1e-6


@dataclass(frozen=True)
class SweepAnalysis:
    """Analysis per speed (arrays of length n, aligned with the sweep's speeds).

    Attributes:
        speed, direction: copied from the sweep.
        regime: Kahraman-Singh label per speed (see regimes.py).
        period: period in mesh periods, 0 = not periodic (detected on the analysis run's last samples).
        sweep_period: the sweep's own period verdict.
        lyapunov: λ1 per mesh period (NaN where not computed).
        lyapunov_error: its standard error (10 block means).
        lyapunov_halves: (n, 2) λ1 from the first and second half of the run (convergence).
        zero_one: 0-1 test K (NaN where not computed).
        chaotic: λ1 > max(threshold, 3·error).
        iterations: mesh periods iterated per speed for λ1.
    """

    speed: np.ndarray
    direction: str
    regime: tuple
    period: np.ndarray
    lyapunov: np.ndarray
    lyapunov_error: np.ndarray
    lyapunov_halves: np.ndarray = field(repr=False)
    zero_one: np.ndarray = field(repr=False)
    chaotic: np.ndarray = field(repr=False)
    iterations: int = 0
    threshold: float = CHAOS_THRESHOLD
    sweep_period: np.ndarray = field(default=None, repr=False)

    def chaotic_share(self, lo: float = -math.inf, hi: float = math.inf) -> float:
        """Fraction of the speeds in [lo, hi] labelled chaotic."""
        sel = (self.speed >= lo) & (self.speed <= hi)
        return float(np.mean(self.chaotic[sel])) if sel.any() else math.nan

    def agreement(self, k_threshold: float = 0.5) -> float:
        """Fraction of speeds where the 0-1 test (K > k_threshold) agrees with the Lyapunov label."""
        ok = np.isfinite(self.zero_one) & np.isfinite(self.lyapunov)
        if not ok.any():
            return math.nan
        return float(np.mean((self.zero_one[ok] > k_threshold) == self.chaotic[ok]))

    def to_dict(self) -> dict:
        def clean(a):
            return [None if not np.isfinite(v) else float(v) for v in np.asarray(a, float)]

        return {"regime": list(self.regime), "period": [int(p) or None for p in self.period],
                "period_label": [period_label(int(p)) for p in self.period],
                "sweep_period": [int(p) or None for p in self.sweep_period], "lyapunov": clean(self.lyapunov),
                "lyapunov_error": clean(self.lyapunov_error),
                "lyapunov_halves": [clean(r) for r in self.lyapunov_halves], "zero_one": clean(self.zero_one),
                "chaotic": [bool(c) for c in self.chaotic], "lyapunov_iterations": self.iterations,
                "chaos_threshold": self.threshold}


def sweep_states(model: Model, sweep) -> np.ndarray:
    """(n, 2) section states (z, z') per speed: the sweep's final states, or its last Poincaré samples."""
    fs = getattr(sweep, "final_state", None)
    if fs is not None:
        return np.asarray(fs, float).reshape(len(sweep.speed), 2)
    out = np.full((len(sweep.speed), 2), np.nan)
    if model.error_period_mesh_cycles != 1:
        raise ValueError("a sweep without final states can only be analysed when the error period is one mesh cycle")
    for i, (s, px, pv) in enumerate(zip(sweep.speed, sweep.poincare, sweep.poincare_dx)):
        ok = np.flatnonzero(np.isfinite(px) & np.isfinite(pv))
        if ok.size:
            out[i] = section_state(model, s, px[ok[-1]], pv[ok[-1]])
    return out


def analyze_sweep(model: Model, sweep, *, iterations: int = 500, zero_one: bool = True,
                  threshold: float = CHAOS_THRESHOLD, progress=None, should_stop=None,
                  options=None, transient: int = 0) -> SweepAnalysis:
    """Regime, period, λ1 and K for every speed of `sweep` (a SweepResult of `model`).

    Args:
        iterations: mesh periods iterated for λ1 and the 0-1 test at each speed (≥ 100 for the 0-1 test).
        zero_one: also run the 0-1 test on the x̄ iterates.
        threshold: chaos threshold on λ1 per mesh period.
        progress: ``progress(done, total)`` after each speed; should_stop() → True stops early (rest NaN).
        options: SolverOptions passed to the integrator's period map.
        transient: mesh periods iterated (not analysed) before λ1, e.g. for sweeps that start every speed cold.

    The period is detected again on the last samples of the analysis run (`iterations` periods after the sweep's
    end, so better converged): the sweep's own verdict is kept as `sweep_period`. They differ when the sweep's
    transient test stopped near an unstable orbit (a start close to it gives a tiny Poincaré residual at first).
    """
    speeds = np.asarray(sweep.speed, float)
    n = speeds.size
    ne = model.error_period_mesh_cycles
    states = sweep_states(model, sweep)
    lam = np.full(n, np.nan)
    err = np.full(n, np.nan)
    halves = np.full((n, 2), np.nan)
    kk = np.full(n, np.nan)
    orbit_period = np.zeros(n, dtype=int)
    # whole forcing periods (N_e mesh periods each), iterated mesh period by mesh period
    steps = max(10, int(math.ceil(iterations / ne))) * ne
    for i, s in enumerate(speeds):
        if should_stop is not None and should_stop():
            break
        if np.all(np.isfinite(states[i])):
            step = mesh_map(model, s, options=options, cycle=ne > 1)
            for _ in range(int(math.ceil(transient / ne)) * ne):
                states[i] = step(states[i])[0]
            try:
                res = lyapunov_exponents(step, states[i], iterations=steps, both=False)
            except InputError:  # the orbit left the finite numbers (an unbounded speed): no exponent
                continue
            if not res.diverged:
                lam[i], err[i] = res.largest, res.standard_error
                halves[i] = (res.first_half, res.second_half)
                # the samples once a forcing period (stroboscopic for the whole forcing)
                section = res.orbit[ne - 1::ne]
                if section.shape[0] >= TAIL:
                    tail = section[-TAIL:]
                    xb = section_x_bar(model, s, tail, 0)
                    orbit_period[i] = (detect_period(xb, tail[:, 1], speed=s, tol=PERIOD_TOL,
                                                     max_period=TAIL // 2) or 0) * ne
                else:
                    orbit_period[i] = -1  # too few forcing periods to tell: keep the sweep's verdict
                if zero_one and section.shape[0] >= 100:
                    kk[i] = zero_one_test(section_x_bar(model, s, section, 0), n_c=50)
        if progress is not None:
            progress(i + 1, n)
    chaotic = np.isfinite(lam) & (lam > np.maximum(threshold, 3.0 * np.nan_to_num(err)))
    sweep_period = np.asarray(getattr(sweep, "period", None), dtype=float) \
        if getattr(sweep, "period", None) is not None else periods_of_sweep(speeds, sweep.poincare, sweep.poincare_dx)
    sweep_period = np.nan_to_num(sweep_period, nan=0.0).astype(int)
    period = np.where(np.isfinite(lam) & (orbit_period >= 0), orbit_period, sweep_period)
    return SweepAnalysis(speed=speeds, direction=str(getattr(sweep, "direction", "")),
                         regime=tuple(classify_sweep(sweep.contact_fraction)), period=period,
                         sweep_period=sweep_period, lyapunov=lam,
                         lyapunov_error=err, lyapunov_halves=halves, zero_one=kk, chaotic=chaotic,
                         iterations=steps, threshold=threshold)
