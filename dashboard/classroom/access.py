"""Presenter control for the shared mode: the key, a lock-out against guessing, the current presenter, hand-over.

No viser here. What holds it on the wire is :class:`~dashboard.classroom.guard.GuiGuard` (viser 1.1.1 has no
authentication of its own): it drops protected updates from anyone but the presenter before viser applies them.

Where the key lives: only in this process's memory and, if generated, printed once to the terminal. The unlock
box is a *per-client* text field (``client.gui``): what a viewer types there travels between that browser and
the server only, never into the shared GUI state that every client receives, and it is cleared after each try.

Guessing. A wrong key is counted against the *remote address* it came from (not the
connection: reconnecting used to reset the count, ≈ 82 guesses a second) and against one *server-wide* budget:

* per address: ``free_attempts`` wrong keys, then a lock-out that doubles with each further wrong key
  (``backoff_start_s`` … ``backoff_max_s``); forgotten ``forget_s`` after the last wrong key or on success.
* server-wide: a bucket of ``server_burst`` wrong keys refilled at one per ``server_refill_s``. Many addresses
  together get at most that (10 a minute by default), however many they are.

The trade-off: one address cannot exhaust the server-wide bucket alone (its own back-off lets it ~8 wrong keys
in the first minute, the bucket holds 30), so one guesser cannot lock the presenter out. A guesser with many
addresses can keep the bucket empty and so keep *new* unlocks refused for as long as it keeps guessing (the
bucket refills within seconds once it stops); it cannot take control, and a presenter who already has control
keeps it. Behind a reverse proxy every client has the proxy's address (X-Forwarded-For is not trusted: any
client could forge it), so the per-address lock is then shared by everyone: let the proxy authenticate.

While locked, a typed key is not checked at all (a right key would otherwise confirm a guess). Every refusal
reads "wrong key" or "try again in N s": nothing about how close a guess was or how many tries are left, and the
comparison is of two SHA-256 digests with ``hmac.compare_digest`` (constant time, whatever the lengths).
"""
from __future__ import annotations

import hashlib
import hmac
import math
import secrets
import threading
import time
from typing import Callable

KEY_ALPHABET = "abcdefghjkmnpqrstuvwxyz23456789"  # 31 symbols, no 0/o, 1/l/i: easy to read aloud and type
KEY_GROUPS, KEY_GROUP_LEN = 7, 4  # 28 symbols: 28·log2(31) ≈ 138.7 bits (≥ 128)
FREE_ATTEMPTS = 3  # wrong keys from one address before its back-off starts (typos)
BACKOFF_START_S, BACKOFF_MAX_S = 2.0, 900.0  # then 2, 4, 8 … s, at most 15 min per wrong key
FORGET_S = 3600.0  # an address's count is forgotten an hour after its last wrong key
SERVER_BURST, SERVER_REFILL_S = 30, 6.0  # server-wide: 30 wrong keys at once, then one per 6 s (10 a minute)
MAX_TRACKED = 4096  # addresses remembered (bounded memory under a spread of IPv6 addresses)


def key_bits(groups: int = KEY_GROUPS, group_len: int = KEY_GROUP_LEN) -> float:
    """Entropy of a generated key in bits."""
    return groups * group_len * math.log2(len(KEY_ALPHABET))


def generate_key() -> str:
    """A random key of ≥ 128 bits, readable: 7 groups of 4 lowercase letters/digits, e.g. ``k3vq-…-8mwx``."""
    return "-".join("".join(secrets.choice(KEY_ALPHABET) for _ in range(KEY_GROUP_LEN)) for _ in range(KEY_GROUPS))


def _digest(text: str) -> bytes:
    return hashlib.sha256(text.encode("utf-8", "surrogatepass")).digest()


class PresenterLock:
    """The presenter key and the one client that holds control.

    Args:
        key: the presenter key; None generates one (``generated`` is then True, ``key`` holds it).
        clock: time source (tests pass a fake one).
        on_change: called as ``on_change(old_client_id, new_client_id)`` when control moves (either may be None).
        free_attempts, backoff_start_s, backoff_max_s, forget_s: the per-address lock-out (module docstring).
        server_burst, server_refill_s: the server-wide budget of wrong keys.
    """

    def __init__(self, key: str | None = None, *, clock: Callable[[], float] = time.monotonic,
                 on_change: Callable | None = None, free_attempts: int = FREE_ATTEMPTS,
                 backoff_start_s: float = BACKOFF_START_S, backoff_max_s: float = BACKOFF_MAX_S,
                 forget_s: float = FORGET_S, server_burst: int = SERVER_BURST,
                 server_refill_s: float = SERVER_REFILL_S):
        if key is not None and not str(key).strip():
            raise ValueError("the presenter key must not be empty")
        self.generated = key is None
        self._key = generate_key() if key is None else str(key).strip()
        self._key_digest = _digest(self._key)
        self.free_attempts, self.backoff_start_s, self.backoff_max_s = free_attempts, backoff_start_s, backoff_max_s
        self.forget_s, self.server_burst, self.server_refill_s = forget_s, server_burst, server_refill_s
        self._clock = clock
        self._lock = threading.RLock()
        self._presenter = None
        self._by_source: dict = {}  # address -> [wrong keys, locked until, last wrong key at]
        self._tokens, self._tokens_at = float(server_burst), clock()
        self._listeners: list[Callable] = [on_change] if on_change else []
        self.checked = 0  # keys actually compared (for the benchmark: guesses that got an answer)

    @property
    def key(self) -> str:
        """For printing once at start-up; never put it into a GUI element, a log line or a URL."""
        return self._key

    @property
    def presenter(self):
        return self._presenter

    def add_listener(self, fn: Callable) -> None:
        self._listeners.append(fn)

    def is_presenter(self, client_id) -> bool:
        return client_id is not None and client_id == self._presenter

    # --- the lock-out ---
    def _refill(self, now: float) -> None:
        self._tokens = min(float(self.server_burst), self._tokens + (now - self._tokens_at) / self.server_refill_s)
        self._tokens_at = now

    def _wait_s(self, source, now: float) -> float:
        """Seconds until a key from ``source`` will be checked (0: now)."""
        rec = self._by_source.get(source)
        own = max(0.0, rec[1] - now) if rec else 0.0
        server = 0.0 if self._tokens >= 1.0 else (1.0 - self._tokens) * self.server_refill_s
        return max(own, server)

    def _count_wrong(self, source, now: float) -> None:
        self._tokens -= 1.0
        rec = self._by_source.get(source)
        if rec is None or now - rec[2] > self.forget_s:
            rec = [0, 0.0, now]
        rec[0] += 1
        rec[2] = now
        over = rec[0] - self.free_attempts
        if over > 0:
            rec[1] = now + min(self.backoff_max_s, self.backoff_start_s * 2.0 ** min(over - 1, 60))
        self._by_source[source] = rec
        if len(self._by_source) > MAX_TRACKED:
            self._prune(now)

    def _prune(self, now: float) -> None:
        for s in [s for s, r in self._by_source.items() if now - r[2] > self.forget_s]:
            del self._by_source[s]
        while len(self._by_source) > MAX_TRACKED:  # the oldest go; the server-wide budget still holds
            del self._by_source[min(self._by_source, key=lambda s: self._by_source[s][2])]

    def try_unlock(self, client_id, attempt: str, source=None) -> tuple[bool, str]:
        """Check a typed key from ``source`` (the remote address; None: one shared "unknown" source).

        Returns (granted, message for that client). The message never contains the key and is one of "wrong
        key", "wrong key: try again in N s", "try again in N s" or "you have control …".
        """
        source = "unknown" if source is None else source
        with self._lock:
            now = self._clock()
            self._refill(now)
            wait = self._wait_s(source, now)
            if wait > 0:
                return False, f"try again in {math.ceil(wait)} s"
            self.checked += 1
            ok = hmac.compare_digest(_digest(str(attempt).strip()), self._key_digest)
            if not ok:
                self._count_wrong(source, now)
                wait = self._wait_s(source, now)
                return False, "wrong key" + (f": try again in {math.ceil(wait)} s" if wait > 0 else "")
            self._by_source.pop(source, None)
            old = self._presenter
            self._presenter = client_id
        if old != client_id:
            self._notify(old, client_id)
        return True, "you have control" + (" (taken over from the previous presenter)" if old is not None else "")

    # --- control ---
    def hand_over(self, from_id, to_id) -> bool:
        """The presenter gives control to another client (None: nobody has it until someone enters the key)."""
        with self._lock:
            if not self.is_presenter(from_id) or to_id == from_id:
                return False
            self._presenter = to_id
        self._notify(from_id, to_id)
        return True

    def release(self, client_id) -> None:
        """A client left: if it was the presenter, nobody has control until the key is entered again. (Its
        address's wrong-key count stays: reconnecting must not reset the lock-out.)"""
        with self._lock:
            if self._presenter != client_id or client_id is None:
                return
            self._presenter = None
        self._notify(client_id, None)

    def _notify(self, old, new) -> None:
        for fn in list(self._listeners):
            fn(old, new)
