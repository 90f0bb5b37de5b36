"""The solver's answers, drawn: the point result on the plots and the 3D view, the sweeps on the diagrams, and what
the status says about each (how long it took, whether it was remembered, why it failed).

One :class:`ResultViews` per Session; it runs on the session's inbox thread. It reads the session's state and
writes the panels; the one thing it asks of the session is a new point request (``request_point``) once a swept
branch's state to start from is known.
"""
from __future__ import annotations

import time

from . import attractors
from .chaos import chaos_badge
from .panels.info import error_source_text, pair_text, rpm_text
from .worker import Event

_clock = time.perf_counter  # submit → drawn, for the status (a test swaps it for a fake clock)
PROGRESS_INTERVAL_S = 0.25  # at most 4 progress updates a second reach the browsers


class ResultViews:
    def __init__(self, *, state, status, plots, controls, gears, flush, warmup_done, request_point):
        self.state, self.status, self.plots, self.controls, self.gears = state, status, plots, controls, gears
        self._flush, self._warmup_done, self._request_point = flush, warmup_done, request_point
        self.section = None  # the session's SectionJobs: its events come on the sweep lane, its result is drawn here
        self.after_point = self.after_sweeps = lambda: None  # the design review's views (session_review.py)

    def submitted(self, gen: int, what: str) -> None:
        """A point request went out: its time and description, for the status line of its answer."""
        self.state.point_submitted_s[gen] = _clock()
        self.state.described[gen] = what

    # --- the lanes' events ---
    def on_point_event(self, ev: Event) -> None:
        if ev.stale and ev.kind != "restarted":
            return
        st, status = self.state, self.status
        if ev.kind == "partial":  # the plots' answer ahead of λ₁ and K (jobs.point): everything but the badge
            st.point_result, st.point_partial_gen = ev.result, ev.gen
            self.draw_point(final=False)
            self._point_answered(ev)
        elif ev.kind == "result" and st.point_partial_gen == ev.gen:
            st.point_result = ev.result  # the same response with λ₁ and K: the phase portrait's badge changes
            self.plots.draw_phase(ev.result.response, badge=chaos_badge(ev.result), section=self._section(ev.result))
            self.after_point()
        elif ev.kind == "result":
            st.point_result = ev.result
            self.draw_point()
            self._point_answered(ev)
        elif ev.kind == "error":
            self.plots.set_busy("point", False, "not updated: the solve failed")
            status.line.set(point="Plots: the solve failed", error=ev.message.splitlines()[0])
            self.after_point()
        elif ev.kind == "restarted":
            status.line.set(error=f"the solver was restarted: {ev.message}")
        elif ev.kind == "ready":
            self._warmup_done()
            status.line.set(ready=f"solver ready after {ev.seconds:.1f} s" + (f"; {ev.message}" if ev.message else ""))
        status.show()

    def _point_answered(self, ev: Event) -> None:
        """The status line and the info of a point answer on screen (its time from the request)."""
        st = self.state
        t0 = st.point_submitted_s.pop(ev.gen, None)
        took = f"updated in {_clock() - t0:.1f} s" if t0 is not None else "updated"
        if not st.first_done:
            self._warmup_done()
        what = st.described.pop(ev.gen, f"Ω = {ev.result.response.speed:.3f}")
        why = ""
        if ev.cached:
            why = " (a remembered result)"
        elif not st.first_done:  # the first request also waited for the solver to start
            why = " (the solver was starting)"
        st.first_done = True
        self.status.line.set(point=f"Plots: {took}, {what}{why}", warning="; ".join(ev.result.warnings))
        self.controls.rpm.content = rpm_text(ev.result, st.settings.speed)
        self.refresh_info()

    def _section(self, res):
        return self.section.for_point(res) if self.section is not None else None

    def on_sweep_event(self, ev: Event) -> None:
        if self.section is not None and self.section.owns(ev):  # a dense section shares the sweep lane
            self.section.on_event(ev)
            return
        if ev.stale and ev.kind != "restarted":
            return
        st, status = self.state, self.status
        if ev.kind == "progress":
            now = time.monotonic()
            if now - st.last_progress_s < PROGRESS_INTERVAL_S:
                return
            st.last_progress_s = now
            percent = 100.0 * ev.done / max(ev.total, 1)
            status.show_progress(percent)
            status.line.set(sweep=f"Diagrams: sweep {percent:.0f} % done")
        elif ev.kind in ("partial", "result"):
            self._sweep_result(ev)
        elif ev.kind == "cancelled":
            status.show_progress(None)
            status.line.set(sweep="Diagrams: sweep stopped (the inputs changed)")
        elif ev.kind == "error":
            status.show_progress(None)
            self.plots.set_busy("sweep", False, "not updated: the sweep failed")
            status.line.set(sweep="Diagrams: the sweep failed", error=ev.message.splitlines()[0])
        elif ev.kind == "restarted":
            status.line.set(error=f"the sweep solver was restarted: {ev.message}")
        status.show()

    def _sweep_result(self, ev: Event) -> None:
        st, status = self.state, self.status
        final = ev.kind == "result" and ev.result.final
        st.sweep_runs, st.sweep_refining = ev.result.runs, not final
        st.sweep_runs_case = st.sweep_case  # not stale: the newest request's runs
        self.redraw_sweeps()
        self.plots.show_notable(st.sweep_runs)
        if not final:
            status.line.set(sweep="Diagrams: coarse sweep shown, refining…")
            self.gears.hold()  # until the fine pass is drawn too (a hold lapses by itself after 5 s)
            return
        self.gears.resume()
        status.show_progress(None)
        # the worker's own time for the sweep (the point lane's wall time would include the queue)
        how = " (a remembered result)" if ev.cached else f" in {ev.seconds:.1f} s"
        status.line.set(sweep=f"Diagrams: sweep done{how}, {len(st.sweep_runs)} runs",
                        sweep_warning="; ".join(ev.result.warnings))
        self.plots.set_busy("sweep", False)
        if st.settings.start_from != attractors.REST and st.point_case == st.sweep_case:
            self._request_point()  # the branch's state it starts from is known now

    # --- drawing ---
    def draw_point(self, final: bool = True) -> None:
        """The point's plots (and its marker on the diagrams); ``final``: λ₁ and K are in (else the badge says they
        are being computed and the design review's views wait for them)."""
        st = self.state
        res = st.point_result
        if res is None:
            return
        c = self.controls
        note = attractors.comparison(res.response, self.matching_runs(), st.settings.start_from)
        if not self.matching_runs():  # the diagrams' note was about the point before, of the case before
            self.plots.set_sweep_note("")

        def marker():  # the point on the diagrams, right after the time history (plots.draw_point's then)
            if st.marker_dirty or self.matching_runs():
                st.marker_dirty = False
                self.redraw_sweeps()
                self._flush()

        self.plots.draw_point(res.response, show_x=bool(c.value("show_x")), show_error=bool(c.value("show_error")),
                              show_contact=bool(c.value("show_contact")), flush=self._flush,
                              notes=[n for n in (st.start_note, note) if n], badge=chaos_badge(res),
                              section=self._section(res), teeth=_hunting_teeth(res, st.point_case), then=marker)
        self.gears.set_response(res.response)  # the 3D view follows the orbit the chosen start settled on
        if final:
            self.after_point()
        self.gears.resume()

    def matching_runs(self) -> list:
        """The sweeps, if they are of the case the point was solved for (else the point is not drawn on them)."""
        st = self.state
        return st.sweep_runs if st.sweep_runs and st.sweep_runs_case == st.point_case else []

    def redraw_sweeps(self) -> None:
        st = self.state
        point = st.point_result.response if (st.point_result is not None and self.matching_runs()) else None
        self.plots.draw_sweeps(st.sweep_runs, current_speed=float(self.controls.value("speed")),
                               refining=st.sweep_refining, point=point, point_label=str(st.settings.start_from),
                               flush=self._flush)
        if point is not None:
            note = attractors.comparison(point, st.sweep_runs, st.settings.start_from)
            self.plots.set_sweep_note(note)
            # the point's own readout compares with these runs too (drawn with the point, before they arrived)
            self.plots.set_point_readout(point, [n for n in (st.start_note, note) if n])
        self.after_sweeps()

    def refresh_info(self) -> None:
        st = self.state
        self.controls.pair_info.content = pair_text(st.case, st.settings, st.base_case)
        rms = st.point_result.error_rms_um if (st.point_result is not None and st.point_case == st.case) else None
        self.controls.error_info.content = error_source_text(st.case, rms_um=rms)


def _hunting_teeth(res, case):
    """(z1, z2) when the point was excited over the hunting cycle (its spectrum's sidebands get named), else None."""
    model = getattr(res, "model", None)
    pair = getattr(case, "pair", None)
    if model is None or pair is None or model.error_period_mesh_cycles <= 1:
        return None
    return pair.pinion.teeth, pair.gear.teeth
