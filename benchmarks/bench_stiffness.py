"""Timing of the mesh stiffness: what a new torque costs once the geometry is tabulated (issue 3: ≤ 100 ms for 240
positions), against the full computation from scratch measured in the same run.

    .venv/bin/python benchmarks/bench_stiffness.py [--repeat N]

Prints medians (ms) and ratios. The machine may be shared: run it again when it is quiet before quoting figures.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _median_ms(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args(argv)

    from solver.case_io import load_case
    from solver.gears import stiffness as stiff_mod
    from solver.gears.stiffness import mesh_stiffness

    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    for name in ("cnh-28-43", "kahraman-blankenship-50-50"):
        case = load_case(name)
        opt = case.stiffness_options  # 240 positions per cycle

        def cold():
            stiff_mod._table.cache_clear()
            mesh_stiffness(case.pair, case.torque_Nm, opt)

        torques = iter(range(10_000_000))

        def warm():  # a new torque each call: the contact is re-solved, the geometry table is reused
            mesh_stiffness(case.pair, 100.0 + next(torques) * 1e-3, opt)

        t_cold = _median_ms(cold, max(3, args.repeat // 4))
        mesh_stiffness(case.pair, case.torque_Nm, opt)
        t_warm = _median_ms(warm, args.repeat)
        print(f"{name}: {opt.positions_per_cycle} positions; from scratch {t_cold:.1f} ms; new torque "
              f"{t_warm:.2f} ms (ratio {t_warm / t_cold:.3f} of from-scratch; {t_warm / 100.0:.3f} of the 100 ms "
              f"budget)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
