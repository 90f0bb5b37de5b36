"""The session's requests to its solver lanes: a point solve and a sweep from the GUI's inputs (read and checked
here), the sweep's debounce after a case change, and the hold on the 3D animation while an answer is on its way.

The debounce has a leading edge: a case change after SWEEP_DEBOUNCE_S of quiet (a click on a slider's track, a
typed value, the presenter's one update) submits the sweep at once, so its coarse pass is on screen without
waiting out the debounce (it was a third of the torque -> diagram time in a lecture room). The changes that
follow within the debounce (a drag sends one every 50 ms) cancel it and wait for the sliders to rest as before,
so a drag costs one early sweep (its coarse pass is some tens of ms of solving) and then the one for where it
stopped. The trailing timer does not run the same request again while it is still the lane's newest.

A collaborator of :class:`dashboard.session.Session` on its inbox thread (not a mixin): the session keeps the
panels and the state, this module decides what goes to which lane.
"""
from __future__ import annotations

import threading
import time

from solver.validation import InputError

from . import attractors
from .jobs import PointRequest, SweepRequest
from .settings import case_from_settings

SWEEP_DEBOUNCE_S = 0.25  # a case change restarts the sweep once the sliders rest this long (a drag sends every 50 ms)


class Requests:
    """Args: the session's state, panels (controls, plots, status), refusals, 3D view, lanes and result views;
    ``post`` puts a call on the session's inbox; ``applied()`` runs after a request has accepted new settings."""

    def __init__(self, *, state, controls, refusals, status, plots, gears, lanes, results, post, applied):
        self.state, self.controls, self.refusals, self.status = state, controls, refusals, status
        self.plots, self.gears, self.lanes, self.results = plots, gears, lanes, results
        self._post, self._applied = post, applied
        self._sweep_timer: threading.Timer | None = None
        self._last_change_s = -float("inf")  # time.monotonic() of the last case change (the leading edge)
        self._submitted: tuple | None = None  # (SweepRequest, lane generation) of the newest sweep sent

    def read(self):
        """(Settings, Case) from the GUI, or None after reporting the bad input (status and field)."""
        try:
            s = self.controls.read()
            case = case_from_settings(self.state.base_case, s)
        except InputError as err:
            self.refusals.report(str(err), err.field)
            return None
        return s, case

    def point(self) -> bool:
        """Submit the point solve of the GUI's inputs; False if an input was refused."""
        got = self.read()
        if got is None:
            return False
        st = self.state
        st.settings, st.case = got
        s = st.settings
        self.refusals.clear()
        self.status.set(point=f"Plots: solving Ω = {s.speed:.3f}…")
        self.plots.set_busy("point", True)
        self.gears.hold()  # no 3D frame in the browser's queue ahead of the answer (dashboard/scene3d.py)
        # "start from" a branch: its settled state at the nearest swept speed, if the sweep is of this case
        runs = st.sweep_runs if st.sweep_runs_case == st.case else []
        init, st.start_note = attractors.start_state(runs, s.start_from, s.speed)
        self.results.section.point_requested(st.case, s.speed)
        gen = self.lanes.point.submit("dashboard.review_jobs:point", PointRequest(st.case, s.speed, init),
                                      key=("point", st.case, s.speed, init))
        st.point_case = st.case
        self.plots.follow_speed(s.speed)
        self.results.submitted(gen, f"T = {s.torque_Nm:g} N m, ζ = {s.damping_ratio:g}, Ω = {s.speed:.3f}")
        st.forget_before(gen)
        self._applied()
        return True

    def schedule_sweep(self) -> None:
        """The sweep of a case change: at once after a quiet spell (the leading edge), and again once the sliders
        have rested SWEEP_DEBOUNCE_S if the inputs moved on meanwhile (the running one is cancelled now)."""
        self.cancel_timer()
        self.lanes.sweep.cancel()  # the running sweep is for inputs that no longer hold
        now = time.monotonic()
        quiet = now - self._last_change_s >= SWEEP_DEBOUNCE_S
        self._last_change_s = now
        if quiet:
            self.sweep()
        self._sweep_timer = threading.Timer(SWEEP_DEBOUNCE_S, self._post, args=(self.sweep,),
                                            kwargs={"unless_sent": True})
        self._sweep_timer.daemon = True
        self._sweep_timer.start()

    def sweep(self, *, unless_sent: bool = False) -> None:
        """Submit the sweep of the GUI's inputs (nothing if an input was refused). ``unless_sent``: nothing if the
        same request is still the sweep lane's newest job (the debounce's trailing edge after a leading one)."""
        got = self.read()
        if got is None:
            return
        s, case = got
        req = SweepRequest(case, s.sweep_start, s.sweep_stop, s.sweep_points, s.sweep_direction, s.sweep_reference)
        if unless_sent and self._submitted == (req, self.lanes.sweep.latest_gen):
            return
        self.state.settings = s  # the sweep settings it ran with are the accepted ones now
        self.state.sweep_refining = True
        self.plots.pointer.set_range(s.sweep_start, s.sweep_stop)
        self.plots.point_at(self.plots.pointer.read())  # a pointer off the new range sits on its edge
        self.refusals.clear()
        self.status.set(sweep="Diagrams: sweep: queued")
        self.plots.set_busy("sweep", True)
        self.gears.hold()  # as for a point request: the diagrams do not wait behind 3D frames (scene3d.py)
        gen = self.lanes.sweep.submit("dashboard.jobs:sweep", req, key=("sweep", req))
        self._submitted = (req, gen)
        self.state.sweep_case = case
        self._applied()

    def cancel_timer(self) -> None:
        if self._sweep_timer is not None:
            self._sweep_timer.cancel()
