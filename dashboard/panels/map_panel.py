"""The operating-map tab of the diagrams panel: the heat map, what it shows, the grid, run/cancel, and a cell
picker (viser 1.1.1 forwards no plotly clicks: a torque and a speed typed from the map, then "Go to this cell").

User actions are reported as ``on_action(kind, client)``: "run", "cancel", "view" (quantity or direction),
"goto" (the cell picker).
"""
from __future__ import annotations

from .. import figures as F
from ..figures_map import QUANTITIES
from . import review_panel
from .review_panel import _table

_PLOT_CONFIG = {"displayModeBar": False}
TORQUE_COUNT = (2, 40, 10)  # (lo, hi, default) torques of the map
SPEED_COUNT = (8, 200, 60)  # speeds of the map over the sweep range


class MapPanel:
    def __init__(self, gui, *, plots, torque_Nm: float, on_action):
        with plots.sweep_panel.add_tab("Operating map"):
            # the plot, what it shows and the run buttons first: a click on Compute keeps the map in view
            self.plot = gui.add_plotly(F.empty("Operating map", "press Compute map (below)"), aspect=0.75,
                                       config=_PLOT_CONFIG)
            self.status = gui.add_html(_table([]))
            self.quantity = gui.add_dropdown("Map shows", tuple(QUANTITIES), initial_value=tuple(QUANTITIES)[0])
            self.direction = gui.add_dropdown("Map direction", ("forward", "backward"), initial_value="forward")
            self.run = gui.add_button("Compute map")
            self.cancel = gui.add_button("Cancel map")
            with gui.add_folder("Map grid", expand_by_default=False):
                lo, hi = _torque_range(torque_Nm)
                self.torque_from = gui.add_number("Map torque from (N m)", lo, min=1.0, max=5000.0, step=1.0)
                self.torque_to = gui.add_number("Map torque to (N m)", hi, min=1.0, max=5000.0, step=1.0)
                a, b, n = TORQUE_COUNT
                self.torques = gui.add_number("Map torques", n, min=a, max=b, step=1)
                a, b, n = SPEED_COUNT
                self.speeds = gui.add_number("Map speeds", n, min=a, max=b, step=1,
                                             hint="points of the sweep range (From Ω … To Ω), swept both ways")
            with gui.add_folder("Pick a cell", expand_by_default=False):
                self.cell_torque = gui.add_number("Cell torque (N m)", float(round(torque_Nm)), min=1.0,
                                                  max=5000.0, step=1.0, hint="a torque read off the map")
                self.cell_speed = gui.add_number("Cell speed Ω", 1.0, min=0.05, max=5.0, step=0.001,
                                                 hint="a speed read off the map")
                self.goto = gui.add_button("Go to this cell", hint="sets the torque and speed sliders to the cell")
        for kind, h in (("run", self.run), ("cancel", self.cancel), ("goto", self.goto)):
            h.on_click(lambda event, kind=kind: on_action(kind, event.client) if event.client else None)
        for h in (self.quantity, self.direction):
            h.on_update(lambda event: on_action("view", event.client) if event.client else None)

    def show_lines(self, lines) -> None:
        review_panel.show_lines(self.status, lines)


def _torque_range(torque_Nm: float) -> tuple[float, float]:
    """The default torque range of a map: a quarter to 1.5 × the case's torque (light load to overload)."""
    return float(max(1.0, round(0.25 * torque_Nm))), float(max(2.0, round(1.5 * torque_Nm)))
