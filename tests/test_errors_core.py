"""K-chart, random profiles, composite error and its DFT (solver.manufacturing), on the Table 1 path built from numbers."""
import math

import numpy as np
import pytest

from solver.manufacturing.composite import CompositeOptions, CompositeSpectrum, composite_error, hunting_cycle
from solver.manufacturing.generate import ErrorOptions, generate_errors_on_path
from solver.manufacturing.kchart import INVOLUTE, ROOT_RELIEF, TIP_RELIEF, KChart, kcharts_for_path
from solver.manufacturing.path import MeshPath, path_from_geometry
from solver.manufacturing.profiles import ProfileOptions, ToothProfiles, draw_profiles, make_rng
from solver.manufacturing.tolerance import GearTolerance
from solver.gears.relief import Relief
from solver.validation import InputError

C20 = math.cos(math.radians(20))


def table1_path():
    """Table 1 (module 3, 28/43 teeth, a = 111.0 mm as read in the reading notes)."""
    return path_from_geometry(teeth=(28, 43), base_radius_m=(0.084 * C20 / 2, 0.129 * C20 / 2),
                              center_distance_m=0.111, tip_radius_m=(0.0931 / 2, 0.1397 / 2), backlash_m=0.312e-3)


def standard_path(z1, z2, module_m=0.003):
    """A standard pair (no addendum modification) at the standard centre distance."""
    return path_from_geometry(teeth=(z1, z2), base_radius_m=(module_m * z1 * C20 / 2, module_m * z2 * C20 / 2),
                              center_distance_m=module_m * (z1 + z2) / 2,
                              tip_radius_m=(module_m * (z1 / 2 + 1), module_m * (z2 / 2 + 1)), backlash_m=0.2e-3)


RELIEFS = (Relief("linear", 30.157, 16e-6, 23.471, 14.433, 16e-6),
           Relief("linear", 29.213, 18e-6, 25.208, 20.576, 18e-6))
TOL = (GearTolerance(8e-6, 20e-6), GearTolerance(8e-6, 20e-6))


def test_table1_path_matches_the_paper_contact_ratio():
    path = table1_path()
    assert path.contact_ratio == pytest.approx(1.29, abs=0.01)  # Table 1 gives 1.29
    (p_lo, p_hi), (g_lo, g_hi) = path.active_roll_deg()
    assert p_lo < 23.471 < 30.157 < p_hi and g_lo < 25.208 < 29.213 < g_hi  # relief starts on the active profile


def test_kchart_segments_and_band():
    pinion, _ = kcharts_for_path(table1_path(), RELIEFS, TOL)
    xi = np.array([20.0, 27.0, 33.0])
    assert list(pinion.segment(xi)) == [ROOT_RELIEF, INVOLUTE, TIP_RELIEF]
    assert np.allclose(pinion.band_width_m(xi), [20e-6, 8e-6, 20e-6])
    assert np.allclose(pinion.lower_m(xi), pinion.design_m(xi))  # "above": the lower curve is the design flank
    assert pinion.design_m(np.array([pinion.tip]))[0] == pytest.approx(16e-6)
    centred = KChart(RELIEFS[0], TOL[0], pinion.low_roll_deg, pinion.high_roll_deg, band="centred")
    assert np.allclose(centred.upper_m(xi) - centred.design_m(xi), [10e-6, 4e-6, 10e-6])
    assert pinion.normalised_roll(pinion.high_roll_deg) - pinion.normalised_roll(pinion.low_roll_deg) == \
        pytest.approx(360.0)


@pytest.mark.parametrize("bad, field", [
    (dict(relief=Relief("linear", 40.0, 16e-6, 23.0, 14.0, 16e-6)), "pinion.relief.tip_start_roll_deg"),
    (dict(relief=Relief("linear", 30.0, 16e-6, 18.0, 14.0, 16e-6)), "pinion.relief.root_start_roll_deg"),
    (dict(relief=Relief("linear", 24.0, 16e-6, 26.0, 14.0, 16e-6)), "pinion.relief.root_start_roll_deg"),
    (dict(low_roll_deg=36.0), "pinion.high_roll_deg"),
    (dict(band="inside"), "pinion.band"),
])
def test_kchart_rejects_bad_roll_angles(bad, field):
    args = dict(relief=RELIEFS[0], tolerance=TOL[0], low_roll_deg=19.3, high_roll_deg=35.8, name="pinion")
    args.update(bad)
    with pytest.raises(InputError) as err:
        KChart(**args)
    assert str(err.value).startswith(field)


@pytest.mark.parametrize("value", [0.0, -1e-6])
def test_tolerance_must_be_positive(value):
    with pytest.raises(InputError, match="^tolerance.involute_tolerance_m"):
        GearTolerance(value, 20e-6)


@pytest.mark.parametrize("touch", ["shift", "pin"])
def test_every_profile_inside_its_band_and_touching_the_lower_curve(touch):
    for chart in kcharts_for_path(table1_path(), RELIEFS, TOL):
        prof = draw_profiles(chart, 43, make_rng(3), ProfileOptions(touch=touch))
        lower, upper = chart.lower_m(prof.roll_deg), chart.upper_m(prof.roll_deg)
        assert prof.deviation_m.shape == (43, 20)
        assert np.all(prof.deviation_m >= lower) and np.all(prof.deviation_m <= upper)
        gap = np.min(prof.deviation_m - lower, axis=1)
        assert np.all(gap == 0.0)  # each tooth has a point exactly on the lower curve
        assert np.all(np.max(prof.deviation_m - lower, axis=1) > 0.3 * chart.tolerance.involute_tolerance_m)


@pytest.mark.parametrize("expansion", ["cosine", "fourier", "linear"])
def test_expansion_passes_through_the_measured_points(expansion):
    chart = kcharts_for_path(table1_path(), RELIEFS, TOL)[0]
    prof = draw_profiles(chart, 5, make_rng(1), ProfileOptions(expansion=expansion))
    assert np.allclose(prof.evaluate(prof.roll_deg), prof.deviation_m, atol=1e-15, rtol=0)


@pytest.mark.parametrize("expansion", ["cosine", "fourier"])
def test_series_expansion_overshoot_is_bounded(expansion):
    """Between the points a trigonometric interpolant overshoots; measured, it stays within 2 band widths and is
    outside the band on a small part of the flank (numbers in docs/errors.md)."""
    for chart in kcharts_for_path(table1_path(), RELIEFS, TOL):
        prof = draw_profiles(chart, 100, make_rng(2), ProfileOptions(expansion=expansion))
        xi = np.linspace(chart.low_roll_deg, chart.high_roll_deg, 1000)
        e, w = prof.evaluate(xi), chart.band_width_m(xi)
        below, above = (chart.lower_m(xi) - e) / w, (e - chart.upper_m(xi)) / w
        assert max(below.max(), above.max()) < 2.0
        assert 0.0 < np.mean((below > 0) | (above > 0)) < 0.15


def test_linear_expansion_never_goes_below_the_convex_lower_curve():
    for chart in kcharts_for_path(table1_path(), RELIEFS, TOL):
        prof = draw_profiles(chart, 100, make_rng(2), ProfileOptions(expansion="linear"))
        xi = np.linspace(chart.low_roll_deg, chart.high_roll_deg, 1000)
        assert np.all(prof.evaluate(xi) >= chart.lower_m(xi) - 1e-18)


@pytest.mark.parametrize("z1, z2, expected", [(28, 43, 1204), (30, 45, 90), (20, 40, 40), (17, 17, 17)])
def test_hunting_cycle(z1, z2, expected):
    assert hunting_cycle(z1, z2) == expected


def _perfect(chart, teeth):
    xi = np.linspace(chart.low_roll_deg, chart.high_roll_deg, 20)
    return ToothProfiles(chart=chart, roll_deg=xi, deviation_m=np.tile(chart.design_m(xi), (teeth, 1)))


@pytest.mark.parametrize("combine", ["paper", "sum", "min"])
def test_identical_perfect_teeth_give_zero_composite_error(combine):
    path = table1_path()
    c1, c2 = kcharts_for_path(path, RELIEFS, TOL)
    e = composite_error(path, _perfect(c1, 28), _perfect(c2, 43), CompositeOptions(combine=combine))
    assert e.shape == (1204, 10)
    assert np.max(np.abs(e)) < 1e-18
    # with the relief included, identical teeth repeat every mesh cycle: only mesh harmonics remain
    r = composite_error(path, _perfect(c1, 28), _perfect(c2, 43), CompositeOptions(combine=combine,
                                                                                  include_relief=True))
    assert np.ptp(r, axis=0).max() < 1e-18 and r.max() > 5e-6
    assert CompositeSpectrum.of(r).mesh_fraction() == pytest.approx(1.0)


def test_composite_pairs_the_right_teeth():
    """At t = n + k/M pair m sits at s = (t − m) p_b; the "paper" rule takes the pair in [A, A + p_b), and pair m
    is pinion tooth m mod Z1 with gear tooth m mod Z2 (one tooth of each carries a uniform extra error)."""
    path = table1_path()
    c1, c2 = kcharts_for_path(path, RELIEFS, TOL)
    p1, p2 = _perfect(c1, 28), _perfect(c2, 43)
    p1.deviation_m[5] += 1e-6
    p2.deviation_m[7] += 2e-6
    e = composite_error(path, p1, p2)
    t = np.arange(1204)[:, None] + np.arange(10)[None, :] / 10
    a = path.start_m / path.base_pitch_m
    pair = np.floor(t - a + 1e-9)  # (t − m) ∈ [a, a + 1)
    assert np.all((t - pair >= a - 1e-9) & (t - pair < a + 1))
    expected = 1e-6 * (pair % 28 == 5) + 2e-6 * (pair % 43 == 7)
    assert np.allclose(e, expected, atol=1e-18, rtol=0)
    # "sum" adds the leaving pair m − 1 while it is still before E
    both = composite_error(path, p1, p2, CompositeOptions(combine="sum"))
    prev = pair - 1
    still = (t - prev) * path.base_pitch_m <= path.end_m
    expected2 = expected + np.where(still, 1e-6 * (prev % 28 == 5) + 2e-6 * (prev % 43 == 7), 0.0)
    assert np.allclose(both, expected2, atol=1e-18, rtol=0)
    assert 0.15 < still.mean() < 0.4  # the double-contact share ε − 1 = 0.286, sampled at 10 points a cycle


def test_non_coprime_teeth_repeat_after_the_lcm():
    path = standard_path(30, 45)
    es = generate_errors_on_path(path, (Relief(), Relief()), TOL, 4)
    assert es.hunting_cycles == 90 and es.composite_m.shape == (90, 10)
    # the spectrum has lines only at shaft orders: multiples of 90/30 = 3 (pinion) and 90/45 = 2 (gear)
    amp = es.spectrum.amplitude_m
    q = np.arange(amp.size)
    assert amp[(q % 3 != 0) & (q % 2 != 0)].max() < 1e-12 * amp.max()
    assert amp[3] > 1e-3 * amp.max() and amp[2] > 1e-3 * amp.max()


@pytest.mark.parametrize("combine", ["paper", "sum", "min"])
def test_dft_reconstructs_the_composite_error(combine):
    es = generate_errors_on_path(table1_path(), RELIEFS, TOL, 11,
                                 options=ErrorOptions(composite=CompositeOptions(combine=combine)))
    u = np.arange(es.composite_m.size) / 10
    assert np.allclose(es.spectrum.evaluate(u[:3000]), es.composite_m.reshape(-1)[:3000], atol=1e-15, rtol=0)
    # Parseval: the rms from the spectrum is the rms of the samples
    rms_spec = math.sqrt(es.spectrum.mean_m**2 + 0.5 * np.sum(es.spectrum.amplitude_m[1:-1] ** 2)
                         + es.spectrum.amplitude_m[-1] ** 2)
    assert rms_spec == pytest.approx(es.rms_m, rel=1e-12)
    # the mesh harmonics are the bins at j × hunting cycle, normalised by 2b
    a, g = es.spectrum.amplitude_m[1204], es.spectrum.phase_rad[1204]
    assert es.harmonics[0] == pytest.approx((a / 0.312e-3, g))


def test_same_seed_same_gears_other_seed_other_gears():
    path = table1_path()
    a = generate_errors_on_path(path, RELIEFS, TOL, 7)
    b = generate_errors_on_path(path, RELIEFS, TOL, 7)
    c = generate_errors_on_path(path, RELIEFS, TOL, 8)
    assert np.array_equal(a.composite_m, b.composite_m) and a.harmonics == b.harmonics
    assert not np.array_equal(a.composite_m, c.composite_m)


def test_full_spectrum_for_the_model():
    from solver.model import Model

    es = generate_errors_on_path(table1_path(), RELIEFS, TOL, 7)
    err, period = es.model_error(full_spectrum=True)
    assert period == 1204 and len(err) == 4096  # capped at Model.MAX_HARMONICS: 3.4 mesh orders
    assert err[1203] == pytest.approx(es.harmonics[0]) and err[2407] == pytest.approx(es.harmonics[1])
    q = np.arange(1, 4097)
    amp = np.array([a for a, _ in err])
    assert np.all(amp[(q % 28 != 0) & (q % 43 != 0)] == 0.0)  # only shaft orders of one gear or the other
    m = Model(damping_ratio=0.01, load=0.1, error=err, error_period_mesh_cycles=period)
    # the model's ē(τ) at Ω = 1 is the composite error (mean removed) up to the truncation at 3.4 mesh orders
    tau = 2 * np.pi * np.arange(0, 12040, 7) / 10
    e_model = m.error_value(tau, speed=1.0) * 0.312e-3
    e_true = es.composite_m.reshape(-1)[::7] - es.mean_m
    assert np.corrcoef(e_model, e_true)[0, 1] > 0.7


def test_paths_are_validated():
    with pytest.raises(InputError, match="^end_m"):
        MeshPath(teeth=(28, 43), base_radius_m=(0.04, 0.06), line_of_action_m=0.048, start_m=0.013, end_m=0.015,
                 base_pitch_m=0.0089, backlash_m=3e-4)
    with pytest.raises(InputError, match="^seed"):
        make_rng(-1)


def test_parabolic_relief_chart():
    rel = (Relief("parabolic", 30.157, 16e-6, 23.471, 14.433, 16e-6), RELIEFS[1])
    pinion, _ = kcharts_for_path(table1_path(), rel, TOL)
    tip = pinion.tip
    mid = 0.5 * (30.157 + tip)
    assert pinion.design_m(np.array([mid]))[0] == pytest.approx(16e-6 * 0.25)  # (1/2)² of the tip relief
    prof = draw_profiles(pinion, 28, make_rng(9), ProfileOptions(expansion="linear"))
    assert np.all(prof.deviation_m >= pinion.lower_m(prof.roll_deg))
    assert np.all(prof.deviation_m <= pinion.upper_m(prof.roll_deg))
    xi = np.linspace(pinion.low_roll_deg, pinion.high_roll_deg, 500)
    assert np.all(prof.evaluate(xi) >= pinion.lower_m(xi) - 1e-18)  # parabolic relief: still a convex lower curve


def test_mesh_harmonic_comes_from_the_band_steps():
    """The mean error of a tooth is Δ(ξ)/2 (band above the design flank): where Δ steps from Δ_i to Δ_t every mesh
    cycle sees the same step, a deterministic mesh harmonic. With Δ_i = Δ_t the mean is flat and E_1 is only the
    random residue; a centred band removes the mean altogether."""
    path = table1_path()

    def e1(tol, band="above"):
        return np.mean([generate_errors_on_path(path, RELIEFS, (tol, tol), s, options=ErrorOptions(band=band))
                        .harmonics[0][0] for s in range(10)])

    stepped = e1(GearTolerance(8e-6, 20e-6))
    flat = e1(GearTolerance(20e-6, 20e-6))
    centred = e1(GearTolerance(8e-6, 20e-6), band="centred")
    assert stepped > 5 * flat and stepped > 5 * centred
    spread = np.std([generate_errors_on_path(path, RELIEFS, TOL, s).harmonics[0][0] for s in range(20)])
    assert spread < 0.15 * stepped  # E_1 is nearly the same for every gear set (Tables 3 and 4: 6.88e-2, 6.73e-2)
