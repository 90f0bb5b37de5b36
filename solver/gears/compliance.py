"""Single-pair compliance of spur teeth along the path of contact (potential-energy method on the real tooth shape).

Per gear (all compliances are deflections along the line of action per unit normal force, m/N):
- bending, shear and axial compression of the tooth as a non-uniform cantilever on its generated shape (involute
  plus trochoid fillet, `outline.tooth_half_profile`), from the root chord S_f = 2 r_f sin θ_f to the contact point
  (Yang & Lin 1987; Tian 2004; Chaari, Fakhfakh & Haddar 2009; Ma et al. 2014):
      λ_b = ∫ [cos α₁ (d − x) − sin α₁ h]² / (E′ I_x) dx,  λ_s = ∫ 1.2 cos² α₁ / (G A_x) dx,  λ_a = ∫ sin² α₁ / (E′ A_x) dx
  with I_x = (2y)³ b/12, A_x = 2y b, (d, h) the contact point in the tooth frame and α₁ = α_y − θ_y the angle between
  the load and the tooth's transverse direction;
- gear-body ("fillet foundation") compliance of Sainsot, Velex & Duverger, J. Mech. Des. 126 (2004) 748, with the
  coefficient table of the reading notes;
- the body's global torsion (an annular disc of the face width between bore and root circle, twisted by F·r_b):
  λ_t = r_b² (1/r_int² − 1/r_f²)/(4π G b). Sainsot's body, clamped at the bore, already contains it for one loaded
  tooth; option `body_torsion="coupled"` takes it out of every pair and puts it once in series with the whole mesh
  (all loaded teeth twist the same body), "per_pair" keeps Sainsot's formula as published in every pair.
Per pair: contact by Weber/Banaschek (load dependent) or the constant Hertz line stiffness (option `contact`).

E′ = E/(1 − ν²) with `plane_strain=True` (faces wide against the tooth thickness: b/m ≳ 5), E otherwise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import InputError
from .geometry import Gear
from .pair import GearPair
from .outline import root_half_angle, tooth_half_profile

# Sainsot et al. (2004): X* = A/θ_f² + B h² + C h/θ_f + D/θ_f + E h + F  (rows L*, M*, P*, Q*)
SAINSOT = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}
# The ratio h = r_f/r_int is held to where the fit was made (beyond it the bore no longer matters, and the h² terms
# of the polynomial would grow without physical reason).
SAINSOT_H_RANGE = (1.4, 7.0)

CONTACT_LAWS = ("weber", "hertz")
BODY_TORSION = ("coupled", "per_pair")


def _sainsot(name: str, h: float, theta_f: float) -> float:
    a, b, c, d, e, f = SAINSOT[name]
    return a / theta_f**2 + b * h * h + c * h / theta_f + d / theta_f + e * h + f


def effective_modulus(gear: Gear, plane_strain: bool) -> float:
    return gear.youngs_modulus_Pa / (1.0 - gear.poisson_ratio**2) if plane_strain else gear.youngs_modulus_Pa


def sainsot_ratio(gear: Gear) -> float:
    """h = r_f/r_int as Sainsot's fit uses it (held to SAINSOT_H_RANGE; no bore: the upper end)."""
    h = gear.root_radius_m / gear.bore_radius_m if gear.bore_radius_m > 0 else SAINSOT_H_RANGE[1]
    return min(max(h, SAINSOT_H_RANGE[0]), SAINSOT_H_RANGE[1])


def torsion_compliance(gear: Gear, width_m: float, *, root_to_bore: float | None = None) -> float:
    """λ_t (m/N along the line of action): twist of the annular body between bore and root circle under F·r_b.

    Shear stress τ = T/(2π r² b) in the annulus, twist dθ/dr = τ/(G r): θ = T (1/r_int² − 1/r_f²)/(4π G b), T = F r_b.
    `root_to_bore` replaces r_f/r_int (Sainsot's held ratio, for taking the torsion out of his formula consistently).
    """
    g_mod = gear.youngs_modulus_Pa / (2.0 * (1.0 + gear.poisson_ratio))
    r_f = gear.root_radius_m
    h = root_to_bore if root_to_bore is not None else (r_f / gear.bore_radius_m if gear.bore_radius_m > 0 else None)
    if h is None:
        return 0.0  # no bore given: the torque enters at the axis; the body twist is not modelled
    return gear.base_radius_m**2 * (h * h - 1.0) / r_f**2 / (4.0 * math.pi * g_mod * width_m)


@dataclass(frozen=True)
class ToothCompliance:
    """Compliances of one tooth (m/N, along the load) at contact radii r_c, and the contact-point geometry."""

    bending: np.ndarray
    shear: np.ndarray
    axial: np.ndarray
    body: np.ndarray  # Sainsot's fillet foundation (includes the body torsion for one loaded tooth)
    centre_distance: np.ndarray  # distance from the contact point to the tooth centre line along the load (Weber's h)
    alpha1: np.ndarray  # load angle α₁ (rad)

    @property
    def tooth(self) -> np.ndarray:
        return self.bending + self.shear + self.axial


def tooth_compliance(gear: Gear, radius_m: np.ndarray, width_m: float, *, plane_strain: bool = True,
                     n_x: int = 1200) -> ToothCompliance:
    """Compliance of `gear`'s tooth loaded at radii `radius_m` on its involute (form circle ≤ r ≤ tip).

    Args:
        gear: the Gear. radius_m: contact radii (m). width_m: loaded face width (m).
        plane_strain: E′ = E/(1−ν²) (wide face) instead of E (thin disc).
        n_x: quadrature points along the tooth centre line.
    """
    rc = np.atleast_1d(np.asarray(radius_m, dtype=float))
    if np.any(rc < gear.base_radius_m * (1 - 1e-12)) or np.any(rc > gear.tip_radius_m * (1 + 1e-9)):
        raise InputError("radius_m", f"must lie on the involute between {gear.base_radius_m:.6g} and "
                         f"{gear.tip_radius_m:.6g} m")
    e1 = effective_modulus(gear, plane_strain)
    g_mod = gear.youngs_modulus_Pa / (2.0 * (1.0 + gear.poisson_ratio))
    b = width_m
    # tooth shape along its centre line: x from the gear centre, y the half thickness
    r_prof, th_prof = tooth_half_profile(gear, n_fillet=300, n_involute=400)
    xp, yp = r_prof * np.cos(th_prof), r_prof * np.sin(th_prof)
    order = np.argsort(xp)
    xp, yp = xp[order], yp[order]
    x0 = xp[0]  # the root chord (fillet meets the root circle)
    xg = np.linspace(x0, xp[-1], n_x)
    yg = np.interp(xg, xp, yp)
    inv_i = 12.0 / ((2.0 * yg) ** 3 * b)
    inv_a = 1.0 / (2.0 * yg * b)

    def cum(f):
        out = np.zeros_like(f)
        out[1:] = np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(xg))
        return out

    j0, j1, j2, k0 = cum(inv_i), cum(xg * inv_i), cum(xg * xg * inv_i), cum(inv_a)
    # contact point in the tooth frame
    alpha_c = np.arccos(np.clip(gear.base_radius_m / rc, -1.0, 1.0))
    theta_c = gear.base_half_angle - (np.tan(alpha_c) - alpha_c)
    d, h = rc * np.cos(theta_c), rc * np.sin(theta_c)
    a1 = alpha_c - theta_c
    ca, sa = np.cos(a1), np.sin(a1)
    J0, J1, J2, K0 = (np.interp(d, xg, j) for j in (j0, j1, j2, k0))
    bending = (ca * ca * (d * d * J0 - 2 * d * J1 + J2) - 2 * ca * sa * h * (d * J0 - J1) + sa * sa * h * h * J0) / e1
    shear = 1.2 * ca * ca * K0 / g_mod
    axial = sa * sa * K0 / e1
    # Sainsot's body compliance
    theta_f = root_half_angle(gear)
    r_f = gear.root_radius_m
    hh = sainsot_ratio(gear)
    x_load = d - h * np.tan(a1)  # the load line meets the tooth centre line here
    u_f = x_load - r_f  # from the root circle, along the centre line
    s_f = 2.0 * r_f * theta_f
    ls, ms, ps, qs = (_sainsot(k, hh, theta_f) for k in "LMPQ")
    body = ca * ca / (e1 * b) * (ls * (u_f / s_f) ** 2 + ms * (u_f / s_f) + ps * (1.0 + qs * np.tan(a1) ** 2))
    return ToothCompliance(bending=bending, shear=shear, axial=axial, body=body, centre_distance=h / ca, alpha1=a1)


@dataclass(frozen=True)
class PairCompliance:
    """Single-pair compliance at path positions s (clipped to the path for corner contact).

    The pair's deflection under a normal force F is d(F) = F·(linear + contact(F)):
      weber: d(F) = F·(Λ − c ln F) with Λ, c below (F in N, lengths in m);  hertz: d(F) = F·Λ (c = 0).
    """

    s_m: np.ndarray
    linear: np.ndarray  # tooth + body compliance of both gears (m/N), without the contact term
    log_const: np.ndarray  # Λ (m/N): linear part plus the contact term's constant
    log_slope: float  # c (m/N) multiplying −ln F (0 for the constant Hertz law)
    parts: dict  # named compliance contributions (m/N) for the record
    half_width_coeff: np.ndarray  # a²/F (m²/N): the Hertz half-width is a = sqrt(coeff·F)
    centre_distance_min: np.ndarray  # min(h1, h2) (m): Weber's law needs a well below it


def pair_compliance(pair: GearPair, s_m: np.ndarray, *, contact: str = "weber", plane_strain: bool = True,
                    body_torsion: str = "coupled") -> PairCompliance:
    """Compliance of one pair of teeth in contact at path positions s (m from T1)."""
    if contact not in CONTACT_LAWS:
        raise InputError("stiffness.contact", f"must be one of {CONTACT_LAWS}, got {contact!r}")
    if body_torsion not in BODY_TORSION:
        raise InputError("stiffness.body_torsion", f"must be one of {BODY_TORSION}, got {body_torsion!r}")
    p, g = pair.pinion, pair.gear
    b = min(p.face_width_m, g.face_width_m)  # the loaded (common) face width
    s = np.clip(np.asarray(s_m, dtype=float), pair.path_start_m, pair.path_end_m)
    length = pair.line_of_action_m
    r1 = np.sqrt(p.base_radius_m**2 + s**2)
    r2 = np.sqrt(g.base_radius_m**2 + (length - s) ** 2)
    t1 = tooth_compliance(p, np.minimum(r1, p.tip_radius_m), b, plane_strain=plane_strain)
    t2 = tooth_compliance(g, np.minimum(r2, g.tip_radius_m), b, plane_strain=plane_strain)
    # the torsion contained in Sainsot's formula, at the ratio h his fit was evaluated with
    lam_t = (torsion_compliance(p, b, root_to_bore=sainsot_ratio(p))
             + torsion_compliance(g, b, root_to_bore=sainsot_ratio(g)))
    body = t1.body + t2.body
    if body_torsion == "coupled":
        body = body - lam_t  # the torsion goes in series with the whole mesh instead (ltca.mesh_table)
        if np.any(body <= 0):
            raise InputError("bore_diameter_m", "makes the body torsion exceed Sainsot's body compliance; use "
                             "stiffness.body_torsion = \"per_pair\"")
    linear = t1.tooth + t2.tooth + body
    const, slope, a2 = contact_terms(pair, s, t1.centre_distance, t2.centre_distance, contact)
    log_const = linear + const
    parts = {"bending": t1.bending + t2.bending, "shear": t1.shear + t2.shear, "axial": t1.axial + t2.axial,
             "body": t1.body + t2.body, "torsion_removed": lam_t if body_torsion == "coupled" else 0.0}
    return PairCompliance(s_m=s, linear=linear, log_const=log_const, log_slope=slope, parts=parts,
                          half_width_coeff=a2, centre_distance_min=np.minimum(t1.centre_distance, t2.centre_distance))


def contact_terms(pair: GearPair, s: np.ndarray, h1: np.ndarray, h2: np.ndarray,
                  contact: str = "weber") -> tuple[np.ndarray, float, np.ndarray]:
    """The contact part of d(F) = F(Λ − c ln F): (Λ_contact, c, a²/F) at path positions s (m).

    weber: Weber/Banaschek with the Hertz half-width a = sqrt(4 F R*/(π b E*)), 1/E* = Σ (1 − ν²)/E, h1/h2 the
    distances from the contact point to each tooth's centre line along the load (the depth the approach is
    measured to); hertz: the constant line stiffness πb/(2/E*) (c = 0, no reference depth).
    """
    p, g = pair.pinion, pair.gear
    b = min(p.face_width_m, g.face_width_m)
    length = pair.line_of_action_m
    inv_estar = (1 - p.poisson_ratio**2) / p.youngs_modulus_Pa + (1 - g.poisson_ratio**2) / g.youngs_modulus_Pa
    rho1, rho2 = np.maximum(s, 1e-6), np.maximum(length - s, 1e-6)
    r_star = rho1 * rho2 / (rho1 + rho2)
    a2 = 4.0 * r_star * inv_estar / (math.pi * b)
    if contact == "hertz":
        k_h = math.pi * b / (2.0 * inv_estar)  # = π E b /(4(1 − ν²)) for equal materials
        return np.full_like(np.asarray(s, dtype=float), 1.0 / k_h), 0.0, a2
    c1 = 2 * (1 - p.poisson_ratio**2) / (math.pi * p.youngs_modulus_Pa * b)
    c2 = 2 * (1 - g.poisson_ratio**2) / (math.pi * g.youngs_modulus_Pa * b)
    ln_a0 = 0.5 * np.log(a2)  # ln a = ln_a0 + ½ ln F
    nu1, nu2 = p.poisson_ratio, g.poisson_ratio
    const = (c1 * (np.log(2 * h1) - ln_a0 - nu1 / (2 * (1 - nu1)))
             + c2 * (np.log(2 * h2) - ln_a0 - nu2 / (2 * (1 - nu2))))
    return const, 0.5 * (c1 + c2), a2
