"""What the diagrams get on top of the sweeps, kept out of their builders: the point solve at its speed, and the
forward branch made visible where it lies on the backward one.

The point solve is drawn as stars: its max and min on the amplitude–frequency diagram, its Poincaré points on the
bifurcation diagram. Where a point solve (from rest, say) settles on another orbit than the branches, the stars
stand off the curves: the coexisting attractor is seen, not only said.
"""
from __future__ import annotations

import numpy as np

from . import figures as F

POINT_COLOR = "#111111"


def _star(x, y, name: str, hover: str) -> dict:
    return F._scatter(x, y, mode="markers", name=name,
                      marker=dict(symbol="star", size=11, color="#ffd23f", line=dict(color=POINT_COLOR, width=1.2)),
                      hovertemplate=hover + "<extra></extra>")


def _widen(fig, values) -> None:
    """Stretch a fixed y range to hold ``values`` (the builders set ranges from the sweeps alone)."""
    y = fig.layout.get("yaxis", {}).get("range")
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if y is None or v.size == 0:
        return
    lo, hi = min(y[0], float(v.min())), max(y[1], float(v.max()))
    pad = 0.04 * (hi - lo) if (lo < y[0] or hi > y[1]) else 0.0
    fig.update_layout(yaxis=dict(range=[lo - pad * (lo < y[0]), hi + pad * (hi > y[1])]))


def point_on_amplitude(fig, resp, label: str):
    """The point solve's max and min of x̄ at its speed."""
    s = float(resp.speed)
    fig.add_trace(_star([s, s], [resp.max, resp.min], f"point solve ({label})",
                        f"point solve from {label}<br>Ω = %{{x:.3f}}<br>x̄ = %{{y:.3f}} × 2b"))
    _widen(fig, [resp.max, resp.min])
    return fig


def point_on_bifurcation(fig, resp, label: str):
    """The point solve's Poincaré points at its speed (the settled ones: the last up to 64)."""
    px = np.asarray(resp.poincare_x, float)
    px = px[np.isfinite(px)][-64:]
    if px.size:
        fig.add_trace(_star(np.full(px.size, float(resp.speed)), px, f"point solve ({label})",
                            f"point solve from {label}<br>Ω = %{{x:.3f}}<br>x̄ = %{{y:.4f}} × 2b"))
    return fig


def separate_branches(fig):
    """Backward lines drawn wide and light under the forward ones: where both branches coincide (no errors, no
    hysteresis) the forward curve stays visible instead of hiding under the backward one drawn after it."""
    back = [t for t in fig.data if t.get("line", {}).get("color") == F.BACKWARD and t.get("mode", "").startswith("lines")]
    for t in back:
        t["line"] = dict(t["line"], width=4.0)
        t["opacity"] = min(float(t.get("opacity", 1.0)), 0.45)
    ids = {id(t) for t in back}
    fig.data = back + [t for t in fig.data if id(t) not in ids]  # drawn first: underneath
    return fig


def section_on_phase(fig, section):
    """A dense Poincaré section (dashboard.chaos.SectionResult) on the phase portrait: every point (a few thousand:
    the cloud is the result, so it is not cut to the figures' marker budget), small, under the trajectory's own
    Poincaré points; both axes widened to hold it."""
    x, dx = np.asarray(section.x_bar, float), np.asarray(section.dx_bar, float)
    ok = np.isfinite(x) & np.isfinite(dx)
    x, dx = x[ok], dx[ok]
    if not x.size:
        return fig
    trace = F._scatter(x, dx, mode="markers", name=f"dense Poincaré section ({x.size} mesh periods)",
                       marker=dict(color="#7b2fbe", size=2.5, opacity=0.6),
                       hovertemplate="section point<br>x̄ = %{x:.4f} × 2b<br>x̄′ = %{y:.4f}<extra></extra>")
    fig.data.insert(1, trace)  # over the trajectory, under the record's own Poincaré points
    for axis, v in (("xaxis", x), ("yaxis", dx)):
        r = fig.layout.get(axis, {}).get("range")
        if r is not None:
            fig.update_layout(**{axis: dict(range=[min(r[0], float(v.min())), max(r[1], float(v.max()))])})
    return fig


# The presenter's pointer ("Point at Ω"): Okabe–Ito sky blue, which no diagram uses (forward blue, backward
# vermillion, the regimes green / orange / vermillion / purple, the point solve black) and which stays apart
# from them with the common colour-vision deficiencies; translucent, under the curves, so the data stays readable.
POINTER_FILL, POINTER_EDGE = "#56B4E9", "#0b4f7a"
POINTER_OPACITY = 0.45
POINTER_BAND_FRACTION = 0.04  # of the swept speed range: ~13 px on a 330 px plot area, wider on a wide one


def pointer_on_diagram(fig, speed: float, lo: float, hi: float):
    """A band at ``speed`` across the whole plot height, edged, with an "Ω = …" tag at its top.

    The band is clipped to the swept range ``lo``…``hi`` (a shape in data coordinates counts in plotly's
    autorange: unclipped, pointing at the range's end would widen the axis and move the curves). Only layout
    shapes and an annotation: no trace, so the legend and its margin stay as they are."""
    speed, lo, hi = float(speed), float(min(lo, hi)), float(max(lo, hi))
    half = 0.5 * POINTER_BAND_FRACTION * max(hi - lo, 1e-6)
    x0, x1 = max(lo, speed - half), min(hi, speed + half)
    fig.layout.setdefault("shapes", []).append(
        {"type": "rect", "xref": "x", "yref": "paper", "x0": x0, "x1": x1, "y0": 0, "y1": 1,
         "fillcolor": POINTER_FILL, "opacity": POINTER_OPACITY, "line": {"color": POINTER_EDGE, "width": 1.5},
         "layer": "below"})
    fig.layout.setdefault("annotations", []).append(
        {"text": f"<b>Ω = {speed:.3f}</b>", "x": speed, "xref": "x", "y": 1.0, "yref": "paper",
         "xanchor": "center", "yanchor": "top", "showarrow": False, "font": {"size": 11, "color": "#000000"},
         "bgcolor": POINTER_FILL, "bordercolor": POINTER_EDGE, "borderwidth": 1.5, "borderpad": 2})
    return fig
