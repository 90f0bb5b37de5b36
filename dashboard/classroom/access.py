"""Presenter control for the shared mode: the key, attempts with a lock-out, the current presenter, hand-over.

No viser here. What holds it on the wire is :class:`~dashboard.classroom.guard.GuiGuard` (viser 1.1.1 has no
authentication of its own): it drops protected updates from anyone but the presenter before viser applies them.

Where the key lives: only in this process's memory and, if generated, printed once to the terminal. The unlock
box is a *per-client* text field (``client.gui``): what a viewer types there travels between that browser and
the server only, never into the shared GUI state that every client receives, and it is cleared after each try.
"""
from __future__ import annotations

import hmac
import secrets
import threading
import time
from typing import Callable

MAX_ATTEMPTS = 5  # wrong keys in a row before a lock-out
LOCKOUT_S = 30.0  # why: makes guessing a 12-character key over the websocket hopeless, a typo costs 30 s


def generate_key() -> str:
    """A key that is easy to read aloud and type: 3 groups of 4 lowercase letters/digits (~62 bits)."""
    alphabet = "abcdefghjkmnpqrstuvwxyz23456789"  # no 0/o, 1/l/i
    return "-".join("".join(secrets.choice(alphabet) for _ in range(4)) for _ in range(3))


class PresenterLock:
    """The presenter key and the one client that holds control.

    Args:
        key: the presenter key; None generates one (``generated`` is then True, ``key`` holds it).
        clock: time source (tests pass a fake one).
        on_change: called as ``on_change(old_client_id, new_client_id)`` when control moves (either may be None).
    """

    def __init__(self, key: str | None = None, *, max_attempts: int = MAX_ATTEMPTS, lockout_s: float = LOCKOUT_S,
                 clock: Callable[[], float] = time.monotonic, on_change: Callable | None = None):
        if key is not None and not str(key).strip():
            raise ValueError("the presenter key must not be empty")
        self.generated = key is None
        self._key = (generate_key() if key is None else str(key)).encode()
        self.max_attempts, self.lockout_s, self._clock = max_attempts, lockout_s, clock
        self._lock = threading.RLock()
        self._presenter = None
        self._failures: dict = {}  # client id -> (consecutive failures, locked until)
        self._listeners: list[Callable] = [on_change] if on_change else []

    @property
    def key(self) -> str:
        """For printing once at start-up; never put it into a GUI element, a log line or a URL."""
        return self._key.decode()

    @property
    def presenter(self):
        return self._presenter

    def add_listener(self, fn: Callable) -> None:
        self._listeners.append(fn)

    def is_presenter(self, client_id) -> bool:
        return client_id is not None and client_id == self._presenter

    def try_unlock(self, client_id, attempt: str) -> tuple[bool, str]:
        """Check a typed key. Returns (granted, message for that client). The message never contains the key."""
        with self._lock:
            now = self._clock()
            fails, until = self._failures.get(client_id, (0, 0.0))
            if now < until:
                return False, f"too many wrong keys: try again in {until - now:.0f} s"
            ok = hmac.compare_digest(str(attempt).strip().encode(), self._key)  # constant time
            if not ok:
                fails += 1
                if fails >= self.max_attempts:
                    self._failures[client_id] = (0, now + self.lockout_s)
                    return False, f"wrong key ({fails} tries): locked for {self.lockout_s:.0f} s"
                self._failures[client_id] = (fails, 0.0)
                return False, f"wrong key ({self.max_attempts - fails} tries left)"
            self._failures.pop(client_id, None)
            old = self._presenter
            self._presenter = client_id
        if old != client_id:
            self._notify(old, client_id)
        return True, "you have control" + (" (taken over from the previous presenter)" if old is not None else "")

    def hand_over(self, from_id, to_id) -> bool:
        """The presenter gives control to another client (None: nobody has it until someone enters the key)."""
        with self._lock:
            if not self.is_presenter(from_id) or to_id == from_id:
                return False
            self._presenter = to_id
        self._notify(from_id, to_id)
        return True

    def release(self, client_id) -> None:
        """A client left: if it was the presenter, nobody has control until the key is entered again."""
        with self._lock:
            self._failures.pop(client_id, None)
            if self._presenter != client_id or client_id is None:
                return
            self._presenter = None
        self._notify(client_id, None)

    def _notify(self, old, new) -> None:
        for fn in list(self._listeners):
            fn(old, new)
