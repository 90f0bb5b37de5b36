"""The plotly.js the page runs: its cartesian bundle, 1.5 MB, instead of the full 4.8 MB one viser sends.

viser 1.1.1 sends the plotly Python package's whole ``plotly.min.js`` (4.8 MB, every trace type) to each browser
before its first plot, as a message the page runs with ``new Function``: on the page's main thread, during its
first render. In this workplace's headless Chromium (2 cores) that cost 1.3-1.4 s (compile and run, measured
twice); the cartesian bundle of the same plotly.js version (v4.1.1, the npm package
``plotly.js-cartesian-dist-min``, MIT licence in ``static/plotly-LICENSE``) costs 0.55-0.83 s and 3.3 MB less to
send and decode. Every page pays it: a first start, a reload, each viewer of a lecture.

Assumption: the dashboard's figures use only the bundle's trace types (:data:`TRACE_TYPES`: scatter, bar,
heatmap and contour today; a test builds every figure and checks). A figure of another type would draw nothing
in the browser: extend the test's list only with a bundle that holds it.

``install(gui)`` queues the bundle on a viser GUI API (the shared one, or a private browser's) and marks plotly as
sent, before the first ``add_plotly``; a GUI without viser's flag (the tests' fake) is left as it is.
"""
from __future__ import annotations

from pathlib import Path

BUNDLE = Path(__file__).resolve().parent / "static" / "plotly-cartesian.min.js"
VERSION = "4.1.1"
# Object.keys(Plotly.PlotSchema.get().traces) of the bundle, read in headless Chromium
TRACE_TYPES = frozenset({"bar", "box", "contour", "heatmap", "histogram", "histogram2d", "histogram2dcontour",
                         "image", "pie", "scatter", "scatterternary", "violin"})

_source: str | None = None


def source() -> str:
    """The bundle's text (read once: every browser gets the same message)."""
    global _source
    if _source is None:
        _source = BUNDLE.read_text(encoding="utf-8")
    return _source


def install(gui) -> None:
    """Send the cartesian bundle through ``gui`` unless plotly has been sent on it already."""
    if getattr(gui, "_setup_plotly_js", True):
        return
    from viser import _messages

    gui._websock_interface.queue_message(_messages.RunJavascriptMessage(source=source()))
    gui._setup_plotly_js = True  # viser's own flag: it sends its full bundle only while this is False
