"""The chaotic class, the λ₁ / K badge, the dense section and the notable speeds (issue 12 items 4 and 6)."""
import json

import numpy as np
import pytest

import dashboard.figures as F
from dashboard import jobs
from dashboard.chaos import SectionRequest, chaos_badge
from solver.case_io import load_case


@pytest.fixture(scope="module")
def chaos():
    case = load_case("cnh-28-43-chaos")
    return case, jobs.sweep(jobs.SweepRequest(case, 1.0, 1.5, 40, reference=False), None)


def test_chaotic_class_in_the_bifurcation_diagram(chaos):
    _, bundle = chaos
    names = [t["name"] for t in json.loads(F.bifurcation(bundle.runs).to_json())["data"]]
    assert any("chaotic" in n for n in names)


def test_point_badge_says_chaotic_with_positive_lambda(chaos):
    case, _ = chaos
    p = jobs.point(jobs.PointRequest(case, 1.25))
    assert p.lyapunov > 0.01 and p.zero_one > 0.9
    assert chaos_badge(p).startswith("chaotic: λ₁ = +")
    q = jobs.point(jobs.PointRequest(load_case("cnh-28-43"), 1.0))
    assert q.lyapunov < 0 and chaos_badge(q).startswith("regular")


def test_dense_section_has_the_requested_points_and_reports_progress(chaos):
    case, _ = chaos
    p = jobs.point(jobs.PointRequest(case, 1.25))
    seen = []

    class Ctx:
        def should_stop(self):
            return False

        def progress(self, done, total):
            seen.append((done, total))

    s = jobs.section(SectionRequest(case, 1.25, tuple(p.response.final_state), 2000), Ctx())
    assert s.x_bar.shape == (2000,) and np.all(np.isfinite(s.x_bar))
    assert len(np.unique(np.round(s.x_bar, 6))) > 1000  # a cloud, not a few periodic points
    assert seen and seen[-1][1] == 2000


def test_notable_speeds_name_jumps_and_the_chaotic_band(chaos):
    _, bundle = chaos
    whats = [w for w, _ in F.notable_speeds(bundle.runs)]
    assert any(w.startswith("chaotic band begins") for w in whats)
    assert any(w.startswith("jump-") for w in whats)


def test_notable_speeds_of_the_default_case_go_beyond_the_largest_amplitude():
    from solver.sweep import sweep

    m = load_case("cnh-28-43").to_model()
    sp = np.linspace(0.5, 2.5, 120)
    runs = [("forward", sweep(m, sp, "forward"), False), ("backward", sweep(m, sp, "backward"), False)]
    whats = " | ".join(w for w, _ in F.notable_speeds(runs))
    assert "jump-up (forward)" in whats and "jump-down (backward)" in whats
    assert "contact loss begins" in whats


def test_periodic_speeds_of_the_smoothed_equation_are_not_iterated():
    """The tanh smoothing's adaptive steps make iterating costly: a periodic speed is regular without it (λ₁ not
    computed, the badge says why), as with a long forcing period; the exact dead zone iterates every speed."""
    from dashboard.chaos import classify, point_chaos
    from solver.simulate import simulate
    from solver.sweep import sweep

    case = load_case("cnh-28-43")
    smooth = case.replace(smoothing_alpha_per_m=1e8).to_model()
    speeds = np.linspace(1.3, 1.5, 3)
    res = sweep(smooth, speeds, "forward")
    assert list(res.status) == ["periodic"] * 3
    cl = classify(smooth, res)
    assert np.isnan(cl.lyapunov).all() and not cl.chaotic.any()
    resp = simulate(smooth, 1.4)
    assert resp.period and all(np.isnan(point_chaos(smooth, resp)))

    class Point:  # the fields chaos_badge reads off a PointResult
        model, response, lyapunov, lyapunov_error, zero_one = smooth, resp, float("nan"), float("nan"), float("nan")

    assert chaos_badge(Point()) == f"regular: periodic ({resp.period} T), an attracting orbit (not iterated)"
    exact = case.to_model()
    ce = classify(exact, sweep(exact, speeds, "forward"))
    assert np.isfinite(ce.lyapunov).all() and (ce.lyapunov < 0).all()
