"""Gear geometry: identities of the involute, the paper's Table 1/2 figures, the outline, and bad geometry."""
import dataclasses
import math

import numpy as np
import pytest

from solver.case_io import load_case
from solver.gears.geometry import Gear, inv
from solver.gears.pair import GearPair
from solver.gears.outline import gear_outline, root_half_angle, tooth_half_profile
from solver.gears.relief import Relief
from solver.validation import InputError


@pytest.fixture(scope="module")
def cnh():
    return load_case("cnh-28-43").pair


@pytest.fixture(scope="module")
def kb():
    return load_case("kahraman-blankenship-50-50").pair


def test_base_pitch_identity(cnh, kb):
    for pair in (cnh, kb):
        for g in (pair.pinion, pair.gear):
            assert g.base_pitch_m == pytest.approx(math.pi * g.module_m * math.cos(g.alpha), rel=1e-12)
        assert pair.pinion.base_pitch_m == pytest.approx(pair.gear.base_pitch_m, rel=1e-12)


def test_table1_figures(cnh):
    # Table 1: base radii 39.47/60.61 mm, contact ratio 1.29 at a = 111.0 mm, 2b 0.312 mm, backlash 0.346 mm
    assert cnh.pinion.base_radius_m * 1e3 == pytest.approx(39.47, abs=0.005)
    assert cnh.gear.base_radius_m * 1e3 == pytest.approx(60.61, abs=0.005)
    assert abs(cnh.contact_ratio - 1.29) < 0.01
    assert cnh.backlash_loa_m * 1e3 == pytest.approx(0.312, abs=0.005)
    assert cnh.circular_backlash_m * 1e3 == pytest.approx(0.346, abs=0.005)
    assert cnh.operating_pressure_angle_deg == pytest.approx(25.6, abs=0.05)
    # the tooth thicknesses of Table 1 follow from the profile shifts
    assert cnh.pinion.thickness_m * 1e3 == pytest.approx(6.12, abs=0.005)
    assert cnh.gear.thickness_m * 1e3 == pytest.approx(6.71, abs=0.005)


def test_table2_figures(kb):
    assert kb.contact_ratio == pytest.approx(1.7547, abs=5e-4)
    assert kb.backlash_loa_m * 1e3 == pytest.approx(0.136, abs=0.001)
    assert 2 * kb.pinion.base_radius_m * 1e3 == pytest.approx(140.95, abs=0.01)


def test_backlash_independent_formula(cnh):
    # circumferential backlash on the operating pitch circle from the tooth thicknesses there (a different route)
    a, aw = cnh.a_m, cnh.operating_pressure_angle_rad
    p, g = cnh.pinion, cnh.gear
    rw1 = a * p.teeth / (p.teeth + g.teeth)
    rw2 = a - rw1
    sw = [2 * rw * (x.thickness_m / (2 * x.reference_radius_m) + inv(x.alpha) - inv(aw)) for rw, x in ((rw1, p), (rw2, g))]
    jt = 2 * math.pi * rw1 / p.teeth - sw[0] - sw[1]
    assert cnh.circular_backlash_m == pytest.approx(jt, rel=1e-9)
    assert cnh.backlash_loa_m == pytest.approx(jt * math.cos(aw), rel=1e-9)


def test_centre_distance_from_backlash(cnh):
    solved = GearPair(cnh.pinion, cnh.gear, backlash_m=cnh.backlash_loa_m)
    assert solved.a_m == pytest.approx(0.111, abs=1e-9)
    wider = GearPair(cnh.pinion, cnh.gear, backlash_m=0.4e-3)
    assert wider.a_m > 0.111 and wider.backlash_loa_m == pytest.approx(0.4e-3, rel=1e-9)


def test_path_and_roll_angles(cnh):
    p, g = cnh.pinion, cnh.gear
    assert cnh.path_end_m == pytest.approx(math.sqrt(p.tip_radius_m**2 - p.base_radius_m**2))
    assert cnh.eap_roll_deg[0] == pytest.approx(p.tip_roll_deg)
    assert cnh.eap_roll_deg[1] == pytest.approx(g.tip_roll_deg)
    # the SAP lies above the form circle (no interference) and the pitch point inside the path
    assert cnh.sap_roll_deg[0] > p.form_roll_deg and cnh.sap_roll_deg[1] > g.form_roll_deg
    assert cnh.path_start_m < cnh.pitch_point_m < cnh.path_end_m
    # Table 1's relief starts inside the active profile
    assert cnh.sap_roll_deg[0] < p.relief.tip_start_roll_deg < cnh.eap_roll_deg[0]


def test_outline(cnh):
    for g in (cnh.pinion, cnh.gear):
        pts = gear_outline(g, points_per_tooth=48)
        assert pts.shape == (48 * g.teeth, 2)
        r = np.hypot(pts[:, 0], pts[:, 1])
        assert r.min() == pytest.approx(g.root_radius_m, rel=1e-12) and r.max() == pytest.approx(g.tip_radius_m)
        ang = np.unwrap(np.arctan2(pts[:, 1], pts[:, 0]))
        assert np.all(np.diff(ang) >= 0) and ang[-1] - ang[0] < 2 * math.pi
        closed = gear_outline(g, points_per_tooth=48, repeat_first=True)
        assert np.array_equal(closed[0], closed[-1])


def test_fillet_joins_involute_and_root(cnh):
    for g in (cnh.pinion, cnh.gear):
        r, th = tooth_half_profile(g, n_fillet=400, n_involute=50)
        assert r[0] == pytest.approx(g.root_radius_m, abs=1e-12)
        assert th[0] == pytest.approx(root_half_angle(g), abs=1e-12)
        k = np.searchsorted(r, g.form_radius_m)
        # continuous at the form circle: the half angle there is the involute's
        assert th[k] == pytest.approx(g.half_angle_at(g.form_radius_m), abs=1e-9)
        # the tooth gets thinner towards the tip everywhere (no undercut notch)
        assert np.all(np.diff(r * np.sin(th))[len(r) // 3:] < 0)


def _gear(**kw):
    d = dict(teeth=30, module_m=4e-3, pressure_angle_deg=20.0, tip_diameter_m=0.128, root_diameter_m=0.110,
             face_width_m=0.02, rack_tip_radius_m=1.52e-3, bore_diameter_m=0.04, youngs_modulus_Pa=206e9,
             poisson_ratio=0.3, mass_kg=1.0, inertia_kg_m2=1e-3, profile_shift=0.0)
    d.update(kw)
    return Gear(**d)


def test_bad_geometry_is_rejected():
    with pytest.raises(InputError, match=r"^tip_diameter_m must exceed the base diameter"):
        _gear(tip_diameter_m=0.112, root_diameter_m=0.100)
    with pytest.raises(InputError, match=r"^profile_shift too small: the rack flank undercuts"):
        _gear(teeth=10, tip_diameter_m=0.048, root_diameter_m=0.030, bore_diameter_m=0.01)
    with pytest.raises(InputError, match=r"relief.tip_magnitude_m must be >= 0"):
        Relief(tip_start_roll_deg=20.0, tip_magnitude_m=-1e-6)
    g = _gear()
    with pytest.raises(InputError, match=r"^contact_ratio must be >= 1"):
        short = _gear(tip_diameter_m=0.1225)
        GearPair(short, short, centre_distance_m=0.1201)
    small = _gear(teeth=14, tip_diameter_m=0.0656, root_diameter_m=0.0476, bore_diameter_m=0.015, profile_shift=0.2)
    GearPair(small, _gear(teeth=60, tip_diameter_m=0.248, root_diameter_m=0.230), centre_distance_m=0.150)  # fine
    with pytest.raises(InputError, match=r"^gear.tip_diameter_m interferes with the pinion's fillet"):
        GearPair(small, _gear(teeth=60, tip_diameter_m=0.252, root_diameter_m=0.230), centre_distance_m=0.150)
    with pytest.raises(InputError, match=r"^gear.tip_diameter_m too large: the tip circle reaches the mating root"):
        GearPair(small, _gear(teeth=60, tip_diameter_m=0.252, root_diameter_m=0.230), centre_distance_m=0.1492)
    with pytest.raises(InputError, match=r"^centre_distance_m too small: the teeth overlap"):
        GearPair(g, g, centre_distance_m=0.1195)


def test_relief_start_above_tip_is_rejected():
    with pytest.raises(InputError, match=r"relief.tip_start_roll_deg must be below the tip roll angle"):
        _gear(relief=Relief(tip_start_roll_deg=40.0, tip_magnitude_m=1e-5))


def test_outline_orientation_tooth0_on_x_axis(cnh):
    g = cnh.pinion
    n = 40
    pts = gear_outline(g, points_per_tooth=n)
    tooth0 = pts[:n]
    # tooth 0 is symmetric about the +x axis: its mirror image (y → −y) is the same set of points
    mirrored = tooth0 * np.array([1.0, -1.0])
    d = np.min(np.hypot(*(mirrored[:, None, :] - np.vstack([tooth0, pts[n:n + 1]])[None, :, :]).transpose(2, 0, 1)),
               axis=1)
    assert d.max() < 1e-12
    tip = tooth0[np.argmax(np.hypot(tooth0[:, 0], tooth0[:, 1]))]
    assert abs(math.atan2(tip[1], tip[0])) < math.pi / g.teeth
    # the start of the outline is the middle of the space before tooth 0
    assert math.atan2(pts[0, 1], pts[0, 0]) == pytest.approx(-math.pi / g.teeth)


def test_zero_backlash_pairs_are_accepted():
    """backlash_m = 0 (its documented lower bound) and an unshifted pair at its standard centre distance have no
    backlash; the formula's round-off (±1e-15 m) must not be read as overlapping teeth."""
    from solver.gears.stiffness import mesh_stiffness

    g = _gear()  # 30 teeth, m = 4 mm, x = 0: standard centre distance 120 mm
    at_standard = GearPair(g, g, centre_distance_m=0.120)
    assert at_standard.backlash_loa_m == 0.0
    assert at_standard.operating_pressure_angle_deg == pytest.approx(20.0, abs=1e-9)
    from_zero = GearPair(g, g, backlash_m=0.0)
    assert from_zero.backlash_loa_m == 0.0 and from_zero.a_m == pytest.approx(0.120, rel=1e-12)
    st = mesh_stiffness(from_zero, 200.0)
    assert st.k_mean > 0 and np.all(np.isfinite(st.k))
    # the allowance is 1e-9 of the module: a real overlap of a micrometre on the line of action is still refused
    tol = at_standard.backlash_tolerance_m
    assert tol == pytest.approx(4e-12)
    closer = 0.120 - 1e-6 / (2 * math.sin(math.radians(20)))  # about 1 µm of overlap along the line of action
    with pytest.raises(InputError, match=r"^centre_distance_m too small: the teeth overlap"):
        GearPair(g, g, centre_distance_m=closer)
