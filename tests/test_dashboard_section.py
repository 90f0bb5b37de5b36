"""The dense Poincaré section and the λ₁ badge in a Session (fake GUI and lanes, real solver answers): the button
runs dashboard.jobs:section on the sweep lane, its result is drawn on the phase portrait of its point only, Cancel
and a speed change stop it, the sweep it paused is asked for again, and the budget refuses a section too costly."""
import dataclasses
import json

import pytest

from dashboard.case_library import CaseLibrary
from dashboard.chaos import SECTION_POINTS, SectionRequest
from dashboard.jobs import PointRequest, point, section
from dashboard.panels.section import CANCEL_LABEL, RUN_LABEL
from dashboard.session import Lanes, Session
from dashboard.worker import Event
from fake_gui import FakeClient, FakeGears, FakeGui, FakeLane


@pytest.fixture
def make():
    made = []

    def build(preset="cnh-28-43-chaos", speed=1.25):
        gui, lanes = FakeGui(), {}

        def lanes_factory(on_point, on_sweep):
            lanes["point"], lanes["sweep"] = FakeLane(on_point), FakeLane(on_sweep)
            return Lanes(lanes["point"], lanes["sweep"])

        s = Session(gui=gui, scene=None, atomic=None, library=CaseLibrary(), preset=preset, speed=speed,
                    lanes_factory=lanes_factory, gears=FakeGears())
        made.append(s)
        assert s.inbox.wait_idle()
        return s, gui, lanes["point"], lanes["sweep"]

    yield build
    for s in made:
        s.close()


def _answer_point(s, pl):
    (gen, _, req) = pl.jobs[-1]
    res = point(req)
    pl.answer(gen, res)
    assert s.inbox.wait_idle()
    return res


def _phase(s) -> dict:
    return json.loads(s.plots.phase.figure.to_json())


def test_the_phase_portrait_carries_the_lyapunov_badge_as_plain_text(make):
    s, gui, pl, _ = make()
    res = _answer_point(s, pl)
    texts = [a["text"] for a in _phase(s)["layout"]["annotations"]]
    assert res.lyapunov > 0 and any(t.startswith("chaotic: λ₁ = +") and "K = " in t for t in texts), texts
    assert not any("<" in t for t in texts if "λ₁" in t)


def test_section_runs_on_the_sweep_lane_and_is_drawn_on_its_point_only(make):
    s, gui, pl, sl = make()
    res = _answer_point(s, pl)
    sweeps_before = len([j for j in sl.jobs if j[1] == "dashboard.jobs:sweep"])
    gui.input(RUN_LABEL).user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    gen, fn, req = sl.jobs[-1]
    assert fn == "dashboard.jobs:section" and isinstance(req, SectionRequest)
    assert req.speed == pytest.approx(1.25) and req.state == tuple(res.response.final_state)
    assert not gui.input(CANCEL_LABEL).disabled
    sl.on_event(Event("progress", gen=gen, done=1000, total=SECTION_POINTS))
    assert s.inbox.wait_idle()
    assert f"1000 of {SECTION_POINTS}" in s.plots.section.note.content
    sl.answer(gen, section(req), seconds=0.1)
    assert s.inbox.wait_idle()
    traces = [t for t in _phase(s)["data"] if t["name"].startswith("dense Poincaré section")]
    assert len(traces) == 1 and f"({SECTION_POINTS} mesh periods)" in traces[0]["name"]
    assert gui.input(CANCEL_LABEL).disabled
    # the sweep the section stopped (it was still refining: no sweep answer yet) is asked for again
    assert len([j for j in sl.jobs if j[1] == "dashboard.jobs:sweep"]) == sweeps_before + 1
    # another speed: the section is of the old point, it is not drawn on the new one
    gui.input("Speed Ω").user_sets(1.3, FakeClient())
    assert s.inbox.wait_idle()
    _answer_point(s, pl)
    assert not any(t["name"].startswith("dense Poincaré section") for t in _phase(s)["data"])


def test_cancel_stops_the_section_and_a_speed_change_drops_a_running_one(make):
    s, gui, pl, sl = make()
    _answer_point(s, pl)
    gui.input(RUN_LABEL).user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    cancels = sl.cancels
    gui.input(CANCEL_LABEL).user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    assert sl.cancels == cancels + 1 and "cancelled" in s.plots.section.note.content
    gui.input(RUN_LABEL).user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    gui.input("Speed Ω").user_sets(1.4, FakeClient())
    assert s.inbox.wait_idle()
    assert sl.cancels == cancels + 2 and "dropped" in s.plots.section.note.content


def test_a_section_past_the_budget_is_refused_before_it_runs(make):
    s, gui, pl, sl = make()
    res = _answer_point(s, pl)
    smooth = res.model.replace(smoothing=1e8 * res.scale.backlash_m)  # the paper's tanh, α = 1e8 /m, times 2b
    # at Ω = 1.25 its 5000 periods fit (~10 s predicted); at a low speed the grid, and the cost, grow as 1/Ω
    s.state.point_result = dataclasses.replace(res, model=smooth, response=res.response.replace(speed=0.03))
    jobs = len(sl.jobs)
    gui.input(RUN_LABEL).user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    assert len(sl.jobs) == jobs  # nothing submitted
    note = s.plots.section.note.content
    assert "Refused: Dense Poincaré section at Ω = 0.03 needs about" in note and "switch the smoothing off" in note
    # the job itself refuses too (a request built elsewhere)
    from solver.validation import InputError

    with pytest.raises(InputError, match="Dense Poincaré section"):
        section(SectionRequest(smooth, 0.03, tuple(res.response.final_state)))


def test_an_unbounded_point_has_no_section(make):
    s, gui, pl, sl = make()
    res = _answer_point(s, pl)
    s.state.point_result = dataclasses.replace(res, response=res.response.replace(status="unbounded"))
    jobs = len(sl.jobs)
    gui.input(RUN_LABEL).user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    assert len(sl.jobs) == jobs and "grows without bound" in s.plots.section.note.content


def test_point_job_of_the_section_request_matches_a_point_request():
    # the section starts from the point solve's final state at a forcing-period boundary (dashboard.chaos)
    case = CaseLibrary().load("cnh-28-43")
    res = point(PointRequest(case, 1.7))
    sec = section(SectionRequest(case, 1.7, tuple(res.response.final_state), points=200))
    assert len(sec.x_bar) == 200
    # a period-2 orbit: the section holds its two points only
    assert res.response.period == 2
    assert len({round(float(v), 4) for v in sec.x_bar}) == 2


def test_a_point_that_grows_without_bound_is_said_not_plotted():
    import numpy as np

    import dashboard.figures as F
    from dashboard import contact_view
    from solver.case_io import load_case
    from solver.simulate import simulate
    from solver.sweep import sweep

    m = load_case("cnh-28-43-unmodified").to_model()
    fw = sweep(m, np.linspace(0.5, 0.8995, 80), "forward")
    r = simulate(m, 0.8995, initial_state=fw.final_state[-2])  # the forward branch's state: it grows
    assert r.status == "unbounded"
    for fig in (F.time_history(r), F.phase_portrait(r), F.spectrum(r)):
        d = json.loads(fig.to_json())
        assert not d["data"] and "unbounded" in d["layout"]["title"]["text"]
        assert "grows without bound" in d["layout"]["annotations"][0]["text"].replace("<br>", " ")
    assert "grows without bound" in contact_view.readout(r, F.period_text(r))


def test_a_restart_that_retries_keeps_the_section_running(make):
    s, gui, pl, sl = make()
    _answer_point(s, pl)
    gui.input(RUN_LABEL).user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    gen = sl.jobs[-1][0]
    sl.on_event(Event("restarted", gen=gen, message="solver process exited", retrying=True))
    assert s.inbox.wait_idle()
    assert "running again" in s.plots.section.note.content and not gui.input(CANCEL_LABEL).disabled
    sl.on_event(Event("restarted", gen=gen, message="it failed again", retrying=False))
    assert s.inbox.wait_idle()
    assert "stopped" in s.plots.section.note.content and gui.input(CANCEL_LABEL).disabled
