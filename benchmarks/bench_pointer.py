#!/usr/bin/env python3
"""How fast the presenter's pointer reaches the viewers, against a speed change that is solved (same run, same
server, same clients): "Point at Ω" moves a band on the diagrams without a solve; "Go to this speed" solves.

    python benchmarks/bench_pointer.py --viewers 10 --moves 12

Starts run_dashboard.py (shared mode with a key, animation off unless --animation, --present unless --screen),
connects a presenter and N raw viewers (tests/viser_client.py), waits for the sweep, then
* pointer: ticks "Point at Ω" and moves "Pointer Ω" to new speeds, one at a time; per move, the time until every
  viewer has an amplitude–frequency figure whose tag shows that speed;
* baseline: types new speeds into "Speed from diagram Ω" and clicks "Go to this speed"; per change, the time until
  every viewer has a time history of that speed (a point solve, then the redraw of the diagrams' marker).
Prints medians, their ratio and the bytes of the diagram messages. Timings are of this shared machine at its load.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT))

import bench_load  # noqa: E402
import viser_client as vc  # noqa: E402

from dashboard.panels.pointer import POINT_LABEL, SPEED_LABEL  # noqa: E402

KEY = "bench-pointer-key-2026"


def _figure(client, title: str) -> str:
    for c in list(client.components.values()):
        js = str(c.props.get("_plotly_json_str", "")) if c.type == "GuiPlotlyMessage" else ""
        if js and vc.plot_title(js).startswith(title):
            return js
    return ""


def _time_until(loop, viewers, done, timeout_s: float = 60.0) -> float:
    t0 = time.perf_counter()
    if not loop.wait(lambda: all(done(v) for v in viewers), timeout_s):
        raise RuntimeError("the viewers did not get it in time")
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--viewers", type=int, default=10)
    ap.add_argument("--moves", type=int, default=12)
    ap.add_argument("--animation", action="store_true")
    ap.add_argument("--screen", action="store_true", help="the screen style (default: presentation mode)")
    args = ap.parse_args()
    server_args = ["--mode", "shared"] + ([] if args.animation else ["--no-animation"]) + \
        ([] if args.screen else ["--present"])
    server = bench_load.Server(*server_args, env={"SPURDYN_PRESENTER_KEY": KEY})
    loop = vc.Loop()
    try:
        clients = vc.connect_many(loop, server.url, args.viewers + 1)
        presenter, viewers = clients[0], clients[1:]
        bench_load.wait_first_plot(loop, clients)
        bench_load.unlock(loop, presenter, KEY)
        if not loop.wait(lambda: all("sweep done" in v.status() for v in viewers), 240):
            raise RuntimeError("no sweep")
        speeds = [round(0.7 + 0.1 * i, 3) for i in range(args.moves)]
        loop.run(presenter.set_value(presenter.find(SPEED_LABEL).uuid, speeds[-1]))
        loop.run(presenter.set_value(presenter.find(POINT_LABEL).uuid, True))
        _time_until(loop, viewers, lambda v: f"{speeds[-1]:.3f}</b>" in _figure(v, "Amplitude"))
        pointer = []
        for s in speeds:
            loop.run(presenter.set_value(presenter.find(SPEED_LABEL).uuid, s))
            pointer.append(_time_until(loop, viewers, lambda v, s=s: f"{s:.3f}</b>" in _figure(v, "Amplitude")))
        sizes = (len(_figure(viewers[0], "Amplitude")), len(_figure(viewers[0], "Bifurcation")))
        box, go = presenter.find("Speed from diagram Ω"), presenter.find("Go to this speed")
        solved = []
        for s in speeds[: max(3, args.moves // 2)]:
            loop.run(presenter.set_value(box.uuid, s + 0.05))
            time.sleep(0.1)  # the firewall releases the box's value before the click
            loop.run(presenter.click(go.uuid))
            want = f"Time history at Ω = {s + 0.05:.3f}"
            solved.append(_time_until(loop, viewers, lambda v, w=want: any(
                t.startswith(w) for _, _, t in v.plot_updates)))
        med_p, med_s = statistics.median(pointer), statistics.median(solved)
        load = Path("/proc/loadavg").read_text().split()[:3]
        print(f"viewers {args.viewers}, {'presentation' if not args.screen else 'screen'} style, animation "
              f"{'on' if args.animation else 'off'}, load {' '.join(load)}")
        print(f"pointer move -> every viewer's diagram: median {1e3 * med_p:.0f} ms (max {1e3 * max(pointer):.0f})")
        print(f"Go to this speed (solve) -> every viewer's time history: median {1e3 * med_s:.0f} ms "
              f"(max {1e3 * max(solved):.0f})")
        print(f"ratio solve / pointer: {med_s / med_p:.1f}x; diagram messages {sizes[0]} B (amplitude–frequency), "
              f"{sizes[1]} B (bifurcation)")
        errors = server.log_errors()
        if errors:
            print("server errors:", *errors[:5], sep="\n  ")
        return 1 if errors else 0
    finally:
        loop.close()
        server.stop()


if __name__ == "__main__":
    sys.exit(main())
