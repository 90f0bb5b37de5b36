"""ISO 1328-1 profile tolerances from the accuracy grade (solver.manufacturing.iso1328)."""
import pytest

from solver.manufacturing.iso1328 import grade_range, involute_tolerance_m, profile_tolerance_um
from solver.validation import InputError


def test_table1_pinion_grade5_1995_is_the_papers_8um():
    assert involute_tolerance_m(5, 3.0, 84.0, 1995) == pytest.approx(8.0e-6)


def test_1995_formulas_by_hand():
    # m = 3 → range (2, 3.5], mean √7; d = 84 → range (50, 125], mean √6250
    m, d = 7 ** 0.5, 6250 ** 0.5
    f_alpha_5 = 3.2 * m ** 0.5 + 0.22 * d ** 0.5 + 0.7
    assert profile_tolerance_um(5, 3.0, 84.0, rounded=False) == pytest.approx(f_alpha_5)
    assert profile_tolerance_um(7, 3.0, 84.0, rounded=False) == pytest.approx(2 * f_alpha_5)
    assert profile_tolerance_um(7, 3.0, 84.0) == 16.0  # above 10 µm: whole µm
    assert profile_tolerance_um(2, 3.0, 84.0) == pytest.approx(2.8)  # below 5 µm: 0.1 µm (2.78)
    assert profile_tolerance_um(5, 3.0, 84.0, quantity="f_f_alpha") == pytest.approx(6.0)  # 6.07 → 0.5 steps
    # a range includes its upper limit: m = 2 uses (0.5, 2]
    assert profile_tolerance_um(5, 2.0, 84.0, rounded=False) == pytest.approx(3.2 + 0.22 * d ** 0.5 + 0.7)


def test_2013_formulas_by_hand():
    f_h, f_f = 0.4 * 3 + 0.084 + 4, 0.55 * 3 + 5
    assert profile_tolerance_um(5, 3.0, 84.0, edition=2013, rounded=False) == pytest.approx((f_h**2 + f_f**2) ** 0.5)
    assert profile_tolerance_um(5, 3.0, 84.0, edition=2013) == pytest.approx(8.5)
    assert profile_tolerance_um(7, 3.0, 84.0, edition=2013, quantity="f_H_alpha", rounded=False) == \
        pytest.approx(2 * f_h)


def test_grades_grow_by_root_two():
    values = [profile_tolerance_um(q, 3.0, 84.0, rounded=False) for q in range(0, 13)]
    assert all(b / a == pytest.approx(2 ** 0.5) for a, b in zip(values, values[1:]))


@pytest.mark.parametrize("grade, edition, field", [(13, 1995, "grade"), (-1, 1995, "grade"), (0, 2013, "grade"),
                                                   (12, 2013, "grade"), (5, 2000, "edition")])
def test_grade_outside_edition_range(grade, edition, field):
    with pytest.raises(InputError) as err:
        involute_tolerance_m(grade, 3.0, 84.0, edition)
    assert str(err.value).startswith(field)


@pytest.mark.parametrize("m, d, field", [(0.2, 84.0, "module_mm"), (3.0, 2.0, "diameter_mm"), (80, 84, "module_mm")])
def test_module_and_diameter_ranges(m, d, field):
    with pytest.raises(InputError, match=f"^{field}"):
        involute_tolerance_m(5, m, d)


def test_grade_range():
    assert grade_range(1995) == (0, 12) and grade_range(2013) == (1, 11)
