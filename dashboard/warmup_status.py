"""Honest progress while the solver processes get their numba kernels ready: "compiling the solver, 12 s left".

The estimate is this machine's last measured time (solver.precompile: the install step measures the compile, each
dashboard start measures start → point lane ready), else the development machine's figure, and the line says
which. A start that outlasts the estimate says so instead of counting below zero.
"""
from __future__ import annotations

import os
import threading
import time

TICK_S = 1.0  # one status update a second: enough for a countdown, nothing for the websocket


class WarmupStatus:
    """Args:
        show: ``show(text)``, called on a timer thread (the session posts it to its inbox).
        estimate: a :class:`solver.precompile.Estimate`; read from the cache folder when None, on the timer thread
            (it imports numba: ~1.5 s the session's thread must not wait for).
    """

    def __init__(self, show, *, estimate=None):
        self.estimate = estimate
        self._show = show
        self._t0, self._load0 = time.monotonic(), os.getloadavg()[0]
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name="warmup-status")

    def start(self) -> "WarmupStatus":
        self._thread.start()
        return self

    def text(self) -> str:
        return self.estimate.text(time.monotonic() - self._t0)

    def _run(self) -> None:
        if self.estimate is None:
            from solver.precompile import estimate as read_estimate

            self.estimate = read_estimate()
        self._show(self.text())
        while not self._done.wait(TICK_S):
            self._show(self.text())

    @property
    def is_done(self) -> bool:
        return self._done.is_set()

    def cancel(self) -> None:
        """Stop the countdown without recording (the dashboard closes before the solver got ready)."""
        self._done.set()

    def done(self) -> float:
        """The solver is ready: stop the countdown, remember the measured time for the next start; its seconds."""
        if self._done.is_set():
            return 0.0
        self._done.set()
        seconds = time.monotonic() - self._t0
        if self.estimate is None:  # ready before the estimate was read: nothing known to record it under
            return seconds
        from solver.precompile import record

        record(seconds, cached=self.estimate.cached, load_average=0.5 * (self._load0 + os.getloadavg()[0]))
        return seconds
