#!/usr/bin/env python3
"""The design review's Monte Carlo run from the page: N realisations from the tolerance, with progress, over the wire.

    .venv/bin/python benchmarks/bench_review_mc.py [--realizations 100] [--points 200] [--no-animation]

Starts run_dashboard.py on the default preset (shared mode, no presenter key; animation on unless --no-animation:
the default configuration), connects one raw websocket client (tests/viser_client.py: what a browser sends and
receives, without a renderer), sets "Realisations N" and "Speeds" in the Monte Carlo folder and clicks "Run Monte
Carlo". From the click on, every content the Monte Carlo status box receives is timestamped: the time to "done",
how many progress lines arrived and the longest gap between two of them (what a user watching the page sees).

Baseline in the same run: the same job in this process (dashboard/review_jobs.py monte_carlo, the function the
server's Monte Carlo lane runs, on the same case and settings), printed as the ratio page / in-process: what the
page, the lane's process and the wire add. Load average before and after.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT))
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))

import bench_load as bl  # noqa: E402
import viser_client as vc  # noqa: E402

N_LABEL, POINTS_LABEL, RUN_LABEL = "Realisations N", "Speeds", "Run Monte Carlo"
MC_PREFIX = "Monte Carlo"


class StatusClient(vc.RawClient):
    """A RawClient that also keeps (time, content) of every HTML element update that speaks of the Monte Carlo."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.mc_lines: list[tuple[float, str]] = []

    def _record(self, t, c, updates) -> None:
        super()._record(t, c, updates)
        content = updates.get("content")
        if c.type == "GuiHtmlMessage" and isinstance(content, str) and MC_PREFIX in content:
            self.mc_lines.append((t, content))


def in_process_seconds(realizations: int, points: int) -> float:
    """The Monte Carlo lane's job, here: warm once on 2 realisations, then timed."""
    from dashboard.review_jobs import MonteCarloRequest, monte_carlo
    from solver.case_io import load_case

    case = load_case("cnh-28-43")
    monte_carlo(MonteCarloRequest(case, 2, 0, 0.5, 2.5, 8))
    t0 = time.perf_counter()
    monte_carlo(MonteCarloRequest(case, realizations, 0, 0.5, 2.5, points))
    return time.perf_counter() - t0


def page_run(realizations: int, points: int, animation: bool, timeout_s: float = 600.0) -> dict:
    server = bl.Server(*(() if animation else ("--no-animation",)))
    loop = vc.Loop()
    try:
        c = loop.run(StatusClient(server.url).connect())
        loop.run(c.replay_done.wait(), timeout=60)
        bl.wait_first_plot(loop, [c])
        loop.run(c.set_value(c.find(N_LABEL).uuid, realizations))
        loop.run(c.set_value(c.find(POINTS_LABEL).uuid, points))
        time.sleep(1.0)  # the two values applied before the click
        n0 = loop.call(lambda: len(c.mc_lines))
        t0 = time.perf_counter()
        loop.run(c.click(c.find(RUN_LABEL).uuid))
        if not loop.wait(lambda: any("done in" in s or "failed" in s or "refused" in s for _, s in c.mc_lines[n0:]),
                         timeout_s):
            raise RuntimeError(f"no Monte Carlo result within {timeout_s:.0f} s: {loop.call(lambda: c.mc_lines[-3:])}")
        lines = loop.call(lambda: list(c.mc_lines[n0:]))
        last = lines[-1][1]
        if "done in" not in last:
            raise RuntimeError(f"the Monte Carlo did not finish: {last}")
        times = [t0] + [t for t, _ in lines]
        return dict(seconds=lines[-1][0] - t0, progress_lines=sum("%" in s for _, s in lines),
                    longest_gap_s=max(b - a for a, b in zip(times, times[1:])),
                    first_progress_s=next((t - t0 for t, s in lines if "%" in s), float("nan")),
                    server_log_errors=server.log_errors()[:5])
    finally:
        loop.close()
        server.stop()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--realizations", type=int, default=100)
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--no-animation", action="store_true")
    args = ap.parse_args()
    load0 = os.getloadavg()[0]
    page = page_run(args.realizations, args.points, animation=not args.no_animation)
    base_s = in_process_seconds(args.realizations, args.points)
    print(f"Monte Carlo N = {args.realizations}, {args.points} speeds x 2 directions, default preset, "
          f"animation {'off' if args.no_animation else 'on'}")
    print(f"page: click -> 'done' {page['seconds']:.2f} s, {page['progress_lines']} progress lines, first after "
          f"{page['first_progress_s']:.2f} s, longest gap {page['longest_gap_s']:.2f} s")
    print(f"in-process baseline (the lane's job, this process): {base_s:.2f} s; ratio page / in-process "
          f"{page['seconds'] / base_s:.2f}")
    print(f"load average {load0:.1f} -> {os.getloadavg()[0]:.1f}; server log errors: {page['server_log_errors']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
