"""Presentation mode's figure style on real solver output: large text, thick lines, big markers, no yellow, and
the screen style untouched."""
import copy
import json

import pytest

from dashboard import figures as F
from dashboard import overlays
from dashboard.figures.style import PRESENT, SCREEN
from dashboard.jobs import PointRequest, SweepRequest, point, sweep


@pytest.fixture(scope="module")
def figures():
    from solver.case_io import load_case

    case = load_case("cnh-28-43-low-torque")
    resp = point(PointRequest(case, 1.3)).response
    runs = sweep(SweepRequest(case, 0.6, 2.0, 24, "both", True), None).runs
    af = overlays.separate_branches(F.amplitude_frequency(runs, current_speed=1.3))
    overlays.point_on_amplitude(af, resp, "rest")
    bif = overlays.point_on_bifurcation(F.bifurcation(runs, current_speed=1.3), resp, "rest")
    return {"time": F.time_history(resp, show_x=True, show_error=True, show_contact=True),
            "phase": F.phase_portrait(resp), "spectrum": F.spectrum(resp), "af": af, "bif": bif,
            "empty": F.empty("Time history")}


def _yellowish(c: str) -> bool:
    """High red and green, little blue: yellow or gold (unreadable on white on a projector)."""
    c = c.lstrip("#")
    if len(c) == 3:
        c = "".join(ch * 2 for ch in c)
    r, g, b = (int(c[i:i + 2], 16) for i in (0, 2, 4))
    return r > 200 and g > 170 and b < 120


def _colors(js):
    out = []
    for t in js["data"]:
        out += [t.get("line", {}).get("color"), t.get("marker", {}).get("color")]
    for s in js["layout"].get("shapes", []):
        out += [s.get("fillcolor"), s.get("line", {}).get("color")]
    return [c for c in out if isinstance(c, str) and c.startswith("#")]


@pytest.mark.parametrize("name", ["time", "phase", "spectrum", "af", "bif", "empty"])
def test_present_style_is_large_thick_and_without_yellow(figures, name):
    built = figures[name]
    before = built.to_json()
    js = json.loads(PRESENT.apply(copy.deepcopy(built)).to_json())
    assert built.to_json() == before  # applied to a copy: the figure as built stays for a later restyle
    lay = js["layout"]
    assert lay["font"]["size"] >= 16 * 1.0 and lay["font"]["size"] >= 1.6 * 11
    assert lay["title"]["font"]["size"] >= 1.6 * 12
    for key, axis in lay.items():
        if key[1:5] == "axis" and isinstance(axis, dict) and "tickfont" in axis:
            assert axis["tickfont"]["size"] >= 16, key  # the contact strip's own 8 px ticks too
    for ann in lay["annotations"]:
        assert ann["font"]["size"] >= 16
    for t in js["data"]:
        if "lines" in t.get("mode", "lines"):
            assert t["line"]["width"] >= 2.5, t.get("name")
        if "markers" in t.get("mode", ""):
            assert t["marker"]["size"] >= 7, t.get("name")
    for s in lay["shapes"]:
        w = s.get("line", {}).get("width", 0)
        assert w == 0 or w >= 2.5
    assert not [c for c in _colors(js) if _yellowish(c)]


def test_screen_figures_had_yellow_and_small_text(figures):
    """What presentation mode fixes is there in the screen style (the checks above can fail)."""
    js = json.loads(figures["time"].to_json())
    assert js["layout"]["font"]["size"] < 16
    assert any(_yellowish(c) for c in _colors(js))  # the contact-loss shading
    assert SCREEN.apply(figures["time"]) is figures["time"]


def test_present_style_keeps_distinct_regime_colours(figures):
    """Okabe–Ito keeps the regimes apart: as many colours in the bifurcation diagram as in the screen style."""
    screen = {t["marker"]["color"] for t in figures["bif"].data if t.get("mode") == "markers"}
    present = {t["marker"]["color"] for t in PRESENT.apply(copy.deepcopy(figures["bif"])).data
               if t.get("mode") == "markers"}
    assert len(present) == len(screen)


# The phone's changes (dashboard/figures/phone_fit.py): carried in layout.meta, applied by the phone layout's script
def _phone(fig, style):
    from dashboard.figures.phone_fit import with_phone

    shown = fig if style.is_screen else style.apply(copy.deepcopy(fig))
    return json.loads(with_phone(shown, fig, style).to_json())["layout"].get("meta", {}).get("spurdynPhone", {})


@pytest.mark.parametrize("style", [SCREEN, PRESENT], ids=["screen", "present"])
def test_phone_gives_the_contact_strip_room_for_readable_labels(figures, style):
    from dashboard.panels.phone import TICK_PX

    before = figures["time"].to_json()
    meta = _phone(figures["time"], style)
    assert figures["time"].to_json() == before  # the figure as built is not changed
    tick = meta["relayout"]["yaxis2.tickfont.size"]
    assert tick >= 12 and tick >= TICK_PX
    # three labels at ±1 and 0 on the strip's range ±1.4: each gets strip_px / 2.8 px, at least a label's line
    assert meta["strip_px"] / 2.8 >= 1.15 * tick
    assert meta["relayout"]["xaxis.anchor"] == "y2"  # the time axis's labels under the strip, not on it
    assert meta["plot_px"] >= meta["strip_px"] + meta["gap_px"] + 120  # the z̄ plot keeps at least 120 px


def test_present_contact_strip_names_the_levels_its_height_holds(figures):
    """Three 18 px labels need a 48 px strip (31 px at 1280x720): presentation mode names drive and back; the
    phone's 45 px strip with 13 px labels gets all three back."""
    strip = json.loads(PRESENT.apply(copy.deepcopy(figures["time"])).to_json())["layout"]["yaxis2"]
    assert dict(zip(strip["tickvals"], strip["ticktext"])) == {-1: "back", 1: "drive"}
    level_px = 31 / (strip["range"][1] - strip["range"][0])  # the 31 px strip at 1280x720
    assert 2 * level_px >= strip["tickfont"]["size"] + 1 > 1 * level_px  # two levels apart fit, one would not
    assert figures["time"].layout["yaxis2"]["ticktext"] == ["back", "free", "drive"]  # the screen keeps three
    relayout = _phone(figures["time"], PRESENT)["relayout"]
    assert relayout["yaxis2.ticktext"] == ["back", "free", "drive"] and relayout["yaxis2.tickvals"] == [-1, 0, 1]


@pytest.mark.parametrize("name", ["time", "phase", "spectrum", "af", "bif"])
def test_phone_caps_presentation_text_and_keeps_a_plot_area(figures, name):
    relayout = _phone(figures[name], PRESENT)["relayout"]
    sizes = {k: v for k, v in relayout.items() if k.endswith("size")}
    assert sizes["font.size"] < PRESENT.font_px and sizes["title.font.size"] < PRESENT.title_px
    assert all(12 <= v <= 14 for v in sizes.values()), sizes
    assert not [k for k in relayout if k.startswith(("data", "shapes")) or "line" in k]  # lines stay thick
    assert _phone(figures[name], PRESENT)["plot_px"] >= 150
    if name != "time":
        assert _phone(figures[name], SCREEN) == {}  # the screen style's plots as they are (CSS raises the ticks)


def test_phone_script_runs_before_the_first_plot():
    """On viser the phone's script goes out as a message (run as it arrives, before any plot is drawn: it wraps
    Plotly.react), and stays in the page's HTML too (a no-op there once it has run)."""
    from dashboard.panels import phone

    class Gui:
        def __init__(self):
            self.sent, self.html = [], []
            self._websock_interface = self

        def queue_message(self, m):
            self.sent.append(m)

        def add_html(self, content):
            self.html.append(content)

    gui = Gui()
    phone.add_phone_layout(gui)
    assert [m.source for m in gui.sent] == [phone._JS]
    assert phone._CSS in gui.html[0] and "onerror=" in gui.html[0]


def test_present_legends_flow_across_the_figure_and_long_titles_wrap(figures):
    """Presentation mode: the diagrams' legend spans the figure with entries as wide as their names (the screen's
    two fixed columns clipped "backward, no erro" at 1280x720), without the words the y axis says; a title too
    long for the figure is on two lines with the top margin to hold them."""
    from dashboard.figures.style import PRESENT, _wrap_title

    af = figures["af"]
    shown = PRESENT.apply(copy.deepcopy(af))
    legend = shown.layout["legend"]
    assert legend["xref"] == "container" and "entrywidth" not in legend
    names = [t["name"] for t in shown.data if t.get("name")]
    assert names and not any(n.endswith("(max, min)") for n in names), names
    assert any(t["name"].endswith("(max, min)") for t in af.data)  # the figure as built keeps them
    bif = PRESENT.apply(copy.deepcopy(figures["bif"]))
    assert "<br>" in bif.layout["title"]["text"]
    assert bif.layout["margin"]["t"] >= 3 * PRESENT.title_px
    short = {"text": "Amplitude–frequency"}
    assert _wrap_title(short, 20.0, 400.0) == 1 and short == {"text": "Amplitude–frequency"}


def test_present_time_history_has_a_y_title_short_enough_for_the_plot_above_the_strip(figures):
    """At 1.6x the definition "z̄ = (x − e)/(2b)" (145 px at 18 px) was longer than the z̄ plot above the contact
    strip is tall (88 px at 1280x720) and ran down beside the strip (tests/test_lecture_browser.py measures it): the
    large styles show the short form, still with its symbol and unit; the screen keeps the definition."""
    from dashboard.figures.phone_fit import PHONE_PRESENT

    built = figures["time"]
    full = built.layout["yaxis"]["title"]["text"]
    assert full == "z̄ = (x − e)/(2b)"
    for style in (PRESENT, PHONE_PRESENT):
        short = style.apply(copy.deepcopy(built)).layout["yaxis"]["title"]["text"]
        assert short.startswith("z̄") and "2b" in short and len(short) <= len(full) // 2 + 1, short
    assert built.layout["yaxis"]["title"]["text"] == full  # the figure as built keeps it, for the screen
    assert "yaxis.title.text" not in _phone(built, PRESENT)["relayout"]  # a phone shows the same short form
    for name in ("phase", "spectrum"):  # figures without a short form keep their titles
        fig = figures[name]
        assert (PRESENT.apply(copy.deepcopy(fig)).layout["yaxis"]["title"]["text"]
                == fig.layout["yaxis"]["title"]["text"])
