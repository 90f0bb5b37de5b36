"""A private sandbox that survives a page reload: a per-browser key in the browser's localStorage.

Design (viser 1.1.1, no monkeypatching): viser exposes no cookie, URL or other per-browser identity to the server,
but its public ``client.local_storage`` reads and writes the page's localStorage (per browser profile and origin,
kept across reloads and restarts of the browser). Each sandbox reads ``KEY_NAME`` there (asked as the sandbox is
being built, applied once it is built):

* a key this server knows and no open sandbox holds: the sandbox takes that key and its last settings (Case and
  Settings) are applied, so a reload comes back where it was, without typing anything;
* a known key that another open sandbox holds (a second tab of the same browser, or a reload whose old
  connection has not closed yet): the settings are copied, and this sandbox gets a fresh key;
* nothing, an unknown or expired key, a malformed value, a browser that blocks localStorage or does not answer
  in ``READ_TIMEOUT_S``: a fresh key; the sandbox starts from the preset.

Then the sandbox's key is written back to localStorage. The key is 128 random bits (``secrets``), never shown or
logged; what a browser answers is data: only a string of the key's form is looked up. Kept server-side in memory
only (a server restart forgets them): the last accepted (Case, Settings) of each key, at most ``MAX_KEYS`` keys
(the least recently used goes first) and for ``TTL_S`` after their last use. Whoever holds a key gets that
sandbox's settings (they are not secret in a lab; the key is as hard to guess as the presenter key).
"""
from __future__ import annotations

import re
import secrets
import threading
import time
from collections import OrderedDict
from typing import Callable

KEY_NAME = "spurdyn.session"
MAX_KEYS = 200
TTL_S = 24 * 3600.0
READ_TIMEOUT_S = 5.0
_KEY_FORM = re.compile(r"[A-Za-z0-9_-]{22}")  # secrets.token_urlsafe(16)


def new_key() -> str:
    return secrets.token_urlsafe(16)


class SessionKeeper:
    """Keys → the last (Case, Settings) of a private sandbox; bounded by count (LRU) and age."""

    def __init__(self, *, max_keys: int = MAX_KEYS, ttl_s: float = TTL_S, clock=time.monotonic):
        self.max_keys, self.ttl_s, self._clock = max_keys, ttl_s, clock
        self._lock = threading.Lock()
        self._kept: OrderedDict[str, tuple[float, object]] = OrderedDict()  # key -> (last use, (case, settings))
        self._live: dict[str, int] = {}  # key -> the client id of the open sandbox holding it

    def _expire(self, now: float) -> None:
        while self._kept:
            key, (used, _) = next(iter(self._kept.items()))
            if now - used <= self.ttl_s and len(self._kept) <= self.max_keys:
                break
            self._kept.pop(key)

    def claim(self, cid: int, stored) -> tuple[str, object]:
        """(the key sandbox ``cid`` holds from now on, the (case, settings) to restore or None), for the value
        its browser's localStorage gave (anything: only a string of the key's form is looked up)."""
        now = self._clock()
        with self._lock:
            self._expire(now)
            found = None
            if isinstance(stored, str) and _KEY_FORM.fullmatch(stored) and stored in self._kept:
                found = self._kept[stored][1]
                self._kept.move_to_end(stored)
                self._kept[stored] = (now, found)
            key = stored if found is not None and stored not in self._live else new_key()
            self._live[key] = cid
            return key, found

    def update(self, key: str, kept) -> None:
        """The sandbox holding ``key`` has these (case, settings) now."""
        now = self._clock()
        with self._lock:
            self._kept[key] = (now, kept)
            self._kept.move_to_end(key)
            self._expire(now)

    def release(self, key: str, cid: int) -> None:
        """The sandbox left: its key stays known (a reload claims it), no longer held."""
        now = self._clock()
        with self._lock:
            if self._live.get(key) == cid:
                del self._live[key]
            if key in self._kept:
                self._kept[key] = (now, self._kept[key][1])
                self._kept.move_to_end(key)

    def __len__(self) -> int:
        with self._lock:
            return len(self._kept)


class SandboxKeep:
    """One private sandbox's key. Built *before* the sandbox: the read of the browser's key is sent at once, so
    the page answers it before the sandbox's GUI and first plots reach it (asked after them, the answer waited
    behind their rendering: 14 s at a load of 4 on 2 cores). ``attach(session, restore)`` once the sandbox is
    built: the key is claimed, written back, its settings restored with ``restore(kept)``, and the sandbox's later
    settings kept under it. ``release()`` on the disconnect."""

    def __init__(self, keeper: SessionKeeper, client, *, read_timeout_s: float = READ_TIMEOUT_S,
                 build_timeout_s: float = 120.0):
        self.keeper, self.client = keeper, client
        self._read_timeout_s, self._build_timeout_s = read_timeout_s, build_timeout_s
        self._lock = threading.Lock()
        self._attached = threading.Event()
        self._session, self._restore = None, None
        self.key, self._gone = None, False
        self.thread = threading.Thread(target=self._run, name=f"keep-{client.client_id}", daemon=True)
        self.thread.start()

    def attach(self, session, restore: Callable) -> None:
        self._session, self._restore = session, restore
        self._attached.set()

    def _run(self) -> None:
        client = self.client
        try:
            stored = client.local_storage.get_item(KEY_NAME, timeout=self._read_timeout_s)
        except (RuntimeError, TimeoutError):  # blocked storage, no answer, or the tab already left
            stored = None
        if not self._attached.wait(self._build_timeout_s):  # the sandbox was never built
            return
        key, kept = self.keeper.claim(client.client_id, stored)
        with self._lock:
            self.key, gone = key, self._gone
        if gone:  # it left while its browser was being asked
            self.keeper.release(key, client.client_id)
            return
        session = self._session
        # from here on every accepted setting of this sandbox is kept under its key (the restore's too)
        session.on_settings = lambda settings: self.keeper.update(key, (session.state.case, settings))
        try:
            client.local_storage.set_item(KEY_NAME, key)
            client.flush()
        except Exception:  # the tab left in between: nothing to tell it
            pass
        if kept is not None:
            self._restore(kept)

    def release(self) -> None:
        with self._lock:
            self._gone, key = True, self.key
        if key is not None:
            self.keeper.release(key, self.client.client_id)
