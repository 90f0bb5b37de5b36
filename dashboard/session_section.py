"""The dense Poincaré section of a Session: asked for by a button, run on the sweep lane (the lane for long jobs;
in the classroom a smoothing model's job goes on to the heavy scheduler), drawn on the phase portrait.

One :class:`SectionJobs` per Session, on the session's inbox thread, like ResultViews. The sweep lane runs one
job at a time (the newest wins), so a section asked for while a sweep refines stops that sweep; once the section
is answered (drawn, cancelled or failed) the sweep is asked for again (its final result is cached by value, so
a sweep that had finished comes back at once).
"""
from __future__ import annotations

import time

from solver.validation import InputError

from .chaos import SECTION_POINTS, SectionRequest
from .job_budget import check_section_budget

PROGRESS_INTERVAL_S = 0.25  # as the sweep's progress


class SectionJobs:
    """Args:
        state: the session's SessionState; status: its StatusPanel; controls: the SectionControls.
        lane: the sweep lane (a SolverWorker or a classroom lane); redraw: redraws the point plots;
        request_sweep: asks for the sweep again (after the section took the lane).
    """

    def __init__(self, *, state, status, controls, lane, redraw, request_sweep):
        self.state, self.status, self.controls, self.lane = state, status, controls, lane
        self._redraw, self._request_sweep = redraw, request_sweep
        self.gen = 0  # the lane's generation of the running section (0: none)
        self.key = None  # (case, speed, start state) the running or shown section is of
        self.result = None  # the SectionResult shown (for ``key``)
        self._last_progress_s = 0.0

    # --- the buttons ---
    def run(self) -> None:
        st = self.state
        res = st.point_result
        if res is None or st.point_case is None:
            self._refuse("no point solve yet: wait for the plots")
            return
        resp = res.response
        if str(resp.status) in ("diverged", "unbounded") or res.model is None:
            self._refuse(f"at Ω = {float(resp.speed):.3f} the response grows without bound: no attractor to sample")
            return
        try:
            check_section_budget(res.model, float(resp.speed), SECTION_POINTS)
        except InputError as err:
            self._refuse(str(err))
            return
        state = tuple(float(v) for v in resp.final_state)
        req = SectionRequest(st.point_case, float(resp.speed), state)
        self.key = (st.point_case, float(resp.speed), state)
        self.result = None
        self.gen = self.lane.submit("dashboard.jobs:section", req, key=("section", req))
        self.status.line.set(sweep="Diagrams: paused for the Poincaré section" if st.sweep_refining else
                             self.status.line.get("sweep"))
        self.controls.show(f"Poincaré section at Ω = {float(resp.speed):.3f}: starting…", running=True)
        self.status.show()

    def cancel(self) -> None:
        if self.gen:
            # the cancelled event that follows is stale: ResultViews drops it
            self._finish("Poincaré section cancelled", lane_gen=self.lane.cancel())

    def _refuse(self, why: str) -> None:
        self.controls.show(f"Refused: {why}", running=bool(self.gen), refused=True)

    # --- the point it belongs to ---
    def point_requested(self, case, speed: float) -> None:
        """A new point request: a section of another case or speed is dropped (running: cancelled)."""
        if self.key is not None and (self.key[0] != case or self.key[1] != float(speed)):
            running = bool(self.gen)
            self.key, self.result = None, None
            self._finish("Poincaré section dropped: the speed or the case changed" if running else "",
                         lane_gen=self.lane.cancel() if running else None)

    def for_point(self, res):
        """The section to draw on this point result's phase portrait, or None (it is of another point)."""
        if self.result is None or res is None or self.key is None:
            return None
        resp = res.response
        same = (self.key[0] == self.state.point_case and self.key[1] == float(resp.speed)
                and self.key[2] == tuple(float(v) for v in resp.final_state))
        return self.result if same else None

    # --- the lane's events for the section ---
    def owns(self, ev) -> bool:
        return bool(self.gen) and ev.gen == self.gen

    def on_event(self, ev) -> None:
        if ev.kind == "progress":
            now = time.monotonic()
            if now - self._last_progress_s < PROGRESS_INTERVAL_S:
                return
            self._last_progress_s = now
            self.status.show_progress(100.0 * ev.done / max(ev.total, 1))
            self.controls.show(f"Poincaré section: {ev.done} of {ev.total} mesh periods…", running=True)
        elif ev.kind == "result":
            self.result = ev.result
            how = "remembered" if ev.cached else f"in {ev.seconds:.1f} s"
            self._finish(f"Poincaré section at Ω = {ev.result.speed:.3f}: {len(ev.result.x_bar)} points ({how}), "
                         "purple on the phase portrait")
            self._redraw()
        elif ev.kind == "cancelled":
            self._finish("Poincaré section cancelled")
        elif ev.kind == "error":
            self.key = None
            self._finish(f"Refused: {ev.message.splitlines()[0]}" if ev.error_kind == "input" else
                         f"Poincaré section failed: {ev.message.splitlines()[0]}", refused=True)
        elif ev.kind == "restarted" and ev.retrying:  # the new process runs it again: its answer is still ours
            self.controls.show(f"Poincaré section: the solver was restarted ({ev.message}), running again…",
                               running=True)
        elif ev.kind == "restarted":
            self._finish(f"Poincaré section stopped: {ev.message}", refused=True)

    def _finish(self, text: str, refused: bool = False, lane_gen: int | None = None) -> None:
        """The section is over; the sweep it paused is asked for again if the lane got nothing newer since
        (``lane_gen``: the lane's generation after our own cancel, else the section's)."""
        was, self.gen = self.gen, 0
        self.status.show_progress(None)
        self.controls.show(text, running=False, refused=refused)
        # the section took the lane from an unfinished sweep, and nothing newer was asked of the lane since
        if was and self.lane.latest_gen == (lane_gen or was) and self.state.sweep_refining and self.state.sweep_case is not None:
            self._request_sweep()
