"""Issue 12 in a real browser (Chromium via Playwright): contact shaded on z̄, the start-from choice at Ω = 1.7,
the explicit error source, and the status and input feedback. Screenshots of each view go to docs/img/ with
SPURDYN_SCREENSHOTS=1 (1280×720 and 1600×1000)."""
import os
import time
from pathlib import Path

import pytest

from test_dashboard_browser import (CHROMIUM, ROOT, browser, close_notices, server, slider, status,  # noqa: F401
                                    wait_status)

pytestmark = [pytest.mark.browser, pytest.mark.timeout(420)]
SHOTS = os.environ.get("SPURDYN_SCREENSHOTS") == "1"


def shot(page, tmp_path_factory, name: str) -> None:
    close_notices(page)
    out = ROOT / "docs" / "img" if SHOTS else tmp_path_factory.mktemp("shots")
    page.screenshot(path=str(Path(out) / name))


def plot_js(title_start: str) -> str:
    """The graph div of the plot whose title starts so (viser keeps every tab's plot mounted)."""
    return ("[...document.querySelectorAll('.js-plotly-plot')].find(g => ((g.layout || {}).title || {}).text"
            f"?.startsWith('{title_start}')) || {{layout: {{title: {{text: ''}}, shapes: []}}, data: []}}")


def pick(page, label: str, option: str) -> None:
    page.locator("label", has_text=label).first.click()
    page.get_by_role("option", name=option).click()


def test_contact_loss_is_shaded_on_z_as_the_solver_counts_it(server, browser, tmp_path_factory):
    from dashboard.case_library import CaseLibrary
    from dashboard.jobs import PointRequest, point

    url, _ = server
    page = browser(url, width=1280, height=720)
    wait_status(page, "Ω = 1.000")
    g = plot_js("Time history")
    page.wait_for_function(f"() => ({g}).layout.shapes.some(s => s.name === 'contact lost')")
    got = page.evaluate(f"""() => {{
        const g = {g};
        const xs = Array.from(g._fullData[0].x), lo = Math.min(...xs), hi = Math.max(...xs);
        const lost = g.layout.shapes.filter(s => s.name === 'contact lost');  // one path: a rectangle a span
        const span = (path) => {{ const x = Array.from(path.matchAll(/(-?[0-9.]+(?:e[-+]?[0-9]+)?),/g), (m) =>
            parseFloat(m[1])); let t = 0; for (let i = 0; i + 3 < x.length; i += 4) t += x[i + 1] - x[i]; return t; }};
        return {{frac: lost.reduce((a, s) => a + span(s.path), 0) / (hi - lo), name: g.data[0].name,
                 readout: document.body.innerText.includes('contact lost 32 % of the time · no backside impact')}};
    }}""")
    solver = point(PointRequest(CaseLibrary().load("cnh-28-43"), 1.0)).response
    assert got["name"].startswith("z̄")
    assert abs(got["frac"] - solver.contact_fraction[1]) < 0.01, (got, solver.contact_fraction)
    assert got["readout"]
    shot(page, tmp_path_factory, "views-time-history-1280.png")


def test_start_from_changes_the_orbit_at_1_7(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1600, height=1000)
    root, box = slider(page, "Speed Ω")
    box.fill("1.7")
    box.press("Enter")
    wait_status(page, "Ω = 1.700")
    wait_status(page, "sweep done", 180_000)
    phase = plot_js("Phase portrait")
    page.get_by_role("tab", name="Phase portrait").click()
    page.wait_for_function(f"() => ({phase}).layout.title.text.includes('period 2T')")
    page.wait_for_function("() => document.body.innerText.includes('another attractor than the swept branches')")
    shot(page, tmp_path_factory, "views-attractor-rest-1600.png")
    pick(page, "Start from", "forward branch")
    page.wait_for_function(f"() => ({phase}).layout.title.text.includes('period 1T')", timeout=60_000)
    assert "started from the forward branch" in page.evaluate("() => document.body.textContent")
    af = plot_js("Amplitude–frequency")
    stars = page.evaluate(f"() => ({af}).data.filter(t => t.name.startsWith('point solve')).length")
    assert stars == 1
    shot(page, tmp_path_factory, "views-attractor-forward-1600.png")
    pick(page, "Start from", "rest")
    page.wait_for_function(f"() => ({phase}).layout.title.text.includes('period 2T')", timeout=60_000)


def test_error_source_is_explicit_and_the_table_disables_the_tolerance(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1280, height=720)
    root, box = slider(page, "Involute tolerance (µm)")
    assert root.locator(".mantine-Slider-trackContainer").get_attribute("data-disabled") == "true"
    # viser 1.1.1 leaves the slider's number box enabled: a typed tolerance is put back and refused at the field
    box.fill("29.7")
    box.press("Enter")
    wait_status(page, "Refused: Involute tolerance (µm) the paper's error table is fixed")
    page.wait_for_function("(u) => document.getElementById(u).parentElement.querySelector('input.mantine-NumberInput-input')"
                           ".value === '8'", arg=root.get_attribute("id"))
    page.wait_for_function("() => document.body.innerText.includes('Composite error rms')")
    shot(page, tmp_path_factory, "views-error-source-table-1280.png")
    pick(page, "Error source", "generated from tolerance (seed)")
    page.wait_for_function("() => document.body.innerText.includes('Errors generated from the K-chart')")
    assert root.locator(".mantine-Slider-trackContainer").get_attribute("data-disabled") is None
    pick(page, "Error source", "paper table")
    page.wait_for_function("() => document.body.innerText.includes(\"the paper's published table\")")


def test_status_and_input_feedback(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1600, height=1000)
    assert page.title() == "spurdyn"
    wait_status(page, "Plots: updated in")
    assert "ms" not in status(page).split() and "⛔" not in status(page)
    controls_y = slider(page, "Torque (N m)")[0].bounding_box()["y"]
    root, box = slider(page, "Torque (N m)")
    box.fill("-5")
    box.press("Enter")
    wait_status(page, "Refused: Torque (N m) must be >= 1")
    thumb = root.locator('[role="slider"]')
    page.wait_for_function("(u) => document.getElementById(u).querySelector('[role=slider]')"
                           ".getAttribute('aria-valuenow') === '470'", arg=root.get_attribute("id"))
    assert box.input_value() == "470"
    outline = page.evaluate("(u) => getComputedStyle(document.getElementById(u)).outlineStyle", root.get_attribute("id"))
    assert outline == "solid"
    assert abs(slider(page, "Torque (N m)")[0].bounding_box()["y"] - controls_y) < 1.0  # nothing moved
    shot(page, tmp_path_factory, "views-refused-1600.png")
    # arrow keys on a focused slider move the slider, not the 3D camera
    canvas = page.locator("canvas").first
    before = canvas.screenshot()
    zid = slider(page, "Damping ratio ζ")[0].get_attribute("id")
    page.locator(f'[id="{zid}"] [role="slider"]').focus()
    for _ in range(3):
        page.keyboard.press("ArrowRight")
        time.sleep(0.3)
    time.sleep(1.0)
    assert canvas.screenshot() == before, "the 3D camera moved"
    assert page.get_by_role("button", name="Reset 3D view").is_visible()
