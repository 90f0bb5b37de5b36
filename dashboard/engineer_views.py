"""The engineer's views beside the stiffness plot: the load sharing between the tooth pairs over the mesh cycle, and
the K-charts of both gears with the tooth profiles the errors were drawn from (generated errors only).

Drawn on a Session's inbox thread from what the point result carries (dashboard/review_jobs.py: the MeshStiffness
at the torque, the DrawnProfiles of generated errors, both computed in the solver process): here only the plotly
dicts are built (< 1 ms each, 28/43 teeth). A pair, torque, tolerance or seed change is a new point request, so
the views are redrawn with its result, of the case it was solved for.
"""
from __future__ import annotations

from . import figures as F
from .figures_engineering import kchart, load_sharing

GEARS = ("pinion", "gear")
TEETH_SHOWN = 5  # profiles drawn per chart: more make the band unreadable at the panel's 470 px


def kchart_absent(case) -> str:
    """Why there is no K-chart to draw for ``case``, in plain words (the case's errors are not generated)."""
    if case.error_source != "generated":
        return ("No K-chart: this case uses the paper's error table (harmonics of the transmission error, no tooth "
                "profiles). Choose 'generated from tolerance (seed)' under Manufacturing errors to draw the teeth "
                "from the tolerance band.")
    if not case.errors_enabled:
        return "No K-chart: the errors are off. Tick 'Errors on' to draw the teeth from the tolerance band."
    return "No K-chart: this case has no tolerance to draw the teeth from."


def kchart_note(case, drawn) -> str:
    tol = case.tolerance
    band = " · ".join(f"{name} Δ_i = {t.involute_tolerance_m * 1e6:.1f} µm, Δ_t = {t.relief_tolerance_m * 1e6:.1f} µm"
                      for name, t in zip(GEARS, tol))
    return (f"band (grey) = the tolerance above the design relief (dashed): {band}; seed {drawn.seed}; the first "
            f"{TEETH_SHOWN} teeth of each gear: points as measured, lines as expanded into the errors")


class EngineerViews:
    """Args: panel (ReviewPanel: load_sharing, kcharts, kchart_note), show(handle, fig) (PlotsPanel.show: the
    current style, presentation mode included)."""

    def __init__(self, *, panel, show):
        self.panel, self._show = panel, show
        self.has_kchart = False

    def draw(self, case, result) -> None:
        st = getattr(result, "stiffness", None)
        if st is None or case is None:
            return
        self._show(self.panel.load_sharing, load_sharing(case.pair, st))
        drawn = getattr(result, "drawn", None)
        self.has_kchart = drawn is not None
        if drawn is None:
            for h, name in zip(self.panel.kcharts, GEARS):
                self._show(h, F.empty(f"K-chart of the {name}", "no generated errors: see the note above"))
            self.panel.show_lines(self.panel.kchart_note, [kchart_absent(case)])
            return
        for which, h in enumerate(self.panel.kcharts):
            self._show(h, kchart(drawn, which, teeth_shown=TEETH_SHOWN))
        self.panel.show_lines(self.panel.kchart_note, [kchart_note(case, drawn)])

    def figures(self) -> list[tuple[str, object]]:
        """(title, figure) for the review report: the load sharing, and the K-charts when there are some."""
        out = [("Load sharing", self.panel.load_sharing.figure)]
        if self.has_kchart:
            out += [(f"K-chart of the {name}", h.figure) for name, h in zip(GEARS, self.panel.kcharts)]
        return out
