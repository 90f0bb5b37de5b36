#!/usr/bin/env python3
"""A flood from one viewer (issue 10, item 7): presenter -> viewer latency quiet and under the flood, measured in the
same run, plus the server's CPU and the log growth for 2000 bad messages.

    python benchmarks/bench_flood.py                       # 10 s quiet, 10 s flood, GUI updates as fast as possible
    python benchmarks/bench_flood.py --flood camera --seconds 10

What it does: starts ``run_dashboard.py`` (shared mode, a presenter key, animation off) in a subprocess; connects a
presenter (unlocked), a watching viewer and a flooding viewer. The presenter moves the speed slider to a new value
every 0.5 s; the latency is the time until the watching viewer receives the time-history figure of that value.
Phase 1 quiet, phase 2 while the flooder (its own process) sends as fast as its socket takes them (and reconnects when it is cut off:
the attacker does not give up). Then 2000 bad messages (uploads into Torque whose parts do not add up) from a fresh
connection, and the log's growth. CPU is the server process's user+system time from /proc (the solver processes
are separate). Prints the figures and the ratio flood/quiet of the median and p95 latency.
"""
from __future__ import annotations

import argparse
import asyncio
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests"))

import bench_load  # noqa: E402
import viser_client as vc  # noqa: E402

KEY = "bench-flood-key-4k9q7w"


def cpu_s(pid: int) -> float:
    """utime + stime of a process in seconds (/proc/<pid>/stat, clock ticks)."""
    import os

    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def measure(loop, presenter, viewer, seconds: float, start: float) -> list[float]:
    """Presenter moves the speed every 0.5 s for ``seconds``; latency of each change at ``viewer``."""
    uuid = presenter.find("Speed Ω").uuid
    out, v = [], start
    t_end = time.monotonic() + seconds
    while time.monotonic() < t_end:
        v = round(v + 0.013, 3)
        want = f"Time history at Ω = {v:.3f}"
        t0 = loop.run(presenter.set_value(uuid, v))
        ok = loop.wait(lambda: any(t.startswith(want) for _, _, t in viewer.plot_updates), 30)
        if ok:
            t1 = min(t for t, _, title in loop.call(lambda: list(viewer.plot_updates)) if title.startswith(want))
            out.append(t1 - t0)
        else:
            out.append(float("inf"))
        time.sleep(max(0.0, 0.5 - (time.perf_counter() - t0)))
    return out


async def flood(url: str, kind: str, seconds: float, stats: dict) -> None:
    t_end = time.monotonic() + seconds
    while time.monotonic() < t_end:
        c = vc.RawClient(url, name="flooder")
        try:
            await c.connect()
            await asyncio.wait_for(c.replay_done.wait(), 30)
            stats["connections"] += 1
            speed = next((x.uuid for x in c.components.values() if x.label == "Speed Ω"), "")
            cam = vc.encode_message(vc.camera_message())
            i = 0
            while time.monotonic() < t_end:
                i += 1
                if kind == "camera":
                    frame = cam
                else:
                    frame = vc.encode_message({"type": "GuiUpdateMessage", "uuid": speed,
                                               "updates": {"value": 0.6 + (i % 10000) * 1e-4}})
                await c._ws.send(frame)
                stats["sent"] += 1
                if i % 200 == 0:
                    await asyncio.sleep(0)
        except Exception:
            stats["cut_off"] += 1
        finally:
            try:
                await c.close()
            except Exception:
                pass
        await asyncio.sleep(0.2)


async def bad_messages(url: str, n_pairs: int = 1000) -> None:
    c = vc.RawClient(url, name="bad")
    await c.connect()
    await asyncio.wait_for(c.replay_done.wait(), 30)
    torque = next(x.uuid for x in c.components.values() if x.label == "Torque (N m)")
    try:
        for i in range(n_pairs):
            await c.send({"type": "FileTransferStartUpload", "source_component_uuid": torque, "transfer_uuid": f"t{i}",
                          "filename": f"f{i}.toml", "mime_type": "text/plain", "part_count": 1, "size_bytes": 10})
            await c.send({"type": "FileTransferPart", "source_component_uuid": torque, "transfer_uuid": f"t{i}",
                          "part_index": 0, "content": b"12345"})
    except Exception:
        pass
    await c.close()


def pct(xs, q):
    return bench_load.percentile(xs, q)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="length of each phase (quiet, flood)")
    ap.add_argument("--flood", choices=("gui", "camera"), default="gui", help="what the flooder sends")
    ap.add_argument("--flooder", metavar="URL", help=argparse.SUPPRESS)  # internal: be the flooding process
    args = ap.parse_args()
    if args.flooder:
        stats = {"sent": 0, "connections": 0, "cut_off": 0}
        asyncio.run(flood(args.flooder, args.flood, args.seconds, stats))
        print(json.dumps(stats))
        return 0
    server = bench_load.Server("--no-animation", "--mode", "shared", env={"SPURDYN_PRESENTER_KEY": KEY})
    loop = vc.Loop()
    try:
        presenter, viewer = vc.connect_many(loop, server.url, 2)
        bench_load.wait_first_plot(loop, [presenter, viewer])
        bench_load.unlock(loop, presenter, KEY)
        time.sleep(1.0)
        c0 = cpu_s(server.proc.pid)
        quiet = measure(loop, presenter, viewer, args.seconds, 0.7)
        c1 = cpu_s(server.proc.pid)
        # the flooder in its own process: on the measuring clients' event loop it would delay their reading
        proc = subprocess.Popen([sys.executable, __file__, "--flooder", server.url, "--flood", args.flood,
                                 "--seconds", str(args.seconds)], stdout=subprocess.PIPE, text=True)
        time.sleep(0.5)
        flooded = measure(loop, presenter, viewer, args.seconds, 1.5)
        stats = json.loads(proc.communicate(timeout=args.seconds + 120)[0].strip().splitlines()[-1])
        c2 = cpu_s(server.proc.pid)
        log0 = server.log_path.stat().st_size
        loop.run(bad_messages(server.url), timeout=120)
        time.sleep(2.0)
        log1 = server.log_path.stat().st_size
        alive = not viewer.closed and not presenter.closed
    finally:
        loop.close()
        server.stop()
    mq, mf = pct(quiet, 50), pct(flooded, 50)
    pq, pf = pct(quiet, 95), pct(flooded, 95)
    print(f"presenter -> viewer latency, quiet  ({len(quiet)} changes): median {mq * 1e3:.0f} ms, p95 {pq * 1e3:.0f} ms")
    print(f"presenter -> viewer latency, flood ({len(flooded)} changes): median {mf * 1e3:.0f} ms, p95 {pf * 1e3:.0f} ms")
    print(f"ratio flood/quiet: median {mf / mq:.2f}, p95 {pf / pq:.2f}")
    print(f"flood: {args.flood} messages, {stats['sent']} sent in {args.seconds:.0f} s over {stats['connections']} "
          f"connection(s), {stats['cut_off']} cut off by the server")
    print(f"server CPU: quiet {c1 - c0:.2f} s, flood {c2 - c1:.2f} s (per {args.seconds:.0f} s phase)")
    print(f"log growth for 2000 bad messages: {log1 - log0} bytes")
    print(f"presenter and viewer still connected: {alive}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
