#!/usr/bin/env python3
"""Load test of the dashboard: N raw websocket clients (+ optional real browsers) while a presenter drags a slider.

    python benchmarks/bench_load.py --clients 30 --browsers 2 --seconds 300          # the issue's figure
    python benchmarks/bench_load.py --clients 8 --seconds 20                         # quick

What it does: starts ``run_dashboard.py`` in a subprocess on a free loopback port (animation off unless
``--animation``), connects the clients (tests/viser_client.py speaks viser's protocol), makes one of them the
presenter (unlocking with the key when the server has one) and moves the speed slider at 20 Hz (the browser's own
throttle) in a random walk, each value new to 3 decimals as far as possible. For every change it measures, at
every client, the time until a time-history figure arrives that shows this change or a later one (the
dashboard solves the newest value and drops stale ones, so a superseded change counts as answered by the later
figure). Also: server memory (VmRSS from /proc, psutil is not installed) at start, after connecting, at the end;
every exception or traceback in the server's output.

Prints the figures and, with ``--json OUT``, writes them. The test version is tests/test_classroom_load.py.
Timings are noisy on a shared machine: read p95 against the solver time printed beside it.
"""
from __future__ import annotations

import argparse
import json
import os
import random
import re
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT))

import viser_client as vc  # noqa: E402

from browser_pages import BROWSER_ARGS, CHROMIUM, PLOT_PATH, open_page  # noqa: E402,F401
SPEED_LABEL, KEY_LABEL, UNLOCK_LABEL = "Speed Ω", "Presenter key", "Unlock"
ERROR_PATTERN = re.compile(r"Traceback|Exception|Error:|ERROR", re.I)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rss_mb(pid: int) -> float:
    """Resident memory of a process in MB from /proc/<pid>/status (VmRSS, kB)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


class Server:
    """run_dashboard.py in a subprocess; its output goes to a log file that :meth:`log_errors` scans."""

    def __init__(self, *args: str, port: int | None = None, env: dict | None = None, ready_timeout_s: float = 120):
        self.port = port or free_port()
        self.url = f"http://127.0.0.1:{self.port}/"
        self.log_path = Path(tempfile.mkstemp(prefix="spurdyn-server-", suffix=".log")[1])
        self._log = open(self.log_path, "w", encoding="utf-8")
        # a worktree shares the main checkout's compiled kernels when NUMBA_CACHE_DIR says where they are
        cache = os.environ.get("NUMBA_CACHE_DIR") or str(ROOT / ".numba_cache")
        e = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONUNBUFFERED="1", **(env or {}))
        self.proc = subprocess.Popen([sys.executable, str(ROOT / "run_dashboard.py"), "--port", str(self.port),
                                      *args], cwd=ROOT, env=e, stdout=self._log, stderr=subprocess.STDOUT,
                                     text=True, start_new_session=True)
        deadline = time.monotonic() + ready_timeout_s
        while time.monotonic() < deadline:
            if "spurdyn dashboard on" in self.log_text():
                return
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited ({self.proc.returncode}):\n{self.log_text()}")
            time.sleep(0.1)
        self.stop()
        raise RuntimeError(f"server did not start:\n{self.log_text()}")

    def log_text(self) -> str:
        self._log.flush()
        return self.log_path.read_text(encoding="utf-8", errors="replace")

    def log_errors(self) -> list[str]:
        return [ln for ln in self.log_text().splitlines() if ERROR_PATTERN.search(ln)]

    def rss_mb(self) -> float:
        return rss_mb(self.proc.pid)

    def stop(self, timeout_s: float = 20) -> int | None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=5)
        self._log.close()
        return self.proc.returncode


def unlock(loop: vc.Loop, client: vc.RawClient, key: str, timeout_s: float = 20) -> None:
    """Become the presenter by typing the key into this client's own key box."""
    async def go():
        await vc.wait_until(lambda: client.has(KEY_LABEL), timeout_s)
        box = client.find(KEY_LABEL)
        await client.set_value(box.uuid, key)
        await client.click(client.find(UNLOCK_LABEL).uuid)
        ok = await vc.wait_until(lambda: bool(client.markdown_containing("have control")), timeout_s)
        if not ok:
            raise RuntimeError("could not unlock the presenter controls")
    loop.run(go(), timeout=timeout_s + 10)


def wait_first_plot(loop: vc.Loop, clients: list, timeout_s: float = 120) -> None:
    async def go():
        return await vc.wait_until(lambda: all(any(t.startswith("Time history at") for _, _, t in c.plot_updates)
                                               for c in clients), timeout_s)
    if not loop.run(go(), timeout=timeout_s + 10):
        raise RuntimeError("not every client received a first time-history plot")


def drive(loop: vc.Loop, presenter: vc.RawClient, seconds: float, rate_hz: float = 20.0, seed: int = 1,
          lo: float = 0.6, hi: float = 2.4) -> list[tuple[float, str]]:
    """Move the speed slider in a random walk for ``seconds``; returns [(perf_counter sent, "1.234")]."""
    rng = random.Random(seed)
    uuid = presenter.find(SPEED_LABEL).uuid
    sent: list[tuple[float, str]] = []
    used: set[str] = set()

    async def go():
        import asyncio

        v = 1.0
        t_end = time.perf_counter() + seconds
        period = 1.0 / rate_hz
        nxt = time.perf_counter()
        while time.perf_counter() < t_end:
            for _ in range(20):  # prefer a value not sent before (a cache hit would flatter the latency)
                cand = min(hi, max(lo, v + rng.uniform(-0.03, 0.03)))
                if f"{cand:.3f}" not in used:
                    break
            v = round(cand, 3)
            used.add(f"{v:.3f}")
            t = await presenter.set_value(uuid, v)
            sent.append((t, f"{v:.3f}"))
            nxt += period
            await asyncio.sleep(max(0.0, nxt - time.perf_counter()))
    loop.run(go(), timeout=seconds + 60)
    return sent


def latencies(sent: list[tuple[float, str]], arrivals: list[tuple[float, str, str]], t_cut: float) -> tuple[list, int]:
    """Latency of each change at one client, and how many changes sent before ``t_cut`` got no answer.

    A figure titled "Time history at Ω = v" arriving at time t answers every change i not yet answered with
    t_i < t whose index is <= the latest change j with value v sent before t.
    """
    times = [t for t, _ in sent]
    last_index: dict[str, list[int]] = {}
    for i, (_, v) in enumerate(sent):
        last_index.setdefault(v, []).append(i)
    out, answered = [], 0
    figs = sorted((t, title) for t, _, title in arrivals if title.startswith("Time history at Ω = "))
    for t_arr, title in figs:
        v = title[len("Time history at Ω = "):].split(":")[0].strip()
        js = [i for i in last_index.get(v, []) if times[i] < t_arr]
        if not js:
            continue
        j = js[-1]
        while answered <= j:
            out.append(t_arr - times[answered])
            answered += 1
    missing = sum(1 for i in range(answered, len(sent)) if times[i] < t_cut)
    return out, missing


def percentile(xs: list[float], q: float) -> float:
    if not xs:
        return float("nan")
    xs = sorted(xs)
    k = min(len(xs) - 1, max(0, int(round(q / 100.0 * (len(xs) - 1)))))
    return xs[k]


class Browsers:
    """Real headless Chromium viewers (Playwright, /usr/bin/chromium; never `playwright install`)."""

    def __init__(self, url: str, n: int):
        self.n, self.url, self.pages = n, url, []
        self._ready = threading.Event()
        self._stop = threading.Event()
        self.plot_changes: list[int] = []
        self.error = ""
        self._thread = threading.Thread(target=self._run, daemon=True, name="browsers")
        if n:
            self._thread.start()
            if not self._ready.wait(180):
                raise RuntimeError(f"browsers did not load the page: {self.error}")
            if self.error:
                raise RuntimeError(self.error)

    def _run(self) -> None:  # Playwright's sync API stays on one thread
        try:
            from playwright.sync_api import sync_playwright

            with sync_playwright() as p:
                ctxs = []
                for _ in range(self.n):
                    ctxs.append(open_page(p, self.url, prefix="spurdyn-load-"))
                for _, page in ctxs:
                    page.wait_for_function("() => (document.querySelector('.js-plotly-plot .scatterlayer "
                                           "path.js-line')?.getAttribute('d') || '').length > 100")
                    page.evaluate("""() => { window.__plotChanges = 0;
                        const el = document.querySelector('.js-plotly-plot');
                        new MutationObserver(() => { window.__plotChanges++; })
                            .observe(el, {subtree: true, attributes: true, attributeFilter: ['d']}); }""")
                self._ready.set()
                while not self._stop.wait(0.5):
                    pass
                self.plot_changes = [int(page.evaluate("() => window.__plotChanges")) for _, page in ctxs]
                for ctx, _ in ctxs:
                    ctx.close()
        except Exception as exc:  # reported by the caller
            self.error = f"{type(exc).__name__}: {exc}"
            self._ready.set()

    def close(self) -> list[int]:
        if self.n:
            self._stop.set()
            self._thread.join(60)
        return self.plot_changes


def run_load(clients: int = 8, seconds: float = 20.0, browsers: int = 0, server_args: tuple = ("--no-animation",),
             key: str | None = None, rate_hz: float = 20.0) -> dict:
    """The whole load run; returns the figures (see module docstring)."""
    env = {"SPURDYN_PRESENTER_KEY": key} if key else None
    server = Server(*server_args, env=env)
    loop = vc.Loop()
    br = None
    try:
        rss0 = server.rss_mb()
        raw = vc.connect_many(loop, server.url, clients)
        presenter = raw[0]
        wait_first_plot(loop, raw)
        if key:
            unlock(loop, presenter, key)
        br = Browsers(server.url, browsers)
        time.sleep(2.0)  # let the connection burst settle before the baseline
        rss1 = server.rss_mb()
        rss_samples = []
        sampler_stop = threading.Event()

        def sample():
            while not sampler_stop.wait(1.0):
                rss_samples.append(server.rss_mb())
        threading.Thread(target=sample, daemon=True).start()
        t0 = time.perf_counter()
        sent = drive(loop, presenter, seconds, rate_hz)
        drive_s = time.perf_counter() - t0
        t_cut = time.perf_counter() - 2.0  # changes in the last 2 s may still be on their way
        time.sleep(3.0)
        sampler_stop.set()
        rss2 = server.rss_mb()
        per_client = []
        arrivals = loop.call(lambda: [list(c.plot_updates) for c in raw])
        for c, arr in zip(raw, arrivals):
            lat, missing = latencies(sent, arr, t_cut)
            per_client.append((lat, missing, c.errors, c.closed))
        all_lat = [x for lat, _, _, _ in per_client for x in lat]
        changes_in_browsers = br.close() if br else []
        br_error = br.error if br else ""
        br = None
        status = loop.call(lambda: [m for _, _, m in presenter.markdown_updates if "Status" in m][-1:])
        result = dict(
            clients=clients, browsers=browsers, seconds=round(drive_s, 1), rate_hz=rate_hz,
            changes_sent=len(sent), distinct_values=len({v for _, v in sent}),
            latency_p50_s=percentile(all_lat, 50), latency_p95_s=percentile(all_lat, 95),
            latency_max_s=max(all_lat, default=float("nan")),
            unanswered_changes=sum(m for _, m, _, _ in per_client),
            client_protocol_errors=sum(len(e) for _, _, e, _ in per_client),
            clients_disconnected=sum(1 for *_, closed in per_client if closed),
            rss_start_mb=rss0, rss_connected_mb=rss1, rss_end_mb=rss2,
            rss_peak_mb=max(rss_samples, default=rss2), rss_growth_mb=rss2 - rss1,
            browser_plot_changes=changes_in_browsers, browser_error=br_error,
            server_log_errors=server.log_errors()[:20],
            last_status=status[0] if status else "",
        )
        return result
    finally:
        if br is not None:
            br.close()
        loop.close()
        server.stop()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--clients", type=int, default=30)
    ap.add_argument("--browsers", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=300.0)
    ap.add_argument("--rate-hz", type=float, default=20.0)
    ap.add_argument("--animation", action="store_true", help="leave the 3D animation on (costly with browsers)")
    ap.add_argument("--key", default=None, help="run the server with this presenter key and unlock with it")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    server_args = () if args.animation else ("--no-animation",)
    if args.key:
        server_args = server_args + ("--mode", "shared")
    res = run_load(args.clients, args.seconds, args.browsers, server_args, key=args.key, rate_hz=args.rate_hz)
    for k, v in res.items():
        print(f"{k:24s} {v}")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1))
    ok = (res["latency_p95_s"] <= 1.0 and res["rss_growth_mb"] <= 100 and not res["server_log_errors"]
          and res["unanswered_changes"] == 0)
    print("PASS (p95 <= 1 s, growth <= 100 MB, no exception, every change answered)" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
