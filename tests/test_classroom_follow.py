"""Following the presenter over the wire (raw viser clients, no browser): the presenter's tab report reaches the
followers only; a viewer's own follow toggle gets through the firewall and the guard, the shared inputs (the
presentation toggle among them) stay presenter-only; a viewer's report moves nobody; hostile reports are dropped."""
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load  # noqa: E402
import viser_client as vc  # noqa: E402

from dashboard.classroom.follow import FOLLOW_LABEL, REPORT_LABEL, Follow  # noqa: E402

KEY = "fllw-presenter-4k2m"


def _commands(client) -> list[str]:
    """The follow commands this client received (the hidden HTML element's content)."""
    return [str(c.props.get("content", "")) for c in client.components.values()
            if c.type == "GuiHtmlMessage" and "__spurdynFollowApply(" in str(c.props.get("content", ""))
            and "var U=" not in str(c.props.get("content", ""))]


@pytest.fixture(scope="module")
def room():
    server = bench_load.Server("--no-animation", "--mode", "shared", env={"SPURDYN_PRESENTER_KEY": KEY})
    loop = vc.Loop()
    clients = vc.connect_many(loop, server.url, 3)
    bench_load.wait_first_plot(loop, clients)
    bench_load.unlock(loop, clients[0], KEY)
    yield server, loop, clients
    loop.close()
    server.stop()


def test_followers_get_the_presenters_tabs_and_the_toggle_is_theirs(room):
    server, loop, (presenter, viewer, loner) = room
    present = loner.find("Presentation mode")
    loop.run(loner.set_value(loner.find(FOLLOW_LABEL).uuid, False))  # its own input: admitted
    loop.run(loner.set_value(present.uuid, True))  # a shared input: presenter-only, dropped
    time.sleep(1.0)
    loop.run(viewer.set_value(viewer.find(REPORT_LABEL).uuid, "Bifurcation|Spectrum#"))  # a viewer's: ignored
    time.sleep(1.0)
    assert not any("Bifurcation" in c for c in _commands(presenter) + _commands(loner))
    loop.run(presenter.set_value(presenter.find(REPORT_LABEL).uuid, "Phase portrait|Amplitude–frequency#"))
    assert loop.wait(lambda: any('Phase portrait' in c for c in _commands(viewer)), 10)
    time.sleep(1.0)
    assert not any('Phase portrait' in c for c in _commands(loner))  # following off
    assert not _commands(presenter)  # the presenter's page is never moved
    assert loop.call(lambda: presenter.find("Presentation mode").value) is False
    assert not server.log_errors()


class _Lock:
    def __init__(self):
        self.presenter = 1

    def is_presenter(self, cid):
        return cid == self.presenter

    def add_listener(self, fn):
        pass


def test_a_report_keeps_only_known_tabs_and_titles():
    f = Follow(_Lock(), tabs=["Time history", "Spectrum"], titles=lambda: ["Phase portrait at Ω = 1.000: <b>p</b>"])
    try:
        assert f.parse("Spectrum|<img src=x onerror=alert(1)>|Time history#") == (("Spectrum", "Time history"), "")
        assert f.parse("x" * 10_000) == ((), "")
        assert f.parse("Spectrum#Phase portrait at Ω = 1.000: p") == (("Spectrum",), "Phase portrait at Ω = 1.000: p")
        assert f.parse("#\"]);alert(1)//") == ((), "")
    finally:
        f.close()


def _diagram_json(client, title: str) -> str:
    plots = [c for c in client.components.values() if c.type == "GuiPlotlyMessage"
             and vc.plot_title(str(c.props.get("_plotly_json_str", ""))).startswith(title)]
    return str(plots[0].props["_plotly_json_str"]) if plots else ""


def test_the_presenters_pointer_reaches_every_viewer_and_a_viewers_is_dropped(room):
    """"Point at Ω" over the wire: shared inputs, so a viewer's tick is dropped by the guard; the presenter's band
    arrives on every page's diagrams (followers or not) and goes when unticked."""
    from dashboard.overlays import POINTER_FILL
    from dashboard.panels.pointer import POINT_LABEL, SPEED_LABEL

    server, loop, (presenter, viewer, loner) = room
    assert loop.wait(lambda: "sweep done" in viewer.status(), 120)  # a band is drawn on a diagram with data
    loop.run(viewer.set_value(viewer.find(POINT_LABEL).uuid, True))
    time.sleep(1.5)
    assert all(POINTER_FILL not in _diagram_json(c, t) for c in (presenter, viewer, loner)
               for t in ("Amplitude", "Bifurcation"))
    assert loop.call(lambda: presenter.find(POINT_LABEL).value) is False
    loop.run(presenter.set_value(presenter.find(SPEED_LABEL).uuid, 1.25))
    t_sent = loop.run(presenter.set_value(presenter.find(POINT_LABEL).uuid, True))
    for client in (viewer, loner):
        assert loop.wait(lambda: all(POINTER_FILL in _diagram_json(client, t) and "1.250</b>" in  # its Ω tag
                                     _diagram_json(client, t) for t in ("Amplitude", "Bifurcation")), 20)
    got = [t for t, uuid, title in viewer.plot_updates if t >= t_sent and title.startswith("Amplitude")]
    print(f"pointer: the viewer's diagram {1e3 * (got[0] - t_sent):.0f} ms after the presenter's tick; "
          f"{len(_diagram_json(viewer, 'Amplitude'))} B amplitude–frequency, "
          f"{len(_diagram_json(viewer, 'Bifurcation'))} B bifurcation")
    loop.run(presenter.set_value(presenter.find(POINT_LABEL).uuid, False))
    assert loop.wait(lambda: POINTER_FILL not in _diagram_json(viewer, "Amplitude")
                     and POINTER_FILL not in _diagram_json(viewer, "Bifurcation"), 20)
    assert not server.log_errors()
