"""Compile the solver's numba kernels ahead of use, and estimate how long a process will take to get them ready.

    python -m solver.precompile          # the install step (Makefile) runs this with NUMBA_CACHE_DIR set

A cold numba compilation of the kernels takes 15–40 s on a loaded 2-core machine; loading them from numba's
on-disk cache takes about a second. The install step compiles them once into the cache (``warm_kernels``) and
writes the measured times next to the cache (``spurdyn-warmup.json``), so that a later start can say honestly how
long it will take (``estimate``): "compiling the solver, 12 s left" or "loading the compiled solver".

Where no cache folder can be written (a read-only install) solver.jit compiles in memory instead, and nothing
is recorded: the estimate then falls back to the figures measured on the development machine (below).
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

RECORD = "spurdyn-warmup.json"
# Fallback when nothing was recorded on this machine. Assumption: this machine is like the development machine, a
# 2-core VM where `python -m solver.precompile` took 25 s cold at load average 9-13 (137 s at 14, 223 s at 17-29;
# ~32 s of CPU) and 2-5 s from the cache; the figure is scaled by the load now (load_factor).
DEFAULT_COMPILE_S = 25.0
DEFAULT_LOAD_S = 3.0
DEFAULT_LOAD_AVERAGE = 11.0


def warm_kernels() -> None:
    """Compile (or load from numba's cache) every kernel signature the dashboard and the CLI's simulate/sweep use,
    on a small model: the exact-switching and the smoothed integrator, the sweep kernel, and the long-period path
    of the full error spectrum."""
    from .integrator import period_map
    from .model import Model
    from .simulate import simulate
    from .sweep import sweep

    m = Model(damping_ratio=0.05, load=0.2, stiffness=((0.1, 0.0),), error=((0.01, 0.0),), backside_phase=1.0)
    simulate(m, 1.0)
    # the period map called from Python (runner.advance with a run-time grid index and tangent flag): the sweeps'
    # validity check (solver/analysis/validity.py) and the dashboard's dense section; missed here, the first
    # start compiled it (~10 s of CPU in a solver process while the page waited for its first plot)
    period_map(m, 1.0, (0.6, 0.0), n_periods=1, with_jacobian=False)
    simulate(m.replace(smoothing=50.0), 1.0)
    sweep(m, [0.8, 1.0], "forward", progress=lambda d, t: None, should_stop=lambda: False)
    # the full error spectrum repeats over many mesh cycles (the hunting cycle): solver/hunting.py's kernels
    # (N_e >= hunting.LONG_PERIOD mesh periods and more than 32 harmonics take that path)
    hunting = m.replace(error=tuple((0.004 / (1 + k), 0.3 * k) for k in range(1, 41)), error_period_mesh_cycles=64)
    simulate(hunting, 1.0)
    period_map(hunting, 1.0, (0.6, 0.0), n_periods=1, with_jacobian=False)
    # one speed a kernel call: the lead-in between calls (runner.lead_after, called from Python) is compiled too
    sweep(hunting, [0.8, 1.0], "forward", progress=lambda d, t: None, should_stop=lambda: False, chunk=1)


def _dispatchers() -> list:
    from numba.core.registry import CPUDispatcher

    from . import coefficients, hunting, periodicity, rk4, runner, smooth, steady, switching

    return [v for mod in (coefficients, periodicity, rk4, runner, smooth, steady, switching, hunting)
            for v in vars(mod).values()
            if isinstance(v, CPUDispatcher)]


def cache_folder() -> Path | None:
    """The folder numba caches the kernels in, or None when it cannot be written (they are compiled in memory).

    Computed without importing numba (the dashboard's server calls it; numba's import holds the GIL ~1.5 s).
    Assumption: numba's locators name it so: NUMBA_CACHE_DIR/<package dir name>_<sha1 of the package dir path>,
    else the package's __pycache__ (numba 0.6x; tests/test_dashboard_responsive.py checks it against numba's own)."""
    here = Path(__file__).resolve().parent
    root = os.environ.get("NUMBA_CACHE_DIR")
    if root:
        folder = Path(root) / f"{here.name}_{hashlib.sha1(str(here).encode()).hexdigest()}"
    else:
        folder = here / "__pycache__"
    probe = folder
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    return folder if probe.is_dir() and os.access(probe, os.W_OK) else None


def kernels_cached() -> bool:
    """True if every kernel module has an index in the cache, newer than its source, under the current source
    hash (solver.jit's stale-cache stamp). Assumption: such an index holds the signatures warm_kernels needs
    (true after warm_kernels ran once; a missing signature would only be compiled, not crash)."""
    from .kernel_sources import KERNEL_MODULES, source_hash

    folder = cache_folder()
    if folder is None:
        return False
    stamp = folder / "solver-kernels.sha1"
    try:
        if stamp.read_text() != source_hash():
            return False
        here = Path(__file__).parent
        for m in KERNEL_MODULES:
            src_mtime = (here / f"{m}.py").stat().st_mtime
            if not any(f.stat().st_mtime >= src_mtime for f in folder.glob(f"{m}.*.nbi")):
                return False
    except OSError:
        return False
    return True


@dataclass(frozen=True)
class Estimate:
    cached: bool  # the kernels will be loaded from the cache, not compiled
    seconds: float  # expected time to get them ready
    basis: str  # where the figure comes from, said on the page

    def text(self, elapsed_s: float) -> str:
        """The progress line: what the solver does and how long is left (never a negative time)."""
        what = "loading the compiled solver" if self.cached else "compiling the solver"
        left = self.seconds - elapsed_s
        if left >= 0.5:
            return f"{what}, {left:.0f} s left ({self.basis})"
        expected = f"the {self.seconds:.0f} s expected" if self.seconds >= 0.5 else "expected (under 1 s)"  # not "0 s"
        return f"{what}, taking longer than {expected} ({self.basis}), {elapsed_s:.0f} s so far"


def _read_record(folder: Path | None) -> dict:
    if folder is None:
        return {}
    try:
        return json.loads((folder / RECORD).read_text())
    except (OSError, ValueError):
        return {}


def estimate() -> Estimate:
    """How long a fresh process will take to get the kernels ready, from this machine's last measured times."""
    folder = cache_folder()
    cached = kernels_cached()
    rec = _read_record(folder)
    key = "load_s" if cached else "compile_s"
    if isinstance(rec.get(key), (int, float)):
        seconds = float(rec[key]) * load_factor(rec.get(key.replace("_s", "_load_average")))
        return Estimate(cached, seconds, f"measured here {'loading' if cached else 'compiling'} in "
                                         f"{float(rec[key]):.0f} s, scaled to the load now")
    seconds = (DEFAULT_LOAD_S if cached else DEFAULT_COMPILE_S) * load_factor(DEFAULT_LOAD_AVERAGE)
    return Estimate(cached, seconds, "estimate from the development machine, scaled to the load now")


def load_factor(load_then) -> float:
    """How much slower a CPU-bound job runs now than when it was measured at load average ``load_then``.
    Assumption: a runnable process gets a share cores / (load + 1) of the machine (1 when there are idle cores)."""
    if not isinstance(load_then, (int, float)):
        return 1.0
    cores = os.cpu_count() or 1
    share = lambda load: min(1.0, cores / (load + 1.0))  # noqa: E731
    return share(float(load_then)) / share(os.getloadavg()[0])


def record(seconds: float, *, cached: bool, load_average: float | None = None) -> None:
    """Remember a measured warm-up (compile or load time) for the next estimate; silent if the cache is read-only."""
    folder = cache_folder()
    if folder is None:
        return
    rec = _read_record(folder)
    key = "load_s" if cached else "compile_s"
    rec[key] = round(float(seconds), 2)
    rec[key.replace("_s", "_load_average")] = round(os.getloadavg()[0] if load_average is None else load_average, 1)
    rec["cpu_count"] = os.cpu_count()
    try:
        (folder / RECORD).write_text(json.dumps(rec, indent=1))
    except OSError:
        pass


def main() -> int:
    from .jit import CACHING

    folder = cache_folder() if CACHING else None
    cached = kernels_cached()
    t0, load0 = time.perf_counter(), os.getloadavg()[0]
    warm_kernels()
    dt = time.perf_counter() - t0
    load = 0.5 * (load0 + os.getloadavg()[0])  # the load during the run, roughly
    compiled = sum(sum(d.stats.cache_misses.values()) for d in _dispatchers() if hasattr(d, "stats"))
    if folder is None:
        print(f"solver kernels compiled in memory in {dt:.1f} s (no writable numba cache: each process compiles)")
        return 0
    record(dt, cached=compiled == 0, load_average=load)
    how = "loaded from the cache" if compiled == 0 else f"compiled ({compiled} signatures)"
    print(f"solver kernels {how} in {dt:.1f} s; cache {folder}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
