"""Monte Carlo over manufacturing errors: N seeds → N error sets → N sweeps (forward and backward) → statistics.

What varies from one realisation to the next is only the error excitation ē(τ) (the stiffness, load, damping and
backlash are the base model's). Realisation i uses seed `seed + i`, so realisation i is exactly what
`python -m solver errors PRESET --seed <seed + i>` shows. Each sweep is a pure function of (model, speeds,
direction, options): the result is the same whether the jobs run in one process, on all local cores or on a Dask
cluster, and it is assembled in realisation order whatever order the jobs finish in.

Per speed and direction: the mean and the 5/50/95% percentiles of max x̄ over realisations, the probability of
contact loss (some free flight, |z| < 1/2, in the steady state) and of backside impact (some coast-side contact).
Per realisation: the maximum of max x̄ over every speed and both directions; over realisations, the mean and the
maximum of these maxima (the paper's 1.45 and 1.71 × 2b over ten sets for Table 1).
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..validation import InputError, integer

PERCENTILES = (5.0, 50.0, 95.0)
DIRECTIONS = ("forward", "backward")


@dataclass(frozen=True)
class SweepJob:
    """One sweep to run somewhere: everything it needs travels with it (picklable)."""

    realisation: int
    model: object  # solver.model.Model with this realisation's error
    speeds: tuple[float, ...]
    direction: str  # "forward", "backward", or BOTH: forward, then backward joined to it (sweep's join)
    options: object = None  # solver.options.SolverOptions or None


BOTH = "forward+backward"


def run_sweep_job(job: SweepJob) -> dict | list[dict]:
    """Run one sweep (two for BOTH: a list) and keep what the statistics need (small arrays travel back cheaply)."""
    from ..sweep import sweep_directions

    both = job.direction == BOTH
    runs = sweep_directions(job.model, np.asarray(job.speeds), DIRECTIONS if both else (job.direction,),
                            options=job.options)
    kept = [kept_arrays(job.realisation, res) for res in runs]
    return kept if both else kept[0]


def kept_arrays(realisation: int, res) -> dict:
    """What the statistics keep of one sweep, in increasing speed (a sweep comes in run order)."""
    order = np.argsort(res.speed, kind="stable")
    cf = np.asarray(res.contact_fraction, dtype=float)[order]
    return {"realisation": realisation, "direction": str(res.direction), "speed": np.asarray(res.speed)[order],
            "max": np.asarray(res.max, dtype=float)[order], "min": np.asarray(res.min, dtype=float)[order],
            "free": cf[:, 1], "backside": cf[:, 2], "period": np.asarray(res.period, dtype=np.int64)[order]}


@dataclass(frozen=True, eq=False)
class MonteCarloResult:
    seeds: np.ndarray  # (N,)
    speeds: np.ndarray  # (S,)
    directions: tuple[str, ...]  # (D,)
    max_x: np.ndarray  # (N, D, S) max x̄ (units of 2b)
    min_x: np.ndarray  # (N, D, S)
    free_fraction: np.ndarray  # (N, D, S) share of the steady state in free flight
    backside_fraction: np.ndarray  # (N, D, S) share on the coast side
    period: np.ndarray  # (N, D, S) 0 = not periodic
    rms_m: np.ndarray  # (N,) composite error rms of each realisation
    harmonics: np.ndarray  # (N, J, 2) (E_j/2b, γ_j) of each realisation
    meta: dict = field(default_factory=dict)

    @property
    def maxima(self) -> np.ndarray:
        """(N,) the largest max x̄ over every speed and direction, per realisation (×2b)."""
        return np.nanmax(self.max_x, axis=(1, 2))

    @property
    def mean_of_maxima(self) -> float:
        return float(np.mean(self.maxima))

    @property
    def max_of_maxima(self) -> float:
        return float(np.max(self.maxima))

    def bands(self, direction: str | None = None) -> dict:
        """Per speed statistics over realisations, for one direction or (None) the envelope of both."""
        if direction is None:
            mx = np.nanmax(self.max_x, axis=1)
            free = np.any(self.free_fraction > 0, axis=1)
            back = np.any(self.backside_fraction > 0, axis=1)
        else:
            d = self.directions.index(direction)
            mx, free, back = self.max_x[:, d], self.free_fraction[:, d] > 0, self.backside_fraction[:, d] > 0
        pct = np.percentile(mx, PERCENTILES, axis=0)
        return {"mean": mx.mean(axis=0), **{f"p{int(p)}": v for p, v in zip(PERCENTILES, pct)},
                "p_contact_loss": free.mean(axis=0), "p_backside_impact": back.mean(axis=0)}

    def to_dict(self) -> dict:
        per_speed = {d: {k: v.tolist() for k, v in self.bands(d).items()} for d in self.directions}
        per_speed["envelope"] = {k: v.tolist() for k, v in self.bands(None).items()}
        return {
            "realizations": int(self.seeds.size), "seeds": self.seeds.tolist(), "speeds": self.speeds.tolist(),
            "directions": list(self.directions),
            "mean_of_maxima": self.mean_of_maxima, "max_of_maxima": self.max_of_maxima,
            "maxima": self.maxima.tolist(),
            # speeds whose response grew without bound (status "diverged"): left out of the maxima, counted here
            "diverged_speeds": int(np.isnan(self.max_x).sum()),
            "per_speed": per_speed,
            "composite_rms_m": {"mean": float(self.rms_m.mean()), "std": float(self.rms_m.std()),
                                "values": self.rms_m.tolist()},
            "harmonics": {"mean": self.harmonics.mean(axis=0).tolist(), "std": self.harmonics.std(axis=0).tolist(),
                          "percentiles": {f"p{int(p)}": np.percentile(self.harmonics, p, axis=0).tolist()
                                          for p in PERCENTILES}},
            "max_x": self.max_x.tolist(),
            **self.meta,
        }


def realisation_models(base_model, make_errors: Callable[[int], object], seeds, *, full_spectrum: bool = False):
    """(models, error sets) for the seeds: base_model with each ErrorSet's excitation."""
    models, sets = [], []
    for s in seeds:
        es = make_errors(int(s))
        err, period = es.model_error(full_spectrum=full_spectrum)
        models.append(base_model.replace(error=err, error_period_mesh_cycles=period))
        sets.append(es)
    return models, sets


# Starting worker processes costs about this much wall time (fork server, imports, kernel load; measured ≈ 1–1.5 s
# on the 2-core development machine). Work expected to take less than POOL_STARTUP_S · w/(w − 1) serially is
# finished in-process instead: a pool would make it slower. The results are the same either way.
POOL_STARTUP_S = 1.5


def run_jobs(jobs: list, *, workers: int | None = None, scheduler: str | None = None,
             progress: Callable[[int, int], None] | None = None,
             pool_startup_s: float = POOL_STARTUP_S, fn: Callable | None = None) -> list[dict]:
    """Run the jobs in job order (fn(job), default run_sweep_job: a picklable module-level function for local
    processes and Dask): in-process, on up to `workers` local processes, or on a Dask scheduler.

    Locally the first two jobs run in-process; the second one's time (the first includes loading the compiled
    kernels) estimates the rest. If the rest would take less than the pool's start-up would save
    (pool_startup_s · w/(w − 1)), everything stays in-process; pool_startup_s = 0 always uses the pool. A first
    job longer than that goes to the pool at once (a whole-spectrum sweep takes seconds: a second serial probe
    would leave the other cores idle for one more job). With the pool, this process runs jobs from the front
    while the workers start, and they take them from the back. Every job's result depends on its inputs only, so
    the results are the same in any arrangement.
    """
    job_fn = fn or run_sweep_job
    total = len(jobs)
    out: list[dict | None] = [None] * total
    done = 0

    def tick():
        if progress is not None:
            progress(done, total)

    tick()
    if scheduler is not None:
        from distributed import Client, as_completed

        with Client(scheduler) as client:  # the default client inside: as_completed needs one
            futures = client.map(job_fn, jobs, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            for fut in as_completed(futures):
                out[index[fut.key]] = fut.result()
                done += 1
                tick()
        return out
    workers = (os.cpu_count() or 1) if workers is None else integer("workers", workers, lo=1, hi=4096)
    workers = min(workers, total)
    first = 0
    if workers > 1 and pool_startup_s > 0:
        pays = pool_startup_s * workers / (workers - 1)
        for i in range(min(2, total)):
            t0 = time.perf_counter()
            out[i] = job_fn(jobs[i])
            done, first = done + 1, i + 1
            tick()
            if time.perf_counter() - t0 >= pays:  # one job alone outweighs the pool's start: no second probe
                break
        estimate_s = (time.perf_counter() - t0) * (total - first)
        if estimate_s < pays:
            workers = 1
    if workers <= 1 or total - first <= 1:
        for i in range(first, total):
            out[i] = job_fn(jobs[i])
            done += 1
            tick()
        return out
    import concurrent.futures as cf

    # Until the pool's first answer (its workers' start: ~1 s from a fork server, which loads the kernels first),
    # this process goes on with jobs from the front while the pool takes them from the back; after it, the
    # workers have the cores and this process only collects (a third process on two cores made a whole-spectrum
    # Monte Carlo slower: its tables share the cache).
    w = min(workers, total - first)
    front, back = first, total  # this process runs jobs[front:...], the pool was given jobs[back:]
    pending: dict = {}
    started = False
    with cf.ProcessPoolExecutor(max_workers=w, mp_context=_context()) as pool:
        while front < back or pending:
            while back > front and len(pending) < 2 * w:  # each worker busy and one job queued for it
                back -= 1
                pending[pool.submit(job_fn, jobs[back])] = back
            for fut in [f for f in pending if f.done()]:
                out[pending.pop(fut)] = fut.result()
                done, started = done + 1, True
                tick()
            if front < back and not started:
                out[front] = job_fn(jobs[front])
                front, done = front + 1, done + 1
                tick()
            elif pending:
                cf.wait(pending, return_when=cf.FIRST_COMPLETED)
    return out


def _context():
    """Worker processes. On Linux, from a process that runs no other thread: a plain fork, whose workers inherit
    the kernels this process has loaded. Otherwise forked from a fork server that has loaded the compiled kernels
    once (solver.manufacturing.warm), so workers start warm; where there is no fork server (Windows), spawn. A
    process with threads (a progress bar, a Dask client, the dashboard's solver lanes) never forks itself: forking
    a threaded process can deadlock. If a fork server is already running without the preload, workers simply load
    the kernels themselves: the results are the same."""
    import multiprocessing as mp
    import sys
    import threading

    if sys.platform.startswith("linux") and threading.active_count() == 1:
        # no other thread can hold a lock the children would inherit locked: a plain fork is safe, and its
        # workers have every kernel this process loaded (the two in-process probes loaded them): they start in
        # milliseconds instead of the fork server's ~1 s
        return mp.get_context("fork")
    try:
        ctx = mp.get_context("forkserver")
    except ValueError:
        return mp.get_context("spawn")
    ctx.set_forkserver_preload(["solver.manufacturing.warm"])
    return ctx


def checked_inputs(realizations, seed, directions, speeds):
    """(n, seed, directions, sorted speeds) of a Monte Carlo run, each checked (InputError names the field)."""
    n = integer("realizations", realizations, lo=1, hi=1_000_000)
    seed = integer("seed", seed, lo=0, hi=2**63 - 1 - n)
    directions = tuple(directions)
    for d in directions:
        if d not in DIRECTIONS:
            raise InputError("direction", f"must be one of {DIRECTIONS}, got {d!r}")
    speeds = np.sort(np.asarray(speeds, dtype=float))
    if speeds.ndim != 1 or speeds.size < 1 or not np.all(np.isfinite(speeds)) or np.any(speeds <= 0):
        raise InputError("speeds", "must be a non-empty list of finite speeds > 0")
    return n, seed, directions, speeds


def monte_carlo(base_model, make_errors: Callable[[int], object], *, realizations: int, seed: int = 0,
                speeds, directions=DIRECTIONS, options=None, workers: int | None = None,
                scheduler: str | None = None, full_spectrum: bool = True,
                progress: Callable[[int, int], None] | None = None,
                pool_startup_s: float = POOL_STARTUP_S, join_directions: bool = True) -> MonteCarloResult:
    """The Monte Carlo of the module docstring.

    Args:
        base_model: solver.model.Model (stiffness, load, damping; its own error is replaced).
        make_errors: seed -> ErrorSet (e.g. lambda s: generate_errors(pair, tolerances, s)).
        realizations: N ≥ 1. seed: realisation i uses seed + i.
        speeds: the Ω grid of every sweep. directions: "forward", "backward" or both.
        options: SolverOptions for the sweeps. workers: local processes (None: all cores; 1: in-process).
        scheduler: a Dask scheduler address ("tcp://host:port") instead of local processes.
        full_spectrum: excite with the full hunting-cycle spectrum (N_e = lcm(Z1, Z2): the mesh harmonics and
            their shaft-order sidebands, what a measured gear spectrum shows; default). False: the paper's
            reduction to options.harmonics mesh harmonics (N_e = 1), 41-48 % of the error's AC energy on Table 1.
        progress: callback(done, total) after every finished job (a sweep, or both of a realisation).
        pool_startup_s: see run_jobs (0: always use the worker pool when workers > 1).
        join_directions: with both directions, run them as one job, the backward sweep joined to the forward one
            (solver.sweep's join: a speed whose backward lead-in reaches the forward orbit takes its record, so
            outside hysteresis loops the two directions agree exactly). Where a response is not periodic its
            window depends on the start to the last bit, so after such a stretch the backward branch may settle
            on another of coexisting attractors than an independent backward sweep would: False runs every sweep
            on its own.
    """
    n, seed, directions, speeds = checked_inputs(realizations, seed, directions, speeds)
    seeds = np.arange(seed, seed + n, dtype=np.int64)
    models, sets = realisation_models(base_model, make_errors, seeds, full_spectrum=full_spectrum)
    # both directions of a realisation in one job, the backward sweep joined to the forward one (solver.sweep's
    # join: where the backward lead-in reaches the forward orbit it takes its record; 0.93 → 0.22-0.37 s a backward
    # sweep of Table 1's full spectrum); join_directions=False: every sweep on its own
    pair = join_directions and set(directions) == set(DIRECTIONS)
    per_job = [BOTH] if pair else list(directions)
    jobs = [SweepJob(i, models[i], tuple(speeds.tolist()), d, options) for i in range(n) for d in per_job]
    results = run_jobs(jobs, workers=workers, scheduler=scheduler, progress=progress, pool_startup_s=pool_startup_s)
    shape = (n, len(directions), speeds.size)
    arrays = {k: np.empty(shape, dtype=np.int64 if k == "period" else float)
              for k in ("max", "min", "free", "backside", "period")}
    for r in (one for got in results for one in (got if isinstance(got, list) else [got])):
        d = directions.index(r["direction"])
        for k in arrays:
            arrays[k][r["realisation"], d] = r[k]
    return MonteCarloResult(seeds=seeds, speeds=speeds, directions=directions, max_x=arrays["max"],
                            min_x=arrays["min"], free_fraction=arrays["free"], backside_fraction=arrays["backside"],
                            period=arrays["period"], rms_m=np.array([es.rms_m for es in sets]),
                            harmonics=np.array([es.harmonics for es in sets]),
                            meta={"full_spectrum": full_spectrum,
                                  "error_options": sets[0].options.to_dict() if sets else {}})
