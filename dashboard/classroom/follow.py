"""Viewers follow the presenter (shared mode with a presenter key): the open tabs, the camera, the expanded plot.

viser 1.1.1 shares the GUI's values but not the view: which tab of a panel is open, the camera and an expanded
plot live in each browser. What crosses the wire here:

* **camera**: every browser already sends its camera (``client.camera.on_update``); the presenter's pose is
  forwarded to each following viewer's ``client.camera`` (position, look-at, up), at most ``CAMERA_HZ`` a second
  (a drag sends ~60 camera messages a second; the newest pose wins).
* **tabs and expanded plot**: no message carries them, so a constant script on each page (installed through a
  hidden image's ``onerror``, as in dashboard/panels/page.py) writes what is open into a hidden per-client text
  input, ten times a second when it changed: ``"tab|tab#expanded title"``. The server reads the presenter's
  only, keeps only labels it knows (:meth:`Follow.parse`: a report is data, bounded by the firewall's text limit),
  and sends each follower a command the same way (a hidden HTML element whose image runs
  ``__spurdynFollowApply`` with the known labels, JSON-encoded and HTML-escaped).

A viewer may turn "Follow the presenter" off (a ``client.gui`` checkbox: the wire firewall admits it because it
is that connection's own input; the shared inputs stay presenter-only). The presenter's own page is never moved.
"""
from __future__ import annotations

import html
import json
import re
import threading
import time

FOLLOW_LABEL = "Follow the presenter"
REPORT_LABEL = "view report"  # the hidden input the page's script writes into (never shown)
CAMERA_HZ = 20.0  # presenter camera poses forwarded a second, at most
EXPANDED_CHARS = 40  # the expanded plot is named by the start of its title

# The page's script. Constant: the only server value in it is the report input's uuid, set before it as a JSON
# string. It finds the input by its label (viser gives the <label> for=uuid), sets it the way React notices (the
# native value setter, then an input event) and polls every 100 ms (a report is sent only when it changed). A dock
# tab activates on pointer gestures or the Enter key (viser's dock/gestures.ts), not on a synthetic click: the
# follower's page gets an Enter.
_SCRIPT = (
    "window.__spurdynFollowU=U;"
    "if(!window.__spurdynFollow){window.__spurdynFollow=1;var last='';"
    "var input=function(){var l=document.querySelector('label[for=\"'+window.__spurdynFollowU+'\"]');"
    "var r=l&&l.closest('.mantine-Flex-root');return r?r.querySelector('input'):null;};"
    "var expanded=function(){var g=document.querySelector('.mantine-Modal-content .js-plotly-plot .gtitle');"
    f"return g?g.textContent.slice(0,{EXPANDED_CHARS}):'';}};"
    "setInterval(function(){var tabs=Array.from(document.querySelectorAll('[role=tab][aria-selected=true]'))"
    ".map(function(t){return t.getAttribute('title')||t.textContent;});var v=tabs.join('|')+'#'+expanded();"
    "var i=input();if(v===last||!i)return;last=v;"
    "Object.getOwnPropertyDescriptor(HTMLInputElement.prototype,'value').set.call(i,v);"
    "i.dispatchEvent(new Event('input',{bubbles:true}));},100);"
    "window.__spurdynFollowApply=function(tabs,exp){tabs.forEach(function(t){"
    "var e=document.querySelector('[role=tab][title=\"'+CSS.escape(t)+'\"]');"
    "if(e&&e.getAttribute('aria-selected')!=='true')"
    "e.dispatchEvent(new KeyboardEvent('keydown',{key:'Enter',bubbles:true}));});"
    "var cur=expanded();if(cur===exp)return;"
    "var close=document.querySelector('.mantine-Modal-content .mantine-Modal-close');"
    "if(close){close.click();}"
    "if(exp){setTimeout(function(){var p=Array.from(document.querySelectorAll('.js-plotly-plot')).find("
    "function(q){var g=q.querySelector('.gtitle');"
    "return g&&g.textContent.slice(0," + str(EXPANDED_CHARS) + ")===exp;});"
    "var box=p&&p.parentElement;if(!box)return;"
    "box.dispatchEvent(new MouseEvent('mouseover',{bubbles:true,relatedTarget:document.body}));"
    "setTimeout(function(){var b=box.querySelector('button');if(b)b.click();},50);},close?300:0);}};}"
)
# The report input's row is hidden by CSS (a hidden viser input is not in the page at all, so nothing could
# write into it).
_HIDE_CSS = '<style>div.mantine-Flex-root:has(label[for="{uuid}"]){{display:none!important}}</style>'


def _image(js: str) -> str:
    return f'<img alt="" src="data:," style="display:none" onerror="{html.escape(js, quote=True)}">'


class _Viewer:
    __slots__ = ("client", "follow", "report", "command", "seq")

    def __init__(self, client, follow, report, command):
        self.client, self.follow, self.report, self.command, self.seq = client, follow, report, command, 0


class Follow:
    """Args:
        lock: the :class:`~dashboard.classroom.access.PresenterLock` (who the presenter is).
        tabs: the tab labels of the shared panels (a report naming anything else is ignored).
        titles: ``titles()`` -> the plot titles now shown, for the expanded plot (a report naming another is
            ignored).
    """

    def __init__(self, lock, *, tabs, titles=lambda: ()):
        self.lock, self.tabs, self.titles = lock, tuple(tabs), titles
        self.viewers: dict = {}
        self.view = ((), "")  # the presenter's (open tabs, expanded plot title start)
        self._pose = None  # the presenter's newest (position, look_at, up)
        self._sent_pose = None
        self._mutex = threading.RLock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self.forwarded = 0  # camera poses forwarded (all followers), for tests and the benchmark
        self._thread = threading.Thread(target=self._forward_camera, daemon=True, name="follow-camera")
        self._thread.start()
        lock.add_listener(self._control_moved)

    # --- per client (its own client.gui, inside the caller's container) ---
    def attach(self, client, gui, *, order: float = -101.0) -> None:
        follow = gui.add_checkbox(FOLLOW_LABEL, True, order=order,
                                  hint="your tabs, camera and expanded plot follow the presenter's; off: look "
                                       "around on your own")
        report = gui.add_text(REPORT_LABEL, "", order=order + 0.1)
        uuid = report._impl.uuid  # viser's own hex id
        gui.add_html(_image("var U=" + json.dumps(uuid) + ";" + _SCRIPT) + _HIDE_CSS.format(uuid=uuid),
                     order=order + 0.2)  # the reporter: runs once per page load
        v = _Viewer(client, follow, report, gui.add_html("", order=order + 0.3))
        with self._mutex:
            self.viewers[client.client_id] = v
        report.on_update(lambda ev: self._reported(client.client_id, str(report.value)))
        follow.on_update(lambda ev: self._push(v, camera=True) if follow.value else None)
        client.camera.on_update(lambda cam: self._camera(client.client_id, cam))
        self.show_role(client.client_id)
        self._push(v, camera=True)  # a late joiner starts where the presenter is

    def detach(self, client_id) -> None:
        with self._mutex:
            self.viewers.pop(client_id, None)

    def show_role(self, client_id) -> None:
        """The presenter has no follow toggle (their page leads)."""
        with self._mutex:
            v = self.viewers.get(client_id)
        if v is not None:
            v.follow.visible = not self.lock.is_presenter(client_id)

    def close(self) -> None:
        self._stop.set()
        self._wake.set()

    # --- the presenter's view ---
    def parse(self, text: str) -> tuple[tuple, str]:
        """(open tabs, expanded title) of a report, keeping only known labels and titles."""
        tabs_text, _, expanded = str(text)[:400].partition("#")
        tabs = tuple(t for t in tabs_text.split("|") if t in self.tabs)
        known = {re.sub(r"<[^>]*>", "", str(t))[:EXPANDED_CHARS] for t in self.titles()}  # the page's text
        return tabs, (expanded if expanded in known else "")

    def _reported(self, client_id, text: str) -> None:
        if not self.lock.is_presenter(client_id):
            return
        view = self.parse(text)
        with self._mutex:
            if view == self.view:
                return
            self.view = view
            viewers = list(self.viewers.values())
        for v in viewers:
            self._push(v)

    def _push(self, v: _Viewer, *, camera: bool = False) -> None:
        """Send one viewer the presenter's tabs (and expanded plot, and camera)."""
        if self.lock.is_presenter(v.client.client_id) or not v.follow.value:
            return
        tabs, expanded = self.view
        if tabs or expanded:  # nothing reported yet: nothing to follow
            v.seq += 1  # new content each time: the image is rebuilt and its handler runs again
            js = (f"window.__spurdynFollowApply&&__spurdynFollowApply({json.dumps(list(tabs))},"
                  f"{json.dumps(expanded)});")
            v.command.content = _image(js + f"/*{v.seq}*/")
        if camera and self._pose is not None:
            self._set_camera(v, self._pose)

    # --- camera ---
    def _camera(self, client_id, cam) -> None:
        if not self.lock.is_presenter(client_id):
            return
        pose = (tuple(float(x) for x in cam.position), tuple(float(x) for x in cam.look_at),
                tuple(float(x) for x in cam.up_direction))
        self._pose = pose
        self._wake.set()

    def _forward_camera(self) -> None:
        period = 1.0 / CAMERA_HZ
        while not self._stop.is_set():
            self._wake.wait()
            self._wake.clear()
            if self._stop.is_set():
                return
            pose = self._pose
            if pose is not None and pose != self._sent_pose:
                self._sent_pose = pose
                with self._mutex:
                    viewers = list(self.viewers.values())
                for v in viewers:
                    if not self.lock.is_presenter(v.client.client_id) and v.follow.value:
                        self._set_camera(v, pose)
            time.sleep(period)

    def _set_camera(self, v: _Viewer, pose) -> None:
        position, look_at, up = pose
        try:
            with v.client.atomic():
                cam = v.client.camera
                cam.position = position  # moves look_at by the same offset
                cam.look_at = look_at
                cam.up_direction = up
            self.forwarded += 1
        except Exception:  # a viewer that left meanwhile, or no camera yet
            pass

    def _control_moved(self, old, new) -> None:
        for cid in (old, new):
            if cid is not None:
                self.show_role(cid)
        if new is not None:
            with self._mutex:
                p = self.viewers.get(new)
                viewers = list(self.viewers.values())
            if p is not None:  # the new presenter's current view leads from now on
                try:
                    self._camera(new, p.client.camera)
                except Exception:
                    pass
            for v in viewers:
                self._push(v)
