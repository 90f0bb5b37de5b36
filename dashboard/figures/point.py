"""Figures of a point solve (a Response): the time history of z̄ with its contact intervals, the phase portrait,
the spectrum."""
from __future__ import annotations

import math

import numpy as np

from .base import (BACK, FORWARD, FREE, Fig, empty, MAX_LINE_POINTS, MAX_MARKERS, mesh_cycles, minmax_downsample,
                   period_text, plotly_plain, STRIP_LEVELS, _layout, _range, _scatter)
from .style import SHORT_TITLES


def not_data(resp, title: str):
    """For a response the model cannot stand behind (grows without bound: solver.analysis.validity), a figure that
    says so in plain words instead of its curves (an axis to ±3.7e5 was drawn as data); else None."""
    from ..contact_view import NOT_DATA

    if str(getattr(resp, "status", "")) not in NOT_DATA:
        return None
    from ..sweep_marks import wrap

    lines = wrap(f"Ω = {float(resp.speed):.3f}: {resp.message}", 48)  # one long annotation runs off the plot
    fig = empty(f"{title} at Ω = {float(resp.speed):.3f}: {str(resp.status).replace('_', ' ')}",
                "<br>".join(plotly_plain(x) for x in lines))
    fig.layout["annotations"][0]["font"] = dict(size=12, color="#b00020")
    return fig


def time_history(resp, *, show_x: bool = False, show_error: bool = True, show_contact: bool = True,
                 cycles_shown: float = 30.0) -> Fig:
    """z̄ = x̄ − ē (what contact is decided on) over the last ``cycles_shown`` mesh cycles, the dead zone ±½, the
    contact-loss and backside intervals shaded on the time axis; optionally x̄, ē and a contact-state strip."""
    from .. import contact_view as CV

    shown_as_such = not_data(resp, "Time history")
    if shown_as_such is not None:
        return shown_as_such
    t = mesh_cycles(resp)
    keep = t >= t[-1] - cycles_shown
    t = t[keep]
    x, e, c = np.asarray(resp.x)[keep], np.asarray(resp.error)[keep], np.asarray(resp.contact)[keep]
    z = np.asarray(resp.z)[keep]
    fig = Fig().band(-0.5, 0.5)
    for y in (-0.5, 0.5):
        fig.line(y)
    strip = show_contact and len(c) > 0
    for state, color, name in ((CV.FREE, FREE, "contact lost"), (CV.BACK, BACK, "backside impact")):
        fig.spans(CV.intervals(t, z, c, state), color=color, name=name)
    ts, zs = minmax_downsample(t, z)
    hover = "t = %{x:.2f} T<sub>mesh</sub><br>"
    fig.add_trace(_scatter(ts, zs, mode="lines", name="z̄ = x̄ − ē (contact variable)",
                           line=dict(color=FORWARD, width=1.5), hovertemplate=hover + "z̄ = %{y:.3f} × 2b<extra></extra>"))
    shown = [zs]
    if show_x:
        tx, xs = minmax_downsample(t, x)
        fig.add_trace(_scatter(tx, xs, mode="lines", name="x̄ (DTE)", line=dict(color="#7a9cc6", width=1, dash="dot"),
                               hovertemplate=hover + "x̄ = %{y:.3f} × 2b<extra></extra>"))
        shown.append(xs)
    if show_error and np.any(e != 0):
        te, es = minmax_downsample(t, e)
        fig.add_trace(_scatter(te, es, mode="lines", name="ē (error)", line=dict(color="#8c564b", width=0.8),
                               hovertemplate=hover + "ē = %{y:.4f} × 2b<extra></extra>"))
        shown.append(es)
    if strip:  # a small step line under the plot: +1 drive, 0 free, −1 back
        tc, cs = _steps(t, c.astype(np.float32))
        fig.add_trace(_scatter(tc, cs, mode="lines", name="contact state", yaxis="y2", showlegend=False,
                               line=dict(color="#444", width=1, shape="hv"),
                               hovertemplate="t = %{x:.2f} T<sub>mesh</sub><br>contact %{y}<extra></extra>"))
        fig.update_layout(yaxis2=dict(domain=[0.0, 0.13], range=[-1.4, 1.4], tickvals=list(STRIP_LEVELS),
                                      ticktext=list(STRIP_LEVELS.values()), showgrid=False, zeroline=False,
                                      tickfont=dict(size=8), fixedrange=True))
    _layout(fig, title=f"Time history at Ω = {float(resp.speed):.3f}: {period_text(resp)}",
            xaxis="t / T<sub>mesh</sub> (mesh cycles)", yaxis="z̄ = (x − e)/(2b)")
    fig.update_layout(yaxis=dict(range=_range(np.concatenate(shown), include=(0.5,)),
                                 domain=[0.2, 1.0] if strip else [0.0, 1.0]))
    # for large text (presentation mode): the definition is 145 px long at 18 px, the z̄ plot 88 px tall at
    # 1280x720, and plotly centres an axis title on its plot without wrapping it, so the title ran down beside the
    # contact strip and over its "drive"; the short form keeps the symbol and the unit (the legend defines z̄)
    fig.update_layout(meta={SHORT_TITLES: {"yaxis": "z̄ (× 2b)"}})
    fig.add_annotation(text="dead zone ±½: no contact inside", x=0.01, xref="paper", y=-0.5, yref="y",
                       xanchor="left", yanchor="bottom", showarrow=False, font=dict(size=9, color="#5d6b7c"))
    return fig


def _steps(t: np.ndarray, c: np.ndarray):
    """Only the samples where the contact state changes (plus the ends): a step line of a few points."""
    if len(c) == 0:
        return t, c
    change = np.flatnonzero(np.diff(c) != 0) + 1
    idx = np.unique(np.concatenate(([0], change, [len(c) - 1])))
    if len(idx) > MAX_LINE_POINTS:  # chattering: fall back to a plain downsample
        idx = np.linspace(0, len(c) - 1, MAX_LINE_POINTS).astype(int)
    return t[idx], c[idx]


PHASE_POINTS_PER_CYCLE = 200  # a smooth orbit: the solver's grid (~96 a period) is refined by Hermite cubics


def _hermite(x: np.ndarray, dx: np.ndarray, dtau: float, k: int):
    """``k`` points per step between samples, by cubic Hermite interpolation with the known slope x̄' (the curve
    goes through every sample with the right tangent; straight chords between samples made the orbit faceted)."""
    if k <= 1 or len(x) < 2:
        return x, dx
    s = np.arange(k) / k
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    g00, g10, g01, g11 = (6 * s**2 - 6 * s) / dtau, 3 * s**2 - 4 * s + 1, (-6 * s**2 + 6 * s) / dtau, 3 * s**2 - 2 * s
    x0, x1, d0, d1 = x[:-1, None], x[1:, None], dx[:-1, None], dx[1:, None]
    xi = h00 * x0 + h10 * dtau * d0 + h01 * x1 + h11 * dtau * d1
    dxi = g00 * x0 + g10 * d0 + g01 * x1 + g11 * d1
    return np.append(xi.ravel(), x[-1]), np.append(dxi.ravel(), dx[-1])


def phase_portrait(resp, *, cycles_shown: float = 60.0, badge: str = "") -> Fig:
    """(x̄, x̄') with the Poincaré points (sampled once a mesh period) over it. A period-p orbit is drawn over p
    cycles at ``PHASE_POINTS_PER_CYCLE`` (it repeats); a motion without a period over ``cycles_shown``.
    ``badge``: the λ₁ / K line (dashboard.chaos.chaos_badge), top right inside the plot, as plain text."""
    shown_as_such = not_data(resp, "Phase portrait")
    if shown_as_such is not None:
        return shown_as_such
    t = mesh_cycles(resp)
    period = int(getattr(resp, "period", None) or 0)
    cycles = min(float(period), cycles_shown) if period else cycles_shown
    keep = t >= t[-1] - cycles - 1e-9
    x, dx = np.asarray(resp.x)[keep], np.asarray(resp.dx)[keep]
    per_step = max(1, math.ceil(PHASE_POINTS_PER_CYCLE / max(1, int(resp.steps_per_period))))
    if period and len(x) * per_step <= 4 * MAX_LINE_POINTS:
        dtau = float(resp.tau[1] - resp.tau[0]) if len(resp.tau) > 1 else 1.0
        x, dx = _hermite(x, dx, dtau, per_step)
    stride = max(1, math.ceil(len(x) / (4 * MAX_LINE_POINTS if period else MAX_LINE_POINTS)))
    fig = Fig().band(-0.5, 0.5, axis="x", opacity=0.15)
    fig.add_trace(_scatter(x[::stride], dx[::stride], mode="lines", name="trajectory",
                           line=dict(color="#8fa9c9", width=1.2),
                           hovertemplate="x̄ = %{x:.3f} × 2b<br>x̄′ = %{y:.3f}<extra></extra>"))
    px, pdx = np.asarray(resp.poincare_x), np.asarray(resp.poincare_dx)
    ok = np.isfinite(px) & np.isfinite(pdx)
    px, pdx = px[ok][-MAX_MARKERS:], pdx[ok][-MAX_MARKERS:]
    fig.add_trace(_scatter(px, pdx, mode="markers", name="Poincaré (once per mesh period)",
                           marker=dict(color=BACK, size=6, symbol="circle"),
                           hovertemplate="Poincaré point<br>x̄ = %{x:.4f} × 2b<br>x̄′ = %{y:.4f}<extra></extra>"))
    # the period in the title, not in a box over the orbit
    _layout(fig, title=f"Phase portrait at Ω = {float(resp.speed):.3f}: <b>{period_text(resp)}</b>", xaxis="x̄",
            yaxis="x̄′ = dx̄/dτ")
    fig.update_layout(xaxis=dict(range=_range(np.concatenate([x, px]))), yaxis=dict(range=_range(np.concatenate([dx, pdx]))))
    fig.update_layout(legend=dict(y=1.0))
    if badge:
        fig.add_annotation(text=plotly_plain(badge), x=0.99, y=0.99, xref="paper", yref="paper", xanchor="right",
                           yanchor="top", showarrow=False, font=dict(size=10, color="#333"),
                           bgcolor="rgba(255,255,255,0.85)", bordercolor="#bbb", borderwidth=1)
    return fig


SPECTRUM_DECADES = 6  # the log axis shows this many decades below the peak; lower lines are cut, and said so


def spectrum(resp, *, max_order: float = 4.0, teeth: tuple[int, int] | None = None) -> Fig:
    """Amplitude spectrum of x̄ against multiples of the mesh frequency, log amplitude, the axis cut
    ``SPECTRUM_DECADES`` below the peak (a note says so: the cut is the plot's, not a noise floor).

    teeth (z1, z2): the response was excited by the whole hunting-cycle spectrum; its largest sideband lines are
    named by their shaft orders, k·f_m ± j·f_p ± l·f_g (dashboard/figures/sidebands.py)."""
    shown_as_such = not_data(resp, "Spectrum of x̄")
    if shown_as_such is not None:
        return shown_as_such
    f = np.asarray(resp.spectrum_frequency, dtype=float)
    a = np.asarray(resp.spectrum_amplitude, dtype=float)
    keep = (f > 0) & (f <= max_order) & np.isfinite(a)
    f, a = f[keep], a[keep]
    fs, as_ = _max_downsample(f, a)
    peak = float(as_.max()) if len(as_) else 0.0
    fig = Fig().add_trace(_scatter(fs, as_, mode="lines", name="|X̄(f)|", line=dict(color=FORWARD, width=1.2),
                                   hovertemplate="f = %{x:.3f} f<sub>mesh</sub><br>|X̄| = %{y:.3g} × 2b<extra></extra>"))
    _layout(fig, title=f"Spectrum of x̄ at Ω = {float(resp.speed):.3f}", xaxis="f / f<sub>mesh</sub>",
            yaxis="amplitude (× 2b)")
    fig.update_layout(yaxis=dict(type="log", exponentformat="power"), showlegend=False)
    named = teeth is not None and _name_sidebands(fig, f, a, teeth)
    if peak > 0:
        top = math.log10(peak)
        # named sidebands sit at the top of the spectrum: a decade of headroom keeps their labels under the title
        fig.update_layout(yaxis=dict(range=[top - SPECTRUM_DECADES, top + (1.3 if named else 0.3)]))
        fig.add_annotation(text=f"axis cut at 10<sup>−{SPECTRUM_DECADES}</sup> × peak (not a noise floor)",
                           x=0.99, y=0.0, xref="paper", yref="paper", xanchor="right", yanchor="bottom",
                           showarrow=False, font=dict(size=9, color="#5d6b7c"))
    return fig


def _name_sidebands(fig: Fig, f, a, teeth: tuple[int, int]) -> bool:
    from .sidebands import sideband_peaks

    z1, z2 = int(teeth[0]), int(teeth[1])
    peaks = sorted(sideband_peaks(f, a, z1, z2))  # by frequency: the labels fan out left to right
    for i, (fp, ap, text) in enumerate(peaks):
        # the largest sidebands crowd round a mesh harmonic (a few pixels apart): a fan of leader lines, the
        # labels side by side and on alternate heights
        fig.add_annotation(x=fp, y=math.log10(ap), text=text, showarrow=True, arrowhead=0, arrowwidth=1,
                           ax=int(round((i - (len(peaks) - 1) / 2) * 40)), ay=-18 - 14 * (i % 3),
                           font=dict(size=10, color="#1f2a36"), bgcolor="rgba(255,255,255,0.85)")
    if peaks:  # the shaft frequencies named in the axis title (the plot's corners hold the axis-cut note)
        fig.update_layout(xaxis=dict(title=dict(text="f / f<sub>mesh</sub> (f<sub>p</sub>, f<sub>g</sub>: pinion, "
                                                     "gear rotation)")))
    return bool(peaks)


def _max_downsample(f, a, max_points: int = MAX_LINE_POINTS):
    if len(a) <= max_points:
        return f, a
    buckets = max_points
    edges = np.linspace(0, len(a), buckets + 1).astype(int)
    idx = [lo + int(np.argmax(a[lo:hi])) for lo, hi in zip(edges[:-1], edges[1:]) if hi > lo]
    return f[idx], a[idx]
