"""Issue 10, item 9b: one heavy job must not starve everyone; a hung job is killed and reported; caches by bytes.

* the time limit runs on the job the solver process is really on, however many requests are sent behind it;
* the fair queue never sends a job to a process still on a cancelled one;
* heavy jobs (smoothing) of both lanes share one process: a cheap job of another client runs meanwhile;
* a result cache never holds more bytes than its budget.
"""
import os
import queue
import threading
import time
from dataclasses import dataclass

import numpy as np

from dashboard.classroom.fair_queue import FairScheduler
from dashboard.jobs import PointRequest, SweepRequest, is_heavy
from dashboard.result_cache import ResultCache, result_nbytes
from dashboard.worker import Event, SolverWorker
from fake_executors import BusyExecutor
from solver.model import Model

PROBES = "tests.test_dashboard_worker"  # echo_after, run in the spawned child by name
HERE = __name__


def hang_announced(request, ctx):
    ctx.progress(0, 1)  # "started": the test sends more only once the child is on this job
    time.sleep(3600)


def sleep_announced(request, ctx):
    ctx.progress(0, 1)
    time.sleep(request["sleep_s"])
    return request["value"]


class Recorder:
    def __init__(self):
        self.q: queue.Queue = queue.Queue()
        self.all: list = []

    def __call__(self, ev):
        self.all.append((time.monotonic(), ev))
        self.q.put(ev)

    def wait(self, pred, timeout: float) -> Event:
        end = time.monotonic() + timeout
        while True:
            try:
                ev = self.q.get(timeout=max(0.01, end - time.monotonic()))
            except queue.Empty:
                raise AssertionError(f"no matching event in {timeout} s; got {[(e.kind, e.gen) for _, e in self.all]}")
            if pred(ev):
                return ev


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/status") as f:
            return "State:\tZ" not in f.read()
    except FileNotFoundError:
        return False


# --- the time limit ---
def test_hung_job_is_killed_and_reported_while_newer_requests_keep_arriving():
    """The hang of 4acdbe2: each job sent behind a hung one restarted its clock, so it was never killed."""
    limit_s = 2.0
    rec = Recorder()
    w = SolverWorker(rec, time_limit_s=limit_s, name="limit").start()
    try:
        assert w.ready.wait(60)
        hung_pid = w.pid
        g_hang = w.submit(f"{HERE}:hang_announced", None)
        rec.wait(lambda e: e.kind == "progress" and e.gen == g_hang, timeout=60)  # on a loaded machine: seconds
        t0 = time.monotonic()  # the limit counts from the send; from here it is at most limit_s away
        stop = threading.Event()
        last = {}

        def keep_asking():  # a client moving its slider: a new request every 0.4 s, for longer than the limit
            while not stop.wait(0.4):
                last["gen"] = w.submit(f"{PROBES}:echo_after", {"sleep_s": 0.0, "value": "after"})
        t = threading.Thread(target=keep_asking, daemon=True)
        t.start()
        ev = rec.wait(lambda e: e.kind == "restarted", timeout=limit_s + 4.0)
        stop.set()
        t.join(2)
        assert ev.error_kind == "timeout" and ev.gen == g_hang and "time limit" in ev.message
        assert time.monotonic() - t0 < limit_s + 4.0
        assert not _alive(hung_pid), "the hung solver process still exists"
        assert w.pid != hung_pid
        g = last["gen"]  # the newest request never ran in the stuck process: it is answered by the new one
        assert rec.wait(lambda e: e.kind == "result" and e.gen == g, timeout=60).result == "after"
    finally:
        w.close()


def test_a_job_dropped_unstarted_is_answered():
    """Every job sent gets an answer: the parent then knows which job the child is on."""
    rec = Recorder()
    w = SolverWorker(rec, name="answers").start()
    try:
        assert w.ready.wait(60)
        g1 = w.submit(f"{HERE}:sleep_announced", {"sleep_s": 0.6, "value": 1})
        rec.wait(lambda e: e.kind == "progress" and e.gen == g1, timeout=60)  # g1 running
        g2 = w.submit(f"{PROBES}:echo_after", {"sleep_s": 0.0, "value": 2})  # waits in the mailbox
        g3 = w.submit(f"{PROBES}:echo_after", {"sleep_s": 0.0, "value": 3})  # replaces g2 there
        assert rec.wait(lambda e: e.gen == g2, timeout=10).kind == "cancelled"
        assert rec.wait(lambda e: e.gen == g3 and e.kind == "result", timeout=10).result == 3
        assert [e.kind for _, e in rec.all if e.gen == g1 and e.kind != "progress"] == ["result"]
        assert not w.busy
    finally:
        w.close()


# --- the fair queue with cost lanes (fake executors) ---
def test_no_job_is_sent_to_a_process_still_on_a_cancelled_job():
    sched = FairScheduler(1, BusyExecutor)
    ex = sched.executors[0]
    got = queue.Queue()
    a = sched.lane("a", "point", lambda ev: None)
    b = sched.lane("b", "point", lambda ev: got.put(ev) if ev.kind == "result" else None)
    release = threading.Event()
    a.submit("f", {"tag": "a-slow", "release": release})
    time.sleep(0.05)
    a.cancel()  # a's client moved on: its job is cancelled but the process is still on it
    b.submit("f", {"tag": "b-cheap", "seconds": 0.0})
    time.sleep(0.3)
    assert ex.ran == ["a-slow"], "b's job was sent to a process that is still on a's job"
    release.set()
    assert got.get(timeout=10).result == "b-cheap"  # dispatched as soon as the process is free


def _spec(smoothing):
    return Model(damping_ratio=0.05, load=0.2, stiffness=((0.1, 0.0),), error=(), smoothing=smoothing)


def test_is_heavy_is_the_smoothing():
    assert is_heavy("dashboard.jobs:point", PointRequest(_spec(50.0), 1.0))
    assert is_heavy("dashboard.jobs:sweep", SweepRequest(_spec(50.0), 0.5, 2.0, 40))
    assert not is_heavy("dashboard.jobs:point", PointRequest(_spec(None), 1.0))
    assert not is_heavy("dashboard.jobs:sweep", SweepRequest(_spec(None), 0.5, 2.0, 40))


def test_heavy_jobs_use_one_process_and_cheap_jobs_of_others_still_run():
    cheap_points, cheap_sweeps = FairScheduler(1, BusyExecutor), FairScheduler(1, BusyExecutor)
    heavy = FairScheduler(1, BusyExecutor)
    route = (heavy, lambda fn, req: req["heavy"])
    got = {c: queue.Queue() for c in "abc"}
    lanes = {}
    for c in "abc":
        h = (lambda c: lambda ev: got[c].put(ev.result) if ev.kind == "result" and not ev.stale else None)(c)
        lanes[c] = (cheap_points.lane(c, "point", h, heavy=route), cheap_sweeps.lane(c, "sweep", h, heavy=route))
    release = threading.Event()
    # two clients ask for smoothing point solves and sweeps at once (the issue: both processes taken)
    for c in "ab":
        lanes[c][0].submit("point", {"heavy": True, "tag": f"{c}-heavy-point", "release": release})
        lanes[c][1].submit("sweep", {"heavy": True, "tag": f"{c}-heavy-sweep", "release": release})
    time.sleep(0.2)
    busy_heavy = [ex for s in (cheap_points, cheap_sweeps, heavy) for ex in s.executors if ex.busy]
    assert busy_heavy == heavy.executors, "a heavy job runs outside the heavy process"
    assert heavy.executors[0].running == 1  # one at a time
    # a third client's plain speed change is answered while the heavy ones run
    lanes["c"][0].submit("point", {"heavy": False, "tag": "c-cheap", "seconds": 0.0})
    assert got["c"].get(timeout=5) == "c-cheap"
    assert not release.is_set() and heavy.executors[0].running == 1
    release.set()
    done = {got[c].get(timeout=20) for c in "ab" for _ in range(2)}
    assert done == {"a-heavy-point", "a-heavy-sweep", "b-heavy-point", "b-heavy-sweep"}
    assert all("heavy" in t for t in heavy.executors[0].ran)
    assert cheap_points.executors[0].ran == ["c-cheap"] and cheap_sweeps.executors[0].ran == []


def test_a_newer_cheap_request_withdraws_the_older_heavy_one():
    cheap, heavy = FairScheduler(1, BusyExecutor), FairScheduler(1, BusyExecutor)
    got = queue.Queue()
    lane = cheap.lane("a", "point", lambda ev: got.put(ev) if ev.kind == "result" else None,
                      heavy=(heavy, lambda fn, req: req["heavy"]))
    blocker = threading.Event()
    other = heavy.lane("z", "point", lambda ev: None)
    other.submit("point", {"tag": "z-heavy", "release": blocker})  # the heavy process is busy: a's heavy job waits
    time.sleep(0.05)
    lane.submit("point", {"heavy": True, "tag": "a-heavy", "release": blocker})
    g = lane.submit("point", {"heavy": False, "tag": "a-cheap", "seconds": 0.0})  # smoothing switched off again
    ev = got.get(timeout=5)
    assert ev.result == "a-cheap" and ev.gen == g and not ev.stale
    blocker.set()
    time.sleep(0.3)
    assert heavy.executors[0].ran == ["z-heavy"], "the withdrawn heavy job still ran"


# --- caches by bytes ---
@dataclass
class _Result:
    x: np.ndarray
    note: str = ""


def test_result_nbytes_counts_the_arrays():
    r = _Result(np.zeros(1000), "ab")
    assert result_nbytes(r) == 8000 + 2
    assert result_nbytes([r, (r,), {"k": np.zeros(10, np.int8)}]) == 2 * 8002 + 10


def test_cache_never_exceeds_its_byte_budget():
    budget = 100_000
    c = ResultCache(max_entries=1000, max_bytes=budget)
    rng = np.random.default_rng(1)
    for i in range(300):
        c.put(i, _Result(np.zeros(int(rng.integers(100, 6000)))))
        assert c.nbytes <= budget
        assert c.nbytes == sum(result_nbytes(c.get(k)) for k in list(c._data))
    c.put("huge", _Result(np.zeros(budget)))  # larger than the whole budget: not cached, nothing evicted for it
    assert c.get("huge") is None and 0 < c.nbytes <= budget
    last = 299
    assert c.get(last) is not None  # the newest survive (LRU)
    c.put(last, _Result(np.zeros(10)))  # replacing an entry releases the old size
    assert c.nbytes <= budget and result_nbytes(c.get(last)) == 80
