"""The engineer's views on a Session without a browser: the load sharing under the stiffness plot and the K-charts
of both gears (generated errors: band = the tolerance, redrawn on a tolerance or seed change; table errors: a
plain-words note), in the current figure style, and in the review report's figure list.

Point results are real (dashboard.review_jobs.point in this process), answered through fake lanes.
"""
import numpy as np
import pytest

from dashboard.engineer_views import GEARS
from dashboard.figures.style import PRESENT
from dashboard.params import ERROR_SOURCES
from dashboard.review_jobs import drawn_profiles
from fake_gui import FakeClient
from solver.case_io import load_case
from test_review_session import answer_latest, session, text  # noqa: F401  (the fixture)


def traces(fig) -> dict:
    return {tr.get("name"): tr for tr in fig.data}


def band_widths_um(fig) -> set:
    tr = traces(fig)
    lower, upper = np.asarray(tr["lower allowance"]["y"], float), np.asarray(tr["upper allowance"]["y"], float)
    return set(np.round(upper - lower, 3).tolist())


def generated(s, pl) -> None:
    s.controls.widgets["error_source"].user_sets(ERROR_SOURCES["generated"], FakeClient())
    assert s.inbox.wait_idle()
    answer_latest(s, pl)


def test_load_sharing_is_drawn_with_the_zones_and_table_errors_say_why_there_is_no_kchart(session):
    s, gui, pl, gears = session
    answer_latest(s, pl)
    case, res = s.state.point_case, s.state.point_result
    fig = s.review_panel.load_sharing.figure
    pairs = {n: tr for n, tr in traces(fig).items() if str(n).startswith("pair ")}
    assert len(pairs) >= 2  # ε_α = 1.286: two pairs share the load in the double-contact zones
    total = sum(np.asarray(tr["y"], float) for tr in pairs.values())
    assert np.allclose(total, 1.0, atol=1e-5)  # the shares of the tooth force add up to it
    assert any(sh.get("type") == "rect" for sh in fig.layout["shapes"])  # 1- and 2-pair zones shaded
    assert res.drawn is None and case.error_source == "table"
    assert "paper's error table" in text(s.review_panel.kchart_note)
    for h in s.review_panel.kcharts:
        assert "lower allowance" not in traces(h.figure)
    # a torque change is a new point request: the load sharing of its answer is drawn
    s.controls.widgets["torque_Nm"].user_sets(300.0, FakeClient())
    assert s.inbox.wait_idle()
    answer_latest(s, pl)
    assert "load sharing at 300 N m" in s.review_panel.load_sharing.figure.layout["title"]["text"]


def test_generated_errors_draw_both_kcharts_with_the_tolerance_band_and_follow_tolerance_and_seed(session):
    s, gui, pl, gears = session
    answer_latest(s, pl)
    generated(s, pl)
    case = s.state.point_case
    tol_um = [t.involute_tolerance_m * 1e6 for t in case.tolerance]
    relief_um = [t.relief_tolerance_m * 1e6 for t in case.tolerance]
    for which, h in enumerate(s.review_panel.kcharts):
        fig = h.figure
        assert GEARS[which] in fig.layout["title"]["text"]
        assert band_widths_um(fig) == {round(tol_um[which], 3), round(relief_um[which], 3)}  # involute, relief zones
        assert sum(1 for n in traces(fig) if str(n).startswith("tooth ") and "points" not in str(n)) == 5
    note = text(s.review_panel.kchart_note)
    assert f"Δ_i = {tol_um[0]:.1f} µm" in note and f"seed {case.seed}" in note
    # the curves are the profiles the point's errors were drawn from
    drawn = drawn_profiles(case)
    tooth0 = np.asarray(traces(s.review_panel.kcharts[1].figure)["tooth 0 points"]["y"], float)
    assert np.allclose(tooth0, drawn.profiles[1].deviation_m[0] * 1e6, atol=1e-3)

    s.controls.widgets["tolerance_um"].user_sets(12.0, FakeClient())
    assert s.inbox.wait_idle()
    answer_latest(s, pl)
    assert 12.0 in band_widths_um(s.review_panel.kcharts[0].figure)
    before = np.asarray(traces(s.review_panel.kcharts[0].figure)["tooth 0"]["y"], float)
    s.controls.widgets["seed"].user_sets(s.state.settings.seed + 1, FakeClient())
    assert s.inbox.wait_idle()
    answer_latest(s, pl)
    after = np.asarray(traces(s.review_panel.kcharts[0].figure)["tooth 0"]["y"], float)
    assert not np.allclose(before, after)  # another draw of the teeth
    assert f"seed {s.state.point_case.seed}" in text(s.review_panel.kchart_note)


def test_views_are_redrawn_in_the_presentation_style_and_go_into_the_report(session):
    s, gui, pl, gears = session
    answer_latest(s, pl)
    generated(s, pl)
    size = lambda h: h.figure.layout.get("font", {}).get("size")  # noqa: E731
    screen = size(s.review_panel.kcharts[0])
    s.plots.set_style(PRESENT)  # what presentation mode does to every plot (the fake GUI has no panels to place)
    assert size(s.review_panel.kcharts[0]) > (screen or 11.0)
    assert size(s.review_panel.load_sharing) == size(s.review_panel.kcharts[0])
    titles = [t for t, _ in s.review.views.figures()]
    assert titles == ["Load sharing", "K-chart of the pinion", "K-chart of the gear"]


def test_the_point_job_carries_the_drawn_profiles_only_for_generated_errors():
    case = load_case("cnh-28-43")
    assert drawn_profiles(case) is None
    gen = case.replace(error_source="generated")
    d = drawn_profiles(gen)
    assert d.seed == gen.seed and [p.teeth for p in d.profiles] == [28, 43]
    assert drawn_profiles(gen.replace(errors_enabled=False)) is None
    with pytest.raises(AttributeError):
        d.seed = 3  # frozen: a result is a value
