"""How a figure looks: fonts, line and marker sizes, colours: one :class:`FigureStyle` for the whole dashboard.

The figure builders (``point``, ``sweep``, ``overlays``) draw in the screen style, :data:`SCREEN` (a laptop at
arm's length: 11 px text, 1–1.5 px lines). :data:`PRESENT` is for a projector at the back of a lecture hall:
text ×1.64 (tick labels 18 px), lines at least 2.5 px, markers at least 7 px, and the Okabe–Ito palette
(Okabe & Ito 2008, "Color Universal Design"), which stays distinguishable with the common colour-vision
deficiencies; its yellow is left out (it vanishes on white on a projector), so contact loss is orange.

``style.apply(fig)`` restyles a built figure in one pass: it is the one place that knows what a style changes,
so a builder never carries its own presentation constants and a new figure gets presentation mode for free.
Assumption: the builders use the screen palette's colours (``base.FORWARD`` …); a colour the style does not list
is kept.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .base import STRIP_LEVELS

# Okabe–Ito (without its yellow #F0E442)
OI_BLACK, OI_ORANGE, OI_SKY, OI_GREEN = "#000000", "#E69F00", "#56B4E9", "#009E73"
OI_BLUE, OI_VERMILLION, OI_PURPLE = "#0072B2", "#D55E00", "#CC79A7"


@dataclass(frozen=True)
class FigureStyle:
    """Args:
        name: "screen" or "present" (what the toggle shows).
        font_px: the base font (tick labels and axis titles inherit it); ``title_px``, ``legend_px`` likewise.
        text_scale: annotations and per-axis tick fonts are scaled by this, and kept at least ``min_text_px``.
        line_scale, min_line_px: every line width (traces and shapes) scaled, then at least this.
        marker_scale, min_marker_px: the same for marker sizes.
        margin_scale: plot margins grow with the text (the tick labels need the room).
        legend_below: the legend at the figure's foot instead of between title and plot; the bottom margin grows by
            its rows in a figure ``plot_width_px`` wide (the legend spans the figure) (:meth:`legend_rows`).
        colors: screen colour -> this style's colour (case-insensitive hex).
        strip_levels: the time history's contact-strip levels that get a tick label (+1 drive, 0 free, -1 back).
            Three 18 px labels on the strip's range of 2.8 levels need a strip of 2.8 x 17 = 48 px; it is 31 px
            at 1280x720 and their boxes overlapped by 6 px, so presentation mode names drive and back only, and
            the level between them is free flight (what the orange shading above marks).
    """

    name: str
    font_px: float = 11.0
    title_px: float = 12.0
    legend_px: float = 10.0
    text_scale: float = 1.0
    min_text_px: float = 0.0
    line_scale: float = 1.0
    min_line_px: float = 0.0
    marker_scale: float = 1.0
    min_marker_px: float = 0.0
    margin_scale: float = 1.0
    grid_color: str = "#e6e6e6"
    legend_below: bool = False
    plot_width_px: float = 440.0
    colors: dict = field(default_factory=dict)
    strip_levels: tuple = tuple(STRIP_LEVELS)

    @property
    def is_screen(self) -> bool:
        return self.name == "screen"

    def apply(self, fig):
        """Restyle ``fig`` (a :class:`~dashboard.figures.base.Fig`) in place and return it; the screen style
        leaves it as built."""
        if self.is_screen:
            return fig
        lay = fig.layout
        _set(lay, "font", "size", self.font_px)
        if isinstance(lay.get("title"), dict):
            _set(lay["title"], "font", "size", self.title_px)
        if isinstance(lay.get("legend"), dict):
            _set(lay["legend"], "font", "size", self.legend_px)
            if self.legend_below:  # large legend rows would cover the title; at the foot they push the plot up
                # across the whole figure, each entry as wide as its name: the screen's two columns of 0.46 of
                # the plot's width (figures/sweep.py) hold ~14 characters at 16 px, and plotly clipped the rest
                # ("backward, no erro" at 1280x720)
                lay["legend"].update(orientation="h", yref="container", y=0.0, yanchor="bottom", xref="container",
                                     x=0.0, xanchor="left")
                lay["legend"].pop("entrywidth", None)
                lay["legend"].pop("entrywidthmode", None)
                _drop_axis_words(fig)
        margin = lay.get("margin")
        if isinstance(margin, dict):
            lay["margin"] = {k: round(v * self.margin_scale) if isinstance(v, (int, float)) else v
                             for k, v in margin.items()}
            if self.legend_below:
                lines = _wrap_title(lay.get("title"), self.title_px, self.plot_width_px)
                lay["margin"]["t"] = round((2.0 + 1.25 * (lines - 1)) * self.title_px)  # the title only
                # plotly's automargin (set on the axes below) makes the room for ticks and axis titles; a
                # legend placed on the container is not counted, so its rows are added here
                lay["margin"]["b"] = 8 + round(self.legend_rows(fig) * 1.7 * self.legend_px)
                lay["margin"]["l"] = 8
        for key, axis in lay.items():
            if (key.startswith("xaxis") or key.startswith("yaxis")) and isinstance(axis, dict):
                self._axis(axis)
        meta = lay.get("meta")
        for key, text in ((meta.get(SHORT_TITLES) if isinstance(meta, dict) else None) or {}).items():
            if isinstance(lay.get(key), dict) and isinstance(lay[key].get("title"), dict):
                lay[key]["title"]["text"] = text
        strip = lay.get("yaxis2")
        if isinstance(strip, dict) and strip.get("domain") and isinstance(lay.get("yaxis"), dict):
            # the contact strip's tick labels need text rows at the large size
            strip["domain"] = [0.0, 0.25]
            lay["yaxis"]["domain"] = [0.31, 1.0]
            if strip.get("ticktext") == list(STRIP_LEVELS.values()):
                levels = list(self.strip_levels)
                strip.update(tickvals=levels, ticktext=[STRIP_LEVELS[v] for v in levels])
            if isinstance(lay.get("xaxis"), dict):  # the time axis under the strip: its large labels clear it
                lay["xaxis"]["anchor"] = "y2"
        for ann in lay.get("annotations", []):
            font = ann.setdefault("font", {})
            font["size"] = self._text(font.get("size", self.font_px / self.text_scale))
            if "color" in font:
                font["color"] = self.color(font["color"])
        for shape in lay.get("shapes", []):
            if "fillcolor" in shape:
                shape["fillcolor"] = self.color(shape["fillcolor"])
            line = shape.get("line")
            if isinstance(line, dict):
                self._line(line, keep_zero=True)
        for trace in fig.data:
            self._trace(trace)
        return fig

    def legend_rows(self, fig) -> int:
        """Rows the horizontal legend takes in a figure ``plot_width_px`` wide. Assumption: a legend entry is its
        symbol (40 px) plus 0.5 em per character of its name (Arial's mean advance)."""
        if fig.layout.get("showlegend") is False:
            return 0
        names = [str(t.get("name", "")) for t in fig.data if t.get("showlegend", True) is not False and t.get("name")]
        rows, used = (1, 0.0) if names else (0, 0.0)
        for name in names:
            w = 40.0 + 0.5 * self.legend_px * len(name)
            if used and used + w > self.plot_width_px:
                rows, used = rows + 1, 0.0
            used += w
        return rows

    def color(self, c):
        return self.colors.get(c.lower(), c) if isinstance(c, str) else c

    def _text(self, size) -> float:
        return round(max(float(size) * self.text_scale, self.min_text_px), 1)

    def _axis(self, axis: dict) -> None:
        axis["automargin"] = True  # plotly makes room for the large tick labels and the axis title
        if isinstance(axis.get("title"), dict):
            axis["title"]["standoff"] = 6
        if "gridcolor" in axis:
            axis["gridcolor"] = self.grid_color
        tick = axis.get("tickfont")
        if isinstance(tick, dict) and "size" in tick:  # a smaller own tick font (the contact strip): scaled up
            tick["size"] = self._text(tick["size"])

    def _line(self, line: dict, *, keep_zero: bool = False) -> None:
        if "color" in line:
            line["color"] = self.color(line["color"])
        width = line.get("width")
        if width is None and not keep_zero:
            width = 2.0  # plotly's default trace line
        if width is not None and not (keep_zero and width == 0):
            line["width"] = round(max(float(width) * self.line_scale, self.min_line_px), 2)

    def _trace(self, trace: dict) -> None:
        mode = str(trace.get("mode", "lines"))
        if "lines" in mode:
            self._line(trace.setdefault("line", {}))
        marker = trace.get("marker")
        if "markers" in mode or isinstance(marker, dict):
            marker = trace.setdefault("marker", {})
            marker["size"] = round(max(float(marker.get("size", 6.0)) * self.marker_scale, self.min_marker_px), 1)
            if "color" in marker:
                marker["color"] = self.color(marker["color"])
            if isinstance(marker.get("line"), dict):
                self._line(marker["line"], keep_zero=True)
                marker["line"]["width"] = min(marker["line"]["width"], 2.0)  # an outline, not a blob


# layout.meta[SHORT_TITLES]: axis key -> a shorter title the builder gives for a style's large text (an axis title
# is centred on its axis and never wrapped: at 1.6x a long one runs past a short plot); the screen keeps the full one
SHORT_TITLES = "spurdynShortTitles"

TITLE_EM = 0.45  # a title character's mean advance (Inter), in em


def _wrap_title(title, title_px: float, width_px: float) -> int:
    """Break a title too long for a figure ``width_px`` wide onto two lines, before its last ": " or " (" part
    that fits (else its last space); plotly draws a title on one line and clips it ("Bifurcation diagram
    (Poincaré points, by regim" at 1280x720). Returns the lines. Assumption: 0.45 em a character (the time
    history's 50-character title is 447 px wide at 20 px)."""
    text = title.get("text") if isinstance(title, dict) else None
    if not isinstance(text, str) or "<br>" in text or TITLE_EM * title_px * len(text) <= width_px:
        return 1 if not (isinstance(text, str) and "<br>" in text) else text.count("<br>") + 1
    fits = int(width_px / (TITLE_EM * title_px))
    head = text[:fits]
    cut = max(head.rfind(": ") + 1, head.rfind(" ("))
    if cut <= 0:
        cut = head.rfind(" ")
    if cut <= 0:
        return 1
    title["text"] = text[:cut].rstrip() + "<br>" + text[cut:].lstrip()
    # plotly puts the extra line above a top-anchored title's first: the pad brings it back into the figure
    title["pad"] = dict(t=round(1.25 * title_px))
    return 2


MAX_MIN = " (max, min)"  # figures/sweep.py's amplitude–frequency names: "forward (max, min)"


def _drop_axis_words(fig) -> None:
    """Legend names without the words the y axis's title already says (" (max, min)" under "max, min of x̄"): at
    the large size the legend holds two or three names a row instead of one."""
    axis = fig.layout.get("yaxis")
    title = axis.get("title") if isinstance(axis, dict) else None
    text = title.get("text", "") if isinstance(title, dict) else str(title or "")
    if "max, min" not in text:
        return
    for trace in fig.data:
        name = trace.get("name")
        if isinstance(name, str) and name.endswith(MAX_MIN):
            trace["name"] = name[:-len(MAX_MIN)]


def _set(d: dict, key: str, sub: str, value) -> None:
    inner = d.get(key)
    if not isinstance(inner, dict):
        inner = d[key] = {}
    inner[sub] = value


SCREEN = FigureStyle("screen")

# The screen colours (dashboard.figures.base, dashboard.overlays) and what a projector shows instead.
_PRESENT_COLORS = {
    "#1f5fa8": OI_BLUE,  # forward sweep, z̄, spectrum
    "#e0731a": OI_VERMILLION,  # backward sweep
    "#2a9d4a": OI_GREEN,  # drive contact / no impact
    "#e9b500": OI_ORANGE,  # contact loss: no yellow on white
    "#d62728": OI_VERMILLION,  # backside impact, Poincaré points
    "#7b2fbe": OI_PURPLE,  # chaotic
    "#ffd23f": OI_BLACK,  # the point solve's stars (yellow on white before)
    "#7a9cc6": OI_SKY,  # x̄ dotted
    "#8c564b": OI_PURPLE,  # ē
    "#8fa9c9": OI_BLUE,  # the phase trajectory
    "#7f8c9d": "#4d4d4d",  # dead-zone edges, diverged
    "#5d6b7c": "#333333",  # notes
    "#777": "#444444",
    "#444": OI_BLACK,
    "#222": OI_BLACK,
}

PRESENT = FigureStyle("present", font_px=18.0, title_px=20.0, legend_px=16.0, text_scale=1.64, min_text_px=16.0,
                      line_scale=1.8, min_line_px=2.5, marker_scale=1.6, min_marker_px=7.0, margin_scale=1.3,
                      grid_color="#cccccc", legend_below=True, plot_width_px=400.0, colors=_PRESENT_COLORS,
                      strip_levels=(-1, 1))

STYLES = {s.name: s for s in (SCREEN, PRESENT)}
# presentation mode's point plots (time history, phase portrait, spectrum) are in the wider left panel: at
# 1280x720 474 px docked against the diagrams' 434 (dashboard/presentation.py): a figure 449 px wide
WIDE_PLOT_PX = 450.0
