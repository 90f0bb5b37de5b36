"""The units toggle: a dashboard figure (dashboard.figures.Fig) redrawn in physical units, and the baseline ghost.

Every conversion is linear (solver/units.py): DTE x = x̄·2b, speed n1 = Ω·(60 ω_n/2π Z1) rpm, f_mesh = Ω·ω_n/2π,
t = (mesh cycles)/f_mesh, x' = x̄'·2b·ω_n. So a figure converts by scaling the arrays, shapes, annotations and
ranges that sit on its main x / y axes (a second axis, e.g. the contact strip, is left as it is), and the axis
title says the factor: the dimensionless value stays readable beside the physical one.
"""
from __future__ import annotations

import copy
import math

import numpy as np

from .figures.base import scale_path

GHOST = "#8c8c8c"


def _scaled(values, factor: float):
    if values is None:
        return None
    if isinstance(values, np.ndarray):
        return values * factor
    if isinstance(values, (list, tuple)):
        return [None if v is None else v * factor for v in values]
    if isinstance(values, (int, float)) and not isinstance(values, bool):
        return values * factor
    return values


def _on(trace_axis, axis: str) -> bool:
    return trace_axis in (None, axis)


def scale_axes(fig, *, x=None, y=None):
    """A converted copy of ``fig``; ``x``/``y``: (factor, new axis title) or None (that axis unchanged)."""
    out = copy.deepcopy(fig)
    for axis, spec in (("x", x), ("y", y)):
        if spec is None:
            continue
        factor, title = spec
        for tr in out.data:
            if _on(tr.get(f"{axis}axis"), axis) and axis in tr:
                tr[axis] = _scaled(tr[axis], factor)
        for sh in out.layout.get("shapes", []):
            if sh.get(f"{axis}ref", axis) != axis:
                continue
            if sh.get("type") == "path":  # its coordinates are in the path string
                sh["path"] = scale_path(sh["path"], **{f"f{axis}": factor})
            else:
                for k in (f"{axis}0", f"{axis}1"):
                    sh[k] = _scaled(sh.get(k), factor)
        for an in out.layout.get("annotations", []):
            if an.get(f"{axis}ref", axis) == axis and axis in an:
                an[axis] = _scaled(an[axis], factor)
        ax = out.layout.setdefault(f"{axis}axis", {})
        rng = ax.get("range")
        if rng is not None:
            if ax.get("type") == "log":
                ax["range"] = [r + math.log10(factor) for r in rng]
            else:
                ax["range"] = [r * factor for r in rng]
        ax["title"] = {"text": title}
    return out


def conversions(scale, speed: float) -> dict:
    """key -> dict(x=…, y=…) of the dashboard's plots for a model's PhysicalScale at Ω = speed."""
    two_b_um = scale.backlash_m * 1e6
    f_m = float(speed) * scale.omega_n_rad_s / (2 * math.pi)
    rpm_per = 60.0 * scale.omega_n_rad_s / (2 * math.pi) / scale.pinion_teeth
    hz_per = scale.omega_n_rad_s / (2 * math.pi)
    speed_axis = (rpm_per, f"pinion speed n₁ (rpm) = Ω × {rpm_per:.0f}; f_mesh = Ω × {hz_per:.0f} Hz")
    dte = (two_b_um, f"DTE x (µm) = x̄ × 2b, 2b = {two_b_um:.1f} µm")
    return {
        "time": dict(x=(1e3 / f_m, f"t (ms) at f_mesh = {f_m:.0f} Hz"),
                     y=(two_b_um, f"z = x − e (µm) = z̄ × {two_b_um:.1f}")),
        "phase": dict(x=dte, y=(scale.backlash_m * scale.omega_n_rad_s * 1e3, "dx/dt (mm/s) = x̄′ × 2b ω_n")),
        "spectrum": dict(x=(f_m, f"f (Hz), f_mesh = {f_m:.0f} Hz"), y=(two_b_um, "amplitude (µm)")),
        "af": dict(x=speed_axis, y=dte),
        "bif": dict(x=speed_axis, y=dte),
        "mc": dict(x=speed_axis, y=dte),
    }


def to_physical(key: str, fig, scale, speed: float):
    """``fig`` in physical units (a copy), or ``fig`` itself when there is no scale or no conversion for it."""
    if scale is None:
        return fig
    conv = conversions(scale, speed).get(key)
    return scale_axes(fig, **conv) if conv else fig


def add_ghost(fig, ghost, *, legend: str):
    """``fig`` with the traces of ``ghost`` (the baseline's figure, same axes) drawn under its own in grey, and two
    legend entries naming both ("baseline: …", "now: …", from ``legend`` = "baseline: … · now: …"). A new figure."""
    base_name, _, now_name = legend.partition(" · ")
    out = copy.deepcopy(fig)
    traces = []
    for tr in ghost.data:
        if tr.get("type", "scatter") != "scatter" or tr.get("yaxis") not in (None, "y") \
                or tr.get("xaxis") not in (None, "x") or _dummy(tr):
            continue
        g = copy.deepcopy(tr)
        g.pop("fill", None)
        g.pop("fillcolor", None)
        g.update(name=plotly_text(base_name), legendgroup="baseline", showlegend=not traces, opacity=0.6,
                 hoverinfo="skip", legendrank=1)
        if "line" in g or "lines" in str(g.get("mode", "lines")):
            g["line"] = {"color": GHOST, "width": 1.4, "dash": "dot"}
        if "marker" in g:
            g["marker"] = {**{k: v for k, v in g["marker"].items() if k in ("size", "symbol")}, "color": GHOST}
        traces.append(g)
    margin = out.layout.setdefault("margin", {})
    margin["t"] = margin.get("t", 47) + 34  # two more rows at the top: the two names
    if out.layout.get("legend", {}).get("entrywidthmode") == "fraction":
        # a legend in columns (the speed diagrams) gives each entry half the width: the two long names would run
        # into the next column, so they go under the title, one line each, and the ghost's entry is short
        for g in traces:
            g["name"] = "baseline (grey dots)"
        out.data = traces + out.data
        # the legend's own title, above its entries and as wide as the legend
        out.layout["legend"]["title"] = dict(text="<br>".join([plotly_text(base_name, TITLE_LINE_CHARS),
                                                              plotly_text(now_name, TITLE_LINE_CHARS)]),
                                             side="top", font=dict(size=10))
        return out
    # an entry without data for "now" (the live traces keep their own names), after the baseline's
    now = {"type": "scatter", "x": [None], "y": [None], "mode": "lines", "name": plotly_text(now_name),
           "line": {"color": "#1f5fa8", "width": 2}, "legendrank": 2, "hoverinfo": "skip"}
    out.data = traces + [now] + out.data
    return out


TITLE_LINE_CHARS = 80  # a name above a diagram's legend: what a ~440 px plot shows at 10 px


def plotly_text(text: str, max_chars: int = 160) -> str:
    """A user's text inside a plotly string: plotly renders a subset of HTML tags and entities, so the characters
    that could start one are replaced by look-alikes (the HTML export embeds the figure JSON in a script too).
    Longer than ``max_chars``: cut, with an ellipsis."""
    s = " ".join(str(text).split())
    s = s if len(s) <= max_chars else s[:max_chars - 1] + "…"
    return s.replace("&", "＆").replace("<", "‹").replace(">", "›")


def _dummy(tr) -> bool:
    x = tr.get("x")
    return isinstance(x, list) and len(x) <= 1 and all(v is None for v in x)
