"""Lecture-hall timings for ``bench_dashboard.py --lecture``: presenter → viewer redraw with N viewers, and torque
→ amplitude–frequency redraw (coarse pass, then fine), in a real browser viewer, the animation on and off.

The room: ``run_dashboard.py --mode shared`` with a presenter key; the presenter and N − 1 viewers are raw
websocket clients (tests/viser_client.py speaks viser's protocol; a browser per viewer would measure SwiftShader,
not the dashboard, on 2 cores), plus one headless Chromium viewer (1600×900, software WebGL) whose page
timestamps its own redraws. One clock: Date.now() in the page, time.time() here (same machine).

* presenter → viewer: the presenter sets a new speed; the browser's time-history line changes (its title names the
  new speed); the raw viewers' arrival of that figure is the server's fan-out, measured beside it.
* follow: the presenter's tab report and camera message -> the browser viewer's tab selected, its own camera
  message with the new pose (the browser reports its camera as it moves).
* torque → amplitude–frequency: the presenter sets a new torque; the diagram's title turns "(refining…)" (the
  coarse pass: a single change is swept at once, the case-change debounce's leading edge,
  dashboard/session_requests.py) and then back (the fine pass). Each step's send time and redraws are logged
  (stderr), to line up with a server-side trace.
"""
from __future__ import annotations

import os
import random
import time

import numpy as np

import bench_load
import viser_client as vc

KEY = "bench-lecture-key-4821"
TORQUE_LABEL = "Torque (N m)"
# The page's own timestamps: when the time history's title shows ``want``, and when the diagram's title first
# says "refining" after arming (coarse) and then no longer does (fine).
ARM_JS = """(want) => { window.__th = null; window.__coarse = null; window.__fine = null;
    const title = (prefix) => Array.from(document.querySelectorAll('.js-plotly-plot .gtitle'))
        .map((g) => g.textContent).find((t) => t.startsWith(prefix)) || '';
    const obs = new MutationObserver(() => { const now = Date.now();
        if (want && window.__th === null && title('Time history at').includes('Ω = ' + want + ':')) window.__th = now;
        const af = title('Amplitude');
        if (window.__coarse === null && af.includes('refining')) window.__coarse = now;
        if (window.__coarse !== null && window.__fine === null && af && !af.includes('refining')) window.__fine = now;
    });
    obs.observe(document.body, {subtree: true, childList: true, characterData: true}); window.__obs = obs; }"""


def _stats(xs) -> str:
    a = np.asarray([x for x in xs if x is not None], float)
    if not len(a):
        return "no samples"
    return f"median {np.median(a):.0f} ms, p90 {np.percentile(a, 90):.0f} ms, max {a.max():.0f} ms (n = {len(a)})"


def run(*, viewers: int = 10, clicks: int = 8, torques: int = 4, animation: bool = True, log=print) -> dict:
    """One room, one mode; returns the samples (ms) and the load averages seen."""
    from playwright.sync_api import sync_playwright

    args = ("--mode", "shared") + (() if animation else ("--no-animation",))
    server = bench_load.Server(*args, env={"SPURDYN_PRESENTER_KEY": KEY})
    loop = vc.Loop()
    out = {"th": [], "fanout": [], "tab": [], "camera": [], "coarse": [], "fine": [], "coarse_raw": [], "fine_raw": [],
           "loads": [os.getloadavg()[0]]}
    try:
        raws = vc.connect_many(loop, server.url, max(1, viewers))  # presenter + viewers - 1 raw ones
        presenter, raw_viewers = raws[0], raws[1:]
        bench_load.wait_first_plot(loop, raws)
        bench_load.unlock(loop, presenter, KEY)
        with sync_playwright() as p:
            cams: list = []  # (time.time(), position) of each camera message the browser sends
            ctx, page = bench_load.open_page(p, server.url, width=1600, height=900, timeout_ms=120_000,
                                             prefix="spurdyn-lecture-", before_goto=lambda page: page.on(
                                                 "websocket", lambda ws: ws.on("framesent",
                                                                               lambda data: camera_sent(cams, data))))
            page.wait_for_function("() => document.body.textContent.includes('sweep done')", timeout=300_000)
            time.sleep(2.0)
            rng = random.Random(3)
            speed_uuid = presenter.find(bench_load.SPEED_LABEL).uuid
            for _ in range(clicks):
                v = round(rng.uniform(0.7, 2.3), 3)
                want = f"{v:.3f}"
                page.evaluate(ARM_JS, want)
                n0 = [len(c.plot_updates) for c in raw_viewers]
                t_wall, t_perf = time.time(), time.perf_counter()
                loop.run(presenter.set_value(speed_uuid, v))
                try:
                    page.wait_for_function("() => window.__th !== null", timeout=30_000)
                    out["th"].append(page.evaluate("() => window.__th") - 1e3 * t_wall)
                except Exception:
                    log(f"  speed {want}: the viewer's time history did not change within 30 s")
                for c, n in zip(raw_viewers, n0):
                    hit = next((t for t, _, title in c.plot_updates[n:] if f"Ω = {want}:" in title), None)
                    if hit is not None:
                        out["fanout"].append(1e3 * (hit - t_perf))
                out["loads"].append(os.getloadavg()[0])
                time.sleep(1.5)
            out["tab"], out["camera"] = follow_latencies(page, loop, presenter, cams, n=max(3, clicks // 2), log=log)
            torque_uuid = presenter.find(TORQUE_LABEL).uuid
            for k in range(torques):
                page.evaluate(ARM_JS, "")
                n0 = [len(c.plot_updates) for c in raw_viewers]
                t_wall, t_perf = time.time(), time.perf_counter()
                loop.run(presenter.set_value(torque_uuid, float(300 + 60 * k)))
                try:
                    page.wait_for_function("() => window.__fine !== null", timeout=120_000)
                    out["coarse"].append(page.evaluate("() => window.__coarse") - 1e3 * t_wall)
                    out["fine"].append(page.evaluate("() => window.__fine") - 1e3 * t_wall)
                    log(f"  torque step {k}: sent at {t_wall:.3f} (time.time()); coarse drawn +{out['coarse'][-1]:.0f} ms, "
                        f"fine +{out['fine'][-1]:.0f} ms")
                except Exception:
                    log(f"  torque step {k}: no coarse-then-fine redraw within 120 s")
                if raw_viewers:
                    ups = [(t, title) for t, _, title in raw_viewers[0].plot_updates[n0[0]:]
                           if title.startswith("Amplitude")]
                    tc = next((t for t, title in ups if "refining" in title), None)
                    tf = next((t for t, title in ups if tc is not None and t > tc and "refining" not in title), None)
                    out["coarse_raw"].append(None if tc is None else 1e3 * (tc - t_perf))
                    out["fine_raw"].append(None if tf is None else 1e3 * (tf - t_perf))
                out["loads"].append(os.getloadavg()[0])
                time.sleep(2.0)
            ctx.close()
    finally:
        loop.close()
        server.stop()
    return out


# Date.now() (one clock for every page on this machine) when the tab ``label`` of this page became the selected one
TAB_ARM_JS = """(label) => { window.__tabAt = null; const tab = document.querySelector(`[role=tab][title="${label}"]`);
    new MutationObserver(() => { if (window.__tabAt === null && tab.getAttribute('aria-selected') === 'true')
        window.__tabAt = Date.now(); }).observe(tab, {attributes: true}); }"""


def camera_sent(log, data) -> None:
    """Record (time.time(), position) of a camera message a page sent (Playwright's framesent)."""
    import msgspec

    try:
        msg = msgspec.msgpack.decode(data)
    except Exception:
        return
    if isinstance(msg, dict) and msg.get("type") == "ViewerCameraMessage":
        log.append((time.time(), tuple(round(x, 5) for x in msg["position"])))


def follow_latencies(page, loop, presenter, cams, *, n: int, log=print) -> tuple[list, list]:
    """The browser viewer follows the (raw) presenter: ms from the presenter's tab report to the viewer's tab
    selected, and from the presenter's camera message to the viewer's own camera message with the new pose."""
    from dashboard.classroom.follow import REPORT_LABEL

    report = presenter.find(REPORT_LABEL).uuid
    tabs, cams_ms = [], []
    for i in range(n):
        label = ("Phase portrait", "Spectrum", "Time history")[i % 3]
        page.evaluate(TAB_ARM_JS, label)
        t = time.time()
        loop.run(presenter.set_value(report, f"{label}|Amplitude–frequency#"))
        try:
            page.wait_for_function("() => window.__tabAt !== null", timeout=30_000)
            tabs.append(page.evaluate("() => window.__tabAt") - 1e3 * t)
        except Exception:
            log(f"  tab {label}: the viewer did not follow within 30 s")
        msg = vc.camera_message()
        msg["position"] = (0.3 * (i + 1), -0.4, 0.35 + 0.05 * i)
        msg["look_at"] = (0.05, 0.0, 0.0)
        before = cams[-1][1] if cams else None
        t = time.time()
        loop.run(presenter.send(msg))
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            page.wait_for_timeout(50)
            hit = next((tc for tc, pos in cams if tc >= t and pos != before), None)
            if hit is not None:
                cams_ms.append(1e3 * (hit - t))
                break
        else:
            log(f"  camera {i}: the viewer's camera did not move within 30 s")
        time.sleep(1.0)
    return tabs, cams_ms


def report(results: dict, viewers: int) -> list[str]:
    """The printed lines: each mode, then the ratio on/off."""
    lines = []
    for mode, r in results.items():
        lines.append(f"lecture, animation {mode} ({viewers} viewers: 1 headless Chromium + {viewers - 1} raw "
                     f"websocket clients; load average {min(r['loads']):.1f}-{max(r['loads']):.1f}):")
        lines.append(f"  presenter speed change -> browser viewer's time history redrawn: {_stats(r['th'])}")
        lines.append(f"  the same figure's arrival at the raw viewers (server fan-out): {_stats(r['fanout'])}")
        lines.append(f"  follow: presenter's tab -> viewer's tab {_stats(r['tab'])}; presenter's camera -> "
                     f"viewer's camera {_stats(r['camera'])}")
        lines.append(f"  torque change -> amplitude-frequency coarse pass in the browser: {_stats(r['coarse'])}; "
                     f"fine pass: {_stats(r['fine'])}")
        lines.append(f"  (at a raw viewer: coarse {_stats(r['coarse_raw'])}; fine {_stats(r['fine_raw'])})")
    if {"on", "off"} <= set(results):
        for key, what in (("th", "presenter -> viewer redraw"), ("coarse", "torque -> coarse diagram"),
                          ("fine", "torque -> fine diagram")):
            on = np.median([x for x in results["on"][key] if x is not None] or [np.nan])
            off = np.median([x for x in results["off"][key] if x is not None] or [np.nan])
            lines.append(f"ratio animation on / off, median {what}: {on / off:.2f}")
    return lines
