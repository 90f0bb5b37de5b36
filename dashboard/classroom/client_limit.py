"""How many browsers may connect: at most ``max_clients`` admitted; the one over the limit is told so.

Two counts, because viser only makes a connection a "client" after its first camera message (a script that never
sends one would otherwise not count at all): the :class:`~dashboard.classroom.firewall.Firewall` calls
``open_connection``/``close_connection`` for every websocket, and the rooms call ``admit``/``release`` for viser
clients. A connection refused at the websocket level is refused as a client too.
"""
from __future__ import annotations

import threading


class ClientLimiter:
    """Admits connections and clients up to ``max_clients`` (None: no limit); thread-safe."""

    def __init__(self, max_clients: int | None):
        if max_clients is not None and max_clients < 1:
            raise ValueError("max_clients must be >= 1")
        self.max_clients = max_clients
        self._admitted: set = set()  # viser clients (after their camera message)
        self._connections: set = set()  # websockets (from their first byte)
        self._refused_connections: set = set()
        self._lock = threading.Lock()
        self.refused = 0

    # --- websockets (the firewall) ---
    def open_connection(self, conn_id) -> bool:
        with self._lock:
            if self.max_clients is not None and len(self._connections) >= self.max_clients:
                self.refused += 1
                self._refused_connections.add(conn_id)
                return False
            self._connections.add(conn_id)
            return True

    def close_connection(self, conn_id) -> None:
        with self._lock:
            self._connections.discard(conn_id)
            self._refused_connections.discard(conn_id)

    # --- viser clients (the rooms) ---
    def admit(self, client_id) -> bool:
        with self._lock:
            if client_id in self._admitted:
                return True
            if client_id in self._refused_connections or (
                    self.max_clients is not None and len(self._admitted) >= self.max_clients):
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

    @property
    def connections(self) -> int:
        return len(self._connections)

    def full_notice(self) -> str:
        return (f"**This dashboard is full.** {self.max_clients} browsers are connected, the limit set by the "
                f"presenter (`--max-clients {self.max_clients}`). This page retries by itself in a few seconds; "
                f"you can also ask the presenter for the shared view.")
