"""One dashboard Session: what a user sees and changes (controls, figures, 3D scene) wired to the solver lanes.

It is built on a viser GUI/scene API pair: ``server.gui``/``server.scene`` for the shared mode (every browser sees
and moves the same state), or ``client.gui``/``client.scene`` for a private sandbox. The solver lanes come from a
factory so several Sessions can share a fair scheduler (issue 7); ``controls.set_enabled`` is the hook for a
presenter lock. Results arrive on the workers' reader threads; viser handle updates are thread-safe.
"""
from __future__ import annotations

import os
import threading
import time
from dataclasses import dataclass

from solver.validation import InputError, in_range

from . import figures as F
from .controls import CUSTOM, LIMITS, Controls, iso_tolerance_um, matching_grade, new_seed, settings_from_case
from .classroom.rooms import ClassroomMixin
from .export import ExportMixin
from .jobs import PointRequest, SweepRequest
from .scene3d import GearScene
from .session_state import CaseLibrary, StatusLine, case_for, pair_text, rpm_text
from .worker import Event, SolverWorker

TRACE = bool(os.environ.get("SPURDYN_TRACE"))  # print timings of GUI events and redraws (diagnostics)
SWEEP_DEBOUNCE_S = 0.6  # a case change restarts the sweep only after the sliders rest this long

@dataclass
class Lanes:
    """The solver processes a Session submits to: point solves and sweeps run side by side."""

    point: SolverWorker
    sweep: SolverWorker


class Session(ExportMixin, ClassroomMixin):
    def __init__(self, *, gui, scene, atomic, library: CaseLibrary, preset: str, speed: float, lanes_factory,
                 animation: bool = True, view: dict | None = None, flush=None):
        self.gui, self.library = gui, library
        self._flush = flush or (lambda: None)
        self._marker_dirty = False
        self._last_progress = 0.0
        self._status_shown = ""
        self._inputs_at_error: tuple = ()  # the raw GUI values when an input was last refused
        self._action_lock = threading.RLock()
        self._first_done = False
        self.on_pair_changed = None  # set by serve(): re-frame the cameras
        self.base_case = library.load(preset)
        self.settings = settings_from_case(self.base_case, preset, speed)
        sweep_view = {k: v for k, v in (view or {}).items() if k.startswith("sweep_")}
        if sweep_view:  # from an exported setting file
            self.settings = self.settings.replace(**sweep_view).validated()
        self.case = self.base_case
        self.point_result = None
        self.sweep_runs: list = []
        self.sweep_refining = False
        self._t_submit: dict[int, float] = {}
        self._what: dict[int, str] = {}
        self._sweep_timer: threading.Timer | None = None
        self.status = StatusLine()
        self.lanes: Lanes = lanes_factory(self._on_point_event, self._on_sweep_event)
        self._build_gui(preset)
        self.gears = GearScene(scene, atomic=atomic)
        self.gears.animate = animation
        self.controls.animate.value = animation
        self.gears.set_pair(self.case.pair)
        self.gears.start()
        self._refresh_info()
        self.request_point()
        self.request_sweep()

    # --- layout ---
    def _build_gui(self, preset: str) -> None:
        gui = self.gui
        gui.add_markdown("**spurdyn** · spur gear pair with backlash, mesh stiffness and profile errors "
                         "(Bonori & Pellicano 2007)")
        self.status_md = gui.add_markdown(self.status.render())
        self.progress = gui.add_progress_bar(0.0, animated=True, visible=False)
        self.controls = Controls(gui, presets=self.library.names(), settings=self.settings, on_change=self._changed)
        self.controls.grade.value = matching_grade(self.case.pair, self.settings.tolerance_um)
        self._build_export_buttons(gui)
        panel = gui.add_panel()
        with panel.add_tab("Time history"):
            self.fig_time = gui.add_plotly(F.empty("Time history"), aspect=0.62, config={"displayModeBar": False})
        with panel.add_tab("Phase portrait"):
            self.fig_phase = gui.add_plotly(F.empty("Phase portrait"), aspect=0.8, config={"displayModeBar": False})
        with panel.add_tab("Spectrum"):
            self.fig_spec = gui.add_plotly(F.empty("Spectrum"), aspect=0.62, config={"displayModeBar": False})
        panel.dock_right()
        panel.set_width(470)
        panel2 = gui.add_panel()
        with panel2.add_tab("Amplitude–frequency"):
            self.fig_af = gui.add_plotly(F.empty("Amplitude–frequency"), aspect=0.62, config={"displayModeBar": False})
            self._speed_pickers(gui, "af")
        with panel2.add_tab("Bifurcation"):
            self.fig_bif = gui.add_plotly(F.empty("Bifurcation diagram"), aspect=0.62,
                                          config={"displayModeBar": False})
            self._speed_pickers(gui, "bif")
        panel2.dock_below(panel)
        self.panels = (panel, panel2)

    def _speed_pickers(self, gui, tag: str) -> None:
        """viser 1.1.1 forwards no plotly click events to Python, so a speed is chosen here instead."""
        num = gui.add_number("Speed from diagram Ω", round(self.settings.speed, 3), step=0.001,
                             hint="type a speed read off the diagram and press Go: it moves the speed slider")
        go = gui.add_button("Go to this speed")
        notable = gui.add_dropdown("Notable speeds", ("—",), initial_value="—",
                                   hint="largest amplitude and where the period changes, from the sweep")

        @go.on_click
        def _(event) -> None:
            if not self.allowed(event.client):  # presenter check (issue 7), also in _changed
                return
            with self._action_lock:
                self.goto_speed(num.value)

        @notable.on_update
        def _(event) -> None:
            if event.client is None or notable.value == "—" or not self.allowed(event.client):
                return
            try:
                speed = float(notable.value.split("Ω = ")[1].split()[0])
            except (IndexError, ValueError):
                return
            with self._action_lock:
                self.goto_speed(speed)

        setattr(self, f"_picker_{tag}", (num, notable))

    # --- user actions ---
    def _changed(self, kind: str, client) -> None:
        if TRACE:
            print(f"[trace {time.monotonic():.3f}] gui {kind}", flush=True)
        if not self.allowed(client):  # a viewer without control (the GUI guard drops these before they get here)
            return
        # viser runs callbacks on a thread pool: two quick inputs must not interleave (a preset load half-applied)
        with self._action_lock:
            self._apply_change(kind)

    def _apply_change(self, kind: str) -> None:
        c = self.controls
        if kind == "preset":
            self.load_preset(str(c.preset.value))
        elif kind == "case":
            self.controls.grade.value = matching_grade(self.case.pair, c.read_tolerance())
            self._case_changed()
        elif kind == "speed":
            self._marker_dirty = True  # the diagrams' speed marker follows once the new point is drawn
            self.request_point()
        elif kind == "grade":
            if c.grade.value != CUSTOM:
                grade = int(str(c.grade.value).rsplit(" ", 1)[1])
                try:
                    tol = iso_tolerance_um(self.case.pair, grade)
                except InputError as err:
                    self.report_input_error(str(err))
                    return
                c.show(self.settings.replace(tolerance_um=tol, **self._live()), grade=str(c.grade.value))
                self._case_changed()
        elif kind == "new_set":
            c.show(self.settings.replace(seed=new_seed(), **self._live()), grade=str(c.grade.value))
            self._case_changed()
        elif kind == "sweep":
            self.request_sweep()
        elif kind == "view":
            self._draw_point()
        elif kind == "animation":
            self.gears.animate = bool(c.animate.value)
            self.gears.rate_cycles_per_s = float(c.rate.value)
            self.gears.magnification = float(c.magnify.value)

    def _live(self) -> dict:
        """The slider values not part of the change being applied (keep them when re-showing settings)."""
        c = self.controls
        return dict(torque_Nm=c.torque.value, damping_ratio=c.zeta.value, speed=c.speed.value,
                    errors_enabled=bool(c.errors.value), smoothing=bool(c.smoothing.value))

    def _case_changed(self) -> None:
        if self.request_point():
            self._schedule_sweep()

    def load_preset(self, name: str, *, speed: float | None = None) -> None:
        try:
            base = self.library.load(name)
        except InputError as err:
            self.report_input_error(str(err))
            return
        self.base_case = base
        self.settings = settings_from_case(base, name, self.controls.speed.value if speed is None else speed,
                                           previous=self.settings)
        self.controls.show(self.settings, grade=matching_grade(base.pair, self.settings.tolerance_um))
        self.case = base
        self.gears.set_pair(base.pair)
        if self.on_pair_changed is not None:
            self.on_pair_changed(base.pair)
        self.sweep_runs = []
        self._refresh_info()
        self.request_point()
        self.request_sweep()

    def goto_speed(self, speed) -> None:
        try:
            v = in_range("Speed from diagram Ω", speed, lo=LIMITS["speed"][0], hi=LIMITS["speed"][1])
        except InputError as err:
            self.report_input_error(str(err))
            return
        self.controls.set_speed(v)
        self._marker_dirty = True
        self.request_point()

    # --- the status line's errors ---
    def report_input_error(self, reason: str) -> None:
        """A refused value (by the guard, a range check, a preset file): shown until the inputs change."""
        self._inputs_at_error = self.controls.raw_values()
        self.status.set(input_error=reason)
        self._show_status()

    def _clear_errors(self) -> None:
        """A new request: the solver's last error is over; a refused input only once the inputs differ."""
        self.status.set(error="")
        if self.controls.raw_values() != self._inputs_at_error:
            self.status.set(input_error="")

    # --- requests ---
    def _read(self):
        """(Settings, Case) from the GUI, or None after reporting the bad input in the status line."""
        try:
            s = self.controls.read()
            case = case_for(self.base_case, s)
        except InputError as err:
            self.report_input_error(str(err))
            return None
        return s, case

    def request_point(self) -> bool:
        got = self._read()
        if got is None:
            return False
        self.settings, self.case = got
        self._clear_errors()
        self.status.set(point=f"solving Ω = {self.settings.speed:.3f}…")
        self._show_status()
        gen = self.lanes.point.submit("dashboard.jobs:point", PointRequest(self.case, self.settings.speed),
                                      key=("point", self.case, self.settings.speed))
        s = self.settings
        for tag in ("af", "bif"):  # the diagram speed boxes follow the slider
            getattr(self, f"_picker_{tag}")[0].value = round(s.speed, 3)
        self._t_submit[gen] = time.perf_counter()
        self._what[gen] = f"T = {s.torque_Nm:g} N m, ζ = {s.damping_ratio:g}, Ω = {s.speed:.3f}"
        self._prune(gen)
        self.settings_applied()
        return True

    def _prune(self, gen: int) -> None:
        """Stale generations never report back: drop their bookkeeping."""
        for d in (self._t_submit, self._what):
            for g in [g for g in list(d) if g < gen - 200]:
                d.pop(g, None)

    def _schedule_sweep(self) -> None:
        if self._sweep_timer is not None:
            self._sweep_timer.cancel()
        self.lanes.sweep.cancel()  # the running sweep is for inputs that no longer hold
        self._sweep_timer = threading.Timer(SWEEP_DEBOUNCE_S, self.request_sweep)
        self._sweep_timer.daemon = True
        self._sweep_timer.start()

    def request_sweep(self) -> None:
        got = self._read()
        if got is None:
            return
        s, case = got
        req = SweepRequest(case, s.sweep_start, s.sweep_stop, s.sweep_points, s.sweep_direction, s.sweep_reference)
        self.sweep_refining = True
        self._clear_errors()
        self.status.set(sweep="sweep: queued")
        self._show_status()
        gen = self.lanes.sweep.submit("dashboard.jobs:sweep", req, key=("sweep", req))
        self._t_submit[gen] = time.perf_counter()
        self.settings_applied()

    # --- results (worker reader threads) ---
    def _on_point_event(self, ev: Event) -> None:
        if ev.stale and ev.kind != "restarted":
            return
        if ev.kind == "result":
            t0 = self._t_submit.pop(ev.gen, None)
            self.point_result = ev.result
            self._draw_point()
            # a cache hit is answered inside submit(), before its submit time is recorded: no wall time then
            took = f" in {(time.perf_counter() - t0) * 1e3:.0f} ms" if t0 else ""
            how = "cached" if ev.cached else f"solver {ev.result.solve_seconds * 1e3:.0f} ms"
            if ev.result.model_seconds > 0.05:  # a new torque or gear set: stiffness / errors rebuilt
                how += f", model {ev.result.model_seconds * 1e3:.0f} ms"
            if not self._first_done:  # the first request also waited for the solver's warm-up
                self._first_done, how = True, how + ", incl. solver start-up"
            what = self._what.pop(ev.gen, f"Ω = {ev.result.response.speed:.3f}")
            self.status.set(point=f"solved {what}{took} ({how})",
                            warning="; ".join(ev.result.warnings))
            self.controls.rpm.content = rpm_text(ev.result, self.settings.speed)
            self._refresh_info()
        elif ev.kind == "error":
            self.status.set(point="solve failed", error=ev.message.splitlines()[0])
        elif ev.kind == "restarted":
            self.status.set(error=f"solver restarted: {ev.message}")
        elif ev.kind == "ready":
            self.status.set(ready=f"solver ready (warm-up {ev.seconds:.1f} s)" + (f"; {ev.message}" if ev.message else ""))
        self._show_status()

    def _on_sweep_event(self, ev: Event) -> None:
        if ev.stale and ev.kind != "restarted":
            return
        if ev.kind == "progress":
            now = time.monotonic()
            if now - self._last_progress < 0.25:  # at most 4 progress updates a second reach the browsers
                return
            self._last_progress = now
            self.progress.visible = True
            self.progress.value = 100.0 * ev.done / max(ev.total, 1)
            self.status.set(sweep=f"sweep {100.0 * ev.done / max(ev.total, 1):.0f}%")
        elif ev.kind in ("partial", "result"):
            final = ev.kind == "result" and ev.result.final
            self.sweep_runs, self.sweep_refining = ev.result.runs, not final
            self._redraw_sweeps()
            self._update_notable()
            if final:
                self.progress.visible = False
                how = "cached" if ev.cached else f"{ev.seconds:.1f} s"
                self.status.set(sweep=f"sweep done ({len(self.sweep_runs)} runs, {how})",
                                sweep_warning="; ".join(ev.result.warnings))
            else:
                self.status.set(sweep="sweep: coarse grid shown, refining…")
        elif ev.kind == "cancelled":
            self.progress.visible = False
            self.status.set(sweep="sweep cancelled (inputs changed)")
        elif ev.kind == "error":
            self.progress.visible = False
            self.status.set(sweep="sweep failed", error=ev.message.splitlines()[0])
        elif ev.kind == "restarted":
            self.status.set(error=f"sweep solver restarted: {ev.message}")
        self._show_status()

    # --- drawing ---
    def _draw_point(self) -> None:
        res = self.point_result
        if res is None:
            return
        c = self.controls
        resp = res.response
        self.fig_time.figure = F.time_history(resp, show_error=bool(c.show_error.value),
                                              show_contact=bool(c.show_contact.value))
        # The time history goes out alone first: the browser redraws every mounted plot of a message window in
        # one go (hidden tabs included), so the others follow in the next window.
        self._flush()
        if TRACE:
            print(f"[trace {time.monotonic():.3f}] time plot queued", flush=True)
        self.gears.set_response(resp)
        self.fig_phase.figure = F.phase_portrait(resp)
        self.fig_spec.figure = F.spectrum(resp)
        if self._marker_dirty:
            self._marker_dirty = False
            self._flush()
            self._redraw_sweeps()

    def _redraw_sweeps(self) -> None:
        if not self.sweep_runs:
            return
        sp = float(self.controls.speed.value)
        self.fig_af.figure = F.amplitude_frequency(self.sweep_runs, current_speed=sp, refining=self.sweep_refining)
        self.fig_bif.figure = F.bifurcation(self.sweep_runs, current_speed=sp, refining=self.sweep_refining)

    def _update_notable(self) -> None:
        options = ("—",) + tuple(f"{label}: Ω = {s:.3f}" for label, s in F.notable_speeds(self.sweep_runs))
        for tag in ("af", "bif"):
            num, notable = getattr(self, f"_picker_{tag}")
            notable.options = options

    def _refresh_info(self) -> None:
        self.controls.pair_info.content = pair_text(self.case)
        self.controls.error_info.content = self.status.error_source_text(self.case)

    def _show_status(self) -> None:
        text = self.status.render()
        if text != self._status_shown:  # unchanged markdown is not re-sent
            self._status_shown = text
            self.status_md.content = text

    def close(self) -> None:
        self.gears.stop()
        if self._sweep_timer is not None:
            self._sweep_timer.cancel()
