"""The 3D view's cheap mode for a browser that renders WebGL in software (SwiftShader, llvmpipe, …).

The server cannot see a browser's renderer, so a constant page script (installed through a hidden image's
``onerror``, as in dashboard/panels/page.py) reads it (``WEBGL_debug_renderer_info``) and reports it into a
hidden per-client text input (as dashboard/classroom/follow.py does): ``"r1|<renderer>|<hooked>|<cheap>|<fps>"``.
The wire firewall admits that input's value only if :func:`parse_report` accepts it, field by field (a report
is data: bounded, printable, never markup). The server decides (:class:`RenderModes`): a software renderer gets
the cheap mode unless its user turned it off, and sends that browser alone the command (another hidden image).

What the cheap mode changes, all inside that one browser (a GPU presenter in the shared mode is not slowed):

* a GUI message (a plot, the status line) is applied on arrival: viser 1.1.1's client otherwise applies any
  message queued behind a scene message at the next 3D frame, and with software WebGL the next frame waits for
  the one being rasterised (0.1-0.7 s here). viser itself drains its queue this way while the page is hidden;
* fewer 3D frames: viser's requests for a frame become at most ``CHEAP_FPS`` single frames a second (viser's
  own request draws for 250 ms after it; the last pose is always drawn). Skipping the renderer's draws instead
  was measured slower: viser's frame loop kept spinning, and headless Chromium's software compositor with it;
* at a lower resolution (viser's own ``fixedDpr`` setting, ``CHEAP_DPR``; its adaptive resolution otherwise);
* no 3D frame while an answer is on its way (the quiet spells, ``QUIET_*_MS``): from the user's input on the page,
  and while GUI messages keep arriving (the presenter's change reaching a viewer: the status, then the plots).
  Measured in a Chrome trace (headless, software compositing): each 3D frame blocks the page's main thread
  250-300 ms at the next commit, which reads the WebGL canvas back (``GLES2::ReadPixels`` waiting for
  SwiftShader), so a frame asked for by the status line's "solving…" held the time history's redraw behind it.
  The server's hold on the animation (dashboard/scene3d.py) stops the scene messages, but not these frames:
  viser asks for one on every message, GUI messages included, and a frame already due from the last pose.

Measured first (docs/dashboard.md, benchmarks/bench_render_mode.py): in headless Chromium the page's main thread
spends 2-9 ms per 3D frame and the GPU process (SwiftShader) 50-180 % of a core, so the cost is the rasterising,
not React. The hooks
reach viser's viewer context through React's fiber of the canvas (viser 1.1.1 has no API for it); if they are
not found the report says so (``hooked`` 0) and the note says the mode could not be applied.
"""
from __future__ import annotations

import html
import json
import math
import re
import threading

REPORT_LABEL = "render report"  # the hidden input the page's script writes into (never shown)
CHEAP_LABEL = "Cheap 3D"
# 3D frames a second at most in the cheap mode (viser's heartbeat adds one a second; the page reports the rate)
CHEAP_FPS = 3.0
CHEAP_DPR = 0.5  # render resolution in the cheap mode (device pixels per CSS pixel)
# The quiet spells of the cheap mode (ms): no 3D frame from a user's input on the page (not on the 3D canvas) until
# QUIET_INPUT_MS later, nor until QUIET_GUI_MS after the last GUI message (a plot, the status line) arrived, but
# one frame at least every QUIET_MAX_MS (a long job's progress messages must not freeze the gears).
QUIET_INPUT_MS, QUIET_GUI_MS, QUIET_MAX_MS = 1000, 300, 2000
RENDERER_CHARS = 120  # a renderer string is a short vendor/driver name
SOFTWARE = ("swiftshader", "llvmpipe", "softpipe", "software", "microsoft basic render")  # viser's list + Windows
_REPORT = re.compile(r"r1\|([^|]{0,%d})\|([01])\|([01])\|(\d{1,3}(?:\.\d)?)" % RENDERER_CHARS)
_PRINTABLE = re.compile(r"[ -~]*")  # a renderer name is ASCII text; anything else is refused


def parse_report(text) -> tuple[str, bool, bool, float] | None:
    """(renderer, hooked, cheap applied, frames/s the page drew) of a report, or None if any field is out of its
    form: version tag ``r1``, renderer printable ASCII of at most RENDERER_CHARS, hooked and cheap 0/1, frames a
    second 0-240 with at most one decimal."""
    if not isinstance(text, str) or len(text) > 8 + RENDERER_CHARS + 10:
        return None
    m = _REPORT.fullmatch(text)
    if m is None or not _PRINTABLE.fullmatch(m.group(1)):
        return None
    fps = float(m.group(4))
    if not (math.isfinite(fps) and 0.0 <= fps <= 240.0):
        return None
    return m.group(1).strip(), m.group(2) == "1", m.group(3) == "1", fps


def report_check(value) -> str:
    """The firewall's check of a report value: "" to admit, else why not."""
    if value == "" or parse_report(value) is not None:
        return ""
    return (f"a render report is r1|renderer (printable, at most {RENDERER_CHARS} characters)|0 or 1|0 or 1|"
            f"frames a second 0-240")


def is_software(renderer: str) -> bool:
    r = renderer.lower()
    return any(word in r for word in SOFTWARE)


# The page's script (constant; the only server value is the report input's uuid, set before it as a JSON string).
# It reports the renderer once the viewer is found (or after 60 s without it), then every 2 s if the frames it
# drew a second (rounded) changed. __spurdynRender(on, fps, dpr) switches the cheap mode.
_SCRIPT = (
    "window.__spurdynRenderU=U;"
    "if(!window.__spurdynRenderOn){window.__spurdynRenderOn=1;"
    "var S=window.__spurdynRenderState={cheap:false,fps:0,dpr:0,hooked:false,drawn:0,quieted:0,renderer:''};"
    "try{var c=document.createElement('canvas'),g=c.getContext('webgl2')||c.getContext('webgl'),"
    "x=g&&g.getExtension('WEBGL_debug_renderer_info');"
    "S.renderer=g?String(x?g.getParameter(x.UNMASKED_RENDERER_WEBGL):g.getParameter(g.RENDERER)):'no WebGL';"
    "var l=g&&g.getExtension('WEBGL_lose_context');if(l)l.loseContext();}catch(e){S.renderer='WebGL error';}"
    "S.renderer=S.renderer.replace(/[^ -~]/g,'?').replace(/\\|/g,'/').slice(0," + str(RENDERER_CHARS) + ");"
    # viser's viewer context: the nearest provider value above the canvas holding mutable.current.messageQueue
    "var viewer=function(){var el=document.querySelector('canvas[data-engine]')||document.querySelector('canvas');"
    "if(!el)return null;var k=Object.keys(el).find(function(q){return q.indexOf('__reactFiber$')===0;});"
    "for(var f=k&&el[k],d=0;f&&d<400;f=f.return,d++){var v=f.memoizedProps&&f.memoizedProps.value;"
    "if(v&&v.mutable&&v.mutable.current&&Array.isArray(v.mutable.current.messageQueue)&&v.useDevSettings)"
    "return v;}return null;};"
    "var V=null,R=null,shown=0,sent='';"
    "var hook=function(){if(S.hooked)return true;V=viewer();var m=V&&V.mutable.current,"
    "sc=m&&m.scene,st=sc&&sc.__r3f&&sc.__r3f.root&&sc.__r3f.root.getState();if(!st)return false;R=st;"
    # a GUI message (a plot, the status) is applied on arrival with whatever is queued before it: viser's
    # hidden-page path (drain, then ask for a frame). Only then: draining every scene message on arrival made
    # React re-render the gears 25 times a second instead of once a frame (measured slower). In a microtask:
    # viser also asks for frames from inside its own drain, which must not be re-entered
    "var orig=m.requestRender,due=0,last=0,timer=0;"
    "var drain=function(){due=0;if(S.cheap&&m.drainMessageQueue&&m.getRenderRequestState==='ready'"
    "&&m.messageQueue.length)m.drainMessageQueue();};"
    # fewer frames: viser's requests become at most S.fps single frames a second (R3F's invalidate; viser's own
    # request draws for 250 ms after each); skipping the renderer's draws instead kept the frame loop spinning,
    # and the software compositor with it (measured slower)
    # the quiet spells: a frame due meanwhile waits for the spell's end (then the latest pose is drawn)
    "var quiet=0,drawnAt=0,hush=function(ms){quiet=Math.max(quiet,performance.now()+ms);};"
    "var hold=function(now){return now-drawnAt<" + str(QUIET_MAX_MS) + "?quiet-now:0;};"
    "['pointerdown','keydown'].forEach(function(t){document.addEventListener(t,function(e){"
    "if(S.cheap&&!(e.target&&e.target.closest&&e.target.closest('canvas')))hush(" + str(QUIET_INPUT_MS) + ");},"
    "true);});"
    "var ask=function(){timer=0;var now=performance.now(),w=hold(now);if(w>0){S.quieted++;"
    "timer=setTimeout(ask,w);return;}last=now;R.invalidate();};"
    "var gui=function(q){return q.type.indexOf('Gui')===0||q.type.indexOf('Notification')>=0;};"
    "var wrap=function(){if(!S.cheap)return orig.apply(this,arguments);"
    "if(m.messageQueue.some(gui)){hush(" + str(QUIET_GUI_MS) + ");if(!due){due=1;queueMicrotask(drain);}}"
    "var now=performance.now(),wait=Math.max(S.fps>0?1000/S.fps-(now-last):0,hold(now));"
    "if(wait<=0){last=now;return S.fps>0?R.invalidate():orig.apply(this,arguments);}"
    "if(!timer)timer=setTimeout(ask,wait);};"
    "wrap.__spurdyn=1;m.requestRender=wrap;"
    "setInterval(function(){if(!m.requestRender.__spurdyn){orig=m.requestRender;m.requestRender=wrap;}},500);"
    # a frame asked for in a quiet spell by another path (R3F's own invalidation when a drained scene message
    # changes a node, viser's 1 s heartbeat) is not drawn either: it is asked for again when the spell ends
    "var gl=st.gl,render=gl.render;gl.render=function(a,b){var now=performance.now();"
    "if(S.cheap&&hold(now)>0&&m.getRenderRequestState==='ready'){S.quieted++;if(!timer)timer=setTimeout(ask,"
    "hold(now));return;}drawnAt=now;S.drawn++;return render.call(this,a,b);};"
    "S.hooked=true;return true;};"
    "window.__spurdynRender=function(on,fps,dpr){hook();S.cheap=!!on&&S.hooked;S.fps=fps;S.dpr=dpr;"
    "if(V)V.useDevSettings.set({fixedDpr:S.cheap?dpr:null});if(R)R.invalidate();report(true);};"
    "var input=function(){var q=document.querySelector('label[for=\"'+window.__spurdynRenderU+'\"]');"
    "var r=q&&q.closest('.mantine-Flex-root');return r?r.querySelector('input'):null;};"
    "var report=function(force){var i=input();if(!i)return;var now=performance.now(),"
    "fps=shown&&now>shown?Math.min(240,Math.round(10000*(S.drawn-d0)/(now-shown))/10):0;"
    "var v='r1|'+S.renderer+'|'+(S.hooked?1:0)+'|'+(S.cheap?1:0)+'|'+fps.toFixed(1);"
    "var key=v.split('|').slice(0,4).join('|')+'|'+Math.round(fps);if(!force&&key===sent)return;sent=key;"
    "Object.getOwnPropertyDescriptor(HTMLInputElement.prototype,'value').set.call(i,v);"
    "i.dispatchEvent(new Event('input',{bubbles:true}));};"
    "var d0=0,start=setInterval(function(){if(hook()||performance.now()>60000){clearInterval(start);"
    "shown=performance.now();d0=S.drawn;report(true);setInterval(function(){report(false);"
    "shown=performance.now();d0=S.drawn;},2000);}},250);}"
)
_HIDE_CSS = '<style>div.mantine-Flex-root:has(label[for="{uuid}"]){{display:none!important}}</style>'


def _image(js: str) -> str:
    return f'<img alt="" src="data:," style="display:none" onerror="{html.escape(js, quote=True)}">'


class _Browser:
    __slots__ = ("client", "note", "toggle", "command", "renderer", "hooked", "applied", "fps", "chosen", "seq",
                 "on_change", "cheap", "report_uuid")

    def __init__(self, client, note, toggle, command, on_change):
        self.client, self.note, self.toggle, self.command, self.on_change = client, note, toggle, command, on_change
        self.renderer, self.hooked, self.applied, self.fps = None, False, False, 0.0
        self.chosen = None  # the user's own choice (the checkbox), None until they make one
        self.cheap = False  # what the server asked this browser for
        self.seq = 0


class RenderModes:
    """Each browser's renderer, as its page reported it, and whether its 3D view is in the cheap mode.

    Args:
        firewall: the :class:`~dashboard.classroom.firewall.Firewall` that admits a report input's values only
            through :func:`report_check`; None: not behind a firewall (tests).
    """

    def __init__(self, *, firewall=None):
        self.firewall = firewall
        self.browsers: dict = {}
        self.refused = 0  # reports that did not parse (the firewall refuses them first; counted for tests)
        self._mutex = threading.RLock()

    def attach(self, client, gui, *, order: float = -103.0, on_change=None) -> None:
        """The note, the override and the reporter on ``client``'s own GUI. ``on_change(cheap)`` is told when this
        browser's mode changes (private mode: its own scene's frame rate)."""
        note = gui.add_markdown("", order=order, visible=False)
        toggle = gui.add_checkbox(CHEAP_LABEL, True, order=order + 0.1, visible=False,
                                  hint="this browser draws WebGL on its CPU: the gears are drawn a few times a "
                                       "second at a lower resolution, so the plots never wait for them; off: full "
                                       "rate and resolution")
        report = gui.add_text(REPORT_LABEL, "", order=order + 0.2)
        if self.firewall is not None:
            self.firewall.allow_report(report, report_check)
        uuid = report._impl.uuid
        gui.add_html(_image("var U=" + json.dumps(uuid) + ";" + _SCRIPT) + _HIDE_CSS.format(uuid=uuid),
                     order=order + 0.3)  # the reporter: runs once per page load
        b = _Browser(client, note, toggle, gui.add_html("", order=order + 0.4), on_change)
        b.report_uuid = uuid
        cid = client.client_id
        with self._mutex:
            self.browsers[cid] = b
        report.on_update(lambda ev: self._reported(cid, report.value))
        toggle.on_update(lambda ev: self._chosen(cid, ev))

    def detach(self, client_id) -> None:
        with self._mutex:
            b = self.browsers.pop(client_id, None)
        if b is not None and self.firewall is not None:
            self.firewall.forget_report(b.report_uuid)

    def state(self, client_id) -> dict | None:
        """What the server knows of one browser (tests, the benchmark)."""
        with self._mutex:
            b = self.browsers.get(client_id)
            if b is None:
                return None
            return dict(renderer=b.renderer, software=b.renderer is not None and is_software(b.renderer),
                        cheap=b.cheap, applied=b.applied, hooked=b.hooked, fps=b.fps)

    # --- from the page ---
    def _reported(self, client_id, text) -> None:
        parsed = parse_report(text) if text != "" else None
        with self._mutex:
            b = self.browsers.get(client_id)
            if b is None or text == "":
                return
            if parsed is None:
                self.refused += 1
                return
            first = b.renderer is None
            b.renderer, b.hooked, b.applied, b.fps = parsed
            want = b.chosen if b.chosen is not None else is_software(b.renderer)
        if first or want != b.cheap or (want and b.hooked and not b.applied):
            self._set(b, want)
        else:
            self._show(b)

    def _chosen(self, client_id, event) -> None:
        if getattr(event, "client", None) is None:  # set by the server, not the user
            return
        with self._mutex:
            b = self.browsers.get(client_id)
            if b is None:
                return
            b.chosen = b.toggle.value is True
        self._set(b, b.chosen)

    # --- to the page ---
    def _set(self, b: _Browser, cheap: bool) -> None:
        changed = cheap != b.cheap
        b.cheap = cheap
        b.seq += 1  # new content each time: the image is rebuilt and its handler runs again
        js = f"window.__spurdynRender&&__spurdynRender({1 if cheap else 0},{CHEAP_FPS:g},{CHEAP_DPR:g});"
        b.command.content = _image(js + f"/*{b.seq}*/")
        software = b.renderer is not None and is_software(b.renderer)
        b.toggle.visible = software or b.chosen is not None
        b.note.content = self.note_text(b)
        b.note.visible = bool(b.note.content)
        if changed and b.on_change is not None:
            b.on_change(cheap)

    def _show(self, b: _Browser) -> None:
        """The note again (the drawn frame rate the page reported changed)."""
        text = self.note_text(b)
        if text != b.note.content:
            b.note.content = text

    @staticmethod
    def note_text(b: _Browser) -> str:
        """The plain-words note (nothing the page sent is in it: the renderer is named by our own word list)."""
        # the page's own count, a bounded number ("0 frames/s" or "1 frames/s" read as broken)
        if b.applied and b.fps >= 1.5:
            rate = f"{b.fps:.0f} frames/s"
        elif b.applied and b.fps >= 0.5:
            rate = "about 1 frame/s"
        else:
            rate = "a few frames/s"
        if b.renderer is None or not is_software(b.renderer):
            return "" if not b.cheap else f"3D view: cheap mode on (the gears animate at {rate})"
        word = next(w for w in SOFTWARE if w in b.renderer.lower())
        if not b.cheap:
            return (f"software 3D rendering detected ({word}): cheap mode off, so the plots may wait behind 3D "
                    f"frames; tick “{CHEAP_LABEL}” to draw fewer")
        if not b.hooked:
            return (f"software 3D rendering detected ({word}): this page's viewer could not be switched to the "
                    f"cheap mode; turn “Animate 3D” off if the plots lag")
        return f"software 3D rendering detected ({word}): the gears animate at {rate}, lower resolution"
