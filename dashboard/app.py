"""The dashboard server: viser GUI + plots + 3D gears, fed by background solver processes.

    serve(host="127.0.0.1", port=8080, preset="cnh-28-43", animation=True) -> Dashboard

The shared mode (default): one :class:`~dashboard.session.Session` on ``server.gui``/``server.scene``, optionally
under a presenter key. The private mode: one Session per browser, all solver work through a fair queue
(dashboard/classroom/, docs/classroom.md). The port is checked before viser binds (viser would silently move to
the next free port), the share-tunnel button is hidden, every inbound message passes the wire firewall (an
allow-list, dashboard/classroom/firewall.py), and the solver processes are warmed up at start.
"""
from __future__ import annotations

import os
import socket

import viser

from solver.validation import InputError

from .case_library import CaseLibrary
from .session import Lanes, Session
from .result_cache import POINT_CACHE_BYTES, SWEEP_CACHE_BYTES
from .worker import SolverWorker


class Dashboard:
    """A running server: ``.server`` (viser), ``.session`` (None in private mode), ``.room``, ``.port``;
    ``close()`` stops everything."""

    def __init__(self, server, session, lanes: list, room=None, store=None, firewall=None, render_modes=None):
        self.server, self.session, self._lanes, self.room, self.store = server, session, lanes, room, store
        self.firewall = firewall  # dashboard/classroom/firewall.py: what a browser may send
        self.render_modes = render_modes  # dashboard/render_mode.py: each browser's renderer, cheap 3D or not
        self.port = server.get_port()

    def close(self) -> None:
        if self.store is not None:
            self.store.close()  # the last change is written
        if self.session is not None:
            self.session.close()
        if self.room is not None and hasattr(self.room, "close"):
            self.room.close()
        for lane in self._lanes:
            lane.close()
        self.server.stop()


def port_is_free(host: str, port: int) -> bool:
    """True if ``host:port`` can be bound now (IPv4 or IPv6, as the host resolves). An unresolvable host raises."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except socket.gaierror as err:
        raise InputError("--host", f"cannot be resolved: {host!r} ({err})") from None
    for family, kind, proto, _, addr in infos:
        with socket.socket(family, kind, proto) as s:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                s.bind(addr)
            except OSError:
                return False
    return True


def serve(*, host: str = "127.0.0.1", port: int = 8080, preset: str = "cnh-28-43", speed: float = 1.0,
          animation: bool = True, extra_presets: dict | None = None, view: dict | None = None,
          time_limit_s: float = 120.0, mode: str = "shared", presenter_key: str | None = None,
          max_clients: int | None = None, state_file: str | None = None, workers: int = 1,
          refuse_close_s: float = 8.0, present: bool = False) -> Dashboard:
    """Start the dashboard and return at once (viser serves from its own thread).

    Args (docs/classroom.md): ``mode`` "shared" | "private"; ``presenter_key`` (shared: only the browser
    that entered it controls; None: everyone); ``max_clients``; ``state_file`` (shared: saved on change, loaded at
    start); ``workers`` (private: solver processes per lane); ``refuse_close_s`` (how long the "full" notice shows);
    ``present``: start in presentation mode (dashboard/presentation.py).

    Raises:
        InputError: the preset cannot be loaded, or the port is busy (viser would silently take the next one).
    """
    from .memory import map_large_blocks

    map_large_blocks()  # freed multi-MB blocks go back to the OS (dashboard/memory.py)
    from .export_gate import warm_up

    warm_up()
    # The notable speeds of a sweep (figures/sweep.py) import the period analysis and with it numba (65 MB of
    # LLVM, ~1 s): imported at start, so the first viewer's plots do not wait for it, and the server's memory
    # after its first viewer is its memory after the hundredth.
    import solver.analysis.notable  # noqa: F401
    library = CaseLibrary(extra_presets or {})
    library.load(preset)  # fail before binding anything
    saved = saved_settings_store(state_file)
    if not port_is_free(host, port):
        raise InputError("--port", f"{port} is already in use on {host}; choose another port")
    lanes: list[SolverWorker] = []

    def lanes_factory(on_point, on_sweep) -> Lanes:
        point = SolverWorker(on_point, warmup="dashboard.jobs:warmup", time_limit_s=time_limit_s, name="point",
                             cache_bytes=POINT_CACHE_BYTES)
        sweep = SolverWorker(on_sweep, warmup="dashboard.jobs:warmup", time_limit_s=time_limit_s, name="sweep",
                             cache_entries=16, cache_bytes=SWEEP_CACHE_BYTES)
        lanes.extend([point.start(), sweep.start()])
        return Lanes(point, sweep)

    server = viser.ViserServer(host=host, port=port, label="spurdyn: spur gear dynamics", verbose=False)
    if server.get_port() != port:  # lost a race for the port after our check
        server.stop()
        raise InputError("--port", f"{port} became busy while starting (viser moved to {server.get_port()})")
    from .classroom.client_limit import ClientLimiter
    from .classroom.firewall import Firewall
    from .classroom.rooms import build_private, build_shared

    limiter = ClientLimiter(max_clients)
    firewall = Firewall(server, limiter=limiter)  # before anyone connects: every inbound message passes it
    server.gui.configure_theme(control_width="large", show_share_button=False, dark_mode=False)
    server.gui.main_panel.dock_left()
    server.gui.main_panel.set_width(360)
    server.scene.set_up_direction("+y")
    # Cheap lighting: software WebGL (a headless or GPU-less browser) renders each frame on the CPU; shadows and
    # the image-based environment light made a frame cost ~0.7 s there under load, blocking the plots behind it.
    server.scene.configure_default_lights(enabled=True, cast_shadow=False)
    if os.environ.get("SPURDYN_ENV_MAP", "0") != "1":
        server.scene.configure_environment_map(None)
        server.scene.add_light_ambient("/lights/ambient", intensity=0.9)
        server.scene.add_light_directional("/lights/front", intensity=1.6, position=(0.1, 0.25, 1.0))
    from .render_mode import RenderModes

    render_modes = RenderModes(firewall=firewall)  # a software-rendering browser's cheap 3D mode
    server.on_client_disconnect(lambda client: render_modes.detach(client.client_id))
    if mode == "private":
        room = build_private(server, library=library, preset=preset, speed=speed, animation=animation, view=view,
                             workers=workers, time_limit_s=time_limit_s, limiter=limiter,
                             refuse_close_s=refuse_close_s, present=present, fit=lambda client, pair: fit_camera(
                                 server, pair, clients=False, client=client), allow_upload=firewall.allow_upload,
                             saved=saved, render_modes=render_modes)
        fit_camera(server, library.load(preset).pair, clients=False)
        return Dashboard(server, None, [], room=room, firewall=firewall, render_modes=render_modes)
    session = Session(gui=server.gui, scene=server.scene, atomic=server.atomic, library=library, preset=preset,
                      speed=speed, lanes_factory=lanes_factory, animation=animation, view=view,
                      flush=server.flush, present=present, saved=saved)
    session.on_pair_changed = lambda pair: fit_camera(server, pair)
    session.on_reset_view = lambda client: fit_camera(server, session.case.pair, client=client)
    fit_camera(server, session.case.pair, clients=False)
    # the upload button is each browser's own (its acks go to that browser only), the firewall lets it through
    server.on_client_connect(lambda client: session.gear_form.add_upload(client.gui, firewall.allow_upload))
    # shared scene: the cheap mode is that browser's own (fewer frames drawn, lower resolution); the broadcast
    # and every other browser stay as they are
    server.on_client_connect(lambda client: render_modes.attach(client, client.gui))
    room, store = build_shared(server, session, presenter_key=presenter_key, limiter=limiter, state_file=state_file,
                               refuse_close_s=refuse_close_s)
    return Dashboard(server, session, lanes, room=room, store=store, firewall=firewall, render_modes=render_modes)


def saved_settings_store(state_file: str | None):
    """The server's named settings: kept in ``<state file>.saved-settings.json`` beside a state file, else in
    memory only (dashboard/saved_settings.py). A file that cannot be used is named once in the terminal (and in
    the folder's note line), and left as it is."""
    import sys
    from pathlib import Path

    from .saved_settings import SavedSettings

    path = None
    if state_file:
        p = Path(state_file).expanduser()
        path = p.with_name(p.stem + ".saved-settings.json")
    store = SavedSettings(path)
    if store.problem:
        print(f"warning: {store.problem}", file=sys.stderr, flush=True)
    return store


def fit_camera(server, pair, *, clients: bool = True, client=None) -> None:
    """Frame both gears (a new preset can be twice as large): the initial camera, and every open browser's
    (or only ``client``'s: a private sandbox)."""
    ra1, ra2, a = pair.pinion.tip_radius_m, pair.gear.tip_radius_m, pair.a_m
    cx = 0.5 * (a + ra2 - ra1)  # middle of the pair's extent along x
    dist = 1.4 * (a + ra1 + ra2)  # fits a narrow viewport between the docked panels too
    pos, look = (cx, -0.3 * dist, 0.95 * dist), (cx, 0.0, 0.0)
    if client is not None:
        client.camera.position, client.camera.look_at = pos, look
        return
    server.initial_camera.position, server.initial_camera.look_at = pos, look
    server.initial_camera.up = (0.0, 1.0, 0.0)
    if clients:
        for client in server.get_clients().values():
            client.camera.position, client.camera.look_at = pos, look
