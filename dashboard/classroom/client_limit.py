"""How many browsers may connect: at most ``max_clients`` admitted; the one over the limit is told so."""
from __future__ import annotations

import threading


class ClientLimiter:
    """Admits clients up to ``max_clients`` (None: no limit); thread-safe."""

    def __init__(self, max_clients: int | None):
        if max_clients is not None and max_clients < 1:
            raise ValueError("max_clients must be >= 1")
        self.max_clients = max_clients
        self._admitted: set = set()
        self._lock = threading.Lock()
        self.refused = 0

    def admit(self, client_id) -> bool:
        with self._lock:
            if client_id in self._admitted:
                return True
            if self.max_clients is not None and len(self._admitted) >= self.max_clients:
                self.refused += 1
                return False
            self._admitted.add(client_id)
            return True

    def release(self, client_id) -> None:
        with self._lock:
            self._admitted.discard(client_id)

    @property
    def count(self) -> int:
        return len(self._admitted)

    def full_notice(self) -> str:
        return (f"**This dashboard is full.** {self.max_clients} browsers are connected, the limit set by the "
                f"presenter (`--max-clients {self.max_clients}`). This page retries by itself in a few seconds; "
                f"you can also ask the presenter for the shared view.")
