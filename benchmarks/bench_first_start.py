"""First start of the dashboard on a fresh clone, after the README's install, against a warm start in the same run.

    .venv/bin/python benchmarks/bench_first_start.py [--cold]

1. ``git clone`` this checkout's HEAD into a temporary folder (a fresh clone: no .numba_cache).
2. The install step's last action, as the Makefile runs it: ``python -m solver.precompile`` with the clone's
   NUMBA_CACHE_DIR (timed: that is what the install now costs extra). The pip part of the install is not
   repeated: this venv is used (assumption: the installed packages do not change the start-up time).
3. First start: ``run_dashboard.py`` from the clone (animation on, the default); headless Chromium opens the page
   as soon as the server prints its address; timed from the server's launch to the first time-history line drawn
   (what a user sees after ``make dashboard``), and split at the printed address. The page logs its status line
   itself (STATUS_LOG), in both starts alike.
4. Warm start: the same again (the second start of the same clone), and the ratio first / warm.
With ``--cold``: also a start from a second clone with no install step (an empty numba cache), as before this
change, showing what the page says while it compiles.
Prints the machine and the load average with the figures.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from browser_pages import open_page  # noqa: E402  (Chromium's path, flags and a fresh profile)
PLOT = ".js-plotly-plot .scatterlayer path.js-line"
# What the page says while the solver gets ready, logged by the page itself 4 times a second from the status
# panel's text (textContent: no layout forced). Python polling it once a second, as this bench did before, saw the
# first plot up to a second late and made the first start look slower than the warm one.
STATUS_LOG = """(() => { window.__spurdynStatusLog = []; let last = null;
    const scan = () => {
        const head = Array.from(document.querySelectorAll('b')).find((b) => b.textContent === 'Status:');
        const line = head ? Array.from(head.parentElement.childNodes).map((n) => n.textContent.trim())
            .filter((x) => x).join(' | ') : (document.body && document.body.textContent.includes('Status') ?
            '(the GUI is on screen)' : null);
        if (line !== null && line !== last) { window.__spurdynStatusLog.push([Date.now(), line]); last = line; }
        const plot = document.querySelector('%s');
        if (!plot || (plot.getAttribute('d') || '').length <= 100) setTimeout(scan, 250); };
    scan(); })()""" % PLOT


def clone(dest: Path) -> Path:
    subprocess.run(["git", "clone", "--quiet", "--no-hardlinks", str(ROOT), str(dest)], check=True)
    return dest


def precompile(root: Path) -> float:
    t0 = time.monotonic()
    out = subprocess.run([sys.executable, "-m", "solver.precompile"], cwd=root, check=True, capture_output=True,
                         text=True, env=dict(os.environ, NUMBA_CACHE_DIR=str(root / ".numba_cache"),
                                             PYTHONPATH=str(root)))
    print("  install step:", out.stdout.strip())
    return time.monotonic() - t0


def start(p, root: Path, *, watch_status: bool = False) -> dict:
    """Seconds from launching the server to its address printed, and to the first plot in the browser."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(root / ".numba_cache"), PYTHONUNBUFFERED="1")
    t0, t0_wall = time.monotonic(), time.time()
    proc = subprocess.Popen([sys.executable, str(root / "run_dashboard.py"), "--port", str(port)], cwd=root,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out = {}
    try:
        while "spurdyn dashboard on" not in (proc.stdout.readline() or "spurdyn dashboard on"):
            pass
        out["address_s"] = time.monotonic() - t0
        ctx, page = open_page(p, None, width=1600, height=900)
        if watch_status:  # the page logs what it says; the plot wait below is the same as the warm start's
            page.add_init_script(STATUS_LOG)
        page.goto(f"http://127.0.0.1:{port}/")
        page.wait_for_function(f"() => (document.querySelector('{PLOT}')?.getAttribute('d') || '').length > 100",
                               timeout=600_000)
        out["first_plot_s"] = time.monotonic() - t0
        # the page's times are the wall clock's (same machine): performance.now()'s origin is not the goto call
        out["status"] = [(ms / 1000.0 - t0_wall, line) for ms, line in
                         (page.evaluate("() => window.__spurdynStatusLog || []") if watch_status else [])]
        ctx.close()
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cold", action="store_true", help="also a start with an empty numba cache (slow: minutes)")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    loads = [os.getloadavg()[0]]
    tmp = Path(tempfile.mkdtemp(prefix="spurdyn-first-start-"))
    root = clone(tmp / "fresh")
    install_s = precompile(root)
    loads.append(os.getloadavg()[0])
    with sync_playwright() as p:
        first = start(p, root, watch_status=True)
        loads.append(os.getloadavg()[0])
        warm = start(p, root, watch_status=True)  # the same page-side log, so both starts pay for it
        loads.append(os.getloadavg()[0])
        cold = start(p, clone(tmp / "cold"), watch_status=True) if args.cold else None
        loads.append(os.getloadavg()[0])
    print(f"machine: {os.cpu_count()} cores; load average (1 min) during the run {min(loads):.1f}-{max(loads):.1f}")
    print(f"install step (solver.precompile in the fresh clone): {install_s:.1f} s")
    for name, r in (("first start after the install", first), ("warm start (second start)", warm),
                    ("cold start, no install step", cold)):
        if r is None:
            continue
        print(f"{name}: address printed after {r['address_s']:.1f} s, first plot on screen after "
              f"{r['first_plot_s']:.1f} s")
        for t, line in r.get("status", []):
            print(f"    at {t:5.1f} s the page said: {line.strip()}")
    print(f"ratio first start / warm start (first plot): {first['first_plot_s'] / warm['first_plot_s']:.2f}")
    if cold is not None:
        print(f"ratio cold start / first start after the install: {cold['first_plot_s'] / first['first_plot_s']:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
