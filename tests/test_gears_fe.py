"""Finite-element stiffness: the FE core against an elasticity solution, the mesh against the geometry, reciprocity
of the influence table, the hybrid LTCA against the potential-energy method, the CLI, and mesh convergence (slow)."""
import json
import math

import numpy as np
import pytest

from solver.case_io import load_case
from solver.gears.fe import clamped_solver, gear_influence, inward_normal
from solver.gears.fe_mesh import gear_mesh
from solver.gears.fe_stiffness import FeOptions, fe_mesh_stiffness
from solver.gears.compliance import tooth_compliance

COARSE = FeOptions(divisions=6)


@pytest.fixture(scope="module")
def plain():
    return load_case("cnh-28-43-unmodified")


@pytest.fixture(scope="module")
def pinion_influence(plain):
    g = plain.pair.pinion
    return gear_influence(g, 0.02, g.module_m / COARSE.divisions, coarse_m=0.5 * g.module_m)


def test_fe_core_twists_an_annulus_as_lame_says():
    """Annulus r_i = 20 mm, r_o = 40 mm, clamped at r_i, 160 equal tangential point loads on r_o (torque T):
    the elasticity solution twists radius r by θ(r) = T (1/r_i² − 1/r²)/(4π G b). Read at r = 30 mm, where the
    point loads' local fields have died out."""
    import meshpy.triangle as triangle

    ri, ro, b, e, nu = 0.02, 0.04, 0.02, 206e9, 0.3
    n_out, n_in = 160, 80
    a_out = np.linspace(0, 2 * math.pi, n_out, endpoint=False)
    a_in = np.linspace(0, 2 * math.pi, n_in, endpoint=False)
    pts = np.vstack([np.column_stack([ro * np.cos(a_out), ro * np.sin(a_out)]),
                     np.column_stack([ri * np.cos(a_in), ri * np.sin(a_in)])])
    facets = [(i, (i + 1) % n_out) for i in range(n_out)] + [(n_out + i, n_out + (i + 1) % n_in) for i in range(n_in)]
    info = triangle.MeshInfo()
    info.set_points(pts)
    info.set_facets(facets)
    info.set_holes([(0.0, 0.0)])
    mesh = triangle.build(info, max_volume=(2e-3) ** 2, min_angle=28, allow_boundary_steiner=False)
    p, t = np.array(mesh.points).T, np.array(mesh.elements).T
    lam, mu = e * nu / ((1 + nu) * (1 - 2 * nu)), e / (2 * (1 + nu))
    basis, solve = clamped_solver(p, t, ri, lam, mu)
    torque = 100.0  # N m
    f_each = torque / ro / n_out / b  # per unit thickness
    rhs = np.zeros((basis.N, 1))
    for v in range(n_out):
        rhs[basis.nodal_dofs[0, v], 0] = -f_each * math.sin(a_out[v])
        rhs[basis.nodal_dofs[1, v], 0] = f_each * math.cos(a_out[v])
    u = solve(rhs)[:, 0]
    rm = 0.03
    ang = np.linspace(0, 2 * math.pi, 50, endpoint=False)
    probe = np.vstack([rm * np.cos(ang), rm * np.sin(ang)])
    d = basis.probes(probe) @ u
    tangential = -d[:50] * np.sin(ang) + d[50:] * np.cos(ang)
    theta = tangential.mean() / rm
    expected = torque * (1 / ri**2 - 1 / rm**2) / (4 * math.pi * mu * b)
    assert theta == pytest.approx(expected, rel=2e-3)
    assert np.std(tangential) / np.mean(tangential) < 2e-3  # axisymmetric: no trace of the discrete loads


def test_gear_mesh_follows_the_generated_tooth(plain):
    g = plain.pair.pinion
    gm = gear_mesh(g, g.module_m / 6)
    # area of the triangles = area of the outline polygon − area of the bore polygon (no hole, no overlap)
    p, t = gm.points_m, gm.triangles
    a = p[:, t[1]] - p[:, t[0]]
    c = p[:, t[2]] - p[:, t[0]]
    tri_area = 0.5 * (a[0] * c[1] - a[1] * c[0])
    assert np.all(tri_area > 0)
    r = np.hypot(*p)
    boundary_outer = np.arange(p.shape[1])[r > g.root_radius_m * (1 - 1e-9)]
    assert len(boundary_outer) > 0
    # the load vertices lie on tooth 0's + side involute from the form circle to the tip
    v = gm.flank_vertices[0]
    rv, thv = np.hypot(*p[:, v]), np.arctan2(p[1, v], p[0, v])
    assert rv[0] == pytest.approx(g.form_radius_m, rel=1e-9) and rv[-1] == pytest.approx(g.tip_radius_m, rel=1e-9)
    assert np.all(np.diff(rv) > 0)
    assert np.allclose(thv, [g.half_angle_at(x) for x in rv], atol=1e-9)
    # the neighbours' flank vertices are tooth 0's turned by whole pitches
    for m in (-2, -1, 1, 2):
        ang = 2 * math.pi * m / g.teeth
        rot = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]])
        assert np.allclose(p[:, gm.flank_vertices[m]], rot @ p[:, v], atol=1e-12)
    # total area against the polygon's (shoelace) and the bore's
    full = np.sum(tri_area)
    from solver.gears.outline import gear_outline

    outline = gear_outline(g, points_per_tooth=400)
    x, y = outline[:, 0], outline[:, 1]
    poly = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    assert full == pytest.approx(poly - math.pi * g.bore_radius_m**2, rel=2e-3)  # bore polygon and resampling
    # the load normals are the involute's: perpendicular to the flank's chord direction
    nrm = inward_normal(g, rv, thv)
    chord = np.diff(p[:, v], axis=1)
    mid = 0.5 * (nrm[:, 1:] + nrm[:, :-1])
    assert np.max(np.abs(np.sum(chord * mid, axis=0)) / np.hypot(*chord)) < 2e-3


def test_influence_table_is_reciprocal_and_plausible(plain, pinion_influence):
    inf = pinion_influence
    g = plain.pair.pinion
    # Maxwell–Betti: load at tooth 0 point k read at tooth m point l = load at tooth m point l read at tooth 0
    # point k = (turning the gear) load at tooth 0 point l read at tooth −m point k
    for m in (1, 2):
        a, b = inf.cross_m_per_N[m], inf.cross_m_per_N[-m].T
        assert np.max(np.abs(a - b)) < 0.02 * np.max(np.abs(a))
    # Weber's reference points lie on the tooth centre line, inside the tooth
    assert np.all(inf.centre_distance_m > 0)
    # the FE tooth + body compliance against the potential-energy one (beam + Sainsot's fillet foundation, an
    # independent method): within 25 % over the flank
    r = np.hypot(g.base_radius_m, inf.roll_m)
    tc = tooth_compliance(g, np.minimum(r, g.tip_radius_m), 0.02)
    ratio = inf.self_m_per_N / (tc.tooth + tc.body)
    assert np.all((ratio > 0.75) & (ratio < 1.25)), ratio
    # the neighbours move with the twisted body: positive, a fraction of the loaded tooth's own displacement
    assert np.all(inf.cross_m_per_N[1] > 0) and np.all(inf.cross_m_per_N[1] < inf.self_m_per_N[:, None])


def test_fe_stiffness_against_potential_energy(plain):
    pe = plain.stiffness()
    fe = fe_mesh_stiffness(plain.pair, plain.torque_Nm, plain.stiffness_options, COARSE)
    assert fe.method == "fe" and pe.method == "pe"
    assert set(fe.to_dict()) == set(pe.to_dict())
    assert np.allclose(fe.load_share.sum(axis=1), 1.0, atol=1e-9)
    # two independent compliance models of the same pair: the mean within 10 %, the variation the same order
    assert fe.k_mean == pytest.approx(pe.k_mean, rel=0.10)
    assert 0.4 < fe.k_pp / pe.k_pp < 1.6
    # more load (same geometry): stiffer contact (Weber's log term) and more corner contact, k_mean up
    heavier = fe_mesh_stiffness(plain.pair, 2 * plain.torque_Nm, plain.stiffness_options, COARSE)
    assert heavier.k_mean > fe.k_mean


def test_fe_rejects_what_it_cannot_model(plain):
    import dataclasses

    from solver.validation import InputError

    with pytest.raises(InputError, match=r"^stiffness.contact must be \"weber\" for the FE method"):
        fe_mesh_stiffness(plain.pair, 470.0, dataclasses.replace(plain.stiffness_options, contact="hertz"), COARSE)
    with pytest.raises(InputError, match=r"^fe.divisions must be"):
        FeOptions(divisions=2)
    g = plain.pair.pinion
    with pytest.raises(InputError, match=r"^bore_diameter_m must be > 0 for the finite-element stiffness"):
        gear_mesh(dataclasses.replace(g, bore_diameter_m=0.0), g.module_m / 6)


def test_cli_method_fe(tmp_path, capsys):
    from solver.cli import main

    out = tmp_path / "k.json"
    assert main(["stiffness", "cnh-28-43-unmodified", "--method", "fe", "--fe-divisions", "6",
                 "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["method"] == "fe" and d["fe"]["divisions"] == 6 and d["fe"]["seconds"] > 0
    assert len(d["k"]) == 240 and d["k_mean"] > 0
    assert "[fe]" in capsys.readouterr().out
    assert main(["stiffness", "cnh-28-43", "--fe-divisions", "6"]) == 2  # only with --method fe
    assert "--fe-divisions applies only with --method fe" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["cnh-28-43", "cnh-28-43-unmodified"])
def test_fe_mesh_convergence(preset):
    """Three refinements (h = m/6, m/12, m/24): the last step moves k_mean by < 0.5 % and k_pp by < 3 %."""
    case = load_case(preset)
    res = [fe_mesh_stiffness(case.pair, case.torque_Nm, case.stiffness_options, FeOptions(divisions=d))
           for d in (6, 12, 24)]
    km = [r.k_mean for r in res]
    kp = [r.k_pp for r in res]
    assert abs(km[2] - km[1]) / km[2] < 0.005
    assert abs(kp[2] - kp[1]) / kp[2] < 0.03
    assert abs(km[2] - km[1]) <= abs(km[1] - km[0]) + 1e-3 * km[2]  # the changes shrink
