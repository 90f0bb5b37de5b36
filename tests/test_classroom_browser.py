"""Classroom features in real browsers (headless Chromium via Playwright, /usr/bin/chromium, animation off).

* shared mode with a key: the viewer's page shows the controls disabled; the presenter types the key into a masked
  box, clicks Unlock, and only the presenter's page gets the controls enabled;
* a server killed and restarted with ``--state-file`` while a page is open: the page reconnects by itself and shows
  the state the presenter left.
"""
import signal
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load  # noqa: E402
from browser_pages import input_of, open_page as open_browser_page  # noqa: E402

pytestmark = [pytest.mark.browser]
if not Path(bench_load.CHROMIUM).exists():
    pytest.skip("needs /usr/bin/chromium", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api")
KEY = "brws-key4-test"
PLOT_PATH = ".js-plotly-plot .scatterlayer path.js-line"


@pytest.fixture(scope="module")
def pw():
    with sync_api.sync_playwright() as p:
        ctxs = []

        def open_page(url):
            ctx, page = open_browser_page(p, url, width=1400, height=900, prefix="spurdyn-cls-")
            ctxs.append(ctx)
            page.locator("label", has_text="Torque (N m)").wait_for()
            return page
        yield open_page
        for ctx in ctxs:
            ctx.close()


def _torque_box(page):
    slider = input_of(page, "Torque (N m)")
    return slider.locator("xpath=..").locator("input.mantine-NumberInput-input")


def _torque_disabled(page) -> bool:
    """The slider's thumb reports aria-disabled. (viser 1.1.1 leaves a disabled slider's number box editable:
    what a viewer types there is refused by the server-side guard and the box snaps back.)"""
    return input_of(page, "Torque (N m)").locator('[role="slider"]').get_attribute("aria-disabled") == "true"


@pytest.mark.timeout(300)
def test_viewer_disabled_presenter_unlocks(pw):
    server = bench_load.Server("--no-animation", "--mode", "shared", env={"SPURDYN_PRESENTER_KEY": KEY})
    try:
        viewer, presenter = pw(server.url), pw(server.url)
        for page in (viewer, presenter):
            assert _torque_disabled(page)
        vb = _torque_box(viewer)  # a viewer types into the (still editable) number box: refused, snapped back
        vb.fill("123")
        vb.press("Enter")
        viewer.wait_for_function(f"""() => {{ const r = document.getElementById({input_of(viewer, "Torque (N m)")
                                  .get_attribute("id")!r}); return r.parentElement
                                  .querySelector('input.mantine-NumberInput-input').value !== '123'; }}""",
                                 timeout=30_000)
        # a wrong key: the viewer's line says so in plain words (a ⛔ glyph rendered as a box without an emoji font)
        viewer.get_by_text("Presenter?", exact=True).click()  # viewers see the key box collapsed behind it
        vkey = viewer.locator(f'label[for="{viewer.locator("label", has_text="Presenter key").first.get_attribute("for")}"]'
                              ).locator("xpath=ancestor::div[contains(@class, 'mantine-Flex-root')][1]").locator("input")
        vkey.fill("not the key")
        viewer.get_by_role("button", name="Unlock").click()
        viewer.get_by_text("Not accepted: wrong key").wait_for()
        assert "⛔" not in viewer.evaluate("() => document.body.innerText")
        presenter.get_by_text("Presenter?", exact=True).click()  # viewers see the key box collapsed behind it
        uuid = presenter.locator("label", has_text="Presenter key").first.get_attribute("for")
        box = presenter.locator(f'label[for="{uuid}"]').locator(
            "xpath=ancestor::div[contains(@class, 'mantine-Flex-root')][1]").locator("input")
        box.fill(KEY)
        # The characters are masked on screen (viser has no password input; a CSS rule masks this one box).
        assert box.evaluate("el => getComputedStyle(el).webkitTextSecurity") == "disc"
        presenter.get_by_role("button", name="Unlock").click()
        presenter.get_by_text("You have control").wait_for()
        presenter.wait_for_function(f"""() => document.getElementById({input_of(presenter, "Torque (N m)")
                                     .get_attribute("id")!r}).querySelector('[role="slider"]')
                                     .getAttribute('aria-disabled') !== 'true'""")
        presenter.locator("label", has_text="Presenter key").first.wait_for(state="hidden")
        assert _torque_disabled(viewer)  # the viewer is still locked out
        for page in (viewer, presenter):
            assert KEY not in page.content()
        before = viewer.locator(PLOT_PATH).first.get_attribute("d")
        tb = _torque_box(presenter)
        tb.fill("250")
        tb.press("Enter")
        viewer.wait_for_function(f"(b) => document.querySelector({PLOT_PATH!r}).getAttribute('d') !== b",
                                 arg=before, timeout=90_000)
        assert KEY not in server.log_text()
    finally:
        server.stop()


@pytest.mark.slow  # 30-35 s (CI runs it; the default suite reached 9 min 52 s in a fresh clone)
@pytest.mark.timeout(400)
def test_page_reconnects_after_server_restart_and_shows_saved_state(pw, tmp_path):
    state = tmp_path / "room.json"
    port = bench_load.free_port()
    server = bench_load.Server("--no-animation", "--state-file", str(state), port=port)
    try:
        page = pw(server.url)
        box = _torque_box(page)
        box.fill("345")
        box.press("Enter")
        page.wait_for_timeout(1500)
        assert "345" in state.read_text()
        server.proc.send_signal(signal.SIGKILL)
        server.proc.wait(10)
        server = bench_load.Server("--no-animation", "--state-file", str(state), port=port)
        # The page reconnects on its own and receives the restored state.
        page.wait_for_function("() => { const l = [...document.querySelectorAll('label')].find(x => "
                               "x.textContent.includes('Torque (N m)')); if (!l) return false; "
                               "const r = document.getElementById(l.getAttribute('for')); "
                               "const i = r && r.parentElement.querySelector('input.mantine-NumberInput-input'); "
                               "return i && i.value === '345'; }", timeout=120_000)
    finally:
        server.stop()
