"""Page-wide fixes viser 1.1.1 has no option for: the browser tab's title, and arrow keys on a focused slider.

viser's camera listens to keydown on ``document`` (WASD/QE and the arrow keys) and skips only real form elements,
so an arrow key on a focused slider thumb (a ``div role=slider``) moved the slider *and* rotated the 3D camera.
A listener on ``document.body`` runs after the page's React handlers (the slider has moved) and before the
document's: it stops the camera keys there unless the canvas or the page itself has the focus.

viser inserts ``add_html`` content with innerHTML, which does not run ``<script>`` elements; an image that fails
to load runs its ``onerror`` handler, once per page load (guarded), on every client of this GUI. The code is a
constant of this module: nothing from a client or a file goes into it.
"""
from __future__ import annotations

import html

TITLE = "spurdyn"
_JS = (
    "if(!window.__spurdynPage){window.__spurdynPage=1;"
    f"document.title='{TITLE}';"
    "new MutationObserver(function(){if(document.title!=='" + TITLE + "')document.title='" + TITLE + "';})"
    ".observe(document.querySelector('title')||document.head,{childList:true,subtree:true,characterData:true});"
    "var K=new Set(['KeyW','KeyA','KeyS','KeyD','KeyQ','KeyE','ArrowUp','ArrowDown','ArrowLeft','ArrowRight']);"
    "document.body.addEventListener('keydown',function(e){var t=e.target;"
    "if(K.has(e.code)&&t!==document.body&&!(t instanceof HTMLCanvasElement))e.stopPropagation();});}"
)


def add_page_fixes(gui):
    """The hidden element that applies them (returns its handle)."""
    return gui.add_html(f'<img alt="" src="data:," style="display:none" onerror="{html.escape(_JS, quote=True)}">')
