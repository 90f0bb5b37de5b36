"""The operating map as a heat map over torque × speed (dashboard/session_map.py draws it).

One quantity and one sweep direction at a time; the hysteresis region (forward and backward branches differ) is
outlined in both; cells the model cannot stand behind (unbounded growth) carry no number: they are blank in the
numeric views and marked ✕, and form their own class in the regime view.
"""
from __future__ import annotations

import math

import numpy as np

from .figures.base import Fig, _layout

QUANTITIES = {  # label -> (what it shows, colour-bar title)
    "DTE peak (µm)": ("dte_um", "µm"),
    "max x̄ (× 2b)": ("max_x", "× 2b"),
    "dynamic factor K_v": ("k_v", "K_v"),
    "contact regime": ("regime", ""),
    "period (mesh periods)": ("period", "T"),
}
REGIME_COLOURS = ("#2a9d4a", "#1f5fa8", "#d62728", "#7b2fbe", "#555555")  # no loss … unbounded (Okabe-Ito-ish)


def _nested(a: np.ndarray) -> list:
    """(T, S) as nested lists with None where not a number (plotly leaves those cells blank)."""
    return [[float(v) if math.isfinite(v) else None for v in row] for row in a.tolist()]


def map_heatmap(omap, quantity: str, direction: str) -> Fig:
    """Heat map of ``quantity`` (a QUANTITIES label) for ``direction`` ("forward" | "backward")."""
    from solver.analysis.operating_map import REGIMES

    key, unit = QUANTITIES[quantity]
    d = omap.directions.index(direction)
    z = np.asarray(getattr(omap, key)[:, d], float)  # every QUANTITIES key is an (T, D, S) array of the map
    speeds, torques = np.asarray(omap.speeds, float), np.asarray(omap.torques_Nm, float)
    fig = Fig()
    trace = dict(type="heatmap", x=speeds.tolist(), y=torques.tolist(), z=_nested(z), hoverongaps=False,
                 name=quantity, showlegend=False)
    if key == "regime":
        n = len(REGIMES)
        scale = []
        for i, c in enumerate(REGIME_COLOURS[:n]):  # a step per class
            scale += [[i / n, c], [(i + 1) / n, c]]
        trace.update(zmin=-0.5, zmax=n - 0.5, colorscale=scale,
                     colorbar=dict(tickvals=list(range(n)), ticktext=[r.replace("_", " ") for r in REGIMES],
                                   thickness=12))
    else:
        trace.update(colorscale="Viridis", colorbar=dict(title=dict(text=unit), thickness=12))
    fig.add_trace(trace)
    hyst = np.asarray(omap.hysteresis, float)
    if hyst.any():
        fig.add_trace(dict(type="contour", x=speeds.tolist(), y=torques.tolist(), z=hyst.tolist(), showscale=False,
                           contours=dict(start=0.5, end=0.5, size=1.0, coloring="none"),
                           line=dict(color="#ffffff", width=2.5, dash="dot"), name="hysteresis: forward ≠ backward",
                           showlegend=True, hoverinfo="skip"))
    bad = np.asarray(omap.regime[:, d]) == REGIMES.index("unbounded")
    if key != "regime" and bad.any():
        ti, si = np.nonzero(bad)
        fig.add_trace(dict(type="scatter", mode="markers", x=speeds[si].tolist(), y=torques[ti].tolist(),
                           marker=dict(symbol="x", size=7, color="#d62728"),
                           name="unbounded: not data", showlegend=True))
    title = f"Operating map, {direction}: {quantity} (mesh harmonics)"
    return _layout(fig, title=title, xaxis="Ω = ω_m/ω_n", yaxis="torque (N m)")
