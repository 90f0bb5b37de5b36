"""A Session's mutable state and the one thread that owns it.

Lock story (the whole of it). Four kinds of thread touch a Session: viser's callback pool (user actions), viser's
event loop (the wire guard's refusals), the solver lanes' reader threads (results, progress) and timers (the
debounced sweep). None of them changes the state. Each only *posts* a call to the session's :class:`Inbox`; its
one thread runs the calls in order, and it alone reads and writes :class:`SessionState` and draws the panels. So
there is no lock on the state, no half-applied preset, no result drawn over a newer one. The only lock is the
inbox's queue. (Two more threads read, never write: the 3D animation reads the response it was handed, and viser
sends the handles' values; viser's handle setters are thread-safe.)

A call that raises is reported on the terminal and the inbox goes on: one bad event must not stop a lecture.
"""
from __future__ import annotations

import queue
import threading
import traceback
from dataclasses import dataclass, field
from typing import Callable


@dataclass
class SessionState:
    """What a Session knows now. Written only on its inbox thread."""

    base_case: object  # the preset's Case
    case: object  # the Case the GUI describes (base_case with the GUI's values)
    settings: object  # the last valid Settings applied
    point_result: object = None  # dashboard.jobs.PointResult of the latest point solve
    point_partial_gen: int = -1  # lane generation whose plots went out ahead of its λ₁ and K (jobs.point)
    sweep_runs: list = field(default_factory=list)  # [(label, SweepResult, is_reference)]
    sweep_refining: bool = False  # the sweeps shown are the coarse pass
    inputs_at_error: tuple = ()  # the widgets' raw values when an input was last refused
    marker_dirty: bool = False  # the diagrams' speed marker must follow the next point result
    first_done: bool = False  # the first point result (it also waited for the solver's start-up)
    # point generation -> perf_counter at submit. The point lane's only: both lanes count generations from 1, and a
    # dict shared with the sweeps let a sweep's submit overwrite a point's (the status then gave a wrong time)
    point_submitted_s: dict = field(default_factory=dict)
    point_case: object = None  # the Case of the newest point request (its result is for it)
    sweep_case: object = None  # the Case of the newest sweep request
    # the Case sweep_runs were swept for: until the newest request's runs arrive it is still the one before (a
    # point compared with, or started from, sweep_runs must be of this case, not of sweep_case)
    sweep_runs_case: object = None
    start_note: str = ""  # where the newest point solve started from (rest, a branch's state)
    described: dict = field(default_factory=dict)  # point generation -> "T = …, ζ = …, Ω = …"
    last_progress_s: float = 0.0  # monotonic time of the last progress update sent to the browsers

    def forget_before(self, gen: int, keep: int = 200) -> None:
        """Stale point generations never report back: drop their bookkeeping."""
        for d in (self.point_submitted_s, self.described):
            for g in [g for g in d if g < gen - keep]:
                del d[g]


class Inbox:
    """Runs posted calls one after another on its own thread (the owner of a session's state).

    Args:
        name: the thread's name (shows in tracebacks and py-spy).
    """

    def __init__(self, name: str = "session"):
        self._queue: queue.Queue = queue.Queue()
        self._thread = threading.Thread(target=self._run, daemon=True, name=name)
        self._closed = False
        self._thread.start()

    def post(self, fn: Callable, *args, **kwargs) -> None:
        """Run ``fn(*args, **kwargs)`` on the inbox thread, after everything posted before it."""
        if not self._closed:
            self._queue.put((fn, args, kwargs))

    def on_thread(self) -> bool:
        return threading.current_thread() is self._thread

    def wait_idle(self, timeout_s: float = 10.0) -> bool:
        """Block until everything posted so far has run (tests, shutdown). False on time-out."""
        if self.on_thread():
            return True
        done = threading.Event()
        self.post(done.set)
        return done.wait(timeout_s)

    def close(self) -> None:
        self._closed = True
        self._queue.put(None)

    def _run(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            fn, args, kwargs = item
            try:
                fn(*args, **kwargs)
            except Exception:  # reported; the session keeps serving
                traceback.print_exc()
