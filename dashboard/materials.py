"""Named gear materials for the gear form, and the inertia of a gear body from its density.

The case TOML holds a gear's E (``youngs_modulus_Pa``) and ν (``poisson_ratio``): they set the tooth, foundation
and Hertzian compliances of the mesh stiffness (solver/gears/compliance.py). A material name is a form helper that
writes both; the density ρ is not in the case: it only derives a polar inertia J (which the model uses, Eq. 2,
through the equivalent mass), when asked. The values are handbook figures at room temperature (steel: ISO 6336-2's
E = 206 000 N/mm², ν = 0.3), not a material's certificate: a drawing's own values are typed as custom.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from solver.validation import InputError, in_range

CUSTOM = "custom"
DENSITY_RANGE_KG_M3 = (500.0, 25000.0)  # a polymer gear … tungsten: anything outside is a typing error


@dataclass(frozen=True)
class Material:
    youngs_modulus_Pa: float
    poisson_ratio: float
    density_kg_m3: float


MATERIALS: dict[str, Material] = {
    "steel": Material(206e9, 0.3, 7850.0),
    "cast steel": Material(202e9, 0.3, 7800.0),
    "nodular cast iron (GJS)": Material(173e9, 0.3, 7100.0),
    "grey cast iron (GJL)": Material(126e9, 0.3, 7200.0),
}
CHOICES = (CUSTOM, *MATERIALS)


def material_of(gear) -> str:
    """The named material with the gear's E and ν, or CUSTOM."""
    for name, m in MATERIALS.items():
        if math.isclose(gear.youngs_modulus_Pa, m.youngs_modulus_Pa, rel_tol=1e-6) and \
                math.isclose(gear.poisson_ratio, m.poisson_ratio, rel_tol=1e-6):
            return name
    return CUSTOM


def density_of(gear, default: float = MATERIALS["steel"].density_kg_m3) -> float:
    """The density the form shows for a gear: its named material's, else ``default`` (the value typed last)."""
    name = material_of(gear)
    return MATERIALS[name].density_kg_m3 if name != CUSTOM else default


def checked_density(field: str, value) -> float:
    """ρ in kg/m³ from the form; InputError names ``field`` and the range."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(field, f"must be a number, got {value!r}")
    lo, hi = DENSITY_RANGE_KG_M3
    return in_range(field, float(value), lo=lo, hi=hi, unit="kg/m³")


def disc_inertia_kg_m2(gear, density_kg_m3: float) -> float:
    """J of the gear body as a solid ring from the bore to the reference (pitch) circle over the face width:
    J = ρ π b (d⁴ − d_bore⁴) / 32. Assumed: a plain disc (no web, hub or spokes) and teeth whose material above
    the pitch circle balances the tooth spaces below it. CNH 28/43 of Table 1: 7.3e-4 and 4.2e-3 kg m² against
    the paper's 8.0e-4 and 4.8e-3 (the paper does not say how it got its values)."""
    d, d_i = 2.0 * gear.reference_radius_m, gear.bore_diameter_m
    return density_kg_m3 * math.pi * gear.face_width_m * (d**4 - d_i**4) / 32.0
