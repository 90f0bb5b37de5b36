"""The plots: time history, phase portrait and spectrum of the point solve (one docked panel), the
amplitude–frequency and bifurcation diagrams of the sweeps (a second one), each with a speed picker.

viser 1.1.1 forwards no plotly click events to Python, so a speed is chosen in the picker under a diagram
(typed, or one of the notable speeds of the sweep) and reported as ``on_goto_speed(speed, client)``.
"""
from __future__ import annotations

import copy
import dataclasses

from .. import contact_view, overlays
from .. import figures as F
from ..figures.phone_fit import with_phone
from ..figures.style import SCREEN, WIDE_PLOT_PX
from ..plain_text import plain_html
from .pointer import PointerControls
from .section import SectionControls

_PLOT_CONFIG = {"displayModeBar": False}
NO_CHOICE = "—"


class PlotsPanel:
    """Args:
        gui: ``server.gui`` or ``client.gui``.
        speed: the initial speed shown in the pickers.
        on_goto_speed: ``on_goto_speed(speed, client)`` for a picker's choice (viser's callback threads).
    """

    def __init__(self, gui, *, speed: float, on_goto_speed, on_section=None, on_pointer=None,
                 sweep_range=(0.5, 2.5)):
        self.on_goto_speed = on_goto_speed
        # the presenter's pointer on the diagrams (panels/pointer.py): drawn over the figures as built
        self.pointer = PointerControls(on_change=on_pointer or (lambda client: None), lo=sweep_range[0],
                                       hi=sweep_range[1])
        self.pointing: float | None = None  # the speed the band is drawn at, None: no band
        self.style = SCREEN  # dashboard/figures/style.py; set_style() redraws in another one
        self._built: dict = {}  # id(handle) -> (handle, its figure as built, unstyled): a style change redraws it
        self.decorate = lambda key, fig: fig  # the design review's units and baseline ghost (session_review.py)
        # one badge line above each plot ("updating…" / what it shows): a fixed line, so nothing moves
        self.badges: dict[str, list] = {"point": [], "sweep": []}
        self.point_panel = point = gui.add_panel()
        with point.add_tab("Time history"):
            self.badges["point"].append(gui.add_html(_badge(True)))
            self.time = gui.add_plotly(F.empty("Time history"), aspect=0.62, config=_PLOT_CONFIG)
            self.readout = gui.add_html(_readout([]))
        with point.add_tab("Phase portrait"):
            self.badges["point"].append(gui.add_html(_badge(True)))
            self.phase = gui.add_plotly(F.empty("Phase portrait"), aspect=0.8, config=_PLOT_CONFIG)
            self.section = SectionControls(gui, on_action=on_section or (lambda action, client: None))
        with point.add_tab("Spectrum"):
            self.badges["point"].append(gui.add_html(_badge(True)))
            self.spectrum = gui.add_plotly(F.empty("Spectrum"), aspect=0.62, config=_PLOT_CONFIG)
        self.point_panel = point  # more tabs are added by the design review
        point.dock_right()
        point.set_width(470)
        self.sweep_panel = sweeps = gui.add_panel()
        with sweeps.add_tab("Amplitude–frequency"):
            self.badges["sweep"].append(gui.add_html(_badge(True)))
            self.af = gui.add_plotly(F.empty("Amplitude–frequency"), aspect=0.62, config=_PLOT_CONFIG)
            self.sweep_note = gui.add_html(_readout([]))
            af_picker = self._speed_picker(gui, speed)
            self.pointer.add(gui)
        with sweeps.add_tab("Bifurcation"):
            self.badges["sweep"].append(gui.add_html(_badge(True)))
            self.bif = gui.add_plotly(F.empty("Bifurcation diagram"), aspect=0.62, config=_PLOT_CONFIG)
            bif_picker = self._speed_picker(gui, speed)
            self.pointer.add(gui)
        self.sweep_panel = sweeps
        sweeps.dock_below(point)
        self.pickers = (af_picker, bif_picker)  # (speed box, Go button, notable speeds) each

    def _speed_picker(self, gui, speed: float) -> tuple:
        num = gui.add_number("Speed from diagram Ω", round(speed, 3), step=0.001,
                             hint="type a speed read off the diagram and press Go: it moves the speed slider")
        go = gui.add_button("Go to this speed")
        notable = gui.add_dropdown("Notable speeds", (NO_CHOICE,), initial_value=NO_CHOICE,
                                   hint="largest amplitude and where the period changes, from the sweep")

        @go.on_click
        def _(event) -> None:
            if event.client is not None:
                self.on_goto_speed(num.value, event.client)

        @notable.on_update
        def _(event) -> None:
            if event.client is None or notable.value == NO_CHOICE:
                return
            try:
                speed = float(str(notable.value).split("Ω = ")[1].split()[0])
            except (IndexError, ValueError):
                return
            self.on_goto_speed(speed, event.client)

        return num, go, notable

    def handles(self) -> list:
        pickers = [h for picker in self.pickers for h in picker]
        return pickers + self.section.handles() + self.pointer.handles()

    # --- drawing (the session's thread) ---
    def set_busy(self, lane: str, busy: bool, text: str = "") -> None:
        """The badges of a lane's plots: "updating…" while its request runs, else ``text`` (what is shown)."""
        content = _badge(busy, text)
        for h in self.badges[lane]:
            if h.content != content:
                h.content = content

    def draw_point(self, resp, *, show_x: bool = False, show_error: bool, show_contact: bool, flush,
                   notes=(), badge: str = "", section=None, teeth=None, then=None) -> None:
        """``badge``: the λ₁ / K line for the phase portrait; ``section``: a dense Poincaré section of this point;
        ``teeth``: (z1, z2) when the whole error spectrum excited it (its sidebands are named); ``then``: run after
        the time history went out, before the phase portrait and the spectrum (the diagrams' marker: the
        amplitude–frequency diagram is on show by default, those two tabs are not)."""
        self.show(self.time, self.decorate("time", F.time_history(resp, show_x=show_x, show_error=show_error,
                                                                   show_contact=show_contact)))
        self.set_point_readout(resp, notes)
        self.set_busy("point", False, f"Ω = {float(resp.speed):.3f}")
        # The time history goes out alone first: the browser redraws every mounted plot of a message window in
        # one go (hidden tabs included), so the others follow in the next window.
        flush()
        if then is not None:
            then()
        self.draw_phase(resp, badge=badge, section=section)
        self.show(self.spectrum, self.decorate("spectrum", F.spectrum(resp, teeth=teeth)))

    def draw_phase(self, resp, *, badge: str = "", section=None) -> None:
        """The phase portrait alone (its badge changes when the point's λ₁ and K arrive after its plots)."""
        phase = F.phase_portrait(resp, badge=badge)
        phase = overlays.section_on_phase(phase, section) if section is not None else phase
        self.show(self.phase, self.decorate("phase", phase))

    def draw_sweeps(self, runs, *, current_speed: float, refining: bool, point=None, point_label: str = "",
                    flush=None) -> None:
        """The diagrams; ``point``: the point solve's Response, drawn at its speed (None: it is of another case).
        ``flush`` sends the amplitude–frequency diagram before the bifurcation diagram is built: the browser
        redraws every mounted plot of a message window in one go (the bifurcation's tab is mounted while hidden),
        so the diagram on show by default does not wait for the other one."""
        if not runs:
            return
        af = overlays.separate_branches(F.amplitude_frequency(runs, current_speed=current_speed, refining=refining))
        if point is not None:
            overlays.point_on_amplitude(af, point, point_label)
        else:
            self.set_sweep_note("")
        self.show(self.af, self.decorate("af", af))
        if flush is not None:
            flush()
        bif = F.bifurcation(runs, current_speed=current_speed, refining=refining)
        if point is not None:
            overlays.point_on_bifurcation(bif, point, point_label)
        self.show(self.bif, self.decorate("bif", bif))

    def show(self, handle, fig) -> None:
        """Draw ``fig`` on ``handle`` (any plot of the page: the design review's tabs too) in the current style."""
        self._built[id(handle)] = (handle, fig)
        self._draw(handle, fig)

    def _draw(self, handle, fig) -> None:
        """The figure as built, with the pointer's band on the diagrams, in the current style."""
        pointed = self.pointing is not None and (handle is self.af or handle is self.bif) and bool(fig.data)
        if pointed:  # on a copy of the layout: the figure as built stays without it
            built, fig = fig, F.Fig()
            fig.data, fig.layout = built.data, copy.deepcopy(built.layout)
            overlays.pointer_on_diagram(fig, self.pointing, self.pointer.lo, self.pointer.hi)
        built = fig
        if not self.style.is_screen:  # the style changes traces too: a deep copy (the layout is a copy when pointed)
            style = self.style
            if handle is self.time or handle is self.phase or handle is self.spectrum:  # the wider panel
                style = dataclasses.replace(style, plot_width_px=max(style.plot_width_px, WIDE_PLOT_PX))
            fig = style.apply(copy.deepcopy(fig))
        handle.figure = with_phone(fig, built, self.style)  # what a phone changes, applied there (panels/phone.py)

    def point_at(self, speed: float | None) -> None:
        """The pointer's band at ``speed`` on both diagrams (None: cleared); the figures as built, no solve."""
        if speed == self.pointing:
            return
        self.pointing = speed
        for handle in (self.af, self.bif):
            if id(handle) in self._built:
                self._draw(handle, self._built[id(handle)][1])

    def plot_handles(self) -> dict:
        """Tab label -> plotly handle, in tab order."""
        return {"Time history": self.time, "Phase portrait": self.phase, "Spectrum": self.spectrum,
                "Amplitude–frequency": self.af, "Bifurcation": self.bif}

    def set_style(self, style) -> None:
        """Draw every plot in ``style`` (dashboard/figures/style.py) from the figures as built."""
        self.style = style
        for handle in self.plot_handles().values():
            if id(handle) not in self._built:  # still the "waiting" placeholder
                self._built[id(handle)] = (handle, handle.figure)
        for handle, fig in self._built.values():
            self._draw(handle, fig)

    def set_point_readout(self, resp, notes=()) -> None:
        """The line under the time history: the point's contact and period, then ``notes``."""
        content = _readout([contact_view.readout(resp, F.period_text(resp)), *notes])
        if self.readout.content != content:
            self.readout.content = content

    def set_sweep_note(self, note: str) -> None:
        content = _readout([note] if note else [])
        if self.sweep_note.content != content:
            self.sweep_note.content = content

    def show_notable(self, runs) -> None:
        options = (NO_CHOICE,) + tuple(f"{label}: Ω = {s:.3f}" for label, s in F.notable_speeds(runs))
        for _, _, notable in self.pickers:
            notable.options = options

    def follow_speed(self, speed: float) -> None:
        """The pickers' speed boxes follow the speed slider, and so does the pointer while it is off (ticked, it
        starts at the speed being solved)."""
        for num, _, _ in self.pickers:
            num.value = round(speed, 3)
        if self.pointing is None:
            self.pointer.place(speed)

    def figures(self) -> list[tuple[str, object]]:
        """(title, figure) of every plot, for the HTML export."""
        return [("Time history", self.time.figure), ("Phase portrait", self.phase.figure),
                ("Spectrum", self.spectrum.figure), ("Amplitude–frequency", self.af.figure),
                ("Bifurcation", self.bif.figure)]


def _badge(busy: bool, text: str = "") -> str:
    if busy:
        return ('<div data-spurdyn-line style="height:1.3em;font-size:0.8em;color:#b36b00">'
                '<b>updating…</b></div>')
    return (f'<div data-spurdyn-line style="height:1.3em;font-size:0.8em;color:#888">'
            f'{plain_html(text) or "&nbsp;"}</div>')


def _readout(lines) -> str:
    """Plain-text lines under a plot; two lines' height always (nothing under it moves)."""
    body = "<br>".join(plain_html(x) for x in lines) or "&nbsp;"
    return f'<div data-spurdyn-line style="min-height:2.6em;font-size:0.85em;line-height:1.3em">{body}</div>'
