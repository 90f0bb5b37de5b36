"""Figures of the sweeps (SweepResult runs): the amplitude–frequency curves and the bifurcation diagram, and the
notable speeds offered under them."""
from __future__ import annotations

import math

import numpy as np

from .base import (BACK, BACKWARD, CHAOS, DRIVE, FORWARD, FREE, Fig, MAX_MARKERS, _f32, _layout, _marker, _range,
                   _scatter)


# Plotly markup, not "ω_mesh": the title sat past the figure's bottom edge (its baseline 1 px below it) and the
# expanded (modal) view clips there, so the underscores vanished. The axis now makes room for its title itself.
OMEGA_TITLE = "Ω = ω<sub>mesh</sub> / ω<sub>n</sub>"
_X_TITLE_ROOM = dict(xaxis=dict(automargin=True, title=dict(standoff=6)))


def _legend_in_columns(fig: Fig) -> Fig:
    """The legend in two columns above the plot, with room for all its rows: plotly's horizontal legend put one
    entry a row once the names were too long for a ~440 px plot (1280 px page), and scrolled over the plot."""
    n = sum(1 for t in fig.data if t.get("showlegend", True) is not False) + 1  # + the point solve's (overlays)
    rows = max(1, math.ceil(n / 2))
    fig.update_layout(legend=dict(entrywidth=0.46, entrywidthmode="fraction"), margin=dict(t=30 + 17 * rows))
    return fig


def _sweep_style(result, reference: bool):
    color = FORWARD if str(result.direction).startswith("f") else BACKWARD
    return color, ("dot" if reference else "solid"), (0.55 if reference else 1.0)


def amplitude_frequency(sweeps, *, current_speed: float | None = None, refining: bool = False) -> Fig:
    """max and min of x̄ against Ω; forward/backward in two colours; the no-error reference dotted.

    Speeds the model cannot stand behind (unbounded growth, beyond validity: solver.analysis.validity) are not
    data: left out of the lines and the autorange, drawn as marks at the plot's top edge, and named.

    Args:
        sweeps: iterable of (label, SweepResult, is_reference) with is_reference True for the run without errors.
        current_speed: where the marker goes (the speed slider).
    """
    from ..sweep_marks import valid_mask

    sweeps = list(sweeps)
    fig = Fig().band(-0.5, 0.5, opacity=0.15)
    ys = []
    for label, res, ref in sweeps:
        color, dash, alpha = _sweep_style(res, ref)
        speed = _f32(res.speed)
        ok = valid_mask(res)
        for name, y in (("max", res.max), ("min", res.min)):
            y = np.where(ok, np.asarray(y, float), np.nan)  # a gap, not a line through the invalid speeds
            ys.append(y)
            fig.add_trace(_scatter(speed, y, mode="lines+markers" if len(speed) < 40 else "lines",
                                     name=f"{label} (max, min)", opacity=alpha, legendgroup=label,
                                     showlegend=name == "max", line=dict(color=color, width=1.5, dash=dash),
                                     marker=dict(size=4)))
    _marker(fig, current_speed)
    _layout(fig, title="Amplitude–frequency" + (" (refining…)" if refining else ""),
            xaxis=OMEGA_TITLE, yaxis="max, min of x̄", legend_rows=2 if len(sweeps) > 2 else 1)
    return _finish_diagram(fig, sweeps, ys)


# Kahraman & Singh's regimes (solver.analysis.regimes), coloured as the 3D contact highlights: drive contact
# green, contact loss yellow, backside impact red. The direction is the marker shape.
REGIME_STYLE = {"no_impact": ("no impact", DRIVE), "single_sided_impact": ("single-sided impact", FREE),
                "double_sided_impact": ("double-sided impact", BACK), "chaotic": ("chaotic (λ₁ > 0)", CHAOS),
                "unknown": ("diverged", "#7f8c9d")}
DIRECTION_SYMBOL = {"forward": "circle", "backward": "diamond-open"}


def bifurcation(sweeps, *, current_speed: float | None = None, refining: bool = False) -> Fig:
    """Poincaré points of x̄ against Ω (one column per speed), coloured by regime (impact class, or chaotic where
    the sweep carries the chaos analysis: dashboard.jobs.ClassifiedSweep); forward dots, backward open diamonds.
    Invalid speeds (unbounded, beyond validity) are marks at the top edge, outside the autorange."""
    from ..sweep_marks import regime_labels, valid_mask

    fig = Fig()
    items = [s for s in sweeps if not s[2]] or list(sweeps)  # the with-error runs; reference only if alone
    budget = max(1, MAX_MARKERS // max(1, len(items)))
    shown = []
    for label, res, ref in items:
        xs, ys, rows = _bifurcation_points(res, budget)
        keep = valid_mask(res)[rows] if rows.size else np.zeros(0, bool)
        xs, ys, rows = xs[keep], ys[keep], rows[keep]
        shown.append(ys)
        regimes = np.array(regime_labels(res))[rows] if rows.size else np.array([], dtype=str)
        symbol = DIRECTION_SYMBOL["forward" if str(res.direction).startswith("f") else "backward"]
        for regime, (name, color) in REGIME_STYLE.items():
            pick = regimes == regime
            if pick.any():
                fig.add_trace(_scatter(xs[pick], ys[pick], mode="markers", name=f"{label}: {name}",
                                       marker=dict(color=color, size=3.5, opacity=0.75, symbol=symbol)))
    _marker(fig, current_speed)
    _layout(fig, title="Bifurcation diagram (Poincaré points, by regime)" + (" (refining…)" if refining else ""),
            xaxis=OMEGA_TITLE, yaxis="x̄ at t = k·T<sub>mesh</sub>", legend_rows=2)
    return _finish_diagram(fig, items, shown)


def _bifurcation_points(res, budget: int):
    """(Ω, x̄, sweep row) of the markers of one sweep within ``budget`` points: a period-p speed needs only its p
    points (the last samples, the settled motion); the speeds without a period share the rest, so chaos shows as
    a cloud."""
    pts = np.asarray(res.poincare, dtype=float)
    pts = pts.reshape(len(pts), -1)
    speed = np.asarray(res.speed, dtype=float)
    period = np.asarray(getattr(res, "period", np.zeros(len(pts))), dtype=int).reshape(-1)
    rows = [r[np.isfinite(r)] for r in pts]
    need = [min(len(r), int(p)) if p > 0 else 0 for r, p in zip(rows, period)]
    free = [i for i, p in enumerate(period) if p <= 0]
    share = max(1, (budget - sum(need)) // max(1, len(free))) if free else 0
    xs, ys, idx = [], [], []
    for i, r in enumerate(rows):
        k = need[i] if period[i] > 0 else min(len(r), share)
        if k:
            ys.append(r[-k:])
            xs.append(np.full(k, speed[i]))
            idx.append(np.full(k, i))
    if not xs:
        return np.zeros(0), np.zeros(0), np.zeros(0, dtype=int)
    return np.concatenate(xs), np.concatenate(ys), np.concatenate(idx)


def notable_speeds(sweeps, max_items: int = 24) -> list[tuple[str, float]]:
    """(what, Ω) of the notable speeds (solver.analysis.notable: jumps, contact-loss and backside edges, period
    changes, chaotic bands, unbounded ranges), formatted for the picker."""
    from solver.analysis.notable import notable_speeds as find

    from ..sweep_marks import chaotic_flags

    sweeps = list(sweeps)
    return [(n.what, n.speed) for n in find(sweeps, chaotic_flags(sweeps), max_items=max_items)]


def _finish_diagram(fig, sweeps, ys: list):
    """What both speed diagrams end with: room for the Ω title, a y-range from the data drawn (0.5 always in it),
    the speeds that are not data marked on its edge, the legend in columns."""
    from ..sweep_marks import mark_invalid

    fig.update_layout(**_X_TITLE_ROOM)
    yr = _range(np.concatenate(ys), include=(0.5,)) if ys else None
    if yr:
        fig.update_layout(yaxis=dict(range=yr))
    mark_invalid(fig, sweeps, yr)
    return _legend_in_columns(fig)
