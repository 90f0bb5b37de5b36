"""Headless Chromium pages for the browser tests and benchmarks: one place for the binary, its flags and a fresh
profile per page (Playwright for Python drives Debian's /usr/bin/chromium; never `playwright install`).

Software WebGL renders the 3D scene (--enable-unsafe-swiftshader), so screenshots show the gears; a fresh
user-data-dir per page keeps two pages from sharing a cache or a session.
"""
from __future__ import annotations

import tempfile

CHROMIUM = "/usr/bin/chromium"
BROWSER_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--enable-unsafe-swiftshader"]
PLOT_PATH = ".js-plotly-plot .scatterlayer path.js-line"  # a drawn plotly line: the first plot is on the page


def open_page(playwright, url: str | None, *, width: int = 1280, height: int = 800, timeout_ms: int = 90_000,
              prefix: str = "spurdyn-", before_goto=None, **context_kw):
    """(context, page): a new persistent context in its own temporary profile, the page on ``url`` (None: not
    navigated yet, for a caller that times the load itself).

    ``before_goto(page)`` runs before the page loads (to listen to its websocket from the first frame);
    ``context_kw`` goes to Playwright's launch_persistent_context (e.g. device_scale_factor, is_mobile)."""
    ctx = playwright.chromium.launch_persistent_context(
        tempfile.mkdtemp(prefix=prefix), executable_path=CHROMIUM, headless=True, args=BROWSER_ARGS,
        viewport={"width": width, "height": height}, **context_kw)
    page = ctx.pages[0]
    page.set_default_timeout(timeout_ms)
    if before_goto is not None:
        before_goto(page)
    if url is not None:
        page.goto(url)
    return ctx, page


def input_of(page, label: str):
    """The input element of a viser widget, by its label's text (viser's labels carry the input's id in for=)."""
    uuid = page.locator("label", has_text=label).first.get_attribute("for")
    return page.locator(f'[id="{uuid}"]')
