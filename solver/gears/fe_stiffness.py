"""Mesh stiffness by finite elements, the hybrid way: FE compliance of each gear + Weber's local contact + the LTCA.

    fe_mesh_stiffness(pair, torque_Nm, options, fe=FeOptions()) -> MeshStiffness (method "fe")

Each gear is meshed whole (fe_mesh.py: all teeth, rim, bore clamped) and solved once per load point on its flank
(fe.py). A pair j at path position s_j has the pinion contact at roll length ρ1 = s_j and the gear's at
ρ2 = T1T2 − s_j. Its own deflection is d_j(F_j) = F_j (S1(ρ1) + S2(ρ2)) + Weber(F_j): S the FE displacement of
Weber's reference point on the tooth centre line, Weber's term (compliance.contact_terms) the flattening between
flank and that point. The loaded teeth also move each other through the rim and body: pair i's load displaces
pair j's flank points by C_ji F_i (FE cross terms of both gears, the tooth offset j − i). With the approach δ
(the rotation of the bores against each other, i.e. the STE along the line of action) contact requires

    δ = e_j + d_j(F_j) + Σ_{i≠j} C_ji F_i   for loaded pairs,  Σ F_j = F,

e_j the initial separation (relief of both flanks and, outside A..E, the rigid tip-corner gap: ltca.separations,
the same as the potential-energy method). Solved by the LTCA of ltca.solve with the coupling moved into the
separations and iterated to a fixed point (the coupling is a fraction of the self compliance: a contraction).
Corner contact outside A..E uses the compliance at the path end (the same named assumption as the PE method).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..validation import InputError, in_range, integer
from .compliance import contact_terms
from .fe import GearInfluence, gear_influence
from .pair import GearPair
from .ltca import solve
from .stiffness import MeshStiffness, StiffnessOptions, _table, stiffness_result

MAX_COUPLING_ITERATIONS = 200


@dataclass(frozen=True)
class FeOptions:
    """Discretisation of the FE method (not a modelling choice: the result must not depend on it; see the
    convergence table in docs/stiffness.md).

    divisions: boundary spacing on the loaded teeth h = module / divisions; the unloaded teeth and the bore get
        3h (at most module / 2), so the whole mesh refines with it.
    n_side: teeth each side of the loaded one meshed finely (their flank points give the coupling terms).
    rim_coupling: the loaded teeth move each other through the rim and body (physical, default). False keeps only
        each pair's own deflection (the PE method's picture with body_torsion = "per_pair"): a diagnosis of how
        much of the FE result the coupling makes, not a model of a real gear.
    """

    divisions: int = 12
    n_side: int = 2
    rim_coupling: bool = True

    def __post_init__(self):
        integer("fe.divisions", self.divisions, lo=4, hi=64)
        integer("fe.n_side", self.n_side, lo=2, hi=4)
        if not isinstance(self.rim_coupling, bool):
            raise InputError("fe.rim_coupling", f"must be true or false, got {self.rim_coupling!r}")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@lru_cache(maxsize=16)
def _influences(pair: GearPair, plane_strain: bool, divisions: int, n_side: int) -> tuple[GearInfluence, GearInfluence]:
    b = min(pair.pinion.face_width_m, pair.gear.face_width_m)
    out = []
    for gear in (pair.pinion, pair.gear):
        h = gear.module_m / divisions
        out.append(gear_influence(gear, b, h, plane_strain=plane_strain, n_side=n_side,
                                  coarse_m=min(3.0 * h, 0.5 * gear.module_m)))
    return out[0], out[1]


def _bilinear(grid: np.ndarray, table: np.ndarray, x_load: np.ndarray, x_point: np.ndarray) -> np.ndarray:
    """table[k, l] on grid × grid (increasing), at (x_load, x_point), clamped to the grid."""
    from scipy.interpolate import RegularGridInterpolator

    f = RegularGridInterpolator((grid, grid), table, method="linear", bounds_error=False, fill_value=None)
    xl = np.clip(x_load, grid[0], grid[-1])
    xp = np.clip(x_point, grid[0], grid[-1])
    return f(np.column_stack([xl.ravel(), xp.ravel()])).reshape(np.shape(x_load))


def fe_mesh_stiffness(pair: GearPair, torque_Nm: float, options: StiffnessOptions | None = None,
                      fe: FeOptions | None = None) -> MeshStiffness:
    """k(θ), STE(θ) by the hybrid FE method at the pinion torque `torque_Nm` (N m)."""
    opt = options or StiffnessOptions()
    fe = fe or FeOptions()
    torque = in_range("torque_Nm", torque_Nm, lo=0.0, lo_open=True, hi=1e6, unit="N m")
    if opt.contact != "weber":
        raise InputError("stiffness.contact", "must be \"weber\" for the FE method: the FE gives the displacement "
                         "at Weber's reference depth, and only Weber's law says how the flank moves against it")
    base = _table(pair, opt)  # positions, separations and the contact-law validity data (geometry only)
    inf1, inf2 = _influences(pair, opt.plane_strain, fe.divisions, fe.n_side)
    s = np.clip(base.s_m, pair.path_start_m, pair.path_end_m)
    rho1, rho2 = s, pair.line_of_action_m - s
    self_c = np.interp(rho1, inf1.roll_m, inf1.self_m_per_N) + np.interp(rho2, inf2.roll_m, inf2.self_m_per_N)
    h1 = np.interp(rho1, inf1.roll_m, inf1.centre_distance_m)
    h2 = np.interp(rho2, inf2.roll_m, inf2.centre_distance_m)
    const, slope, _ = contact_terms(pair, s, h1, h2, "weber")
    table = dataclasses.replace(base, log_const=self_c + const, log_slope=slope, series_compliance=0.0)
    # coupling C[n, j, i]: displacement at pair j per unit load of pair i (pinion tooth offset j − i, the gear's
    # i − j: the gear model is the mirror image, its loaded flank the − side)
    n, n_pairs = s.shape
    coupling = np.zeros((n, n_pairs, n_pairs))
    for j in range(n_pairs):
        for i in range(n_pairs):
            m = j - i
            if m == 0 or abs(m) > fe.n_side or not fe.rim_coupling:
                continue
            coupling[:, j, i] = (_bilinear(inf1.roll_m, inf1.cross_m_per_N[m], rho1[:, i], rho1[:, j])
                                 + _bilinear(inf2.roll_m, inf2.cross_m_per_N[-m], rho2[:, i], rho2[:, j]))
    force = torque / pair.pinion.base_radius_m
    ste, fj = solve(table, force)
    for _ in range(MAX_COUPLING_ITERATIONS):
        extra = np.einsum("nji,ni->nj", coupling, fj)
        ste_new, fj_new = solve(dataclasses.replace(table, separation_m=base.separation_m + extra), force)
        change = np.max(np.abs(fj_new - fj))
        ste, fj = ste_new, fj_new
        if change <= 1e-10 * force:
            break
    else:
        raise InputError("torque_Nm", f"the FE contact coupling did not converge in {MAX_COUPLING_ITERATIONS} "
                         f"iterations (last change {change / force:.2e} of the load)")
    return stiffness_result(pair, torque, opt, base.mesh_position, base.s_m, ste, fj, method="fe")
