"""Tooth compliance, LTCA and mesh stiffness: an independent published value, identities, and the relief effect."""
import dataclasses
import math

import numpy as np
import pytest

from solver.case_io import load_case
from solver.gears.compliance import pair_compliance, torsion_compliance
from solver.gears.geometry import Gear
from solver.gears.pair import GearPair
from solver.gears.ltca import corner_gap, mesh_table, solve
from solver.gears.stiffness import StiffnessOptions, backside_phase, fourier, mesh_stiffness


@pytest.fixture(scope="module")
def relief():
    return load_case("cnh-28-43").pair


@pytest.fixture(scope="module")
def plain():
    return load_case("cnh-28-43-unmodified").pair


def _standard(z):
    m, r = 4e-3, z * 2e-3
    return Gear(teeth=z, module_m=m, pressure_angle_deg=20.0, tip_diameter_m=2 * r + 2 * m,
                root_diameter_m=2 * r - 2.5 * m, face_width_m=0.02, rack_tip_radius_m=0.38 * m,
                bore_diameter_m=(2 * r - 2.5 * m) / 2.0, youngs_modulus_Pa=206e9, poisson_ratio=0.3, mass_kg=1.0,
                inertia_kg_m2=1e-3, profile_shift=0.0)


def test_single_pair_stiffness_against_iso6336():
    """Independent published value: ISO 6336-1:2006, method B, single stiffness c' = c'_th C_M C_R C_B.

    Standard 30/30 pair, m = 4 mm, basic rack 20°/1.25 m/0.38 m, solid blanks (C_R = 1), C_M = 0.8:
    q' = 0.04723 + 0.15551/30 + 0.25791/30 = 0.061010 mm µm/N, c'_th = 16.39, C_B = 1 + 0.5(1.2 − 1.25) = 0.975,
    c' = 12.78 N/(mm µm). c' is the stiffness of one pair in the single-contact zone, from measurements on solid
    gears (tooth, fillet foundation and contact; no twist of the body between bore and rim). We compare our maximum
    single-pair stiffness over the single-contact zone without the global body torsion, at 500 N/mm, and accept
    ±20 % (the ISO fit's own scatter against the Weber/Schäfer data it summarises is about that).
    """
    g = _standard(30)
    pair = GearPair(g, g, centre_distance_m=0.1201)
    s = np.linspace(pair.path_end_m - pair.base_pitch_m, pair.path_start_m + pair.base_pitch_m, 41)
    pc = pair_compliance(pair, s, body_torsion="coupled")  # body torsion taken out of every pair
    force = 500.0 * 20.0
    c_ours = (1.0 / (pc.log_const - pc.log_slope * math.log(force))).max() / 0.02 / 1e9  # N/(mm µm)
    c_iso = 0.8 * 0.975 / (0.04723 + 0.15551 / 30 + 0.25791 / 30)
    assert c_iso == pytest.approx(12.78, abs=0.01)
    assert 0.8 < c_ours / c_iso < 1.2, (c_ours, c_iso)


def test_torsion_compliance_closed_form():
    g = _standard(30)
    g_mod = 206e9 / 2.6
    expected = g.base_radius_m**2 * (1 / g.bore_radius_m**2 - 1 / g.root_radius_m**2) / (4 * math.pi * g_mod * 0.02)
    assert torsion_compliance(g, 0.02) == pytest.approx(expected, rel=1e-12)


def test_load_shares_sum_to_the_load(relief, plain):
    for pair in (relief, plain):
        table = mesh_table(pair, positions=120)
        for torque in (50.0, 100.0, 470.0, 1000.0):
            force = torque / pair.pinion.base_radius_m
            ste, fj = solve(table, force)
            assert np.all(fj >= 0)
            assert np.allclose(fj.sum(axis=1), force, rtol=1e-9)
            # each loaded pair's deflection matches the common approach (the equilibrium the solver claims)
            lam, c, e = table.log_const, table.log_slope, table.separation_m
            delta = ste - force * table.series_compliance
            loaded = fj > 1e-9 * force
            d = fj * (lam - c * np.log(np.where(loaded, fj, 1.0)))
            assert np.allclose((e + d)[loaded], np.broadcast_to(delta[:, None], fj.shape)[loaded], rtol=1e-8)
            # unloaded pairs are still open: their separation exceeds the approach
            assert np.all(e[~loaded] >= np.broadcast_to(delta[:, None], e.shape)[~loaded] - 1e-12)


def test_single_contact_zone_carries_everything(plain):
    st = mesh_stiffness(plain, 470.0, StiffnessOptions(positions_per_cycle=240, corner_contact=False))
    n_loaded = (st.load_share > 1e-12).sum(axis=1)
    assert set(n_loaded) == {1, 2}
    # the fraction of the cycle with two pairs is ε − 1 without corner contact
    assert np.mean(n_loaded == 2) == pytest.approx(plain.contact_ratio - 1.0, abs=2.0 / 240)


def test_relief_effect_as_in_the_paper(relief, plain):
    """Paper: relief lowers STE_pp (11.65 → 5.1 µm) and k_pp at 470 N m; at 100 N m with relief STE_pp = 13.54 µm,
    above what the unmodified pair shows at that load."""
    r470, p470 = mesh_stiffness(relief, 470.0), mesh_stiffness(plain, 470.0)
    assert r470.ste_pp < 0.5 * p470.ste_pp
    assert r470.k_pp < 0.5 * p470.k_pp
    r100, p100 = mesh_stiffness(relief, 100.0), mesh_stiffness(plain, 100.0)
    assert r100.ste_pp > 2.0 * p100.ste_pp
    assert r100.ste_pp > r470.ste_pp


def test_hertz_law_is_load_independent_without_corner_contact(plain):
    opt = StiffnessOptions(contact="hertz", corner_contact=False, positions_per_cycle=60)
    a, b = mesh_stiffness(plain, 100.0, opt), mesh_stiffness(plain, 900.0, opt)
    np.testing.assert_allclose(a.k, b.k, rtol=1e-12)
    # Weber's contact stiffens with load
    w1, w2 = mesh_stiffness(plain, 100.0), mesh_stiffness(plain, 900.0)
    assert w2.k_mean > w1.k_mean


def test_corner_gap_vanishes_at_the_path_ends_and_grows(kb_pair=None):
    pair = load_case("kahraman-blankenship-50-50").pair
    d = np.array([1e-6, 1e-4, 5e-4, 1e-3])
    after, _, _ = corner_gap(pair, pair.path_end_m + d)
    before, _, _ = corner_gap(pair, pair.path_start_m - d)
    assert after[0] < 1e-9 and np.all(np.diff(after) > 0)
    # quadratic growth: gap(2x)/gap(x) → 4
    assert after[3] / after[2] == pytest.approx(4.0, rel=0.1)
    # identical gears: the two ends are mirror images
    np.testing.assert_allclose(before, after, rtol=1e-6, atol=1e-12)


def test_fourier_series_reconstructs_k(relief):
    st = mesh_stiffness(relief, 470.0, StiffnessOptions(positions_per_cycle=64, n_harmonics=32))
    k0, harm = fourier(st.k, 31)
    u = st.mesh_position
    rec = k0 + sum(a * np.cos(2 * np.pi * (i + 1) * u - ph) for i, (a, ph) in enumerate(harm))
    nyq = st.k - rec  # what is left is the Nyquist line only
    assert np.allclose(np.abs(nyq), np.abs(nyq[0]), rtol=1e-6, atol=1e-3)
    assert k0 == pytest.approx(st.k_mean, rel=1e-12)


def test_backside_phase_of_identical_gears_is_pi():
    pair = load_case("kahraman-blankenship-50-50").pair
    st = mesh_stiffness(pair, 340.0)
    assert st.backside_phase == pytest.approx(math.pi, abs=2 * math.pi / 960)
    assert st.backside_fit_rms < 1e-3


def test_backside_phase_recovers_a_known_shift(relief):
    # a symmetric test curve k(u) = cos(2π(u − u0)): its mirror about C is a pure shift by C − 2u0
    from solver.gears.stiffness import coast_position_offset

    n, u0 = 240, 0.1
    u = np.arange(n) / n
    k = 3e8 + 5e7 * np.cos(2 * np.pi * (u - u0))
    psi, rms = backside_phase(relief, k)
    expected = np.mod(2 * np.pi * (coast_position_offset(relief) - 2 * u0), 2 * np.pi)
    assert psi == pytest.approx(expected, abs=2 * np.pi / (4 * n))
    assert rms < 0.01


def test_omega_n_conventions(relief):
    st = mesh_stiffness(relief, 470.0)
    p, g = relief.pinion, relief.gear
    m_base = 1 / ((2 * p.base_radius_m) ** 2 / (4 * p.inertia_kg_m2) + (2 * g.base_radius_m) ** 2 / (4 * g.inertia_kg_m2))
    assert st.omega_n == pytest.approx(math.sqrt(st.k_mean / m_base), rel=1e-12)
    assert st.omega_n_pitch / st.omega_n == pytest.approx(1 / math.cos(math.radians(20)), rel=2e-3)


def _flank_angle(centre, rb, q, sign, radius):
    """Polar angle (about `centre`) at `radius` of the involute of base radius rb through q, unwinding by `sign`."""
    d = q - centre
    rho, chi = math.hypot(*d), math.atan2(d[1], d[0])
    inv = lambda r: math.tan(math.acos(rb / r)) - math.acos(rb / r)  # noqa: E731
    return chi + sign * (inv(radius) - inv(rho))


def _sign_normal_to_loa(centre, rb, q):
    """The unwinding sense whose involute through q has its normal along the line of action (x axis)."""
    for sign in (1.0, -1.0):
        r0 = math.hypot(*(q - centre))
        pts = [centre + r * np.array([math.cos(a), math.sin(a)])
               for r in (r0 - 1e-7, r0 + 1e-7) for a in [_flank_angle(centre, rb, q, sign, r)]]
        tangent = pts[1] - pts[0]
        if abs(tangent[0]) < 1e-3 * np.linalg.norm(tangent):
            return sign
    raise AssertionError("no involute through q is normal to the line of action")


def test_corner_gap_against_polar_involutes(relief):
    """The rigid corner gap, re-derived from the polar involute equations (no line-of-action coordinates)."""
    pair = relief
    p, g = pair.pinion, pair.gear
    rb1, rb2, L = p.base_radius_m, g.base_radius_m, pair.line_of_action_m
    o1, o2 = np.zeros(2), np.array([L, -rb1 - rb2])
    for ds in (2e-4, 6e-4, 1.2e-3):
        s = pair.path_end_m + ds
        q = np.array([s, -rb1])
        # the pinion flank through q, followed up to its tip corner
        a_tip = _flank_angle(o1, rb1, q, _sign_normal_to_loa(o1, rb1, q), p.tip_radius_m)
        corner = p.tip_radius_m * np.array([math.cos(a_tip), math.sin(a_tip)])
        # the gear flank through q (conjugate position), evaluated at the corner's radius about O2
        rho = math.hypot(*(corner - o2))
        a_flank = _flank_angle(o2, rb2, q, _sign_normal_to_loa(o2, rb2, q), rho)
        a_corner = math.atan2(*(corner - o2)[::-1])
        expected = rb2 * abs(a_corner - a_flank)
        got = corner_gap(pair, np.array([s]))[0][0]
        assert got == pytest.approx(expected, rel=1e-6, abs=1e-12)


def test_torque_beyond_the_contact_laws_is_rejected(relief):
    from solver.validation import InputError

    mesh_stiffness(relief, 2000.0)  # four times the nominal load: still a narrow contact band
    with pytest.raises(InputError, match=r"^torque_Nm too large for these teeth: the Hertz contact half-width"):
        mesh_stiffness(relief, 20000.0)


def _iso_c_gamma_by_hand(z1, z2, x1, x2, h_fp1_m, h_fp2_m, eps, b_mm, line_load_N_mm):
    """ISO 6336-1 method B written out from the standard's formulas, nothing shared with the code under test:
    c′ = c′_th C_M C_R C_B cos β ((F_t K_A/b)/100)^0.25 below 100 N/mm (factor 1 above), c_γα = c′(0.75 ε_α + 0.25);
    spur (cos β = 1), solid blanks C_R = 1, C_M = 0.8, α = 20°; times b, in N/m."""
    q = (0.04723 + 0.15551 / z1 + 0.25791 / z2 - 0.00635 * x1 - 0.11654 * x1 / z1 - 0.00193 * x2
         - 0.24188 * x2 / z2 + 0.00529 * x1**2 + 0.00182 * x2**2)
    c_b = 0.5 * ((1 + 0.5 * (1.2 - h_fp1_m)) + (1 + 0.5 * (1.2 - h_fp2_m)))
    load = (line_load_N_mm / 100.0) ** 0.25 if line_load_N_mm < 100.0 else 1.0
    c_prime = (1.0 / q) * 0.8 * 1.0 * c_b * 1.0 * load
    return c_prime * (0.75 * eps + 0.25) * b_mm * 1e6


def test_iso6336_c_gamma_table1(relief):
    from solver.gears.stiffness import iso6336_c_gamma

    # Table 1: z 28/43, x = 1.93/3, 2.75/3, rack dedendum 4.38 / 4.15 mm (m = 3 mm), b = 20 mm; ε_α from the tip and
    # base circles and the centre distance 111.0 mm by the textbook formula (a route of its own)
    rb1, rb2 = 42 * math.cos(math.radians(20)), 64.5 * math.cos(math.radians(20))  # mm
    aw = math.acos((rb1 + rb2) / 111.0)
    eps = (math.sqrt(46.55**2 - rb1**2) + math.sqrt(69.85**2 - rb2**2) - 111.0 * math.sin(aw)) / (
        math.pi * 3.0 * math.cos(math.radians(20)))
    assert eps == pytest.approx(relief.contact_ratio, rel=1e-9)
    args = (28, 43, 1.93 / 3, 2.75 / 3, 4.38 / 3, 4.15 / 3, eps, 20.0)
    full = _iso_c_gamma_by_hand(*args, 470.0 / 0.042 / 20.0)
    assert iso6336_c_gamma(relief) == pytest.approx(full, rel=1e-9)
    assert iso6336_c_gamma(relief) == pytest.approx(3.54e8, rel=0.01)
    for line_load in (100.0, 50.0, 25.0, 5.0):  # at and below 100 N/mm the fourth root of the load ratio
        torque = line_load * relief.pinion.reference_radius_m * 20.0
        assert iso6336_c_gamma(relief, torque) == pytest.approx(_iso_c_gamma_by_hand(*args, line_load), rel=1e-9)
    # at 50 N/mm the factor is 0.5^0.25 = 0.841, not the linear 0.5 an earlier version used
    low = iso6336_c_gamma(relief, 50.0 * relief.pinion.reference_radius_m * 20.0)
    assert low / full == pytest.approx(0.5**0.25, rel=1e-12)
    # above the reference load nothing changes
    assert iso6336_c_gamma(relief, 470.0) == pytest.approx(full, rel=1e-12)


def test_iso6336_validity_warnings(relief):
    from solver.gears.stiffness import iso6336_validity

    warn = iso6336_validity(relief)  # Table 1: x1 = 0.643 < x2 = 0.917
    assert len(warn) == 1 and "x1 = 0.6433 < x2 = 0.9167" in warn[0] and "x1 ≥ x2" in warn[0]
    assert mesh_stiffness(relief, 470.0).iso6336_warnings == warn
    assert mesh_stiffness(relief, 470.0).to_dict()["iso6336_warnings"] == list(warn)
    standard = GearPair(_standard(30), _standard(30), backlash_m=0.0)
    assert iso6336_validity(standard) == ()
    shifted = GearPair(dataclasses.replace(_standard(30), profile_shift=1.2, tip_diameter_m=0.128 + 0.0096 - 0.002,
                                           root_diameter_m=0.110 + 0.0096),
                       dataclasses.replace(_standard(30), profile_shift=1.0, tip_diameter_m=0.128 + 0.008 - 0.002,
                                           root_diameter_m=0.110 + 0.008), backlash_m=0.1e-3)
    msgs = iso6336_validity(shifted)
    assert len(msgs) == 1 and "x1 + x2 = 2.2 outside [-0.5, 2]" in msgs[0]


def test_coast_stiffness_is_the_reversed_drive_curve(relief):
    from solver.gears.stiffness import coast_position_offset

    st = mesh_stiffness(relief, 470.0)
    n = len(st.k)
    c = coast_position_offset(relief)
    # where C − u falls on a sample, the coast curve is that drive sample
    shift = c * n
    assert st.coast_k.mean() == pytest.approx(st.k_mean, rel=1e-12)
    j = np.arange(n)
    k_interp = np.interp(np.mod(shift - j, n), np.arange(n + 1), np.append(st.k, st.k[0]))
    assert np.max(np.abs(st.coast_k - k_interp)) / st.k_mean < 0.01
    # the phase-shifted drive curve the Model uses represents it to the reported rms
    shifted = np.interp(np.mod(j - st.backside_phase / (2 * np.pi) * n, n), np.arange(n + 1), np.append(st.k, st.k[0]))
    assert np.sqrt(np.mean((st.coast_k - shifted) ** 2)) / st.k_mean == pytest.approx(st.backside_fit_rms, abs=3e-3)
