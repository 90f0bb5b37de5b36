"""The lecture hall in real browsers (headless Chromium via Playwright, /usr/bin/chromium, animation off):
presentation mode at 1280×720, viewers following the presenter, the phone layout."""
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load  # noqa: E402

pytestmark = [pytest.mark.browser]
if not Path(bench_load.CHROMIUM).exists():
    pytest.skip("needs /usr/bin/chromium", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api")
PLOT_PATH = ".js-plotly-plot .scatterlayer path.js-line"

# Every tick label of every plot (hidden tabs included: they stay mounted), with its rendered font size.
TICKS_JS = """() => Array.from(document.querySelectorAll('.js-plotly-plot')).map((p) => ({
    title: p.querySelector('.gtitle')?.textContent || '',
    sizes: Array.from(p.querySelectorAll('g[class$="tick"] text, g[class$="tick2"] text'))
        .map((t) => parseFloat(getComputedStyle(t).fontSize)) }))"""
# Whether an element is on screen and not covered or scrolled away: the topmost element at its centre is it.
SEEN_JS = """(el) => { const r = el.getBoundingClientRect();
    if (r.width <= 0 || r.bottom > innerHeight || r.right > innerWidth || r.top < 0 || r.left < 0) return false;
    const top = document.elementFromPoint(r.x + r.width / 2, r.y + r.height / 2);
    return top !== null && (el === top || el.contains(top) || top.contains(el)); }"""


@pytest.fixture(scope="module")
def pw():
    with sync_api.sync_playwright() as p:
        ctxs = []

        def open_page(url, width=1280, height=720, **kw):
            ctx = p.chromium.launch_persistent_context(tempfile.mkdtemp(prefix="spurdyn-lec-"),
                                                       executable_path=bench_load.CHROMIUM, headless=True,
                                                       args=bench_load.BROWSER_ARGS,
                                                       viewport={"width": width, "height": height}, **kw)
            ctxs.append(ctx)
            page = ctx.pages[0]
            page.set_default_timeout(120_000)
            page.goto(url)
            page.wait_for_function("() => document.body.innerText.includes('sweep done')", timeout=240_000)
            page.wait_for_function(f"() => (document.querySelector('{PLOT_PATH}')?.getAttribute('d') || '')"
                                   ".length > 100")
            return page
        yield open_page
        for ctx in ctxs:
            ctx.close()


def _field(page, label):
    """The input row's element of a viser widget by its label."""
    uuid = page.locator("label", has_text=label).first.get_attribute("for")
    return page.locator(f'[id="{uuid}"]')


def _tick_sizes(page):
    return page.evaluate(TICKS_JS)


@pytest.mark.timeout(400)
def test_presentation_mode_at_1280x720(pw):
    server = bench_load.Server("--no-animation", "--present")
    try:
        page = pw(server.url)
        page.wait_for_timeout(1500)  # the layout commands and the restyled figures have landed
        seen = {}
        for tab in ("Phase portrait", "Spectrum", "Bifurcation", "Time history", "Amplitude–frequency"):
            page.get_by_role("tab", name=tab, exact=True).click()  # a panel mounts its open tab only
            page.wait_for_function("(t) => Array.from(document.querySelectorAll('.js-plotly-plot .gtitle'))"
                                   ".some((g) => g.textContent.startsWith(t.split('–')[0]))", arg=tab)
            for plot in _tick_sizes(page):
                seen[plot["title"]] = plot["sizes"]
        assert len(seen) == 5, list(seen)
        for title, sizes in seen.items():
            assert sizes, f"no tick labels in {title!r}"
            assert min(sizes) >= 16, (title, sizes)
        # the speed picker under the amplitude–frequency diagram, on screen without scrolling
        for label in ("Speed from diagram Ω", "Notable speeds"):
            assert _field(page, label).evaluate(SEEN_JS), label
        go = page.get_by_role("button", name="Go to this speed").first
        assert go.evaluate(SEEN_JS)
        # two plots and the gears on screen: the time history and the diagram whole, the 3D view between
        boxes = page.evaluate("""() => Array.from(document.querySelectorAll('.js-plotly-plot'))
            .filter((p) => p.offsetParent !== null).map((p) => { const r = p.getBoundingClientRect();
              return [r.left, r.top, r.right, r.bottom]; })""")
        assert len(boxes) == 2
        for left, top, right, bottom in boxes:
            assert 0 <= left and right <= 1280 and 0 <= top and bottom <= 720, boxes
        canvas = page.locator("canvas").first.bounding_box()
        assert canvas["width"] >= 300
        assert all(canvas["x"] + canvas["width"] <= b[0] + 1 or canvas["x"] >= b[2] - 1 for b in boxes)
        page.screenshot(path=str(Path(tempfile.gettempdir()) / "spurdyn-present-1280x720.png"))
        # the toggle brings the screen style back (and the check above can fail)
        _field(page, "Presentation mode").click()
        page.wait_for_function("() => parseFloat(getComputedStyle(document.querySelector("
                               "'.js-plotly-plot .xtick text')).fontSize) < 16", timeout=30_000)
    finally:
        server.stop()
