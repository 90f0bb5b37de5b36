"""ISO 6336-1:2006 method B K_v (solver/analysis/iso6336_kv.py) against hand-worked examples."""
import math

import pytest

from solver.analysis.iso6336_case import inputs_from_case, iso_kv_at_speed, single_pitch_deviation_um
from solver.analysis.iso6336_kv import IsoKvInputs, cv_coefficients, iso_kv, running_in_um
from solver.case_io import load_case
from solver.validation import InputError

# Example 1, worked by hand (Table 1-like pinion, nominal load):
#   z1 = 28, ε_γ = 1.29, b = 20 mm, F_t = 11200 N → w = K_A F_t/b = 560 N/mm ≥ 100 → N_S = 0.85
#   c' = 14 N/(mm µm); c_γα = 14 (0.75·1.29 + 0.25) = 14 · 1.2175 = 17.045
#   m_red = 0.03 kg/mm: n_E1 = 30000/(π·28) · sqrt(17.045/0.03) = 341.0463 · sqrt(568.1667) = 341.0463 · 23.83625
#          = 8129.26 min⁻¹
#   f_pb = 9 µm, f_fα = 7 µm, case-hardened: y_p = 0.075·9 = 0.675, y_f = 0.075·7 = 0.525 (both < 3 µm)
#   B_p = 14 (9 − 0.675)/560 = 116.55/560 = 0.208125;  B_f = 14 (7 − 0.525)/560 = 90.65/560 = 0.161875
#   C_a = 16 µm: B_k = |1 − 14·16/560| = |1 − 0.4| = 0.6
#   ε_γ ≤ 2: C_v = 0.32, 0.34, 0.23, 0.90, 0.47, 0.47; ε_γ ≤ 1.5: C_v7 = 0.75
#   K = 0.32·0.208125 + 0.34·0.161875 + 0.23·0.6 = 0.0666 + 0.0550375 + 0.138 = 0.2596375
#   N = 0.5 (sub-critical): K_v = 1 + 0.5·0.2596375 = 1.12981875
#   N = 1.0 (main resonance): K_v = 0.0666 + 0.0550375 + 0.9·0.6 + 1 = 1.6616375
#   N = 2.0 (super-critical): K_v = 0.47·(0.208125 + 0.161875) + 0.75 = 0.47·0.37 + 0.75 = 0.9239
#   N = 1.3 (intermediate): K_v = 0.9239 + (1.6616375 − 0.9239)·(1.5 − 1.3)/0.35 = 0.9239 + 0.7377375·0.5714286
#          = 1.3454643
EX1 = IsoKvInputs(pinion_teeth=28, contact_ratio=1.29, face_width_mm=20.0, tangential_force_N=11200.0,
                  single_stiffness=14.0, mesh_stiffness=17.045, reduced_mass_kg_per_mm=0.03, pitch_diameter_mm=84.0,
                  f_pb_um=9.0, f_f_alpha_um=7.0, tip_relief_um=16.0)
N_E1 = 8129.26


@pytest.mark.parametrize("ratio,expected,rng", [(0.5, 1.12981875, "sub-critical"), (1.0, 1.6616375, "main resonance"),
                                                (1.3, 1.3454643, "intermediate"), (2.0, 0.9239, "super-critical")])
def test_example_1_every_range(ratio, expected, rng):
    assert EX1.resonance_rpm == pytest.approx(N_E1, rel=1e-6)
    r = iso_kv(EX1, ratio * EX1.resonance_rpm)
    assert r.resonance_ratio == pytest.approx(ratio)
    assert r.subcritical_limit == 0.85 and r.range == rng
    assert (r.b_p, r.b_f, r.b_k) == pytest.approx((0.208125, 0.161875, 0.6))
    assert r.k_v == pytest.approx(expected, rel=1e-7)


# Example 2, light load and ε_γ > 2:
#   same c', f, C_a but F_t = 1200 N, b = 20 → w = 60 N/mm < 100: N_S = 0.5 + 0.35 sqrt(60/100) = 0.5 + 0.35·0.7745967
#          = 0.7711088
#   ε_γ = 2.2: C_v2 = 0.57/1.9 = 0.3; C_v3 = 0.096/0.64 = 0.15; C_v4 = (0.57 − 0.11)/0.76 = 0.6052632;
#          C_v6 = 0.12/0.46 = 0.2608696; 1.5 < ε ≤ 2.5: C_v7 = 0.125 sin(0.2π) + 0.875 = 0.125·0.5877853 + 0.875 = 0.9484732
#   B_p = 14·8.325/60 = 1.9425; B_f = 14·6.475/60 = 1.5108333; B_k = |1 − 224/60| = 2.7333333
#   N = 0.75 ≤ N_S: K = 0.32·1.9425 + 0.3·1.5108333 + 0.15·2.7333333 = 0.6216 + 0.45325 + 0.41 = 1.48485,
#          K_v = 1 + 0.75·1.48485 = 2.1136375
#   N = 0.8 > N_S (main resonance): K_v = 0.6216 + 0.45325 + 0.6052632·2.7333333 + 1 = 3.7292360
#   N = 1.6: K_v = 0.47·1.9425 + 0.2608696·1.5108333 + 0.9484732 = 0.912975 + 0.3941304 + 0.9484732 = 2.2555786
EX2 = IsoKvInputs(pinion_teeth=28, contact_ratio=2.2, face_width_mm=20.0, tangential_force_N=1200.0,
                  single_stiffness=14.0, mesh_stiffness=17.045, reduced_mass_kg_per_mm=0.03, pitch_diameter_mm=84.0,
                  f_pb_um=9.0, f_f_alpha_um=7.0, tip_relief_um=16.0)


@pytest.mark.parametrize("ratio,expected,rng", [(0.75, 2.1136375, "sub-critical"),
                                                (0.8, 3.7292360, "main resonance"),
                                                (1.6, 2.2555786, "super-critical")])
def test_example_2_light_load_high_contact_ratio(ratio, expected, rng):
    r = iso_kv(EX2, ratio * EX2.resonance_rpm)
    assert r.subcritical_limit == pytest.approx(0.7711088, rel=1e-7)
    assert r.range == rng and r.k_v == pytest.approx(expected, rel=1e-7)


def test_coefficients_and_running_in():
    assert cv_coefficients(1.29) == (0.32, 0.34, 0.23, 0.90, 0.47, 0.47, 0.75)
    assert cv_coefficients(3.0)[6] == 1.0
    assert cv_coefficients(1.75)[6] == pytest.approx(0.125 * math.sin(-0.25 * math.pi) + 0.875)
    with pytest.raises(InputError, match="contact_ratio"):
        cv_coefficients(0.95)
    # case-hardened: 0.075 f, capped at 3 µm; through-hardened 160 f/σ: f = 50, σ = 1000 → 8 µm, capped at
    # 12800/σ = 12.8 (5–10 m/s) and 6400/σ = 6.4 µm (> 10 m/s)
    assert running_in_um(20.0, "case_hardened", 1500, 1.0) == pytest.approx(1.5)
    assert running_in_um(60.0, "case_hardened", 1500, 1.0) == 3.0
    assert running_in_um(50.0, "through_hardened", 1000, 3.0) == pytest.approx(8.0)
    assert running_in_um(50.0, "through_hardened", 1000, 7.0) == pytest.approx(8.0)
    assert running_in_um(50.0, "through_hardened", 1000, 12.0) == pytest.approx(6.4)


def test_single_pitch_deviation_grade_5():
    # ISO 1328-1:1995, m = 3 mm in (2, 3.5] → m̄ = √7 = 2.6458; d = 84 in (50, 125] → d̄ = √6250, √d̄ = 8.8914:
    # f_pt = 0.3 (2.6458 + 0.4·8.8914) + 4 = 5.8607 → 6.0 µm (0.5 µm steps); d = 129 in (125, 280]: √d̄ = 13.678,
    # 0.3 (2.6458 + 5.4711) + 4 = 6.435 → 6.5 µm
    assert single_pitch_deviation_um(5, 3.0, 84.0) == 6.0
    assert single_pitch_deviation_um(5, 3.0, 129.0) == 6.5
    assert single_pitch_deviation_um(5, 3.0, 84.0, rounded=False) == pytest.approx(5.8607, abs=1e-4)


def test_case_inputs_put_the_iso_resonance_at_the_models():
    # with c_γα = k_mean/b and m_red = m_e/b, n_E1 = 60 ω_n/(2π z1): N = Ω exactly
    case = load_case("cnh-28-43")
    model = case.to_model()
    inp = inputs_from_case(case, accuracy_grade=5)
    for speed in (0.4, 1.0, 1.7):
        assert iso_kv_at_speed(inp, speed, model.scale).resonance_ratio == pytest.approx(speed, rel=1e-9)
    assert inp.f_pb_um == 6.5 and inp.tip_relief_um == pytest.approx(18.0)  # the gear's 0.018 mm relief
    assert inp.tangential_force_N == pytest.approx(470.0 / 0.042)  # T1 / r1, r1 = 28·3/2 mm
    iso = inputs_from_case(case, accuracy_grade=5, stiffness="iso")
    assert iso.mesh_stiffness == pytest.approx(case.stiffness().iso6336_c_gamma / 0.02 * 1e-9, rel=1e-3)
    with pytest.raises(InputError, match="accuracy_grade"):
        inputs_from_case(case, accuracy_grade=13)
