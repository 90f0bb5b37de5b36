#!/usr/bin/env python3
"""Server memory under repeated exports and private-mode churn (issue 10, item 6): RSS before and after, one run.

    python benchmarks/bench_memory.py                     # both scenarios, the issue's figures
    python benchmarks/bench_memory.py --only export --clicks 30
    python benchmarks/bench_memory.py --only churn --rounds 8 --clients 3

export: one shared-mode server, one raw websocket client (tests/viser_client.py) that clicks "Figures (HTML)"
``--clicks`` times as fast as it can send (no wait between clicks: the attack) and waits until every file the
server sends has arrived; then the same number of clicks one by one, each waited for (as many files as clicks);
then leaves. RSS (VmRSS of the server process) at the start, after connecting, after each part, after leaving.

churn: one private-mode server; ``--rounds`` rounds of ``--clients`` clients that connect, wait for their first
plot, move their own speed slider to ``--moves`` speeds new to the run (each waited for), click the HTML export
once (waited for) and leave. RSS at the start and after each round.

The baseline is the start of the same run (the server up, its solver processes warm, no client yet), so the
growth figures compare like with like on whatever machine runs them. Prints one line per sample and the growth.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load as bl  # noqa: E402
import viser_client as vc  # noqa: E402

HTML_LABEL, SPEED_LABEL = "Figures (HTML)", "Speed Ω"
SETTLE_S = 3.0  # after the last event: let the server's threads finish and free what they held


class DownloadClient(vc.RawClient):
    """A RawClient that also counts file downloads (viser's FileTransferStartDownload / FileTransferPart)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.downloads_started = 0
        self.parts_expected = 0
        self.parts_received = 0

    def _apply(self, t: float, m: dict) -> None:
        kind = m.get("type", "")
        if kind == "FileTransferStartDownload":
            self.downloads_started += 1
            self.parts_expected += int(m.get("part_count", 0))
        elif kind == "FileTransferPart":
            self.parts_received += 1
        else:
            super()._apply(t, m)

    def downloads_complete(self) -> bool:
        return self.downloads_started > 0 and self.parts_received >= self.parts_expected


def _connect(loop: vc.Loop, url: str) -> DownloadClient:
    c = loop.run(DownloadClient(url).connect())
    loop.run(c.replay_done.wait(), timeout=60)
    bl.wait_first_plot(loop, [c])
    return c


def _wait_quiet_downloads(loop: vc.Loop, c: DownloadClient, quiet_s: float = 3.0, timeout_s: float = 120.0) -> None:
    """Until every announced file has arrived and no new one was announced for ``quiet_s``."""
    deadline = time.monotonic() + timeout_s
    last = (-1, -1)
    t_last = time.monotonic()
    while time.monotonic() < deadline:
        now = loop.call(lambda: (c.downloads_started, c.parts_received))
        if now != last:
            last, t_last = now, time.monotonic()
        elif loop.call(c.downloads_complete) and time.monotonic() - t_last >= quiet_s:
            return
        time.sleep(0.2)
    raise RuntimeError(f"downloads did not complete: {loop.call(lambda: vars(c).get('parts_received'))} parts")


def run_export(clicks: int = 30, server_args: tuple = ("--no-animation",)) -> dict:
    server = bl.Server(*server_args)
    loop = vc.Loop()
    try:
        time.sleep(SETTLE_S)
        rss_start = server.rss_mb()
        c = _connect(loop, server.url)
        time.sleep(SETTLE_S)
        rss_connected = server.rss_mb()
        button = c.find(HTML_LABEL).uuid

        async def burst():
            for _ in range(clicks):
                await c.click(button)
        loop.run(burst())  # the attack: every click at once
        _wait_quiet_downloads(loop, c)
        time.sleep(SETTLE_S)
        rss_burst = server.rss_mb()
        files_burst = loop.call(lambda: c.downloads_started)
        for _ in range(clicks):  # the same number of clicks, each waited for: as many files as clicks
            n = loop.call(lambda: c.downloads_started)
            loop.run(c.click(button))
            if not loop.wait(lambda: c.downloads_started > n and c.downloads_complete(), 60):
                raise RuntimeError("an export click got no file")
        time.sleep(SETTLE_S)
        rss_sequential = server.rss_mb()
        files = loop.call(lambda: c.downloads_started)
        loop.run(c.close())
        time.sleep(SETTLE_S)
        rss_left = server.rss_mb()
        samples = [("start", rss_start), ("connected", rss_connected), (f"{clicks} clicks at once", rss_burst),
                   (f"{clicks} clicks one by one", rss_sequential), ("client left", rss_left)]
        return dict(scenario="export", clicks=clicks, files_from_burst=files_burst,
                    files_from_sequential=files - files_burst,
                    samples_mb=[(k, round(v, 1)) for k, v in samples],
                    growth_mb=round(max(v for _, v in samples) - rss_start, 1),
                    growth_after_first_file_mb=round(max(rss_sequential, rss_left) - rss_burst, 1),
                    server_log_errors=server.log_errors()[:10])
    finally:
        loop.close()
        server.stop()


def run_churn(rounds: int = 8, clients: int = 3, moves: int = 3, server_args: tuple = ("--no-animation",)) -> dict:
    server = bl.Server("--mode", "private", *server_args)
    loop = vc.Loop()
    speeds = iter([round(0.62 + 0.0137 * i, 4) for i in range(rounds * clients * moves)])  # all distinct
    try:
        time.sleep(SETTLE_S)
        samples = [("start", server.rss_mb())]
        for r in range(rounds):
            group = [_connect(loop, server.url) for _ in range(clients)]
            for c in group:
                uuid = c.find(SPEED_LABEL).uuid
                for _ in range(moves):
                    v = next(speeds)
                    n = loop.call(lambda: len(c.plot_updates))
                    loop.run(c.set_value(uuid, v))
                    loop.wait(lambda: any(t.startswith("Time history at") for _, _, t in c.plot_updates[n:]), 60)
                loop.run(c.click(c.find(HTML_LABEL).uuid))
                _wait_quiet_downloads(loop, c, quiet_s=0.5)
            for c in group:
                loop.run(c.close())
            time.sleep(SETTLE_S)
            samples.append((f"round {r + 1}", server.rss_mb()))
        rss = [v for _, v in samples]
        return dict(scenario="churn", rounds=rounds, clients_per_round=clients, moves=moves,
                    samples_mb=[(k, round(v, 1)) for k, v in samples],
                    growth_mb=round(max(rss) - rss[0], 1), growth_after_round_1_mb=round(max(rss[1:]) - rss[1], 1), server_log_errors=server.log_errors()[:10])
    finally:
        loop.close()
        server.stop()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", choices=("export", "churn"), default=None)
    ap.add_argument("--clicks", type=int, default=30)
    ap.add_argument("--rounds", type=int, default=8)
    ap.add_argument("--clients", type=int, default=3)
    ap.add_argument("--moves", type=int, default=3)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    out = []
    if args.only in (None, "export"):
        out.append(run_export(args.clicks))
    if args.only in (None, "churn"):
        out.append(run_churn(args.rounds, args.clients, args.moves))
    for res in out:
        for k, v in res.items():
            print(f"{k:24s} {v}")
        print()
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
