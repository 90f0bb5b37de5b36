"""The design review in a real browser (headless Chromium, Playwright) against a server in a subprocess.

A TOML uploaded through the page replaces the pair (stiffness plot and 3D labels change) and a bad one is refused
with the field named; pin a baseline, change the tip relief in the gear form: the ghost and the key-numbers
difference appear; the review report downloads, contains the inputs table and renders with the network off.
Screenshots at 1280×720 and 1600×1000 go to pytest's tmp dir (docs/img/ with SPURDYN_SCREENSHOTS=1).
"""
import os
import time
from pathlib import Path

import pytest

from solver.case_io import load_case
from test_dashboard_browser import (ROOT, browser, close_notices, png_pixels, server, settle,  # noqa: F401
                                    status, wait_status)

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.timeout(400)]  # slow: keeps the default suite < 10 min

SHOTS = {"review-form.png", "review-baseline.png", "review-stiffness.png", "review-report.png"}


def shot(tmp_path_factory, name: str) -> str:
    if os.environ.get("SPURDYN_SCREENSHOTS") == "1" and name in SHOTS:
        (ROOT / "docs" / "img").mkdir(parents=True, exist_ok=True)
        return str(ROOT / "docs" / "img" / name)
    return str(tmp_path_factory.mktemp("review") / name)


def shots(page, tmp_path_factory, name: str) -> None:
    """``name``.png at 1600×1000 and ``name``-1280.png at 1280×720; the page is left at 1600×1000."""
    page.screenshot(path=shot(tmp_path_factory, f"{name}.png"))
    page.set_viewport_size({"width": 1280, "height": 720})
    time.sleep(1.0)
    page.screenshot(path=shot(tmp_path_factory, f"{name}-1280.png"))
    page.set_viewport_size({"width": 1600, "height": 1000})


def titles(page) -> list[str]:
    return page.evaluate("() => [...document.querySelectorAll('.js-plotly-plot .gtitle')].map(e => e.textContent)")


def open_folder(page, name: str) -> None:
    page.get_by_text(name, exact=True).first.click()
    time.sleep(0.5)


def upload(page, name: str, text: str) -> None:
    page.locator("input[type=file]").first.set_input_files(
        files=[{"name": name, "mimeType": "application/toml", "buffer": text.encode()}])


def number_box(page, label: str, index: int = 0):
    uuid = page.locator("label", has_text=label).nth(index).get_attribute("for")
    return page.locator(f'[id="{uuid}"]')


def test_upload_replaces_the_pair_and_a_bad_file_is_refused_with_its_field(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1600, height=1000)
    page.get_by_text("Stiffness / STE", exact=True).click()
    page.wait_for_function("() => [...document.querySelectorAll('.js-plotly-plot .gtitle')]"
                           ".some(e => e.textContent.includes('ε_α = 1.286'))")
    open_folder(page, "Gear data (drawing)")
    close_notices(page)
    page.screenshot(path=shot(tmp_path_factory, "review-form.png"))
    canvas_before = png_pixels(page.locator("canvas").first.screenshot())
    other = load_case("kb-50-50-linear")
    upload(page, "kb.toml", other.to_toml())
    page.wait_for_function("() => [...document.querySelectorAll('.js-plotly-plot .gtitle')]"
                           ".some(e => e.textContent.includes('ε_α = 1.755'))", timeout=120_000)
    page.wait_for_function("() => document.body.innerText.includes('z = 50/50')")  # the pair's info line
    assert number_box(page, "Teeth z").input_value() == "50"
    time.sleep(2.0)  # the 3D gears are rebuilt (50/50 teeth instead of 28/43): the canvas shows other pixels
    canvas_after = png_pixels(page.locator("canvas").first.screenshot())
    assert canvas_after.shape == canvas_before.shape
    changed = (abs(canvas_after.astype(int) - canvas_before.astype(int)).sum(axis=-1) > 30).mean()
    assert changed > 0.02, f"only {changed:.1%} of the 3D view changed"
    close_notices(page)
    shots(page, tmp_path_factory, "review-stiffness")

    bad = other.to_toml().replace("module_m = 0.003", "module_m = 3.0")
    upload(page, "bad.toml", bad)
    wait_status(page, "upload refused, nothing changed")
    assert "pinion.module_m must be <= 0.1 m" in status(page)
    assert any("ε_α = 1.755" in t for t in titles(page))  # the pair stays
    # the reason is written under the field's row (dashboard/panels/field_marks.py: the row's ::after)
    assert "pinion.module_m" in page.locator("label", has_text="Module m").first.evaluate(
        "e => getComputedStyle(e.closest('p').parentElement.parentElement.parentElement, '::after').content")


def test_baseline_ghost_key_numbers_and_the_report(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1600, height=1000)
    upload(page, "table1.toml", load_case("cnh-28-43").to_toml())  # the module's server is shared: a known pair
    page.wait_for_function("() => document.body.innerText.includes('z = 28/43')")
    page.wait_for_function("() => document.body.innerText.includes('sweep done')", timeout=120_000)
    settle(page)
    open_folder(page, "Design review")
    page.get_by_role("button", name="Pin as baseline").click()
    page.wait_for_function("() => document.body.innerText.includes('baseline: ')")
    open_folder(page, "Gear data (drawing)")
    open_folder(page, "Pinion")
    box = number_box(page, "Tip relief C_a (µm)", 0)
    box.fill("4")
    box.press("Enter")
    wait_status(page, "Plots: updated")
    page.wait_for_function("() => [...document.querySelectorAll('td')].some(td => /^[+-]\\d+\\.\\d %$/.test("
                           "td.textContent.trim()) && td.textContent.trim() !== '+0.0 %')", timeout=120_000)
    names = page.evaluate("() => [...document.querySelectorAll('.legendtext')].map(e => e.textContent)")
    assert "baseline: cnh-28-43, tip relief 16/18 µm, 470 N m (uploaded: table1.toml)" in names, names
    assert "now: cnh-28-43, tip relief 4/18 µm, 470 N m (edited in the browser)" in names
    settle(page)
    close_notices(page)
    shots(page, tmp_path_factory, "review-baseline")

    with page.expect_download(timeout=120_000) as dl:
        page.get_by_role("button", name="Review report (HTML)").click()
    path = Path(dl.value.path()).rename(Path(dl.value.path()).with_suffix(".html"))
    text = path.read_text()
    assert "<h2>Inputs</h2>" in text and "pinion.relief.tip_magnitude_m (µm)" in text
    assert "<h2>Key numbers</h2>" in text and "baseline: cnh-28-43" in text
    # offline: a page with the network off renders every figure from the inlined plotly.js
    ctx = page.context
    ctx.set_offline(True)
    try:
        report = ctx.new_page()
        report.goto(path.as_uri())
        report.wait_for_function("() => document.querySelectorAll('.js-plotly-plot .main-svg').length >= 6")
        report.screenshot(path=shot(tmp_path_factory, "review-report.png"))
        report.close()
    finally:
        ctx.set_offline(False)


def test_load_sharing_kchart_and_the_uploaded_pairs_name_in_the_page(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1600, height=1000)
    page.get_by_text("Stiffness / STE", exact=True).click()  # a plot is drawn once its tab is shown
    upload(page, "table1 heavy.toml", load_case("cnh-28-43").replace(torque_Nm=1500.0).to_toml())
    page.wait_for_function("() => [...document.querySelectorAll('.js-plotly-plot .gtitle')]"
                           ".some(e => e.textContent.includes('load sharing at 1500 N m'))", timeout=120_000)
    # the dropdown names the file, the torque box holds the file's 1500 N m (not the track's 1000)
    assert page.locator("label", has_text="Preset").first.evaluate(
        "e => document.getElementById(e.getAttribute('for')).value") == "uploaded: table1 heavy.toml"
    thumb = page.evaluate("""() => {
        const id = [...document.querySelectorAll('label')].find(l => l.textContent.includes('Torque (N m)')).htmlFor;
        let e = document.getElementById(id);
        while (e && !e.querySelector('[role=slider]')) e = e.parentElement;
        const t = e.querySelector('[role=slider]');
        return [t.getAttribute('aria-valuenow'), t.getAttribute('aria-valuemax')];
    }""")
    assert [float(v) for v in thumb] == [1500.0, 1500.0], thumb
    settle(page)
    close_notices(page)
    page.locator(".js-plotly-plot", has_text="load sharing at").first.scroll_into_view_if_needed()
    time.sleep(0.5)
    shots(page, tmp_path_factory, "review-load-sharing")
    page.get_by_text("K-chart", exact=True).click()
    page.wait_for_function("() => document.body.innerText.includes(\"No K-chart: this case uses the paper's error\")")
    page.locator("label", has_text="Error source").first.click()
    page.get_by_role("option", name="generated from tolerance (seed)").click()
    page.wait_for_function("() => [...document.querySelectorAll('.js-plotly-plot .gtitle')]"
                           ".some(e => e.textContent.includes('K-chart of the gear, seed'))", timeout=120_000)
    page.wait_for_function("() => document.body.innerText.includes('band (grey) = the tolerance')")
    settle(page)
    close_notices(page)
    shots(page, tmp_path_factory, "review-kchart")

    # the gear form's material: a named one writes E and ν, the pair is solved with them
    open_folder(page, "Gear data (drawing)")
    open_folder(page, "Gear")
    page.locator("label", has_text="Material").nth(1).click()
    page.get_by_role("option", name="grey cast iron (GJL)").click()
    page.wait_for_function("""() => {
        const l = [...document.querySelectorAll('label')].filter(l => l.textContent.includes("Young's modulus E"))[1];
        return document.getElementById(l.htmlFor).value === '126';
    }""")
    page.wait_for_function("() => document.body.innerText.includes('a disc of ρ = 7200 kg/m³')")
    page.locator("label", has_text="Root relief C_f").nth(1).scroll_into_view_if_needed()
    close_notices(page)
    shots(page, tmp_path_factory, "review-form-material")
