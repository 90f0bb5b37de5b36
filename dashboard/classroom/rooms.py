"""Wiring the classroom pieces into a running viser server: presenter control, client limit, private sandboxes.

    shared = SharedRoom(server, session, lock=PresenterLock(key) | None, limiter=ClientLimiter(n))
    private = PrivateRoom(server, make_session, limiter=ClientLimiter(n))

Shared mode with a presenter key: every shared input starts disabled (in the shared state, so a fresh page shows
them disabled), the presenter's browser alone gets them enabled (a per-connection update), and the
:class:`~dashboard.access.GuiGuard` drops protected updates from anyone else before viser applies them. Each
browser gets its own small "Presenter?" folder (``client.gui``, collapsed): the key box and Unlock button for
viewers; the hand-over list and Release for the presenter. Viewers follow the presenter's tabs, camera and
expanded plot unless they turn it off (follow.py). Nothing of the key is ever sent to a browser.
"""
from __future__ import annotations

import sys
import threading
from typing import Callable

from .. import viser_compat  # noqa: F401  (fixes a thread-safety race in viser 1.1.1's message buffer)
from ..plain_text import plain
from .access import PresenterLock
from .client_limit import ClientLimiter
from .guard import GuiGuard, send_to_client, set_disabled_for
from .remote import remote_source

KEY_LABEL, UNLOCK_LABEL = "Presenter key", "Unlock"
HANDOVER_LABEL, HANDOVER_BUTTON, RELEASE_BUTTON = "Hand control to", "Hand over", "Release control"
NOBODY = "— nobody (release) —"
PRESENTER_FOLDER = "Presenter?"
# Masks the key box's characters (viser 1.1.1 has no password input). The <input> has a Mantine-generated id; its
# row holds <label for=UUID>, hence :has() (Chromium 105+, Safari 15.4+, Firefox 121+). Sent to that browser only.
_MASK_CSS = ('<style>div.mantine-Flex-root:has(label[for="{uuid}"]) input '
             '{{ -webkit-text-security: disc; text-security: disc; }}</style>')


def _input_uuids(gui, exempt: list[str]) -> tuple[list[str], list[str]]:
    """(protected, exempt) uuids of a GUI API's inputs: every input is protected but the ``exempt`` ones."""
    uuids = list(gui._gui_input_handle_from_uuid)
    return [u for u in uuids if u not in exempt], [u for u in uuids if u in exempt]


def refuse(server, client, limiter: ClientLimiter, close_after_s: float) -> None:
    """The page for the one over the limit: a modal saying so, then the connection is closed (the page then
    retries by itself, and gets in once someone has left)."""
    try:
        with client.gui.add_modal("Dashboard full"):
            client.gui.add_markdown(limiter.full_notice())
        client.flush()
    except Exception:
        pass

    def close():
        conn = server._websock_server._live_connections.get(client.client_id)
        loop = server._websock_server._background_event_loop
        if conn is not None and loop is not None:
            import asyncio

            asyncio.run_coroutine_threadsafe(conn.close(1008, "dashboard full"), loop)
    t = threading.Timer(close_after_s, close)
    t.daemon = True
    t.start()


class SharedRoom:
    """The shared mode's per-client parts: limit, presenter panels, guard."""

    def __init__(self, server, session, *, lock: PresenterLock | None, limiter: ClientLimiter,
                 refuse_close_s: float = 8.0):
        self.server, self.session, self.lock, self.limiter = server, session, lock, limiter
        self.refuse_close_s = refuse_close_s
        self.protected, exempt = _input_uuids(server.gui, session.exempt_uuids())
        self.panels: dict = {}
        self.follow = None  # dashboard/classroom/follow.py, with a presenter key
        self._lock = threading.RLock()
        self.guard = GuiGuard(server._websock_server, server.gui,
                              allowed=lock.is_presenter if lock is not None else None,
                              send=lambda cid, msg: send_to_client(server, cid, msg), exempt=exempt,
                              on_rejected=self._rejected)
        if lock is not None:
            for uuid in self.protected:  # in the shared state: what every page (and a late joiner) starts with
                server.gui._gui_input_handle_from_uuid[uuid].disabled = True
            lock.add_listener(self._control_moved)
            from .follow import Follow

            handles = session.plots.plot_handles()
            self.follow = Follow(lock, tabs=list(handles), titles=lambda: [
                h.figure.layout.get("title", {}).get("text", "") for h in handles.values()])
            session.may_control = lambda client: client is not None and lock.is_presenter(client.client_id)
        server.on_client_connect(self._connect)
        server.on_client_disconnect(self._disconnect)

    def close(self) -> None:
        if self.follow is not None:
            self.follow.close()

    def _rejected(self, client_id, handle, value, reason) -> None:
        self.session.report_input_error(reason, handle)

    # --- connections ---
    def _connect(self, client) -> None:
        if not self.limiter.admit(client.client_id):
            refuse(self.server, client, self.limiter, self.refuse_close_s)
            return
        if self.lock is not None:
            with self._lock:
                self.panels[client.client_id] = _Panel(self, client)
            self._refresh_handover()

    def _disconnect(self, client) -> None:
        self.limiter.release(client.client_id)
        with self._lock:
            self.panels.pop(client.client_id, None)
        if self.follow is not None:
            self.follow.detach(client.client_id)
        if self.lock is not None:
            self.lock.release(client.client_id)
            self._refresh_handover()

    # --- control ---
    def _control_moved(self, old, new) -> None:
        if old is not None:
            set_disabled_for(self.server, old, self.protected, True)
        if new is not None:
            set_disabled_for(self.server, new, self.protected, False)
        with self._lock:
            panels = dict(self.panels)
        for cid in (old, new):
            if cid in panels:
                panels[cid].show_role()
        who = "nobody (enter the presenter key to take control)" if new is None else f"browser #{new}"
        self.session.set_presenter_text(f"control: {who}")
        self._refresh_handover()

    def _refresh_handover(self) -> None:
        with self._lock:
            panels = dict(self.panels)
        p = panels.get(self.lock.presenter) if self.lock is not None else None
        # the whole room leaving at once: a presenter whose own disconnect callback has not run yet is not written
        # to (viser warns of a write to a closed connection); viser drops a leaving browser from its clients before
        # those callbacks run, and closes its message buffer before that
        connected = self.server.get_clients()
        if p is not None and p.client.client_id in connected and not _closed(p.client):
            p.set_viewers([cid for cid in panels if cid != self.lock.presenter and cid in connected])


def _closed(client) -> bool:
    """Whether a browser's connection is closed (its viser message buffer is done: nothing written is sent)."""
    return bool(client._websock_connection.get_message_buffer().done)


class _Panel:
    """One browser's presenter panel (client.gui): never holds or shows the key."""

    def __init__(self, room: SharedRoom, client):
        self.room, self.client = room, client
        gui = client.gui
        # Guarded before its inputs exist: a crafted hand-over value ("browser #x", None) raised in the thread pool.
        GuiGuard(client._websock_connection, gui, send=lambda cid, msg: client._websock_connection.queue_message(msg),
                 exempt=(), on_rejected=lambda cid, h, v, reason: self._say(reason, prefix=""))
        room.follow.attach(client, gui)
        # collapsed: a viewer sees one small "Presenter?" row, not the key box (≈ 130 px at 720p)
        with gui.add_folder(PRESENTER_FOLDER, order=-100, expand_by_default=False):
            self.role = gui.add_markdown("")
            self.key = gui.add_text(KEY_LABEL, "", hint="the key the presenter was given at start; never shared")
            self.mask = gui.add_html(_MASK_CSS.format(uuid=self.key._impl.uuid))
            self.unlock = gui.add_button(UNLOCK_LABEL)
            self.viewers = gui.add_dropdown(HANDOVER_LABEL, (NOBODY,), initial_value=NOBODY, visible=False)
            self.handover = gui.add_button(HANDOVER_BUTTON, visible=False)
            self.release = gui.add_button(RELEASE_BUTTON, visible=False)
        self.unlock.on_click(self._unlock)
        self.handover.on_click(self._handover)
        self.release.on_click(lambda ev: room.lock.hand_over(client.client_id, None))
        self.show_role()

    def _unlock(self, event) -> None:
        attempt = str(self.key.value)
        self.key.value = ""  # cleared at once, whatever the outcome
        source = remote_source(self.room.server, self.client.client_id)  # the lock-out counts per address
        ok, message = self.room.lock.try_unlock(self.client.client_id, attempt, source=source)
        if not ok:
            self._say(message)
        # on success the lock's listener calls show_role()

    def _say(self, message: str, prefix: str = "**Viewing** · ") -> None:
        self.role.content = f"{prefix}Not accepted: {plain(message)}"  # data, never markdown (see plain_text.py)

    def _handover(self, event) -> None:
        choice = str(self.viewers.value)
        to = None if choice == NOBODY else int(choice.split("#")[1].split()[0])
        self.room.lock.hand_over(self.client.client_id, to)

    def set_viewers(self, ids: list) -> None:
        options = (NOBODY,) + tuple(f"browser #{cid}" for cid in ids)
        self.viewers.options = options
        if self.viewers.value not in options:
            self.viewers.value = NOBODY

    def show_role(self) -> None:
        mine = self.room.lock.is_presenter(self.client.client_id)
        if mine:
            self.role.content = "**You have control** (you are the presenter). Hand it over below."
        else:
            self.role.content = ("**Viewing:** the presenter controls this dashboard. Enter the presenter key to "
                                 "take control.")
        for h in (self.key, self.unlock, self.mask):
            h.visible = not mine
        for h in (self.viewers, self.handover, self.release):
            h.visible = mine


class PrivateRoom:
    """The private mode: one Session per admitted browser, limit, well-typed values on every client's GUI."""

    def __init__(self, server, make_session: Callable, *, limiter: ClientLimiter, drop_client: Callable,
                 refuse_close_s: float = 8.0):
        from .private import PrivateSessions

        self.server = server
        self.refuse_close_s = refuse_close_s
        self.sessions = PrivateSessions(self._make(make_session), drop_client=drop_client, limiter=limiter,
                                        on_refused=lambda c: refuse(server, c, limiter, refuse_close_s))
        server.on_client_connect(self.sessions.connect)
        server.on_client_disconnect(self.sessions.disconnect)

    def _make(self, make_session: Callable) -> Callable:
        def build(client):
            session = make_session(client)
            _, exempt = _input_uuids(client.gui, session.exempt_uuids())
            GuiGuard(client._websock_connection, client.gui,
                     send=lambda cid, msg: client._websock_connection.queue_message(msg), exempt=exempt,
                     on_rejected=lambda cid, h, v, reason: session.report_input_error(reason, h))
            return session
        return build

    def close(self) -> None:
        self.sessions.close()
        for sched in getattr(self, "schedulers", ()):
            sched.close()


def build_shared(server, session, *, presenter_key: str | None, limiter: ClientLimiter, state_file: str | None,
                 refuse_close_s: float = 8.0):
    """The shared mode's room (presenter lock when a key is given) and state file. Returns (room, store)."""
    lock = PresenterLock(presenter_key) if presenter_key else None
    room = SharedRoom(server, session, lock=lock, limiter=limiter, refuse_close_s=refuse_close_s)
    store = None
    if state_file:
        from ..settings import Settings
        from .state_store import StateFileError, StateStore, settings_from_state, settings_to_state

        store = StateStore(state_file, on_error=session.report_input_error)  # a failed write, once
        try:
            saved = store.read()
            settings = None if saved is None else settings_from_state(saved, Settings, session.library.names())
        except StateFileError as err:  # one line in the terminal and the page; the defaults
            text = f"state file {state_file} not used: it {err}; starting from the defaults"
            print(f"warning: {text}", file=sys.stderr, flush=True)
            session.report_input_error(text)
        else:
            if settings is not None:
                session.apply_settings(settings)
                # shown before the start is announced: a browser reconnecting after a crash gets the saved values,
                # not the preset's for a moment (bounded: on a stuck inbox the start goes on, the values follow)
                session.inbox.wait_idle(30.0)
        session.on_settings = lambda s: store.save_soon(settings_to_state(s))
    if lock is not None:
        session.set_presenter_text("control: nobody yet (the presenter enters the key in the Presenter panel)")
    return room, store


def build_private(server, *, library, preset: str, speed: float, animation: bool, view, workers: int,
                  time_limit_s: float, limiter: ClientLimiter, refuse_close_s: float, fit: Callable,
                  present: bool = False, allow_upload: Callable | None = None, saved=None,
                  render_modes=None) -> PrivateRoom:
    """The private mode: two fair schedulers (point solves, sweeps) of ``workers`` solver processes each, a third
    of one process for the heavy kinds (smoothing solves and sweeps, :func:`dashboard.jobs.is_heavy`) of both
    lanes, and one Session per admitted browser built on its ``client.gui``/``client.scene``, kept under its
    browser's key so that it comes back after a reload (keep.py); ``saved``: the server's named settings;
    ``render_modes``: dashboard/render_mode.py (a software-rendering browser's own scene animates slower)."""
    import itertools

    from ..session import Lanes, Session
    from ..jobs import is_heavy
    from ..result_cache import POINT_CACHE_BYTES, SWEEP_CACHE_BYTES, ResultCache
    from ..worker import SolverWorker
    from .fair_queue import FairScheduler
    from .keep import SandboxKeep, SessionKeeper

    counter = itertools.count(1)
    keeper, releases = SessionKeeper(), {}  # client id -> release() of its key

    def executor(name: str):
        def make(on_event):
            return SolverWorker(on_event, warmup="dashboard.jobs:warmup", time_limit_s=time_limit_s,
                                name=f"{name}{next(counter)}", cache_entries=1).start()
        return make

    points, sweeps = FairScheduler(workers, executor("point")), FairScheduler(workers, executor("sweep"))
    heavy = FairScheduler(1, executor("heavy"))  # the heavy kinds never hold more than this one process
    # Shared by all sandboxes (same input, same result), bounded by the bytes of the results they hold.
    point_cache = ResultCache(512, max_bytes=POINT_CACHE_BYTES)
    sweep_cache = ResultCache(64, max_bytes=SWEEP_CACHE_BYTES)

    def make_session(client):
        cid = client.client_id
        keep = SandboxKeep(keeper, client)  # asks the browser for its key now, while the sandbox is built

        def lanes_factory(on_point, on_sweep):
            return Lanes(points.lane(cid, "point", on_point, cache=point_cache, heavy=(heavy, is_heavy)),
                         sweeps.lane(cid, "sweep", on_sweep, cache=sweep_cache, heavy=(heavy, is_heavy)))
        session = Session(gui=client.gui, scene=client.scene, atomic=client.atomic, library=library, preset=preset,
                          speed=speed, lanes_factory=lanes_factory, animation=animation, view=view,
                          flush=client.flush, present=present,
                          mc_lane_factory=lambda on_event: heavy.lane(cid, "montecarlo", on_event),
                          map_lane_factory=lambda on_event: heavy.lane(cid, "map", on_event), saved=saved)
        session.on_pair_changed = lambda pair: fit(client, pair)
        session.on_reset_view = lambda who: fit(client, session.case.pair)
        if allow_upload is not None:  # the firewall's opt-in (dashboard/classroom/firewall.py)
            session.gear_form.add_upload(client.gui, allow_upload)
        if render_modes is not None:
            from ..render_mode import CHEAP_FPS

            full_fps = session.gears.fps
            render_modes.attach(client, client.gui, on_change=lambda cheap: setattr(
                session.gears, "fps", CHEAP_FPS if cheap else full_fps))
        keep.attach(session, restore=lambda kept: session.inbox.post(_restored, session, kept))
        releases[cid] = keep.release
        return session

    def drop(cid) -> None:
        release = releases.pop(cid, None)
        if release is not None:
            release()
        points.drop_client(cid)
        sweeps.drop_client(cid)
        heavy.drop_client(cid)

    room = PrivateRoom(server, make_session, limiter=limiter, drop_client=drop, refuse_close_s=refuse_close_s)
    room.schedulers = (points, sweeps, heavy)
    room.keeper = keeper
    return room


RESTORED = "restored after a reload"


def _restored(session, kept) -> None:
    """A private sandbox's last (Case, Settings) from before its browser's reload (inbox thread)."""
    from ..session_saved import reopen

    reopen(session.library, session.state, session._use_case, *kept, RESTORED)
    session.saved.panel.say(f"this browser's session was {RESTORED}")
