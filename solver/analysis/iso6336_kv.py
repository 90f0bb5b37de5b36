"""ISO 6336-1 method B dynamic factor K_v of a spur pair, for comparison with spurdyn's K_v (dynamic_factor.py).

Implemented: ISO 6336-1:2006, clause 6.3 "Dynamic factor K_v", method B (the same formulas are printed in the 2019
edition, clause 6.5.4 and its Table 8, as read in secondary implementations; the standard's own text was not
available to check clause numbers). Units as in the standard: N, mm, µm, kg, min⁻¹.

    n_E1 = 30000/(π z1) · sqrt(c_γα / m_red)                 resonance speed of the pinion (min⁻¹)
    N    = n1 / n_E1                                           resonance ratio
    w    = K_A F_t / b                                         line load (N/mm), F_t on the reference circle
    N_S  = 0.85 (w ≥ 100 N/mm),  0.5 + 0.35 sqrt(w/100) (w < 100)   upper end of the sub-critical range
    B_p  = c' f_pb,eff / w,  B_f = c' f_f,eff / w,  B_k = |1 − c' C_a / w|
    f_pb,eff = f_pb − y_p,  f_f,eff = f_fα − y_f                 (running-in allowances y)
    sub-critical     N ≤ N_S:          K_v = N (C_v1 B_p + C_v2 B_f + C_v3 B_k) + 1
    main resonance   N_S < N ≤ 1.15:   K_v = C_v1 B_p + C_v2 B_f + C_v4 B_k + 1
    intermediate     1.15 < N < 1.5:   K_v = K_v(1.5) + (K_v(1.15) − K_v(1.5)) (1.5 − N)/0.35
    super-critical   N ≥ 1.5:          K_v = C_v5 B_p + C_v6 B_f + C_v7
    C_v1..C_v7 by the total contact ratio ε_γ (= ε_α for spur gears), see `cv_coefficients`.
Validity: 1 < ε_γ (the table has no column below); the pair treated as one mass-spring system (no shafts,
bearings or housing modes); the sub-critical formula ignores the secondary resonances near N = 1/2, 1/3 that the
standard warns about; the main-resonance value is a bound for design, the standard says to avoid running there.
Running-in y: case-hardened/nitrided y = 0.075 f, at most 3 µm; through-hardened y = 160 f/σ_Hlim, at most
12800/σ_Hlim for 5 < v ≤ 10 m/s and 6400/σ_Hlim above 10 m/s (no limit below 5 m/s).
C_a: the design tip relief; without one the running-in amount C_ay = (1/18)(σ_Hlim/97 − 18.45)² + 1.5 µm.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, asdict

from ..validation import InputError, in_range, integer

RUNNING_IN = ("case_hardened", "through_hardened")
RANGES = ("sub-critical", "main resonance", "intermediate", "super-critical")


def cv_coefficients(contact_ratio: float) -> tuple[float, ...]:
    """(C_v1, …, C_v7) of method B for the total contact ratio ε_γ > 1."""
    e = in_range("contact_ratio", contact_ratio, lo=1.0, lo_open=True, hi=10.0)
    if e <= 2.0:
        c = [0.32, 0.34, 0.23, 0.90, 0.47, 0.47]
    else:
        c = [0.32, 0.57 / (e - 0.3), 0.096 / (e - 1.56), (0.57 - 0.05 * e) / (e - 1.44), 0.47, 0.12 / (e - 1.74)]
    c7 = 0.75 if e <= 1.5 else (0.125 * math.sin(math.pi * (e - 2.0)) + 0.875 if e <= 2.5 else 1.0)
    return (*c, c7)


def running_in_um(deviation_um: float, kind: str, sigma_h_lim_MPa: float, pitch_speed_m_s: float) -> float:
    """Running-in allowance y_p (of f_pb) or y_f (of f_fα), µm."""
    if kind == "case_hardened":
        return min(0.075 * deviation_um, 3.0)
    if kind == "through_hardened":
        y = 160.0 * deviation_um / sigma_h_lim_MPa
        if pitch_speed_m_s > 10.0:
            return min(y, 6400.0 / sigma_h_lim_MPa)
        if pitch_speed_m_s > 5.0:
            return min(y, 12800.0 / sigma_h_lim_MPa)
        return y
    raise InputError("running_in", f"must be one of {RUNNING_IN}, got {kind!r}")


def running_in_tip_relief_um(sigma_h_lim_MPa: float) -> float:
    """C_ay: the tip relief running-in produces when none is designed (µm)."""
    return (sigma_h_lim_MPa / 97.0 - 18.45) ** 2 / 18.0 + 1.5


@dataclass(frozen=True)
class IsoKvInputs:
    """What method B needs, in the standard's units. Each field says where spurdyn's value comes from in
    `inputs_from_case`; all may be set by hand."""

    pinion_teeth: int  # z1
    contact_ratio: float  # ε_γ (= ε_α, spur)
    face_width_mm: float  # b
    tangential_force_N: float  # F_t = T1 / r1 (reference circle)
    single_stiffness: float  # c' (N/(mm µm))
    mesh_stiffness: float  # c_γα (N/(mm µm))
    reduced_mass_kg_per_mm: float  # m_red: the equivalent mass per face width
    pitch_diameter_mm: float  # d1, for the pitch-line velocity v of the running-in limits
    f_pb_um: float  # base pitch deviation (the larger of the two gears)
    f_f_alpha_um: float  # profile form deviation (the larger of the two gears)
    tip_relief_um: float  # C_a
    running_in: str = "case_hardened"
    sigma_h_lim_MPa: float = 1500.0  # only for through_hardened running-in
    application_factor: float = 1.0  # K_A
    b_k_unity: bool = False  # force B_k = 1 (see docs/engineering.md)

    def __post_init__(self):
        integer("pinion_teeth", self.pinion_teeth, lo=1, hi=100000)
        for name in ("contact_ratio", "face_width_mm", "tangential_force_N", "single_stiffness", "mesh_stiffness",
                     "reduced_mass_kg_per_mm", "pitch_diameter_mm", "sigma_h_lim_MPa", "application_factor"):
            in_range(name, getattr(self, name), lo=0.0, lo_open=True)
        for name in ("f_pb_um", "f_f_alpha_um", "tip_relief_um"):
            in_range(name, getattr(self, name), lo=0.0)
        if self.running_in not in RUNNING_IN:
            raise InputError("running_in", f"must be one of {RUNNING_IN}, got {self.running_in!r}")

    @property
    def line_load_N_mm(self) -> float:
        return self.application_factor * self.tangential_force_N / self.face_width_mm

    @property
    def resonance_rpm(self) -> float:
        """n_E1 (min⁻¹)."""
        return 30000.0 / (math.pi * self.pinion_teeth) * math.sqrt(self.mesh_stiffness / self.reduced_mass_kg_per_mm)

    @property
    def subcritical_limit(self) -> float:
        """N_S."""
        w = self.line_load_N_mm
        return 0.85 if w >= 100.0 else 0.5 + 0.35 * math.sqrt(w / 100.0)


@dataclass(frozen=True)
class IsoKv:
    pinion_rpm: float
    resonance_ratio: float  # N
    subcritical_limit: float  # N_S
    range: str  # one of RANGES
    k_v: float
    b_p: float
    b_f: float
    b_k: float
    y_p_um: float
    y_f_um: float

    def to_dict(self) -> dict:
        return asdict(self)


def iso_kv(inp: IsoKvInputs, pinion_rpm: float) -> IsoKv:
    """K_v of method B at the pinion speed n1 (min⁻¹)."""
    n1 = in_range("pinion_rpm", pinion_rpm, lo=0.0, lo_open=True, unit="rpm")
    v = math.pi * inp.pitch_diameter_mm * 1e-3 * n1 / 60.0
    y_p = running_in_um(inp.f_pb_um, inp.running_in, inp.sigma_h_lim_MPa, v)
    y_f = running_in_um(inp.f_f_alpha_um, inp.running_in, inp.sigma_h_lim_MPa, v)
    w, c1 = inp.line_load_N_mm, inp.single_stiffness
    b_p = c1 * max(inp.f_pb_um - y_p, 0.0) / w
    b_f = c1 * max(inp.f_f_alpha_um - y_f, 0.0) / w
    b_k = 1.0 if inp.b_k_unity else abs(1.0 - c1 * inp.tip_relief_um / w)
    cv1, cv2, cv3, cv4, cv5, cv6, cv7 = cv_coefficients(inp.contact_ratio)
    n = n1 / inp.resonance_rpm
    n_s = inp.subcritical_limit
    main = cv1 * b_p + cv2 * b_f + cv4 * b_k + 1.0
    superc = cv5 * b_p + cv6 * b_f + cv7
    if n <= n_s:
        rng, kv = RANGES[0], n * (cv1 * b_p + cv2 * b_f + cv3 * b_k) + 1.0
    elif n <= 1.15:
        rng, kv = RANGES[1], main
    elif n < 1.5:
        rng, kv = RANGES[2], superc + (main - superc) * (1.5 - n) / 0.35
    else:
        rng, kv = RANGES[3], superc
    return IsoKv(pinion_rpm=n1, resonance_ratio=n, subcritical_limit=n_s, range=rng, k_v=kv, b_p=b_p, b_f=b_f,
                 b_k=b_k, y_p_um=y_p, y_f_um=y_f)
