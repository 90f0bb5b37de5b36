"""Mesh stiffness k(θ) and static transmission error from the gear geometry and the torque (Eq. 7, 8).

    mesh_stiffness(pair, torque_Nm, options) -> MeshStiffness

The geometry-only tabulation (`ltca.mesh_table`) is cached by (pair, options), so a new torque only re-solves the
contact (a few vectorised Newton iterations). The normal tooth force is F = T1 / r_b1 (Eq. 3 and 7 with the base
diameter), k = F / STE.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..model import equivalent_mass
from ..validation import InputError, in_range, integer, no_unknown_keys
from .compliance import BODY_TORSION, CONTACT_LAWS
from .pair import GearPair
from .ltca import MeshTable, mesh_table, solve


@dataclass(frozen=True)
class StiffnessOptions:
    """Modelling choices that move the result, each with its physical reason (docs/stiffness.md).

    contact: "weber" (Weber/Banaschek approach, load dependent: the contact stiffens with load) or "hertz" (the
        constant line stiffness πEb/(4(1−ν²)), load independent).
    plane_strain: E/(1−ν²) for the tooth and body (faces wide against the tooth thickness) instead of E.
    body_torsion: "coupled" (the body twist is common to all loaded teeth: once in series with the mesh) or
        "per_pair" (Sainsot's body formula as published in every pair).
    corner_contact: let the tip corners touch just outside the path A..E when the approach closes the rigid gap.
    positions_per_cycle: mesh positions sampled per cycle (the paper used 15 for Table 2; sampling lowers k_pp).
    n_harmonics: Fourier harmonics kept for the dynamics (Eq. 8; the paper used 6).
    """

    contact: str = "weber"
    plane_strain: bool = True
    body_torsion: str = "coupled"
    corner_contact: bool = True
    positions_per_cycle: int = 240
    n_harmonics: int = 6

    def __post_init__(self):
        if self.contact not in CONTACT_LAWS:
            raise InputError("stiffness.contact", f"must be one of {CONTACT_LAWS}, got {self.contact!r}")
        if self.body_torsion not in BODY_TORSION:
            raise InputError("stiffness.body_torsion", f"must be one of {BODY_TORSION}, got {self.body_torsion!r}")
        for name in ("plane_strain", "corner_contact"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"stiffness.{name}", f"must be true or false, got {getattr(self, name)!r}")
        integer("stiffness.positions_per_cycle", self.positions_per_cycle, lo=4, hi=100_000)
        integer("stiffness.n_harmonics", self.n_harmonics, lo=1, hi=self.positions_per_cycle // 2)

    @classmethod
    def from_dict(cls, d: dict) -> "StiffnessOptions":
        no_unknown_keys("stiffness", d, {f.name for f in dataclasses.fields(cls)})
        return cls(**d)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class MeshStiffness:
    """k(θ) and STE(θ) over one mesh cycle, and what the dynamics and the docs need from them (SI units)."""

    mesh_position: np.ndarray  # u in [0, 1): fraction of a mesh cycle (u = 0: a pinion flank crosses T1)
    k: np.ndarray  # N/m
    ste: np.ndarray  # m, along the line of action
    load_share: np.ndarray  # (n, J) share of the load per pair (rows sum to 1)
    pair_position_m: np.ndarray  # (n, J) pair positions s on the line of action
    force_N: float  # normal tooth force F = T1/r_b1
    torque_Nm: float
    harmonics: tuple[tuple[float, float], ...]  # (k_i N/m, φ_i rad): k = k0 + Σ k_i cos(2π i u − φ_i)
    backside_phase: float  # ψ (rad): coast-side stiffness ≈ k(u − ψ/2π)  (see backside_phase())
    backside_fit_rms: float  # rms of (exact coast-side k − shifted drive-side k) / k_mean
    coast_k: np.ndarray  # exact coast-side stiffness k(C − u) at the same mesh positions (N/m)
    contact_ratio: float
    omega_n: float  # sqrt(k_mean/m_e), m_e of Eq. (2) with base diameters (rad/s)
    omega_n_pitch: float  # the same with reference pitch diameters (the paper's figures' convention)
    iso6336_c_gamma: float  # ISO 6336-1 method B mesh stiffness c_γα·b (N/m), a plausibility figure
    options: StiffnessOptions
    iso6336_warnings: tuple[str, ...] = ()  # where the pair lies outside method B's validity (iso6336_validity)
    method: str = "pe"  # how k was computed: "pe" (potential energy) or "fe" (finite elements, solver.gears.fe)

    @property
    def k_mean(self) -> float:
        return float(self.k.mean())

    @property
    def k_min(self) -> float:
        return float(self.k.min())

    @property
    def k_max(self) -> float:
        return float(self.k.max())

    @property
    def k_pp(self) -> float:
        return self.k_max - self.k_min

    @property
    def ste_pp(self) -> float:
        return float(self.ste.max() - self.ste.min())

    def to_dict(self) -> dict:
        """The `python -m solver stiffness --json` record."""
        return {
            "mesh_position": self.mesh_position.tolist(), "k": self.k.tolist(), "ste": self.ste.tolist(),
            "load_share": self.load_share.tolist(), "pair_position_m": self.pair_position_m.tolist(),
            "torque_Nm": self.torque_Nm, "force_N": self.force_N,
            "k_mean": self.k_mean, "k_min": self.k_min, "k_max": self.k_max, "k_pp": self.k_pp,
            "ste_pp": self.ste_pp, "omega_n": self.omega_n, "omega_n_pitch_convention": self.omega_n_pitch,
            "contact_ratio": self.contact_ratio, "harmonics": [list(h) for h in self.harmonics],
            "backside_phase": self.backside_phase, "backside_fit_rms": self.backside_fit_rms,
        "coast_k": self.coast_k.tolist(),
            "iso6336_c_gamma": self.iso6336_c_gamma, "iso6336_warnings": list(self.iso6336_warnings),
            "method": self.method, "options": self.options.to_dict(),
        }


@lru_cache(maxsize=64)
def _table(pair: GearPair, options: StiffnessOptions) -> MeshTable:
    return mesh_table(pair, positions=options.positions_per_cycle, contact=options.contact,
                      plane_strain=options.plane_strain, body_torsion=options.body_torsion,
                      corner_contact=options.corner_contact)


def fourier(k: np.ndarray, n_harmonics: int) -> tuple[float, tuple[tuple[float, float], ...]]:
    """k0 and (k_i, φ_i) with k(u) = k0 + Σ k_i cos(2π i u − φ_i) from samples at u = n/N (DFT)."""
    c = np.fft.rfft(k) / len(k)
    out = tuple((float(2 * abs(c[i])), float(np.mod(-np.angle(c[i]), 2 * math.pi))) for i in range(1, n_harmonics + 1))
    return float(c[0].real), out


def coast_position_offset(pair: GearPair) -> float:
    """C: the coast-side pairs at drive mesh position u sit where the drive side would at C − u (cycles).

    The drive and coast flanks of a pinion tooth are mirror images about its centre line; a coast configuration is
    the mirror (about the line of centres) of a drive configuration. With the pinion angle θ1 referred to the
    centred position (backlash b on each side): u_drive = (r_b1(θ1 + ψ_b1/2 + α_w) + b/2)/p_b and
    u_coast = (r_b1(−θ1 + ψ_b1/2 + α_w) + b/2)/p_b, ψ_b1 the base angular tooth thickness, b = 2b/2; the contact
    point is taken midway between the two flanks' positions when the gap b closes.
    """
    p = pair.pinion
    aw = pair.operating_pressure_angle_rad
    total = p.base_radius_m * (2 * p.base_half_angle + 2 * aw) + pair.backlash_loa_m / 2
    return total / pair.base_pitch_m


def _fourier_eval(k: np.ndarray, arg: np.ndarray) -> np.ndarray:
    """The trigonometric interpolant of samples k at u = n/N, evaluated at `arg` (cycles)."""
    n = len(k)
    spec = np.fft.rfft(k) / n
    i = np.arange(len(spec))
    weights = np.where((i == 0) | ((n % 2 == 0) & (i == n // 2)), 1.0, 2.0)
    return np.real(np.sum(weights[:, None] * spec[:, None] * np.exp(2j * math.pi * i[:, None] * arg[None, :]), axis=0))


def coast_stiffness(pair: GearPair, k: np.ndarray) -> np.ndarray:
    """The exact coast-side stiffness k(C − u) at u = n/N, by Fourier interpolation of the drive-side samples."""
    u = np.arange(len(k)) / len(k)
    return _fourier_eval(k, np.mod(coast_position_offset(pair) - u, 1.0))


def backside_phase(pair: GearPair, k: np.ndarray) -> tuple[float, float]:
    """ψ and the fit rms: the coast-side stiffness k_c(u) = k(C − u) is approximated by k(u − ψ/2π) (Model's form).

    The exact coast curve is the drive curve reversed in time; a pure phase shift represents it exactly only when
    k(u) is symmetric about some u. ψ maximises the circular correlation Σ_u k_c(u) k(u − ψ/2π) (least squares),
    searched on a grid of 1/(4N) of a cycle.
    """
    n = len(k)
    u = np.arange(n) / n
    k_coast = coast_stiffness(pair, k)
    shifts = np.arange(4 * n) / (4 * n)
    # the correlation in the spectral domain: Σ_u k_c(u) k(u − s) = N Σ_i w_i Re(ĉ_i conj(k̂_i) e^{2πi i s}),
    # on the grid s = m/(4N) by a zero-padded inverse FFT (which applies the weights w_i = 2 itself)
    prod = (np.fft.rfft(k_coast) * np.conj(np.fft.rfft(k))).astype(complex)
    if n % 2 == 0:
        prod[n // 2] *= 0.5  # the Nyquist line of N samples is not one of the 4N grid: weight 1, not 2
    corr = np.fft.irfft(prod, 4 * n)
    best = shifts[int(np.argmax(corr))]
    fit = _fourier_eval(k, np.mod(u - best, 1.0))
    rms = float(np.sqrt(np.mean((k_coast - fit) ** 2)) / k.mean())
    return float(np.mod(2 * math.pi * best, 2 * math.pi)), rms


# ISO 6336-1 method B states where its q′ fit and C_B correction were made (the limits as independent rating
# implementations quote them; the standard's own text was not available here).
ISO_X_SUM_RANGE = (-0.5, 2.0)
ISO_LINE_LOAD_REF_N_MM = 100.0


def _iso_shifts(pair: GearPair) -> tuple[float, float]:
    return pair.pinion.generating_shift, pair.gear.generating_shift


def iso6336_c_gamma(pair: GearPair, torque_Nm: float | None = None) -> float:
    """ISO 6336-1:2006 method B: c_γα = c′(0.75 ε_α + 0.25), c′ = c′_th C_M C_R C_B cos β (spur: cos β = 1, solid
    blanks C_R = 1).

    Below a line load F_t K_A/b of 100 N/mm (F_t = T/r on the reference circle, K_A = 1) the standard multiplies c′
    by ((F_t K_A/b)/100)^0.25; `torque_Nm` None skips that.

    1/c′_th = q′ = 0.04723 + 0.15551/z1 + 0.25791/z2 − 0.00635 x1 − 0.11654 x1/z1 − 0.00193 x2 − 0.24188 x2/z2
              + 0.00529 x1² + 0.00182 x2²  (mm µm/N);  C_M = 0.8;  C_B = [1 + 0.5(1.2 − h_fP/m)][1 − 0.02(20° − α)].
    Returned times the face width, in N/m. Where the pair lies outside the formula's validity: iso6336_validity.
    """
    p, g = pair.pinion, pair.gear
    z1, z2 = p.teeth, g.teeth
    x1, x2 = _iso_shifts(pair)
    q = (0.04723 + 0.15551 / z1 + 0.25791 / z2 - 0.00635 * x1 - 0.11654 * x1 / z1 - 0.00193 * x2
         - 0.24188 * x2 / z2 + 0.00529 * x1**2 + 0.00182 * x2**2)
    c_th = 1.0 / q  # N/(mm µm)

    def c_b(gear):
        return (1 + 0.5 * (1.2 - gear.rack_dedendum_m / gear.module_m)) * (1 - 0.02 * (20.0 - gear.pressure_angle_deg))

    c_prime = c_th * 0.8 * 1.0 * 0.5 * (c_b(p) + c_b(g))
    b_mm = min(p.face_width_m, g.face_width_m) * 1e3
    if torque_Nm is not None:
        line_load = torque_Nm / p.reference_radius_m / b_mm  # N/mm
        c_prime *= min(1.0, line_load / ISO_LINE_LOAD_REF_N_MM) ** 0.25
    c_gamma = c_prime * (0.75 * pair.contact_ratio + 0.25)
    return c_gamma * b_mm * 1e6  # N/(mm µm) · mm = N/µm = 1e6 N/m


def iso6336_validity(pair: GearPair) -> tuple[str, ...]:
    """The conditions of ISO 6336-1 method B's c′_th and C_B that this pair violates (empty: none).

    The q′ fit is stated for external gears with x1 ≥ x2 and −0.5 ≤ x1 + x2 ≤ 2 (β ≤ 45°: spur pairs always meet
    it); other racks than the standard one enter only through C_B.
    """
    x1, x2 = _iso_shifts(pair)
    out = []
    if x1 < x2:
        out.append(f"x1 = {x1:.4g} < x2 = {x2:.4g}: the q′ formula of method B assumes x1 ≥ x2")
    if not ISO_X_SUM_RANGE[0] <= x1 + x2 <= ISO_X_SUM_RANGE[1]:
        out.append(f"x1 + x2 = {x1 + x2:.4g} outside [{ISO_X_SUM_RANGE[0]:g}, {ISO_X_SUM_RANGE[1]:g}], the range "
                   f"of the q′ fit")
    return tuple(out)


def mesh_stiffness(pair: GearPair, torque_Nm: float, options: StiffnessOptions | None = None) -> MeshStiffness:
    """k(θ), STE(θ) and their summary figures for the pinion torque `torque_Nm` (N m)."""
    opt = options or StiffnessOptions()
    torque = in_range("torque_Nm", torque_Nm, lo=0.0, lo_open=True, hi=1e6, unit="N m")
    table = _table(pair, opt)
    force = torque / pair.pinion.base_radius_m
    ste, fj = solve(table, force)
    return stiffness_result(pair, torque, opt, table.mesh_position, table.s_m, ste, fj, method="pe")


def stiffness_result(pair: GearPair, torque_Nm: float, opt: StiffnessOptions, mesh_position: np.ndarray,
                     s_m: np.ndarray, ste: np.ndarray, pair_force_N: np.ndarray, *, method: str) -> MeshStiffness:
    """The MeshStiffness record of an LTCA solution (STE and pair loads at the mesh positions)."""
    force = torque_Nm / pair.pinion.base_radius_m
    k = force / ste
    k0, harm = fourier(k, opt.n_harmonics)
    psi, psi_rms = backside_phase(pair, k)
    p, g = pair.pinion, pair.gear
    m_e = equivalent_mass(2 * p.base_radius_m, 2 * g.base_radius_m, p.inertia_kg_m2, g.inertia_kg_m2)
    m_e_pitch = equivalent_mass(2 * p.reference_radius_m, 2 * g.reference_radius_m, p.inertia_kg_m2, g.inertia_kg_m2)
    return MeshStiffness(
        mesh_position=mesh_position, k=k, ste=ste, load_share=pair_force_N / force, pair_position_m=s_m,
        force_N=force, torque_Nm=torque_Nm, harmonics=harm, backside_phase=psi, backside_fit_rms=psi_rms,
        coast_k=coast_stiffness(pair, k),
        contact_ratio=pair.contact_ratio, omega_n=math.sqrt(k0 / m_e), omega_n_pitch=math.sqrt(k0 / m_e_pitch),
        iso6336_c_gamma=iso6336_c_gamma(pair, torque_Nm), options=opt, iso6336_warnings=iso6336_validity(pair),
        method=method)
