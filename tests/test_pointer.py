"""The presenter's pointer on the speed diagrams ("Point at Ω"), in a Session without a browser: the band on both
diagrams at the pointed speed without a solve, cleared when unticked, presenter-only, clipped to the swept range,
styled for presentation mode."""
import json

import pytest

from dashboard.case_library import CaseLibrary
from dashboard.figures.style import PRESENT, SCREEN
from dashboard.jobs import SweepRequest, sweep
from dashboard.overlays import POINTER_FILL, pointer_on_diagram
from dashboard.panels.pointer import POINT_LABEL, SPEED_LABEL
from dashboard.session import Lanes, Session
from fake_gui import FakeClient, FakeGears, FakeGui, FakeLane

PRESENTER, VIEWER = FakeClient(client_id=1), FakeClient(client_id=2)


@pytest.fixture(scope="module")
def bundle():
    from solver.case_io import load_case

    return sweep(SweepRequest(load_case("cnh-28-43"), 0.8, 1.4, 6, "forward", False), None)


@pytest.fixture
def room(bundle):
    gui, lanes = FakeGui(), {}

    def lanes_factory(on_point, on_sweep):
        lanes["point"], lanes["sweep"] = FakeLane(on_point), FakeLane(on_sweep)
        return Lanes(lanes["point"], lanes["sweep"])

    s = Session(gui=gui, scene=None, atomic=None, library=CaseLibrary(), preset="cnh-28-43", speed=1.0,
                lanes_factory=lanes_factory, gears=FakeGears())
    s.may_control = lambda client: client.client_id == PRESENTER.client_id
    assert s.inbox.wait_idle(10.0)
    lanes["sweep"].answer(lanes["sweep"].latest_gen, bundle, seconds=0.1)
    assert s.inbox.wait_idle(10.0)
    yield s, gui, lanes
    s.close()


def _bands(fig) -> list[dict]:
    js = json.loads(fig.to_json())
    return [sh for sh in js["layout"].get("shapes", []) if sh.get("fillcolor") == POINTER_FILL]


def _point(s, gui, client, *, on=None, speed=None, tab=0):
    if speed is not None:
        gui.input(SPEED_LABEL, tab).user_sets(speed, client)
    if on is not None:
        gui.input(POINT_LABEL, tab).user_sets(on, client)
    assert s.inbox.wait_idle(10.0)


def test_the_presenter_points_and_every_diagram_shows_the_band_without_a_solve(room):
    s, gui, lanes = room
    jobs = (len(lanes["point"].jobs), len(lanes["sweep"].jobs))
    assert not _bands(s.plots.af.figure) and not _bands(s.plots.bif.figure)
    _point(s, gui, PRESENTER, speed=1.2, on=True)
    for fig in (s.plots.af.figure, s.plots.bif.figure):
        (band,) = _bands(fig)
        assert band["x0"] < 1.2 < band["x1"] and band["yref"] == "paper"
        assert any("Ω = 1.200" in a.get("text", "") for a in fig.layout["annotations"])
    # the other diagram's copy of the inputs shows the same
    assert gui.input(POINT_LABEL, 1).value is True and gui.input(SPEED_LABEL, 1).value == 1.2
    # moving it from the bifurcation tab's copy moves the band on both
    _point(s, gui, PRESENTER, speed=0.9, tab=1)
    assert all(_bands(f)[0]["x0"] < 0.9 < _bands(f)[0]["x1"] for f in (s.plots.af.figure, s.plots.bif.figure))
    assert (len(lanes["point"].jobs), len(lanes["sweep"].jobs)) == jobs  # no solve, no sweep
    _point(s, gui, PRESENTER, on=False)
    assert not _bands(s.plots.af.figure) and not _bands(s.plots.bif.figure)
    # the figure as built never carried it (a restyle or a later redraw does not bring it back)
    assert not _bands(s.plots._built[id(s.plots.af)][1])


def test_the_pointer_starts_at_the_speed_being_solved(room):
    s, gui, _ = room
    gui.input("Speed Ω").user_sets(1.234, PRESENTER)
    assert s.inbox.wait_idle(10.0)
    assert gui.input(SPEED_LABEL, 0).value == gui.input(SPEED_LABEL, 1).value == 1.234
    _point(s, gui, PRESENTER, on=True)
    assert s.plots.pointing == 1.234 and _bands(s.plots.af.figure)
    gui.input("Speed Ω").user_sets(1.1, PRESENTER)  # while pointing, the band stays where the presenter put it
    assert s.inbox.wait_idle(10.0)
    assert s.plots.pointing == 1.234


def test_a_viewer_cannot_point_and_its_inputs_snap_back(room):
    s, gui, _ = room
    _point(s, gui, VIEWER, speed=1.3, on=True)
    assert not _bands(s.plots.af.figure)
    assert gui.input(POINT_LABEL, 0).value is False
    _point(s, gui, PRESENTER, speed=1.1, on=True)
    _point(s, gui, VIEWER, on=False, tab=1)
    assert _bands(s.plots.af.figure) and gui.input(POINT_LABEL, 1).value is True


def test_the_pointer_follows_a_new_sweep_range_and_stays_inside_it(room):
    s, gui, lanes = room
    _point(s, gui, PRESENTER, speed=2.4, on=True)
    assert s.plots.pointing == 2.4
    s.controls.widgets["sweep_stop"].value = 1.6
    s.inbox.post(s._request_sweep)
    assert s.inbox.wait_idle(10.0)
    assert gui.input(SPEED_LABEL, 0).max == 1.6 and s.plots.pointing == 1.6
    band = _bands(s.plots.af.figure)[0]
    assert band["x1"] <= 1.6  # clipped: a shape past the data would widen plotly's autorange


def test_the_band_in_presentation_mode_is_large_and_colour_blind_safe(room):
    s, gui, _ = room
    s.plots.set_style(PRESENT)  # what the presentation toggle does to the figures
    _point(s, gui, PRESENTER, speed=1.2, on=True)
    fig = s.plots.af.figure
    (band,) = _bands(fig)
    assert band["line"]["width"] >= 2.5 and band["opacity"] >= 0.4
    tag = next(a for a in fig.layout["annotations"] if "Ω = 1.200" in a["text"])
    assert tag["font"]["size"] >= 16
    s.plots.set_style(SCREEN)  # a style change keeps the pointer
    assert _bands(s.plots.af.figure) and _bands(s.plots.af.figure)[0]["line"]["width"] < 2.5


def test_the_pointer_adds_little_to_what_is_sent(bundle):
    """The diagram is re-sent whole on each pointer move: the band and its tag are a few hundred bytes of it."""
    from dashboard import figures as F

    fig = F.amplitude_frequency(bundle.runs, current_speed=1.0)
    plain = len(fig.to_json())
    pointed = len(pointer_on_diagram(fig, 1.1, 0.8, 1.4).to_json())
    assert 0 < pointed - plain < 600, (plain, pointed)
    print(f"amplitude–frequency figure {plain} B, with the pointer {pointed} B")
