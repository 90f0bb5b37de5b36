"""Headless Chromium renders WebGL in software (SwiftShader): its page reports that, the server puts it in the cheap
3D mode and says so in the page; the user's override switches it back. Read from the DOM and the server's state
(never a timing). Animation on (the default). Screenshots at 1280x720 and 1600x1000 go to pytest's tmp dir, or to
docs/img/ with SPURDYN_SCREENSHOTS=1."""
import os
import sys
import time
from pathlib import Path

import pytest

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.timeout(420)]  # slow: 13 s, CI runs it
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests"))

from browser_pages import CHROMIUM, PLOT_PATH, input_of, open_page  # noqa: E402

if not Path(CHROMIUM).exists():
    pytest.skip("needs /usr/bin/chromium", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api")

from dashboard.render_mode import CHEAP_DPR, CHEAP_LABEL, QUIET_INPUT_MS  # noqa: E402

# the page's own record of the mode, and the 3D canvas's drawing buffer against its CSS width (the resolution)
PAGE_STATE = """() => { const s = window.__spurdynRenderState || {}; const c = document.querySelector('canvas[data-engine]');
    return {cheap: !!s.cheap, hooked: !!s.hooked, renderer: s.renderer || '', fps: s.fps || 0,
            ratio: c && c.clientWidth ? c.width / c.clientWidth : 0}; }"""


# At pointerdown on the speed slider (after the page script's own listener): the 3D frames drawn so far; when the
# time history's line changes: the frames drawn by then and the ms since pointerdown
QUIET_ARM = """(plot) => { const S = window.__spurdynRenderState; window.__quiet = null;
    const d0 = document.querySelector(plot).getAttribute('d');
    document.addEventListener('pointerdown', () => {
        const t0 = performance.now(), n0 = S.drawn;
        const obs = new MutationObserver(() => { const q = document.querySelector(plot);
            if (q && q.getAttribute('d') !== d0) { obs.disconnect();
                window.__quiet = {before: n0, after: S.drawn, ms: performance.now() - t0}; } });
        obs.observe(document.body, {subtree: true, attributes: true, childList: true}); },
        {capture: true, once: true}); }"""


def _wait(predicate, timeout_s=60.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.25)
    return predicate()


@pytest.fixture(scope="module")
def dash():
    import bench_load

    from dashboard.app import serve

    d = serve(port=bench_load.free_port())  # the animation on
    yield d, f"http://127.0.0.1:{d.port}/"
    time.sleep(0.5)
    d.close()


def test_a_software_renderer_is_put_in_the_cheap_mode_and_may_leave_it(dash, tmp_path_factory):
    d, url = dash
    out = Path(ROOT / "docs" / "img") if os.environ.get("SPURDYN_SCREENSHOTS") == "1" else \
        tmp_path_factory.mktemp("render-mode")
    with sync_api.sync_playwright() as p:
        ctx, page = open_page(p, url, width=1280, height=720, timeout_ms=120_000, prefix="spurdyn-render-")
        try:
            page.wait_for_function(f"() => (document.querySelector('{PLOT_PATH}')?.getAttribute('d') || '')"
                                   ".length > 100", timeout=240_000)
            note = page.get_by_text("software 3D rendering detected (swiftshader): the gears animate at")
            note.wait_for(timeout=60_000)
            assert note.is_visible()
            state = _wait(lambda: page.evaluate(PAGE_STATE)["cheap"] and page.evaluate(PAGE_STATE))
            assert state["hooked"] and "SwiftShader" in state["renderer"]
            assert state["ratio"] == pytest.approx(CHEAP_DPR, abs=0.05)  # viser's fixedDpr took the lower value
            (cid,) = list(d.render_modes.browsers)
            server = _wait(lambda: d.render_modes.state(cid)["applied"] and d.render_modes.state(cid))
            assert server["software"] and server["cheap"] and server["applied"]
            page.screenshot(path=str(out / "render-mode-1280x720.png"))

            # no 3D frame is drawn while the answer to a slider release is on its way, and the gears go on after
            assert _wait(lambda: page.evaluate("() => window.__spurdynRenderState.drawn") > 0, 30)
            page.evaluate(QUIET_ARM, PLOT_PATH)
            track = input_of(page, "Speed Ω")
            bb = track.bounding_box()
            page.mouse.click(bb["x"] + 0.8 * bb["width"], bb["y"] + bb["height"] / 2)
            quiet = _wait(lambda: page.evaluate("() => window.__quiet"), 60)
            assert quiet, "the time history did not change after the click"
            if quiet["ms"] < QUIET_INPUT_MS:  # a slower answer (a loaded machine) outlasts the input's spell
                assert quiet["after"] == quiet["before"], quiet
            assert _wait(lambda: page.evaluate("() => window.__spurdynRenderState.drawn") > quiet["after"], 30)
            page.set_viewport_size({"width": 1600, "height": 1000})
            time.sleep(1.5)
            page.screenshot(path=str(out / "render-mode-1600x1000.png"))

            page.locator("label", has_text=CHEAP_LABEL).first.click()  # the user's override
            assert _wait(lambda: not d.render_modes.state(cid)["cheap"], 30)
            off = _wait(lambda: (not page.evaluate(PAGE_STATE)["cheap"]) and page.evaluate(PAGE_STATE), 30)
            assert off and off["ratio"] >= 0.7  # viser's own adaptive resolution (0.75-1 x the device's) again
            assert page.get_by_text("cheap mode off").is_visible()
            assert _wait(lambda: not d.render_modes.state(cid)["applied"], 30)
        finally:
            ctx.close()
