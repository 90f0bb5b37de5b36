"""The background solver: one spawned process per lane, newest request wins, results cached by input value.

Why a process and not a thread: the solver holds the GIL for long stretches (numba without ``nogil``, scipy), and
viser's event loop lives in a thread of the server process. A solve in another process never stalls the page.

Protocol (parent ↔ child over one ``multiprocessing.Pipe``):

    parent → child   ("job", gen, fn, request)   run ``fn(request, ctx)``; ``fn`` is "module:function"
                     ("cancel", gen)             the newest generation is ``gen`` and has no job: stop the current one
    child → parent   ("ready", seconds, error)   after the warm-up (numba compiled or loaded from its cache)
                     ("progress", gen, done, total)
                     ("partial", gen, result)    a coarse result of a job that refines progressively
                     ("result", gen, result, seconds) | ("cancelled", gen) | ("error", gen, kind, message)

Every job sent gets exactly one of result / cancelled / error (or its process dies): a job still waiting in the
child's mailbox when a newer job or a cancel replaces it is answered "cancelled" by the listener. So the parent
knows which job the child is on (the oldest unanswered one) and since when: the time limit is measured on that
job, however many newer requests were sent behind it (a hung point solve was cancelled, the next
client's job was sent to the same stuck process, and each send restarted the clock, so it was never killed).

The child keeps only the newest job (a listener thread overwrites a one-slot mailbox), so requests sent while it
is busy coalesce: stale ones are dropped without being run. A job that takes ``ctx.should_stop`` (a sweep) stops
as soon as a newer generation arrives. Results of stale jobs are still delivered (flagged ``stale``) so the parent
can cache them: they are valid for their own inputs, they are just not what the user looks at any more.

A supervisor in the parent restarts the child when it dies or when a job exceeds ``time_limit_s``, and reports it.
"""
from __future__ import annotations

import collections
import multiprocessing as mp
import threading
import time
import traceback
from dataclasses import dataclass
from typing import Any, Callable, Hashable

from .result_cache import ResultCache
from .worker_child import child_main


@dataclass(frozen=True)
class Event:
    """What the worker reports to its owner (called on the worker's reader thread: keep handlers short)."""

    kind: str  # ready | progress | partial | result | cancelled | error | restarted
    gen: int = 0  # generation of the job it belongs to (0 for ready/restarted)
    result: Any = None  # partial or final result
    seconds: float = 0.0  # solve time in the child (result), warm-up time (ready)
    done: int = 0  # progress
    total: int = 0
    message: str = ""  # error / restart text
    error_kind: str = ""  # "input" (bad value, InputError) | "crash" (bug or solver failure) | "timeout" | "died"
    stale: bool = False  # a newer job was submitted since: cache it, do not display it
    cached: bool = False  # served from the result cache without running
    key: Hashable = None  # the cache key of the job
    retrying: bool = False  # restarted: the new process runs the job again (or a newer one sent meanwhile)


class SolverWorker:
    """One lane of background solving (e.g. point solves, or sweeps) in its own spawned process.

    Args:
        on_event: called with every :class:`Event` (on the reader thread, or in ``submit`` for a cache hit).
        warmup: "module:function" run once in the child before it serves (numba compilation).
        cache_entries: size of the LRU result cache (by key).
        time_limit_s: a job running longer is killed with the process, reported as "timeout", and the process is
            restarted. None: no limit.
        name: for thread names and messages.
    """

    def __init__(self, on_event: Callable[[Event], None], *, warmup: str | None = None, cache_entries: int = 64,
                 time_limit_s: float | None = None, name: str = "solver", cache_bytes: int | None = None):
        self._handler = on_event
        self.warmup = warmup
        self.cache = ResultCache(cache_entries, cache_bytes)
        self.time_limit_s = time_limit_s
        self.name = name
        self._ctx = mp.get_context("spawn")
        self._lock = threading.RLock()
        self._gen = 0
        self._keys: dict[int, Hashable] = {}
        # gen -> since when the child is on it (send time until the job before it is answered); oldest first.
        # The first is the job the child is on, the others wait in its mailbox (newest wins there).
        self._open: collections.OrderedDict = collections.OrderedDict()
        self._last_job: tuple | None = None  # (gen, fn, request) of the newest job not yet finished
        self._unsent: tuple | None = None  # a job message submitted while no process was there: sent by start()
        self._retried_gen = 0
        self._closing = False
        self.ready = threading.Event()
        self.restarts = 0
        self._proc = None
        self._conn = None

    def on_event(self, ev: Event) -> None:
        """Deliver an event; a failing handler is reported, it must not kill the reader thread."""
        try:
            self._handler(ev)
        except Exception:
            traceback.print_exc()

    # --- life cycle ---
    def start(self) -> "SolverWorker":
        with self._lock:
            parent_conn, child_conn = self._ctx.Pipe(duplex=True)
            self._proc = self._ctx.Process(target=child_main, args=(child_conn, self.warmup), daemon=True,
                                           name=f"spurdyn-{self.name}")
            self._proc.start()
            child_conn.close()
            self._conn = parent_conn
            self.ready.clear()
            unsent, self._unsent = self._unsent, None
            if unsent is not None:  # the child keeps it in its mailbox until its warm-up is done
                self._send(unsent)
            threading.Thread(target=self._read, args=(parent_conn, self._proc), daemon=True,
                             name=f"{self.name}-reader").start()
            if self.time_limit_s is not None and not getattr(self, "_watchdog", None):
                self._watchdog = threading.Thread(target=self._watch, daemon=True, name=f"{self.name}-watchdog")
                self._watchdog.start()
        return self

    def close(self) -> None:
        self._closing = True
        with self._lock:
            proc, conn = self._proc, self._conn
        if conn is not None:
            try:
                conn.send(("stop",))
            except (OSError, ValueError, BrokenPipeError):
                pass
        if proc is not None:
            proc.join(timeout=2)
            if proc.is_alive():
                proc.kill()
                proc.join(timeout=2)
        if conn is not None:
            conn.close()

    @property
    def pid(self) -> int | None:
        return self._proc.pid if self._proc is not None else None

    def restart(self, reason: str, kind: str = "died") -> None:
        """Kill the child (if alive), start a fresh one, re-send the unfinished job, report it.

        The job that was running is retried once (a job that hung, or killed the process twice, would do it
        again: it is dropped). A newer job submitted meanwhile never ran: it is sent to the new process whatever
        happened to the old one (before, a submit landing between the kill and the new process was lost).
        """
        with self._lock:
            if self._closing:
                return
            proc, conn = self._proc, self._conn
            self._proc = self._conn = None
            failed = self._running  # (gen, start) of the job the child was on, or None
            self._open.clear()  # the process is gone: nothing is open in it any more
            self.ready.clear()  # a scheduler must not hand this worker a job until the new process is ready
            self.restarts += 1
        if proc is not None and proc.is_alive():
            proc.kill()
            proc.join(timeout=2)
        if conn is not None:
            conn.close()
        with self._lock:
            last = self._last_job
            retrying = False
            if last is not None and failed is not None and last[0] == failed[0]:
                retrying = kind != "timeout" and self._retried_gen != last[0]
                if retrying:
                    self._retried_gen = last[0]
                else:
                    reason += "; the request was dropped (it failed again or hung)"
                    self._last_job = None
            elif last is not None:  # submitted after the failed one (or while no process was there): never ran
                retrying = True
            if retrying and (self._unsent is None or self._unsent[1] < last[0]):
                self._unsent = ("job",) + last
            elif not retrying:
                self._unsent = None
        gen = failed[0] if failed is not None else (last[0] if last is not None else 0)
        self.on_event(Event("restarted", gen=gen, message=reason, error_kind=kind, retrying=retrying))
        self.start()

    # --- requests ---
    @property
    def latest_gen(self) -> int:
        return self._gen

    @property
    def _running(self) -> tuple[int, float] | None:
        """(gen, since) of the job the child is on, None when it is idle."""
        with self._lock:
            return next(iter(self._open.items()), None)

    @property
    def busy(self) -> bool:
        """The child has a job that was not answered yet (a cancel does not stop a point solve: it runs on)."""
        return bool(self._open)

    def submit(self, fn: str, request: Any, key: Hashable = None) -> int:
        """Ask for ``fn(request)``; it supersedes every earlier request. Returns its generation number.

        A cached key is answered at once (an Event with ``cached=True``, delivered in this thread) and the
        running job, now stale, is cancelled.
        """
        with self._lock:
            self._gen += 1
            gen = self._gen
            self._keys[gen] = key
            hit = self.cache.get(key) if key is not None else None
            if hit is not None:
                self._send(("cancel", gen))
            else:
                self._last_job = (gen, fn, request)
                self._send(("job", gen, fn, request))
        if hit is not None:
            self.on_event(Event("result", gen=gen, result=hit, cached=True, key=key))
        return gen

    def cancel(self) -> int:
        """Drop whatever is pending or running; returns the new generation."""
        with self._lock:
            self._gen += 1
            self._last_job = None
            self._send(("cancel", self._gen))
            return self._gen

    def _send(self, msg: tuple) -> None:
        conn = self._conn
        if conn is None:  # being restarted: start() sends the newest job to the new process
            if msg[0] == "job":
                self._unsent = msg
            elif msg[0] == "cancel" and self._unsent is not None and self._unsent[1] < msg[1]:
                self._unsent = None
            return
        try:
            conn.send(msg)
            if msg[0] == "job":
                with self._lock:
                    self._open[msg[1]] = time.monotonic()
        except (OSError, ValueError, BrokenPipeError):
            pass  # the reader thread sees the dead child and restarts it

    # --- child → parent ---
    def _read(self, conn, proc) -> None:
        while True:
            try:
                msg = conn.recv()
            except (EOFError, OSError, TypeError):
                break
            kind = msg[0]
            if kind == "ready":
                with self._lock:  # a job sent during the warm-up starts now: its clock too
                    first = next(iter(self._open), None)
                    if first is not None:
                        self._open[first] = time.monotonic()
                self.ready.set()
                self.on_event(Event("ready", seconds=msg[1], message=msg[2]))
                continue
            gen = msg[1]
            key = self._keys.get(gen)
            stale = gen != self._gen
            if kind == "result":
                self.cache.put(key, msg[2])
                self._finish(gen)
                self.on_event(Event("result", gen=gen, result=msg[2], seconds=msg[3], stale=stale, key=key))
            elif kind == "partial":
                self.on_event(Event("partial", gen=gen, result=msg[2], stale=stale, key=key))
            elif kind == "progress":
                self.on_event(Event("progress", gen=gen, done=msg[2], total=msg[3], stale=stale, key=key))
            elif kind == "cancelled":
                self._finish(gen)
                self.on_event(Event("cancelled", gen=gen, stale=stale, key=key))
            elif kind == "error":
                self._finish(gen)
                self.on_event(Event("error", gen=gen, error_kind=msg[2], message=msg[3], stale=stale, key=key))
        with self._lock:
            mine = self._proc is proc
        if mine and not self._closing:  # the child died on its own (crash, kill): supervise
            code = proc.exitcode if proc is not None else None
            proc.join(timeout=1)
            self.restart(f"solver process exited unexpectedly (exit code {proc.exitcode if code is None else code})")

    def _finish(self, gen: int) -> None:
        with self._lock:
            was_current = next(iter(self._open), None) == gen
            self._open.pop(gen, None)
            if was_current and self._open:  # the child starts the next job it holds now: its clock starts now
                nxt = next(iter(self._open))
                self._open[nxt] = max(self._open[nxt], time.monotonic())
            if self._last_job is not None and self._last_job[0] == gen:
                self._last_job = None  # done: a later crash of the idle process has nothing to retry
            for g in [g for g in self._keys if g < gen - 256]:
                del self._keys[g]  # bounded bookkeeping

    def _watch(self) -> None:
        while not self._closing:
            time.sleep(0.2)
            running = self._running
            # the warm-up (numba compiling, minutes on a loaded machine) is not the job's time: killing it would
            # only start the same compilation again, for ever
            if not self.ready.is_set():
                continue
            if running is not None and time.monotonic() - running[1] > self.time_limit_s:
                try:
                    self.restart(f"solver job exceeded the time limit of {self.time_limit_s:g} s and was stopped",
                                 kind="timeout")
                except Exception:  # the watchdog must outlive a failed restart, or nothing is ever killed again
                    traceback.print_exc()


class OwnLane:
    """A lane factory for a long kind of job in the shared mode (the Monte Carlo, the operating map): its own
    solver process, started at the first job, so such a job never waits behind, or cancels, the sweeps; 15 min
    time limit (a Monte Carlo of N = 500 at 200 speeds). ``close()`` stops the process if it was started."""

    def __init__(self, name: str, *, time_limit_s: float = 900.0, **worker_kw):
        self.name, self.time_limit_s, self.worker_kw = name, time_limit_s, worker_kw
        self.worker: SolverWorker | None = None

    def __call__(self, on_event) -> SolverWorker:
        self.worker = SolverWorker(on_event, warmup="dashboard.jobs:warmup", time_limit_s=self.time_limit_s,
                                   name=self.name, **self.worker_kw).start()
        return self.worker

    def close(self) -> None:
        if self.worker is not None:
            self.worker.close()
