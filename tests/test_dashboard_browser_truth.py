"""What the dashboard shows must be true, checked in a real browser (Chromium via Playwright): an unbounded sweep is
named and kept out of the diagrams' range, the chaotic class and the λ₁ > 0 badge of a chaotic point, the dense
Poincaré section drawn on the phase portrait, "12.5" points refused at the field without covering the next row,
and the ω_mesh / ω_n axis title whole in the expanded plot. Screenshots go to docs/img/ with SPURDYN_SCREENSHOTS=1."""
import re
import time

import pytest

from test_dashboard_browser import browser, server, slider, status, wait_status  # noqa: F401
from test_dashboard_browser_views import pick, plot_js, shot

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.timeout(600)]  # slow: keeps the default suite < 10 min

# every finite y of the data traces (not the edge marks on the hidden axis y9) and the drawn y range
DATA_Y_JS = """(g) => {
    const ys = [];
    g._fullData.forEach(t => { if (t.yaxis !== 'y9' && t.y) Array.from(t.y).forEach(v => {
        if (v !== null && Number.isFinite(v)) ys.push(v); }); });
    const marks = g._fullData.filter(t => t.yaxis === 'y9').map(t => ({name: t.name, x: Array.from(t.x)}));
    // each annotation's lines are tspans: joined with spaces, as they read
    const text = [...g.querySelectorAll('.annotation-text')].map(e => [...e.querySelectorAll('tspan.line')]
        .map(l => l.textContent).join(' ') || e.textContent).join(' | ');
    return {range: g._fullLayout.yaxis.range, lo: Math.min(...ys), hi: Math.max(...ys), marks, text};
}"""


def _plot(page, title_start: str):
    return page.evaluate_handle(f"() => {plot_js(title_start)}")


def _sweep_settings(page, start: float, stop: float, points) -> None:
    page.get_by_text("Sweep (amplitude–frequency)", exact=True).click()
    for label, value in (("From Ω", start), ("To Ω", stop), ("Points", points)):
        uid = page.locator("label", has_text=label).first.get_attribute("for")
        page.locator(f'[id="{uid}"]').fill(str(value))
    page.get_by_role("button", name="Apply sweep settings").click()


def test_unbounded_sweep_is_named_and_kept_out_of_the_range(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1280, height=720)
    pick(page, "Preset", "cnh-28-43-unmodified")
    wait_status(page, "T = 470 N m")
    wait_status(page, "sweep done", 240_000)
    page.wait_for_function(f"() => ({plot_js('Amplitude–frequency')}).layout.annotations"
                           ".some(a => a.text.includes('grows without bound'))")
    shot(page, tmp_path_factory, "views-unbounded-1280.png")
    page.get_by_role("tab", name="Bifurcation").click()
    page.wait_for_function(f"() => ({plot_js('Bifurcation')}).layout.annotations"
                           ".some(a => a.text.includes('grows without bound'))")
    for title in ("Amplitude–frequency", "Bifurcation"):
        got = page.evaluate(DATA_Y_JS, _plot(page, title))
        lo, hi = got["range"]
        # a physical range: the diverging forward branch climbed to 26 × 2b and 7e15 before
        assert -3.0 < lo and hi < 3.0, (title, got["range"])
        assert lo <= got["lo"] and got["hi"] <= hi, (title, got)  # every data point inside what is drawn
        marks = [m for m in got["marks"] if m["name"].endswith(": unbounded")]
        assert marks and all(0.84 < x < 1.1 for m in marks for x in m["x"]), (title, got["marks"])
        # named on the page in plain words, with the speed range
        m = re.search(r"Ω (\d\.\d{3})(?:–(\d\.\d{3}))?: the response grows without bound \(parametric instability "
                      r"of the mesh stiffness\): outside the model's validity", got["text"])
        assert m and 0.84 < float(m.group(1)) < 1.1, (title, got["text"])
    # the data at the unstable speeds are gaps, not points: no line of that run passes through them
    at = page.evaluate("""(g) => g._fullData.filter(m => m.yaxis === 'y9').map(m => {
        const run = m.name.split(': ')[0], xs = Array.from(m.x);
        const lines = g._fullData.filter(t => t.yaxis !== 'y9' && t.name === run + ' (max, min)');
        return [run, lines.length, lines.reduce((n, t) => n + Array.from(t.x).filter((x, i) =>
            xs.some(u => Math.abs(u - x) < 1e-6) && t.y[i] !== null && Number.isFinite(t.y[i])).length, 0)];
    })""", _plot(page, "Amplitude–frequency"))
    assert at and all(lines > 0 and n == 0 for _, lines, n in at), at
    shot(page, tmp_path_factory, "views-unbounded-bifurcation-1280.png")


def test_chaotic_class_badge_and_dense_section(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1600, height=1000)
    pick(page, "Preset", "cnh-28-43-chaos")
    wait_status(page, "T = 30 N m")
    # a narrow sweep over the preset's chaotic band (1.20-1.31): the chaos analysis runs on its final pass
    _sweep_settings(page, 1.15, 1.35, 24)
    root, box = slider(page, "Speed Ω")
    box.fill("1.25")
    box.press("Enter")
    wait_status(page, "Ω = 1.250")
    wait_status(page, "sweep done", 300_000)
    page.get_by_role("tab", name="Bifurcation").click()
    bif = plot_js("Bifurcation")
    page.wait_for_function(f"() => ({bif}).data.some(t => t.name.includes('chaotic (λ₁ > 0)'))", timeout=60_000)
    chaotic = page.evaluate(f"() => ({bif}).data.filter(t => t.name.includes('chaotic (λ₁ > 0)'))"
                            f".map(t => Array.from(({bif})._fullData[({bif}).data.indexOf(t)].x))")
    xs = sorted({round(x, 4) for xs in chaotic for x in xs})
    assert xs and all(1.15 <= x <= 1.35 for x in xs), xs
    legend = page.evaluate(f"() => [...({bif}).querySelectorAll('.legendtext')].map(e => e.textContent)")
    assert any("chaotic (λ₁ > 0)" in t for t in legend), legend
    # the point at Ω = 1.25: the λ₁ > 0 badge on the phase portrait, shown as text in the plot
    page.get_by_role("tab", name="Phase portrait").click()
    phase = plot_js("Phase portrait")
    page.wait_for_function(f"() => ({phase}).layout.title.text.includes('Ω = 1.250')")
    badge = page.evaluate(f"() => [...({phase}).querySelectorAll('.annotation-text')].map(e => e.textContent)"
                          ".find(t => t.includes('λ₁')) || ''")
    m = re.match(r"chaotic: λ₁ = ([+-]\d\.\d{3}) /T, K = (-?\d\.\d\d)", badge)
    assert m and float(m.group(1)) > 0 and float(m.group(2)) > 0.5, badge
    shot(page, tmp_path_factory, "views-chaos-bifurcation-1600.png")
    # the dense section: a button, progress and result in the line under it, the points on the phase portrait
    page.get_by_role("button", name=re.compile("Dense Poincaré section")).click()
    page.wait_for_function(f"() => ({phase}).data.some(t => t.name.startsWith('dense Poincaré section'))",
                           timeout=120_000)
    n = page.evaluate(f"() => {{ const g = {phase}; const i = g.data.findIndex(t => t.name.startsWith('dense'));"
                      " return g._fullData[i].x.length; }")
    assert n == 5000
    assert page.get_by_text(re.compile(r"Poincaré section at Ω = 1\.250: 5000 points")).count() == 1
    time.sleep(0.5)
    shot(page, tmp_path_factory, "dashboard-chaos.png")  # the docs' "chaotic case" picture


def test_non_whole_points_refused_at_the_field_without_covering_the_next_row(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1280, height=720)
    wait_status(page, "sweep done", 240_000)
    page.get_by_text("Sweep (amplitude–frequency)", exact=True).click()
    uid = page.locator("label", has_text="Points").first.get_attribute("for")
    box = page.locator(f'[id="{uid}"]')
    rows_js = """(u) => { const row = document.querySelector(`label[for="${u}"]`).closest('p').parentElement
        .parentElement.parentElement; const next = row.nextElementSibling || row.parentElement.nextElementSibling;
        return {bottom: row.getBoundingClientRect().bottom, next: next.getBoundingClientRect().top,
                h: row.getBoundingClientRect().height, note: getComputedStyle(row, '::after').content}; }"""
    before, accepted = page.evaluate(rows_js, uid), box.input_value()  # the module's server is shared: not always 120
    box.fill("12.5")
    page.get_by_role("button", name="Apply sweep settings").click()
    # the browser sent 12.5 (not 125): refused, not truncated, and the box is put back to the accepted value
    wait_status(page, "Refused: Sweep points must be a whole number, got 12.5")
    page.wait_for_function("([u, v]) => document.getElementById(u).value === v", arg=[uid, accepted])
    page.wait_for_function(f"(u) => ({rows_js})(u).note.includes('refused')", arg=uid)
    after = page.evaluate(rows_js, uid)
    assert after["h"] > before["h"]  # the note takes its own line under the field
    assert after["bottom"] <= after["next"] + 0.5, after  # and does not cover the next row
    assert "⛔" not in status(page)
    shot(page, tmp_path_factory, "views-refused-points-1280.png")


def test_expanded_plot_keeps_the_axis_title_whole(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1600, height=1000)
    wait_status(page, "sweep done", 240_000)
    i = page.evaluate("() => [...document.querySelectorAll('.js-plotly-plot')]"
                      ".findIndex(g => (g.layout.title || {}).text?.startsWith('Amplitude'))")
    page.locator(".js-plotly-plot").nth(i).hover()
    page.locator("button:has(svg.tabler-icon-maximize)").first.click()
    modal = ".mantine-Modal-content .js-plotly-plot"
    page.wait_for_function(f"() => document.querySelector('{modal} .xtitle')")
    got = page.evaluate(f"""() => {{ const g = document.querySelector('{modal}'), t = g.querySelector('.xtitle');
        const b = t.getBoundingClientRect(), box = g.getBoundingClientRect();
        return {{text: t.textContent, subs: t.querySelectorAll('tspan').length, bottom: b.bottom, edge: box.bottom}};
    }}""")
    # subscripts as plotly markup (the underscores of "ω_mesh / ω_n" fell below the modal plot's edge)
    assert got["text"].replace("\u200b", "") == "Ω = ωmesh / ωn" and got["subs"] >= 2, got
    assert got["bottom"] <= got["edge"], got
    shot(page, tmp_path_factory, "views-expanded-plot-1600.png")
