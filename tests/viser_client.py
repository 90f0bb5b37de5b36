"""A websocket client that speaks viser 1.1.1's protocol, for load, fault and access tests (no browser).

Wire format, read from viser's source (``infra/_infra.py``: ``_message_producer`` / ``_message_consumer``):

* handshake: a websocket on the page's own URL with the subprotocol ``f"viser-v{viser.__version__}"``; any other
  version is closed by the server with code 1002.
* server → client, one binary frame per message window (~1/60 s):
  ``[u64 LE decompressed size][u64 LE compressed size][zstd(msgpack)][pad to 8][raw numpy buffers]``. The msgpack
  is ``{"messages": [...], "timestampSec": float, "binaryBufferLengths": [...]}`` and each message is a dict with
  ``"type"`` (the Python class name, e.g. ``GuiSliderMessage``) and its dataclass fields; numpy arrays are
  placeholders ``{"__binary_index": i, "dtype": "<f4"}`` into the trailing buffers (not needed here).
* client → server: one binary frame per message, plain msgpack of the same dict form (no zstd), e.g.
  ``{"type": "GuiUpdateMessage", "uuid": ..., "updates": {"value": 1.2}}``.
* a connection becomes a viser *client* (``server.get_clients()``, ``on_client_connect``) only after its first
  ``ViewerCameraMessage``; :class:`RawClient` sends one unless ``camera=False`` (a bare reader).

Everything runs on one asyncio loop in a background thread (:class:`Loop`), so a test can hold 30 clients cheaply
and call them synchronously: ``loop.run(client.connect())``.
"""
from __future__ import annotations

import asyncio
import json
import re
import threading
import time
import weakref
from dataclasses import dataclass, field

import msgspec.msgpack
import viser
import websockets
import zstandard

SUBPROTOCOL = f"viser-v{viser.__version__}"
_TITLE = re.compile(r'"text":\s*"([^"]*)"')


def decode_frame(data: bytes) -> list[dict]:
    """The messages of one server → client frame (binary buffers left as placeholders)."""
    n_raw = int.from_bytes(data[0:8], "little")
    n_comp = int.from_bytes(data[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(data[16:16 + n_comp], max_output_size=n_raw)
    return list(msgspec.msgpack.decode(inner)["messages"])


def encode_message(msg: dict) -> bytes:
    """A client → server frame."""
    return msgspec.msgpack.encode(msg)


def camera_message(width: int = 1280, height: int = 800) -> dict:
    return {"type": "ViewerCameraMessage", "wxyz": (1.0, 0.0, 0.0, 0.0), "position": (0.0, 0.0, 1.0),
            "fov": 0.9, "near": 0.01, "far": 100.0, "image_height": height, "image_width": width,
            "look_at": (0.0, 0.0, 0.0), "up_direction": (0.0, 1.0, 0.0)}


def plot_title(plotly_json: str) -> str:
    """The figure title of a plotly JSON string (the first "text" in the layout's title), '' if none."""
    i = plotly_json.find('"title"', plotly_json.find('"layout"'))
    if i < 0:
        return ""
    m = _TITLE.search(plotly_json, i)
    return json.loads(f'"{m.group(1)}"') if m else ""


@dataclass
class Component:
    uuid: str
    type: str  # e.g. GuiSliderMessage
    label: str
    props: dict = field(default_factory=dict)
    value: object = None

    @property
    def text(self) -> str:
        """A markdown element's content (viser sends the parsed markdown as the ``_markdown`` prop)."""
        return str(self.props.get("_markdown", self.props.get("content", "")))


class RawClient:
    """One viser connection: keeps a mirror of the GUI (uuid → Component) and timestamps of plot updates.

    Attributes:
        components: uuid → Component, created by the server's Gui*Message, updated by GuiUpdateMessage.
        plot_updates: list of (perf_counter time, uuid, title) for every plotly figure received.
        close_code: the websocket close code once the server closed the connection (None while open).
        errors: decode errors (must stay empty).
    """

    def __init__(self, url: str, *, camera: bool = True, name: str = "", source_ip: str | None = None):
        self.url = url.replace("http://", "ws://").replace("https://", "wss://")
        self.source_ip = source_ip  # e.g. "127.0.0.2": another remote address on loopback (Linux routes 127/8)
        self.camera, self.name = camera, name
        self.components: dict[str, Component] = {}
        self.plot_updates: list[tuple[float, str, str]] = []
        self.markdown_updates: list[tuple[float, str, str]] = []
        self.notifications: list[dict] = []
        self.n_frames = self.n_bytes = 0
        self.close_code: int | None = None
        self.close_reason = ""
        self.errors: list[str] = []
        self.replay_done = asyncio.Event()
        self._ws = None
        self._task: asyncio.Task | None = None
        self.loop: asyncio.AbstractEventLoop | None = None  # the event loop it was connected on

    async def connect(self, timeout_s: float = 30.0) -> "RawClient":
        extra = {"local_addr": (self.source_ip, 0)} if self.source_ip else {}
        self._ws = await websockets.connect(self.url, subprotocols=[SUBPROTOCOL], max_size=None,
                                            open_timeout=timeout_s, compression=None, **extra)
        self.loop = asyncio.get_running_loop()
        self._task = self.loop.create_task(self._reader())
        _OPEN.add(self)
        if self.camera:
            await self.send(camera_message())
        return self

    async def send(self, msg: dict) -> None:
        await self._ws.send(encode_message(msg))

    async def set_value(self, uuid: str, value) -> float:
        """Send a GUI value change as a browser would; returns the perf_counter time it was sent."""
        t = time.perf_counter()
        await self.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})
        return t

    async def click(self, uuid: str) -> None:
        await self.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": True}})

    async def close(self) -> None:
        if self._ws is not None:
            await self._ws.close()
        if self._task is not None:
            try:
                await asyncio.wait_for(self._task, 5)
            except (asyncio.TimeoutError, Exception):
                self._task.cancel()

    async def close_socket(self, timeout_s: float = 2.0) -> None:
        """The closing handshake if the server answers within ``timeout_s``, else the TCP connection dropped."""
        if self._ws is None:
            return
        try:
            await asyncio.wait_for(self._ws.close(), timeout_s)
        except Exception:
            self.abort()

    def abort(self) -> None:
        """Drop the TCP connection without a closing handshake (a browser tab killed, a cable pulled)."""
        if self._ws is not None:
            self._ws.transport.abort()

    @property
    def closed(self) -> bool:
        return self._task is not None and self._task.done()

    async def _reader(self) -> None:
        try:
            async for data in self._ws:
                t = time.perf_counter()
                if not isinstance(data, bytes):
                    continue
                self.n_frames += 1
                self.n_bytes += len(data)
                try:
                    for m in decode_frame(data):
                        self._apply(t, m)
                except Exception as exc:  # a protocol we do not understand is a test failure
                    self.errors.append(f"{type(exc).__name__}: {exc}")
        except websockets.ConnectionClosed:
            pass
        finally:
            if self._ws is not None:
                self.close_code = self._ws.close_code
                self.close_reason = self._ws.close_reason or ""

    def _apply(self, t: float, m: dict) -> None:
        kind = m.get("type", "")
        if kind == "ReplayDoneMessage":
            self.replay_done.set()
        elif kind == "GuiUpdateMessage":
            c = self.components.get(m["uuid"])
            if c is None:
                return
            for k, v in m["updates"].items():
                if k == "value":
                    c.value = v
                else:
                    c.props[k] = v
            self._record(t, c, m["updates"])
        elif kind == "GuiRemoveMessage":
            self.components.pop(m["uuid"], None)
        elif kind == "NotificationMessage":
            self.notifications.append(m)
        elif kind.startswith("Gui") and "uuid" in m and isinstance(m.get("props"), dict):
            props = dict(m["props"])
            c = Component(m["uuid"], kind, str(props.get("label", "")), props, m.get("value"))
            self.components[c.uuid] = c
            self._record(t, c, props)

    def _record(self, t: float, c: Component, updates: dict) -> None:
        if "_plotly_json_str" in updates:
            self.plot_updates.append((t, c.uuid, plot_title(updates["_plotly_json_str"])))
        if "_markdown" in updates and c.type == "GuiMarkdownMessage":
            self.markdown_updates.append((t, c.uuid, updates["_markdown"]))

    # --- lookups ---
    def find(self, label: str, type_: str | None = None) -> Component:
        """The component whose label is ``label`` (KeyError listing the labels otherwise)."""
        hits = [c for c in self.components.values() if c.label == label and (type_ is None or c.type == type_)]
        if not hits:
            raise KeyError(f"no GUI component labelled {label!r}; have {sorted({c.label for c in self.components.values()})}")
        return hits[0]

    def has(self, label: str) -> bool:
        return any(c.label == label for c in self.components.values())

    def markdown_containing(self, text: str) -> list[Component]:
        return [c for c in self.components.values() if c.type == "GuiMarkdownMessage" and text in c.text]

    def status(self) -> str:
        """The dashboard's status line (the markdown that starts "**Status:**"), or "" before it arrived."""
        hits = self.markdown_containing("Status:")
        return hits[0].text if hits else ""

    def all_text(self) -> str:
        """Every string the page received (labels, markdown, values, hints): to check a secret never appears."""
        return json.dumps([[c.label, c.props, c.value] for c in self.components.values()], default=str)


_OPEN: "weakref.WeakSet[RawClient]" = weakref.WeakSet()  # every connected client, for Loop.close


class Loop:
    """An asyncio loop in a daemon thread; ``run(coro, timeout)`` runs a coroutine on it from sync code."""

    def __init__(self):
        self.loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self.loop.run_forever, daemon=True, name="viser-client-loop")
        self._thread.start()

    def run(self, coro, timeout: float = 60.0):
        return asyncio.run_coroutine_threadsafe(coro, self.loop).result(timeout)

    def submit(self, coro):
        return asyncio.run_coroutine_threadsafe(coro, self.loop)

    def call(self, fn, *args):
        """Run a plain function on the loop thread (to read client state without races)."""
        async def _c():
            return fn(*args)
        return self.run(_c())

    def wait(self, predicate, timeout_s: float = 30.0) -> bool:
        """From sync code: poll ``predicate()`` on the loop thread until true or the timeout (see wait_until)."""
        return self.run(wait_until(predicate, timeout_s), timeout=timeout_s + 10)

    def close(self) -> None:
        """Close every connection and task on the loop, then stop it (no 'Event loop is closed' noise)."""
        async def _shutdown():
            # Close the sockets first: a cancelled reader leaves its TCP connection open, and viser's stop() then
            # waits out its 1 s + 5 s joins for a handshake that never comes (6 s per in-process server).
            here = asyncio.get_running_loop()
            await asyncio.gather(*(c.close_socket() for c in list(_OPEN) if c.loop is here), return_exceptions=True)
            me = asyncio.current_task()
            tasks = [t for t in asyncio.all_tasks() if t is not me]
            for t in tasks:
                t.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)
        try:
            self.run(_shutdown(), timeout=10)
        except Exception:
            pass
        self.loop.call_soon_threadsafe(self.loop.stop)
        self._thread.join(timeout=5)
        self.loop.close()


async def wait_until(predicate, timeout_s: float = 30.0, interval_s: float = 0.05) -> bool:
    """Poll ``predicate()`` on the loop until true or the timeout; returns the last value."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        await asyncio.sleep(interval_s)
    return bool(predicate())


def connect_many(loop: Loop, url: str, n: int, *, camera: bool = True, timeout_s: float = 60.0) -> list[RawClient]:
    """Open ``n`` clients at once and wait until each has the server's replay (the whole GUI)."""
    async def _go():
        clients = [RawClient(url, camera=camera, name=f"raw{i}") for i in range(n)]
        await asyncio.gather(*(c.connect() for c in clients))
        await asyncio.wait_for(asyncio.gather(*(c.replay_done.wait() for c in clients)), timeout_s)
        return clients
    return loop.run(_go(), timeout=timeout_s + 30)
