"""Dashboard timings in a real browser: slider release → time-history redraw, payload sizes, server CPU.

    .venv/bin/python benchmarks/bench_dashboard.py [--clicks 12] [--idle-s 20]

Starts run_dashboard.py (animation off) on a free port, drives headless Chromium (Debian's /usr/bin/chromium
through Playwright), and prints:
- release → redraw latency (ms) of the time-history plot after clicks on the speed slider (median, p90), and the
  baseline measured in the same run: the solver's own point solve (simulate) of the same case, as a ratio;
- websocket bytes per update and of the first load;
- server CPU (% of one core, the server and its two solver processes) idle with one browser, animation off and on.
Load on a shared machine moves every figure: the load average is printed with them.
"""
from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--enable-unsafe-swiftshader"]
PLOT = ".js-plotly-plot .scatterlayer path.js-line"


def cpu_seconds(pids) -> float:
    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for pid in pids:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / tick
        except (FileNotFoundError, IndexError):
            pass
    return total


def family(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout.split()
    return [pid] + [int(p) for p in out]


def rss_mb(pids) -> float:
    total = 0
    for pid in pids:
        try:
            for line in Path(f"/proc/{pid}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    total += int(line.split()[1])
        except FileNotFoundError:
            pass
    return total / 1024


def cpu_percent(pids, seconds: float) -> float:
    c0, t0 = cpu_seconds(pids), time.monotonic()
    time.sleep(seconds)
    return 100.0 * (cpu_seconds(pids) - c0) / (time.monotonic() - t0)


def baseline_solve_ms(n: int = 10) -> float:
    from dashboard.jobs import PointRequest, point
    from solver.case_io import load_case

    case = load_case("cnh-28-43")
    point(PointRequest(case, 1.0))
    times = []
    for sp in np.linspace(0.7, 2.3, n):
        t0 = time.perf_counter()
        point(PointRequest(case, float(sp)))
        times.append((time.perf_counter() - t0) * 1e3)
    return float(np.median(times))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--clicks", type=int, default=12)
    ap.add_argument("--idle-s", type=float, default=20.0)
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(ROOT / ".numba_cache"))
    proc = subprocess.Popen([sys.executable, str(ROOT / "run_dashboard.py"), "--port", str(port), "--no-animation"],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    while "spurdyn dashboard on" not in (proc.stdout.readline() or "spurdyn dashboard on"):
        pass
    base_ms = baseline_solve_ms()
    try:
        with sync_playwright() as p:
            ctx = p.chromium.launch_persistent_context(tempfile.mkdtemp(), executable_path="/usr/bin/chromium",
                                                       headless=True, args=ARGS,
                                                       viewport={"width": 1600, "height": 900})
            page = ctx.pages[0]
            frames: list[int] = []
            page.on("websocket", lambda ws: ws.on("framereceived", lambda d: frames.append(len(d))))
            t0 = time.monotonic()
            page.goto(f"http://127.0.0.1:{port}/")
            page.wait_for_function(f"() => (document.querySelector('{PLOT}')?.getAttribute('d') || '').length > 100",
                                   timeout=120_000)
            t_first = time.monotonic() - t0
            page.wait_for_function("() => document.body.innerText.includes('sweep done')", timeout=120_000)
            time.sleep(2.0)
            n_load, load_bytes = len(frames), sum(frames)
            uuid = page.locator("label", has_text="Speed Ω").first.get_attribute("for")
            bb = page.locator(f'[id="{uuid}"]').bounding_box()
            lat = []
            rng = np.random.default_rng(0)
            for frac in rng.uniform(0.05, 0.95, args.clicks):
                page.evaluate("""() => { window.__t0 = null; window.__t1 = null;
                    const d0 = document.querySelector('%s').getAttribute('d');
                    document.addEventListener('pointerup', () => { window.__t0 = performance.now(); },
                                              {capture: true, once: true});
                    const obs = new MutationObserver(() => { const q = document.querySelector('%s');
                        if (q && q.getAttribute('d') !== d0 && window.__t1 === null) {
                            window.__t1 = performance.now(); obs.disconnect(); } });
                    obs.observe(document.body, {subtree: true, attributes: true, childList: true}); }""" % (PLOT, PLOT))
                page.mouse.click(bb["x"] + frac * bb["width"], bb["y"] + bb["height"] / 2)
                try:
                    page.wait_for_function("() => window.__t1 !== null && window.__t0 !== null", timeout=30_000)
                    lat.append(page.evaluate("() => window.__t1 - window.__t0"))
                except Exception:
                    pass  # same value as before (no redraw)
                time.sleep(1.5)
            upd_bytes = (sum(frames) - load_bytes) / max(1, len(lat))
            pids = family(proc.pid)
            cpu_off = cpu_percent(pids, args.idle_s)
            page.locator("label", has_text="Animate 3D").first.click()
            time.sleep(2.0)
            cpu_on = cpu_percent(pids, args.idle_s)
            mem = rss_mb(pids)
            ctx.close()
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    lat_a = np.asarray(lat)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"first plot after {t_first:.1f} s; first load {load_bytes / 1e6:.2f} MB in {n_load} websocket messages")
    print(f"release -> time-history redraw over {len(lat_a)} clicks: median {np.median(lat_a):.0f} ms, "
          f"p90 {np.percentile(lat_a, 90):.0f} ms, max {lat_a.max():.0f} ms")
    print(f"baseline (same run): point solve of the same case in-process {base_ms:.1f} ms -> "
          f"end-to-end / solve = {np.median(lat_a) / base_ms:.1f}x")
    print(f"websocket bytes per point update (all five plots, status, 3D state): {upd_bytes / 1e3:.1f} kB")
    print(f"server CPU with one idle browser: animation off {cpu_off:.1f} %, on {cpu_on:.1f} % of one core")
    print(f"server memory (RSS, server + 2 solver processes): {mem:.0f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
