"""Bifurcation diagrams: Poincaré points of forward and backward sweeps against Ω, by regime, chaotic bands.

The data only (no plotting: solver/ stays free of plotly). `bifurcation_diagram` runs the sweeps and their
analysis; `diagram_points` flattens one sweep into (Ω, x̄, regime code, chaotic) rows for a scatter plot;
`chaotic_bands` turns the per-speed chaos flags into speed intervals for shading.
"""
from __future__ import annotations

import numpy as np

from ..model import Model
from .regimes import regime_codes
from .sweep_analysis import SweepAnalysis, analyze_sweep


def true_runs(flags) -> list[tuple[int, int]]:
    """(first, last) index of every run of consecutive True values, in order."""
    f = np.asarray(flags, bool)
    edges = np.diff(np.concatenate(([0], f.astype(np.int8), [0])))
    return [(int(a), int(b) - 1) for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1))]


def chaotic_bands(speed, chaotic) -> list[tuple[float, float]]:
    """Contiguous runs of chaotic speeds as [lo, hi] intervals (edges halfway to the neighbouring speeds).

    The speeds may be in any order (a backward sweep); the bands are returned in increasing Ω.
    """
    speed = np.asarray(speed, float)
    order = np.argsort(speed)
    s, f = speed[order], np.asarray(chaotic, bool)[order]
    bands = []
    for i, j in true_runs(f):
        lo = s[i] if i == 0 else 0.5 * (s[i - 1] + s[i])
        hi = s[j] if j == s.size - 1 else 0.5 * (s[j] + s[j + 1])
        bands.append((float(lo), float(hi)))
    return bands


def diagram_points(sweep, analysis: SweepAnalysis | None = None) -> dict:
    """Flattened Poincaré points of a sweep: {speed, x, regime (code), chaotic} arrays of equal length."""
    pts = np.asarray(sweep.poincare, float)
    n, m = pts.shape
    speed = np.repeat(np.asarray(sweep.speed, float), m)
    x = pts.ravel()
    keep = np.isfinite(x)
    out = {"speed": speed[keep], "x": x[keep]}
    if analysis is not None:
        out["regime"] = np.repeat(regime_codes(analysis.regime), m)[keep]
        out["chaotic"] = np.repeat(analysis.chaotic, m)[keep]
    return out


def bifurcation_diagram(model: Model, speeds, *, directions=("forward", "backward"), iterations: int = 500,
                        options=None, progress=None) -> dict:
    """Sweeps in each direction and their analysis: {direction: (SweepResult, SweepAnalysis)}.

    Each sweep starts from the static equilibrium at its first speed (as :func:`solver.sweep.sweep` does) and
    continues from speed to speed; forward and backward branches differ where the response is multi-valued.
    """
    from ..sweep import sweep as run_sweep

    speeds = np.sort(np.asarray(speeds, float))
    out = {}
    for d in directions:
        sw = run_sweep(model, speeds if d == "forward" else speeds[::-1], direction=d, options=options)
        out[d] = (sw, analyze_sweep(model, sw, iterations=iterations, options=options, progress=progress))
    return out
