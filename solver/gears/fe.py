"""Finite-element compliance of one gear at its flank points (2D, plane strain or stress, bore clamped).

Library: scikit-fem (quadratic triangles, ElementVector(ElementTriP2)); mesh: fe_mesh.gear_mesh. One sparse LU
factorisation per gear, then one solve per load point (a unit normal force on tooth 0's + side involute at a mesh
vertex), giving the influence table the hybrid contact analysis needs (fe_stiffness.py):

- self[k]: the displacement, along the load, of the point P_k where the load line through flank point k meets the
  tooth centre line (Weber's reference point, at the distance h of compliance.tooth_compliance). The local
  flattening between the flank and P_k is Weber's analytical term (compliance.contact_terms), so the point load's
  singularity at the flank is never read: P_k lies h ≈ 1–3 mm inside the tooth, many elements from the load.
- cross[k, m, l]: the displacement of tooth m's flank point l (m = ±1 … ±n_side) along its own load direction,
  under the unit load at tooth 0's point k: the coupling of the loaded teeth through the rim and body.

All per unit face width divided by b (m/N). The bore circle is clamped: displacements are relative to the shaft,
so the body's twist between bore and teeth is part of every value (no separate torsion term).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .compliance import tooth_compliance
from .fe_mesh import GearMesh, gear_mesh
from .geometry import Gear


@dataclass(frozen=True)
class GearInfluence:
    roll_m: np.ndarray  # (K,) roll length ρ = sqrt(r² − r_b²) of the load points, increasing
    self_m_per_N: np.ndarray  # (K,) displacement at P_k along the load per unit force
    cross_m_per_N: dict  # tooth offset m -> (K, K) displacement at tooth m's point l under the load at k
    centre_distance_m: np.ndarray  # (K,) Weber's h: from the flank point to P_k along the load
    n_vertices: int
    n_dofs: int


def inward_normal(gear: Gear, radius_m: np.ndarray, half_angle: np.ndarray) -> np.ndarray:
    """(2, n) unit inward normals of the + side involute (tooth centred on +x) at polar points (r, θ).

    The involute's normal is tangent to the base circle at angle θ_T = θ − α_r (α_r the profile angle); the
    outward normal is the counter-clockwise tangent there, (−sin θ_T, cos θ_T).
    """
    alpha_r = np.arccos(np.clip(gear.base_radius_m / radius_m, -1.0, 1.0))
    th_t = half_angle - alpha_r
    return np.vstack([np.sin(th_t), -np.cos(th_t)])


def _lame(gear: Gear, plane_strain: bool) -> tuple[float, float]:
    e, nu = gear.youngs_modulus_Pa, gear.poisson_ratio
    lam, mu = e * nu / ((1 + nu) * (1 - 2 * nu)), e / (2 * (1 + nu))
    if not plane_strain:  # plane stress: the 2D Lamé constant of a thin disc
        lam = 2 * lam * mu / (lam + 2 * mu)
    return lam, mu


def _rot(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def clamped_solver(points_m: np.ndarray, triangles: np.ndarray, clamp_radius_m: float, lame_lambda: float,
                   lame_mu: float):
    """(basis, solve): P2 plane elasticity on the mesh, every node on the circle r ≤ clamp_radius_m fixed;
    solve(rhs (N, K)) -> displacements (N, K) for K load vectors, from one sparse LU factorisation."""
    from scipy.sparse.linalg import splu
    from skfem import Basis, ElementTriP2, ElementVector, MeshTri, asm
    from skfem.models.elasticity import linear_elasticity

    msh = MeshTri(np.ascontiguousarray(points_m, dtype=float), np.ascontiguousarray(triangles))
    basis = Basis(msh, ElementVector(ElementTriP2()))
    stiff = asm(linear_elasticity(lame_lambda, lame_mu), basis)
    fixed = basis.get_dofs(lambda x: np.hypot(x[0], x[1]) < clamp_radius_m * (1 + 1e-9)).all()
    free = np.setdiff1d(np.arange(basis.N), fixed)
    lu = splu(stiff[free][:, free].tocsc(), permc_spec="MMD_AT_PLUS_A")  # symmetric ordering: half the fill

    def solve(rhs: np.ndarray) -> np.ndarray:
        u = np.zeros_like(rhs, dtype=float)
        u[free] = lu.solve(np.ascontiguousarray(rhs[free]))
        return u

    return basis, solve


def gear_influence(gear: Gear, width_m: float, spacing_m: float, *, plane_strain: bool = True,
                   n_side: int = 2, coarse_m: float | None = None, mesh: GearMesh | None = None) -> GearInfluence:
    """The influence table of `gear` (see the module text) on a mesh of boundary spacing `spacing_m`."""
    gm = mesh or gear_mesh(gear, spacing_m, n_side=n_side, coarse_m=coarse_m)
    basis, solve = clamped_solver(gm.points_m, gm.triangles, gm.bore_radius_m, *_lame(gear, plane_strain))
    # load points: tooth 0's + side involute vertices
    v0 = gm.flank_vertices[0]
    xy0 = gm.points_m[:, v0]
    r0, th0 = np.hypot(*xy0), np.arctan2(xy0[1], xy0[0])
    n0 = inward_normal(gear, r0, th0)
    rhs = np.zeros((basis.N, len(v0)))
    dofs = basis.nodal_dofs  # (2, n_vertices): x and y degree of freedom of each vertex
    for k, v in enumerate(v0):
        rhs[dofs[0, v], k], rhs[dofs[1, v], k] = n0[0, k] / width_m, n0[1, k] / width_m  # unit force per width b
    u = solve(rhs)
    # self term at P_k (Weber's reference point on the tooth centre line)
    tc = tooth_compliance(gear, np.minimum(r0, gear.tip_radius_m), width_m, plane_strain=plane_strain)
    h = tc.centre_distance
    p_pts = xy0 + n0 * h
    probe = basis.probes(p_pts)  # rows: x components of all points, then y components
    disp = probe @ u  # (2K, K)
    kk = len(v0)
    idx = np.arange(kk)
    self_c = disp[idx, idx] * n0[0] + disp[kk + idx, idx] * n0[1]
    cross = {}
    for m, vm in gm.flank_vertices.items():
        if m == 0:
            continue
        nm = _rot(2 * math.pi * m / gear.teeth) @ n0  # tooth m's normals: tooth 0's turned by m pitches
        ux, uy = u[dofs[0, vm]], u[dofs[1, vm]]  # (L, K): point l of tooth m under load k
        cross[m] = (ux * nm[0][:, None] + uy * nm[1][:, None]).T  # (K, L)
    roll = np.sqrt(np.maximum(r0**2 - gear.base_radius_m**2, 0.0))
    return GearInfluence(roll_m=roll, self_m_per_N=self_c, cross_m_per_N=cross, centre_distance_m=h,
                         n_vertices=gm.points_m.shape[1], n_dofs=basis.N)
