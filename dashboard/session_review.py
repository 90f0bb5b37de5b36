"""The design review on a Session (its inbox thread): units, the engineer's numbers, baseline ghosts, key numbers,
Monte Carlo and the review report.

Every figure the plots panel draws passes :meth:`DesignReview.decorate`: the raw (dimensionless) figure is kept
for a later baseline, converted to physical units if the toggle is on (each result with its own scale: a baseline
of another pair has another 2b and ω_n), and the baseline's figure of the same plot is drawn under it in grey.
"""
from __future__ import annotations

import math
import time

# Imported here, when the server starts (one thread): the lanes' reader threads unpickle results holding their
# classes (DynamicFactor, SpeedStatistics), and a first import of one module from two threads at once deadlocked
# (a private sandbox's reader died with importlib's _DeadlockError, its plots then stayed "solving…").
from solver.analysis import dynamic_factor, iso6336_case, iso6336_kv, mc_speed  # noqa: F401
from solver.manufacturing import kchart as _kchart, profiles as _profiles  # noqa: F401  (DrawnProfiles holds them)
from solver import units as solver_units
from solver.validation import InputError, integer

from . import units_view
from .export_gate import GATE
from .engineer_views import EngineerViews
from .baseline import NO_NAME, Snapshot, Variants, bounded_name, comparison_rows, describe
from .figures_engineering import maxima_histogram, monte_carlo_bands, stiffness_ste
from .panels.review_panel import NO_BASELINE
from .params import whole_number
from .worker import OwnLane
from .review_jobs import DAMPING_FORCE, MonteCarloRequest
from .review_report import review_html
from .session_results import PROGRESS_INTERVAL_S

ISO_VALIDITY = ("valid for ε_γ > 1, the pair as one mass-spring system (no shafts, bearings, housing), no "
                "contact loss; sub-critical ignores the resonances near N = 1/2, 1/3; in the main resonance a "
                "design bound")


class DesignReview:
    """Args: state, panel (ReviewPanel), plots, status, gear_label() (how the pair was set), results (ResultViews),
    mc_lane_factory(on_event) -> lane (None: an own solver process, started at the first run), post(fn, *args)
    (the inbox), allowed(client) (the presenter check), status_error(text) (from another thread)."""

    def __init__(self, *, state, panel, plots, status, gear_label, results, mc_lane_factory, post, allowed,
                 status_error):
        self.state, self.panel, self.plots, self.status, self.results = state, panel, plots, status, results
        self._gear_label, self._post, self._allowed, self._status_error = gear_label, post, allowed, status_error
        self._own_mc_lane = OwnLane("montecarlo", cache_entries=4)  # the shared mode's Monte Carlo process
        self._mc_factory = mc_lane_factory or self._own_mc_lane
        self._mc_shown_s = 0.0  # monotonic time of the last progress line sent
        self.variants = Variants()
        self.raw: dict = {}  # plot key -> the last raw figure
        self.iso = None
        self._mc_lane = None
        self._mc_stats = None  # (SpeedStatistics, scale) of the last Monte Carlo
        self.views = EngineerViews(panel=panel, show=plots.show)  # load sharing and K-charts
        plots.decorate = self.decorate

    # --- user actions (viser's callback threads): posted to the inbox ---
    def action(self, kind: str, client) -> None:
        if kind == "report":  # a download for the clicker: anyone may
            self._post(self.report, client)
        elif self._allowed(client):
            act = {"units": self.redraw_all, "grade": self.point_drawn, "pin": self.pin,
                   "baseline": self.choose_baseline, "mc_run": self.mc_run, "mc_cancel": self.mc_cancel}[kind]
            self._post(act)

    def close(self) -> None:
        self._own_mc_lane.close()

    # --- figures ---
    @property
    def units(self) -> bool:
        return bool(self.panel.units.value)

    def _scale(self):
        res = self.state.point_result
        return getattr(res, "scale", None)

    def decorate(self, key: str, fig):
        self.raw[key] = fig
        speed = float(self.state.settings.speed)
        out = units_view.to_physical(key, fig, self._scale(), speed) if self.units else fig
        base = self.variants.current
        if base is not None and key in base.figures:
            ghost = base.figures[key]
            if self.units:
                ghost = units_view.to_physical(key, ghost, base.scale, float(base.settings.speed))
            out = units_view.add_ghost(out, ghost, legend=self.legend())
        return out

    def legend(self) -> str:
        base = self.variants.current
        return f"baseline: {base.name} · now: {self.now_name()}" if base is not None else ""

    def now_name(self) -> str:
        typed = bounded_name(self.panel.variant_name.value, "")
        case = self.state.case
        how = self._gear_label()
        return typed or (describe(case) + (f" ({how})" if how else ""))

    def redraw_all(self) -> None:
        self.results.draw_point()
        self.results.redraw_sweeps()
        self.point_drawn()
        self._draw_mc()

    # --- after each point result (ResultViews.after_point) ---
    def point_drawn(self) -> None:
        st, res = self.state, self.state.point_result
        if res is None:
            return
        stiff = getattr(res, "stiffness", None)
        if stiff is not None and st.point_case is not None:
            fig = stiffness_ste(st.point_case.pair, stiff)
            self.raw["stiffness"] = fig
            out = fig
            base = self.variants.current
            if base is not None and "stiffness" in base.figures:
                out = units_view.add_ghost(fig, base.figures["stiffness"], legend=self.legend())
            self.plots.show(self.panel.stiffness, out)  # in the page's style (presentation mode)
            self.panel.show_lines(self.panel.stiffness_note, [
                f"k_mean {stiff.k_mean * 1e-6:.1f} N/µm · k_pp {stiff.k_pp * 1e-6:.1f} N/µm · STE_pp "
                f"{stiff.ste_pp * 1e6:.2f} µm · ε_α {stiff.contact_ratio:.3f} · shaded: geometric 1- and 2-pair "
                f"zones; dashed: relief starts; the load sharing is under the plot"])
            self.views.draw(st.point_case, res)
        self.iso = self._iso()
        self.panel.show_lines(self.panel.readout, self.engineer_lines())
        self.key_numbers()

    def _iso(self):
        inputs_from_case, iso_kv_at_speed = iso6336_case.inputs_from_case, iso6336_case.iso_kv_at_speed
        res, case = self.state.point_result, self.state.point_case
        if getattr(res, "stiffness", None) is None or res.scale is None:
            return None
        try:
            inputs = inputs_from_case(case, res.stiffness, accuracy_grade=self.grade())
            return iso_kv_at_speed(inputs, float(res.response.speed), res.scale)
        except InputError as err:
            self._iso_error = str(err)
            return None

    def grade(self) -> int:
        return int(str(self.panel.grade.value).split("=")[1])

    def engineer_lines(self) -> list[str]:
        dte_um, mesh_frequency_hz, pinion_rpm = (solver_units.dte_um, solver_units.mesh_frequency_hz,
                                                 solver_units.pinion_rpm)
        res = self.state.point_result
        lines = []
        speed = float(res.response.speed)
        if res.scale is not None:
            lines.append(f"Ω = {speed:.3f}: n₁ = {float(pinion_rpm(speed, res.scale)):.0f} rpm, f_mesh = "
                         f"{float(mesh_frequency_hz(speed, res.scale)):.0f} Hz, max DTE = "
                         f"{float(dte_um(res.response.max, res.scale)):.1f} µm (2b = {res.scale.backlash_m * 1e6:.1f} µm)")
        dyn = getattr(res, "dynamic", None)
        if dyn is not None and math.isfinite(dyn.k_v):
            force = f"; max mesh force {dyn.max_force_N / 1e3:.2f} kN, static T₁/r_b1 = {dyn.static_force_N / 1e3:.2f} kN" \
                if dyn.static_force_N else ""
            lines.append(f"K_v = {dyn.k_v:.3f} (spurdyn: max dynamic mesh force / static force, Eq. 1, damping "
                         f"force {DAMPING_FORCE.replace('_', ' ')}){force}")
        else:
            lines.append("K_v: " + (getattr(res, "dynamic_note", "") or "not available"))
        if self.iso is not None:
            i = self.iso
            lines.append(f"ISO 6336-1:2006 method B, grade {self.grade()}: K_v = {i.k_v:.3f} ({i.range}, N = "
                         f"n₁/n_E1 = {i.resonance_ratio:.3f}, N_S = {i.subcritical_limit:.3f}); {ISO_VALIDITY}")
        elif getattr(self, "_iso_error", ""):
            lines.append(f"ISO 6336-1 method B: not computed ({self._iso_error})")
        return lines

    # --- baseline and variants ---
    def snapshot(self, name: str) -> Snapshot:
        st, res = self.state, self.state.point_result
        return Snapshot(name=name, case=st.point_case or st.case, settings=st.settings,
                        scale=getattr(res, "scale", None), stiffness=getattr(res, "stiffness", None),
                        dynamic=getattr(res, "dynamic", None), iso=self.iso,
                        sweep_runs=list(self.results.matching_runs()), figures=dict(self.raw))

    def pin(self) -> None:
        if self.state.point_result is None:
            self.status.set(warning="nothing to pin yet: the first result is still being solved")
            return
        name = self.variants.add(self.snapshot(self.now_name() or NO_NAME))
        self.variants.baseline = name
        self.panel.baseline.options = (NO_BASELINE, *self.variants.names())
        self.panel.baseline.value = name
        self.panel.variant_name.value = ""
        self.redraw_all()

    def choose_baseline(self) -> None:
        value = str(self.panel.baseline.value)
        self.variants.baseline = value if value in self.variants.names() else None
        self.redraw_all()

    def key_numbers(self) -> None:
        if self.state.point_result is None:
            return
        rows = comparison_rows(self.variants.current, self.snapshot(self.now_name()))
        self.panel.show_key_numbers(rows, self.legend() or "no baseline pinned: press Pin as baseline")

    # --- Monte Carlo (its own lane: a heavy job never waits behind, or cancels, the sweeps) ---
    def mc_run(self) -> None:
        st, p = self.state, self.panel
        try:
            n = integer("Realisations N", whole_number(p.mc_n.value), lo=2, hi=500)
            points = integer("Monte Carlo speeds", whole_number(p.mc_points.value), lo=8, hi=200)
        except InputError as err:
            self.panel.show_lines(p.mc_status, [f"refused: {err}"])
            return
        case = st.case
        if case.tolerance is None:
            self.panel.show_lines(p.mc_status, ["refused: Monte Carlo draws the errors from the tolerance; this case "
                                                "has none (choose 'generated from tolerance (seed)')"])
            return
        if self._mc_lane is None:
            self._mc_lane = self._mc_factory(lambda ev: self._post(self._mc_event, ev))
        s = st.settings
        req = MonteCarloRequest(case, n, int(s.seed), float(s.sweep_start), float(s.sweep_stop), points)
        self._mc_lane.submit("dashboard.review_jobs:monte_carlo", req, key=("mc", req))
        self._mc_case = case
        self.panel.show_lines(p.mc_status, [f"Monte Carlo: queued, N = {n}, {points} speeds × 2 directions"])

    def mc_cancel(self) -> None:
        if self._mc_lane is not None:
            self._mc_lane.cancel()
        self.panel.show_lines(self.panel.mc_status, ["Monte Carlo: cancelled"])

    def _mc_event(self, ev) -> None:
        if ev.stale and ev.kind != "restarted":
            return
        show = lambda text: self.panel.show_lines(self.panel.mc_status, [text])  # noqa: E731
        if ev.kind == "progress":
            now = time.monotonic()
            if now - self._mc_shown_s < PROGRESS_INTERVAL_S:  # thousands of ticks: at most 4 reach the browser a second
                return
            self._mc_shown_s = now
            show(f"Monte Carlo: {100.0 * ev.done / max(ev.total, 1):.0f} % ({ev.done} of {ev.total} speed solves)")
        elif ev.kind == "result":
            self._mc_stats = ev.result
            self._draw_mc()
            show(f"Monte Carlo: done in {ev.seconds:.1f} s, N = {ev.result.realizations}"
                 + (" (a remembered result)" if ev.cached else ""))
        elif ev.kind == "cancelled":
            show("Monte Carlo: cancelled")
        elif ev.kind in ("error", "restarted"):
            show(f"Monte Carlo failed: {ev.message.splitlines()[0] if ev.message else ev.kind}")

    def _draw_mc(self) -> None:
        if self._mc_stats is None:
            return
        self.plots.show(self.panel.mc, self.decorate("mc", monte_carlo_bands(self._mc_stats)))
        self.plots.show(self.panel.mc_maxima, maxima_histogram(self._mc_stats))

    # --- the report ---
    def report(self, client) -> None:
        base = self.variants.current
        now = self.snapshot(self.now_name())
        figures = [(title, fig) for title, fig in self.plots.figures()]
        figures.append(("Stiffness / STE", self.panel.stiffness.figure))
        figures += self.views.figures()
        if self._mc_stats is not None:
            figures += [("Monte Carlo", self.panel.mc.figure),
                        ("Distribution of the maxima", self.panel.mc_maxima.figure)]
        notes = str(self.panel.notes.value or "")
        rows, legend, name = comparison_rows(base, now), self.legend(), self.state.case.name

        def send():  # on the export thread, at most one per client (dashboard/export_gate.py)
            try:
                content = review_html(now=now, baseline=base, figures=figures, rows=rows, notes=notes,
                                      legend=legend).encode()
            except Exception as exc:  # a report must never take the server down
                self._status_error(f"review report failed: {exc}")
                return
            client.send_file_download(f"{name}-review.html", content, save_immediately=True)

        GATE.submit(client.client_id, client, send)
