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
