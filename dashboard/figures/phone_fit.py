"""What a phone changes in a figure (a window at most ``panels.phone.PHONE_MAX_PX`` wide): every client gets the
same figure, so the changes travel in it, in ``layout.meta.spurdynPhone``, and the phone layout's constant script
(dashboard/panels/phone.py) draws them into viser's ``Plotly.react`` on a phone only (``relayout``'s dotted keys set
on a copy of the layout). Desktop windows ignore them.

``meta.spurdynPhone`` holds server-built numbers and layout keys only (nothing from a client):

* ``relayout``: plotly relayout updates (dotted keys). In presentation mode the text is capped at
  :data:`PHONE_PRESENT`'s sizes (why: below). For the time history's contact strip (``yaxis2``) in both modes:
  its three labels at ``STRIP_TICK_PX`` and the time axis under the strip (anchored to ``y2``), so its tick labels
  do not sit on the strip;
* ``plot_px``: the plot area (plotly's ``_size.h``: between the margins) at least this tall; the script raises the
  figure's height until it is (viser sets height = width × aspect, ≈ 224 px at 390 px wide);
* ``strip_px``, ``gap_px``: the contact strip this many pixels tall, that far under the main plot (the script
  sets both axes' domains from the measured plot area). Three labels at 12.5 px overlap in the ~17 px strip a
  domain of 0.13 gives on a phone; ``STRIP_PX`` gives each label ``STRIP_PX / 2.8`` = 16 px (range ±1.4), and a
  13 px label is 15 px tall.

Why presentation mode's text is capped on a phone (a student following the lecture on their own phone): 18 px
tick labels and a 20 px title are sized for the back of a lecture hall (a 1280 px picture ≈ 4 m wide seen from
≈ 15 m: 18 px ≈ 0.21°). A 390 px phone screen is ≈ 65 mm wide and held at ≈ 35 cm, where 14 px ≈ 0.38°,
almost twice the angle; at the projector's sizes the 390 px plot kept a 36 px tall plot area and its title ran
off the plot. So the phone keeps presentation mode's thick lines, large markers and colour-blind-safe colours, and
draws text at 13–14 px, with a plot area at least ``PRESENT_PLOT_PX`` tall. These angles are the named
assumption (a typical hall and phone), not a measurement.
"""
from __future__ import annotations

import copy
import dataclasses

from .base import STRIP_LEVELS
from .style import PRESENT

PHONE_PRESENT = dataclasses.replace(PRESENT, font_px=14.0, title_px=13.0, legend_px=13.0, text_scale=1.1,
                                    min_text_px=12.0, plot_width_px=330.0,
                                    strip_levels=tuple(STRIP_LEVELS))  # 13 px labels: the 45 px strip holds three
STRIP_TICK_PX = 12.5  # the phone layout's smallest tick label (panels/phone.py TICK_PX)
STRIP_PX, STRIP_GAP_PX = 45, 8
TIME_MAIN_PX = 130  # the time history's z̄ plot above the strip on a phone (screen style: 110 px before)
PRESENT_PLOT_PX = 150  # any plot's area in presentation mode on a phone (36 px for the time history before)


def phone_meta(built, style, shown=None) -> dict:
    """The phone's changes to ``built`` (a :class:`~dashboard.figures.base.Fig` as built, unstyled) shown in
    ``style`` (``shown``: that figure, if already styled); {} when a phone draws it as it is."""
    lay = built.layout
    out: dict = {}
    relayout: dict = {}
    present = not style.is_screen
    if present and built.data:
        shown = (shown if shown is not None else style.apply(_layout_only(built))).layout
        relayout.update(_diff(shown, PHONE_PRESENT.apply(_layout_only(built)).layout))
        out["plot_px"] = PRESENT_PLOT_PX
    strip = lay.get("yaxis2")
    if isinstance(strip, dict) and strip.get("domain") and isinstance(lay.get("yaxis"), dict):
        relayout.update({"yaxis2.tickfont.size": STRIP_TICK_PX if not present else PHONE_PRESENT.min_text_px + 1,
                         "xaxis.anchor": "y2"})
        out.update(plot_px=max(out.get("plot_px", 0), TIME_MAIN_PX + STRIP_GAP_PX + STRIP_PX),
                   strip_px=STRIP_PX, gap_px=STRIP_GAP_PX)
    if relayout:
        out["relayout"] = relayout
    return out


def with_phone(fig, built, style):
    """``fig`` (what the desktop draws) carrying the phone's changes; a new Fig over the same traces when there are
    any (the figure as built is not changed)."""
    meta = phone_meta(built, style, shown=None if style.is_screen else fig)
    if not meta:
        return fig
    out = type(fig)()
    out.data, out.layout = fig.data, dict(fig.layout)
    out.layout["meta"] = dict(out.layout.get("meta") or {}, spurdynPhone=meta)
    return out


def _layout_only(fig):
    """A copy of ``fig``'s layout over stand-ins for its traces (what a style's layout depends on: the legend's
    names), so no data array is copied."""
    out = type(fig)()
    out.layout = copy.deepcopy(fig.layout)
    out.data = [{k: t[k] for k in ("name", "showlegend", "mode") if k in t} for t in fig.data]
    return out


def _diff(a, b, key: str = "") -> dict:
    """plotly relayout updates that turn layout ``a`` into ``b`` (numbers and strings that differ; nested dicts by
    dotted keys, lists of the same length by index)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = {}
        for k, v in b.items():
            out.update(_diff(a.get(k), v, f"{key}.{k}" if key else k))
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        out = {}
        for i, (x, y) in enumerate(zip(a, b)):
            out.update(_diff(x, y, f"{key}[{i}]"))
        return out
    return {} if a == b else {key: copy.deepcopy(b)}
