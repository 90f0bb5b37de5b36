"""Method-B inputs (iso6336_kv.IsoKvInputs) from a spurdyn Case, and K_v at a dimensionless speed Ω.

Where each input comes from (docs/engineering.md has the reasons):
  c_γα   stiffness="spurdyn" (default): k_mean / b, spurdyn's mean mesh stiffness per face width at the torque;
         then n_E1 is exactly the model's resonance, N = Ω. stiffness="iso": the standard's own c_γα·b
         (solver.gears.stiffness.iso6336_c_gamma, C_M = 0.8, C_R = 1, C_B from the racks, c′ times
         ((F_t/b)/100)^0.25 below 100 N/mm; the dynamic-factor CLI warns where the pair is outside the formula).
  c'     c_γα / (0.75 ε_α + 0.25): the standard's relation between single and mesh stiffness, inverted.
  m_red  m_e / b, m_e of Eq. (2) with base radii and the gears' inertias (ISO's m* = J*/r_b² per face width;
         the standard's solid-disc formula for J* is not needed since the inertias are known).
  F_t    T1 / r1 on the reference circle; K_A = 1 (the model's torque is steady).
  f_pb   spurdyn has no pitch errors: ISO 1328-1:1995 single pitch deviation f_pt of `accuracy_grade` (the
         standard allows f_pt for f_pb), f_pt = [0.3(m + 0.4√d) + 4]·2^((Q−5)/2), the larger of the two gears.
  f_fα   ISO 1328-1:1995 profile form deviation of `accuracy_grade` (solver.manufacturing.iso1328), larger gear.
  C_a    the design tip relief, the larger of the two gears' (Relief.tip_magnitude_m); none: C_ay(σ_Hlim).
Not derivable from spurdyn: the accuracy grade (no default, the caller gives it), the material class for the
running-in allowance (default case-hardened) and σ_Hlim (default 1500 MPa, case-hardened steel, used only for
C_ay and through-hardened running-in).
"""
from __future__ import annotations

import math

from ..manufacturing.iso1328 import _D_LIMITS_MM, _M_LIMITS_MM, _range_mean, _round_1995, profile_tolerance_um
from ..model import equivalent_mass
from ..validation import InputError, integer
from .iso6336_kv import IsoKvInputs, iso_kv, running_in_tip_relief_um

STIFFNESS_SOURCES = ("spurdyn", "iso")


def single_pitch_deviation_um(grade: int, module_mm: float, diameter_mm: float, *, rounded: bool = True) -> float:
    """ISO 1328-1:1995 f_pt (µm): [0.3(m + 0.4√d) + 4]·2^((Q−5)/2), m and d the geometric means of their ranges."""
    q = integer("accuracy_grade", grade, lo=0, hi=12)
    m = _range_mean("module_mm", module_mm, _M_LIMITS_MM)
    d = _range_mean("diameter_mm", diameter_mm, _D_LIMITS_MM)
    value = (0.3 * (m + 0.4 * math.sqrt(d)) + 4.0) * 2.0 ** ((q - 5) / 2.0)
    return _round_1995(value) if rounded else value


def inputs_from_case(case, stiffness_result=None, *, accuracy_grade: int, stiffness: str = "spurdyn",
                     running_in: str = "case_hardened", sigma_h_lim_MPa: float = 1500.0,
                     b_k_unity: bool = False) -> IsoKvInputs:
    """IsoKvInputs for the Case's pair and torque (stiffness_result: case.stiffness(), computed if None)."""
    if stiffness not in STIFFNESS_SOURCES:
        raise InputError("iso.stiffness", f"must be one of {STIFFNESS_SOURCES}, got {stiffness!r}")
    st = stiffness_result or case.stiffness()
    p, g = case.pair.pinion, case.pair.gear
    b_m = min(p.face_width_m, g.face_width_m)
    b_mm = b_m * 1e3
    eps = case.pair.contact_ratio
    k_total = st.k_mean if stiffness == "spurdyn" else st.iso6336_c_gamma  # N/m
    c_gamma = k_total / b_m * 1e-9  # N/m per m of face → N/(mm µm)
    m_e = equivalent_mass(2 * p.base_radius_m, 2 * g.base_radius_m, p.inertia_kg_m2, g.inertia_kg_m2)
    gears = [(gr.module_m * 1e3, 2 * gr.reference_radius_m * 1e3) for gr in (p, g)]
    f_pb = max(single_pitch_deviation_um(accuracy_grade, m, d) for m, d in gears)
    f_f = max(profile_tolerance_um(accuracy_grade, m, d, edition=1995, quantity="f_f_alpha") for m, d in gears)
    relief_um = max(p.relief.tip_magnitude_m, g.relief.tip_magnitude_m) * 1e6
    c_a = relief_um if relief_um > 0 else running_in_tip_relief_um(sigma_h_lim_MPa)
    return IsoKvInputs(pinion_teeth=p.teeth, contact_ratio=eps, face_width_mm=b_mm,
                       tangential_force_N=case.torque_Nm / p.reference_radius_m,
                       single_stiffness=c_gamma / (0.75 * eps + 0.25), mesh_stiffness=c_gamma,
                       reduced_mass_kg_per_mm=m_e / b_mm, pitch_diameter_mm=2 * p.reference_radius_m * 1e3,
                       f_pb_um=f_pb, f_f_alpha_um=f_f, tip_relief_um=c_a, running_in=running_in,
                       sigma_h_lim_MPa=sigma_h_lim_MPa, b_k_unity=b_k_unity)


def iso_kv_at_speed(inputs: IsoKvInputs, speed: float, scale):
    """Method-B K_v at the model's Ω (converted to the pinion speed with the model's PhysicalScale)."""
    from ..units import pinion_rpm

    return iso_kv(inputs, float(pinion_rpm(speed, scale)))
