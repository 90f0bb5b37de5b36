"""Plotly figures of a point solve (Response) and of sweeps (SweepResult), built small for the wire.

Every figure: ``template="none"`` (the default template adds ~6.5 kB to each update), float32 arrays (plotly 7
sends numpy arrays as base64 ``bdata``, so float64 doubles the bytes), and at most ~1000 points a line (a
~450 px panel cannot show more). The dashboard sends the whole figure JSON on every update, so size is latency.

Figures are plain plotly-JSON dicts in a small :class:`Fig` (viser's plotly handle only calls ``.to_json()``):
building a ``plotly.graph_objects.Figure`` validates every property and took ~40 ms a figure here, more than the
solve itself. ``Fig.to_plotly()`` gives the validated plotly Figure for exports and checks.
"""
from __future__ import annotations

import base64
import copy
import json
import math

import numpy as np

MAX_LINE_POINTS = 1000
MAX_MARKERS = 2000
FORWARD, BACKWARD = "#1f5fa8", "#e0731a"
DRIVE, FREE, BACK = "#2a9d4a", "#e9b500", "#d62728"
CHAOS = "#7b2fbe"  # its own class in the bifurcation diagram (solver.analysis.sweep_analysis: λ₁ and K)
_FONT = dict(size=11, family="Inter, Arial, sans-serif")


def _f32(a) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=np.float32))


def _encode(obj):
    """numpy arrays as plotly's typed-array form {dtype, bdata} (what plotly.py 7 sends), scalars as numbers."""
    if isinstance(obj, np.ndarray):
        if obj.dtype == np.float64:
            obj = obj.astype(np.float32)
        code = {np.dtype(np.float32): "f4", np.dtype(np.int8): "i1", np.dtype(np.int32): "i4"}.get(obj.dtype)
        if code is None:
            return obj.tolist()
        return {"dtype": code, "bdata": base64.b64encode(np.ascontiguousarray(obj).tobytes()).decode()}
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _merge(dst: dict, src: dict) -> dict:
    for k, v in src.items():
        if isinstance(v, dict) and isinstance(dst.get(k), dict):
            _merge(dst[k], v)
        else:
            dst[k] = v
    return dst


class Fig:
    """A plotly figure as plain data: ``data`` (list of trace dicts) and ``layout`` (dict)."""

    def __init__(self):
        self.data: list[dict] = []
        self.layout: dict = {"shapes": [], "annotations": []}

    def add_trace(self, trace: dict) -> "Fig":
        self.data.append(trace)
        return self

    def update_layout(self, **kw) -> "Fig":
        _merge(self.layout, copy.deepcopy(kw))
        return self

    def add_annotation(self, **kw) -> "Fig":
        self.layout["annotations"].append(kw)
        return self

    def band(self, lo: float, hi: float, *, axis: str = "y", opacity: float = 0.18) -> "Fig":
        """A shaded band lo..hi across the plot (the backlash ±½), drawn below the traces."""
        other = "x" if axis == "y" else "y"
        self.layout["shapes"].append({"type": "rect", f"{other}ref": "paper", f"{other}0": 0, f"{other}1": 1,
                                      f"{axis}0": lo, f"{axis}1": hi, "fillcolor": "#9aa7b8", "opacity": opacity,
                                      "line": {"width": 0}, "layer": "below"})
        return self

    def line(self, value: float, *, axis: str = "y", color: str = "#7f8c9d", dash: str = "dot",
             width: float = 1.0) -> "Fig":
        other = "x" if axis == "y" else "y"
        self.layout["shapes"].append({"type": "line", f"{other}ref": "paper", f"{other}0": 0, f"{other}1": 1,
                                      f"{axis}0": value, f"{axis}1": value,
                                      "line": {"color": color, "dash": dash, "width": width}})
        return self

    def to_dict(self) -> dict:
        return {"data": self.data, "layout": self.layout}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), default=_encode, separators=(",", ":"), allow_nan=False)

    def to_plotly(self):
        """The validated plotly.graph_objects.Figure (exports; slow, not for live updates)."""
        import plotly.graph_objects as go

        return go.Figure(self.to_dict())


def minmax_downsample(x: np.ndarray, y: np.ndarray, max_points: int = MAX_LINE_POINTS):
    """Keep at most ``max_points`` samples of a line, keeping each bucket's min and max (peaks survive)."""
    x, y = np.asarray(x), np.asarray(y)
    n = len(y)
    if n <= max_points:
        return x, y
    buckets = max_points // 2
    edges = np.linspace(0, n, buckets + 1).astype(int)
    idx = []
    for a, b in zip(edges[:-1], edges[1:]):
        if b <= a:
            continue
        seg = y[a:b]
        i, j = a + int(np.argmin(seg)), a + int(np.argmax(seg))
        idx.extend(sorted({i, j}))
    idx = np.asarray(idx)
    return x[idx], y[idx]


def _layout(fig: Fig, *, title: str, xaxis: str, yaxis: str, height: int | None = None,
            legend_rows: int = 1) -> Fig:
    """Title top left, the legend in rows between the title and the plot (never over the axis titles)."""
    fig.update_layout(
        font=_FONT, margin=dict(l=52, r=14, t=30 + 17 * legend_rows, b=40),
        title=dict(text=title, x=0.01, xanchor="left", y=0.995, yanchor="top", yref="container",
                   font=dict(size=12)),
        xaxis=dict(title=dict(text=xaxis), showgrid=True, gridcolor="#e6e6e6", zeroline=False),
        yaxis=dict(title=dict(text=yaxis), showgrid=True, gridcolor="#e6e6e6", zeroline=False),
        legend=dict(orientation="h", x=0.0, y=1.0, yanchor="bottom", font=dict(size=10)), showlegend=True,
        plot_bgcolor="white", paper_bgcolor="white",
    )
    if height:
        fig.update_layout(height=height)
    return fig


def _range(values, *, include=(), pad: float = 0.06):
    """An axis range over the finite data (and the values in ``include``), padded: shapes (the backlash band)
    then do not stretch the axis, as plotly's autorange would."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None
    lo, hi = float(min([v.min(), *include])), float(max([v.max(), *include]))
    span = hi - lo or max(abs(hi), 1e-3)
    return [lo - pad * span, hi + pad * span]


def empty(title: str, message: str = "waiting for the solver…") -> Fig:
    fig = Fig()
    _layout(fig, title=title, xaxis="", yaxis="")
    fig.add_annotation(text=message, x=0.5, y=0.5, xref="paper", yref="paper", showarrow=False,
                       font=dict(size=13, color="#777"))
    fig.update_layout(xaxis=dict(visible=False), yaxis=dict(visible=False), showlegend=False)
    return fig


def period_text(resp) -> str:
    """'period 1 T', 'period 2 T', or the regime the solver reported (not periodic, capped …)."""
    period = getattr(resp, "period", None)
    status = str(getattr(resp, "status", "") or "")
    if period:
        return f"period {int(period)}T" + ("" if int(period) > 1 else " (mesh period)")
    return status.replace("_", " ") if status else "period not detected"


def mesh_cycles(resp) -> np.ndarray:
    """Time in mesh cycles: t/T_m = Ω τ / 2π."""
    return np.asarray(resp.tau) * float(resp.speed) / (2.0 * math.pi)


def time_history(resp, *, show_x: bool = False, show_error: bool = True, show_contact: bool = True,
                 cycles_shown: float = 30.0) -> Fig:
    """z̄ = x̄ − ē (what contact is decided on) over the last ``cycles_shown`` mesh cycles, the dead zone ±½, the
    contact-loss and backside intervals shaded on the time axis; optionally x̄, ē and a contact-state strip."""
    from . import contact_view as CV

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
        for a, b in CV.intervals(t, z, c, state):
            fig.layout["shapes"].append({"type": "rect", "xref": "x", "yref": "paper", "x0": a, "x1": b, "y0": 0,
                                         "y1": 1, "fillcolor": color, "opacity": 0.16, "line": {"width": 0},
                                         "layer": "below", "name": name})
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
        fig.update_layout(yaxis2=dict(domain=[0.0, 0.13], range=[-1.4, 1.4], tickvals=[-1, 0, 1],
                                      ticktext=["back", "free", "drive"], showgrid=False, zeroline=False,
                                      tickfont=dict(size=8), fixedrange=True))
    _layout(fig, title=f"Time history at Ω = {float(resp.speed):.3f}: {period_text(resp)}",
            xaxis="t / T<sub>mesh</sub> (mesh cycles)", yaxis="z̄ = (x − e)/(2b)")
    fig.update_layout(yaxis=dict(range=_range(np.concatenate(shown), include=(0.5,)),
                                 domain=[0.2, 1.0] if strip else [0.0, 1.0]))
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


def phase_portrait(resp, *, cycles_shown: float = 60.0) -> Fig:
    """(x̄, x̄') with the Poincaré points (sampled once a mesh period) over it. A period-p orbit is drawn over p
    cycles at ``PHASE_POINTS_PER_CYCLE`` (it repeats); a motion without a period over ``cycles_shown``."""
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
    return fig


SPECTRUM_DECADES = 6  # the log axis shows this many decades below the peak; lower lines are cut, and said so


def spectrum(resp, *, max_order: float = 4.0) -> Fig:
    """Amplitude spectrum of x̄ against multiples of the mesh frequency, log amplitude, the axis cut
    ``SPECTRUM_DECADES`` below the peak (a note says so: the cut is the plot's, not a noise floor)."""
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
    if peak > 0:
        top = math.log10(peak)
        fig.update_layout(yaxis=dict(range=[top - SPECTRUM_DECADES, top + 0.3]))
        fig.add_annotation(text=f"axis cut at 10<sup>−{SPECTRUM_DECADES}</sup> × peak (not a noise floor)",
                           x=0.99, y=0.0, xref="paper", yref="paper", xanchor="right", yanchor="bottom",
                           showarrow=False, font=dict(size=9, color="#5d6b7c"))
    return fig


def _max_downsample(f, a, max_points: int = MAX_LINE_POINTS):
    if len(a) <= max_points:
        return f, a
    buckets = max_points
    edges = np.linspace(0, len(a), buckets + 1).astype(int)
    idx = [lo + int(np.argmax(a[lo:hi])) for lo, hi in zip(edges[:-1], edges[1:]) if hi > lo]
    return f[idx], a[idx]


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
    from .sweep_marks import valid_mask, mark_invalid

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
            xaxis="Ω = ω_mesh / ω_n", yaxis="max, min of x̄", legend_rows=2 if len(sweeps) > 2 else 1)
    yr = _range(np.concatenate(ys), include=(0.5,)) if ys else None
    if yr:
        fig.update_layout(yaxis=dict(range=yr))
    mark_invalid(fig, sweeps, yr)
    return fig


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
    from .sweep_marks import mark_invalid, regime_labels, valid_mask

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
            xaxis="Ω = ω_mesh / ω_n", yaxis="x̄ at t = k·T_mesh", legend_rows=2)
    yr = _range(np.concatenate(shown), include=(0.5,)) if shown else None
    if yr:
        fig.update_layout(yaxis=dict(range=yr))
    mark_invalid(fig, items, yr)
    return fig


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


def _scatter(x, y, **kw) -> dict:
    return {"type": "scatter", "x": _f32(x), "y": _f32(y), **kw}


def _marker(fig: Fig, speed: float | None) -> None:
    if speed is not None and math.isfinite(speed):
        fig.line(float(speed), axis="x", color="#222", dash="dash", width=1.2)
        fig.add_annotation(text=f"Ω = {speed:.3f}", x=float(speed), y=0.0, yref="paper", xanchor="left",
                           yanchor="bottom", showarrow=False, font=dict(size=10), bgcolor="rgba(255,255,255,0.7)")


def payload_bytes(fig: Fig) -> int:
    """What the dashboard sends for this figure (its JSON), in bytes."""
    return len(fig.to_json().encode())


def notable_speeds(sweeps, max_items: int = 24) -> list[tuple[str, float]]:
    """(what, Ω) of the notable speeds (solver.analysis.notable: jumps, contact-loss and backside edges, period
    changes, chaotic bands, unbounded ranges), formatted for the picker."""
    from solver.analysis.notable import notable_speeds as find

    from .sweep_marks import chaotic_flags

    sweeps = list(sweeps)
    return [(n.what, n.speed) for n in find(sweeps, chaotic_flags(sweeps), max_items=max_items)]
