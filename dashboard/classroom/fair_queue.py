"""A fair solver queue for the private mode.

* :class:`FairScheduler`: every private sandbox's solver work goes through ONE bounded queue served by a small
  pool of solver processes. Each (client, lane) has one slot (its newest request replaces an older pending one),
  and clients are served round-robin, so one student's sweeps cannot starve the others: with ``n`` clients
  waiting and ``k`` workers, a job waits at most about ``ceil(n / k)`` job durations. The queue is bounded by
  construction (clients × lanes slots). A client's slots are dropped when it leaves.
* :class:`ScheduledLane`: what a Session sees: the ``SolverWorker`` interface (``submit``, ``cancel``,
  ``latest_gen``, ``cache``, ``restarts``, ``close``), backed by the scheduler.
* Cost lanes: a lane may be given a second scheduler for expensive jobs (``heavy=(scheduler,
  is_heavy)``). A job whose predicted cost is heavy (a smoothing solve: 50–120 s, GBs) goes there, all others to
  the lane's own scheduler, so a heavy kind occupies at most the heavy scheduler's executors and a cheap job of
  another client always finds a process that is not stuck behind one.

No viser here. The pool's executors are ``dashboard.worker.SolverWorker`` in the server, fakes in unit tests.
"""
from __future__ import annotations

import collections
import threading
import time
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Hashable


@dataclass
class Job:
    client: Hashable
    lane: str
    gen: int  # the lane's own generation
    fn: str
    request: Any
    key: Hashable
    t_submit: float
    t_start: float = 0.0


@dataclass
class ClientStats:
    submitted: int = 0
    started: int = 0
    finished: int = 0
    replaced: int = 0  # pending jobs superseded before they started
    waits_s: list = field(default_factory=list)  # queue wait of each started job


class FairScheduler:
    """Round-robin over clients with one slot per (client, lane), served by a pool of executors.

    Args:
        executors: objects with ``submit(fn, request, key=None) -> gen`` and ``cancel()``; each runs one job at a
            time and reports through the callback given by ``make_executor`` (see :meth:`executor_event`).
        clock: time source.

    Use :meth:`lane` to get a per-client :class:`ScheduledLane`. Executor events must be passed to
    :meth:`executor_event` with the executor's index.
    """

    def __init__(self, n_executors: int, make_executor: Callable[[Callable], Any], *,
                 clock: Callable[[], float] = time.monotonic):
        self._clock = clock
        self._lock = threading.RLock()
        self._pending: dict[Hashable, dict[str, Job]] = collections.OrderedDict()  # client -> lane -> job
        self._order: collections.deque = collections.deque()  # round-robin order of clients
        self._lanes: dict[tuple, "ScheduledLane"] = {}
        self._running: list[tuple[Job, int] | None] = [None] * n_executors  # (job, executor gen)
        # Jobs of other clients with the same cache key as a running one ride along instead of running again
        # (thirty students opening the same preset ask for the same sweep at once).
        self._followers: list[list[Job]] = [[] for _ in range(n_executors)]
        self.stats: dict[Hashable, ClientStats] = collections.defaultdict(ClientStats)
        self.executors = [make_executor(lambda ev, i=i: self.executor_event(i, ev)) for i in range(n_executors)]

    # --- lanes ---
    def lane(self, client, name: str, handler: Callable, cache=None, heavy=None) -> "ScheduledLane":
        """A client's lane; ``heavy=(scheduler, is_heavy(fn, request) -> bool)`` routes heavy jobs there."""
        lane = ScheduledLane(self, client, name, handler, cache, heavy=heavy)
        for sched in lane.schedulers:
            sched._register(lane)
        return lane

    def _register(self, lane: "ScheduledLane") -> None:
        with self._lock:
            self._lanes[(lane.client, lane.name)] = lane
            if lane.client not in self._order:
                self._order.append(lane.client)

    def drop_client(self, client) -> None:
        """Forget a client: its pending jobs go, its running jobs are cancelled and their results discarded."""
        with self._lock:
            self._pending.pop(client, None)
            for key in [k for k in self._lanes if k[0] == client]:
                self._lanes.pop(key).closed = True
            if client in self._order:
                self._order.remove(client)
        self._cancel_running(lambda job: job.client == client)

    @property
    def pending_count(self) -> int:
        with self._lock:
            return sum(len(v) for v in self._pending.values())

    def running_clients(self) -> list:
        with self._lock:
            return [r[0].client for r in self._running if r is not None] + [
                j.client for f in self._followers for j in f]

    def _in_flight(self):
        """Every job pending, running or riding along with a running one (call under the lock)."""
        for slots in self._pending.values():
            yield from slots.values()
        yield from (r[0] for r in self._running if r is not None)
        for f in self._followers:
            yield from f

    # --- queue ---
    def _enqueue(self, job: Job) -> None:
        # One critical section from the pending slot to the cancel of the lane's older running job: with the
        # cancel after the lock, another thread's _dispatch could start this very job in between and the cancel
        # then stopped it, so its lane never heard back (a private client stuck at "sweep: queued").
        with self._lock:
            slots = self._pending.setdefault(job.client, {})
            pending = slots.get(job.lane)
            self.stats[job.client].submitted += 1
            if any(j.client == job.client and j.lane == job.lane and j.gen > job.gen for j in self._in_flight()):
                self.stats[job.client].replaced += 1  # a newer submit of this lane got here first: this one is stale
                return
            if pending is not None:
                self.stats[job.client].replaced += 1
            slots[job.lane] = job
            # A newer request for a lane whose job is running: cancel that one (a sweep stops at once).
            self._cancel_running(lambda r: r.client == job.client and r.lane == job.lane and r.gen < job.gen)
        self._dispatch()

    def _withdraw(self, client, lane: str, below_gen: int) -> None:
        """Drop the lane's pending and running jobs older than ``below_gen`` (never a newer submit's job)."""
        with self._lock:
            slots = self._pending.get(client, {})
            if lane in slots and slots[lane].gen < below_gen:
                del slots[lane]
            self._cancel_running(lambda r: r.client == client and r.lane == lane and r.gen < below_gen)
        self._dispatch()

    def _cancel_running(self, match: Callable[[Job], bool]) -> None:
        """Cancel matching running jobs and free their executors at once.

        Why free at once: a cancel that reaches the worker before it picked the job up drops the job silently
        (newest wins in the child), so no event may ever come back for it. A late event of the old job carries
        an older executor generation and is ignored; the child runs the next job after it.
        The executor's cancel is sent under the lock: once the lock is released _dispatch may give that executor
        a new job, and a cancel sent after it would stop the new job instead.
        """
        with self._lock:
            for i, f in enumerate(self._followers):
                for j in [j for j in f if match(j)]:
                    f.remove(j)
                    self.stats[j.client].finished += 1
            for i, r in enumerate(self._running):
                if r is None or not match(r[0]):
                    continue
                self.stats[r[0].client].finished += 1
                if self._followers[i]:  # someone else still wants this result: it keeps running for them
                    self._running[i] = (self._followers[i].pop(0), r[1])
                else:
                    self._running[i] = None
                    self.executors[i].cancel()

    def _next_job(self) -> Job | None:
        """Round-robin: the first client in order with a pending job and nothing running; it moves to the back."""
        busy = {r[0].client for r in self._running if r is not None} | {j.client for f in self._followers for j in f}
        for _ in range(len(self._order)):
            client = self._order[0]
            self._order.rotate(-1)
            slots = self._pending.get(client)
            if not slots or client in busy:  # one outstanding job per client
                continue
            lane = min(slots, key=lambda k: slots[k].t_submit)  # its oldest lane first
            return slots.pop(lane)
        return None

    def _dispatch(self) -> None:
        # Submitting under the lock: the executor's reader thread waits in executor_event until the job's
        # executor generation is recorded, so a late event of an earlier job is never taken for this one.
        # (SolverWorker.submit only writes to a pipe when no cache key is given.)
        cached = []
        with self._lock:
            while any(self._free(i) for i in range(len(self._running))):
                job = self._next_job()
                if job is None:
                    break
                job.t_start = self._clock()
                st = self.stats[job.client]
                st.started += 1
                st.waits_s.append(job.t_start - job.t_submit)
                lane = self._lanes.get((job.client, job.lane))
                hit = lane.cache.get(job.key) if (lane is not None and job.key is not None) else None
                if hit is not None:  # computed for another client meanwhile
                    st.finished += 1
                    cached.append((lane, job, hit))
                    continue
                same = [i for i, r in enumerate(self._running) if r is not None and job.key is not None
                        and r[0].key == job.key and r[0].lane == job.lane]
                if same:
                    self._followers[same[0]].append(job)
                    continue
                i = next(i for i in range(len(self._running)) if self._free(i))
                self._running[i] = (job, self.executors[i].submit(job.fn, job.request, key=None))
        from ..worker import Event

        for lane, job, hit in cached:
            lane._deliver(job, Event("result", gen=job.gen, result=hit, cached=True, key=job.key))

    def _free(self, i: int) -> bool:
        """Idle and able to take a job: a SolverWorker being restarted has no process until its "ready" (a job
        sent then would be lost), so it waits for that event."""
        ex = self.executors[i]
        ready = getattr(ex, "ready", None)
        alive = getattr(ex, "_conn", True) is not None  # SolverWorker.restart reports before it starts anew
        # A cancelled job the child is still on (a point solve does not stop): a job sent now would wait behind
        # it, unseen, up to the time limit. The executor is free once that job is answered.
        idle = not getattr(ex, "busy", False)
        return self._running[i] is None and alive and idle and (ready is None or ready.is_set())

    # --- executor → lane ---
    def executor_event(self, index: int, ev) -> None:
        """Route an executor's event to the lane of the job it belongs to; free the executor when it is done."""
        if ev.kind == "ready":  # a (re)started process: it can take the next job
            self._dispatch()
            return
        with self._lock:
            r = self._running[index]
        answered = ev.kind in ("result", "error", "cancelled", "restarted")
        if r is None:
            if answered:  # a cancelled job answered: its executor is idle now
                self._dispatch()
            return
        job, gen = r
        if gen != ev.gen and ev.kind != "restarted":
            if answered:
                self._dispatch()
            return  # an older job of this executor (cancelled earlier): already accounted for
        finished = ev.kind in ("result", "error", "cancelled")
        if ev.kind == "restarted" and not ev.retrying:  # SolverWorker retries a crash once, never a hang
            finished = True  # the job was dropped (hung, or crashed twice): report and move on
        with self._lock:
            riders = list(self._followers[index])
            if finished:
                if self._running[index] is not None and self._running[index][0] is job:
                    self._running[index] = None
                self._followers[index] = []
                for j in [job] + riders:
                    self.stats[j.client].finished += 1
        for j in [job] + riders:
            lane = self._lanes.get((j.client, j.lane))
            if lane is not None:
                lane._deliver(j, ev)
        if finished:
            self._dispatch()

    def fairness(self) -> dict:
        """Per-client started/finished counts and waits (for tests and the benchmark)."""
        with self._lock:
            return {c: dict(submitted=s.submitted, started=s.started, finished=s.finished, replaced=s.replaced,
                            max_wait_s=max(s.waits_s, default=0.0),
                            mean_wait_s=sum(s.waits_s) / len(s.waits_s) if s.waits_s else 0.0)
                    for c, s in self.stats.items()}

    def close(self) -> None:
        for ex in self.executors:
            close = getattr(ex, "close", None)
            if close:
                close()


class _AnyReady:
    """``is_set()`` while at least one of the scheduler's executors has its solver process ready (a private
    sandbox opened while the solver processes still compile shows the countdown, as the shared mode does)."""

    def __init__(self, scheduler: FairScheduler):
        self._sched = scheduler

    def is_set(self) -> bool:
        flags = [getattr(ex, "ready", None) for ex in self._sched.executors]
        return any(f is None or f.is_set() for f in flags)


class ScheduledLane:
    """A per-client lane with the ``SolverWorker`` interface, backed by a :class:`FairScheduler`."""

    def __init__(self, scheduler: FairScheduler, client, name: str, handler: Callable, cache=None, heavy=None):
        from ..result_cache import ResultCache

        self._sched, self.client, self.name, self._handler = scheduler, client, name, handler
        self._heavy_sched, self._is_heavy = heavy if heavy is not None else (None, None)
        self.schedulers = [scheduler] + ([self._heavy_sched] if self._heavy_sched is not None else [])
        self.cache = cache if cache is not None else ResultCache(16)
        self._gen = 0
        self._keys: dict[int, Hashable] = {}
        self._lock = threading.Lock()
        self.closed = False
        self.restarts = 0
        self.ready = _AnyReady(scheduler)  # the session's "compiling the solver, N s left" while none is

    @property
    def latest_gen(self) -> int:
        return self._gen

    def submit(self, fn: str, request: Any, key: Hashable = None) -> int:
        from ..worker import Event

        with self._lock:
            self._gen += 1
            gen = self._gen
            self._keys[gen] = key
            for g in [g for g in self._keys if g < gen - 64]:
                del self._keys[g]
        hit = self.cache.get(key) if key is not None else None
        if hit is not None:
            for sched in self.schedulers:
                sched._withdraw(self.client, self.name, below_gen=gen)
            self._handler(Event("result", gen=gen, result=hit, cached=True, key=key))
            return gen
        target = self._route(fn, request)
        for sched in self.schedulers:  # the older job may wait or run in the other cost lane
            if sched is not target:
                sched._withdraw(self.client, self.name, below_gen=gen)
        target._enqueue(Job(self.client, self.name, gen, fn, request, key, target._clock()))
        return gen

    def _route(self, fn: str, request) -> FairScheduler:
        if self._heavy_sched is not None and self._is_heavy(fn, request):
            return self._heavy_sched
        return self._sched

    def cancel(self) -> int:
        with self._lock:
            self._gen += 1
            gen = self._gen
        for sched in self.schedulers:
            sched._withdraw(self.client, self.name, below_gen=gen)
        return gen

    def close(self) -> None:
        self.closed = True

    def _deliver(self, job: Job, ev) -> None:
        if self.closed:
            return
        key = self._keys.get(job.gen, job.key)
        if ev.kind == "result":
            self.cache.put(key, ev.result)
        if ev.kind == "restarted":
            self.restarts += 1
        out = replace(ev, gen=job.gen, key=key, stale=job.gen != self._gen and ev.kind != "restarted")
        try:
            self._handler(out)
        except Exception:  # a failing session handler must not stall the shared queue
            import traceback

            traceback.print_exc()
