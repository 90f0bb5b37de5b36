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
* the status block as tall as its text: at 14 px its four lines wrap to five on 390 px, and the desktop's fixed
  height (status.py: nothing under it moves) cut the last one to a scroll inside (83 of 101 px shown);
* a constant script opens each plot section once (viser starts them collapsed on a phone; the reader may close
  one again);
* the same script draws each figure with the changes it carries for a phone (``layout.meta.spurdynPhone``, built
  by dashboard/figures/phone_fit.py: every client gets the same figure, so what a phone draws differently travels
  in it): it wraps ``Plotly.react`` and gives viser's call the phone's layout, so plotly draws it once (it drew
  viser's figure, then a ``Plotly.relayout`` of the changes, then one of the height: 3 draws of the time history
  per figure on a phone's CPU). They are: the time history's contact strip 45 px tall with its
  three labels (drive / free / back) at 12.5 px (13 px in presentation mode), the time axis under it, the z̄ plot
  ≥ 130 px above (the strip was ~17 px with 8 px labels: three readable labels overlap in it); in presentation
  mode text capped at 12–14 px and every plot area ≥ 150 px tall (its 16–20 px text, sized for the back of a
  lecture hall, left the time history a 36 px plot area and cut its title at 390 px; a phone at 35 cm shows 14 px
  at about twice the angle of 18 px projected: phone_fit.py's docstring). The height and the strip's domains
  need the plot area plotly leaves between its margins: the script takes the margins of the plot's last draw
  (the layout's before the first), and corrects with a relayout after a draw that came out otherwise;
* a window crossing ``PHONE_MAX_PX`` (a phone turned) draws each plot again from the figure viser gave, with or
  without the changes, unless viser has (it draws again for a new width, and mounts its panel anew across its own
  576 px breakpoint); within half a second, with no new figure from the server.

Constant code: nothing from a client goes into it (the figure's meta is built by the server: numbers and layout
keys). It runs as a viser message right after plotly.js (before any plot) and again, as a no-op, from the page's
HTML. Assumption: viser 1.1.1's mobile DOM (the sheet is the ``mantine-Paper-root`` whose child holds
``mantine-ScrollArea-root``; the plot sections are ``mantine-Tabs-root`` elements in the sheet's column, each a
``role=button`` header with ``aria-expanded`` and a body), and viser's plotly component calling the global
``Plotly.react`` with a new shallow copy of its parsed figure's layout (its nested objects kept for the next
draw: the script copies what it changes); browser tests check a plot is in the first screen, the time history
readable in both modes, one draw per figure, the status whole and the fit following a rotation.
"""
from __future__ import annotations

import html

from .status import HEIGHT_EM as STATUS_EM

PHONE_MAX_PX = 600
# at 62, the status shown whole (5 lines of 1.45 em) put the time history's foot 8 px under it; at 64 the line
# under the time history (two lines at 14 px, to 568 px at 390x844) was cut by the sheet's foot at 540 px
SHEET_VH = 69
LINE_INSET_PX = 9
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
    # the lines over and under the plots in from the screen's edge as the status block is (they sat at x = 0)
    f"[data-spurdyn-line]{{padding:0 {LINE_INSET_PX}px!important;box-sizing:border-box}}"
    # the status block as tall as its text (at 14 px its four lines wrap to five or more on 390 px: the desktop's
    # fixed height cut them to a scroll inside); a long word (a file name) breaks rather than widening the page
    f"[data-spurdyn-status]{{height:auto!important;min-height:{STATUS_EM}em;overflow:visible!important;"
    "overflow-wrap:anywhere;line-height:1.3em!important}"
    "[data-spurdyn-status] span{font-size:1em!important}"
    f".js-plotly-plot g:is(.xtick, .ytick) text:is({_SMALL_FONTS}){{font-size:{TICK_PX}px!important}}"
    "}"
)
_JS = (
    "if(!window.__spurdynPhone){window.__spurdynPhone=1;var opened=new WeakSet(),hooked=0;"
    f"var q=window.matchMedia('(max-width: {PHONE_MAX_PX}px)');"
    # copy-on-write: viser keeps the parsed figure for its next draw (a new width), so nothing in it is changed
    "var put=function(o,key,v){var ks=key.replace(/\\[(\\d+)\\]/g,'.$1').split('.');"
    "for(var i=0;i<ks.length-1;i++){var c=o[ks[i]];o=o[ks[i]]=Array.isArray(c)?c.slice():Object.assign({},c);}"
    "o[ks[i]]=v;};"
    # the phone's layout (figures/phone_fit.py, in layout.meta) from the one viser draws: the relayout updates,
    # the height and the contact strip's domains from the plot area the margins leave (as plotly drew this plot
    # last, else the layout's margins): plotly draws the figure once
    "var phone=function(p,L){var m=L.meta&&L.meta.spurdynPhone;if(!m)return L;L=Object.assign({},L);"
    "for(var k in m.relayout||{})put(L,k,m.relayout[k]);var g=L.margin||{};"
    "var h=L.height-(p.__spurdynMargin||(g.t!=null?g.t:100)+(g.b!=null?g.b:80));"
    "if(m.plot_px&&h<m.plot_px-2){L.height=Math.ceil(L.height+m.plot_px-h);h=m.plot_px;}"
    "if(m.strip_px&&L.yaxis2){put(L,'yaxis2.domain',[0,m.strip_px/h]);"
    "put(L,'yaxis.domain',[Math.min(0.9,(m.strip_px+m.gap_px)/h),1]);}return L;};"
    # every Plotly.react of a plot in the sheet (viser's: a new figure or a new width) draws the phone's layout on a
    # phone; the figure as viser gave it is kept, to draw again when the window crosses the breakpoint without a
    # redraw by viser (it redraws for a new width), or when the hook came after viser's first draw
    "var wants=function(p){return q.matches&&!!p.closest('.mantine-ScrollArea-root');};"
    "var hook=function(){if(hooked||!window.Plotly)return;hooked=1;var react=Plotly.react;"
    "Plotly.react=function(p,d,L,c){if(p&&p.closest&&L){p.__spurdynArgs=[d,L,c];p.__spurdynDrawn=wants(p);"
    "if(p.__spurdynDrawn)L=phone(p,L);}var out=react.call(this,p,d,L,c);"
    "if(p&&p.on&&!p.__spurdynPhone){p.__spurdynPhone=1;p.on('plotly_afterplot',function(){fit(p);});}"
    "return out;};};hook();"
    "setInterval(function(){hook();document.querySelectorAll('.js-plotly-plot').forEach(function(p){"
    "if(!p.__spurdynArgs&&p.layout)p.__spurdynArgs=[p.data,p.layout,p._context];var a=p.__spurdynArgs;"
    "if(a&&!!p.__spurdynDrawn!==wants(p))Plotly.react(p,a[0],a[1],a[2]);});"
    "if(!q.matches)return;"
    "document.querySelectorAll('.mantine-ScrollArea-root .mantine-Tabs-root').forEach(function(t){"
    "if(opened.has(t))return;var b=t.querySelector('[role=button][aria-expanded]');if(!b)return;opened.add(t);"
    "if(b.getAttribute('aria-expanded')==='false'){b.click();"
    "setTimeout(function(){if(b.getAttribute('aria-expanded')!=='true')opened.delete(t);},400);}});},500);"
    # after a draw: the margins plotly took (for the next figure), and a correction when they differed from the
    # estimate (a relayout: one more draw; the call after it finds nothing to change): the height viser gave, or
    # more until the plot area is plot_px tall (lowered too: the figure's height does not depend on its history)
    "var fit=function(p){var L=p.layout,f=p._fullLayout;if(!L||!f||!f._size)return;"
    "p.__spurdynMargin=f.height-f._size.h;var m=L.meta&&L.meta.spurdynPhone;"
    "if(!m||!q.matches||p.offsetParent===null)return;var h=f._size.h,u={},n=0;"
    "if(m.plot_px){var a=p.__spurdynArgs,want=Math.max(a&&a[1].height||0,Math.ceil(f.height+m.plot_px-h));"
    "if(Math.abs(want-f.height)>2){u.height=want;h+=want-f.height;n++;}}"
    "if(m.strip_px&&f.yaxis2){var lo=m.strip_px/h;if(Math.abs(f.yaxis2.domain[1]-lo)>0.004){"
    "u['yaxis2.domain']=[0,lo];u['yaxis.domain']=[Math.min(0.9,lo+m.gap_px/h),1];n++;}}"
    "if(n)Plotly.relayout(p,u);};}"
)


def add_phone_layout(gui):
    """The rule and the script (returns the handle). On viser, the script also runs as a message right away, before
    any plot (the image's onerror runs it only once the page has drawn the HTML, after viser's first Plotly.react
    calls: each such draw was drawn again, 2 more draws a plot); it runs once either way."""
    if hasattr(gui, "_websock_interface"):
        from viser import _messages

        gui._websock_interface.queue_message(_messages.RunJavascriptMessage(source=_JS))
    return gui.add_html(f"<style>{_CSS}</style>"
                        f'<img alt="" src="data:," style="display:none" onerror="{html.escape(_JS, quote=True)}">')
