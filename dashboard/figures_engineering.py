"""The engineer's figures (plain plotly dicts, dashboard/figures/'s Fig and helpers).

  stiffness_ste(pair, st)       k and STE over one mesh cycle at the torque, contact zones shaded, relief starts
  load_sharing(pair, st)        the share of the load each tooth pair carries over the cycle
  kchart(error_set, which)      the K-chart band of one gear with the drawn tooth profiles
  dynamic_factor_speed(...)     spurdyn's K_v and ISO 6336-1 method B over speed (rpm)
  monte_carlo_bands(...)        median and 5–95 % band of max x̄, P(contact loss), P(backside impact) over speed
The curves are the solver's arrays converted to display units only (N/µm, µm, deg, rpm): tests compare them.
Wired into the dashboard by dashboard/session_review.py (the Stiffness / STE and Monte Carlo tabs).
"""
from __future__ import annotations

import numpy as np

from solver.gears.zones import contact_zones, loaded_pairs, relief_marks, roll_angle_deg

from .figures.base import BACKWARD, FORWARD, Fig, _layout, _range, _scatter

ZONE_COLOURS = {1: "#f3d9b1", 2: "#cfe3f5", 3: "#d9f0d3"}  # single / double / triple contact


def _shade_zones(fig: Fig, pair) -> None:
    """One rect per zone of constant geometric contact count (below the traces) and a legend entry per count."""
    for u0, u1, n in contact_zones(pair):
        x0, x1 = (float(v) for v in roll_angle_deg(pair, [u0, u1]))
        fig.layout["shapes"].append({"type": "rect", "xref": "x", "yref": "paper", "x0": x0, "x1": x1, "y0": 0,
                                     "y1": 1, "fillcolor": ZONE_COLOURS.get(n, "#eeeeee"), "opacity": 0.55,
                                     "line": {"width": 0}, "layer": "below", "name": f"{n} pair(s)"})
    for n in sorted({n for *_, n in contact_zones(pair)}):
        fig.add_trace({"type": "scatter", "x": [None], "y": [None], "mode": "markers", "name": f"{n}-pair zone",
                       "marker": {"symbol": "square", "size": 10, "color": ZONE_COLOURS.get(n, "#eeeeee")}})


def _mark_relief(fig: Fig, pair) -> None:
    for u, label in relief_marks(pair):
        x = float(roll_angle_deg(pair, u))
        fig.line(x, axis="x", color="#8e44ad", dash="dash", width=1.2)
        fig.add_annotation(text=label, x=x, y=1.0, yref="paper", xanchor="left", yanchor="top", showarrow=False,
                           textangle=-90, font=dict(size=9, color="#8e44ad"))


def stiffness_ste(pair, st) -> Fig:
    """k (N/µm, top) and STE (µm, bottom) against the pinion rotation over one mesh cycle (deg)."""
    x = roll_angle_deg(pair, st.mesh_position)
    fig = Fig()
    _layout(fig, title=f"mesh stiffness and STE at {st.torque_Nm:g} N m (ε_α = {st.contact_ratio:.3f})",
            xaxis="pinion rotation in the mesh cycle (deg)", yaxis="k (N/µm)", legend_rows=1)
    fig.add_trace(_scatter(x, st.k * 1e-6, mode="lines", name="k", line={"color": FORWARD, "width": 1.6}))
    fig.add_trace(_scatter(x, st.ste * 1e6, mode="lines", name="STE", yaxis="y2",
                           line={"color": BACKWARD, "width": 1.6}))
    fig.update_layout(yaxis=dict(domain=[0.54, 1.0]),
                      yaxis2=dict(domain=[0.0, 0.44], anchor="x", title=dict(text="STE (µm)"), showgrid=True,
                                  gridcolor="#e6e6e6", zeroline=False),
                      xaxis=dict(anchor="y2", range=[0.0, float(roll_angle_deg(pair, 1.0))]))
    _shade_zones(fig, pair)
    _mark_relief(fig, pair)
    return fig


def load_sharing(pair, st) -> Fig:
    """Share of the tooth force per pair (0..1) over the cycle; pairs that never carry load are left out."""
    x = roll_angle_deg(pair, st.mesh_position)
    fig = Fig()
    loaded = loaded_pairs(st.load_share)
    _layout(fig, title=f"load sharing at {st.torque_Nm:g} N m (up to {int(loaded.max())} pairs loaded)",
            xaxis="pinion rotation in the mesh cycle (deg)", yaxis="share of the tooth force")
    for j in range(st.load_share.shape[1]):
        share = st.load_share[:, j]
        if np.any(share > 0):
            fig.add_trace(_scatter(x, share, mode="lines", name=f"pair {j}", line={"width": 1.6}))
    fig.update_layout(yaxis=dict(range=[-0.03, 1.03]), xaxis=dict(range=[0.0, float(roll_angle_deg(pair, 1.0))]))
    _shade_zones(fig, pair)
    _mark_relief(fig, pair)
    return fig


def kchart(error_set, which: int = 0, *, teeth_shown: int = 5, points: int = 300) -> Fig:
    """The K-chart band (lower/upper allowance), the design relief and `teeth_shown` drawn profiles (µm)."""
    prof = error_set.profiles[which]
    c = prof.chart.curves(points)
    name = ("pinion", "gear")[which]
    fig = Fig()
    _layout(fig, title=f"K-chart of the {name}, seed {error_set.seed} ({prof.teeth} teeth drawn)",
            xaxis="roll angle ξ (deg)", yaxis="deviation, + = lack of material (µm)")
    fig.add_trace(_scatter(c["roll_deg"], c["lower_m"] * 1e6, mode="lines", name="lower allowance",
                           line={"color": "#555", "width": 1}))
    fig.add_trace(_scatter(c["roll_deg"], c["upper_m"] * 1e6, mode="lines", name="upper allowance", fill="tonexty",
                           fillcolor="rgba(154,167,184,0.3)", line={"color": "#555", "width": 1}))
    fig.add_trace(_scatter(c["roll_deg"], c["design_m"] * 1e6, mode="lines", name="design relief",
                           line={"color": "#222", "dash": "dash", "width": 1.2}))
    drawn = prof.evaluate(c["roll_deg"])
    for t in range(min(teeth_shown, prof.teeth)):
        fig.add_trace(_scatter(c["roll_deg"], drawn[t] * 1e6, mode="lines", name=f"tooth {t}",
                               line={"width": 1}, legendgroup="teeth", showlegend=t == 0 or teeth_shown <= 3))
        fig.add_trace(_scatter(prof.roll_deg, prof.deviation_m[t] * 1e6, mode="markers", showlegend=False,
                               marker={"size": 4}, legendgroup="teeth", name=f"tooth {t} points"))
    return fig


def dynamic_factor_speed(speeds_rpm, k_v, iso_k_v=None, *, resonance_rpm: float | None = None) -> Fig:
    """spurdyn's K_v and (optionally) ISO 6336-1 method B's over the pinion speed (rpm)."""
    fig = Fig()
    _layout(fig, title="dynamic factor K_v = max mesh force / static force", xaxis="pinion speed (rpm)",
            yaxis="K_v")
    fig.add_trace(_scatter(speeds_rpm, k_v, mode="lines+markers", name="spurdyn (Eq. 1)",
                           line={"color": FORWARD}, marker={"size": 3}))
    if iso_k_v is not None:
        fig.add_trace(_scatter(speeds_rpm, iso_k_v, mode="lines", name="ISO 6336-1:2006 method B",
                               line={"color": BACKWARD, "dash": "dash"}))
    if resonance_rpm is not None:
        fig.line(float(resonance_rpm), axis="x", color="#222", dash="dot")
    fig.line(1.0, axis="y", color="#7f8c9d")
    return fig


def monte_carlo_bands(stats, speed_axis=None, *, axis_title: str = "Ω = ω_m/ω_n") -> Fig:
    """stats: solver.analysis.mc_speed.SpeedStatistics. speed_axis: the speeds in display units (rpm…)."""
    x = stats.speeds if speed_axis is None else np.asarray(speed_axis)
    fig = Fig()
    _layout(fig, title=f"Monte Carlo over {stats.realizations} error realisations", xaxis=axis_title,
            yaxis="max x̄ (×2b)", legend_rows=2)
    # the band's lower edge: its legend entry is the band's ("5–95 %"), not one of its own
    fig.add_trace(_scatter(x, stats.p5, mode="lines", name="5 %", showlegend=False,
                           line={"color": FORWARD, "width": 0.5}))
    fig.add_trace(_scatter(x, stats.p95, mode="lines", name="5–95 %", fill="tonexty",
                           fillcolor="rgba(31,95,168,0.2)", line={"color": FORWARD, "width": 0.5}))
    fig.add_trace(_scatter(x, stats.median, mode="lines", name="median", line={"color": FORWARD, "width": 1.8}))
    fig.add_trace(_scatter(x, stats.p_contact_loss, mode="lines", name="P(contact loss)", yaxis="y2",
                           line={"color": "#e9b500"}))
    fig.add_trace(_scatter(x, stats.p_backside_impact, mode="lines", name="P(backside impact)", yaxis="y2",
                           line={"color": "#d62728"}))
    # an explicit range over the bands (the probability traces on y2 must not set it) and room for y2's labels;
    # y2's own ticks 0 … 1 (left alone, plotly lined them up with the left axis' grid: 0.182, 0.445, …)
    fig.update_layout(yaxis=dict(range=_range(np.concatenate([stats.p5, stats.p95, stats.median]))),
                      yaxis2=dict(overlaying="y", side="right", range=[-0.02, 1.02], title=dict(text="probability"),
                                  tickmode="array", tickvals=[0.0, 0.25, 0.5, 0.75, 1.0],
                                  ticktext=["0", "0.25", "0.5", "0.75", "1"], showgrid=False, zeroline=False),
                      margin=dict(r=52))
    return fig


def maxima_histogram(stats) -> Fig:
    """The distribution of the maxima: each realisation's max x̄ over every speed and direction (the Monte Carlo's
    ``histogram_counts`` over ``histogram_edges``), with its median; a realisation that diverged is not counted."""
    edges = np.asarray(stats.histogram_edges, float)
    counts = np.asarray(stats.histogram_counts, float)
    maxima = np.asarray(stats.maxima, float)
    finite = maxima[np.isfinite(maxima)]
    fig = Fig()
    _layout(fig, title=f"Distribution of the maxima ({finite.size} of {maxima.size} realisations)",
            xaxis="max x̄ over the speeds and directions (×2b)", yaxis="realisations")
    if edges.size >= 2:
        fig.add_trace({"type": "bar", "x": 0.5 * (edges[1:] + edges[:-1]), "y": counts, "width": np.diff(edges),
                       "name": "realisations", "marker": {"color": FORWARD, "opacity": 0.75}})
    if finite.size:
        med = float(np.median(finite))
        fig.line(med, axis="x", color=BACKWARD, dash="dash", width=2.0)
        fig.add_annotation(text=f"median {med:.3f}", x=med, y=1.0, yref="paper", xanchor="left", yanchor="top",
                           showarrow=False, font=dict(size=10), bgcolor="rgba(255,255,255,0.85)")
    return fig
