"""The dimensionless model of Eq. (1) of Bonori & Pellicano (2007).

Normalisation (the paper's): x̄ = x/(2b), ē = e/(2b), τ = ω_n t, Ω = ω_m/ω_n, ζ = c/(2 m_e ω_n),
F = T_g/(k0·2b). With z = x̄ − ē (the elastic deflection in units of the backlash):

    z'' + 2ζ z' + κ(τ) g(z) = F − ē''(τ)

    κ(τ)      = 1 + Σ_i κ_i cos(iΩτ − φ_i)           drive side (z > +1/2)
    κ_back(τ) = 1 + Σ_i κ_i cos(iΩτ − φ_i − iψ)      coast side (z < −1/2), ψ = backside_phase
    ē(τ)      = Σ_j E_j cos(jΩτ/N_e − γ_j)           N_e = error_period_mesh_cycles (1: mesh harmonics only)
    g(z)      = z − 1/2 (z ≥ 1/2), 0 (|z| < 1/2), z + 1/2 (z ≤ −1/2)     (Eq. 5, half-width 1/2)

A :class:`Model` holds only these numbers; it knows nothing of geometry. The physical scale needed to show results
in µm and rpm rides along in :class:`PhysicalScale` when the model was built from a gear pair.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .validation import InputError, in_range, integer, no_unknown_keys, real

# Upper bounds that keep a model physically meaningful and the integrator well posed; they are generous on purpose.
MAX_DAMPING_RATIO = 10.0
MAX_LOAD = 1.0e3
MAX_HARMONICS = 4096


@dataclass(frozen=True)
class PhysicalScale:
    """What turns dimensionless results back into physical ones (for display and export)."""

    backlash_m: float  # 2b, the total backlash along the line of action (m)
    omega_n_rad_s: float  # ω_n = sqrt(k0/m_e) (rad/s), Eq. (2) mass convention
    pinion_teeth: int  # Z1: mesh frequency ω_m = Z1 · pinion speed

    def pinion_rpm(self, speed: float) -> float:
        """Pinion speed in rpm at Ω = ω_m/ω_n."""
        return speed * self.omega_n_rad_s / self.pinion_teeth * 60.0 / (2.0 * math.pi)


def _harmonics(field_name: str, value) -> tuple[tuple[float, float], ...]:
    if value is None:
        return ()
    try:
        arr = [tuple(pair) for pair in value]
    except TypeError:
        raise InputError(field_name, f"must be a list of [amplitude, phase_rad] pairs, got {value!r}") from None
    if len(arr) > MAX_HARMONICS:
        raise InputError(field_name, f"must have at most {MAX_HARMONICS} harmonics, got {len(arr)}")
    out = []
    for i, pair in enumerate(arr):
        if len(pair) != 2:
            raise InputError(f"{field_name}[{i}]", f"must be [amplitude, phase_rad], got {list(pair)!r}")
        amp = in_range(f"{field_name}[{i}] amplitude", pair[0], lo=0.0)
        phase = real(f"{field_name}[{i}] phase", pair[1])
        out.append((amp, phase))
    return tuple(out)


@dataclass(frozen=True)
class Model:
    """Dimensionless gear-pair model (see module docstring). Validated on construction; immutable; hashable."""

    damping_ratio: float  # ζ
    load: float  # F = T_g/(k0·2b)
    stiffness: tuple[tuple[float, float], ...] = ()  # (κ_i, φ_i [rad]), i = 1, 2, … (mesh harmonics)
    error: tuple[tuple[float, float], ...] = ()  # (E_j = e_j/(2b), γ_j [rad]), j = 1, 2, …
    backside_phase: float = 0.0  # ψ [rad]: coast-side stiffness phase (Table 1's "backside stiffness phase")
    error_period_mesh_cycles: int = 1  # N_e: the error's fundamental period in mesh cycles (Z1·Z2 for the full spectrum)
    smoothing: float | None = None  # α·2b of the tanh smoothing (Eq. 6); None = exact dead zone
    scale: PhysicalScale | None = field(default=None, compare=False)
    name: str = field(default="", compare=False)

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 (frozen dataclass normalisation)
        set_("damping_ratio", in_range("damping_ratio", self.damping_ratio, lo=0.0, hi=MAX_DAMPING_RATIO))
        set_("load", in_range("load", self.load, lo=0.0, lo_open=True, hi=MAX_LOAD))
        set_("stiffness", _harmonics("stiffness", self.stiffness))
        set_("error", _harmonics("error", self.error))
        set_("backside_phase", real("backside_phase", self.backside_phase))
        set_("error_period_mesh_cycles", integer("error_period_mesh_cycles", self.error_period_mesh_cycles,
                                                 lo=1, hi=10_000_000))
        if self.smoothing is not None:
            set_("smoothing", in_range("smoothing", self.smoothing, lo=0.0, lo_open=True))
        kmin = self.min_stiffness()
        if kmin <= 0.0:
            raise InputError("stiffness", f"makes the mesh stiffness negative: min κ(τ) = {kmin:.4g}, it must stay > 0 "
                             f"(the sum of |κ_i| must be below 1 for any phases)")

    # --- evaluation helpers (NumPy; the integrator has its own compiled versions) ---
    def min_stiffness(self, samples: int = 4096) -> float:
        """Minimum of κ(τ) over a mesh cycle (Ω = 1), sampled on a grid fine enough for every harmonic."""
        if not self.stiffness:
            return 1.0
        theta = np.linspace(0.0, 2.0 * np.pi, max(samples, 64 * len(self.stiffness)), endpoint=False)
        return float(min(self.kappa(theta, speed=1.0).min(), self.kappa(theta, speed=1.0, backside=True).min()))

    def kappa(self, tau: np.ndarray, speed: float, *, backside: bool = False) -> np.ndarray:
        """κ(τ) (drive side) or κ_back(τ) at Ω = speed."""
        tau = np.asarray(tau, dtype=float)
        out = np.ones_like(tau)
        shift = self.backside_phase if backside else 0.0
        for i, (amp, phase) in enumerate(self.stiffness, start=1):
            out += amp * np.cos(i * speed * tau - phase - i * shift)
        return out

    def error_value(self, tau: np.ndarray, speed: float, derivative: int = 0) -> np.ndarray:
        """ē(τ) or its derivatives d^n ē/dτ^n (n = 0, 1, 2) at Ω = speed."""
        tau = np.asarray(tau, dtype=float)
        out = np.zeros_like(tau)
        w0 = speed / self.error_period_mesh_cycles
        for j, (amp, phase) in enumerate(self.error, start=1):
            w = j * w0
            arg = w * tau - phase
            if derivative == 0:
                out += amp * np.cos(arg)
            elif derivative == 1:
                out -= amp * w * np.sin(arg)
            elif derivative == 2:
                out -= amp * w * w * np.cos(arg)
            else:
                raise ValueError("derivative must be 0, 1 or 2")
        return out

    def static_equilibrium(self) -> float:
        """z of the static equilibrium with mean stiffness: g(z) = F on the drive side, z = 1/2 + F."""
        return 0.5 + self.load

    # --- construction and serialisation ---
    def replace(self, **changes) -> "Model":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def without_errors(self) -> "Model":
        """The same gears with perfect teeth: no error, so the forcing repeats every mesh period (N_e = 1; kept at
        the hunting cycle's N_e the period test would look for multiples of it only, and take 3 such cycles)."""
        return self.replace(error=(), error_period_mesh_cycles=1)

    def to_dict(self) -> dict:
        """The `[dimensionless]` table of a model TOML file."""
        d = {
            "damping_ratio": self.damping_ratio,
            "load": self.load,
            "stiffness": [list(p) for p in self.stiffness],
            "error": [list(p) for p in self.error],
            "backside_phase": self.backside_phase,
        }
        if self.error_period_mesh_cycles != 1:
            d["error_period_mesh_cycles"] = self.error_period_mesh_cycles
        if self.smoothing is not None:
            d["smoothing"] = self.smoothing
        return d

    @classmethod
    def from_dict(cls, d: dict, *, source: str | None = None) -> "Model":
        """Build from a `[dimensionless]` table; unknown keys and missing required keys are errors."""
        allowed = {"damping_ratio", "load", "stiffness", "error", "backside_phase", "error_period_mesh_cycles",
                   "smoothing"}
        try:
            if not isinstance(d, dict):
                raise InputError("dimensionless", f"must be a table, got {type(d).__name__}")
            no_unknown_keys("dimensionless", d, allowed)
            for required in ("damping_ratio", "load"):
                if required not in d:
                    raise InputError(f"dimensionless.{required}", "is required")
            return cls(**d)
        except InputError as err:
            raise (err.with_source(source) if source else err) from None


def from_physical(*, base_diameters_m: tuple[float, float], inertias_kg_m2: tuple[float, float],
                  pinion_torque_Nm: float, mean_stiffness_N_m: float, backlash_m: float, damping_ratio: float,
                  stiffness_harmonics_N_m: tuple[tuple[float, float], ...] = (),
                  error_harmonics_m: tuple[tuple[float, float], ...] = (), backside_phase: float = 0.0,
                  error_period_mesh_cycles: int = 1, pinion_teeth: int = 1, smoothing_alpha_per_m: float | None = None,
                  name: str = "") -> Model:
    """A :class:`Model` from physical quantities (SI units).

    m_e by Eq. (2) with the base diameters d_g; T_g by Eq. (3) with the braking torque T_g2 = T_g1 d_g2/d_g1, which
    reduces to T_g = 2 T_g1/d_g1 (the static tooth force along the line of action); ω_n = sqrt(k0/m_e);
    F = T_g/(k0·2b); κ_i = k_i/k0; E_j = e_j/(2b); smoothing α·2b.
    """
    d1 = in_range("base_diameter_pinion_m", base_diameters_m[0], lo=0.0, lo_open=True)
    d2 = in_range("base_diameter_gear_m", base_diameters_m[1], lo=0.0, lo_open=True)
    i1 = in_range("inertia_pinion_kg_m2", inertias_kg_m2[0], lo=0.0, lo_open=True)
    i2 = in_range("inertia_gear_kg_m2", inertias_kg_m2[1], lo=0.0, lo_open=True)
    t1 = in_range("torque_Nm", pinion_torque_Nm, lo=0.0, lo_open=True, unit="N m")
    k0 = in_range("mean_stiffness_N_m", mean_stiffness_N_m, lo=0.0, lo_open=True, unit="N/m")
    two_b = in_range("backlash_m", backlash_m, lo=0.0, lo_open=True, unit="m")
    m_e = equivalent_mass(d1, d2, i1, i2)
    t2 = t1 * d2 / d1
    t_g = m_e * (d1 * t1 / (2 * i1) + d2 * t2 / (2 * i2))  # Eq. (3)
    omega_n = math.sqrt(k0 / m_e)
    return Model(
        damping_ratio=damping_ratio,
        load=t_g / (k0 * two_b),
        stiffness=tuple((k / k0, p) for k, p in stiffness_harmonics_N_m),
        error=tuple((e / two_b, g) for e, g in error_harmonics_m),
        backside_phase=backside_phase,
        error_period_mesh_cycles=error_period_mesh_cycles,
        smoothing=None if smoothing_alpha_per_m is None else smoothing_alpha_per_m * two_b,
        scale=PhysicalScale(backlash_m=two_b, omega_n_rad_s=omega_n, pinion_teeth=pinion_teeth),
        name=name,
    )


def equivalent_mass(d1: float, d2: float, i1: float, i2: float) -> float:
    """m_e of Eq. (2): 1/(d1²/(4 I1) + d2²/(4 I2)), d the base diameters (m), I the inertias (kg m²)."""
    return 1.0 / (d1 * d1 / (4.0 * i1) + d2 * d2 / (4.0 * i2))
