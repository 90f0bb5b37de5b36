"""Dashboard timings in a real browser: slider release → redraw with the 3D animation on and off, payload sizes,
page frame rate, server CPU per client.

    .venv/bin/python benchmarks/bench_dashboard.py [--clicks 12] [--idle-s 20] [--readers 1,5,10] [--root DIR]

Starts run_dashboard.py (animation ON, the default) on a free port, drives headless Chromium (Debian's
/usr/bin/chromium through Playwright; software WebGL, SwiftShader) and prints, for the animation on and then off in
the same run (and as the ratio on/off):
- slider release → time-history redraw and → every visible plot redrawn (the time history and the
  amplitude–frequency diagram's speed marker), median / p90 / max over clicks on the speed slider; the baseline
  measured in the same run: the solver's own point solve of the same case, as a ratio;
- the page's frame rate (requestAnimationFrame callbacks a second: how responsive the page is) and the 3D frames
  it drew a second;
- all that also with the animation on at full 3D (the "Cheap 3D" override off: how a software-rendering browser
  was served before dashboard/render_mode.py), in the same run;
- server CPU (% of one core, the server and its two solver processes) with one idle browser, and with 1/5/10 raw
  websocket readers and the animation on (per reader: the slope);
- websocket bytes per update and of the first load.
``--root DIR`` serves another checkout (e.g. a worktree of an older commit) to compare before/after.
``--lecture`` measures the lecture hall instead (benchmarks/lecture_timings.py): presenter → viewer redraw with
``--viewers N`` (one browser + raw clients) and torque → amplitude–frequency redraw (coarse, then fine), the
animation on and off.
Load on a shared machine moves every figure: the load average is printed with them.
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
PLOT = ".js-plotly-plot .scatterlayer path.js-line"
# Arms the timers for one click: t0 at pointerup; t1 when the time history's line changed; tall when every visible
# plot (offsetParent set, not in a hidden tab) shows a changed trace or shape (the diagram's speed marker).
ARM = """() => { window.__t0 = null; window.__t1 = null; window.__tall = null;
    const sig = (p) => Array.from(p.querySelectorAll('.scatterlayer path, .shapelayer path'))
        .map((n) => (n.getAttribute('d') || '') + (n.getAttribute('transform') || '')).join('|');
    const plots = Array.from(document.querySelectorAll('.js-plotly-plot'))
        .filter((p) => p.offsetParent !== null && p.getBoundingClientRect().height > 0);
    const before = plots.map(sig), done = plots.map(() => false);
    const d0 = document.querySelector('%s').getAttribute('d');
    window.__nplots = plots.length;
    document.addEventListener('pointerup', () => { window.__t0 = performance.now(); }, {capture: true, once: true});
    const obs = new MutationObserver((muts) => {
        const now = performance.now();
        const q = document.querySelector('%s');
        if (window.__t1 === null && q && q.getAttribute('d') !== d0) window.__t1 = now;
        for (let i = 0; i < plots.length; i++)
            if (!done[i] && muts.some((m) => plots[i].contains(m.target)) && sig(plots[i]) !== before[i]) done[i] = true;
        if (window.__tall === null && done.every((x) => x)) window.__tall = now;
        if (window.__t1 !== null && window.__tall !== null) obs.disconnect(); });
    obs.observe(document.body, {subtree: true, attributes: true, childList: true}); }""" % (PLOT, PLOT)
MODES = ("on", "on-full", "off")  # animation on (cheap 3D if the browser renders in software), on at full 3D, off
CHEAP_LABEL = "Cheap 3D"  # dashboard/render_mode.py (not imported: --root may be older)
RENDER_STATE = """() => { const s = window.__spurdynRenderState || {};
    return {renderer: s.renderer || 'not reported (no render report on this checkout)', cheap: !!s.cheap}; }"""
# 3D frames the page drew a second over 5 s (the render-mode script counts them; 0 without it)
DRAWN = """() => new Promise((done) => { const s = window.__spurdynRenderState; if (!s) return done(0);
    const n0 = s.drawn, t0 = performance.now(); setTimeout(() => done(1000 * (s.drawn - n0) / (performance.now() - t0)),
    5000); })"""
FPS = """() => new Promise((done) => { let n = 0; const t0 = performance.now();
    const tick = () => { n++; if (performance.now() - t0 < 5000) requestAnimationFrame(tick);
                         else done(1000 * n / (performance.now() - t0)); };
    requestAnimationFrame(tick); })"""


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


def clicks(page, slider, n: int, seed: int) -> tuple[list, list]:
    """(release → time history ms, release → every visible plot ms) over n clicks at random places on the track."""
    t_time, t_all = [], []
    for frac in np.random.default_rng(seed).uniform(0.05, 0.95, n):
        # read the track's place each time: the status line above it wraps to more or fewer lines as it changes,
        # and a click on "Animate 3D" further down scrolled the panel (the track was then above the window)
        slider.scroll_into_view_if_needed()
        bb = slider.bounding_box()
        page.evaluate(ARM)
        page.mouse.click(bb["x"] + frac * bb["width"], bb["y"] + bb["height"] / 2)
        try:
            page.wait_for_function("() => window.__t0 !== null && window.__t1 !== null && window.__tall !== null",
                                   timeout=30_000)
            t_time.append(page.evaluate("() => window.__t1 - window.__t0"))
            t_all.append(page.evaluate("() => window.__tall - window.__t0"))
        except Exception:  # same value as before (no redraw), or a plot that did not change
            log(f"  click at {frac:.2f}: no redraw within 30 s",
                page.evaluate("() => [window.__t0, window.__t1, window.__tall, window.__nplots]"))
        time.sleep(1.5)  # the user reads the plot; the animation resumes meanwhile
    return t_time, t_all


def log(*a) -> None:
    print(*a, file=sys.stderr, flush=True)


def stats(ms) -> str:
    a = np.asarray(ms)
    if not len(a):
        return "no samples"
    return f"median {np.median(a):.0f} ms, p90 {np.percentile(a, 90):.0f} ms, max {a.max():.0f} ms (n = {len(a)})"


async def _readers(url: str, n: int, seconds: float, pids) -> float:
    """Server CPU % while n raw websocket readers take the stream (they are connections, not viser clients)."""
    import asyncio

    import viser
    import websockets

    async def read(ws):
        try:
            async for _ in ws:
                pass
        except websockets.ConnectionClosed:
            pass

    socks = [await websockets.connect(url, subprotocols=[f"viser-v{viser.__version__}"], max_size=None)
             for _ in range(n)]
    tasks = [asyncio.ensure_future(read(ws)) for ws in socks]
    await asyncio.sleep(3.0)  # the first-load backlog (plotly.js, the scene) is read before measuring
    c0, t0 = cpu_seconds(pids), time.monotonic()
    await asyncio.sleep(seconds)
    cpu = 100.0 * (cpu_seconds(pids) - c0) / (time.monotonic() - t0)
    for ws in socks:
        await ws.close()
    for t in tasks:
        t.cancel()
    return cpu


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--clicks", type=int, default=12)
    ap.add_argument("--idle-s", type=float, default=20.0)
    ap.add_argument("--readers", default="1,5,10", help="raw websocket reader counts for the CPU figure ('' skips)")
    ap.add_argument("--root", default=str(ROOT), help="the checkout whose run_dashboard.py is served")
    ap.add_argument("--lecture", action="store_true", help="the lecture-hall timings instead (lecture_timings.py)")
    ap.add_argument("--viewers", type=int, default=10, help="--lecture: viewers (1 browser + raw clients)")
    ap.add_argument("--torques", type=int, default=4, help="--lecture: torque steps per mode")
    ap.add_argument("--modes", default=None, help="animation modes to run, in order (default: "
                    f"{','.join(MODES)}; with --lecture: on,off)")
    args = ap.parse_args()
    modes = [m.strip() for m in (args.modes or ("on,off" if args.lecture else ",".join(MODES))).split(",") if m.strip()]
    allowed = ("on", "off") if args.lecture else MODES
    if not modes or any(m not in allowed for m in modes):
        ap.error(f"--modes: one or more of {', '.join(allowed)}, got {args.modes!r}")
    args.modes = ",".join(modes)
    if args.lecture:
        return lecture(args)
    import asyncio

    from playwright.sync_api import sync_playwright

    root = Path(args.root).resolve()
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = dict(os.environ, NUMBA_CACHE_DIR=os.environ.get("NUMBA_CACHE_DIR") or str(root / ".numba_cache"))
    loads = [os.getloadavg()[0]]
    proc = subprocess.Popen([sys.executable, str(root / "run_dashboard.py"), "--port", str(port)],
                            cwd=root, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    while "spurdyn dashboard on" not in (proc.stdout.readline() or "spurdyn dashboard on"):
        pass
    base_ms = baseline_solve_ms()
    res = {}
    try:
        with sync_playwright() as p:
            ctx, page = open_page(p, None, width=1600, height=900)
            frames: list[int] = []
            page.on("websocket", lambda ws: ws.on("framereceived", lambda d: frames.append(len(d))))
            t0 = time.monotonic()
            page.goto(f"http://127.0.0.1:{port}/")
            page.wait_for_function(f"() => (document.querySelector('{PLOT}')?.getAttribute('d') || '').length > 100",
                                   timeout=300_000)
            res["first"] = time.monotonic() - t0
            log(f"first plot after {res['first']:.1f} s")
            page.wait_for_function("() => document.body.innerText.includes('sweep done')", timeout=300_000)
            time.sleep(2.0)
            n_load, load_bytes = len(frames), sum(frames)
            uuid = page.locator("label", has_text="Speed Ω").first.get_attribute("for")
            track = page.locator(f'[id="{uuid}"]')
            pids = family(proc.pid)
            animate = page.locator("label", has_text="Animate 3D").first
            cheap = page.locator("label", has_text=CHEAP_LABEL).first
            res["render"] = page.evaluate(RENDER_STATE)
            full_3d = False  # the "Cheap 3D" override switched off (on-full)
            for mode in modes:
                if mode == "on-full":  # the user's override: the software browser's full 3D (as before the mode)
                    if res["render"]["cheap"]:
                        cheap.click()
                        full_3d = True
                    time.sleep(2.0)
                if mode == "off":
                    if full_3d:
                        cheap.click()  # the cheap mode back on for the animation-off run (as a user would see it)
                        full_3d = False
                    animate.click()
                    time.sleep(2.0)
                loads.append(os.getloadavg()[0])
                res[f"render_{mode}"] = page.evaluate(RENDER_STATE)
                res[f"fps_{mode}"] = page.evaluate(FPS)
                res[f"drawn_{mode}"] = page.evaluate(DRAWN)
                f0 = len(frames)
                res[f"time_{mode}"], res[f"all_{mode}"] = clicks(page, track, args.clicks, seed=0)
                res[f"bytes_{mode}"] = sum(frames[f0:])
                res[f"nplots_{mode}"] = page.evaluate("() => window.__nplots")
                res[f"cpu_{mode}"] = cpu_percent(pids, args.idle_s)
                log(f"animation {mode}: {stats(res[f'all_{mode}'])}")
            if "off" in modes:
                animate.click()  # on again for the readers
            res["mem"] = rss_mb(pids)
            ctx.close()
        time.sleep(2.0)
        res["readers"] = {}
        for n in [int(x) for x in args.readers.split(",") if x.strip()]:
            loads.append(os.getloadavg()[0])
            res["readers"][n] = asyncio.run(_readers(f"ws://127.0.0.1:{port}/", n, args.idle_s, pids))
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    loads.append(os.getloadavg()[0])
    print(f"machine: {os.cpu_count()} cores; load average (1 min) during the run {min(loads):.1f}-{max(loads):.1f}; "
          f"served from {root}")
    print(f"first plot after {res['first']:.1f} s; first load {load_bytes / 1e6:.2f} MB in {n_load} websocket messages")
    r = res["render"]
    print(f"browser renderer: {r['renderer']}; cheap 3D mode {'on' if r['cheap'] else 'off'} "
          f"(set by the server from the page's report; dashboard/render_mode.py)")
    for mode in modes:
        print(f"animation {mode}: cheap 3D {'on' if res[f'render_{mode}']['cheap'] else 'off'}; 3D frames drawn "
              f"{res[f'drawn_{mode}']:.1f} /s")
        print(f"animation {mode}: release -> time-history redraw {stats(res[f'time_{mode}'])}")
        print(f"animation {mode}: release -> every visible plot ({res[f'nplots_{mode}']}) redrawn "
              f"{stats(res[f'all_{mode}'])}")
        print(f"animation {mode}: page frame rate {res[f'fps_{mode}']:.0f} /s; server CPU, one idle browser "
              f"{res[f'cpu_{mode}']:.1f} % of one core; websocket {res[f'bytes_{mode}'] / 1e3:.0f} kB during the clicks")
    for key in ("time", "all"):
        off = np.median(res.get(f"{key}_off") or [np.nan])
        for mode in [m for m in ("on", "on-full") if m in modes]:
            on = np.median(res[f"{key}_{mode}"] or [np.nan])
            print(f"ratio animation {mode} / off, median release -> "
                  f"{'time history' if key == 'time' else 'every plot'}: {on / off:.2f}")
    print(f"baseline (same run): point solve of the same case in-process {base_ms:.1f} ms -> "
          f"end-to-end (animation on) / solve = {np.median(res.get('time_on') or [np.nan]) / base_ms:.1f}x")
    if res["readers"]:
        ns = sorted(res["readers"])
        line = ", ".join(f"{n}: {res['readers'][n]:.1f} %" for n in ns)
        slope = (np.polyfit(ns, [res["readers"][n] for n in ns], 1)[0] if len(ns) > 1 else float("nan"))
        print(f"server CPU with the animation on and N raw websocket readers (no browser): {line}; "
              f"{slope:.2f} % of a core per reader")
    print(f"server memory (RSS, server + 2 solver processes): {res['mem']:.0f} MB")
    return 0


def lecture(args) -> int:
    sys.path.insert(0, str(ROOT / "tests"))
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import lecture_timings

    results = {}
    for mode in [m.strip() for m in args.modes.split(",") if m.strip()]:
        results[mode] = lecture_timings.run(viewers=args.viewers, clicks=args.clicks, torques=args.torques,
                                            animation=mode == "on", log=log)
        log(f"animation {mode} done")
    print(f"machine: {os.cpu_count()} cores; served from {ROOT}")
    for line in lecture_timings.report(results, args.viewers):
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
