"""The dashboard's job budget (dashboard/job_budget.py): a point solve whose record would need gigabytes (a tiny
speed) and a dense section that would run for minutes are refused before they run, naming the field and the range
that fits; the tanh smoothing records on the exact dead zone's grid, so it is no longer refused for its size."""
import pytest

from dashboard.job_budget import (RECORD_BUDGET_BYTES, SECTION_FIELD, SECTION_SECONDS_BUDGET, SPEED_FIELD,
                                  check_point_budget, check_section_budget, record_bytes, section_seconds)
from dashboard.jobs import PointRequest, point
from solver.model import Model
from solver.validation import InputError

MODEL = Model(damping_ratio=0.05, load=0.2, stiffness=((0.1, 0.0),), error=((0.01, 0.0),), backside_phase=1.0)
SHARP = MODEL.replace(smoothing=3.0e4)  # α·2b of the paper's α = 1e8 /m on a 0.3 mm backlash


def test_a_plain_solve_is_far_inside_the_budget():
    assert record_bytes(MODEL, 1.0) < RECORD_BUDGET_BYTES / 100
    check_point_budget(MODEL, 1.0)


def test_the_smoothing_records_on_the_exact_grid_and_fits():
    for speed in (0.2, 1.0):
        assert record_bytes(SHARP, speed) == record_bytes(MODEL, speed)  # once ~3 GB at Ω = 0.2
        check_point_budget(SHARP, speed)


def test_a_tiny_speed_is_refused_by_name_with_the_speed_that_fits():
    with pytest.raises(InputError, match=f"^{SPEED_FIELD} at Ω = 1e-05 needs about .* GB .* raise it to at least "
                                         r"(\S+)$") as err:
        point(PointRequest(SHARP, 1e-5))  # raises before simulate allocates anything
    lo = float(str(err.value).rsplit(" ", 1)[1])
    assert record_bytes(SHARP, lo) <= RECORD_BUDGET_BYTES < record_bytes(SHARP, 0.99 * lo)


def test_a_smoothed_section_at_the_papers_alpha_fits_and_a_slow_one_is_refused():
    check_section_budget(SHARP, 1.25, 5000)
    assert section_seconds(SHARP, 1.25, 5000) > 10 * section_seconds(MODEL, 1.25, 5000)  # the cost is told apart
    with pytest.raises(InputError, match=f"^{SECTION_FIELD} at Ω = 0.02 needs about .* s of integration "
                                         r"\(the tanh smoothing\), .* raise the speed to at least (\S+) or switch "
                                         "the smoothing off$") as err:
        check_section_budget(SHARP, 0.02, 5000)
    lo = float(str(err.value).split("at least ")[1].split(" ")[0])
    assert section_seconds(SHARP, lo, 5000) <= SECTION_SECONDS_BUDGET < section_seconds(SHARP, 0.99 * lo, 5000)
