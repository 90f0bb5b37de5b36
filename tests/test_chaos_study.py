"""The readings of the chaos study change exactly what they name (the study itself: docs/chaos-study.md)."""
import math

import numpy as np
import pytest

from solver.analysis.chaos_study import PRINTED_PSI_RAD, Reading, _bands, _job, reading_model
from solver.case_io import load_case


@pytest.fixture(scope="module")
def case():
    return load_case("cnh-28-43-low-torque")


def test_readings_change_only_what_they_name(case):
    base = reading_model(Reading(), case)
    assert base == case.to_model()
    printed = reading_model(Reading(psi="printed"), case)
    assert printed.backside_phase == PRINTED_PSI_RAD and printed.replace(backside_phase=base.backside_phase) == base
    rev = reading_model(Reading(error_sign="reversed"), case)
    t = np.linspace(0, 2 * math.pi, 50)

    def series(harm, x):
        return sum(a * np.cos((i + 1) * x - p) for i, (a, p) in enumerate(harm))

    assert np.allclose(series(rev.error, t), -series(base.error, t), atol=1e-12)
    assert rev.stiffness == base.stiffness
    # errors referred to the pitch point / the start of contact: the error series delayed by u0 = s/p_b cycles
    for origin, s_m in (("pitch_point", case.pair.pitch_point_m), ("start_of_contact", case.pair.path_start_m)):
        shifted = reading_model(Reading(phase_origin=origin), case)
        u0 = (s_m / case.pair.base_pitch_m) % 1.0
        assert np.allclose(series(shifted.error, t), series(base.error, t - 2 * math.pi * u0), atol=1e-12)
        assert shifted.stiffness == base.stiffness
    conj = reading_model(Reading(error_sign="conjugate"), case)
    assert np.allclose(series(conj.error, t), series(base.error, -t), atol=1e-12)  # cos(jΩτ + γ_j)
    quarter = reading_model(Reading(stiffness_shift_cycles=0.25), case)
    assert np.allclose(series(quarter.stiffness, t), series(base.stiffness, t + 0.5 * math.pi), atol=1e-12)
    half = reading_model(Reading(damping_factor=0.5), case)
    assert half.damping_ratio == pytest.approx(0.5 * base.damping_ratio)
    assert Reading(psi="printed", stiffness="fe").label() == "psi=printed, stiffness=fe"
    assert Reading().label() == "spurdyn defaults"


@pytest.mark.slow  # the FE influence tables at the default mesh: 5-60 s depending on the machine's load
def test_fe_reading_uses_the_fe_stiffness(case):
    from solver.gears.fe_stiffness import fe_mesh_stiffness

    fe = reading_model(Reading(stiffness="fe"), case)
    st = fe_mesh_stiffness(case.pair, case.torque_Nm, case.stiffness_options)
    assert fe.stiffness[0][0] == pytest.approx(st.harmonics[0][0] / st.k_mean, rel=1e-9)
    assert fe.load != reading_model(Reading(), case).load  # F = T/(k0 2b) follows the FE k_mean


def test_study_job_and_bands(case):
    r = _job((case.to_model(), np.linspace(1.6, 1.8, 5), "forward", 150, (1.7021,)))
    assert 0.0 <= r["chaotic_share"] <= 1.0 and set(r["chaotic_at"]) == {"1.7021"}
    assert _bands(np.array([1.0, 1.1, 1.2, 1.3, 1.4]), np.array([0, 1, 1, 0, 1], bool)) == [[1.1, 1.2], [1.4, 1.4]]


def test_case_error_table_origin(case):
    from solver.case import Case, table_on_stiffness_origin
    from solver.validation import InputError

    shifted = case.replace(error_table_origin="start_of_contact")
    u0 = (case.pair.path_start_m / case.pair.base_pitch_m) % 1.0
    got, _ = shifted.error_harmonics()
    assert got == table_on_stiffness_origin(case.pair, case.error_table, "start_of_contact")
    assert got[1][1] == pytest.approx(case.error_table[1][1] + 2 * math.pi * 2 * u0)
    d = shifted.to_dict()
    assert d["errors"]["table_origin"] == "start_of_contact" and "table_origin" not in case.to_dict()["errors"]
    assert Case.from_dict(d) == shifted
    with pytest.raises(InputError, match=r"^errors.table_origin must be one of"):
        case.replace(error_table_origin="tip")
    paper = load_case("cnh-28-43-paper-chaos")
    assert paper.error_table_origin == "start_of_contact"
    assert paper.replace(error_table_origin="stiffness_origin", name=case.name,
                         description=case.description) == case


@pytest.mark.slow
def test_paper_chaos_preset_is_chaotic_with_errors_only():
    """The preset's description, measured: chaos with the Table 4 errors (the study found 8.4 % forward), none
    without them (a shift of the error origin cannot matter then)."""
    from solver.analysis.sweep_analysis import analyze_sweep
    from solver.sweep import sweep

    m = load_case("cnh-28-43-paper-chaos").to_model()
    speeds = np.linspace(0.5, 2.0, 200)
    with_errors = analyze_sweep(m, sweep(m, speeds, "forward"), iterations=500)
    assert with_errors.chaotic_share(0.5, 2.0) > 0.04
    band = (with_errors.speed > 1.0) & (with_errors.speed < 1.1)
    assert with_errors.chaotic[band].mean() > 0.5
    plain = m.without_errors()
    assert not analyze_sweep(plain, sweep(plain, speeds, "forward"), iterations=500).chaotic.any()
