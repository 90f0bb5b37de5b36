"""The lecture hall in real browsers (headless Chromium via Playwright, /usr/bin/chromium, animation off):
presentation mode at 1280×720, viewers following the presenter, the phone layout."""
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load  # noqa: E402
from browser_pages import input_of, open_page as open_browser_page  # noqa: E402
from lecture_timings import TAB_ARM_JS as TAB_WATCH_JS, camera_sent  # noqa: E402

pytestmark = [pytest.mark.browser, pytest.mark.slow]  # slow: the default suite stays < 10 min on 2 cores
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
def _playwright():
    with sync_api.sync_playwright() as p:
        yield p


@pytest.fixture
def pw(_playwright):
    """open_page(url, ...) -> page; the test's browsers close when it ends (kept to the module's end, a stopped
    server's pages went on rendering and reconnecting: 11 Chromium processes at ~15 % of a core each by the
    rotation checks, which then timed out)."""
    p = _playwright
    ctxs = []

    def open_page(url, width=1280, height=720, cameras=None, init_script=None, **kw):
        def listen(page):  # (time.time(), position) of each camera message the page sends
            if cameras is not None:
                page.on("websocket", lambda ws: ws.on("framesent", lambda data: camera_sent(cameras, data)))
            if init_script is not None:
                page.add_init_script(init_script)
        ctx, page = open_browser_page(p, url, width=width, height=height, timeout_ms=120_000, prefix="spurdyn-lec-",
                                      before_goto=listen, **kw)
        ctxs.append(ctx)
        page.wait_for_function("() => document.body.textContent.includes('sweep done')", timeout=240_000)
        page.wait_for_function(f"() => (document.querySelector('{PLOT_PATH}')?.getAttribute('d') || '')"
                               ".length > 100")
        return page
    yield open_page
    for ctx in ctxs:
        ctx.close()  # a no-op for one the test closed itself


def _tick_sizes(page):
    return page.evaluate(TICKS_JS)


# Text a plot draws outside itself or over other text: its title and legend names past the plot's box (plotly
# clips them there, "backward, no erro"), and legend entries overlapping each other
CLIPPED_JS = """() => Array.from(document.querySelectorAll('.js-plotly-plot')).filter((p) => p.offsetParent !== null)
    .flatMap((p) => { const b = p.getBoundingClientRect(), bad = [];
      const title = (p.querySelector('.gtitle') || {}).textContent || '';
      for (const t of p.querySelectorAll('.gtitle, .legendtext')) { const r = t.getBoundingClientRect();
        // a text's box is its glyphs' advance: the ascent above a top-anchored title, and the last glyph's side
        // bearing, may pass the edge by a few px with no ink beyond it (a clipped name is tens of px over)
        if (r.width && (r.left < b.left - 1 || r.right > b.right + 5 || r.top < b.top - 3 || r.bottom > b.bottom + 1))
          bad.push([title, 'outside', t.textContent]); }
      const items = Array.from(p.querySelectorAll('.legend .traces')).map((t) => [t.getBoundingClientRect(),
          t.textContent]);
      for (let i = 0; i < items.length; i++) for (let j = i + 1; j < items.length; j++) {
        const [a, x] = items[i], [c, y] = items[j];
        if (a.left < c.right - 1 && c.left < a.right - 1 && a.top < c.bottom - 1 && c.top < a.bottom - 1)
          bad.push([title, 'overlap', x + ' / ' + y]); }
      return bad; })"""


# The time history's y-axis title against its contact strip (boxes as [left, top, right, bottom]): the title of
# the z̄ plot above the strip, the strip's plot area and its three tick labels; null without a shown time history
STRIP_JS = """() => { const p = Array.from(document.querySelectorAll('.js-plotly-plot')).find((e) =>
        e.offsetParent !== null && (e.querySelector('.gtitle')?.textContent || '').startsWith('Time history'));
    const strip = p && p.querySelector('.nsewdrag[data-subplot="xy2"]');
    if (!strip) return null;
    const box = (e) => { const r = e.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; };
    const title = p.querySelector('.g-ytitle text');
    return { title: title ? box(title) : null, text: title ? title.textContent : '', strip: box(strip),
             labels: Array.from(p.querySelectorAll('g.y2tick text')).map(box) }; }"""


# the visible plots' widths in px, left to right (a hidden tab's plot has no offsetParent)
PLOT_WIDTHS_JS = """() => Array.from(document.querySelectorAll('.js-plotly-plot')).filter((p) => p.offsetParent)
    .map((p) => p.getBoundingClientRect()).sort((a, b) => a.left - b.left || a.top - b.top)
    .map((r) => Math.round(r.width))"""


def _title_clear_of_strip(page, where) -> dict:
    """The z̄ plot's y-axis title ends above the contact strip (plotly centres it on its own domain, so a title
    longer than that plot is tall ran down beside the strip and over its 'drive' label: presentation mode at
    1280x720) and crosses none of the strip's tick labels; no two of those labels overlap (presentation mode's
    three 18 px labels did by 6 px at 1280x720: it names two). Returns the boxes (px)."""
    th = page.evaluate(STRIP_JS)
    assert th is not None and th["title"] is not None and len(th["labels"]) in (2, 3), (where, th)

    def cross(a, b):
        return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
    assert th["title"][3] <= th["strip"][1], (where, "title runs beside the strip", th)
    assert not [b for b in th["labels"] + [th["strip"]] if cross(th["title"], b)], (where, th)
    labels = sorted(th["labels"], key=lambda b: b[1])
    assert all(a[3] <= b[1] + 0.5 for a, b in zip(labels, labels[1:])), (where, "strip labels overlap", th)
    return th


# The plots on screen (mounted and shown), as [left, top, right, bottom]
BOXES_JS = """() => Array.from(document.querySelectorAll('.js-plotly-plot'))
    .filter((p) => p.offsetParent !== null).map((p) => { const r = p.getBoundingClientRect();
      return [r.left, r.top, r.right, r.bottom]; })"""


def _layout_checks(page, width: int, height: int) -> list:
    """Two plots whole on screen with the gears between, the speed picker and the pointer without scrolling;
    returns the plots' boxes."""
    # the panels' widths scale with the window (CSS): wait until the plots have re-rendered at their final width
    page.wait_for_function(f"""() => {{ const b = ({BOXES_JS})(); return b.length === 2 &&
        b.every((r) => r[0] >= 0 && r[2] <= {width} && r[1] >= 0 && r[3] <= {height}); }}""", timeout=90_000)
    page.wait_for_timeout(1000)
    for label in ("Speed from diagram Ω", "Notable speeds", "Point at Ω", "Pointer Ω"):
        assert input_of(page, label).evaluate(SEEN_JS), (label, width, height)
    assert page.get_by_role("button", name="Go to this speed").first.evaluate(SEEN_JS)
    boxes = page.evaluate(BOXES_JS)
    assert len(boxes) == 2
    for left, top, right, bottom in boxes:
        assert 0 <= left and right <= width and 0 <= top and bottom <= height, (boxes, width, height)
    canvas = page.locator("canvas").first.bounding_box()
    assert canvas["width"] >= 0.25 * width, (canvas, width)
    assert all(canvas["x"] + canvas["width"] <= b[0] + 1 or canvas["x"] >= b[2] - 1 for b in boxes)
    return boxes


@pytest.mark.timeout(500)
def test_presentation_mode_at_1280x720_and_larger_windows(pw):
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
            assert not page.evaluate(CLIPPED_JS), (tab, page.evaluate(CLIPPED_JS))  # titles and legends whole
        assert len(seen) == 5, list(seen)
        for title, sizes in seen.items():
            assert sizes, f"no tick labels in {title!r}"
            assert min(sizes) >= 16, (title, sizes)
        # the speed picker and the pointer under the diagram, two plots and the gears, without scrolling
        small = _layout_checks(page, 1280, 720)
        th = _title_clear_of_strip(page, "1280x720")
        print(f"1280x720 presentation: y title {th['text']!r} {th['title']}, strip {th['strip']}, "
              f"strip labels {th['labels']}")
        page.screenshot(path=str(Path(tempfile.gettempdir()) / "spurdyn-present-1280x720.png"))
        # any plot expands to fill the window, with the same large fonts
        for tab in ("Time history", "Amplitude–frequency"):
            plot = page.locator(".js-plotly-plot").filter(has=page.locator(".gtitle", has_text=tab.split("–")[0]))
            plot.first.hover()
            in_panel = plot.first.bounding_box()
            plot.first.locator("xpath=..").locator("button").first.click()
            modal = page.locator(".mantine-Modal-content .js-plotly-plot")
            modal.wait_for()
            # the page script widens the modal and makes its plot as tall as the window leaves: whole on screen
            page.wait_for_function("() => { const r = document.querySelector('.mantine-Modal-content .js-plotly-plot')"
                                   ".getBoundingClientRect(); return r.top >= 0 && r.bottom <= innerHeight && "
                                   "r.width > 0.9 * innerWidth && r.height > 0.7 * innerHeight; }", timeout=10_000)
            page.wait_for_timeout(700)  # still so after plotly's redraws (viser's height, then the script's)
            box = modal.bounding_box()
            assert box["y"] + box["height"] <= 720 and box["width"] > 0.9 * 1280 and box["height"] > 0.7 * 720, box
            assert box["width"] > in_panel["width"] and box["height"] > in_panel["height"], (tab, box, in_panel)
            sizes = modal.evaluate("(p) => Array.from(p.querySelectorAll('g[class$=\"tick\"] text'))"
                                   ".map((t) => parseFloat(getComputedStyle(t).fontSize))")
            assert sizes and min(sizes) >= 16, (tab, sizes)
            page.screenshot(path=str(Path(tempfile.gettempdir()) / f"spurdyn-present-expanded-{tab[:4]}.png"))
            page.keyboard.press("Escape")
            modal.wait_for(state="detached")
        # larger windows: the panels scale with the window (vw), the plots with their panels
        for width, height in ((1600, 1000), (1920, 1080)):
            big = pw(server.url, width=width, height=height)
            boxes = _layout_checks(big, width, height)
            _title_clear_of_strip(big, f"{width}x{height}")
            for b, s in zip(sorted(boxes), sorted(small)):  # the point plot (left), then the diagram
                assert b[2] - b[0] > 1.15 * (s[2] - s[0]), (width, boxes, small)
            assert min(min(p["sizes"]) for p in _tick_sizes(big) if p["sizes"]) >= 16
            big.screenshot(path=str(Path(tempfile.gettempdir()) / f"spurdyn-present-{width}x{height}.png"))
            big.context.close()  # one browser less on 2 shared cores
        # the toggle brings the screen style back (and the check above can fail)
        input_of(page, "Presentation mode").click()
        page.wait_for_function("() => parseFloat(getComputedStyle(document.querySelector("
                               "'.js-plotly-plot .xtick text')).fontSize) < 16", timeout=30_000)
        # ... and the screen layout: the toggled page's plots as wide as a page opened in the screen mode at the
        # same size (the right column came back at viser's 300 px default instead of 470 px: 280 px plots)
        page.wait_for_timeout(1500)
        toggled = page.evaluate(PLOT_WIDTHS_JS)
        opened = pw(server.url, width=1280, height=720)
        opened.wait_for_timeout(1500)
        assert toggled and all(abs(a - b) <= 2 for a, b in zip(toggled, opened.evaluate(PLOT_WIDTHS_JS))), \
            (toggled, opened.evaluate(PLOT_WIDTHS_JS))
        opened.context.close()
        # the screen style in a window opened now (the mode is shared): its full y title fits above the strip
        screen = pw(server.url, width=1600, height=1000)
        screen.wait_for_function(f"() => ({STRIP_JS})()?.text.startsWith('z̄ = ')", timeout=30_000)
        screen.wait_for_timeout(1000)
        _title_clear_of_strip(screen, "1600x1000 screen")
        screen.context.close()
        assert not server.log_errors()
    finally:
        server.stop()


KEY = "lect-hall-key-2026"
FOLLOW_BOUND_MS = 15_000  # "it follows at all": a bound for a loaded machine, not the latency target


def _unlock(page) -> None:
    page.get_by_text("Presenter?", exact=True).click()
    uuid = page.locator("label", has_text="Presenter key").first.get_attribute("for")
    box = page.locator(f'label[for="{uuid}"]').locator(
        "xpath=ancestor::div[contains(@class, 'mantine-Flex-root')][1]").locator("input")
    box.fill(KEY)
    page.get_by_role("button", name="Unlock").click()
    page.get_by_text("You have control").wait_for()


@pytest.mark.timeout(500)
def test_viewers_follow_the_presenters_tab_camera_and_expanded_plot(pw):
    server = bench_load.Server("--no-animation", "--mode", "shared", env={"SPURDYN_PRESENTER_KEY": KEY})
    try:
        sent = {"presenter": [], "viewer": [], "loner": []}
        presenter, viewer, loner = (pw(server.url, cameras=sent[k]) for k in ("presenter", "viewer", "loner"))
        # a viewer's key box is collapsed behind one small row
        assert not viewer.locator("label", has_text="Presenter key").first.is_visible()
        _unlock(presenter)
        assert not presenter.locator("label", has_text="Follow the presenter").first.is_visible()
        input_of(loner, "Follow the presenter").click()  # the viewer's own toggle: the firewall lets it through
        loner.wait_for_timeout(1000)
        for page in (viewer, loner):
            page.evaluate(TAB_WATCH_JS, "Phase portrait")
        t_click = presenter.evaluate("() => Date.now()")
        presenter.get_by_role("tab", name="Phase portrait", exact=True).click()
        viewer.wait_for_function("() => window.__tabAt !== null", timeout=10_000)
        tab_ms = viewer.evaluate("() => window.__tabAt") - t_click
        # correctness here; the latency (target <= 1 s) is measured by bench_dashboard.py --lecture and printed
        # (tests assert no timings: at a load average of 30 on 2 cores this took 1.5 s)
        assert tab_ms <= FOLLOW_BOUND_MS, tab_ms
        # the camera: the presenter orbits the view; each browser reports its camera as it moves
        box = presenter.locator("canvas").first.bounding_box()
        cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        start = {k: v[-1][1] for k, v in sent.items()}
        t_drag = time_now()
        presenter.mouse.move(cx, cy)
        presenter.mouse.down()
        presenter.mouse.move(cx + 120, cy + 40, steps=6)
        presenter.mouse.up()
        presenter.wait_for_timeout(3000)

        def first_move(k):
            return next((t for t, pos in sent[k] if t >= t_drag and pos != start[k]), None)
        t_presenter, t_viewer = first_move("presenter"), first_move("viewer")
        assert t_presenter is not None
        assert t_viewer is not None and t_viewer - t_presenter <= FOLLOW_BOUND_MS / 1e3, (t_presenter, t_viewer)
        print(f"follow: tab {tab_ms:.0f} ms, camera {1e3 * (t_viewer - t_presenter):.0f} ms after the presenter's")
        assert sent["viewer"][-1][1] != start["viewer"]
        # the expanded plot: the presenter opens the diagram full size, the follower's opens too
        plot = presenter.locator(".js-plotly-plot").filter(has=presenter.locator(".gtitle", has_text="Amplitude"))
        plot.first.hover()
        plot.first.locator("xpath=..").locator("button").first.click()
        viewer.locator(".mantine-Modal-content .js-plotly-plot").wait_for(timeout=FOLLOW_BOUND_MS)
        presenter.keyboard.press("Escape")
        viewer.locator(".mantine-Modal-content .js-plotly-plot").wait_for(state="detached", timeout=FOLLOW_BOUND_MS)
        # the viewer who turned following off kept its own tab and camera
        loner.wait_for_timeout(1500)
        assert loner.evaluate("() => window.__tabAt") is None
        assert first_move("loner") is None
        assert not loner.locator(".mantine-Modal-content").count()
        assert not server.log_errors()
    finally:
        server.stop()


def time_now() -> float:
    import time

    return time.time()  # the clock camera_sent stamps with


# The phone's text, read from the DOM: every tick label of the shown plots but the contact strip's (y2tick: checked
# by _phone_time_history), the status block, the lines over and under the plots
PHONE_TEXT_JS = """() => { const shown = (e) => e.getBoundingClientRect().height > 0;
    const px = (e) => parseFloat(getComputedStyle(e).fontSize);
    const plots = Array.from(document.querySelectorAll('.js-plotly-plot')).filter(shown);
    return { ticks: plots.flatMap((p) => Array.from(p.querySelectorAll('g.xtick text, g.ytick text')).map(px)),
             status: Array.from(document.querySelectorAll('[data-spurdyn-status], [data-spurdyn-status] *'))
                 .filter(shown).map(px),
             status_top: document.querySelector('[data-spurdyn-status]')?.getBoundingClientRect().top ?? -1,
             lines: Array.from(document.querySelectorAll('[data-spurdyn-line]')).filter(shown).map(px),
             // the line under the time history (the first line after the first plot), its text's box, and the
             // sheet's foot: the line whole on the first screen, in from the edge
             under: (() => { const p = plots[0]; if (!p) return null;
                 const l = Array.from(document.querySelectorAll('[data-spurdyn-line]')).filter(shown).find((e) =>
                     e.getBoundingClientRect().top >= p.getBoundingClientRect().bottom - 1);
                 if (!l) return null; const r = document.createRange(); r.selectNodeContents(l);
                 const t = r.getBoundingClientRect();
                 const sheet = l.closest('.mantine-Paper-root').getBoundingClientRect();
                 return { text: [t.left, t.top, t.right, t.bottom], sheet_bottom: sheet.bottom }; })() }; }"""


@pytest.mark.timeout(400)
def test_phone_layout_shows_a_plot_in_the_first_screen_readably(pw):
    server = bench_load.Server("--no-animation")
    try:
        page = pw(server.url, width=390, height=844, is_mobile=True, has_touch=True)
        page.wait_for_function("""() => Array.from(document.querySelectorAll('.js-plotly-plot'))
            .some((p) => { const r = p.getBoundingClientRect(); return r.height > 150 && r.bottom <= innerHeight; })""",
                               timeout=30_000)
        plot = page.locator(".js-plotly-plot").first
        assert plot.evaluate(SEEN_JS)
        box, canvas = plot.bounding_box(), page.locator("canvas").first.bounding_box()
        assert box["width"] >= 330  # the plot spans the phone's width
        assert canvas["y"] >= box["y"] + box["height"] - 1 and canvas["height"] >= 200  # the 3D view below
        assert not page.locator("label", has_text="Torque (N m)").first.is_visible()  # view-only
        # readable at 390 px: the screen style's 8-11 px tick labels raised, the status shown, the lines enlarged
        text = page.evaluate(PHONE_TEXT_JS)
        assert text["ticks"] and min(text["ticks"]) >= 12, text
        assert text["status"] and min(text["status"]) >= 13 and 0 <= text["status_top"] < 844 * 0.62, text
        assert text["lines"] and min(text["lines"]) >= 13, text
        under = text["under"]  # the period and contact-loss line: whole on the first screen, in from the edge
        assert under and under["text"][3] <= under["sheet_bottom"] and under["text"][0] >= 6, text
        strip = _phone_time_history(page)
        print(f"phone 390x844: ticks {min(text['ticks'])}-{max(text['ticks'])} px, status {min(text['status'])} px, "
              f"lines {min(text['lines'])} px, time history {strip}")
        page.screenshot(path=str(Path(tempfile.gettempdir()) / "spurdyn-phone-390x844.png"))
    finally:
        server.stop()


# The time history on a phone: its z̄ plot area, its contact strip's three labels (size, box), its title's box and
# every tick label's size
TIME_HISTORY_JS = """() => { const p = Array.from(document.querySelectorAll('.js-plotly-plot')).find((e) =>
        e.getBoundingClientRect().height > 0
        && (e.querySelector('.gtitle')?.textContent || '').startsWith('Time history'));
    if (!p) return null;
    const box = (e) => { const r = e.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; };
    const px = (e) => parseFloat(getComputedStyle(e).fontSize);
    const labels = Array.from(p.querySelectorAll('g.y2tick text'));
    return { plot: box(p), main_h: p.querySelector('.nsewdrag[data-subplot="xy"]').getBoundingClientRect().height,
             strip: labels.map((t) => ({ text: t.textContent, px: px(t), box: box(t) })),
             title: box(p.querySelector('.gtitle')),
             ticks: Array.from(p.querySelectorAll('g.xtick text, g.ytick text')).map(px) }; }"""


def _phone_time_history(page) -> dict:
    """The time history readable on a phone: the contact strip's three labels at >= 12 px, apart (no two boxes
    overlap), the z̄ plot area >= 120 px tall, the title whole inside the plot (phone_fit.py, phone.py)."""
    page.wait_for_function(f"""() => {{ const t = ({TIME_HISTORY_JS})(); return t !== null && t.strip.length === 3 &&
        t.strip.every((s) => s.px >= 12) && t.main_h >= 120; }}""", timeout=30_000)
    page.wait_for_timeout(1000)  # a relayout still under way would move the boxes
    th = page.evaluate(TIME_HISTORY_JS)
    labels = sorted(th["strip"], key=lambda s: s["box"][1])
    assert [s["text"] for s in labels] == ["drive", "free", "back"], th
    assert all(s["px"] >= 12 for s in labels), th
    for upper, lower in zip(labels, labels[1:]):
        assert upper["box"][3] <= lower["box"][1] + 0.5, th  # no two labels overlap
    assert th["main_h"] >= 120, th
    left, _, right, _ = th["plot"]
    assert left <= th["title"][0] and th["title"][2] <= right + 0.5, th  # the title whole
    _title_clear_of_strip(page, "phone")
    return {"main_px": round(th["main_h"]), "strip_label_px": labels[0]["px"],
            "label_gap_px": round(min(b["box"][1] - a["box"][3] for a, b in zip(labels, labels[1:])), 1),
            "ticks_px": [min(th["ticks"]), max(th["ticks"])]}


@pytest.mark.timeout(400)
def test_phone_layout_in_presentation_mode_keeps_the_time_history_readable(pw):
    """Presentation mode on a 390 px phone: its text capped at 12-14 px (18-20 px left a 36 px plot area and cut
    the title), the z̄ plot >= 120 px tall, the contact strip's labels >= 12 px and apart."""
    server = bench_load.Server("--no-animation", "--present")
    try:
        page = pw(server.url, width=390, height=844, is_mobile=True, has_touch=True)
        th = _phone_time_history(page)
        assert 12 <= th["ticks_px"][0] and th["ticks_px"][1] <= 14, th
        canvas = page.locator("canvas").first.bounding_box()
        assert canvas["height"] >= 200  # the 3D view still below
        print(f"phone 390x844 presentation mode: time history {th}")
        page.screenshot(path=str(Path(tempfile.gettempdir()) / "spurdyn-phone-present-390x844.png"))
    finally:
        server.stop()


# Every plotly draw of each plot, counted from the page's first frame: plotly.js (run by viser with new Function)
# sets window.Plotly, the trap wraps its react to listen to each plot's plotly_afterplot (emitted after every
# draw: react, relayout; not for plotly's own automargin redraws). Each plot: its title, how many times something
# called Plotly.react on it (viser: a new figure or a new width) and how many times it was drawn.
PHONE_DRAWS_JS = """(() => { let P; const plots = window.__spurdynDraws = [];
    const title = (gd) => String(gd.layout?.title?.text ?? gd.layout?.title ?? '');
    Object.defineProperty(window, 'Plotly', { configurable: true, get: () => P, set: (v) => { P = v;
        const react = v.react;
        v.react = function (gd) { const out = react.apply(this, arguments);
            if (!gd.__drawCount && gd.on) { const c = gd.__drawCount = { gd, reacts: 0, draws: 0 }; plots.push(c);
                gd.on('plotly_afterplot', () => { c.draws++; }); }
            if (gd.__drawCount) gd.__drawCount.reacts++;
            return out; }; } }); })()"""
DRAW_COUNTS_JS = """() => window.__spurdynDraws.filter((c) => c.gd.isConnected).map((c) => ({
    title: (c.gd.layout?.title?.text || '').slice(0, 24), reacts: c.reacts, draws: c.draws }))"""


def _draws(page, before=None) -> dict:
    """{title: (reacts, draws)} since ``before`` (an earlier result), the plots with any."""
    out = {}
    for c in page.evaluate(DRAW_COUNTS_JS):
        r, d = c["reacts"], c["draws"]
        if before and c["title"] in before:
            r, d = r - before[c["title"]][0], d - before[c["title"]][1]
        if r or d:
            out[c["title"]] = (r, d)
    return out


def _change_speed(page) -> None:
    """The speed changed from a desktop-sized page of the same browser (the phone is view-only)."""
    desk = page.context.new_page()
    try:
        desk.set_viewport_size({"width": 1280, "height": 800})
        desk.goto(page.url)
        desk.wait_for_function(f"() => (document.querySelector('{PLOT_PATH}')?.getAttribute('d') || '').length > 100")
        track = input_of(desk, "Speed Ω")
        track.scroll_into_view_if_needed()
        box = track.bounding_box()
        desk.mouse.click(box["x"] + 0.7 * box["width"], box["y"] + box["height"] / 2)
        page.wait_for_function("() => Array.from(document.querySelectorAll('.js-plotly-plot')).some((p) =>"
                               " /^Time history at Ω = /.test(p.layout?.title?.text || '')"
                               " && !p.layout.title.text.startsWith('Time history at Ω = 1.000'))", timeout=60_000)
    finally:
        desk.close()


@pytest.mark.timeout(400)
@pytest.mark.parametrize("present", [False, True], ids=["screen", "present"])
def test_phone_draws_each_figure_once_per_update(pw, present):
    """On a phone each figure viser draws is drawn once: the phone's changes (phone_fit.py) go into viser's own
    Plotly.react, not into relayouts after it (a redraw each, 2-3 draws a figure on a slow phone CPU)."""
    server = bench_load.Server("--no-animation", *(["--present"] if present else []))
    try:
        page = pw(server.url, width=390, height=844, is_mobile=True, has_touch=True, init_script=PHONE_DRAWS_JS)
        _phone_time_history(page)
        first = _draws(page)
        _change_speed(page)
        page.wait_for_timeout(2000)  # the new figures drawn (and any relayout after them)
        changed = _draws(page, first)
        print(f"phone 390x844 {'present' if present else 'screen'} (Plotly.react calls, draws) per plot: "
              f"first load {first}, speed change {changed}")
        assert first and all(d == r for r, d in first.values()), first
        assert any(k.startswith("Time history") for k in changed), changed  # the new figure arrived
        assert all(d == r for r, d in changed.values()), changed
        _phone_time_history(page)  # and still fitted
    finally:
        server.stop()


# The status block and the page's width on a phone: the block's text shown whole (no scroll inside it, none
# sideways), the page not wider than the window
PHONE_FIT_JS = """() => { const s = document.querySelector('[data-spurdyn-status]'), r = s.getBoundingClientRect();
    const area = s.closest('.mantine-ScrollArea-viewport');
    return { page: [document.documentElement.scrollWidth, innerWidth], box: [r.left, r.right],
             status: [s.scrollWidth, s.clientWidth, s.scrollHeight, s.clientHeight],
             sheet: area ? [area.scrollWidth, area.clientWidth] : null }; }"""


@pytest.mark.timeout(400)
def test_phone_status_fits_without_a_scroll(pw):
    server = bench_load.Server("--no-animation")
    try:
        page = pw(server.url, width=390, height=844, is_mobile=True, has_touch=True)
        fit = page.evaluate(PHONE_FIT_JS)
        print(f"phone 390x844 status: {fit}")
        assert fit["page"][0] <= fit["page"][1], fit  # no horizontal overflow
        assert fit["sheet"] and fit["sheet"][0] <= fit["sheet"][1], fit
        assert 0 <= fit["box"][0] and fit["box"][1] <= 390, fit
        sw, cw, sh, ch = fit["status"]
        assert sw <= cw and sh <= ch + 1, fit  # the text whole: nothing to scroll to, sideways or down
    finally:
        server.stop()


# The phone's changes as drawn, per shown plot: size, the contact strip, the time axis' anchor, text sizes; and
# whether viser has drawn it at its box's width yet
PLOT_STATE_JS = """() => Object.fromEntries(Array.from(document.querySelectorAll('.js-plotly-plot'))
    .filter((p) => p.getBoundingClientRect().height > 0 && p._fullLayout).map((p) => { const f = p._fullLayout;
        const box = p.parentElement.getBoundingClientRect().width;  // viser draws a plot as wide as its Paper
        return [(p.layout.title?.text || '').slice(0, 12), { w: Math.round(f.width), h: Math.round(f.height),
            strip: f.yaxis2 ? [f.yaxis2.domain[1].toFixed(3), f.yaxis2.tickfont.size] : null,
            anchor: f.xaxis.anchor, ticks: f.xaxis.tickfont.size, title: f.title.font.size,
            sized: Math.abs(f.width - box) <= 1 }]; }))"""


def _plot_state(page) -> dict:
    """The shown plots' state once it holds still: every plot drawn at its width, two reads a second apart equal
    (a window's new size redraws each plot a few times, later on a loaded machine)."""
    last = None
    for _ in range(60):
        page.wait_for_timeout(1000)
        state = page.evaluate(PLOT_STATE_JS)
        if state and state == last and all(v["sized"] for v in state.values()):
            return state
        last = state
    raise AssertionError(f"the plots did not settle: {last}")


# Every plot 340 px wide at any window size: a resize that leaves a plot's width as it was, so viser (which draws a
# plot again for a new width, and mounts its panel anew across its own breakpoint, 576 px) does not redraw it; only
# the page script can apply or undo the phone's changes. 590 -> 610 px crosses the phone's breakpoint (600 px) only.
FIXED_WIDTH_CSS = ".mantine-Paper-root:has(> .js-plotly-plot){width:340px!important}"


@pytest.mark.timeout(500)
@pytest.mark.parametrize("present, css, narrow, wide", [
    (False, None, (390, 844), (844, 390)), (True, None, (390, 844), (844, 390)),
    (False, FIXED_WIDTH_CSS, (390, 844), (844, 390)), (False, FIXED_WIDTH_CSS, (590, 844), (610, 844))],
    ids=["screen", "present", "screen-same-width", "screen-same-width-590-610"])
def test_phone_fit_follows_a_rotation(pw, present, css, narrow, wide):
    """A phone turned 390x844 -> 844x390 draws its plots as a page opened at 844x390 does (the phone's changes
    undone), and turned back as a page opened at 390x844, without a new figure from the server."""
    server = bench_load.Server("--no-animation", *(["--present"] if present else []))
    size = lambda wh: {"width": wh[0], "height": wh[1]}  # noqa: E731
    try:
        page = pw(server.url, width=narrow[0], height=narrow[1], is_mobile=True, has_touch=True)
        if css:
            page.add_style_tag(content=css)
        _phone_time_history(page)
        phone = _plot_state(page)
        other = page.context.new_page()
        other.set_viewport_size(size(wide))
        other.goto(server.url)
        other.wait_for_function(f"() => (document.querySelector('{PLOT_PATH}')?.getAttribute('d') || '').length > 100")
        if css:
            other.add_style_tag(content=css)
        reference = _plot_state(other)
        other.close()
        page.set_viewport_size(size(wide))
        turned = _plot_state(page)
        page.set_viewport_size(size(narrow))
        back = _plot_state(page)
        print(f"rotation {narrow} -> {wide} ({'present' if present else 'screen'}{', same width' if css else ''}): "
              f"phone {phone}, a page opened at {wide}: {reference}, turned {turned}, back {back}")
        assert turned == reference
        assert back == phone
    finally:
        server.stop()
