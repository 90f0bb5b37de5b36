"""Keeping and sharing the state in real browsers (headless Chromium via Playwright, animation off, private mode):

* a page changes torque and speed, reloads, and gets the same values back without typing anything (its key is in
  the page's localStorage);
* a setting saved under a name in one browser is listed in another browser (its own profile, so its own key and
  sandbox) and opens there with the same values;
* the new controls at 1280x720 (a screenshot, looked at).
"""
import sys
import tempfile
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load  # noqa: E402

pytestmark = [pytest.mark.browser, pytest.mark.slow]
if not Path(bench_load.CHROMIUM).exists():
    pytest.skip("needs /usr/bin/chromium", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api")


def _root(page, label):
    uuid = page.locator("label", has_text=label).first.get_attribute("for")
    return page.locator(f'[id="{uuid}"]')


def _type_into_slider(page, label, value: str) -> None:
    box = _root(page, label).locator("xpath=..").locator("input.mantine-NumberInput-input")
    box.fill(value)
    box.press("Enter")


def _wait_slider(page, label, value: str, timeout=90_000) -> None:
    page.wait_for_function("([l, v]) => { const x = [...document.querySelectorAll('label')].find(e => "
                           "e.textContent.includes(l)); const r = x && document.getElementById(x.getAttribute('for'));"
                           " const t = r && r.querySelector('[role=slider]'); return t && "
                           "t.getAttribute('aria-valuenow') === v; }", arg=[label, value], timeout=timeout)


def _text_input(page, label):
    uuid = page.locator("label", has_text=label).first.get_attribute("for")
    return page.locator(f'label[for="{uuid}"]').locator(
        "xpath=ancestor::div[contains(@class, 'mantine-Flex-root')][1]").locator("input")


@pytest.mark.timeout(420)
def test_a_private_page_survives_a_reload_and_a_named_setting_opens_in_another_browser(tmp_path):
    server = bench_load.Server("--no-animation", "--mode", "private")
    with sync_api.sync_playwright() as p:
        def context():
            return p.chromium.launch_persistent_context(
                tempfile.mkdtemp(prefix="spurdyn-keep-"), executable_path=bench_load.CHROMIUM, headless=True,
                args=bench_load.BROWSER_ARGS, viewport={"width": 1280, "height": 720})
        a_ctx, b_ctx = context(), context()
        try:
            page = a_ctx.pages[0]
            page.set_default_timeout(90_000)
            page.goto(server.url)
            page.locator("label", has_text="Torque (N m)").wait_for()
            _wait_slider(page, "Torque (N m)", "470")  # the preset's
            _type_into_slider(page, "Torque (N m)", "345")
            _type_into_slider(page, "Speed Ω", "1.234")
            _wait_slider(page, "Torque (N m)", "345")
            _wait_slider(page, "Speed Ω", "1.234")
            page.wait_for_function("() => document.body.innerText.includes('Ω = 1.234')")
            t0 = time.monotonic()
            page.reload()
            page.locator("label", has_text="Torque (N m)").wait_for()
            t1 = time.monotonic()
            _wait_slider(page, "Torque (N m)", "345")
            _wait_slider(page, "Speed Ω", "1.234")
            print(f"reload: controls shown after {t1 - t0:.2f} s, the kept values after {time.monotonic() - t0:.2f} s")
            page.get_by_text("this browser's session was restored after a reload").wait_for(state="attached")
            # a named setting, saved here ...
            page.get_by_text("Save and share", exact=True).click()  # the folder, collapsed at start
            _text_input(page, "Setting name").fill("lab 3: 345 N m")
            _text_input(page, "Setting name").press("Enter")
            page.get_by_role("button", name="Save setting").click()
            page.get_by_text("saved as 'lab 3: 345 N m'").wait_for()
            page.get_by_text("saved as 'lab 3: 345 N m'").scroll_into_view_if_needed()
            page.wait_for_timeout(500)
            page.screenshot(path=str(tmp_path / "keep-state-1280.png"))
            # ... opened in another browser (its own profile: its own sandbox, at the preset)
            other = b_ctx.pages[0]
            other.set_default_timeout(90_000)
            other.goto(server.url)
            other.locator("label", has_text="Torque (N m)").wait_for()
            _wait_slider(other, "Torque (N m)", "470")
            other.get_by_text("Save and share", exact=True).click()
            other.locator("label", has_text="Saved settings").first.click()
            other.get_by_role("option", name="lab 3: 345 N m").click()
            other.get_by_role("button", name="Open", exact=True).click()
            _wait_slider(other, "Torque (N m)", "345")
            _wait_slider(other, "Speed Ω", "1.234")
            other.get_by_text("opened 'lab 3: 345 N m'").wait_for()
            other.screenshot(path=str(tmp_path / "keep-state-opened-1280.png"))
            other.set_viewport_size({"width": 1600, "height": 1000})
            other.get_by_text("opened 'lab 3: 345 N m'").scroll_into_view_if_needed()
            other.wait_for_timeout(500)
            other.screenshot(path=str(tmp_path / "keep-state-opened-1600.png"))
            assert not server.log_errors(), server.log_errors()
        finally:
            a_ctx.close()
            b_ctx.close()
            server.stop()
            print("screenshots:", tmp_path)
