"""The dynamic mesh force and the dynamic factor K_v of a steady response, from Eq. (1) of the paper.

Eq. (1): m_e ẍ + c(ẋ − ė) + k(t) f(x − e) = T_g. The teeth transmit the elastic force k(t) f(x − e) and the mesh
damping force c(ẋ − ė) (the viscous model of the contact's losses; m_e ẍ is the inertia, T_g the applied load).
Divided by k0·2b, with z = x̄ − ē, τ = ω_n t, c = 2 ζ m_e ω_n and k0 = m_e ω_n², this is

    F_mesh / (k0·2b) = κ(τ) g(z) + 2ζ z'          (κ_back on the coast side, g of Eq. 5)

and the static force T_g/(k0·2b) is the model's load F (T_g = T_g1/r_b1, the static tooth force along the line of
action, solver.model.from_physical). Hence K_v = max F_mesh / F_static = max(κ g(z) + 2ζ z') / F: a ratio the
dimensionless model gives alone; newtons need only k0·2b = F_static_N / F.

Which terms count (`damping`, a model choice that moves K_v, hence an option):
  "in_contact" (default): κ g(z) + 2ζ z' while a flank is in contact, 0 in free flight. The damper of Eq. (1)
      stands for losses in the contact (oil film, hysteresis); with the flanks apart nothing crosses the mesh, so
      a force there would be an artefact of the lumped model.
  "always": Eq. (1) literally (the damper acts across the gap too).
  "none": the elastic tooth force k f(x − e) only (what a strain gauge at the tooth root sees).
Mean of the "always" force over a periodic record = F exactly (x̄'' has zero mean): a check the tests use.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import InputError

DAMPING_FORCE = ("in_contact", "always", "none")


def _g(z: np.ndarray) -> np.ndarray:
    """Eq. (5) with half-width 1/2 (the exact dead zone)."""
    return np.where(z > 0.5, z - 0.5, np.where(z < -0.5, z + 0.5, 0.0))


def mesh_force(model, resp, *, damping: str = "in_contact") -> np.ndarray:
    """F_mesh/(k0·2b) on the response's time grid (dimensionless; × k0·2b for newtons)."""
    if damping not in DAMPING_FORCE:
        raise InputError("damping_force", f"must be one of {DAMPING_FORCE}, got {damping!r}")
    if model.smoothing is not None:
        raise InputError("smoothing", "the mesh force is defined here for the exact dead zone; the tanh-smoothed "
                         "model (Eq. 6) spreads the contact over a transition and has no sharp in-contact test")
    tau, z, speed = np.asarray(resp.tau), np.asarray(resp.z), float(resp.speed)
    dz = np.asarray(resp.dx) - _error_rate(model, resp)  # z' = x̄' − ē'
    kappa = np.where(z < -0.5, model.kappa(tau, speed, backside=True), model.kappa(tau, speed))
    force = kappa * _g(z)
    if damping == "always":
        force = force + 2.0 * model.damping_ratio * dz
    elif damping == "in_contact":
        force = force + np.where(np.abs(z) > 0.5, 2.0 * model.damping_ratio * dz, 0.0)
    return force


def _error_rate(model, resp) -> np.ndarray:
    """ē' on the record's grid. With thousands of harmonics (the whole hunting-cycle spectrum) the harmonic sum
    costs H·N (4096 × 115 584 for cnh-28-43: 5 s); the solver's own table of ē' on the coarse grid is used
    instead, the one the record was made with (solver.simulate starts a record at a whole forcing period, so the
    grid index is τ/h mod N·N_e)."""
    from ..integrator import long_forcing, tables

    tau, speed = np.asarray(resp.tau), float(resp.speed)
    packed = tables(model, speed)
    n, ne = int(packed[1][0]), int(packed[1][1])
    if not long_forcing(packed[:6]) or n != int(resp.steps_per_period):
        return model.error_value(tau, speed, derivative=1)
    h = float(packed[0][3])
    idx = np.rint(tau / h).astype(np.int64) % (n * ne)
    return packed[8][idx, 1]


def _peak(values: np.ndarray) -> float:
    """Largest sample, refined by the parabola through it and its neighbours (the record is periodic in τ,
    sampled uniformly): the grid alone misses a sinusoid's crest by ~(π/N)²/2 of its amplitude."""
    i = int(np.argmax(values))
    a, b, c = values[i - 1], values[i], values[(i + 1) % values.size]
    curv = a - 2.0 * b + c
    if curv >= 0.0:  # a kink or a plateau: keep the sample
        return float(b)
    return float(b - 0.125 * (c - a) ** 2 / curv)


@dataclass(frozen=True)
class DynamicFactor:
    """K_v and the figures around it at one speed (forces in units of F_static unless named _N)."""

    speed: float  # Ω
    k_v: float  # max F_mesh / F_static (drive flank)
    coast_peak: float  # max coast-side force / F_static (0: no backside contact)
    min_force: float  # min F_mesh / F_static (0 while the flanks are apart)
    max_x: float  # max x̄ of the response (the DTE peak in units of 2b; units.dte_um for µm)
    damping: str
    static_force_N: float | None  # T_g1 / r_b1 (None: dimensionless only)

    @property
    def max_force_N(self) -> float | None:
        return None if self.static_force_N is None else self.k_v * self.static_force_N

    def to_dict(self) -> dict:
        return {"speed": self.speed, "k_v": self.k_v, "coast_peak": self.coast_peak, "min_force": self.min_force,
                "max_x": self.max_x, "damping_force": self.damping, "static_force_N": self.static_force_N,
                "max_force_N": self.max_force_N}


def dynamic_factor(model, resp, *, damping: str = "in_contact", static_force_N: float | None = None) -> DynamicFactor:
    """K_v of one steady response (resp: solver.simulate's Response for `model`)."""
    if resp.status == "diverged":
        nan = float("nan")
        return DynamicFactor(float(resp.speed), nan, nan, nan, nan, damping, static_force_N)
    f = mesh_force(model, resp, damping=damping) / model.load
    coast = -f[np.asarray(resp.z) < -0.5]
    return DynamicFactor(speed=float(resp.speed), k_v=_peak(f), coast_peak=float(coast.max()) if coast.size else 0.0,
                         min_force=float(f.min()), max_x=float(resp.max), damping=damping,
                         static_force_N=static_force_N)


def mesh_force_N(model, resp, static_force_N: float, *, damping: str = "in_contact") -> np.ndarray:
    """The dynamic mesh force (N) on the response's grid: F_mesh/(k0·2b) × k0·2b, k0·2b = F_static_N / F."""
    return mesh_force(model, resp, damping=damping) * (static_force_N / model.load)


def static_force_N(case) -> float:
    """T_g1 / r_b1 of a Case (N): the static normal tooth force, the denominator of K_v."""
    return case.torque_Nm / case.pair.pinion.base_radius_m


def dynamic_factor_curve(model, speeds, *, damping: str = "in_contact", static_force_N: float | None = None,
                         options=None, progress=None, should_stop=None) -> list[DynamicFactor]:
    """K_v over increasing speeds, each solve started from the previous final state (the forward branch).

    progress(done, total) after each speed; should_stop() True raises solver.cancel.Cancelled.
    """
    from ..cancel import Cancelled
    from ..simulate import simulate

    speeds = np.sort(np.asarray(speeds, dtype=float))
    out, state = [], None
    for i, s in enumerate(speeds):
        if should_stop is not None and should_stop():
            raise Cancelled(f"dynamic factor stopped at speed {i} of {speeds.size}")
        resp = simulate(model, float(s), initial_state=state, options=options)
        state = None if resp.status == "diverged" else resp.final_state
        out.append(dynamic_factor(model, resp, damping=damping, static_force_N=static_force_N))
        if progress is not None:
            progress(i + 1, speeds.size)
    return out
