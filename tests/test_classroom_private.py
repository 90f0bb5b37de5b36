"""Private mode: each browser its own sandbox, all solver work through one fair queue.

Ten raw clients each run sweeps back to back (a new range each time, so nothing is served from the cache) for a
fixed time. Every client gets results, and the completed counts are even (round-robin, one job per client at a
time): the figures are printed for the report. Also: sandboxes are independent, freed on disconnect, and the one
over ``--max-clients`` gets the "full" notice.
"""
import asyncio
import re
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load  # noqa: E402
import viser_client as vc  # noqa: E402

COMPUTE: dict = {}  # client -> solver seconds of each of its sweeps (from its status line)


async def _sweeps(c, index: int, t_end: float, points: int) -> list[float]:
    """Sweep after sweep until t_end; returns the time each one took from Apply to 'sweep done'.

    The sweeps are both directions with the no-error reference (4 runs): heavy enough that the queue, not the
    round trip, is the bottleneck."""
    await c.set_value(c.find("Points").uuid, points)
    took, j, compute = [], 0, COMPUTE.setdefault(index, [])
    while time.perf_counter() < t_end:
        start = round(0.5 + 0.002 * (index * 150 + j), 3)  # unique per client and sweep: no cache hit
        await c.set_value(c.find("From Ω").uuid, start)
        await c.set_value(c.find("To Ω").uuid, start + 0.6)
        await asyncio.sleep(0.1)
        n = len(c.markdown_updates)
        t0 = time.perf_counter()
        await c.click(c.find("Apply sweep settings").uuid)
        ok = await vc.wait_until(lambda: any("sweep done" in m for _, _, m in c.markdown_updates[n:]), 120)
        if not ok:
            break
        took.append(time.perf_counter() - t0)
        done = [m for _, _, m in c.markdown_updates[n:] if "sweep done" in m][-1]
        compute.append(float(re.search(r"sweep done in ([\d.]+) s", done).group(1)))
        j += 1
    return took


# Speeds a sweep: the queue is under test, not the solver. Each speed now costs ~5 ms in the dashboard's sweep
# (the chaos class iterates it; the preset's error table excites the whole hunting cycle), so 400 points (1600
# speed solves with both directions and the reference) took 7-13 s a sweep: 10 clients got one sweep each in
# 90 s and the last one served waited past the 120 s a sweep is given (CI at 7d07f30). 24 points are ~0.5 s.
SWEEP_POINTS = 24


def run_private(n_clients: int, seconds: float, points: int = SWEEP_POINTS, workers: int = 1) -> dict:
    server = bench_load.Server("--no-animation", "--mode", "private", "--workers", str(workers))
    loop = vc.Loop()
    try:
        clients = vc.connect_many(loop, server.url, n_clients)
        bench_load.wait_first_plot(loop, clients, timeout_s=240)

        async def idle():  # each sandbox's start-up sweep (the same for all: computed once) has finished
            return await vc.wait_until(lambda: all("sweep done" in c.status() for c in clients), 240)
        assert loop.run(idle(), timeout=260)
        rss0 = server.rss_mb()

        async def go():
            t_end = time.perf_counter() + seconds
            return await asyncio.gather(*(_sweeps(c, i, t_end, points) for i, c in enumerate(clients)))
        took = loop.run(go(), timeout=seconds + 200)
        counts = [len(t) for t in took]
        flat = [x for t in took for x in t]
        comp = [x for i in range(n_clients) for x in COMPUTE.get(i, [])]
        jain = sum(counts) ** 2 / (len(counts) * sum(x * x for x in counts)) if any(counts) else 0.0
        res = dict(clients=n_clients, seconds=seconds, sweeps_per_client=counts, jain_index=round(jain, 3),
                   sweep_wall_s_mean=sum(flat) / len(flat) if flat else float("nan"),
                   sweep_wall_s_max=max(flat, default=float("nan")),
                   sweep_solver_s_mean=sum(comp) / len(comp) if comp else float("nan"),
                   # a job waits for at most one job of every other client: wall <= n x solver time (+ overhead)
                   wall_over_n_solver=max(flat, default=0) / (n_clients * (sum(comp) / len(comp))) if comp else 0,
                   rss_mb=(round(rss0, 1), round(server.rss_mb(), 1)), log_errors=server.log_errors()[:10])
        # Leaving frees the sandbox: the remaining clients keep working, memory does not pile up.
        for c in clients[: n_clients // 2]:
            loop.run(c.close())
        time.sleep(2.0)
        res["rss_after_half_left_mb"] = round(server.rss_mb(), 1)
        return res
    finally:
        loop.close()
        server.stop()


def _check(res):
    print("\nprivate:", res)
    assert all(n >= 1 for n in res["sweeps_per_client"])  # every client gets results
    assert max(res["sweeps_per_client"]) - min(res["sweeps_per_client"]) <= 2  # nobody waits more than its share
    assert not res["log_errors"]


@pytest.mark.slow  # 53 s of the default suite's 10 min (fresh clone, load 1-3); CI runs it with the slow checks
@pytest.mark.timeout(400)
def test_private_mode_fair_share_small():
    COMPUTE.clear()
    _check(run_private(4, 25.0))


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_private_mode_fair_share_for_ten_clients():
    COMPUTE.clear()
    _check(run_private(10, 90.0))


@pytest.mark.timeout(300)
def test_sandboxes_are_independent_and_limited():
    server = bench_load.Server("--no-animation", "--mode", "private", "--max-clients", "2")
    loop = vc.Loop()
    try:
        a, b = vc.connect_many(loop, server.url, 2)
        bench_load.wait_first_plot(loop, [a, b], timeout_s=240)
        n = len(b.plot_updates)
        loop.run(a.set_value(a.find("Speed Ω").uuid, 1.654))

        async def seen():
            return await vc.wait_until(lambda: any("Ω = 1.654" in t for _, _, t in a.plot_updates), 60)
        assert loop.run(seen(), timeout=70)
        time.sleep(1.0)
        assert not any("Ω = 1.654" in t for _, _, t in b.plot_updates[n:])  # b's sandbox did not move
        assert b.find("Speed Ω").value != pytest.approx(1.654)
        (c,) = vc.connect_many(loop, server.url, 1)  # the third one is over the limit

        async def full():
            return await vc.wait_until(lambda: bool(c.markdown_containing("dashboard is full")), 30)
        assert loop.run(full(), timeout=40)
        assert not c.has("Speed Ω")  # no sandbox was built for it

        async def closed():
            return await vc.wait_until(lambda: c.closed, 30)
        assert loop.run(closed(), timeout=40)  # and its connection is closed (the page retries later)
        assert not server.log_errors(), server.log_errors()
    finally:
        loop.close()
        server.stop()
