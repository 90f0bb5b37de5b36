"""3D gear geometry: real outlines on the true centre distance, meshing without overlap, backlash = 2b."""
import math

import numpy as np
import pytest

from dashboard.gears3d import MeshKinematics, extrude, gear_mesh, points_inside, polygon_world, quat_z
from solver.gears.outline import gear_outline


def _table1_pair():
    try:
        from solver.case_io import load_case

        return load_case("cnh-28-43").pair
    except Exception:  # presets not landed yet: Table 1's drawing data (reading notes: a = 111.0 mm)
        from solver.gears.geometry import Gear
        from solver.gears.pair import GearPair

        kw = dict(module_m=3e-3, pressure_angle_deg=20, face_width_m=0.02, rack_tip_radius_m=0.9e-3,
                  bore_diameter_m=0.04, youngs_modulus_Pa=206e9, poisson_ratio=0.3)
        p = Gear(teeth=28, tip_diameter_m=93.1e-3, root_diameter_m=79.1e-3, mass_kg=0.72, inertia_kg_m2=8e-4,
                 profile_shift=1.93 / 3, **kw)
        g = Gear(teeth=43, tip_diameter_m=139.7e-3, root_diameter_m=126.2e-3, mass_kg=1.98, inertia_kg_m2=4.8e-3,
                 profile_shift=2.75 / 3, **kw)
        return GearPair(p, g, centre_distance_m=0.111)


@pytest.fixture(scope="module")
def setup():
    pair = _table1_pair()
    kin = MeshKinematics(pair)
    o1 = gear_outline(pair.pinion, 100)
    o2 = gear_outline(pair.gear, 100)
    return pair, kin, o1, o2


def _distance_to_polygon(c, poly):
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", c - a, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
    return float(np.min(np.hypot(*(a + t[:, None] * ab - c).T)))


def _overlap(kin, o1, o2, theta1, z_bar):
    p = polygon_world(o1, theta1)
    g = polygon_world(o2, kin.gear_angle(theta1, z_bar), (kin.a, 0.0))
    near = lambda q: q[np.hypot(q[:, 0] - kin.point_on_path(kin.loa / 2)[0], q[:, 1]) < 0.02]  # noqa: E731
    return int(points_inside(near(g), p).sum() + points_inside(near(p), g).sum())


@pytest.mark.parametrize("frac", [0.0, 0.2, 0.45, 0.7, 0.95])
def test_gears_mesh_without_overlap_and_backlash_is_2b(setup, frac):
    pair, kin, o1, o2 = setup
    theta1 = frac * 2 * math.pi / kin.z1
    assert _overlap(kin, o1, o2, theta1, 0.5) == 0  # at rest: drive flanks just touch (z̄ = ½)
    assert _overlap(kin, o1, o2, theta1, 0.5 + 0.02) > 0  # pushed further: the drive flanks overlap
    assert _overlap(kin, o1, o2, theta1, -0.5 + 0.02) == 0  # inside the backlash: free
    assert _overlap(kin, o1, o2, theta1, -0.5 - 0.02) > 0  # past −½: the coast flanks overlap (gap was 2b)


def test_teeth_on_path_follow_the_contact_ratio(setup):
    pair, kin, _, _ = setup
    counts = [len(kin.teeth_on_path(t)) for t in np.linspace(0, 2 * math.pi / kin.z1, 400, endpoint=False)]
    two = np.mean(np.asarray(counts) == 2)
    assert set(counts) <= {1, 2}
    assert two == pytest.approx(pair.contact_ratio - 1.0, abs=0.01)  # fraction of double contact = ε − 1
    for k1, k2, s in kin.teeth_on_path(0.3):
        assert pair.path_start_m - 1e-12 <= s <= pair.path_end_m + 1e-12


def test_contact_point_lies_on_both_flanks(setup):
    pair, kin, o1, o2 = setup
    theta1 = 0.37
    for k1, k2, s in kin.teeth_on_path(theta1):
        c = kin.point_on_path(s)
        p = polygon_world(o1, theta1)
        g = polygon_world(o2, kin.rigid_gear_angle(theta1), (kin.a, 0.0))
        # the contact point is on both outlines (within the polygon sampling)
        assert _distance_to_polygon(c, p) < 2e-6
        assert _distance_to_polygon(c, g) < 2e-6
        # the highlighted teeth are the ones there
        assert abs(math.remainder(math.atan2(c[1], c[0]) - theta1 - 2 * math.pi * k1 / kin.z1, 2 * math.pi)) < math.pi / kin.z1
        ang2 = math.atan2(c[1], c[0] - kin.a) - kin.rigid_gear_angle(theta1) - 2 * math.pi * k2 / kin.z2
        assert abs(math.remainder(ang2, 2 * math.pi)) < math.pi / kin.z2


def test_meshes_are_closed_and_sized(setup):
    pair, *_ = setup
    for gear in (pair.pinion, pair.gear):
        m = gear_mesh(gear)
        v, f = m.vertices, m.faces
        assert v.dtype == np.float32 and f.dtype == np.uint32 and f.max() < len(v)
        assert np.isclose(v[:, 2].max() - v[:, 2].min(), gear.face_width_m, rtol=1e-6)
        r = np.hypot(v[:, 0], v[:, 1])
        assert r.min() == pytest.approx(gear.bore_radius_m, rel=1e-6)  # the bore
        assert r.max() == pytest.approx(gear.tip_radius_m, rel=1e-3)
        assert _watertight(v, f)
        assert len(v) * 12 + len(f) * 12 < 400_000  # sent once; keep it light
        assert len(m.tooth_faces) > 0
        assert _watertight(m.tooth_vertices, m.tooth_faces)
        # the front face looks towards +z (the camera side): back-face culling must not hide it
        a, b, c = (v[f[:, k]].astype(float) for k in range(3))
        nz = np.cross(b - a, c - a)[:, 2]
        top = (a[:, 2] + b[:, 2] + c[:, 2]) / 3 > 0.49 * gear.face_width_m
        assert np.all(nz[top] > 0)


def test_extrude_open_arc_is_capped():
    arc = np.column_stack([np.cos(np.linspace(0, 1, 10)), np.sin(np.linspace(0, 1, 10))]) * 2
    v, f = extrude(arc, 1.0, 0.5, closed=False)
    assert _watertight(v, f)


def _watertight(v, f) -> bool:
    """Every edge shared by exactly two triangles once coincident vertices are welded, all facing outwards."""
    _, weld = np.unique(np.round(v.astype(float), 9), axis=0, return_inverse=True)
    fw = weld.ravel()[f]
    directed = np.concatenate([fw[:, [0, 1]], fw[:, [1, 2]], fw[:, [2, 0]]])
    # consistently oriented: each directed edge once, and its reverse once
    _, counts = np.unique(np.concatenate([directed, directed[:, ::-1]]), axis=0, return_counts=True)
    counts //= 1
    uniq_dir = len(np.unique(directed, axis=0)) == len(directed)
    # outward orientation: the signed volume of a closed mesh is positive
    a, b, c = (v[f[:, k]].astype(float) for k in range(3))
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    return bool(uniq_dir and np.all(counts == 2) and volume > 0)


def test_quat_z():
    w, x, y, z = quat_z(math.pi)
    assert (w, x, y) == pytest.approx((0, 0, 0), abs=1e-12) and z == pytest.approx(1)


def test_mesh_position_zero_puts_a_flank_at_T1(setup):
    """u = 0 (the stiffness convention, κ(τ) with u = Ωτ/2π) means a pinion drive flank at s = 0."""
    pair, kin, _, _ = setup
    theta = kin.pinion_angle(0.0)
    s = kin._s_drive(theta, np.arange(kin.z1))
    assert np.min(np.abs(np.remainder(s + 0.5 * kin.pb, kin.pb) - 0.5 * kin.pb)) < 1e-12
    # a quarter cycle later every flank has moved a quarter base pitch
    s2 = kin._s_drive(kin.pinion_angle(0.25), np.arange(kin.z1))
    assert np.allclose(s2 - s, 0.25 * kin.pb)


class _Handle:
    def __init__(self, name, **kw):
        self.name, self.props = name, dict(kw)
        self.wxyz, self.visible, self.color, self.colors, self.text = (1, 0, 0, 0), kw.get("visible", True), \
            kw.get("color"), kw.get("colors"), kw.get("text")

    def remove(self):
        pass


class _FakeScene:
    """Records what GearScene adds; stands in for viser's scene API (no browser needed)."""

    def __init__(self):
        self.nodes = {}

    def _add(self, name, *args, **kw):
        h = _Handle(name, **kw)
        if args and isinstance(args[0], str):
            h.text = args[0]
        self.nodes[name] = h
        return h

    add_frame = add_mesh_simple = add_line_segments = add_label = _add


def test_scene_flashes_contact_loss_and_backside_impacts(setup):
    from dashboard.jobs import PointRequest, point
    from dashboard.scene3d import STATE_RGB, STATE_TEXT, GearScene
    from solver.case_io import load_case

    pair, *_ = setup
    case = load_case("cnh-28-43-low-torque")
    resp = None
    for speed in (0.6, 0.8, 1.0, 1.2, 1.4):  # find a response that loses contact and hits the back side
        r = point(PointRequest(case.replace(damping_ratio=0.005), speed)).response
        if (r.contact == 0).any() and (r.contact == -1).any():
            resp = r
            break
    assert resp is not None, "no speed with backside impacts found for the check"
    scene = _FakeScene()
    gs = GearScene(scene, fps=25)
    gs.set_pair(pair)
    gs.set_response(resp)
    cycles = np.asarray(resp.tau) * resp.speed / (2 * np.pi)
    cycles = cycles - cycles[0]
    seen = set()
    for state in (1, 0, -1):
        i = int(np.flatnonzero(resp.contact == state)[len(np.flatnonzero(resp.contact == state)) // 2])
        gs._cycles = float(cycles[i])
        gs._flash_until = 0.0  # no hold from the previous state
        gs._apply_frame(1e9)
        hl = [h for k, h in scene.nodes.items() if "/hl" in k and h.visible]
        assert hl and all(h.color == STATE_RGB[state] for h in hl)
        assert scene.nodes["/gears/state"].text == STATE_TEXT[state]
        seen.add(state)
        # the wheel turns with the deflection z̄ (magnified about its mean)
        kin = gs._kin
        expected = kin.gear_angle(kin.pinion_angle(gs._cycles), float(resp.z[i]), mean_z_bar=float(np.mean(resp.z)),
                                  magnification=gs.magnification)
        w, _, _, z = scene.nodes["/gears/wheel"].wxyz
        assert np.isclose(2 * np.arctan2(z, w), np.arctan2(np.sin(expected), np.cos(expected)), atol=1e-9)
    assert seen == {1, 0, -1}
