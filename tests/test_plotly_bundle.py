"""The page's plotly.js is the cartesian bundle (dashboard/plotly_bundle.py): it is sent once, before any plot,
instead of viser's full bundle, and every trace type the dashboard draws is in it."""
import re
from pathlib import Path

from dashboard import figures as F
from dashboard import plotly_bundle
from dashboard.figures_map import map_heatmap
from dashboard.jobs import PointRequest, SweepRequest, point, sweep
from dashboard.map_jobs import MapRequest, operating_map_job
from solver.case_io import load_case

ROOT = Path(__file__).resolve().parents[1]
NOT_TRACES = {"rect", "line", "circle", "path", "log", "linear", "category", "date", "-"}  # shapes and axes


def test_the_bundle_is_the_named_version_and_viser_full_one_is_not_sent():
    head = plotly_bundle.source()[:200]
    assert "plotly.js (cartesian - minified)" in head and f"v{plotly_bundle.VERSION}" in head

    class Wire:
        def __init__(self):
            self.sent = []

        def queue_message(self, m):
            self.sent.append(m)

    class Gui:  # viser's GuiApi as install() uses it: its message queue and its flag
        def __init__(self):
            self._websock_interface, self._setup_plotly_js = Wire(), False

    gui = Gui()
    plotly_bundle.install(gui)
    plotly_bundle.install(gui)  # once per GUI
    assert gui._setup_plotly_js and len(gui._websock_interface.sent) == 1
    assert gui._websock_interface.sent[0].source == plotly_bundle.source()


def test_every_figure_type_is_in_the_bundle():
    case = load_case("cnh-28-43-low-torque")
    resp = point(PointRequest(case, 1.3)).response
    runs = sweep(SweepRequest(case, 0.6, 2.0, 12, "both", True), None).runs
    omap = operating_map_job(MapRequest(case, (50.0, 470.0), 0.8, 1.2, 8))
    figs = [F.time_history(resp, show_x=True, show_error=True, show_contact=True), F.phase_portrait(resp),
            F.spectrum(resp), F.amplitude_frequency(runs, current_speed=1.3), F.bifurcation(runs, current_speed=1.3),
            map_heatmap(omap, "max x̄ (× 2b)", "forward"), map_heatmap(omap, "contact regime", "backward")]
    used = {t.get("type", "scatter") for f in figs for t in f.to_dict()["data"]}
    assert {"scatter", "heatmap"} <= used and used <= plotly_bundle.TRACE_TYPES, used
    # and every trace type written in the dashboard's code (the figures this test does not build)
    literal = re.compile(r"""(?:type=|["']type["']:\s*)["']([a-z0-9]+)["']""")
    named = {m for p in (ROOT / "dashboard").rglob("*.py") for m in literal.findall(p.read_text())} - NOT_TRACES
    assert named and named <= plotly_bundle.TRACE_TYPES, named - plotly_bundle.TRACE_TYPES
