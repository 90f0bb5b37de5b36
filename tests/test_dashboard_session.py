"""The Session's logic without a browser or a viser server: a fake GUI, fake lanes, a fake 3D view.

What a user does (move a slider, type a bad value, switch preset, export) and what the solver answers (results,
stale results, errors) go in; what the panels show and what the lanes are asked comes out.
"""
import re
import threading
import time

import pytest

from dashboard import session_requests
from dashboard.case_library import CaseLibrary
from dashboard.jobs import PointRequest, SweepRequest, point, sweep
from dashboard.params import SETTINGS, VIEW
from dashboard.session import Lanes, Session
from dashboard.state import SessionState
from fake_gui import FakeClient, FakeGears, FakeGui, FakeLane

PRESET = "cnh-28-43"


@pytest.fixture
def make():
    made = []

    def build(preset=PRESET, speed=1.0, **kw):
        gui, gears, lanes = FakeGui(), FakeGears(), {}

        def lanes_factory(on_point, on_sweep):
            lanes["point"], lanes["sweep"] = FakeLane(on_point), FakeLane(on_sweep)
            return Lanes(lanes["point"], lanes["sweep"])

        s = Session(gui=gui, scene=None, atomic=None, library=CaseLibrary(), preset=preset, speed=speed,
                    lanes_factory=lanes_factory, gears=gears, **kw)
        made.append(s)
        assert s.inbox.wait_idle()
        return s, gui, lanes["point"], lanes["sweep"], gears

    yield build
    for s in made:
        s.close()


def settle(s) -> None:
    assert s.inbox.wait_idle(10.0)


def status(gui) -> str:
    """The status block's text as a browser shows it ([0] is the title line): echoed text arrives escaped
    (backslashes in markdown, character references in HTML)."""
    import html
    import re

    return html.unescape(re.sub(r"\\(.)", r"\1", gui.markdowns[1].content))


def test_every_parameter_has_its_widget_by_key_with_the_tables_label(make):
    s, gui, *_ = make()
    for p in SETTINGS + VIEW:
        assert s.controls.widgets[p.key] is gui.input(p.label)
    # the widgets show the preset's values, and reading them back gives the same settings
    assert s.controls.read() == s.settings
    assert s.settings.torque_Nm == s.state.base_case.torque_Nm


def test_start_asks_for_a_point_and_a_sweep_of_the_preset(make):
    s, gui, pl, sl, gears = make(speed=1.2)
    (gen, fn, req), = pl.jobs
    assert fn == "dashboard.review_jobs:point" and req == PointRequest(s.case, 1.2)
    (_, fn, sreq), = sl.jobs
    assert fn == "dashboard.jobs:sweep" and isinstance(sreq, SweepRequest) and sreq.points == 120
    assert gears.running and gears.pairs == [s.case.pair]
    assert "solving Ω = 1.200" in status(gui)


def test_a_torque_change_solves_the_new_case_and_the_sweep_follows_after_the_debounce(make, monkeypatch):
    monkeypatch.setattr(session_requests, "SWEEP_DEBOUNCE_S", 0.05)
    s, gui, pl, sl, _ = make()
    client = FakeClient()
    gui.input("Torque (N m)").user_sets(250.0, client)
    settle(s)
    gen, _, req = pl.jobs[-1]
    assert req.spec.torque_Nm == 250.0 and s.settings.torque_Nm == 250.0
    assert sl.cancels == 1  # the running sweep is for inputs that no longer hold
    threading.Event().wait(0.3)
    settle(s)
    assert sl.jobs[-1][2].spec.torque_Nm == 250.0


def test_a_single_case_change_sweeps_at_once_and_the_debounce_does_not_repeat_it(make, monkeypatch):
    monkeypatch.setattr(session_requests, "SWEEP_DEBOUNCE_S", 0.2)
    s, gui, pl, sl, _ = make()
    n = len(sl.jobs)
    gui.input("Torque (N m)").user_sets(250.0, FakeClient())
    settle(s)
    assert len(sl.jobs) == n + 1 and sl.jobs[-1][2].spec.torque_Nm == 250.0  # no wait for the debounce
    threading.Event().wait(0.5)
    settle(s)
    assert len(sl.jobs) == n + 1, "the trailing edge ran the same sweep again (it would restart the fine pass)"


def test_a_drag_sweeps_where_it_starts_and_where_it_rests_only(make, monkeypatch):
    monkeypatch.setattr(session_requests, "SWEEP_DEBOUNCE_S", 1.0)  # the drag's updates all fall within it
    s, gui, pl, sl, _ = make()
    n = len(sl.jobs)
    torque = gui.input("Torque (N m)")
    for value in (210.0, 220.0, 230.0, 240.0, 250.0):
        torque.user_sets(value, FakeClient())
        settle(s)
    assert [req.spec.torque_Nm for _, _, req in sl.jobs[n:]] == [210.0]  # the leading edge only, so far
    assert sl.latest_gen > sl.jobs[-1][0], "the next update cancelled the early sweep"
    threading.Event().wait(1.5)
    settle(s)
    assert [req.spec.torque_Nm for _, _, req in sl.jobs[n:]] == [210.0, 250.0]
    assert sl.jobs[-1][0] == sl.latest_gen


def test_a_point_result_is_drawn_and_a_stale_one_is_not(make):
    s, gui, pl, _, gears = make()
    first_gen, _, req = pl.jobs[0]
    gui.input("Speed Ω").user_sets(1.3, FakeClient())
    settle(s)
    result = point(PointRequest(s.case, 1.3))
    pl.answer(first_gen, point(req))  # the answer to the superseded request arrives late
    settle(s)
    assert gears.responses == [] and "updated" not in status(gui)
    pl.answer(pl.latest_gen, result)
    settle(s)
    assert gears.responses == [result.response]
    assert s.plots.time.figure.to_dict()["data"], "the time history was drawn"
    assert re.search(r"Plots: updated in [\d.]+ s, T = 470 N m, ζ = [\d.]+, Ω = 1\.300", status(gui)), status(gui)
    assert "rpm" in s.controls.rpm.content


def test_a_refused_value_names_the_field_and_stays_until_the_inputs_change(make):
    s, gui, pl, sl, _ = make()
    n_point = len(pl.jobs)
    torque = gui.input("Torque (N m)")
    torque.user_sets(float("nan"), FakeClient())
    settle(s)
    assert "Torque (N m) must be finite" in status(gui) and len(pl.jobs) == n_point  # nothing was asked
    gui.input("Apply sweep settings").user_clicks(FakeClient())  # re-runs the same inputs: the line stays
    settle(s)
    assert "Torque (N m) must be finite" in status(gui)
    torque.user_sets(300.0, FakeClient())
    settle(s)
    assert "must be finite" not in status(gui) and pl.jobs[-1][2].spec.torque_Nm == 300.0


def test_a_viewer_without_control_changes_nothing_and_its_widget_snaps_back(make):
    s, gui, pl, _, _ = make()
    s.may_control = lambda client: client.client_id == 1
    n = len(pl.jobs)
    torque = gui.input("Torque (N m)")
    torque.user_sets(600.0, FakeClient(client_id=2))
    settle(s)
    assert len(pl.jobs) == n and torque.value == s.settings.torque_Nm != 600.0
    torque.user_sets(600.0, FakeClient(client_id=1))
    settle(s)
    assert pl.jobs[-1][2].spec.torque_Nm == 600.0


def test_switching_preset_loads_its_values_clears_the_sweeps_and_rebuilds_the_gears(make):
    s, gui, pl, sl, gears = make()
    s.state.sweep_runs = ["old"]
    gui.input("Preset").user_sets("kahraman-blankenship-50-50", FakeClient())
    settle(s)
    assert s.settings.preset == "kahraman-blankenship-50-50" and s.state.sweep_runs == []
    assert gears.pairs[-1] == s.state.base_case.pair != gears.pairs[0]
    assert gui.input("Torque (N m)").value == s.controls.widgets["torque_Nm"].value
    assert pl.jobs[-1][2].spec == s.case and sl.jobs[-1][2].spec == s.case


def test_an_unknown_preset_is_refused_by_name_as_plain_data(make):
    s, gui, pl, _, _ = make()
    n = len(pl.jobs)
    gui.input("Preset").user_sets("../../etc/passwd", FakeClient())
    settle(s)
    assert "unknown preset" in status(gui) and len(pl.jobs) == n


def test_sweep_results_are_drawn_and_the_notable_speeds_offered(make):
    s, gui, _, sl, _ = make()
    bundle = sweep(SweepRequest(s.case, 0.8, 1.4, 6, "forward", False), None)
    sl.answer(sl.latest_gen, bundle, seconds=0.1)
    settle(s)
    assert s.state.sweep_runs == bundle.runs and "sweep done" in status(gui)
    notable = gui.input("Notable speeds")
    assert len(notable.options) > 1
    gui.input("Notable speeds").user_sets(notable.options[1], FakeClient())
    settle(s)
    assert s.controls.value("speed") == pytest.approx(float(notable.options[1].split("Ω = ")[1]), abs=1e-3)


def test_an_export_goes_to_the_client_that_clicked(make):
    s, gui, _, _, _ = make()
    client = FakeClient()
    gui.input("Setting (TOML)").user_clicks(client)
    settle(s)
    deadline = time.monotonic() + 10.0  # the file is built and sent on the server's one export thread
    while not client.downloads and time.monotonic() < deadline:
        time.sleep(0.02)
    (name, content), = client.downloads
    assert name == f"{s.case.name}.toml" and b"#% dashboard.speed = 1.0" in content
    assert set(s.exempt_uuids()) == {h._impl.uuid for h in s.exports.handles() + [s.controls.reset_view,
                                                                               s.gear_form.download,
                                                                               s.review_panel.report]}


def test_state_is_written_only_on_the_inbox_thread(make, monkeypatch):
    """The lock story: many threads post at once, only the session's own thread writes its state."""
    writers = set()
    original = SessionState.__setattr__

    def record(self, name, value):
        writers.add(threading.current_thread().name)
        original(self, name, value)

    s, gui, pl, _, _ = make()
    monkeypatch.setattr(SessionState, "__setattr__", record)
    speed, torque = gui.input("Speed Ω"), gui.input("Torque (N m)")
    threads = [threading.Thread(target=lambda i=i: (speed.user_sets(1.0 + 0.01 * i, FakeClient()),
                                                    torque.user_sets(100.0 + i, FakeClient())))
               for i in range(16)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    settle(s)
    assert writers == {"session"}
    assert pl.jobs[-1][2].spec.torque_Nm == s.settings.torque_Nm  # the last request is the settings shown


class _Partials:
    """A job context that keeps the partial results (as the solver lane forwards them)."""

    def __init__(self):
        self.sent = []

    def partial(self, result):
        self.sent.append(result)

    def should_stop(self):
        return False


def test_a_point_answers_with_its_plots_before_its_chaos_badge(make):
    """jobs.point sends the plots' answer ahead of λ₁ and K (the design review's K_v still to come); the session
    draws every plot from it with the badge saying λ₁ is being computed, then changes only the badge."""
    from dashboard import review_jobs

    s, gui, pl, _, gears = make()
    gen, _, req = pl.jobs[-1]
    ctx = _Partials()
    final = review_jobs.point(req, ctx)
    (early,) = ctx.sent
    assert early.chaos_pending and early.response is final.response and not final.chaos_pending
    assert early.dynamic is None and early.dynamic_note == "computing…" and final.dynamic is not None
    pl.answer(gen, early, kind="partial")
    settle(s)
    assert gears.responses == [early.response] and s.plots.time.figure.to_dict()["data"]
    assert "λ₁: computing…" in str(s.plots.phase.figure.to_dict()["layout"])
    assert re.search(r"Plots: updated in [\d.]+ s", status(gui)), status(gui)
    time_history = s.plots.time.figure
    pl.answer(gen, final)
    settle(s)
    assert s.state.point_result is final and gears.responses == [early.response]  # the 3D view was not redone
    assert s.plots.time.figure is time_history, "only the phase portrait changes"
    layout = str(s.plots.phase.figure.to_dict()["layout"])
    assert "computing" not in layout and "λ₁ = " in layout
