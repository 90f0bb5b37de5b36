"""Exports one at a time: a bound on what a burst of export clicks can make the server hold.

An HTML export inlines plotly.js (≈ 4.8 MB) and, while it is built and sent, exists in about eight copies (plotly's
template, the page string, its UTF-8 bytes, viser's 1 MB parts, each part's serialized message): ≈ 30 MB. viser
runs every click on its 32-thread pool, so 30 quick clicks built 30 exports at once: 71 → 1045 MB, kept after
(see dashboard/memory.py). Here:

* all exports of the server are built by ONE thread, one after the other (a queue, not a refusal: thirty students
  clicking at the end of a lesson all get their file, a fraction of a second apart);
* a client has at most one export queued or being built, and none while its previous download is still in its
  viser send buffer (a client that does not read cannot make the server stack files for it); its other clicks
  are dropped: the file on its way is the answer;
* after each export the freed memory is handed back (dashboard/memory.py).

So the extra memory of exports is one export's worth, plus one queued job (a closure, no data) per client.
"""
from __future__ import annotations

import collections
import threading
import traceback
from typing import Callable, Hashable

from .memory import release_free_memory


def download_pending(client) -> bool:
    """Whether a file sent to this viser client is still waiting in its send buffer (not yet handed to the socket)."""
    conn = getattr(client, "_websock_connection", None)
    if conn is None:
        return False
    from viser import _messages

    buf = conn.get_message_buffer()
    with buf.buffer_lock:
        return any(isinstance(m, (_messages.FileTransferPart, _messages.FileTransferStartDownload))
                   for m in buf.message_from_id.values())


class ExportGate:
    """A single export thread with at most one job per client.

    Args:
        busy: ``busy(client) -> bool``: the client's previous download is still on its way (default
            :func:`download_pending`).
        after_each: called after every job (default: give freed memory back to the OS).
    """

    def __init__(self, *, busy: Callable = download_pending, after_each: Callable = release_free_memory):
        self._busy, self._after = busy, after_each
        self._cond = threading.Condition()
        self._queue: collections.deque = collections.deque()
        self._pending: set = set()  # clients with a job queued or running
        self._thread: threading.Thread | None = None
        self.done = self.dropped = 0

    def submit(self, client_key: Hashable, client, job: Callable[[], None]) -> bool:
        """Queue ``job`` for this client; False (and nothing queued) while it has one pending or a download
        still on its way."""
        with self._cond:
            if client_key in self._pending or self._busy(client):
                self.dropped += 1
                return False
            self._pending.add(client_key)
            self._queue.append((client_key, job))
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, daemon=True, name="export")
                self._thread.start()
            self._cond.notify()
        return True

    def pending(self) -> int:
        with self._cond:
            return len(self._pending)

    def _run(self) -> None:
        while True:
            with self._cond:
                while not self._queue:
                    self._cond.wait()
                key, job = self._queue.popleft()
            try:
                job()
            except Exception:  # an export must never stop the others
                traceback.print_exc()
            finally:
                del job  # the job's file is freed before the arenas are trimmed
                with self._cond:
                    self._pending.discard(key)
                    self.done += 1
                try:
                    self._after()
                except Exception:
                    traceback.print_exc()


def warm_up() -> None:
    """Load what the first HTML export needs (plotly's HTML writer: ~100 modules, ~14 MB) at server start, so
    the memory an export adds is the same for the first and the hundredth (a one-time cost, paid up front)."""
    from . import figures as F
    from .export import figures_html

    fig = F.empty("warm-up")
    fig.add_trace(dict(type="scatter", x=[0.0], y=[0.0], mode="lines+markers")).line(0.0)  # their validators, once
    figures_html([("warm-up", fig)])
    release_free_memory()


GATE = ExportGate()  # one per server process: every Session (shared or private) exports through it
