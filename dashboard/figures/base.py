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
import re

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

# the time history's contact strip: its levels (the solver's contact record: +1 drive flank, 0 free, -1 back flank)
STRIP_LEVELS = {-1: "back", 0: "free", 1: "drive"}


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

    def spans(self, spans, *, color: str, name: str, opacity: float = 0.16) -> "Fig":
        """Time spans [(x0, x1)] shaded over the plot's height, below the traces, as ONE path shape (a rect
        each cost plotly a shape to draw on every redraw: 31 rects took 5 ms of a 20 ms Plotly.react)."""
        if spans:
            self.layout["shapes"].append({"type": "path", "xref": "x", "yref": "paper", "path": spans_path(spans),
                                          "fillcolor": color, "opacity": opacity, "line": {"width": 0},
                                          "layer": "below", "name": name})
        return self

    def to_dict(self) -> dict:
        return {"data": self.data, "layout": self.layout}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), default=_encode, separators=(",", ":"), allow_nan=False)

    def to_plotly(self):
        """The validated plotly.graph_objects.Figure (exports; slow, not for live updates)."""
        import plotly.graph_objects as go

        return go.Figure(self.to_dict())


def spans_path(spans) -> str:
    """An SVG path of one rectangle per span, x in data units, y over the paper (0..1)."""
    return "".join(f"M{float(a)!r},0L{float(b)!r},0L{float(b)!r},1L{float(a)!r},1Z" for a, b in spans)


_PAIR = re.compile(r"([MLZ]?)(-?[0-9.]+(?:e[-+]?[0-9]+)?),(-?[0-9.]+(?:e[-+]?[0-9]+)?)")


def path_spans(path: str) -> list[tuple[float, float]]:
    """The spans of a :func:`spans_path` path (tests, unit conversion)."""
    xs = [float(m.group(2)) for m in _PAIR.finditer(path)]
    return [(xs[i], xs[i + 1]) for i in range(0, len(xs), 4)]


def scale_path(path: str, fx: float = 1.0, fy: float = 1.0) -> str:
    """A straight-line path (M/L/Z with x,y pairs) with its x and y scaled."""
    return _PAIR.sub(lambda m: f"{m.group(1)}{float(m.group(2)) * fx!r},{float(m.group(3)) * fy!r}", path)


def minmax_downsample(x: np.ndarray, y: np.ndarray, max_points: int = MAX_LINE_POINTS):
    """Keep at most ``max_points`` samples of a line, keeping each bucket's min and max (peaks survive).

    Vectorised over the buckets (a Python loop of argmin/argmax per bucket took 3-4 ms a line, on the time
    history's way to the browser after every slider move): the buckets, of equal length or one more, are rows of
    an index matrix whose short rows repeat their last index, which leaves each row's first min and max as they
    were."""
    x, y = np.asarray(x), np.asarray(y)
    n = len(y)
    if n <= max_points:
        return x, y
    buckets = max_points // 2
    edges = np.linspace(0, n, buckets + 1).astype(int)
    if buckets < 1:
        return x[:0], y[:0]
    start, stop = edges[:-1], edges[1:]  # every bucket holds >= 2 samples: n > max_points >= 2 * buckets
    rows = np.minimum(start[:, None] + np.arange(int((stop - start).max()))[None, :], (stop - 1)[:, None])
    seg = y[rows]
    i = start + np.argmin(seg, axis=1)
    j = start + np.argmax(seg, axis=1)
    pair = np.stack([np.minimum(i, j), np.maximum(i, j)], axis=1)
    keep = np.stack([np.ones(buckets, bool), i != j], axis=1)  # one sample where the min is the max
    idx = pair[keep]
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


def plotly_plain(text: str) -> str:
    """``text`` shown as itself in a plotly title or annotation: plotly reads a subset of HTML there (tags,
    entities), so ``& < >`` become entities."""
    return str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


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
