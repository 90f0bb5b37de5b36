"""Speed sweeps with continuation, and many independent sweeps in parallel processes.

`sweep(model, speeds, direction)` runs the speeds in increasing (forward) or decreasing (backward) order, each from
the previous speed's final state (so jumps and coexisting branches show), the first from the static equilibrium
z = 1/2 + F, z' = 0 unless `initial_state` is given. The whole loop runs inside one compiled kernel (in chunks
when progress or cancellation callbacks are given), so there is no Python work per speed.
"""
from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from .cancel import Cancelled
from .model import Model
from .options import DEFAULT_OPTIONS, SolverOptions, pack, steps_per_period, transient_cap
from .results import SweepResult
from .simulate import PERIOD_TOL, check_speed, initial
from .steady import NO_FORCE
from .validation import InputError


def speed_grid(start: float, stop: float, points: int) -> np.ndarray:
    """`points` equally spaced speeds from start to stop inclusive (validated)."""
    from .validation import integer

    a, b = check_speed(start, "--from"), check_speed(stop, "--to")
    n = integer("--points", points, lo=1, hi=1_000_000)
    return np.linspace(a, b, n)


def _speeds(speeds) -> np.ndarray:
    try:
        arr = np.atleast_1d(np.asarray(speeds, dtype=float))
    except (TypeError, ValueError):
        raise InputError("speeds", f"must be a list of numbers, got {speeds!r}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise InputError("speeds", "must be a non-empty 1-D list of speeds Ω")
    for i, s in enumerate(arr):
        check_speed(float(s), f"speeds[{i}]")
    return arr


def sweep(model: Model, speeds, direction: str = "forward", *, options: SolverOptions | None = None,
          progress=None, should_stop=None, initial_state=None, chunk: int = 4, join: SweepResult | None = None,
          dynamic_factor: bool = False) -> SweepResult:
    """Continuation sweep over `speeds`.

    Args:
        model: the dimensionless model.
        speeds: Ω values (any order; they are run sorted by `direction`).
        direction: "forward" (increasing Ω) or "backward" (decreasing Ω).
        options: SolverOptions.
        progress: optional callback progress(done, total), called after each chunk of speeds.
        should_stop: optional callable; when it returns True the sweep raises Cancelled.
        initial_state: (z, z') at the first speed; default the static equilibrium.
        chunk: speeds per compiled call when callbacks are given.
        join: the sweep of the same model, options and speeds in the other direction. With a long forcing period
            (the full hunting-cycle spectrum, solver.hunting) a speed whose lead-in comes within 1e-5 of the
            periodic orbit that sweep found there, and keeps approaching it, takes that orbit's record instead of
            recording its own (hunting.hunting_solve: the same orbit, to the closure tolerance; the speeds of a
            hysteresis loop, where the two directions' responses differ, are solved in full). Its transient
            periods are the lead-in's. Ignored for short forcing periods (their transient is a few mesh periods).
        dynamic_factor: also K_v at each speed (SweepResult.k_v): the peak mesh force over the speed's steady
            record over the static force, with solver.analysis.dynamic_factor's force (κ g(z) + 2ζ z' in contact,
            its default) and its parabola refinement, computed as the record is integrated (steady.record). A
            joined speed takes the other direction's K_v (NaN if that sweep had none); a diverged or unbounded
            speed's is NaN.
    Returns:
        SweepResult in run order.
    """
    from .integrator import base_for, long_forcing, shared_tables
    from .runner import DIVERGED, sweep_kernel

    if not isinstance(model, Model):
        raise InputError("model", f"must be a solver.model.Model, got {type(model).__name__}")
    if direction not in ("forward", "backward"):
        raise InputError("direction", f"must be 'forward' or 'backward', got {direction!r}")
    options = options or DEFAULT_OPTIONS
    sp = np.sort(_speeds(speeds))
    if direction == "backward":
        sp = sp[::-1].copy()
    n = sp.size
    ne = model.error_period_mesh_cycles
    nsteps = steps_per_period(model, sp, options)
    caps = np.array([transient_cap(model, s, options) for s in sp], dtype=np.int64)
    par, ipar, ka, kp, ea, ep = pack(model, float(sp[0]), int(nsteps[0]), options)
    width = max(options.max_period * ne, int(np.ceil(options.nonperiodic_samples / ne) * ne))
    long = long_forcing((par, ipar, ka, kp, ea, ep), options)
    if long:
        width = ne  # one forcing period is the record (solver.hunting)
    o = dict(max=np.empty(n), min=np.empty(n), rms=np.empty(n), period=np.zeros(n, np.int64),
             trans=np.zeros(n, np.int64), status=np.zeros(n, np.int64), cf=np.empty((n, 3)),
             px=np.full((n, width), np.nan), pv=np.full((n, width), np.nan), final=np.empty((n, 2)),
             force=np.full(n, np.nan))
    j = _joinable(join, sp, direction, width, model.load)
    z, v = initial(model, initial_state)
    decay = np.zeros(1)  # a long forcing period's lead-in hint, from speed to speed (solver.hunting)
    step = n if (progress is None and should_stop is None) else max(1, int(chunk))
    empty = (np.ones(1),) * 5 + (np.zeros((1, 5)),)  # placeholder tables when each speed builds its own
    for i0 in range(0, n, step):
        if should_stop is not None and should_stop():
            raise Cancelled(f"sweep cancelled after {i0} of {n} speeds")
        i1 = min(n, i0 + step)
        a = i0
        while a < i1:  # runs of equal steps per period share the speed-independent tables
            b = a + 1
            while b < i1 and nsteps[b] == nsteps[a]:
                b += 1
            sl = slice(a, b)
            packed = pack(model, float(sp[a]), int(nsteps[a]), options)
            shared = shared_tables(packed)
            base = base_for(model, int(nsteps[a]), packed, step_samples=long) if shared else empty
            kgrid = kappa_grid(model, int(nsteps[a])) if dynamic_factor else NO_FORCE
            z, v = sweep_kernel(sp[sl], int(nsteps[a]), caps[sl], z, v, par, ne, options.substeps, ka, kp, ea, ep,
                                shared, long, base, options.tol, PERIOD_TOL, options.max_period, options.newton,
                                options.newton_start, options.nonperiodic_samples, o["max"][sl], o["min"][sl],
                                o["rms"][sl], o["period"][sl], o["trans"][sl], o["status"][sl], o["cf"][sl],
                                o["px"][sl], o["pv"][sl], o["final"][sl], decay, *_lead_start(o, sp, a, initial_state),
                                *(arr[sl] for arr in j[:-1]), kgrid, o["force"][sl], j[-1][sl])
            a = b
        if progress is not None:
            progress(i1, n)
    used = np.where(np.isfinite(o["px"]).any(axis=0))[0]
    m = int(used.max()) + 1 if used.size else 0
    status = np.array(["diverged" if o["status"][i] == DIVERGED else "periodic" if o["period"][i] else "not_periodic"
                       for i in range(n)], dtype=str)
    # the growth-rate test (solver/analysis/validity.py): unbounded growth and beyond-validity amplitude are
    # flagged, and an unbounded speed's numbers are not data (NaN, as the kernel does for an overflow)
    from .analysis.validity import OK, UNBOUNDED, verdicts

    verdict, _ = verdicts(model, sp, status, o["max"], o["min"], o["px"])
    status = status.astype("<U16")
    for i, vd in enumerate(verdict):
        if vd != OK and status[i] != "diverged":
            status[i] = vd
            if vd == UNBOUNDED:
                o["max"][i] = o["min"][i] = o["rms"][i] = o["force"][i] = np.nan
                o["px"][i] = o["pv"][i] = np.nan
    return SweepResult(speed=sp, direction=direction, max=o["max"], min=o["min"], rms=o["rms"],
                       poincare=o["px"][:, :m].copy(), poincare_dx=o["pv"][:, :m].copy(), period=o["period"],
                       contact_fraction=o["cf"], transient_periods=o["trans"], status=status, final_state=o["final"],
                       steps_per_period=nsteps, k_v=o["force"] / model.load if dynamic_factor else None)


def sweep_directions(model: Model, speeds, directions, *, join: bool = True, progress=None,
                     **kwargs) -> list[SweepResult]:
    """One sweep per direction, in the order given, with sweep()'s keyword arguments; with join, a backward sweep
    after the forward one is joined to it (sweep's join). progress(index, done, total): the index-th sweep's."""
    runs: list[SweepResult] = []
    for index, direction in enumerate(directions):
        forward = next((r for r in runs if r.direction == "forward"), None)
        tick = None if progress is None else (lambda done, total, index=index: progress(index, done, total))
        runs.append(sweep(model, speeds, direction, progress=tick,
                          join=forward if (join and direction == "backward") else None, **kwargs))
    return runs


def kappa_grid(model: Model, n: int) -> np.ndarray:
    """(2, n) κ of the drive and the back flank at the n grid points of one mesh period (Ωτ = 2πk/n: the same at
    every speed), for the record's peak mesh force (steady.record's kgrid)."""
    theta = 2.0 * np.pi * np.arange(n) / n
    return np.ascontiguousarray(np.stack([model.kappa(theta, 1.0), model.kappa(theta, 1.0, backside=True)]), float)


def _joinable(join, sp, direction, width, load):
    """The kernel's j_* arrays (runner.sweep_kernel) in run order: the other direction's result at each speed of
    sp, and whether its response there is a periodic record that a lead-in may join (none: all False); last, its
    peak mesh force (K_v·load; NaN where it has none)."""
    n = sp.size
    ok = np.zeros(n, dtype=np.bool_)
    cols = 0 if join is None else width  # without a join the kernel reads no sample (j_ok all False)
    px, pv = np.full((n, cols), np.nan), np.full((n, cols), np.nan)
    out = dict(max=np.full(n, np.nan), min=np.full(n, np.nan), rms=np.full(n, np.nan),
               period=np.zeros(n, np.int64), cf=np.full((n, 3), np.nan), final=np.full((n, 2), np.nan),
               force=np.full(n, np.nan))
    if join is not None:
        if not isinstance(join, SweepResult) or join.direction == direction:
            raise InputError("join", f"must be a SweepResult of the other direction than {direction!r}")
        speed = np.asarray(join.speed, float)
        if speed.size != n or not np.array_equal(np.sort(speed), np.sort(sp)):
            raise InputError("join", f"must be a sweep over the same {n} speeds")
        # at[i]: the index in join of sp[i] (the k-th smallest speed of sp is the k-th smallest of join's)
        at = np.argsort(speed, kind="stable")[np.argsort(np.argsort(sp, kind="stable"), kind="stable")]
        used = min(width, np.asarray(join.poincare).shape[1])
        px[:, :used] = np.asarray(join.poincare, float)[at, :used]
        pv[:, :used] = np.asarray(join.poincare_dx, float)[at, :used]
        for k, name in (("max", "max"), ("min", "min"), ("rms", "rms"), ("period", "period"),
                        ("cf", "contact_fraction"), ("final", "final_state")):
            out[k][:] = np.asarray(getattr(join, name))[at]
        if join.k_v is not None:
            out["force"][:] = np.asarray(join.k_v, float)[at] * load
        ok = ((np.asarray(join.status)[at] == "periodic") & (out["period"] > 0) & np.isfinite(out["max"])
              & np.isfinite(px).all(axis=1) & np.isfinite(pv).all(axis=1))
    return (ok, out["max"], out["min"], out["rms"], out["period"], out["cf"], px, pv, out["final"], out["force"])


def _lead_start(o, sp, a, initial_state):
    """Where the lead-in of speed index a, the first of a kernel call, starts (solver.hunting's LEAD_*): as the
    kernel decides within a call (runner.lead_after) after the first speed; at the first, the start from rest (any
    phase) or a given initial state (kept at phase 0: no lead-in)."""
    from .hunting import LEAD_GIVEN, LEAD_NONE
    from .runner import lead_after

    if a > 0:
        return lead_after(int(o["status"][a - 1]), o["px"][a - 1], o["pv"][a - 1], float(sp[a - 1]), float(sp[a]))
    return (LEAD_GIVEN if initial_state is None else LEAD_NONE), o["px"][0], o["pv"][0], float(sp[a])


def _run_job(job):
    if isinstance(job, dict):
        return sweep(**job)
    return sweep(*job)


def sweep_many(jobs, workers: int | None = None) -> list[SweepResult]:
    """Independent sweeps in parallel processes (spawn-safe: call under ``if __name__ == "__main__"``).

    Args:
        jobs: each a dict of sweep() keyword arguments (model, speeds, direction, options, initial_state) or a
            tuple (model, speeds[, direction]).
        workers: processes (default: all cores, at most one per job).
    Returns:
        The SweepResults in the order of `jobs`.
    """
    jobs = list(jobs)
    if not jobs:
        return []
    workers = workers or os.cpu_count() or 1
    workers = max(1, min(int(workers), len(jobs)))
    if workers == 1:
        return [_run_job(j) for j in jobs]
    import multiprocessing

    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        return list(pool.map(_run_job, jobs))
