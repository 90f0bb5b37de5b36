"""The design review's widgets: units toggle, ISO grade, the engineer's readout, baseline and variants, the
key-numbers table, Monte Carlo, notes and the review report; and plot tabs: stiffness/STE with the load sharing
under it, the K-charts of both gears (point panel), Monte Carlo (sweep panel).

User actions are reported as ``on_action(kind, client)``: "units", "grade", "pin", "baseline", "mc_run",
"mc_cancel", "report". Everything shown that a user typed (variant names, notes) is escaped where it is shown.
"""
from __future__ import annotations

from .. import figures as F
from ..plain_text import plain_html

NO_BASELINE = "none"
GRADES = tuple(f"Q = {q}" for q in range(2, 12))
MC_REALISATIONS = (2, 500, 20)  # lo, hi, default
MC_POINTS = (8, 200, 40)
_PLOT_CONFIG = {"displayModeBar": False}


class ReviewPanel:
    def __init__(self, gui, *, plots, on_action):
        with gui.add_folder("Design review", expand_by_default=False):
            self.units = gui.add_checkbox("Physical units (µm, N, rpm, Hz)", False,
                                          hint="DTE in µm, speeds in rpm (mesh frequency in Hz): the axis titles "
                                               "give the factor to the dimensionless value")
            self.grade = gui.add_dropdown("ISO 6336 K_v: accuracy grade", GRADES, initial_value="Q = 5",
                                          hint="the ISO 1328 grade Q method B needs for f_pb and f_fα (spurdyn has "
                                               "no pitch errors): a choice, not derived from the case")
            self.readout = gui.add_html(_table([]))
            self.variant_name = gui.add_text("Variant name", "", hint="how the legend and the report name it "
                                             "(empty: described from the case)")
            self.pin = gui.add_button("Pin as baseline", hint="freeze the current result as a named variant and "
                                      "compare every plot with it")
            self.baseline = gui.add_dropdown("Compare with", (NO_BASELINE,), initial_value=NO_BASELINE,
                                             hint="one of the variants pinned in this session")
            self.key_numbers = gui.add_html(_table([]))
            self.notes = gui.add_text("Review notes", "", multiline=True,
                                      hint="put into the review report as plain text (at most 200 characters)")
            self.report = gui.add_button("Review report (HTML)", hint="inputs, figures (baseline and now), key "
                                         "numbers and notes in one file that opens offline")
        with gui.add_folder("Monte Carlo (tolerance)", expand_by_default=False):
            lo, hi, n = MC_REALISATIONS
            self.mc_n = gui.add_number("Realisations N", n, min=lo, max=hi, step=1,
                                       hint="error draws from the tolerance, seeds seed … seed + N − 1")
            lo, hi, n = MC_POINTS
            self.mc_points = gui.add_number("Speeds", n, min=lo, max=hi, step=1,
                                            hint="points of the sweep range, swept forward and backward")
            self.mc_run = gui.add_button("Run Monte Carlo")
            self.mc_cancel = gui.add_button("Cancel Monte Carlo")
            self.mc_status = gui.add_html(_table([]))
        with plots.point_panel.add_tab("Stiffness / STE"):
            self.stiffness_note = gui.add_html(_table([]))
            self.stiffness = gui.add_plotly(F.empty("Mesh stiffness and STE"), aspect=0.8, config=_PLOT_CONFIG)
            self.load_sharing = gui.add_plotly(F.empty("Load sharing"), aspect=0.55, config=_PLOT_CONFIG)
        with plots.point_panel.add_tab("K-chart"):
            self.kchart_note = gui.add_html(_table([]))
            self.kcharts = tuple(gui.add_plotly(F.empty(f"K-chart of the {name}"), aspect=0.62, config=_PLOT_CONFIG)
                                 for name in ("pinion", "gear"))
        with plots.sweep_panel.add_tab("Monte Carlo"):
            self.mc = gui.add_plotly(F.empty("Monte Carlo", "press Run Monte Carlo (Monte Carlo folder)"),
                                     aspect=0.62, config=_PLOT_CONFIG)
            self.mc_maxima = gui.add_plotly(F.empty("Distribution of the maxima", "after a Monte Carlo run"),
                                            aspect=0.5, config=_PLOT_CONFIG)
        for kind, h in (("units", self.units), ("grade", self.grade), ("baseline", self.baseline)):
            h.on_update(lambda event, kind=kind: on_action(kind, event.client) if event.client else None)
        for kind, h in (("pin", self.pin), ("mc_run", self.mc_run), ("mc_cancel", self.mc_cancel),
                        ("report", self.report)):
            h.on_click(lambda event, kind=kind: on_action(kind, event.client) if event.client else None)

    def exempt(self) -> list:
        """Inputs any viewer may use: the report goes to the clicker only (the notes are shared: not these)."""
        return [self.report]

    def show_lines(self, handle, lines) -> None:
        show_lines(handle, lines)

    def show_key_numbers(self, rows, legend: str) -> None:
        head = ("quantity", "baseline", "now", "Δ")
        self.key_numbers.content = (f'<div style="font-size:0.8em;color:#555">{plain_html(legend, 300)}</div>'
                                    + _table(rows, head=head))


def show_lines(handle, lines) -> None:
    """Plain-text lines into an HTML element, one table row each (sent only when they change)."""
    content = _table([(line,) for line in lines])
    if handle.content != content:
        handle.content = content


def _table(rows, head=None) -> str:
    """Plain-text rows as a small HTML table (every cell escaped)."""
    if not rows:
        return '<div style="font-size:0.85em">&nbsp;</div>'
    cell = 'style="padding:0 6px 0 0;text-align:{};vertical-align:top"'
    out = ['<table style="font-size:0.8em;border-collapse:collapse;line-height:1.3em">']
    if head:
        out.append("<tr>" + "".join(f"<th {cell.format('left')}>{plain_html(h)}</th>" for h in head) + "</tr>")
    for row in rows:
        out.append("<tr>" + "".join(f"<td {cell.format('left' if i == 0 else 'right')}>{plain_html(c, 400)}</td>"
                                     for i, c in enumerate(row)) + "</tr>")
    return "".join(out) + "</table>"
