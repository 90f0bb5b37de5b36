"""The operating map in the dashboard: torque × speed heat maps of the current case (docs/maps.md), computed in
its own solver lane (a map of 10 torques × 60 speeds × 2 directions is ~1200 speed solves: it must not wait
behind, or cancel, the sweeps), drawn in the diagrams panel, and a cell picker that moves the torque and speed.

Runs on the session's inbox thread (actions are posted there by the Session).
"""
from __future__ import annotations

import time

import numpy as np

from solver.validation import InputError, in_range, integer

from .figures_map import QUANTITIES, map_heatmap, not_data_summary
from .map_jobs import MapRequest
from .params import BY_KEY, whole_number
from .session_results import PROGRESS_INTERVAL_S
from .worker import OwnLane

JOB = "dashboard.map_jobs:operating_map_job"


class OperatingMapView:
    """Args:
        state: the SessionState (case, settings). panel: MapPanel. plots: PlotsPanel (draws in the current style).
        lane_factory(on_event) -> lane (None: an own solver process, started at the first map).
        post(fn, *args): run on the session's inbox thread. goto_cell(torque_Nm, speed): move the sliders.
    """

    def __init__(self, *, state, panel, plots, lane_factory, post, goto_cell):
        self.state, self.panel, self.plots = state, panel, plots
        self._own = OwnLane("map")  # the shared mode's map process
        self._factory = lane_factory or self._own
        self._lane = None
        self._post = post
        self._goto_cell = goto_cell
        self._map = None  # the last OperatingMap shown
        self._shown_s = 0.0

    def close(self) -> None:
        self._own.close()

    def action(self, kind: str) -> None:
        {"run": self.run, "cancel": self.cancel, "view": self.draw, "goto": self.goto}[kind]()

    def request(self) -> MapRequest:
        """The map of the panel's grid for the current case; InputError naming the field otherwise."""
        p, s = self.panel, self.state.settings
        lo = in_range("Map torque from (N m)", p.torque_from.value, lo=1.0, hi=5000.0)
        hi = in_range("Map torque to (N m)", p.torque_to.value, lo=1.0, hi=5000.0)
        if hi <= lo:
            raise InputError("Map torque to (N m)", f"must be above the torque from ({lo:g} N m), got {hi:g}")
        n_t = integer("Map torques", whole_number(p.torques.value), lo=2, hi=40)
        n_s = integer("Map speeds", whole_number(p.speeds.value), lo=8, hi=200)
        torques = tuple(np.linspace(lo, hi, n_t).round(3).tolist())
        return MapRequest(self.state.case, torques, float(s.sweep_start), float(s.sweep_stop), n_s)

    def run(self) -> None:
        try:
            req = self.request()
        except InputError as err:
            self.panel.show_lines([f"refused: {err}"])
            return
        if self._lane is None:
            self._lane = self._factory(lambda ev: self._post(self._event, ev))
        self._lane.submit(JOB, req, key=("map", req))
        self.panel.show_lines([f"Operating map: queued, {len(req.torques_Nm)} torques × {req.points} speeds × "
                               "2 directions"])

    def cancel(self) -> None:
        if self._lane is not None:
            self._lane.cancel()
        self.panel.show_lines(["Operating map: cancelled"])

    def _event(self, ev) -> None:
        if ev.stale and ev.kind != "restarted":
            return
        if ev.kind == "progress":
            now = time.monotonic()
            if now - self._shown_s >= PROGRESS_INTERVAL_S:
                self._shown_s = now
                self.panel.show_lines([f"Operating map: {ev.done} of {ev.total} torques"])
        elif ev.kind == "result":
            self._map = ev.result
            self.draw()
            m = ev.result
            bad = not_data_summary(m)
            self.panel.show_lines([f"Operating map: done in {ev.seconds:.1f} s"
                                   + (" (a remembered result)" if ev.cached else ""),
                                   f"hysteresis at {int(m.hysteresis.sum())} of {m.hysteresis.size} (torque, speed) "
                                   f"points" + (f"; not data: {bad}" if bad else "")])
        elif ev.kind == "cancelled":
            self.panel.show_lines(["Operating map: cancelled"])
        elif ev.kind in ("error", "restarted"):
            self.panel.show_lines([f"Operating map failed: {ev.message.splitlines()[0] if ev.message else ev.kind}"])

    def draw(self) -> None:
        if self._map is None:
            return
        quantity = str(self.panel.quantity.value)
        direction = str(self.panel.direction.value)
        if quantity not in QUANTITIES or direction not in self._map.directions:
            return
        self.plots.show(self.panel.plot, map_heatmap(self._map, quantity, direction))

    def goto(self) -> None:
        p, t, v = self.panel, BY_KEY["torque_Nm"], BY_KEY["speed"]
        try:  # the sliders' own ranges
            torque = in_range("Cell torque (N m)", p.cell_torque.value, lo=t.lo, hi=t.hi)
            speed = in_range("Cell speed Ω", p.cell_speed.value, lo=v.lo, hi=v.hi)
        except InputError as err:
            self.panel.show_lines([f"refused: {err}"])
            return
        self._goto_cell(torque, speed)
