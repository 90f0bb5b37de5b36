"""The wire firewall: every message a browser sends passes here before viser sees it.

    fw = Firewall(server, limiter=ClientLimiter(n))      # right after viser.ViserServer(...), before anyone connects
    fw.allow_upload(handle, max_bytes=1_000_000, suffixes=(".toml",))   # the only way an upload gets through

Why a layer in front of viser (viser 1.1.1 has no hook of its own): viser acts on every message type it registered
a handler for, whatever the page shows -- file uploads into any input (its value becomes an ``UploadedFile``), a
share-tunnel request, relayed "form dirty" messages that are broadcast and replayed to late joiners, scene clicks
and drags, localStorage and render replies. So the policy is an ALLOW-list (:data:`ALLOWED`, the one place), checked
on the raw frame before it is decoded into a viser message:

1. frame size (``MAX_FRAME_BYTES``; an opted-in upload part may be bigger, up to its cap);
2. the connection's message budget (a token bucket, ``MESSAGES_PER_S``/``BURST_MESSAGES``); what exceeds it is
   dropped, and sustained excess (``ABUSE_TOKENS`` used up) closes the connection with code 1008;
3. the decoded dict: a known ``type`` in :data:`ALLOWED`, then that type's own check (fields, uuids of inputs that
   exist for this connection, value shapes, text length ``MAX_TEXT_CHARS``);
4. GUI value updates are coalesced per input (the newest value wins) and released at most
   ``GUI_UPDATES_PER_S`` per connection, so a slider flood costs the server one update per tick, not per message.

It also counts *connections* for ``--max-clients`` (viser only counts a client after its first camera message):
one over the limit may send its camera message (a browser then sees the "dashboard full" notice) and nothing else,
and is closed after ``REFUSED_WAIT_S`` if it never does. Typed checks of values (a number for a number input) stay
in :class:`~dashboard.classroom.guard.GuiGuard`, which reports the refusal in the page.

How it hooks in (viser 1.1.1 internals, read from ``infra/_infra.py``): a connect callback on
``server._websock_server`` runs on the event loop for every websocket before its consumer task starts; it replaces
that connection's ``recv`` (the only thing ``_message_consumer`` calls) with :meth:`_Gate.recv`.
"""
from __future__ import annotations

import asyncio
import sys
import threading
import time
from collections import OrderedDict, deque

import msgspec

from .rate_log import RateLimitedLog
from .token_bucket import TokenBucket

# --- the policy: every client -> server message type the dashboard accepts, and nothing else -----------------------
# Recorded from a real Chromium page on the dashboard (load, slider clicks and drags, typing, buttons, checkboxes,
# dropdowns, camera orbit/zoom, a file download, a resize): it sends ViewerCameraMessage and GuiUpdateMessage only.
# Uploads are listed because the mechanism exists, but a transfer is refused unless its input opted in. A private
# page also answers the server's localStorage read (its sandbox key), which viser sends it once after connecting.
ALLOWED = {
    "ViewerCameraMessage": "_check_camera",
    "GuiUpdateMessage": "_check_gui_update",
    "FileTransferStartUpload": "_check_upload_start",
    "FileTransferPart": "_check_upload_part",
    # the answer to the server's read of the page's localStorage (a private sandbox's key, classroom/keep.py)
    "LocalStorageGetItemResponseMessage": "_check_storage_reply",
}

MAX_FRAME_BYTES = 16_384  # why: a camera message is ~220 B, a GUI update ~100 B plus its text
MAX_TEXT_CHARS = 200  # why: the longest text a dashboard input takes (the presenter key) is far shorter
MAX_UUID_CHARS = 64
MAX_LIST_ITEMS = 16  # vector inputs (rgb, vector3, multi-slider): a handful of numbers
MESSAGES_PER_S, BURST_MESSAGES = 200.0, 400.0  # why: a browser sends <= 60 camera + 20 GUI messages a second
ABUSE_TOKENS, ABUSE_REFILL_PER_S = 1000.0, 100.0  # dropped messages tolerated before the connection is closed
GUI_UPDATES_PER_S, GUI_BURST = 20.0, 5.0  # why: the browser itself throttles inputs to 20 Hz
PENALTY_MAX_S = 30.0  # a new connection from an address cut off for flooding waits 2, 4, 8 ... up to this
PENALTY_MEMORY_S = 120.0  # an address's strikes are forgotten after this long without one
REFUSED_WAIT_S = 3.0  # an over-the-limit connection that sends no camera message is closed after this
UPLOAD_MAX_BYTES = 1_000_000  # default cap of an opted-in upload
CLOSE_POLICY = 1008  # websocket close code "policy violation"


class _Upload:
    __slots__ = ("uuid", "max_bytes", "suffixes", "mime_types")

    def __init__(self, uuid, max_bytes, suffixes, mime_types):
        self.uuid, self.max_bytes, self.suffixes, self.mime_types = uuid, max_bytes, suffixes, mime_types


class Firewall:
    """The allow-list in front of viser for one server (see the module docstring).

    Args:
        server: the ``viser.ViserServer``, before any client connects.
        limiter: a :class:`~dashboard.classroom.client_limit.ClientLimiter` that counts connections (or None).
        log: where one-line reports go (rate-limited per kind); default standard error.
    """

    def __init__(self, server, *, limiter=None, log: RateLimitedLog | None = None):
        self.server, self.limiter = server, limiter
        self.log = log or RateLimitedLog(sys.stderr)
        self.gates: dict = {}
        self.uploads: dict[str, _Upload] = {}
        self.reports: dict = {}  # input uuid -> check(value) -> "" or why not (a page script's hidden report)
        self.dropped: dict[str, int] = {}  # reason -> count (for tests and the benchmark)
        self.disconnected = 0
        self._strikes: dict[str, tuple[int, float]] = {}  # remote address -> (flood cut-offs, when the last was)
        self._lock = threading.Lock()
        ws = server._websock_server
        ws.on_client_connect(self._opened)
        ws.on_client_disconnect(self._closed)

    # --- opt-in uploads ---
    def allow_upload(self, handle, *, max_bytes: int = UPLOAD_MAX_BYTES, suffixes=(".toml",),
                     mime_types=None) -> None:
        """Let uploads into this one input (an upload button) through, at most ``max_bytes``, a file name ending in
        one of ``suffixes`` (case-insensitive) and, if given, a MIME type among ``mime_types``. Put the input on a
        ``client.gui``: viser broadcasts the upload's acks on the GUI's channel (a ``server.gui`` upload's acks would
        reach every viewer)."""
        uuid = handle._impl.uuid
        self.uploads[uuid] = _Upload(uuid, int(max_bytes), tuple(s.lower() for s in suffixes),
                                     None if mime_types is None else tuple(mime_types))

    def allow_report(self, handle, check) -> None:
        """Admit a value into this hidden text input (a page script's report) only if ``check(value)`` returns ""
        (else the reason, logged): the report's fields are checked before viser applies it."""
        self.reports[handle._impl.uuid] = check

    def forget_report(self, uuid: str) -> None:
        """The report input is gone (its browser left)."""
        self.reports.pop(uuid, None)

    # --- connections ---
    async def _opened(self, conn) -> None:
        cid = conn.client_id
        ws = self.server._websock_server._live_connections.get(cid)
        if ws is None:
            return
        delay_s = self._penalty_s(ws)
        if delay_s > 0:  # before viser sends this connection the whole GUI (~2 MB): reconnecting to flood is slow
            self.log.line("penalty", f"firewall: connection {cid} from an address cut off for flooding waits "
                                     f"{delay_s:.0f} s")
            await asyncio.sleep(delay_s)
        admitted = self.limiter.open_connection(cid) if self.limiter is not None else True
        gate = _Gate(self, cid, ws, admitted=admitted)
        with self._lock:
            self.gates[cid] = gate
        if not admitted:
            self.note("refused", cid, "over the --max-clients limit")
            gate.close_later(REFUSED_WAIT_S, only_if_no_camera=True)
            gate.close_later(REFUSED_WAIT_S + 30.0)  # backstop: the "full" page closes it much sooner

    def _closed(self, conn) -> None:
        with self._lock:
            gate = self.gates.pop(conn.client_id, None)
        if gate is not None:
            gate.uploads.clear()
        if self.limiter is not None:
            self.limiter.close_connection(conn.client_id)

    def _address(self, ws) -> str:
        try:
            return str(ws.remote_address[0])
        except Exception:
            return "?"

    def _penalty_s(self, ws) -> float:
        """Back-off for a new connection from an address whose connection was cut off for flooding. A delay, not a
        refusal: behind a proxy every browser has the proxy's address (per-address limits belong in the proxy)."""
        with self._lock:
            strikes, last = self._strikes.get(self._address(ws), (0, 0.0))
        if strikes == 0 or time.monotonic() - last > PENALTY_MEMORY_S:
            return 0.0
        return min(PENALTY_MAX_S, 2.0 ** strikes) - (time.monotonic() - last)

    def strike(self, ws) -> None:
        addr = self._address(ws)
        with self._lock:
            strikes, last = self._strikes.get(addr, (0, 0.0))
            if time.monotonic() - last > PENALTY_MEMORY_S:
                strikes = 0
            self._strikes[addr] = (strikes + 1, time.monotonic())

    def note(self, reason: str, cid, detail: str = "") -> None:
        """Count a dropped message and report it (one line per reason and interval, with a count of repeats)."""
        with self._lock:
            self.dropped[reason] = self.dropped.get(reason, 0) + 1
        self.log.line(reason, f"firewall: {reason} (connection {cid}{': ' + detail if detail else ''})")

    # --- lookups used by the checks ---
    def input_handle(self, cid, uuid):
        """The input ``uuid`` names, in the shared GUI or this connection's own one; None if neither has it."""
        h = self.server.gui._gui_input_handle_from_uuid.get(uuid)
        if h is not None:
            return h
        client = self.server._connected_clients.get(cid)
        return None if client is None else client.gui._gui_input_handle_from_uuid.get(uuid)


def _scalar_ok(v) -> bool:
    if v is None or isinstance(v, (bool, int, float)):
        return True
    return isinstance(v, str) and len(v) <= MAX_TEXT_CHARS


def _numbers(v, n: int) -> bool:
    return (isinstance(v, (list, tuple)) and len(v) == n
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v))


class _Gate:
    """One connection's inbound side: checks, budget, coalescing; its ``recv`` replaces the websocket's."""

    def __init__(self, fw: Firewall, cid, ws, *, admitted: bool):
        self.fw, self.cid, self.ws, self.admitted = fw, cid, ws, admitted
        self.budget = TokenBucket(MESSAGES_PER_S, BURST_MESSAGES)
        self.abuse = TokenBucket(ABUSE_REFILL_PER_S, ABUSE_TOKENS)
        self.gui_budget = TokenBucket(GUI_UPDATES_PER_S, GUI_BURST)
        self.ready: deque = deque()  # raw frames to hand to viser, in order
        self.pending: OrderedDict = OrderedDict()  # input uuid -> newest raw GuiUpdate frame
        self.uploads: dict = {}  # transfer uuid -> [upload policy, bytes declared, parts declared, bytes seen]
        self.saw_camera = False
        self.closing = False
        self._real_recv = ws.recv
        self._wake = asyncio.Event()
        self._ended: BaseException | None = None
        ws.recv = self.recv
        self._reader = asyncio.get_running_loop().create_task(self._read())

    # --- what viser's consumer calls ---
    async def recv(self, decode=None):
        while True:
            if self.ready:
                return self.ready.popleft()
            wait = None
            if self.pending:
                wait = self.gui_budget.wait_s()
                if wait <= 0.0 and self.gui_budget.take():
                    return self.pending.popitem(last=False)[1]
            if self._ended is not None:
                raise self._ended
            self._wake.clear()
            if wait is None:
                await self._wake.wait()
            else:
                try:
                    await asyncio.wait_for(self._wake.wait(), timeout=max(wait, 0.001))
                except asyncio.TimeoutError:
                    pass

    async def _read(self) -> None:
        try:
            while True:
                raw = await self._real_recv()
                if not self.closing:
                    self._inspect(raw)
                self._wake.set()
        except BaseException as exc:  # ConnectionClosed (or cancellation): viser's consumer must see it
            self._ended = exc
            self._wake.set()

    # --- the checks ---
    def _inspect(self, raw) -> None:
        fw = self.fw
        if not self.budget.take():
            self._drop("over the message budget", "")
            return
        if not isinstance(raw, (bytes, bytearray)):
            self._drop("text frame", "")
            return
        limit = MAX_FRAME_BYTES + (max((u[0].max_bytes for u in self.uploads.values()), default=0))
        if len(raw) > limit:
            self._drop("frame too large", f"{len(raw)} bytes > {limit}")
            return
        try:
            msg = msgspec.msgpack.decode(raw)
        except Exception:
            self._drop("not msgpack", "")
            return
        kind = msg.get("type") if isinstance(msg, dict) else None
        check = ALLOWED.get(kind) if isinstance(kind, str) else None
        if check is None:
            self._drop("message type not allowed", str(kind)[:40])
            return
        if not self.admitted and kind != "ViewerCameraMessage":
            self._drop("connection over the limit", kind)
            return
        why = getattr(self, check)(msg, len(raw))
        if why:
            self._drop(f"{kind} refused", why)
            return
        if kind == "GuiUpdateMessage":
            self.pending[msg["uuid"]] = raw  # newest wins, first position kept
        else:
            self.ready.append(raw)

    def _drop(self, reason: str, detail: str) -> None:
        self.fw.note(reason, self.cid, detail)
        if not self.abuse.take() and not self.closing:
            self.fw.disconnected += 1
            self.fw.log.line("disconnect", f"firewall: closing connection {self.cid}: sustained flood of refused "
                                           f"or excess messages")
            self.fw.strike(self.ws)
            self.close_now("too many messages")

    def _check_camera(self, msg, size) -> str:
        for key, n in (("wxyz", 4), ("position", 3), ("look_at", 3), ("up_direction", 3)):
            if not _numbers(msg.get(key), n):
                return f"{key} must be {n} numbers"
        for key in ("fov", "near", "far", "image_height", "image_width"):
            v = msg.get(key)
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                return f"{key} must be a number"
        if set(msg) - {"type", "wxyz", "position", "fov", "near", "far", "image_height", "image_width",
                       "look_at", "up_direction"}:
            return "unknown fields"
        self.saw_camera = True
        return ""

    def _check_gui_update(self, msg, size) -> str:
        uuid, updates = msg.get("uuid"), msg.get("updates")
        if not isinstance(uuid, str) or len(uuid) > MAX_UUID_CHARS or set(msg) != {"type", "uuid", "updates"}:
            return "malformed"
        if not isinstance(updates, dict) or set(updates) != {"value"}:
            return "only a value may be sent"
        if self.fw.input_handle(self.cid, uuid) is None:
            return "no such input"
        if uuid in self.fw.uploads:
            return "an upload input takes files only"
        v = updates["value"]
        check = self.fw.reports.get(uuid)
        if check is not None:
            return "a report is text" if not isinstance(v, str) else check(v)[:120]
        if isinstance(v, (list, tuple)):
            if len(v) > MAX_LIST_ITEMS or not all(_scalar_ok(x) and not isinstance(x, str) for x in v):
                return "value must be a few numbers"
        elif not _scalar_ok(v):
            return f"value must be a number, on/off or text of at most {MAX_TEXT_CHARS} characters"
        return ""

    def _check_storage_reply(self, msg, size) -> str:
        """A short text or nothing: viser hands it only to a read waiting for that request_uuid; the keeper
        looks up only a string of its keys' form."""
        if set(msg) != {"type", "value", "error", "request_uuid"} or not isinstance(msg["request_uuid"], str) \
                or len(msg["request_uuid"]) > MAX_UUID_CHARS:
            return "malformed"
        for key, most in (("value", MAX_UUID_CHARS), ("error", MAX_TEXT_CHARS)):
            if msg[key] is not None and not (isinstance(msg[key], str) and len(msg[key]) <= most):
                return f"{key} must be a text of at most {most} characters, or nothing"
        return ""

    def _check_upload_start(self, msg, size) -> str:
        up = self.fw.uploads.get(msg.get("source_component_uuid"))
        if up is None:
            return "this input takes no uploads"
        if self.fw.input_handle(self.cid, up.uuid) is None:
            return "no such input"
        name, mime = msg.get("filename"), msg.get("mime_type")
        n_bytes, n_parts, tid = msg.get("size_bytes"), msg.get("part_count"), msg.get("transfer_uuid")
        if not (isinstance(tid, str) and len(tid) <= MAX_UUID_CHARS and isinstance(name, str)
                and len(name) <= MAX_TEXT_CHARS and isinstance(mime, str) and len(mime) <= MAX_TEXT_CHARS
                and isinstance(n_bytes, int) and isinstance(n_parts, int) and not isinstance(n_bytes, bool)):
            return "malformed"
        if not 0 <= n_bytes <= up.max_bytes:
            return f"size {n_bytes} bytes: at most {up.max_bytes}"
        if not (0 <= n_parts <= max(1, n_bytes)) or (n_bytes > 0 and n_parts == 0):
            return "part count does not fit the size"
        if not name.lower().endswith(up.suffixes):
            return f"file name must end in {' or '.join(up.suffixes)}"
        if up.mime_types is not None and mime not in up.mime_types:
            return f"type {mime[:40]!r} not accepted"
        if self.uploads:
            return "one upload at a time"
        self.uploads[tid] = [up, n_bytes, n_parts, 0]
        return ""

    def _check_upload_part(self, msg, size) -> str:
        tid, content, idx = msg.get("transfer_uuid"), msg.get("content"), msg.get("part_index")
        state = self.uploads.get(tid) if isinstance(tid, str) else None
        if state is None:
            return "no upload in progress"
        up, n_bytes, n_parts, seen = state
        if msg.get("source_component_uuid") != up.uuid or not isinstance(content, bytes) or not isinstance(idx, int):
            return "malformed"
        if seen + len(content) > n_bytes or not 0 <= idx < n_parts:
            self.uploads.pop(tid, None)
            return "more data than declared"
        state[3] = seen + len(content)
        if idx == n_parts - 1 or state[3] == n_bytes:
            self.uploads.pop(tid, None)  # viser finishes the file; the next upload may start
        return ""

    # --- closing ---
    def close_now(self, reason: str) -> None:
        self.closing = True
        self.ready.clear()
        self.pending.clear()
        asyncio.get_running_loop().create_task(self.ws.close(CLOSE_POLICY, reason))

    def close_later(self, delay_s: float, *, only_if_no_camera: bool = False) -> None:
        def fire():
            if self.closing or (only_if_no_camera and self.saw_camera):
                return
            self.close_now("dashboard full")
        asyncio.get_running_loop().call_later(delay_s, fire)
