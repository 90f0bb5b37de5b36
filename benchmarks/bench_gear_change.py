"""A gear-data change in the browser → stiffness plot, 3D gears and plots redrawn: median over edits.

    .venv/bin/python benchmarks/bench_gear_change.py [--edits 8] [--animation]

Starts run_dashboard.py (animation off unless --animation) on a free port, opens headless Chromium (software
WebGL) at 1600×1000, shows the Stiffness / STE tab and types a new pinion face width b into the gear form
(a new value each time: no cached result; the face width changes the stiffness and the 3D teeth). Per edit, t0 = just before the value is sent:
  * stiffness: the stiffness/STE plot's k line redrawn (MutationObserver in the page);
  * plots: every visible plot redrawn (the stiffness tab and the amplitude–frequency diagram's point marker);
  * 3D: the first websocket frame carrying a MeshMessage after t0 (the new gear meshes; the page's own clock is
    not reachable for the scene, so this is Python's monotonic clock on Playwright's frame event).
The baseline in the same run: the same measurement for a torque change typed into its number box (the path every
earlier benchmark measured), printed as the ratio gear change / torque change. Load average printed with it.
"""
from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from browser_pages import open_page  # noqa: E402  (Chromium's path, flags and a fresh profile)
STIFF = "() => [...document.querySelectorAll('.js-plotly-plot')].find(p => (p.querySelector('.gtitle') || {})" \
        ".textContent?.startsWith('mesh stiffness'))"
ARM = """() => { window.__t0 = performance.now(); window.__ts = null; window.__tall = null;
    const sig = (p) => Array.from(p.querySelectorAll('.scatterlayer path, .shapelayer path, .gtitle'))
        .map((n) => (n.getAttribute('d') || n.textContent || '')).join('|');
    const stiff = (%s)();
    const plots = Array.from(document.querySelectorAll('.js-plotly-plot'))
        .filter((p) => p.offsetParent !== null && p.getBoundingClientRect().height > 0);
    const before = plots.map(sig), done = plots.map(() => false), s0 = sig(stiff);
    const obs = new MutationObserver(() => {
        const now = performance.now();
        if (window.__ts === null && sig(stiff) !== s0) window.__ts = now;
        for (let i = 0; i < plots.length; i++) if (!done[i] && sig(plots[i]) !== before[i]) done[i] = true;
        if (window.__tall === null && done.every((x) => x)) window.__tall = now;
        if (window.__ts !== null && window.__tall !== null) obs.disconnect(); });
    obs.observe(document.body, {subtree: true, attributes: true, childList: true, characterData: true}); }""" % STIFF


def has_mesh(data) -> bool:
    """Whether a websocket frame from viser carries a MeshMessage. viser's wire format: 8 bytes decompressed size,
    8 bytes compressed size, a zstd-compressed msgpack payload (then raw buffers)."""
    import zstandard

    if not isinstance(data, bytes) or len(data) < 16:
        return False
    n_out, n_in = int.from_bytes(data[:8], "little"), int.from_bytes(data[8:16], "little")
    try:
        inner = zstandard.ZstdDecompressor().decompress(data[16:16 + n_in], max_output_size=n_out)
    except zstandard.ZstdError:
        return False
    return b"MeshMessage" in inner


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def box(page, label: str, index: int = 0):
    uuid = page.locator("label", has_text=label).nth(index).get_attribute("for")
    return page.locator(f'[id="{uuid}"]')


def measure(page, frames, target, value: str, meshes: bool) -> tuple[float, float, float]:
    """(stiffness ms, all visible plots ms, 3D frame ms) of one typed value."""
    page.evaluate(ARM)
    t0 = time.monotonic()
    mark = len(frames)
    target.fill(value)
    target.press("Enter")
    page.wait_for_function("() => window.__ts !== null && window.__tall !== null", timeout=120_000)
    ts, tall = page.evaluate("() => [window.__ts - window.__t0, window.__tall - window.__t0]")
    deadline = time.monotonic() + (30 if meshes else 0)
    t3d = float("nan")
    while time.monotonic() < deadline:
        big = [t for t, mesh in frames[mark:] if mesh]
        if big:
            t3d = 1e3 * (big[0] - t0)
            break
        time.sleep(0.02)
    return ts, tall, t3d


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--edits", type=int, default=8)
    ap.add_argument("--animation", action="store_true")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    port = free_port()
    cmd = [sys.executable, str(ROOT / "run_dashboard.py"), "--port", str(port)] + ([] if args.animation else
                                                                                    ["--no-animation"])
    env = dict(os.environ, NUMBA_CACHE_DIR=str(ROOT / ".numba_cache"))
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        for line in proc.stdout:
            if "spurdyn dashboard on" in line:
                break
        with sync_playwright() as p:
            ctx, page = open_page(p, None, width=1600, height=1000, timeout_ms=120_000, prefix="spurdyn-bench-")
            frames: list = []
            page.on("websocket", lambda ws: ws.on("framereceived", lambda d: frames.append(
                (time.monotonic(), has_mesh(d)))))
            page.goto(f"http://127.0.0.1:{port}/")
            page.locator("label", has_text="Torque (N m)").wait_for()
            page.wait_for_function("() => document.body.innerText.includes('sweep done')", timeout=180_000)
            page.get_by_text("Stiffness / STE", exact=True).click()
            page.wait_for_function(f"() => !!({STIFF})()")
            page.get_by_text("Gear data (drawing)", exact=True).click()
            page.get_by_text("Pinion", exact=True).click()
            time.sleep(1.0)
            width = box(page, "Face width b (mm)", 0)
            torque = page.locator("label", has_text="Torque (N m)").first.get_attribute("for")
            torque = page.locator(f'[id="{torque}"]').locator("xpath=..").locator("input.mantine-NumberInput-input")
            gear, base = [], []
            for i in range(args.edits):
                time.sleep(1.5)  # the debounced sweep of the previous edit
                gear.append(measure(page, frames, width, f"{19.5 - 0.5 * i:.1f}", True))
                time.sleep(1.5)
                base.append(measure(page, frames, torque, f"{460 - 7 * i}", False))
                print(f"  edit {i}: gear {gear[-1][0]:.0f}/{gear[-1][1]:.0f}/{gear[-1][2]:.0f} ms, "
                      f"torque {base[-1][0]:.0f}/{base[-1][1]:.0f}/{base[-1][2]:.0f} ms  (stiffness/plots/3D)",
                      flush=True)
            ctx.close()
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    g, b = np.array(gear), np.array(base)
    load = os.getloadavg()
    print(f"load average {load[0]:.1f} {load[1]:.1f}; animation {'on' if args.animation else 'off'}; "
          f"headless Chromium 1600x1000, software WebGL; {args.edits} edits")
    for j, what in enumerate(("stiffness plot", "every visible plot", "3D meshes sent")):
        gm = np.nanmedian(g[:, j])
        if j == 2:  # a torque change sends no meshes: no baseline for this one
            print(f"{what:28s} gear change median {gm:6.0f} ms (max {np.nanmax(g[:, j]):.0f})")
            continue
        bm = np.nanmedian(b[:, j])
        print(f"{what:28s} gear change median {gm:6.0f} ms (max {np.nanmax(g[:, j]):.0f}); torque change "
              f"{bm:6.0f} ms; ratio {gm / bm:.2f}")


if __name__ == "__main__":
    main()
