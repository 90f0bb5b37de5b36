"""Solver options and the step choice. Every default is chosen by the solver from the model; users rarely set any.

The step: `points_per_cycle` RK4 sub-steps per cycle of the fastest frequency present, which is the largest of
the highest stiffness harmonic i_max·Ω, the highest error harmonic j_max·Ω/N_e and the undamped natural frequency
on the stiffest side sqrt(1 + Σ|κ_i|) (free vibration between impacts rings at it). A "coarse step" groups
`substeps` RK4 sub-steps into one precomputed affine map; the coarse grid (N a mesh period) is the output grid.
Harmonics below `harmonic_cutoff` (relative to the largest) do not raise the step count: they are still
integrated, only less finely resolved (an assumption, stated in docs/solver.md).

With tanh smoothing (Eq. 6) the coarse grid is the same: solver/smooth.py steps adaptively inside each coarse step
(finely only across the kinks), so the smoothing does not change N.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .model import Model
from .validation import InputError, in_range, integer

STATUS_NAMES = ("not_periodic", "periodic", "periodic_newton", "capped")
LONG_PERIOD_METHODS = ("hunting", "poincare")


@dataclass(frozen=True)
class SolverOptions:
    """How the solver integrates. Args (all optional):

    points_per_cycle: RK4 sub-steps per cycle of the fastest frequency (accuracy ∝ points_per_cycle^-4).
    substeps: RK4 sub-steps per precomputed coarse step (output grid = coarse steps).
    min_steps_per_period: lower bound on coarse steps per mesh period (output resolution).
    steps_per_period: force the number of coarse steps per mesh period (None = chosen from the model).
    tol: relative tolerance of the periodic-orbit test on the Poincaré section (estimated distance to the orbit).
    max_period: the largest period tried, in forcing periods (N_e mesh periods each).
    max_transient_periods: cap on the transient in mesh periods (None = 40/(ζ·T) mesh periods, within
        [200, 4000], i.e. ~40 damping time constants; at least 3 forcing periods, in whole forcing periods).
    newton: polish a nearly converged orbit by Newton's method on the period-p map (exact tangent); the result
        is accepted only if it is stable (|Floquet multipliers| < 1) and close to the current state.
    newton_start: relative Poincaré residual below which Newton is tried.
    record_periods: mesh periods recorded for `simulate` (None: ≥ 64 and a whole number of periods).
    nonperiodic_samples: Poincaré samples kept when no period is found (sweeps and simulate).
    harmonic_cutoff: harmonics with amplitude below this fraction of the largest do not set the step.
    long_period: how an error with a long forcing period (N_e ≥ 64 mesh periods and more than 32 harmonics: the
        full hunting-cycle spectrum) is solved. "hunting" (default): coarse-step tables, the error interpolated
        off the grid from a node table, a transient of about one forcing period (solver/hunting.py).
        "poincare": the general path (sub-step tables, every harmonic summed off the grid, the Poincaré test
        every forcing period): the reference the fast path is tested against, 100-1000x slower.
    """

    points_per_cycle: int = 64
    substeps: int = 4
    min_steps_per_period: int = 32
    steps_per_period: int | None = None
    tol: float = 1e-9
    max_period: int = 16
    max_transient_periods: int | None = None
    newton: bool = True
    newton_start: float = 1e-2
    record_periods: int | None = None
    nonperiodic_samples: int = 64
    harmonic_cutoff: float = 1e-6
    long_period: str = "hunting"

    def __post_init__(self):
        integer("options.points_per_cycle", self.points_per_cycle, lo=4, hi=1_000_000)
        integer("options.substeps", self.substeps, lo=1, hi=64)
        integer("options.min_steps_per_period", self.min_steps_per_period, lo=4, hi=10_000_000)
        if self.steps_per_period is not None:
            integer("options.steps_per_period", self.steps_per_period, lo=4, hi=10_000_000)
        in_range("options.tol", self.tol, lo=0.0, lo_open=True, hi=1.0)
        integer("options.max_period", self.max_period, lo=1, hi=1024)
        if self.max_transient_periods is not None:
            integer("options.max_transient_periods", self.max_transient_periods, lo=1, hi=100_000_000)
        in_range("options.newton_start", self.newton_start, lo=0.0, lo_open=True, hi=1.0)
        if self.record_periods is not None:
            integer("options.record_periods", self.record_periods, lo=1, hi=10_000_000)
        integer("options.nonperiodic_samples", self.nonperiodic_samples, lo=1, hi=1_000_000)
        in_range("options.harmonic_cutoff", self.harmonic_cutoff, lo=0.0, hi=1.0)
        if self.long_period not in LONG_PERIOD_METHODS:
            raise InputError("options.long_period", f"must be one of {LONG_PERIOD_METHODS}, got {self.long_period!r}")
        object.__setattr__(self, "_hash", hash(tuple(getattr(self, f) for f in self.__dataclass_fields__)))

    def __hash__(self):  # cached: options are dictionary keys of the per-speed table caches
        return self._hash

    def replace(self, **changes) -> "SolverOptions":
        return SolverOptions(**{**asdict(self), **changes})


DEFAULT_OPTIONS = None  # set below, after the class is complete


def _highest(harmonics, cutoff: float) -> int:
    amps = [a for a, _ in harmonics]
    if not amps or max(amps) == 0.0:
        return 0
    top = max(amps)
    return max(i + 1 for i, a in enumerate(amps) if a >= cutoff * top)


def steps_per_period(model: Model, speed, options: SolverOptions) -> np.ndarray:
    """Coarse steps per mesh period N at each speed (int array)."""
    speed = np.atleast_1d(np.asarray(speed, dtype=float))
    if options.steps_per_period is not None:
        return np.full(speed.shape, options.steps_per_period, dtype=np.int64)
    # the fastest frequency, in cycles per mesh period
    i_max = _highest(model.stiffness, options.harmonic_cutoff) if model.stiffness else 0
    j_max = (_highest(model.error, options.harmonic_cutoff) / model.error_period_mesh_cycles) if model.error else 0
    w_nat = math.sqrt(1.0 + sum(abs(a) for a, _ in model.stiffness))
    cyc = np.maximum(max(i_max, j_max, 1.0), w_nat / speed)
    fine = options.points_per_cycle * cyc
    n = np.ceil(fine / options.substeps).astype(np.int64)
    return np.maximum(n, options.min_steps_per_period)


def transient_cap(model: Model, speed: float, options: SolverOptions) -> int:
    """Mesh periods allowed for the transient (a whole number of forcing periods)."""
    ne = model.error_period_mesh_cycles
    if options.max_transient_periods is not None:
        cap = options.max_transient_periods
    else:
        period = 2.0 * math.pi / speed
        zeta = model.damping_ratio
        cap = 4000 if zeta <= 0.0 else int(min(4000, max(200, math.ceil(40.0 / (zeta * period)))))
    # at least 3 forcing periods: the period test compares samples one (candidate) period apart, twice over
    return int(math.ceil(max(cap, 3 * ne) / ne) * ne)


def pack(model: Model, speed: float, n_steps: int, options: SolverOptions):
    """(par, ipar, ka, kp, ea, ep): the arrays the kernels take (see solver.integrator; ka, kp, ea, ep hold the
    harmonics as C = a cos φ, S = a sin φ)."""
    if not (isinstance(speed, (int, float, np.floating, np.integer)) and math.isfinite(speed) and speed > 0):
        raise InputError("speed", f"must be a finite number > 0 (Ω = ω_m/ω_n), got {speed!r}")
    h = 2.0 * math.pi / (speed * n_steps)
    par = np.array([2.0 * model.damping_ratio, model.load, float(speed), h,
                    0.0 if model.smoothing is None else float(model.smoothing), model.backside_phase])
    ipar = np.array([n_steps, model.error_period_mesh_cycles, options.substeps], dtype=np.int64)
    st = np.array(model.stiffness, dtype=float).reshape(-1, 2)
    er = np.array(model.error, dtype=float).reshape(-1, 2)
    # harmonics as (C, S) = a (cos φ, sin φ): a cos(iθ − φ) = C cos iθ + S sin iθ (see integrator.coefs_at)
    return (par, ipar, st[:, 0] * np.cos(st[:, 1]), st[:, 0] * np.sin(st[:, 1]),
            er[:, 0] * np.cos(er[:, 1]), er[:, 0] * np.sin(er[:, 1]))


DEFAULT_OPTIONS = SolverOptions()
