"""The software-WebGL cheap 3D mode (dashboard/render_mode.py) measured in headless Chromium (SwiftShader).

    .venv/bin/python benchmarks/bench_render_mode.py [--rounds 2 --clicks 5]      # cheap vs full 3D, one page
    .venv/bin/python benchmarks/bench_render_mode.py --frames adaptive,1,0.5,0.25  # where a 3D frame's cost goes

The A/B: one server (animation on), one page 1600×900 in the cheap mode the server put it in; rounds of clicks on
the speed slider alternate the cheap mode and full 3D (the "Cheap 3D" override), release → every visible plot
redrawn (bench_dashboard.py's timers) and the 3D frames the page drew a second. ``--frames``: for each viser
``?fixedDpr=`` value a fresh page; the page's requestAnimationFrame rate and main-thread time per callback, and the
CPU of Chromium's renderer and GPU processes (/proc). The load average is printed: it moves every figure.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests"))
import bench_dashboard as bd  # noqa: E402
import bench_load  # noqa: E402
from browser_pages import open_page  # noqa: E402

# times each requestAnimationFrame callback (installed before the page's own scripts)
RAF_TIMER = """(() => { const raf = window.requestAnimationFrame.bind(window); window.__raf = {n: 0, busy: 0};
  window.requestAnimationFrame = (cb) => raf((t) => { const t0 = performance.now();
     try { cb(t); } finally { window.__raf.n++; window.__raf.busy += performance.now() - t0; } }); })();"""


def ticks(pid: int) -> int:
    try:
        f = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return int(f[11]) + int(f[12])
    except (OSError, IndexError):
        return 0


def chrome_cpu(tag: str, seconds: float) -> dict:
    """% of one core of the GPU and renderer processes of the Chromium whose profile path contains ``tag``."""
    out = subprocess.run(["ps", "-eo", "pid=,args="], capture_output=True, text=True).stdout
    procs: dict = {}
    for line in out.splitlines():
        pid, _, args = line.strip().partition(" ")
        if tag in args:
            kind = "gpu" if "--type=gpu-process" in args else "renderer" if "--type=renderer" in args else "other"
            procs.setdefault(kind, []).append(int(pid))
    c0, t0 = {k: sum(map(ticks, v)) for k, v in procs.items()}, time.monotonic()
    time.sleep(seconds)
    dt = time.monotonic() - t0
    return {k: 100 * (sum(map(ticks, v)) - c0[k]) / os.sysconf("SC_CLK_TCK") / dt for k, v in procs.items()}


def frames(p, url: str, dprs: list[str]) -> None:
    for dpr in dprs:
        tag = f"spurdyn-frames-{dpr}-"
        ctx, page = open_page(p, None, width=1600, height=900, prefix=tag, timeout_ms=300_000)
        page.add_init_script(RAF_TIMER)
        page.goto(url + ("" if dpr == "adaptive" else f"?fixedDpr={dpr}"))
        page.wait_for_function("() => document.body.innerText.includes('sweep done')", timeout=300_000)
        page.evaluate("() => window.__spurdynRender && __spurdynRender(0, 0, null)")  # full 3D: the DPR alone
        time.sleep(3.0)
        page.evaluate("() => { window.__raf.n = 0; window.__raf.busy = 0; }")
        t0 = time.monotonic()
        cpu = chrome_cpu(tag, 8.0)
        r = page.evaluate("() => window.__raf")
        dt = time.monotonic() - t0
        print(f"fixedDpr {dpr}: {r['n'] / dt:.1f} frames/s, main thread {r['busy'] / max(1, r['n']):.1f} ms a frame; "
              f"CPU GPU process {cpu.get('gpu', 0):.0f} %, renderer {cpu.get('renderer', 0):.0f} %; "
              f"load {os.getloadavg()[0]:.1f}", flush=True)
        ctx.close()


def ab(p, url: str, rounds: int, n: int) -> None:
    res, th, loads = {"cheap": [], "full": []}, {"cheap": [], "full": []}, []
    ctx, page = open_page(p, url, width=1600, height=900, prefix="spurdyn-ab-", timeout_ms=300_000)
    page.wait_for_function("() => document.body.innerText.includes('sweep done')", timeout=300_000)
    page.wait_for_function("() => window.__spurdynRenderState && window.__spurdynRenderState.cheap", timeout=60_000)
    track = page.locator(f'[id="{page.locator("label", has_text="Speed Ω").first.get_attribute("for")}"]')
    for r in range(rounds):
        for mode in ("cheap", "full"):
            want = mode == "cheap"
            if page.evaluate("() => window.__spurdynRenderState.cheap") != want:
                page.locator("label", has_text=bd.CHEAP_LABEL).first.click()
                page.wait_for_function(f"() => window.__spurdynRenderState.cheap === {str(want).lower()}",
                                       timeout=30_000)
            time.sleep(2.0)
            d0, t0 = page.evaluate("() => window.__spurdynRenderState.drawn"), time.monotonic()
            tt, ta = bd.clicks(page, track, n, seed=100 * r + (mode == "full"))
            drawn = (page.evaluate("() => window.__spurdynRenderState.drawn") - d0) / (time.monotonic() - t0)
            res[mode] += ta
            th[mode] += tt
            loads.append(os.getloadavg()[0])
            print(f"round {r} {mode}: 3D frames drawn {drawn:.1f}/s; every plot {[round(x) for x in ta]} ms",
                  flush=True)
    ctx.close()
    print(f"machine: {os.cpu_count()} cores; load average during the clicks {min(loads):.1f}-{max(loads):.1f}")
    for m in res:
        print(f"{m}: release -> every plot {bd.stats(res[m])}; time history {bd.stats(th[m])}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--clicks", type=int, default=5)
    ap.add_argument("--frames", default="", help="fixedDpr values (adaptive, 1, 0.5 …): the frame-cost probe")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    server = bench_load.Server()  # the animation on (the default)
    try:
        with sync_playwright() as p:
            if args.frames:
                frames(p, server.url, [x.strip() for x in args.frames.split(",") if x.strip()])
            else:
                ab(p, server.url, args.rounds, args.clicks)
    finally:
        server.stop()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
