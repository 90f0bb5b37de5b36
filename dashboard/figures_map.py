"""The operating map as a heat map over torque × speed (dashboard/session_map.py draws it).

One quantity and one sweep direction at a time; the hysteresis region (forward and backward branches differ) is
outlined in both. Cells the model cannot stand behind carry no number: unbounded growth is blank in the numeric
views and marked ✕, and forms its own class in the regime view; a bounded response beyond the model's validity
(solver/analysis/validity.py: tooth compression beyond MAX_COMPRESSION_BACKLASHES) is blank in the numeric views
and marked △, and keeps its contact regime, marked △ too, in the regime view. In the period view a cell without a
period (chaotic, quasi-periodic or not settled within the cap) is blank as well: "no period" is not a number.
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
UNBOUNDED_MARK, BEYOND_MARK = "unbounded (not data)", "beyond validity (not data)"  # legend names of the marks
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
    beyond = np.asarray(omap.status[:, d]) == "beyond_validity"
    if key != "regime":
        z = np.where(beyond, np.nan, z)
    if key == "period":
        z = np.where(z > 0, z, np.nan)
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
        title = unit if key == "period" else _scale_title(trace, z, unit)  # periods: a few whole numbers
        trace.update(colorscale="Viridis", colorbar=dict(title=dict(text=title), thickness=12))
    fig.add_trace(trace)
    hyst = np.asarray(omap.hysteresis, float)
    if hyst.any():
        fig.add_trace(dict(type="contour", x=speeds.tolist(), y=torques.tolist(), z=hyst.tolist(), showscale=False,
                           contours=dict(start=0.5, end=0.5, size=1.0, coloring="none"),
                           line=dict(color="#ffffff", width=2.5, dash="dot"), name="hysteresis",
                           showlegend=False, hoverinfo="skip"))
        # a contour's legend entry shows no line sample, and white would not show on the legend's white: a
        # legend-only line names the outline
        fig.add_trace(dict(type="scatter", mode="lines", x=[None], y=[None], line=dict(color="#444444", dash="dot"),
                           name="hysteresis (white dots)", showlegend=True, hoverinfo="skip"))
    bad = np.asarray(omap.regime[:, d]) == REGIMES.index("unbounded")
    marks = [(beyond, "triangle-up-open", "#ff7f0e", BEYOND_MARK)]
    if key != "regime":
        marks.insert(0, (bad, "x", "#d62728", UNBOUNDED_MARK))
    for cells, symbol, colour, name in marks:
        if cells.any():
            ti, si = np.nonzero(cells)
            fig.add_trace(dict(type="scatter", mode="markers", x=speeds[si].tolist(), y=torques[ti].tolist(),
                               marker=dict(symbol=symbol, size=7, color=colour), name=name, showlegend=True))
    title = f"Operating map, {direction}: {quantity} ({excitation(omap)})"
    # a row per legend entry: in a panel a third of a projector wide they do not fit side by side beside the
    # colour bar, and a legend of more rows than reserved grows over the title
    entries = sum(1 for t in fig.data if t.get("showlegend"))
    return _layout(fig, title=title, xaxis="Ω = ω_m/ω_n", yaxis="torque (N m)", legend_rows=max(1, entries))


def _scale_title(trace: dict, z: np.ndarray, unit: str) -> str:
    """The colour bar's title; where a few cells lie far above the rest (K_v of a few hundred at a light torque,
    where the static force is small), the scale stops at the largest value inside Tukey's far-out fence
    (Q3 + 3·IQR) and says so, and those cells take its top colour (their hover shows their value): otherwise
    every other cell is one dark colour."""
    finite = z[np.isfinite(z)]
    if finite.size >= 8:
        q1, q3 = np.percentile(finite, [25, 75])
        inside = finite[finite <= q3 + 3.0 * (q3 - q1)]
        if q3 > q1 and inside.size < finite.size:
            top = float(inside.max())
            trace.update(zmin=float(finite.min()), zmax=top)
            return f"{unit}<br>top ≥ {top:.3g}"
    return unit


def excitation(omap) -> str:
    """What excited the map's sweeps, from its meta (solver.analysis.operating_map): no errors, the mesh harmonics,
    or the whole hunting-cycle spectrum."""
    if not omap.meta.get("errors", True):
        return "no errors"
    # short: the title is one line in a panel a third of a projector wide
    return "whole error spectrum" if int(omap.meta.get("error_period_mesh_cycles", 1)) > 1 else "mesh harmonics"


def not_data_summary(omap) -> str:
    """The cells shown as not data, counted per direction ("" if none): e.g. "unbounded cells: forward 16,
    backward 14"."""
    from solver.analysis.operating_map import REGIMES

    parts = []
    for label, cells in (("unbounded", np.asarray(omap.regime) == REGIMES.index("unbounded")),
                         ("beyond validity", np.asarray(omap.status) == "beyond_validity")):
        counts = [int(cells[:, d].sum()) for d in range(len(omap.directions))]
        if sum(counts):
            parts.append(f"{label} cells: " + ", ".join(f"{name} {c}" for c, name in zip(counts, omap.directions)))
    return "; ".join(parts)
