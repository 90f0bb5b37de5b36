"""Presentation mode: the dashboard for a projector (the "Presentation mode" toggle, ``run_dashboard.py --present``).

What it changes, all from here:
* the figures' style (:data:`dashboard.figures.style.PRESENT`: text ×1.64, lines ≥ 2.5 px, markers ≥ 7 px,
  Okabe–Ito colours without yellow), every plot redrawn from its figure as built;
* the layout (:class:`Layout`): a narrower control panel, a wider plot column, flatter plots, so at 1280×720 the
  time history, the amplitude–frequency diagram with its speed picker and the gears are all on screen;
* the expanded plot: viser opens a plot in a Mantine modal of 780 px with the figure's own fonts; a page script
  makes that modal and its plot fill the window (the figure's fonts are already the large ones), in both modes;
* the panels' widths: in vw, capped by vh (:data:`SCALE_HTML`), so a larger window gets larger plots.

In the shared mode the toggle is one of the shared inputs (the presenter's choice, protected like the others).
"""
from __future__ import annotations

import html
from dataclasses import dataclass

from .figures.style import PRESENT, SCREEN
from .panels.phone import PHONE_MAX_PX

LABEL = "Presentation mode"


@dataclass(frozen=True)
class Layout:
    """Panel widths (px; viser docks panels at a fixed width) and plot aspects (height / width, as viser's
    plotly handle takes them).

    The screen layout: controls on the left (360 px), the point plots over the diagrams on the right (470 px).
    The presentation layout (designed at 1280×720, scaled with the window by :data:`SCALE_HTML`): the controls
    over the point plots on the left, the diagrams alone on the right with the whole height for the diagram, its
    speed picker and the pointer, the 3D view between them (at 1280×720: 474 + 434 px docked, 372 px of 3D; the
    pixel widths here are what a browser without CSS ``:has()`` keeps). Two panels stacked in one column share
    its height (viser gives them equal split weights; the user can drag the divider)."""

    present: bool
    left_px: int
    right_px: int
    aspects: dict  # tab label -> aspect


SCREEN_LAYOUT = Layout(False, 360, 470, {"Time history": 0.62, "Phase portrait": 0.8, "Spectrum": 0.62,
                                         "Amplitude–frequency": 0.62, "Bifurcation": 0.62})
PRESENT_LAYOUT = Layout(True, 420, 430, {"Time history": 0.56, "Phase portrait": 0.56, "Spectrum": 0.56,
                                         "Amplitude–frequency": 0.95, "Bifurcation": 0.95})

# viser's "expand plot" modal (Mantine size xl, 780 px; the plot in it keeps the panel's aspect, height = width ×
# aspect) made to fill the window: the modal 96 % of the window's width, and the plot in it as tall as the modal's
# own height limit (Mantine: the window less its margins) leaves under its top (plotly's relayout of the height; viser's Plotly.react on each new figure sets the
# panel's aspect again, so the height is put back after every draw, on plotly_afterplot, and checked every
# 300 ms). The fonts are the figure's own (presentation mode's large ones). Constant code: nothing from a client.
_EXPAND_JS = ("if(!window.__spurdynExpand){window.__spurdynExpand=1;var fit=function(m){"
              "var p=m.querySelector('.js-plotly-plot');if(!p||!p._fullLayout||!window.Plotly)return;"
              "var w=Math.floor(0.96*innerWidth);"
              "if(Math.abs(parseFloat(m.style.flexBasis||0)-w)>2){m.style.flex='0 0 '+w+'px';m.style.maxWidth='none';}"
              "if(!p.__spurdynFit){p.__spurdynFit=1;p.on('plotly_afterplot',function(){fit(m);});}"
              "var r=m.getBoundingClientRect(),most=parseFloat(getComputedStyle(m).maxHeight)||innerHeight-r.top;"
              "var h=Math.floor(r.top+most-p.getBoundingClientRect().top-22);"
              "if(h>200&&Math.abs(p._fullLayout.height-h)>2)Plotly.relayout(p,{height:h});};"
              "setInterval(function(){document.querySelectorAll('.mantine-Modal-content').forEach(fit);},300);}")
EXPAND_HTML = f'<img alt="" src="data:," style="display:none" onerror="{html.escape(_EXPAND_JS, quote=True)}">'

# The panels scale with the window (presentation mode, windows wider than the phone layout's). viser docks a
# panel at a width in pixels (set_width), written inline on its dock region, the region's column box and the
# canvas inset; a stylesheet rule marked !important wins over an inline style, so these rules give the two docked
# regions a width in vw (the canvas between them follows: its inset is the same variables; viser's plotly
# component re-renders a plot when its box changes width). Hooks are viser 1.1.1's own data attributes
# (data-dock-root, data-dock-region), not its generated class names. The width is capped by the window's height
# too (vh), so a wide, short window does not get plots taller than it. At 1280×720 the result is the pixel
# layout of before (474 + 434 px, the 3D view 372 px between). A user cannot drag these widths while the rule holds.
LEFT_VW, LEFT_VH = 37.0, 65.8  # the controls over the point plots
RIGHT_VW, RIGHT_VH = 34.0, 60.4  # the diagrams with their speed picker and pointer
MIN_PX, MAX_PX = 360, 1100
_ROOT, _REGION = "[data-dock-root]", "[data-dock-root] > [data-dock-region={edge}]"
_SCALE_CSS = (
    f"@media (min-width: {PHONE_MAX_PX + 1}px) {{"
    f":root{{--spurdyn-left:clamp({MIN_PX}px, min({LEFT_VW}vw, {LEFT_VH}vh), {MAX_PX}px);"
    f"--spurdyn-right:clamp({MIN_PX}px, min({RIGHT_VW}vw, {RIGHT_VH}vh), {MAX_PX}px)}}"
    + "".join(
        f"{_REGION.format(edge=edge)}, {_ROOT} > div:has(+ [data-dock-region={edge}])"
        f"{{width:var(--spurdyn-{edge})!important}}"
        f"{_REGION.format(edge=edge)} > div > div[style*='flex-shrink: 0']{{width:100%!important}}"
        for edge in ("left", "right"))
    + f"{_ROOT} > div:first-child{{left:var(--spurdyn-left)!important;right:var(--spurdyn-right)!important}}"
    "}")
SCALE_HTML = f"<style>{_SCALE_CSS}</style>"


class Presentation:
    """The toggle and what it switches.

    Args:
        gui: ``server.gui`` or ``client.gui``; ``plots``: the :class:`~dashboard.panels.plots.PlotsPanel`.
        on: start in presentation mode.
        on_toggle: ``on_toggle(client)`` for a user's click (viser's callback thread); the session checks the
            presenter and then calls :meth:`apply` on its own thread.
    """

    def __init__(self, gui, plots, *, on: bool, on_toggle):
        self.gui, self.plots = gui, plots
        self.toggle = gui.add_checkbox(LABEL, on, hint="large text, thick lines, colour-blind-safe colours, "
                                                        "a layout for a 1280×720 projector")
        self._expand = gui.add_html(EXPAND_HTML)
        self._scale = gui.add_html("")  # the panels' widths in vw while presentation mode is on
        self.on = False  # the panels start in the screen layout (app.py, PlotsPanel)
        self.apply(on)

        @self.toggle.on_update
        def _(event) -> None:
            if event.client is not None:
                on_toggle(event.client)

    def apply(self, on: bool) -> None:
        on = bool(on)
        if on == self.on:
            return
        self.on = on
        if self.toggle.value != on:
            self.toggle.value = on
        layout = PRESENT_LAYOUT if on else SCREEN_LAYOUT
        for label, handle in self.plots.plot_handles().items():
            handle.aspect = layout.aspects[label]
        self.plots.set_style(PRESENT if on else SCREEN)
        self.place(layout)
        self._scale.content = SCALE_HTML if on else ""

    def place(self, layout: Layout) -> None:
        main, point, sweeps = self.gui.main_panel, self.plots.point_panel, self.plots.sweep_panel
        if layout.present:
            main.dock_left()
            main.set_width(layout.left_px)
            point.dock_below(main)
            sweeps.dock_right()
            sweeps.set_width(layout.right_px)
        else:
            main.dock_left()
            main.set_width(layout.left_px)
            # the point plots join the diagrams' column (split above them), no new column: docked to the right
            # edge first, they made a second right column that the diagrams then left, and the region came back
            # at viser's 300 px default instead of 470 (the client sizes the region per panel, in its own order)
            point.dock_above(sweeps)
            point.set_width(layout.right_px)

    def snap_back(self) -> None:
        """A refused click (a viewer): the box shows the current mode again."""
        self.toggle.value = self.on
