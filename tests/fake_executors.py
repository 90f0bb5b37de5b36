"""Fake solver executors for the fair-queue tests: the SolverWorker contract (submit returns a generation, a newer
submit or a cancel bumps it, events come from another thread) without processes, so scheduling is tested alone."""
from __future__ import annotations

import threading
import time

from dashboard.worker import Event


class FakeExecutor:
    """One job at a time, newest wins, like SolverWorker; emits result/cancelled events from its own thread.
    A request is {"tag", "seconds", optional "cancellable"}: it runs ``seconds`` and answers ``tag``."""

    def __init__(self, on_event):
        self.on_event = on_event
        self._gen = 0
        self._lock = threading.Lock()
        self.jobs = 0
        self.ran: list = []

    def submit(self, fn, request, key=None):
        with self._lock:
            self._gen += 1
            gen = self._gen
            self._started()
        self.jobs += 1
        self.ran.append(request["tag"])
        threading.Thread(target=self._run, args=(gen, request), daemon=True).start()
        return gen

    def cancel(self):
        with self._lock:
            self._gen += 1
            return self._gen

    def _started(self) -> None:  # under the lock, when a job is handed over
        pass

    def _run(self, gen, request):
        t_end = time.monotonic() + request["seconds"]
        while time.monotonic() < t_end:
            if request.get("cancellable") and self._gen != gen:
                self.on_event(Event("cancelled", gen=gen))
                return
            time.sleep(0.002)
        self.on_event(Event("result", gen=gen, result=request["tag"]))


class BusyExecutor(FakeExecutor):
    """Like SolverWorker: a cancel does not stop a running (point) job; ``busy`` until it is answered. A request
    may carry a threading.Event "release" that ends the job instead of ``seconds``."""

    def __init__(self, on_event):
        super().__init__(on_event)
        self.running = 0

    @property
    def busy(self) -> bool:
        return self.running > 0

    def _started(self) -> None:
        self.running += 1

    def _run(self, gen, request):
        request["release"].wait(30) if "release" in request else time.sleep(request["seconds"])
        with self._lock:
            self.running -= 1
        self.on_event(Event("result", gen=gen, result=request["tag"]))
