"""The phone layout (a window at most ``PHONE_MAX_PX`` wide, e.g. 390×844): stacked and view-only, the plots first,
the 3D view below.

viser 1.1.1 shows a narrow window as one floating sheet over the 3D canvas: the control panel's widgets, then the
docked plot panels as collapsed sections at its end (≈ 1500 px down), the controls covering the gears. It has no
option for another arrangement, so a page rule (a CSS media query: desktop windows are untouched) rearranges
viser's own elements, found by structure, not by its generated class names:

* the sheet (the floating Paper holding the scroll area) spans the top ``SHEET_VH`` of the window, the 3D canvas
  the rest below it;
* in the sheet, the column that holds the controls and the plot sections shows the status block and the sections
  only (view-only: a phone in a lecture watches; the controls stay on the presenter's machine), then the plots;
* text readable at arm's length on a 390 px screen: the status block and the lines above and under the plots
  (``data-spurdyn-status`` / ``data-spurdyn-line``, set by panels/status.py and panels/plots.py) at
  ``TEXT_PX``, and a plot's tick labels at least ``TICK_PX`` (the screen style draws them at 8–11 px; CSS over
  plotly's inline size, so only the sizes below it are named). plotly places the labels for its own size; 1–4 px
  more fits the margins it left (looked at 390×844);
* a constant script opens each plot section once (viser starts them collapsed on a phone; the reader may close
  one again);
* the same script applies the changes a figure carries for a phone (``layout.meta.spurdynPhone``, built by
  dashboard/figures/phone_fit.py: every client gets the same figure, so what a phone draws differently travels in
  it): ``Plotly.relayout`` once per figure viser draws, then the plot's height and the contact strip's domains
  from the plot area plotly measured. They are: the time history's contact strip 45 px tall with its three labels
  (drive / free / back) at 12.5 px (13 px in presentation mode), the time axis under it, the z̄ plot ≥ 130 px
  above (the strip was ~17 px with 8 px labels: three readable labels overlap in it); in presentation mode text
  capped at 12–14 px and every plot area ≥ 150 px tall (its 16–20 px text, sized for the back of a lecture hall,
  left the time history a 36 px plot area and cut its title at 390 px; a phone at 35 cm shows 14 px at about twice
  the angle of 18 px projected: phone_fit.py's docstring). A phone turned to a window wider than ``PHONE_MAX_PX``
  keeps a relayout until the next figure arrives.

Constant code: nothing from a client goes into it (the figure's meta is built by the server: numbers and layout
keys). Assumption: viser 1.1.1's mobile DOM (the sheet is the ``mantine-Paper-root`` whose child holds
``mantine-ScrollArea-root``; the plot sections are ``mantine-Tabs-root`` elements in the sheet's column, each a
``role=button`` header with ``aria-expanded`` and a body), and viser's plotly component drawing with
``Plotly.react`` and a new layout object per draw (how the script tells a new figure from its own relayout);
browser tests check a plot is in the first screen and the time history readable in both modes.
"""
from __future__ import annotations

import html

PHONE_MAX_PX = 600
SHEET_VH = 62
TEXT_PX, TICK_PX = 14, 12.5
_SMALL_FONTS = ", ".join(f'[style*="font-size: {n}"]' for n in (7, 8, 9, 10, 11))  # 7…11.x px (not 1x px)

_SHEET = "div.mantine-Paper-root:has(> div > .mantine-ScrollArea-root)"
_COLUMN = f"{_SHEET} div:has(> div > .mantine-Tabs-root)"  # the controls' grid and the plot sections' block
_CSS = (
    f"@media (max-width: {PHONE_MAX_PX}px) {{"
    f"{_SHEET}{{position:fixed!important;left:0!important;top:0!important;right:0!important;"
    f"width:100vw!important;max-width:100vw!important;height:{SHEET_VH}vh!important;max-height:{SHEET_VH}vh!important;"
    "transform:none!important;border-radius:0!important;z-index:10}"
    # viser's column is 20 em; the scroll area's content grows with what it holds, so the window's width, not 100 %
    f"{_SHEET} .mantine-ScrollArea-content > div{{width:calc(100vw - 12px)!important}}"
    f"div:has(> canvas):not(.mantine-Paper-root *){{position:fixed!important;left:0!important;"
    f"top:{SHEET_VH}vh!important;width:100vw!important;"
    f"height:{100 - SHEET_VH}vh!important}}"
    f"{_COLUMN} > *:not(:has(> .mantine-Tabs-root)):not(:has([data-spurdyn-status])){{display:none!important}}"
    # in the controls' block: the status only
    f"div:has(> div > [data-spurdyn-status]) > *:not(:has(> [data-spurdyn-status])){{display:none!important}}"
    f"[data-spurdyn-status], [data-spurdyn-line]{{font-size:{TEXT_PX}px!important}}"
    "[data-spurdyn-status] span{font-size:1em!important}"
    f".js-plotly-plot g:is(.xtick, .ytick) text:is({_SMALL_FONTS}){{font-size:{TICK_PX}px!important}}"
    "}"
)
_JS = (
    "if(!window.__spurdynPhone){window.__spurdynPhone=1;var opened=new WeakSet();"
    f"var q=window.matchMedia('(max-width: {PHONE_MAX_PX}px)');"
    "setInterval(function(){if(!q.matches)return;"
    "document.querySelectorAll('.mantine-ScrollArea-root .mantine-Tabs-root').forEach(function(t){"
    "if(opened.has(t))return;var b=t.querySelector('[role=button][aria-expanded]');if(!b)return;opened.add(t);"
    "if(b.getAttribute('aria-expanded')==='false'){b.click();"
    "setTimeout(function(){if(b.getAttribute('aria-expanded')!=='true')opened.delete(t);},400);}});"
    "document.querySelectorAll('.mantine-ScrollArea-root .js-plotly-plot').forEach(function(p){"
    "if(!p.__spurdynPhone&&p.on){p.__spurdynPhone=1;p.on('plotly_afterplot',function(){fit(p);});}fit(p);});},500);"
    # a figure's phone changes (figures/phone_fit.py, in layout.meta): once per figure viser draws (its
    # Plotly.react gives the plot a new layout object), then the height and the contact strip's domains from the
    # plot area plotly measured; each relayout draws again, and the next call finds nothing left to change
    "var fit=function(p){var L=p.layout,f=p._fullLayout;if(!q.matches||!window.Plotly||!L||!f||!f._size"
    "||p.offsetParent===null)return;var m=L.meta&&L.meta.spurdynPhone;if(!m)return;"
    "if(p.__spurdynLayout!==L){p.__spurdynLayout=L;if(m.relayout){Plotly.relayout(p,m.relayout);return;}}"
    "var h=f._size.h,u={},n=0;if(m.plot_px&&h<m.plot_px-2){u.height=Math.ceil(f.height+m.plot_px-h);h=m.plot_px;n++;}"
    "if(m.strip_px&&f.yaxis2){var lo=m.strip_px/h;if(Math.abs(f.yaxis2.domain[1]-lo)>0.004){"
    "u['yaxis2.domain']=[0,lo];u['yaxis.domain']=[Math.min(0.9,lo+m.gap_px/h),1];n++;}}"
    "if(n)Plotly.relayout(p,u);};}"
)


def add_phone_layout(gui):
    """The rule and the script (returns the handle)."""
    return gui.add_html(f"<style>{_CSS}</style>"
                        f'<img alt="" src="data:," style="display:none" onerror="{html.escape(_JS, quote=True)}">')
