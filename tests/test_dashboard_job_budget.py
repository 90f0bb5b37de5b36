"""A dashboard point solve that would need gigabytes (the tanh smoothing at a low speed) is refused before it
runs, naming the field; an ordinary one is far inside the budget."""
import pytest

from dashboard.job_budget import RECORD_BUDGET_BYTES, SMOOTHING_FIELD, check_point_budget, record_bytes
from dashboard.jobs import PointRequest, point
from solver.model import Model
from solver.validation import InputError

MODEL = Model(damping_ratio=0.05, load=0.2, stiffness=((0.1, 0.0),), error=((0.01, 0.0),), backside_phase=1.0)


def test_a_plain_solve_is_far_inside_the_budget():
    assert record_bytes(MODEL, 1.0) < RECORD_BUDGET_BYTES / 100
    check_point_budget(MODEL, 1.0)


def test_a_sharp_smoothing_at_a_low_speed_is_refused_by_name_before_it_runs():
    sharp = MODEL.replace(smoothing=3.0e4)  # α·2b of the paper's α = 1e8 /m on a 0.3 mm backlash
    assert record_bytes(sharp, 0.2) > RECORD_BUDGET_BYTES  # the ~3 GB record the issue measured
    with pytest.raises(InputError, match=f"^{SMOOTHING_FIELD.replace('(', '[(]').replace(')', '[)]')} at Ω = 0.2 "
                                         "needs about .* GB"):
        point(PointRequest(sharp, 0.2))  # raises before simulate allocates anything
