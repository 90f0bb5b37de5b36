"""The private mode: one Session per admitted browser, built on connect and freed on disconnect.

Each admitted client gets its own Session on ``client.gui`` / ``client.scene`` (its own controls and results); its
solver work goes through the shared :class:`~dashboard.classroom.fair_queue.FairScheduler`; everything it held is
freed when it disconnects (its Session closed, its queue slots dropped). A connect and a disconnect can race (a tab
closed while it is being built): the session is then closed as soon as it is built.
"""
from __future__ import annotations

import threading
from typing import Callable


class PrivateSessions:
    """One Session per admitted client, built on connect and freed on disconnect.

    Args:
        make_session: ``make_session(client) -> session`` (builds on ``client.gui``/``client.scene``).
        drop_client: frees the client's solver queue slots (``FairScheduler.drop_client``).
        limiter: a :class:`~dashboard.classroom.client_limit.ClientLimiter`.
        on_refused: ``on_refused(client)`` shows the over-the-limit page.
    """

    def __init__(self, make_session: Callable, *, drop_client: Callable, limiter, on_refused: Callable):
        self._make, self._drop, self.limiter, self._refused = make_session, drop_client, limiter, on_refused
        self._lock = threading.Lock()
        self.sessions: dict = {}
        self._gone: set = set()
        self.built = self.freed = 0

    def connect(self, client) -> None:
        cid = client.client_id
        if not self.limiter.admit(cid):
            self._refused(client)
            return
        session = self._make(client)
        with self._lock:
            self.built += 1
            if cid in self._gone:  # it left while we were building
                self._gone.discard(cid)
                gone = True
            else:
                self.sessions[cid] = session
                gone = False
        if gone:
            self._free(cid, session)

    def disconnect(self, client) -> None:
        cid = client.client_id
        with self._lock:
            session = self.sessions.pop(cid, None)
            if session is None and cid in self.limiter._admitted:
                self._gone.add(cid)  # still being built: connect() frees it
        if session is not None:
            self._free(cid, session)
        elif cid not in self._gone:
            self.limiter.release(cid)

    def _free(self, cid, session) -> None:
        try:
            session.close()
        finally:
            self._drop(cid)
            self.limiter.release(cid)
            with self._lock:
                self.freed += 1
            _give_back_memory()

    @property
    def count(self) -> int:
        return len(self.sessions)

    def close(self) -> None:
        with self._lock:
            items = list(self.sessions.items())
            self.sessions.clear()
        for cid, s in items:
            self._free(cid, s)


def _give_back_memory() -> None:
    """A sandbox's GUI, scene and results are garbage now, some in reference cycles (handlers that close over
    the Session): collect them, then return the freed pages (dashboard/memory.py)."""
    import gc

    from ..memory import release_free_memory

    gc.collect()
    release_free_memory()
