"""Monte Carlo statistics per speed for a solver lane: N error realisations → bands of max x̄ over speed,
P(contact loss), P(backside impact), the distribution of the maxima; with progress and cancellation.

The realisations and the sweep job are solver.manufacturing.montecarlo's (realisation i uses seed + i, so it is
what `python -m solver errors --seed <seed + i>` shows; the same numbers as `python -m solver montecarlo`). This
module runs them in the calling process, one sweep after another, so a dashboard lane (one solver process) can
report progress per chunk of speeds and stop between chunks: should_stop() True raises solver.cancel.Cancelled
(from inside the compiled sweep, within `chunk` speeds). For a batch on many cores use montecarlo.monte_carlo.

Statistics (per speed, over realisations; "envelope" takes the larger max x̄ of the forward and backward sweeps
and counts an event if either branch shows it):
  median, p5, p95, mean of max x̄;  P(contact loss) = share of realisations with some free flight in the steady
  state;  P(backside impact) = share with some coast-side contact;  maxima = the largest max x̄ over every speed
  and direction per realisation, with its histogram.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..cancel import Cancelled
from ..manufacturing.montecarlo import DIRECTIONS, MonteCarloResult, checked_inputs, kept_arrays, realisation_models
from ..validation import integer


@dataclass(frozen=True, eq=False)
class SpeedStatistics:
    speeds: np.ndarray  # (S,) Ω
    direction: str  # "forward", "backward" or "envelope"
    realizations: int
    median: np.ndarray
    p5: np.ndarray
    p95: np.ndarray
    mean: np.ndarray
    p_contact_loss: np.ndarray
    p_backside_impact: np.ndarray
    maxima: np.ndarray  # (N,) per realisation, over every speed and direction
    histogram_counts: np.ndarray
    histogram_edges: np.ndarray

    def to_dict(self) -> dict:
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in self.__dict__.items()}


def statistics(result: MonteCarloResult, direction: str | None = None, *, bins: int = 20) -> SpeedStatistics:
    """SpeedStatistics of a MonteCarloResult (direction None: the envelope of both)."""
    b = result.bands(direction)
    maxima = result.maxima
    finite = maxima[np.isfinite(maxima)]
    counts, edges = np.histogram(finite, bins=integer("bins", bins, lo=1, hi=10_000))
    return SpeedStatistics(speeds=result.speeds, direction=direction or "envelope", realizations=int(result.seeds.size),
                           median=b["p50"], p5=b["p5"], p95=b["p95"], mean=b["mean"],
                           p_contact_loss=b["p_contact_loss"], p_backside_impact=b["p_backside_impact"],
                           maxima=maxima, histogram_counts=counts, histogram_edges=edges)


def run(base_model, make_errors, *, realizations: int, seed: int = 0, speeds, directions=DIRECTIONS, options=None,
        progress=None, should_stop=None, chunk: int = 8, full_spectrum: bool = False,
        join_directions: bool = True) -> MonteCarloResult:
    """All realisations in this process. progress(done_speeds, total_speeds); should_stop() → Cancelled.

    full_spectrum: every line of each realisation's hunting cycle (as `python -m solver montecarlo` does by
    default) instead of its mesh harmonics (the paper's reduction, this function's default). join_directions: a
    backward sweep after a forward one is joined to it (montecarlo.monte_carlo's join_directions)."""
    from ..sweep import sweep

    n, seed, directions, speeds = checked_inputs(realizations, seed, directions, speeds)
    seeds = np.arange(seed, seed + n, dtype=np.int64)
    shape = (n, len(directions), speeds.size)
    arrays = {k: np.empty(shape, dtype=np.int64 if k == "period" else float)
              for k in ("max", "min", "free", "backside", "period")}
    total, done, rms, harmonics, sets = n * len(directions) * speeds.size, 0, [], [], []
    for i, s in enumerate(seeds):
        if should_stop is not None and should_stop():
            raise Cancelled(f"Monte Carlo stopped after {i} of {n} realisations")
        models, es = realisation_models(base_model, make_errors, [s], full_spectrum=full_spectrum)
        sets.append(es[0])
        forward = None
        for d, direction in enumerate(directions):
            base = done
            tick = None if progress is None else (lambda k, _t, base=base: progress(base + k, total))
            join = forward if (join_directions and direction == "backward") else None
            res = sweep(models[0], speeds, direction, options=options, progress=tick, should_stop=should_stop,
                        chunk=chunk, join=join)
            if direction == "forward":
                forward = res
            kept = kept_arrays(i, res)
            for k in arrays:
                arrays[k][i, d] = kept[k]
            done += speeds.size
            if progress is not None:
                progress(done, total)
    return MonteCarloResult(seeds=seeds, speeds=speeds, directions=directions, max_x=arrays["max"],
                            min_x=arrays["min"], free_fraction=arrays["free"], backside_fraction=arrays["backside"],
                            period=arrays["period"], rms_m=np.array([e.rms_m for e in sets]),
                            harmonics=np.array([e.harmonics for e in sets]),
                            meta={"full_spectrum": full_spectrum, "error_options": sets[0].options.to_dict()})
