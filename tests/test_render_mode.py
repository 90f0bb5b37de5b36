"""The software-rendering report (dashboard/render_mode.py): its parsing refuses hostile values field by field,
the server puts a software renderer in the cheap mode (unless its user turned it off) and tells that browser
alone; over the wire the firewall admits a well-formed report and drops the rest before viser applies them."""
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests"))

from dashboard.render_mode import (CHEAP_LABEL, REPORT_LABEL, RenderModes, is_software,  # noqa: E402
                                   parse_report, report_check)
from fake_gui import FakeGui  # noqa: E402

SWIFT = "ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero) (0x0000C0DE)), SwiftShader driver)"
GPU = "ANGLE (NVIDIA, NVIDIA GeForce RTX 3060 Direct3D11 vs_5_0 ps_5_0, D3D11)"


def test_a_well_formed_report_parses():
    assert parse_report(f"r1|{SWIFT}|1|0|3.5") == (SWIFT, True, False, 3.5)
    assert parse_report("r1|llvmpipe (LLVM 15.0.6, 256 bits)|0|1|0.0")[0].startswith("llvmpipe")
    assert report_check("") == ""  # the input's initial value
    assert is_software(SWIFT) and is_software("llvmpipe (LLVM 15)") and not is_software(GPU)


@pytest.mark.parametrize("bad", [
    None, 3, ["r1", SWIFT], b"r1|x|1|1|1.0",
    "", "r2|x|1|1|1.0", "r1|x|1|1", "r1|x|1|1|1.0|extra", "r1|x|2|1|1.0", "r1|x|1|yes|1.0",
    "r1|x|1|1|NaN", "r1|x|1|1|inf", "r1|x|1|1|1e9", "r1|x|1|1|999", "r1|x|1|1|-1", "r1|x|1|1|1.25",
    "r1|" + "s" * 121 + "|1|1|1.0", "r1|Swift\u0000Shader|1|1|1.0", "r1|Swift\u00e9Shader|1|1|1.0",
    "r1|x\n|1|1|1.0", " r1|x|1|1|1.0", "r1|x|1|1|1.0\n", "r1|" + "|" * 5 + "|1|1|1.0",
])
def test_hostile_reports_are_refused(bad):
    assert parse_report(bad) is None
    if bad != "" and isinstance(bad, str):
        assert report_check(bad)  # the firewall is told why


def test_markup_in_a_renderer_never_reaches_the_note():
    modes, gui = RenderModes(), FakeGui()
    client = SimpleNamespace(client_id=9)
    modes.attach(client, gui)
    gui.input(REPORT_LABEL).user_sets("r1|<img src=x onerror=alert(1)> SwiftShader|1|0|2.0", client)
    note = gui.markdowns[0].content
    assert "software 3D rendering detected (swiftshader)" in note and "<img" not in note


def _commands(gui) -> list[str]:
    return [h.content for h in gui.htmls if "__spurdynRender(" in h.content and "var U=" not in h.content]


def test_a_software_renderer_gets_the_cheap_mode_and_may_turn_it_off():
    modes, gui = RenderModes(), FakeGui()
    client, changes = SimpleNamespace(client_id=7), []
    modes.attach(client, gui, on_change=changes.append)
    report, toggle = gui.input(REPORT_LABEL), gui.input(CHEAP_LABEL)
    assert modes.state(7)["renderer"] is None and modes.state(7)["cheap"] is False
    report.user_sets(f"r1|{SWIFT}|1|0|2.5", client)
    state = modes.state(7)
    assert state["software"] and state["cheap"] and changes == [True]
    assert _commands(gui) and "__spurdynRender(1,3,0.5)" in _commands(gui)[-1]
    assert toggle.visible is True
    assert "software 3D rendering detected (swiftshader): the gears animate at a few frames/s, lower resolution" \
        in gui.markdowns[0].content
    report.user_sets(f"r1|{SWIFT}|1|1|3.9", client)  # the page applied it: nothing more is sent
    n = len(_commands(gui))
    report.user_sets(f"r1|{SWIFT}|1|1|3.1", client)
    assert len(_commands(gui)) == n and modes.state(7)["applied"]
    assert "the gears animate at 3 frames/s, lower resolution" in gui.markdowns[0].content  # the page's count
    for reported, says in (("0.6", "about 1 frame/s"), ("1.2", "about 1 frame/s"), ("0.2", "a few frames/s")):
        report.user_sets(f"r1|{SWIFT}|1|1|{reported}", client)  # never "0 frames/s" nor "1 frames/s"
        assert f"the gears animate at {says}, lower resolution" in gui.markdowns[0].content
    toggle.user_sets(False, client)  # the user's override wins over the detection from now on
    assert modes.state(7)["cheap"] is False and changes == [True, False]
    assert "__spurdynRender(0," in _commands(gui)[-1] and "cheap mode off" in gui.markdowns[0].content
    report.user_sets(f"r1|{SWIFT}|1|0|2.0", client)
    assert modes.state(7)["cheap"] is False
    report.user_sets("r1|<b>|1|1|1e9", client)  # hostile (the firewall drops it first): counted, ignored
    assert modes.refused == 1 and modes.state(7)["renderer"] == SWIFT


def test_a_gpu_renderer_keeps_the_full_mode_and_sees_no_note():
    modes, gui = RenderModes(), FakeGui()
    client = SimpleNamespace(client_id=3)
    modes.attach(client, gui)
    gui.input(REPORT_LABEL).user_sets(f"r1|{GPU}|1|0|60.0", client)
    assert modes.state(3)["cheap"] is False and gui.input(CHEAP_LABEL).visible is False
    assert gui.markdowns[0].content == ""
    assert "__spurdynRender(0," in _commands(gui)[-1]


def test_a_page_whose_viewer_was_not_found_is_told_so():
    modes, gui = RenderModes(), FakeGui()
    client = SimpleNamespace(client_id=4)
    modes.attach(client, gui)
    gui.input(REPORT_LABEL).user_sets("r1|llvmpipe (LLVM 15.0.6, 256 bits)|0|0|0.0", client)
    assert "could not be switched" in gui.markdowns[0].content and "Animate 3D" in gui.markdowns[0].content


def test_over_the_wire_the_firewall_admits_only_well_formed_reports():
    import bench_load
    import viser_client as vc

    from dashboard.app import serve

    d = serve(port=bench_load.free_port(), animation=False)
    loop = vc.Loop()
    try:
        (c,) = vc.connect_many(loop, f"http://127.0.0.1:{d.port}/", 1)
        assert loop.wait(lambda: c.has(REPORT_LABEL), 60)
        uuid = c.find(REPORT_LABEL).uuid
        for bad in ("r1|" + "x" * 150 + "|1|1|1.0", "r1|<script>|1|1|1.0|x", 12.5, None, ["r1"], "r1|a|1|1|NaN"):
            loop.run(c.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": bad}}))
        time.sleep(1.0)
        assert d.firewall.dropped.get("GuiUpdateMessage refused", 0) >= 6
        assert d.render_modes.refused == 0  # none of them reached the server's handler
        cid = next(iter(d.render_modes.browsers))
        assert d.render_modes.state(cid)["renderer"] is None
        loop.run(c.set_value(uuid, f"r1|{SWIFT}|0|0|0.0"))
        assert loop.wait(lambda: (d.render_modes.state(cid) or {}).get("cheap") is True, 10)
        assert loop.wait(lambda: "software 3D rendering detected" in c.all_text(), 10)
    finally:
        loop.close()
        time.sleep(0.5)
        d.close()
