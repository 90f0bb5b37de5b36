"""Operating maps: the steady response of a gear pair over torque × speed, forward and backward (pure data).

One job per torque: the Case at that torque (its mesh stiffness is the loaded tooth contact analysis at that
torque, so κ_i, F and ω_n all change), a continuation sweep in each direction, and per speed the dynamic factor
K_v, the peak of solver.analysis.dynamic_factor's force (with the in-contact damping term, its default) over a
steady period: a periodic speed's from the sweep's record of its orbit, a speed without a period's from one more
period integrated from the sweep's final state (a window of KV_RECORD_PERIODS, rounded up to forcing periods).
Jobs run in this process, on local worker processes or on a Dask scheduler (solver.manufacturing.montecarlo.run_jobs,
as the Monte Carlo); the result depends only on the inputs.

Per cell (torque, direction, speed): max x̄ (DTE peak, ×2b and µm), K_v, the contact regime, the period (mesh
periods, 0 = none), the sweep status; per (torque, speed): hysteresis (forward and backward branches differ by
more than notable.BRANCH_TOL backlashes in max x̄), and the pinion speed in rpm (ω_n depends on the torque).

Regimes (REGIMES, the integer codes of `regime`): no_loss / single_sided / double_sided from the steady contact
fractions (regimes.classify_fractions, Kahraman & Singh); "chaotic" = bounded but no period found up to
options.max_period forcing periods within the transient cap (the sweep's not_periodic: chaotic or
quasi-periodic; no Lyapunov test per cell); "unbounded" = the growth test of validity.py or a divergence, in
the sweep or in the K_v period integrated after a not-periodic one (a response that still grows: seen with the
whole error spectrum at light load, where the sweep's record stayed bounded and the next period overflowed; a
periodic record closed within the tolerance cannot).
A beyond-validity cell keeps its contact regime; its status says beyond_validity.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
import numpy as np

from ..validation import InputError, integer, real
from .notable import BRANCH_TOL
from .regimes import classify_fractions

REGIMES = ("no_loss", "single_sided", "double_sided", "chaotic", "unbounded")
_CONTACT = {"no_impact": 0, "single_sided_impact": 1, "double_sided_impact": 2}
MAX_CELLS = 2_000_000  # torques × speeds × directions: bounds memory and time of one request
KV_RECORD_PERIODS = 64  # mesh periods integrated for K_v when the response has no period (as simulate records)


@dataclass(frozen=True)
class MapJob:
    """One torque of a map (picklable: it travels to worker processes or Dask workers)."""

    index: int
    case: object  # solver.case.Case
    torque_Nm: float
    speeds: tuple
    directions: tuple
    full_spectrum: bool
    options: object = None
    join_directions: bool = True  # the backward sweep joined to the forward one (solver.sweep's join)


def _steady_force_peak(model, speed: float, state, period: int, options, cache: dict | None = None) -> float:
    """K_v = max F_mesh/F_static over one steady period from `state` (z, z') at phase 0: dynamic_factor's force
    (κ g(z) + 2ζ z' in contact, its default) and parabola refinement, on the coarse grid, as steady.record computes
    it while integrating. NaN if that period grows without bound. ``cache`` keeps, across the calls of one model,
    κ on one mesh period of each step count (it does not depend on the speed) and the last speed's tables (the
    other direction's cell at that speed needs them next)."""
    from ..integrator import tables
    from ..steady import DIVERGENCE_BOUND, record
    from ..sweep import kappa_grid

    cache = {} if cache is None else cache
    last = cache.get("tables")
    if last is None or last[0] != speed:
        last = cache["tables"] = (speed, tables(model, speed, options, keep=False))
    par, ipar, ka, kp, ea, ep, A, B, E, lz = last[1]
    n, ne = int(ipar[0]), int(ipar[1])
    nper = period if period > 0 else int(math.ceil(KV_RECORD_PERIODS / ne) * ne)
    grids = cache.setdefault("kappa", {})
    if n not in grids:
        grids[n] = kappa_grid(model, n)
    px, pv, stats, dur, none = np.empty(nper + 1), np.empty(nper + 1), np.zeros(4), np.zeros(3), np.empty(1)
    z, v = record(float(state[0]), float(state[1]), nper, A, B, E, par, ipar, ka, kp, ea, ep, lz, False, none, none,
                  np.empty(1, np.int8), px, pv, stats, dur, False, np.zeros(4), grids[n])
    if not (abs(z) < DIVERGENCE_BOUND and abs(v) < DIVERGENCE_BOUND and abs(stats[0]) < DIVERGENCE_BOUND
            and abs(stats[1]) < DIVERGENCE_BOUND and math.isfinite(stats[3])):  # NaN fails the comparisons too
        return math.nan  # the period from the sweep's final state grew without bound: no steady force to take
    return float(stats[3]) / model.load


def run_map_job(job: MapJob) -> dict:
    """Both sweeps of one torque and the per-speed figures (arrays over directions × speeds, speeds ascending)."""
    from ..sweep import sweep_directions

    case = job.case.replace(torque_Nm=job.torque_Nm)
    model = case.to_model(full_spectrum=job.full_spectrum)
    speeds = np.asarray(job.speeds, float)
    shape = (len(job.directions), speeds.size)
    out = {k: np.full(shape, np.nan) for k in ("max", "min", "k_v")}
    out.update(period=np.zeros(shape, np.int64), regime=np.zeros(shape, np.int64), status=np.empty(shape, "<U16"))
    cache: dict = {}  # κ on one period and the last speed's tables, shared by the speeds (_steady_force_peak)
    # K_v of a periodic speed from the sweep's own record of its orbit (sweep's dynamic_factor): integrating
    # another period from its final state gave the same orbit again, to the closure tolerance, and took a third of
    # a map's time
    runs = sweep_directions(model, speeds, job.directions, join=job.join_directions, options=job.options,
                            dynamic_factor=True)
    orders = [np.argsort(res.speed, kind="stable") for res in runs]
    # A speed without a period gets one more period integrated from the sweep's final state: K_v over it, and a
    # check that it stays bounded (a response that still grows was seen at light load with the whole error
    # spectrum). Speed by speed, both directions in turn: that record needs the speed's tables, which the
    # second direction then finds in the cache.
    done: dict = {}  # (speed, final state, period) -> K_v: a backward speed that joined the forward orbit ends
    # in the forward's final state (solver.sweep's join), and the record from the same state is the same record
    for j in range(speeds.size):
        for d, (res, order) in enumerate(zip(runs, orders)):
            i = order[j]
            st = str(res.status[i])
            out["status"][d, j], out["max"][d, j], out["min"][d, j] = st, res.max[i], res.min[i]
            out["period"][d, j] = int(res.period[i])
            if st in ("diverged", "unbounded"):
                out["regime"][d, j] = REGIMES.index("unbounded")
                continue
            contact = _CONTACT.get(classify_fractions(res.contact_fraction[i]), 0)
            out["regime"][d, j] = REGIMES.index("chaotic") if st == "not_periodic" else contact
            key = (float(res.speed[i]), float(res.final_state[i][0]), float(res.final_state[i][1]), int(res.period[i]))
            k_v = float(res.k_v[i]) if key[3] > 0 else math.nan  # a period: the sweep's record of it
            if not math.isfinite(k_v):
                k_v = done.get(key)
                if k_v is None:
                    k_v = done[key] = _steady_force_peak(model, key[0], res.final_state[i], key[3], job.options,
                                                         cache)
            if math.isnan(k_v):  # the sweep's record was bounded, the one after it is not: a growing response
                out["status"][d, j], out["regime"][d, j] = "unbounded", REGIMES.index("unbounded")
                out["max"][d, j] = out["min"][d, j] = np.nan
            out["k_v"][d, j] = k_v
    scale = model.scale
    out["backlash_m"] = scale.backlash_m
    out["pinion_rpm"] = np.array([scale.pinion_rpm(float(s)) for s in speeds])
    out["load"] = model.load
    out["error_period_mesh_cycles"] = int(model.error_period_mesh_cycles)
    out["errors"] = bool(any(amplitude != 0.0 for amplitude, _ in model.error))
    return out


@dataclass(frozen=True)
class OperatingMap:
    """Arrays (T torques, D directions, S speeds); speeds ascending, directions as asked."""

    torques_Nm: np.ndarray
    speeds: np.ndarray
    directions: tuple
    max_x: np.ndarray  # (T, D, S) max x̄ (DTE peak in units of 2b); NaN where unbounded
    min_x: np.ndarray
    k_v: np.ndarray  # (T, D, S) dynamic factor; NaN where unbounded
    regime: np.ndarray  # (T, D, S) index into REGIMES
    period: np.ndarray  # (T, D, S) mesh periods, 0 = none
    status: np.ndarray  # (T, D, S) the sweep status
    backlash_m: np.ndarray  # (T,) 2b (the same for every torque)
    pinion_rpm: np.ndarray  # (T, S)
    meta: dict = field(default_factory=dict)

    @property
    def dte_um(self) -> np.ndarray:
        """(T, D, S) the DTE peak max x̄·2b in µm."""
        return self.max_x * self.backlash_m[:, None, None] * 1e6

    @property
    def hysteresis(self) -> np.ndarray:
        """(T, S) True where the forward and backward branches differ (both computed and bounded)."""
        if set(self.directions) != {"forward", "backward"}:
            return np.zeros((self.torques_Nm.size, self.speeds.size), bool)
        f, b = self.max_x[:, self.directions.index("forward")], self.max_x[:, self.directions.index("backward")]
        with np.errstate(invalid="ignore"):
            return np.isfinite(f) & np.isfinite(b) & (np.abs(f - b) > BRANCH_TOL)

    def to_dict(self) -> dict:
        """JSON-ready (NaN as null): per direction (T, S) lists of max_x, dte_um, k_v, regime names, period,
        status; hysteresis (T, S); the axes."""
        per_direction = {name: {"max_x": _plain(self.max_x[:, d]), "dte_um": _plain(self.dte_um[:, d]),
                                "k_v": _plain(self.k_v[:, d]),
                                "regime": [[REGIMES[c] for c in row] for row in self.regime[:, d].tolist()],
                                "period": self.period[:, d].tolist(), "status": self.status[:, d].tolist()}
                         for d, name in enumerate(self.directions)}
        return {"torques_Nm": self.torques_Nm.tolist(), "speeds": self.speeds.tolist(),
                "directions": list(self.directions), "regimes": list(REGIMES),
                "backlash_m": float(self.backlash_m[0]), "pinion_rpm": self.pinion_rpm.tolist(),
                "hysteresis": self.hysteresis.tolist(), **per_direction, **self.meta}


def _plain(a: np.ndarray) -> list:
    """A 2-D float array as nested lists, NaN as None (JSON null: not a number the model stands behind)."""
    return [[float(v) if math.isfinite(v) else None for v in row] for row in a.tolist()]


def parse_range(flag: str, text: str) -> np.ndarray:
    """'START:STOP:COUNT' (COUNT values from START to STOP inclusive) or one number, as an array."""
    parts = str(text).split(":")
    if len(parts) == 1:
        return np.array([real(flag, _number(flag, parts[0]))])
    if len(parts) != 3:
        raise InputError(flag, f"must be START:STOP:COUNT (e.g. 50:600:40) or one number, got {str(text)[:40]!r}")
    a, b = _number(flag, parts[0]), _number(flag, parts[1])
    count = integer(f"{flag} COUNT", _number(flag, parts[2]), lo=1, hi=100_000)
    return np.linspace(a, b, count)


def _number(flag: str, s: str):
    try:
        v = float(s)
    except ValueError:
        raise InputError(flag, f"must be START:STOP:COUNT numbers, got {s[:40]!r}") from None
    return int(v) if v.is_integer() and "." not in s and "e" not in s.lower() else v


def operating_map(case, torques_Nm, speeds, *, directions=("forward", "backward"), full_spectrum: bool = False,
                  options=None, workers: int | None = None, scheduler: str | None = None, progress=None,
                  pool_startup_s: float | None = None, join_directions: bool = True) -> OperatingMap:
    """The map of the module docstring.

    Args:
        case: a physical solver.case.Case (gear pair, damping, errors, tolerance).
        torques_Nm: pinion torques (> 0, N m). speeds: Ω = ω_m/ω_n values (> 0; sorted ascending).
        directions: "forward" and/or "backward". full_spectrum: generated errors with their whole hunting-cycle
            spectrum (Case.to_model). options: SolverOptions. workers / scheduler: as monte_carlo.
        progress: callback(done_torques, total).
        join_directions: a backward sweep after the forward one takes the forward record where its lead-in
            reaches the forward orbit (solver.sweep's join; montecarlo.monte_carlo's join_directions says what it
            may change). False: every sweep on its own.
    """
    from ..case import Case
    from ..manufacturing.montecarlo import POOL_STARTUP_S, run_jobs

    if not isinstance(case, Case):
        raise InputError("case", f"must be a physical solver.case.Case, got {type(case).__name__}")
    torques = np.asarray(torques_Nm, float).ravel()
    if torques.size < 1 or not np.all(np.isfinite(torques)) or np.any(torques <= 0):
        raise InputError("torque", "must be torques > 0 N m (finite)")
    sp = np.sort(np.asarray(speeds, float).ravel())
    if sp.size < 1 or not np.all(np.isfinite(sp)) or np.any(sp <= 0):
        raise InputError("speeds", "must be speeds Ω > 0 (finite)")
    directions = tuple(directions)
    if not directions or any(d not in ("forward", "backward") for d in directions) or len(set(directions)) < len(
            directions):
        raise InputError("direction", f"must be forward and/or backward, got {directions!r}")
    cells = torques.size * sp.size * len(directions)
    if cells > MAX_CELLS:
        raise InputError("torque", f"× speeds × directions must be at most {MAX_CELLS} cells, got {cells}")
    # Heaviest torque first in the list: run_jobs' pool takes jobs from the back, so the lightest start first and
    # no long job is left alone at the end while the other cores idle (this process takes the cheap ones from the
    # front while the pool starts). Assumption: a lighter load costs more (contact loss and chaotic cells: with
    # the whole error spectrum 50 N m took 7x as long as 600 N m on cnh-28-43); the order changes no result.
    order = np.argsort(-torques, kind="stable")
    jobs = [MapJob(int(i), case, float(torques[i]), tuple(sp.tolist()), directions, bool(full_spectrum), options,
                   bool(join_directions)) for i in order]
    done = run_jobs(jobs, workers=workers, scheduler=scheduler, progress=progress, fn=run_map_job,
                    pool_startup_s=POOL_STARTUP_S if pool_startup_s is None else pool_startup_s)
    res = [None] * torques.size
    for job, r in zip(jobs, done):
        res[job.index] = r
    stack = {k: np.stack([r[k] for r in res]) for k in ("max", "min", "k_v", "regime", "period", "status",
                                                        "pinion_rpm")}
    return OperatingMap(torques_Nm=torques, speeds=sp, directions=directions, max_x=stack["max"],
                        min_x=stack["min"], k_v=stack["k_v"], regime=stack["regime"], period=stack["period"],
                        status=stack["status"], backlash_m=np.array([r["backlash_m"] for r in res]),
                        pinion_rpm=stack["pinion_rpm"],
                        meta={"full_spectrum": bool(full_spectrum), "loads": [r["load"] for r in res],
                              # what excited the sweeps: the errors' period (1: their mesh harmonics only), and
                              # whether there were errors at all (the same at every torque)
                              "error_period_mesh_cycles": res[0]["error_period_mesh_cycles"],
                              "errors": res[0]["errors"]})
