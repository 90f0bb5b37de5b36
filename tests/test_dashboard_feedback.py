"""Status and input feedback, the error source and the start-from choice, on the Session with a fake GUI
(issue 12, items 3, 5, 8)."""
import html
import re

import numpy as np
import pytest

from dashboard import session_results
from dashboard.jobs import PointRequest, SweepRequest, point, sweep
from dashboard.panels.status import StatusLine
from fake_gui import FakeClient
from test_dashboard_session import make, settle, status  # noqa: F401  (the fixture and helpers)


def test_point_and_sweep_lanes_time_their_own_requests(make, monkeypatch):
    """Both lanes number their requests from 1: with one shared timing dict the sweep's submit overwrote the
    point's and the status reported the wrong time."""
    clock = iter([100.0, 160.0, 1000.0])  # point submit, point result, spare (the sweep lane does not share it)
    monkeypatch.setattr(session_results, "_clock", lambda: next(clock))
    s, gui, pl, sl, _ = make()
    (gen_p, _, req), = pl.jobs
    (gen_s, _, _), = sl.jobs
    assert gen_p == gen_s == 1
    result = point(req)
    pl.answer(gen_p, result)
    settle(s)
    assert "Plots: updated in 60.0 s" in status(gui), status(gui)


def test_the_status_keeps_four_lines_in_plain_words_whatever_it_says():
    line = StatusLine()
    heights = set()
    for parts in ({}, {"point": "Plots: updated in 0.4 s"}, {"input_error": "Torque (N m) must be ≥ 1 <b>x</b>"},
                  {"warning": "w", "error": "e", "sweep": "Diagrams: sweep 40 % done", "presenter": "p", "ready": "r"}):
        line.set(**parts)
        text = line.render()
        heights.add(text.count("<br>"))
        assert "⛔" not in text and not re.search(r"\d ms\b", text) and "solver start-up" not in text
    assert heights == {3}
    line.set(input_error="a <script>", error="")
    assert "<script>" not in line.render() and "Refused: a <script>" in html.unescape(line.render())


def test_a_refused_value_is_marked_at_its_field_and_the_slider_goes_back(make):
    s, gui, pl, _, _ = make()
    torque = gui.input("Torque (N m)")
    torque.user_sets(-5.0, FakeClient())
    settle(s)
    assert "Refused: Torque (N m) must be" in status(gui)
    assert torque.value == 470.0 == s.settings.torque_Nm  # the thumb at the accepted value, not at the track end
    style = s.marks.html.content
    assert torque._impl.uuid in style and "outline" in style
    # "abc" (a raw client message) replaces the previous message and the mark moves with it
    zeta = gui.input("Damping ratio ζ")
    zeta.user_sets("abc", FakeClient())
    settle(s)
    assert "Damping ratio" in status(gui) and "Torque" not in status(gui)
    assert zeta._impl.uuid in s.marks.html.content and torque._impl.uuid not in s.marks.html.content
    assert zeta.value == s.settings.damping_ratio
    gui.input("Torque (N m)").user_sets(300.0, FakeClient())
    settle(s)
    assert "Refused" not in status(gui) and s.marks.html.content == ""


def test_non_whole_points_are_refused_not_truncated(make):
    s, gui, _, sl, _ = make()
    points = gui.input("Points")
    assert points.precision == 3  # the browser box accepts "12.5" (0 decimals made it 125)
    n = len(sl.jobs)
    points.user_sets(12.5, FakeClient())
    gui.input("Apply sweep settings").user_clicks(FakeClient())
    settle(s)
    assert "Sweep points must be a whole number" in status(gui) and len(sl.jobs) == n
    assert points.value == 120


def test_a_value_the_wire_guard_refuses_is_marked_at_its_field(make):
    s, gui, _, _, _ = make()
    points = gui.input("Points")
    # what dashboard/classroom/guard.bad_value says of the browser's 12.5 before viser applies it
    s.report_input_error("Points must be a whole number, got 12.5", points)
    settle(s)
    assert "Refused: Sweep points must be a whole number, got 12.5" in status(gui)
    assert points._impl.uuid in s.marks.marked and points.value == 120


def test_the_error_source_is_an_explicit_choice_and_the_table_locks_the_tolerance(make):
    s, gui, pl, _, _ = make()
    source, tol = gui.input("Error source"), gui.input("Involute tolerance (µm)")
    assert source.value == "paper table" and s.case.error_source == "table"
    assert tol.disabled and gui.input("Seed").disabled and "table is fixed" in tol.hint
    tol.user_sets(29.7, FakeClient())  # before: this silently swapped the table for a random K-chart draw
    settle(s)
    assert pl.jobs[-1][2].spec.error_source == "table" and tol.value == 8.0
    assert "Refused: Involute tolerance (µm) the paper's error table is fixed" in status(gui)
    assert tol._impl.uuid in s.marks.html.content
    source.user_sets("generated from tolerance (seed)", FakeClient())
    settle(s)
    assert pl.jobs[-1][2].spec.error_source == "generated" and "Refused" not in status(gui)
    tol.user_sets(29.7, FakeClient())
    settle(s)
    spec = pl.jobs[-1][2].spec
    assert spec.error_source == "generated" and spec.tolerance[0].involute_tolerance_m == pytest.approx(29.7e-6)
    assert not tol.disabled
    # the rms of the composite error of the model solved, in µm
    res = point(pl.jobs[-1][2])
    pl.answer(pl.latest_gen, res)
    settle(s)
    rms = float(np.sqrt(np.mean(np.asarray(res.response.error) ** 2))) * res.scale.backlash_m * 1e6
    assert res.error_rms_um == pytest.approx(rms, rel=0.02)
    assert f"{res.error_rms_um:.2f} µm" in s.controls.error_info.content


def test_a_preset_without_a_table_cannot_choose_the_table(make):
    s, gui, pl, _, _ = make()
    gui.input("Preset").user_sets("kahraman-blankenship-50-50", FakeClient())
    settle(s)
    if s.state.base_case.error_table:
        pytest.skip("this preset has a table")
    gui.input("Errors on").user_sets(True, FakeClient())
    gui.input("Error source").user_sets("paper table", FakeClient())
    settle(s)
    assert "no published error table" in status(gui)
    assert gui.input("Error source").value == "generated from tolerance (seed)"


def test_start_from_a_branch_uses_the_sweeps_state_and_the_point_goes_on_the_diagrams(make):
    s, gui, pl, sl, gears = make(speed=1.7)
    bundle = sweep(SweepRequest(s.case, 1.2, 2.2, 41, "both", False), None)
    sl.answer(sl.latest_gen, bundle)
    rest = point(pl.jobs[-1][2])
    pl.answer(pl.latest_gen, rest)
    settle(s)
    assert "another attractor than the swept branches" in s.plots.sweep_note.content
    stars = [t for t in s.plots.af.figure.data if t["name"].startswith("point solve")]
    assert stars and np.allclose(np.asarray(stars[0]["y"], float), [rest.response.max, rest.response.min])
    gui.input("Start from").user_sets("forward branch", FakeClient())
    settle(s)
    req = pl.jobs[-1][2]
    fwd = next(r for label, r, _ in bundle.runs if label == "forward")
    i = int(np.argmin(np.abs(fwd.speed - 1.7)))
    assert req.initial_state == pytest.approx(tuple(fwd.final_state[i]))
    res = point(req)
    pl.answer(pl.latest_gen, res)
    settle(s)
    assert res.response.period == 1 and gears.responses[-1] is res.response  # the 3D view follows
    assert "forward branch" in s.plots.readout.content


def test_each_plot_says_updating_while_its_lane_works(make):
    s, gui, pl, sl, _ = make()
    assert all("updating" in h.content for h in s.plots.badges["point"] + s.plots.badges["sweep"])
    pl.answer(pl.latest_gen, point(pl.jobs[-1][2]))
    settle(s)
    assert not any("updating" in h.content for h in s.plots.badges["point"])
    assert all("updating" in h.content for h in s.plots.badges["sweep"])


def test_reset_view_reframes_the_clickers_camera_only(make):
    s, gui, *_ = make()
    seen = []
    s.on_reset_view = seen.append
    client = FakeClient(7)
    gui.input("Reset 3D view").user_clicks(client)
    assert seen == [client]


def test_a_point_is_compared_with_the_sweeps_of_its_own_case_only(make):
    """After an input changes the case (a map cell picked, a torque moved), the point's note must not compare it
    with the sweeps of the case before, which stay on show until the new ones arrive; when they do, the note
    compares with them."""
    s, gui, pl, sl, gears = make(speed=1.7)
    sl.answer(sl.latest_gen, sweep(SweepRequest(s.case, 1.2, 2.2, 41, "both", False), None))
    pl.answer(pl.latest_gen, point(pl.jobs[-1][2]))
    settle(s)
    assert "another attractor than the swept branches" in s.plots.readout.content
    gui.input("Torque (N m)").user_sets(300.0, FakeClient())
    settle(s)
    new = point(pl.jobs[-1][2])
    assert new.response is not None and pl.jobs[-1][2].spec.torque_Nm == 300.0
    pl.answer(pl.latest_gen, new)
    settle(s)
    assert "swept branches" not in s.plots.readout.content and "branch" not in s.plots.sweep_note.content
    bundle = sweep(SweepRequest(s.case, 1.2, 2.2, 41, "both", False), None)
    sl.answer(sl.latest_gen, bundle)
    settle(s)
    from dashboard import attractors

    want = attractors.comparison(new.response, bundle.runs, s.state.settings.start_from)
    shown = html.unescape(re.sub(r"\\(.)", r"\1", s.plots.readout.content))
    assert (want in shown) if want else "swept" not in shown
