"""One dashboard Session: the panels a user sees, wired to the solver lanes, its state owned by one thread.

A Session is built on a viser GUI/scene pair: ``server.gui``/``server.scene`` in the shared mode (every browser
sees and moves the same state) or ``client.gui``/``client.scene`` for a private sandbox. It composes

* :class:`~dashboard.panels.controls.ControlsPanel` (the inputs, from the parameter table),
* :class:`~dashboard.panels.status.StatusPanel`, :class:`~dashboard.panels.plots.PlotsPanel`,
  :class:`~dashboard.panels.exports.ExportsPanel` and the 3D :class:`~dashboard.scene3d.GearScene`,

and owns a :class:`~dashboard.state.SessionState` through an :class:`~dashboard.state.Inbox` (the lock story is
in dashboard/state.py). Panels report user actions by callbacks; the session posts them to its inbox and asks the
solver lanes. Two collaborators share its state on the same thread: :class:`~dashboard.session_results.ResultViews`
draws the lanes' answers, :class:`~dashboard.session_refusals.Refusals` says why an input was refused. The classroom hooks: ``may_control(client)``
(presenter key), ``on_settings(settings)`` (state file), ``on_pair_changed(pair)`` (camera).
"""
from __future__ import annotations

from dataclasses import dataclass

from solver.validation import InputError, in_range

from . import plotly_bundle
from .case_library import CaseLibrary
from .panels.controls import ControlsPanel
from .panels.exports import ExportsPanel, ExportSnapshot, send_export
from .panels.field_marks import FieldMarks
from .panels.gear_form import GearForm
from .panels.page import add_page_fixes
from .panels.phone import add_phone_layout
from .panels.plots import PlotsPanel
from .panels.review_panel import ReviewPanel
from .panels.status import StatusPanel
from .presentation import Presentation
from .params import BY_KEY, SETTINGS
from .scene3d import GearScene
from .session_gear import GearEditing, drawn_geometry
from .session_refusals import PICKER_FIELD, Refusals
from .session_requests import Requests
from .session_results import ResultViews
from .session_section import SectionJobs
from .panels.map_panel import MapPanel
from .session_map import OperatingMapView
from .session_review import DesignReview
from .saved_settings import SavedSettings
from .session_saved import SavedView
from .settings import CUSTOM, iso_tolerance_um, matching_grade, new_seed, settings_from_case
from .state import Inbox, SessionState
from .warmup_status import WarmupStatus
from .worker import SolverWorker

# The slider values a grade or a new gear set keeps as the widgets show them (they change tolerance / seed only)
_KEPT_ON_REDRAW = tuple(p.key for p in SETTINGS if p.change in ("case", "speed") and p.key not in
                        ("tolerance_um", "seed"))


@dataclass
class Lanes:
    """The solver processes a Session submits to: point solves and sweeps run side by side."""

    point: SolverWorker
    sweep: SolverWorker


class Session:
    """Args:
        gui, scene, atomic: a viser GUI API, scene API and ``atomic`` context factory (server or client ones).
        library: the presets on offer; ``preset`` is the one to start with, at ``speed``.
        lanes_factory: ``lanes_factory(on_point_event, on_sweep_event) -> Lanes``.
        animation: start with the 3D animation on.
        view: sweep settings from an exported setting file (``sweep_*`` keys).
        flush: sends queued messages now (``server.flush``), so the time history travels alone.
        gears: the 3D view (tests pass a fake); a :class:`GearScene` on ``scene`` by default.
        present: start in presentation mode (dashboard/presentation.py).
        saved: the server's named settings (dashboard/saved_settings.py); None: a list of this session's own.
    """

    def __init__(self, *, gui, scene, atomic, library: CaseLibrary, preset: str, speed: float, lanes_factory,
                 animation: bool = True, view: dict | None = None, flush=None, gears=None, present: bool = False,
                 mc_lane_factory=None, map_lane_factory=None, saved=None):
        self.library = library
        self.may_control = None  # set by the shared room when a presenter key guards the controls
        self.on_settings = None  # set when a state file keeps the settings
        self.on_pair_changed = None  # set by serve(): re-frame the cameras
        self.on_reset_view = None  # set by serve(): re-frame one client's camera (the Reset 3D view button)
        self._flush = flush or (lambda: None)
        base = library.load(preset)
        settings = settings_from_case(base, preset, speed)
        sweep_view = {k: v for k, v in (view or {}).items() if k.startswith("sweep_") or k == "start_from"}
        if sweep_view:  # from an exported setting file
            settings = settings.replace(**sweep_view).validated()
        self.state = SessionState(base_case=base, case=base, settings=settings)
        self.inbox = Inbox("session")
        self._warmup: WarmupStatus | None = None  # the countdown while the solver compiles (inbox thread)
        self.lanes: Lanes = lanes_factory(lambda ev: self.inbox.post(self.results.on_point_event, ev),
                                          lambda ev: self.inbox.post(self.results.on_sweep_event, ev))
        plotly_bundle.install(gui)  # before any plot: the page runs plotly.js's cartesian bundle, not the full one
        gui.add_markdown("**spurdyn** · spur gear pair with backlash, mesh stiffness and profile errors "
                         "(Bonori & Pellicano 2007)")
        add_page_fixes(gui)
        add_phone_layout(gui)
        self.status = StatusPanel(gui)
        self.marks = FieldMarks(gui)
        self.controls = ControlsPanel(gui, presets=library.names(), settings=settings, on_change=self._user_change)
        self.controls.grade.value = matching_grade(base.pair, settings.tolerance_um)
        self.gear_form = GearForm(gui, case=base, folder=self.controls.folders.get(BY_KEY["preset"].folder),
                                  on_field=lambda key, client: self._allowed(client) and self.inbox.post(
                                      self.gear_edit.field_changed, key),
                                  on_download=lambda client: self.inbox.post(self._export, "toml", client),
                                  on_upload=lambda name, content, client: self._allowed(client) and self.inbox.post(
                                      self.gear_edit.upload, name, content))
        self.exports = ExportsPanel(gui, on_export=lambda kind, client: self.inbox.post(self._export, kind, client))
        self.saved = SavedView(gui, store=SavedSettings() if saved is None else saved, state=self.state,
                               library=library, post=self.inbox.post, allowed=self._allowed, use_case=self._use_case)
        self.plots = PlotsPanel(gui, speed=settings.speed, on_goto_speed=self._user_goto_speed,
                                on_section=self._user_section, on_pointer=self._user_pointer,
                                sweep_range=(settings.sweep_start, settings.sweep_stop))
        self.presentation = Presentation(gui, self.plots, on=present, on_toggle=self._user_present)
        self.gears = gears if gears is not None else GearScene(scene, atomic=atomic)
        self.gears.animate = animation
        self.controls.widgets["animate"].value = animation
        self.gears.set_pair(base.pair)
        self.refusals = Refusals(state=self.state, controls=self.controls, marks=self.marks, status=self.status,
                                 plots=self.plots)
        self.gear_edit = GearEditing(state=self.state, form=self.gear_form, marks=self.marks, status=self.status,
                                     use_pair=self._use_pair, use_case=self._use_case,
                                     raw_inputs=self.controls.raw_values, show_source=self.controls.show_source)
        self.results = ResultViews(state=self.state, status=self.status, plots=self.plots, controls=self.controls,
                                   gears=self.gears, flush=self._flush, warmup_done=self._warmup_done,
                                   request_point=self._request_point)
        self.results.section = SectionJobs(state=self.state, status=self.status, controls=self.plots.section,
                                           lane=self.lanes.sweep, redraw=self.results.draw_point,
                                           request_sweep=self._request_sweep)
        self.requests = Requests(state=self.state, controls=self.controls, refusals=self.refusals,
                                 status=self.status, plots=self.plots, gears=self.gears, lanes=self.lanes,
                                 results=self.results, post=self.inbox.post, applied=self._settings_applied)
        self.review_panel = ReviewPanel(gui, plots=self.plots,
                                        on_action=lambda kind, client: self.review.action(kind, client))
        self.review = DesignReview(state=self.state, panel=self.review_panel, plots=self.plots, status=self.status,
                                   gear_label=lambda: self.gear_edit.label, results=self.results,
                                   mc_lane_factory=mc_lane_factory, post=self.inbox.post, allowed=self._allowed,
                                   status_error=self.status_error)
        self.map_panel = MapPanel(gui, plots=self.plots, torque_Nm=base.torque_Nm, on_action=lambda kind, client: (
            self._allowed(client) and self.inbox.post(self.operating_map.action, kind)))
        self.operating_map = OperatingMapView(state=self.state, panel=self.map_panel, plots=self.plots,
                                              lane_factory=map_lane_factory, post=self.inbox.post,
                                              goto_cell=self._goto_cell)
        self._pair_to_draw = None  # an edited pair's meshes, sent once its first result is drawn
        self.results.after_point, self.results.after_sweeps = self._after_point, self.review.key_numbers
        self.gears.start()
        self.inbox.post(self._start)

    @property
    def case(self):
        return self.state.case

    @property
    def settings(self):
        return self.state.settings

    def exempt_uuids(self) -> list[str]:
        """Inputs anyone may use, presenter or not (a download goes to the clicker only)."""
        return [h._impl.uuid for h in self.exports.handles() + [self.controls.reset_view, self.gear_form.download]
                + self.review_panel.exempt()]

    # --- from other threads: each posts to the inbox ---
    def report_input_error(self, reason: str, handle=None) -> None:
        """A refused value (by the guard, a range check, a preset file): shown until the inputs change; at the
        field of ``handle`` (the widget the guard refused a value for) too."""
        self.inbox.post(self.refusals.report_widget, reason, handle)

    def apply_settings(self, settings) -> None:
        """Show and solve saved settings (a restart with --state-file)."""
        self.inbox.post(self._apply_settings, settings)

    def set_presenter_text(self, text: str) -> None:
        self.inbox.post(self.status.set, presenter=text)

    def _user_change(self, kind: str, client) -> None:
        if kind == "reset_view":  # that client's camera only: anyone may
            if self.on_reset_view is not None:
                self.on_reset_view(client)
            return
        if self._allowed(client):
            self.inbox.post(self._apply_change, kind)

    def _user_section(self, action: str, client) -> None:
        if self._allowed(client):
            jobs = self.results.section
            self.inbox.post(jobs.run if action == "run" else jobs.cancel)

    def _user_present(self, client) -> None:
        if self._allowed(client):
            self.inbox.post(lambda: self.presentation.apply(self.presentation.toggle.value))
        else:
            self.inbox.post(self.presentation.snap_back)

    def _user_goto_speed(self, speed, client) -> None:
        if self._allowed(client):
            self.inbox.post(self._goto_speed, speed)

    def _user_pointer(self, client) -> None:
        """The presenter's "Point at Ω" (panels/pointer.py): the diagrams redrawn with the band, no solve. A
        refused change puts every copy back to what is shown."""
        pointer = self.plots.pointer
        if self._allowed(client):
            self.inbox.post(lambda: self.plots.point_at(pointer.read()))
        else:
            self.inbox.post(lambda: pointer.show(self.plots.pointing))

    def _allowed(self, client) -> bool:
        """A viewer without control (the wire guard drops its updates before they get here): put the widgets
        back to the current settings."""
        if self.may_control is None or self.may_control(client):
            return True
        self.inbox.post(self._snap_back)
        return False

    # --- everything below runs on the inbox thread ---
    def _start(self) -> None:
        ready = getattr(self.lanes.point, "ready", None)  # a SolverWorker still compiling: count down on the page
        if ready is not None and not ready.is_set():
            self._warmup = WarmupStatus(lambda text: self.inbox.post(self._show_warmup, text)).start()
        self.results.refresh_info()
        self.refusals.lock_table_widgets()
        self._request_point()
        self._request_sweep()

    def _show_warmup(self, text: str) -> None:
        if self._warmup is not None and not self._warmup.is_done:  # a tick posted before the solver got ready
            self.status.set(ready=text)

    def _warmup_done(self) -> None:
        if self._warmup is not None and not self._warmup.is_done:
            self._warmup.done()

    def _snap_back(self) -> None:
        self.controls.show(self.state.settings, grade=str(self.controls.grade.value))

    def _apply_change(self, kind: str) -> None:
        c, st = self.controls, self.state
        if kind == "preset":
            self._load_preset(str(c.value("preset")))
        elif kind == "case":
            self.refusals.table_keeps_its_values()
            c.grade.value = matching_grade(st.case.pair, c.read_tolerance())
            self._case_changed()
            self.refusals.lock_table_widgets()
        elif kind == "speed":
            st.marker_dirty = True  # the diagrams' speed marker follows once the new point is drawn
            self._request_point()
        elif kind == "grade":
            if c.grade.value != CUSTOM:
                grade = int(str(c.grade.value).rsplit(" ", 1)[1])
                try:
                    tol = iso_tolerance_um(st.case.pair, grade)
                except InputError as err:
                    self.refusals.report(str(err))
                    return
                c.show(st.settings.replace(tolerance_um=tol, **self._kept()), grade=str(c.grade.value))
                self._case_changed()
        elif kind == "new_set":
            c.show(st.settings.replace(seed=new_seed(), **self._kept()), grade=str(c.grade.value))
            self._case_changed()
        elif kind == "sweep":
            self._request_sweep()
        elif kind == "view":
            self.results.draw_point()
        elif kind == "animation":
            self.gears.animate = bool(c.value("animate"))
            self.gears.rate_cycles_per_s = float(c.value("rate"))
            self.gears.magnification = float(c.value("magnify"))

    def _kept(self) -> dict:
        values = {k: self.controls.value(k) for k in _KEPT_ON_REDRAW}
        return {k: bool(v) if BY_KEY[k].widget == "checkbox" else v for k, v in values.items()}

    def _case_changed(self) -> None:
        if self._request_point():
            self._schedule_sweep()

    def _load_preset(self, name: str, *, speed: float | None = None) -> None:
        try:
            base = self.library.load(name)
        except InputError as err:
            self.refusals.report(str(err))
            return
        self._use_case(base, name=name, speed=speed)

    def _use_case(self, base, label: str = "", *, name: str | None = None, speed: float | None = None,
                  settings=None, view: dict | None = None) -> None:
        """A new base case (a preset; an upload: ``label``, its ``view``; reopened ``settings``): 3D gears, solves."""
        st = self.state
        st.base_case = base
        st.settings = settings or settings_from_case(base, st.settings.preset if name is None else name,
                                                     self.controls.value("speed") if speed is None else speed,
                                                     previous=st.settings).replace(**(view or {}))
        self.controls.show(st.settings, grade=matching_grade(base.pair, st.settings.tolerance_um))
        st.case = base
        self.refusals.lock_table_widgets()
        self._pair_to_draw = None
        self.gears.set_pair(base.pair)
        if self.on_pair_changed is not None:
            self.on_pair_changed(base.pair)
        if name is not None or settings is not None:
            self.gear_edit.label = label
        self.gear_edit.preset_loaded()
        st.sweep_runs = []
        self.results.refresh_info()
        self._request_point()
        self._request_sweep()

    def _use_pair(self, base) -> None:
        """An edited gear pair (same operating point and settings): the 3D gears follow, then the solves."""
        drawn = drawn_geometry(self.state.base_case.pair) != drawn_geometry(base.pair)
        self.state.base_case = base
        if drawn:  # new meshes only when the drawn teeth change, and after the plots (_after_point)
            self._pair_to_draw = base.pair
        self._case_changed()
        self.results.refresh_info()

    def _after_point(self) -> None:
        """After a point result is drawn (or its solve failed): the review's views, then a gear pair's new meshes
        (sent before the answer, the browser would apply the plots only after rendering them)."""
        self.review.point_drawn()
        if self._pair_to_draw is not None:
            self.gears.set_pair(self._pair_to_draw)
            self._pair_to_draw = None

    def _goto_speed(self, speed) -> None:
        p = BY_KEY["speed"]
        try:
            v = in_range(PICKER_FIELD, speed, lo=p.lo, hi=p.hi)
        except InputError as err:
            self.refusals.report(str(err), err.field)
            return
        self.controls.set_speed(v)
        self.state.marker_dirty = True
        self._request_point()

    def _goto_cell(self, torque_Nm: float, speed: float) -> None:
        """A cell of the operating map: its torque and speed on the sliders, then solved as any change."""
        self.controls.put("torque_Nm", torque_Nm)
        self.controls.set_speed(speed)
        self.state.marker_dirty = True
        self._apply_change("case")

    def _apply_settings(self, settings) -> None:
        if settings.preset != self.state.settings.preset:
            self._load_preset(settings.preset, speed=settings.speed)
        self.controls.show(settings, grade=matching_grade(self.state.base_case.pair, settings.tolerance_um))
        self.state.settings = settings
        if self._request_point():
            self._request_sweep()

    # --- requests (dashboard/session_requests.py) ---
    def _request_point(self) -> bool:
        return self.requests.point()

    def _request_sweep(self) -> None:
        self.requests.sweep()

    def _schedule_sweep(self) -> None:
        self.requests.schedule_sweep()

    def _settings_applied(self) -> None:
        if self.on_settings is not None:
            try:
                self.on_settings(self.state.settings)
            except Exception as exc:  # a full disk must not stop the lecture
                self.status.set(error=f"could not save the state file: {exc}")

    def _export(self, kind: str, client) -> None:
        """The snapshot is taken here, in order with the state; the file is built and sent on the export thread."""
        st = self.state
        snap = ExportSnapshot(st.case, st.settings, st.point_result, list(st.sweep_runs), self.plots.figures())
        send_export(kind, snap, client, on_error=self.status_error)

    def status_error(self, text: str) -> None:
        """An error to show from another thread."""
        self.inbox.post(self.status.set, error=text)

    def close(self) -> None:
        if self._warmup is not None:
            self._warmup.cancel()
        self.gears.stop()
        self.review.close()
        self.operating_map.close()
        self.saved.close()
        self.requests.cancel_timer()
        self.inbox.close()
