"""The dashboard in a real browser: headless Chromium driven by Playwright against a server in a subprocess.

Screenshots go to docs/img/ when SPURDYN_SCREENSHOTS=1, to pytest's tmp dir otherwise. Each test is bounded.
"""
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

# Bounded: a hung browser or server fails the test instead of stalling the suite. The waits inside are generous
# (the machine is shared; a first page load took up to 50 s under a load average of 14 on 2 cores).
pytestmark = [pytest.mark.browser, pytest.mark.timeout(300)]

ROOT = Path(__file__).resolve().parents[1]
from browser_pages import CHROMIUM, PLOT_PATH, open_page as open_browser_page  # noqa: E402

if not Path(CHROMIUM).exists():
    pytest.skip("needs /usr/bin/chromium", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server():
    port = free_port()
    env = dict(os.environ, NUMBA_CACHE_DIR=str(ROOT / ".numba_cache"), PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, str(ROOT / "run_dashboard.py"), "--port", str(port), "--no-animation"],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if "spurdyn dashboard on" in line:
            break
    else:
        proc.kill()
        pytest.fail("server did not start:\n" + "".join(lines))
    if proc.poll() is not None:
        pytest.fail("server exited:\n" + "".join(lines))
    yield f"http://127.0.0.1:{port}/", proc
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        contexts = []

        def open_page(url, width=1600, height=900, frames=None):
            def listen(page):  # sizes of the websocket messages the page receives
                page.on("websocket", lambda ws: ws.on("framereceived", lambda data: frames.append(len(data))))
            ctx, page = open_browser_page(p, url, width=width, height=height, timeout_ms=120_000,
                                          prefix="spurdyn-chrome-", before_goto=listen if frames is not None else None)
            contexts.append(ctx)
            page.locator("label", has_text="Torque (N m)").wait_for()
            wait_plot(page)
            return page

        yield open_page
        for ctx in contexts:
            ctx.close()


# kept in docs/img (dashboard-chaos.png, the chaotic preset with its dense section, is test_dashboard_browser_truth's)
README_SHOTS = {"dashboard.png", "dashboard-animated.png"}


class shot_dir:
    """``out / name`` is docs/img/name for the README's screenshots when SPURDYN_SCREENSHOTS=1, else a tmp file."""

    def __init__(self, tmp_path_factory):
        self.tmp = tmp_path_factory.mktemp("shots")
        self.docs = ROOT / "docs" / "img" if os.environ.get("SPURDYN_SCREENSHOTS") == "1" else None

    def __truediv__(self, name: str) -> Path:
        if self.docs is not None and name in README_SHOTS:
            self.docs.mkdir(parents=True, exist_ok=True)
            return self.docs / name
        return self.tmp / name


def close_notices(page):
    """Close viser's toasts (the "software WebGL" notice, download receipts) before a screenshot."""
    for _ in range(5):
        buttons = page.locator(".mantine-Notification-closeButton")
        if not buttons.count():
            return
        try:
            buttons.first.click(timeout=2000)
        except Exception:  # it closed by itself meanwhile
            pass
        time.sleep(0.3)


def wait_plot(page):
    page.wait_for_function(f"() => (document.querySelector('{PLOT_PATH}')?.getAttribute('d') || '').length > 100")


def plot_d(page) -> str:
    return page.evaluate(f"() => document.querySelector('{PLOT_PATH}').getAttribute('d')")


STATUS_JS = "([...document.querySelectorAll('b')].find(b => b.textContent === 'Status:')?.parentElement.innerText || '')"


def status(page) -> str:
    return page.evaluate(f"() => {STATUS_JS}")


def wait_status(page, text: str, timeout_ms: int = 120_000) -> None:
    """Until the status block holds ``text`` (not another text on the page: the pickers and badges name Ω too)."""
    page.wait_for_function(f"(t) => {STATUS_JS}.includes(t)", arg=text, timeout=timeout_ms)


def slider(page, label):
    uuid = page.locator("label", has_text=label).first.get_attribute("for")
    root = page.locator(f'[id="{uuid}"]')
    return root, root.locator("xpath=..").locator("input.mantine-NumberInput-input")


def arm_timer(page):
    """t0 = now (just before the click or the typing); t1 = when the time-history plot next redraws (its line
    path or its title changes). t0 is taken before the input is sent, so the figure is conservative."""
    page.evaluate("""() => {
        const q = () => document.querySelector('%s');
        const title = () => (document.querySelector('.js-plotly-plot .gtitle') || {}).textContent;
        const d0 = q().getAttribute('d'), t0 = title();
        window.__t1 = null;
        const obs = new MutationObserver(() => {
            const p = q();
            if (window.__t1 === null && p && (p.getAttribute('d') !== d0 || title() !== t0)) {
                window.__t1 = performance.now(); obs.disconnect(); }
        });
        obs.observe(document.body, {subtree: true, attributes: true, childList: true, characterData: true});
        window.__t0 = performance.now();
    }""" % PLOT_PATH)


def settle(page, quiet_s: float = 0.5, timeout_s: float = 30.0) -> None:
    """Wait, as a person would, until the status line has stopped changing (the debounced sweep after a torque
    change redraws the diagrams a moment later; a click on a slider while its panel re-renders can be lost)."""
    last, since = status(page), time.monotonic()
    deadline = since + timeout_s
    while time.monotonic() < deadline:
        time.sleep(0.1)
        now = status(page)
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet_s:
            return


def latency_ms(page) -> float:
    try:
        page.wait_for_function("() => window.__t1 !== null && window.__t0 !== null", timeout=90_000)
    except Exception:
        print("status:", status(page), "t0/t1:", page.evaluate("() => [window.__t0, window.__t1]"))
        raise
    return page.evaluate("() => window.__t1 - window.__t0")


def test_sliders_update_plots_status_and_preset(server, browser, tmp_path_factory, record_property):
    url, _ = server
    t_start = time.monotonic()
    frames = []
    page = browser(url, frames=frames)
    print(f"\npage with first plot after {time.monotonic() - t_start:.1f} s")
    out = shot_dir(tmp_path_factory)
    page.wait_for_function("() => document.body.innerText.includes('sweep done')", timeout=90_000)
    close_notices(page)
    page.screenshot(path=str(out / "dashboard.png"))
    print(f"sweep shown after {time.monotonic() - t_start:.1f} s")

    n_initial = len(frames)
    print(f"initial load over the websocket: {sum(frames) / 1e6:.2f} MB in {n_initial} messages")

    # torque: type into the slider's number box (arrow keys would also turn the 3D camera)
    root, box = slider(page, "Torque (N m)")
    before = plot_d(page)
    arm_timer(page)
    box.fill("250")
    box.press("Enter")
    t_torque = latency_ms(page)
    page.wait_for_function("() => document.body.innerText.includes('T = 250 N m')")
    assert plot_d(page) != before
    assert re.search(r"Plots: updated in [\d.]+ s, T = 250 N m, ζ = [\d.]+, Ω = [\d.]+", status(page))

    # speed: click on the slider track (a slider release)
    root, box = slider(page, "Speed Ω")
    before, old_speed = plot_d(page), box.input_value()
    arm_timer(page)
    bb = root.bounding_box()
    page.mouse.click(bb["x"] + 0.62 * bb["width"], bb["y"] + bb["height"] / 2)
    t_speed = latency_ms(page)
    new_speed = float(box.input_value())
    assert f"{new_speed:.3f}" != f"{float(old_speed):.3f}"
    wait_status(page, f"Ω = {new_speed:.3f}")
    assert plot_d(page) != before
    latencies = [t_torque, t_speed]
    for frac in (0.3, 0.45, 0.2):  # a few more releases (each to a new value) for the median
        # the slider's place is read again each time: the status line above it wraps to more or fewer lines as
        # its text changes (a slow solve on a loaded machine), and a click at a stale place hits nothing
        settle(page)
        bb = root.bounding_box()
        old_speed = box.input_value()
        arm_timer(page)
        page.mouse.click(bb["x"] + frac * bb["width"], bb["y"] + bb["height"] / 2)
        deadline = time.monotonic() + 10
        while box.input_value() == old_speed and time.monotonic() < deadline:
            time.sleep(0.05)
        assert box.input_value() != old_speed, f"the click at {frac:.2f} of the speed slider did not move it"
        latencies.append(latency_ms(page))
        print(f"  click at {frac:.2f} -> Ω = {box.input_value()}: {latencies[-1]:.0f} ms")
    record_property("release_to_plot_ms", [round(x) for x in latencies])
    print(f"\nslider release -> time-history redraw (ms): {[round(x) for x in latencies]}, "
          f"median {np.median(latencies):.0f}; after load: {len(frames) - n_initial} ws messages, "
          f"{sum(frames[n_initial:]) / max(1, len(latencies)) / 1e3:.1f} kB per update, "
          f"largest {max(frames[n_initial:]) / 1e3:.1f} kB")
    page.screenshot(path=str(out / "dashboard-speed.png"))

    # bad input: a negative torque is reported in the status line and the server keeps serving
    root, box = slider(page, "Torque (N m)")
    box.fill("-5")
    page.wait_for_function("() => document.body.innerText.includes('Torque (N m) must be >= 1')")
    box.fill("300")
    box.press("Enter")
    page.wait_for_function("() => document.body.innerText.includes('T = 300 N m')")
    assert "must be" not in status(page)

    # a speed chosen beside the diagrams moves the speed slider (viser 1.1.1 forwards no plotly clicks)
    pick = page.locator("label", has_text="Speed from diagram Ω").first.get_attribute("for")
    page.locator(f'[id="{pick}"]').fill("1.25")
    page.get_by_role("button", name="Go to this speed").first.click()
    wait_status(page, "Ω = 1.250")
    assert float(slider(page, "Speed Ω")[1].input_value()) == 1.25

    # the setting exports as TOML that reopens as the same case (checked in test_dashboard_export too)
    page.get_by_text("Export", exact=True).click()
    with page.expect_download() as dl:
        page.get_by_role("button", name="Setting (TOML)").click()
    path = Path(dl.value.path())
    from solver.case_io import load_case

    exported = load_case(path.rename(path.with_suffix(".toml")))
    assert exported.torque_Nm == 300.0 and exported.name == "cnh-28-43"

    # generated errors (an explicit choice: the paper's table locks tolerance, grade and seed); the ISO grade sets
    # the tolerance; a new gear set draws a new seed; both solve again with generated errors
    page.locator("label", has_text="Error source").first.click()
    page.get_by_role("option", name="generated from tolerance (seed)").click()
    page.locator("label", has_text="ISO 1328 grade").first.click()
    page.get_by_role("option", name="ISO 1328-1:1995 grade 8").click()
    page.wait_for_function("() => document.body.innerText.includes('Errors generated from the K-chart')")
    # the grade reaches the tolerance box on the server's next round trip, after the error source's text above
    tol_box = slider(page, "Involute tolerance (µm)")[1]
    deadline = time.monotonic() + 20
    while float(tol_box.input_value()) == 8.0 and time.monotonic() < deadline:
        time.sleep(0.05)
    tol = float(tol_box.input_value())
    assert tol > 8.0  # grade 8 is looser than Table 1's grade 5 (8 µm)
    seed_id = page.locator("label", has_text="Seed").first.get_attribute("for")
    seed_before = page.locator(f'[id="{seed_id}"]').input_value()
    page.get_by_role("button", name="New gear set").click()
    page.wait_for_function("(s) => document.getElementById(%r).value !== s" % seed_id, arg=seed_before)
    new_seed = page.locator(f'[id="{seed_id}"]').input_value().replace(",", "")
    page.wait_for_function(f"() => document.body.innerText.includes('seed {new_seed}.')")

    # preset switch loads all values: the low-torque case of Section 5.2 (period 2 at 1.7 here), its bifurcation
    page.locator("label", has_text="Preset").first.click()
    page.get_by_role("option", name="cnh-28-43-low-torque").click()
    page.wait_for_function("() => document.body.innerText.includes('T = 100 N m')")
    page.locator(f'[id="{pick}"]').fill("1.7")
    page.get_by_role("button", name="Go to this speed").first.click()
    wait_status(page, "Ω = 1.700")
    page.get_by_role("tab", name="Phase portrait").click()
    page.get_by_role("tab", name="Bifurcation").click()
    page.wait_for_function("() => document.body.innerText.includes('sweep done')", timeout=90_000)
    time.sleep(1.0)
    close_notices(page)
    page.screenshot(path=str(out / "dashboard-low-torque.png"))
    page.get_by_role("tab", name="Time history").click()

    page.locator("label", has_text="Preset").first.click()
    page.get_by_role("option", name="kahraman-blankenship-50-50").click()
    page.wait_for_function("() => document.body.innerText.includes('z = 50/50')")
    page.wait_for_function("() => document.body.innerText.includes('T = 340 N m')")
    root, box = slider(page, "Torque (N m)")
    assert float(box.input_value()) == 340.0
    page.get_by_role("tab", name="Phase portrait").click()
    time.sleep(1.0)
    page.screenshot(path=str(out / "dashboard-kahraman-phase.png"))
    print(f"test body done after {time.monotonic() - t_start:.1f} s")


def png_pixels(data: bytes) -> np.ndarray:
    """Decode a non-interlaced 8-bit RGB/RGBA PNG (what Chromium's screenshots are) to an (h, w, c) array."""
    import struct
    import zlib

    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", chunk)
            assert depth == 8 and ctype in (2, 6) and interlace == 0
            c = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + w * c)
    out = np.zeros((h, w * c), np.int32)
    prev = np.zeros(w * c, np.int32)
    for y in range(h):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) & 255
        else:  # 1 (sub), 3 (average), 4 (Paeth) depend on the left pixel: go pixel by pixel
            cur = np.zeros_like(line)
            for i in range(w * c):
                left = cur[i - c] if i >= c else 0
                up, ul = prev[i], (prev[i - c] if i >= c else 0)
                if f == 1:
                    pred = left
                elif f == 3:
                    pred = (left + up) // 2
                else:
                    p = left + up - ul
                    pa, pb, pc = abs(p - left), abs(p - up), abs(p - ul)
                    pred = left if pa <= pb and pa <= pc else (up if pb <= pc else ul)
                cur[i] = (line[i] + pred) & 255
        out[y], prev = cur, cur
    return out.reshape(h, w, c)[:, :, :3]


def test_two_browsers_share_the_state(server, browser):
    url, _ = server
    a, b = browser(url, width=1280, height=800), browser(url, width=1280, height=800)
    _, box_a = slider(a, "Damping ratio ζ")
    _, box_b = slider(b, "Damping ratio ζ")
    before_b = plot_d(b)
    box_a.fill("0.05")
    box_a.press("Enter")
    b.wait_for_function("() => document.body.innerText.includes('ζ = 0.05,')")
    assert float(box_b.input_value()) == 0.05  # B's control follows A's
    b.wait_for_function("(d0) => document.querySelector('%s').getAttribute('d') !== d0" % PLOT_PATH, arg=before_b)
    a.wait_for_function("() => document.body.innerText.includes('ζ = 0.05,')")
    assert plot_d(a) == plot_d(b)  # both show the same solve


@pytest.mark.slow  # 77 s of software WebGL frames: the default suite stays < 10 min (CI runs it with the slow checks)
def test_3d_view_renders_and_animates(server, browser, tmp_path_factory):
    url, _ = server
    page = browser(url, width=1280, height=800)
    out = shot_dir(tmp_path_factory)
    page.locator("label", has_text="Animate 3D").first.click()  # the server was started with --no-animation
    canvas = page.locator("canvas").first
    time.sleep(3.0)
    frames = []
    for _ in range(2):
        frames.append(png_pixels(canvas.screenshot()))
        # longer than the cheap mode's longest pause between 3D frames (2 s while GUI messages stream in:
        # dashboard/render_mode.py's quiet spells); 1.5 s apart, the two shots showed one frame under load
        time.sleep(2.5)
    for _ in range(3):  # the software-WebGL notice can come a moment after the first frames
        close_notices(page)
        time.sleep(0.7)
    page.screenshot(path=str(out / "dashboard-animated.png"))
    page.locator("label", has_text="Animate 3D").first.click()  # off again: software WebGL is costly
    f0, f1 = frames
    changed = np.mean(np.any(np.abs(f0 - f1) > 24, axis=2))
    blue = np.mean((f0[:, :, 2] > f0[:, :, 0] + 40))  # the pinion
    warm = np.mean((f0[:, :, 0] > f0[:, :, 2] + 40) & (f0[:, :, 1] > f0[:, :, 2]))  # the gear
    print(f"\n3D canvas: {changed:.2%} of pixels changed between frames; pinion {blue:.1%}, gear {warm:.1%} of pixels")
    assert blue > 0.02 and warm > 0.02, "both gears are drawn"
    assert changed > 0.001, "the gears turn between two frames"
