"""The dashboard's background worker protocol: newest wins, stale dropped, cancel, cache, supervision.

The job functions below are protocol probes (sleep, count, crash), run in the spawned child by name; the solver
itself is exercised in test_dashboard_jobs.py.
"""
import os
import queue
import threading
import time

import pytest

from dashboard.result_cache import ResultCache
from dashboard.worker import Event, SolverWorker
from solver.cancel import Cancelled
from solver.validation import InputError

HERE = __name__  # the child imports this module by name (spawn passes sys.path on)


def echo_after(request, ctx):
    time.sleep(request["sleep_s"])
    return request["value"]


def echo_announced(request, ctx):
    ctx.progress(0, 1)  # "started": lets a test supersede it while it runs
    time.sleep(request["sleep_s"])
    return request["value"]


def count_until_stopped(request, ctx):
    for i in range(request["steps"]):
        if ctx.should_stop():
            raise Cancelled()
        ctx.progress(i + 1, request["steps"])
        if i == 0:
            ctx.partial("coarse")
        time.sleep(0.02)
    return "finished"


def bad_input(request, ctx):
    raise InputError("torque_Nm", "must be > 0, got -5")


def crash(request, ctx):
    raise RuntimeError("boom")


def die(request, ctx):
    os._exit(3)


def hang(request, ctx):
    time.sleep(3600)


def warm():
    """The lanes' warm-up in these tests: resolving it imports this module in the child before it says "ready",
    so a job's time is its own, not the import's (seconds on a loaded machine, against limits of 1-2 s here)."""


class Recorder:
    def __init__(self):
        self.q: queue.Queue[Event] = queue.Queue()
        self.all: list[Event] = []

    def __call__(self, ev: Event):
        self.all.append(ev)
        self.q.put(ev)

    def wait(self, pred, timeout=30.0) -> Event:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                ev = self.q.get(timeout=max(0.01, end - time.monotonic()))
            except queue.Empty:
                break
            if pred(ev):
                return ev
        raise AssertionError(f"no matching event; got {[(e.kind, e.gen, e.result) for e in self.all]}")


@pytest.fixture
def worker():
    rec = Recorder()
    w = SolverWorker(rec, warmup=f"{HERE}:warm", time_limit_s=2.0, name="test").start()
    assert w.ready.wait(60)
    w.rec = rec
    yield w
    w.close()


def test_newest_request_wins_and_stale_are_dropped(worker):
    rec = worker.rec
    g1 = worker.submit(f"{HERE}:echo_announced", {"sleep_s": 0.5, "value": 1})
    rec.wait(lambda e: e.kind == "progress" and e.gen == g1)  # g1 is running now
    gens = [worker.submit(f"{HERE}:echo_after", {"sleep_s": 0.05, "value": v}) for v in (2, 3, 4)]
    last = rec.wait(lambda e: e.kind == "result" and e.gen == gens[-1])
    assert last.result == 4 and not last.stale
    results = [e for e in rec.all if e.kind == "result"]
    # g1 finished (it was running, it cannot be interrupted) and is flagged stale; 2 and 3 were never run
    assert [e.result for e in results] == [1, 4]
    assert results[0].gen == g1 and results[0].stale


def test_running_job_is_cancelled_by_a_newer_one(worker):
    rec = worker.rec
    g1 = worker.submit(f"{HERE}:count_until_stopped", {"steps": 5000})
    rec.wait(lambda e: e.kind == "partial" and e.gen == g1 and e.result == "coarse")
    rec.wait(lambda e: e.kind == "progress" and e.gen == g1 and e.done >= 3)
    g2 = worker.submit(f"{HERE}:echo_after", {"sleep_s": 0.0, "value": "new"})
    rec.wait(lambda e: e.kind == "cancelled" and e.gen == g1, timeout=30)
    assert rec.wait(lambda e: e.kind == "result" and e.gen == g2).result == "new"


def test_cancel_without_new_job(worker):
    rec = worker.rec
    g1 = worker.submit(f"{HERE}:count_until_stopped", {"steps": 5000})
    rec.wait(lambda e: e.kind == "progress" and e.gen == g1)
    worker.cancel()
    rec.wait(lambda e: e.kind == "cancelled" and e.gen == g1, timeout=30)


def test_cache_by_key_answers_at_once(worker):
    rec = worker.rec
    g1 = worker.submit(f"{HERE}:echo_after", {"sleep_s": 0.2, "value": "a"}, key=("a", 1.0))
    rec.wait(lambda e: e.kind == "result" and e.gen == g1)
    g2 = worker.submit(f"{HERE}:echo_after", {"sleep_s": 0.2, "value": "never run"}, key=("a", 1.0))
    ev = rec.wait(lambda e: e.kind == "result" and e.gen == g2)
    assert ev.cached and ev.result == "a"  # answered in submit(), never sent to the child
    # a stale result is cached too: it is valid for its own inputs
    g3 = worker.submit(f"{HERE}:echo_announced", {"sleep_s": 1.0, "value": "b"}, key="b")  # superseded while running (time limit 2 s)
    rec.wait(lambda e: e.kind == "progress" and e.gen == g3)  # superseded while running, not dropped unrun
    worker.submit(f"{HERE}:echo_after", {"sleep_s": 0.0, "value": "c"}, key="c")
    rec.wait(lambda e: e.kind == "result" and e.gen == g3 and e.stale)
    assert worker.cache.get("b") == "b"


def test_errors_are_reported_and_worker_keeps_serving(worker):
    rec = worker.rec
    g = worker.submit(f"{HERE}:bad_input", None)
    ev = rec.wait(lambda e: e.kind == "error" and e.gen == g)
    assert ev.error_kind == "input" and ev.message.startswith("torque_Nm must be > 0")
    g = worker.submit(f"{HERE}:crash", None)
    ev = rec.wait(lambda e: e.kind == "error" and e.gen == g)
    assert ev.error_kind == "crash" and "boom" in ev.message
    g = worker.submit(f"{HERE}:echo_after", {"sleep_s": 0.0, "value": 7})
    assert rec.wait(lambda e: e.kind == "result" and e.gen == g).result == 7


def test_dead_child_is_restarted_and_newest_job_retried(worker):
    rec = worker.rec
    pid = worker.pid
    worker.submit(f"{HERE}:die", None)
    ev = rec.wait(lambda e: e.kind == "restarted")
    assert "exited unexpectedly" in ev.message and worker.pid != pid
    g = worker.submit(f"{HERE}:echo_after", {"sleep_s": 0.0, "value": "alive"})
    assert rec.wait(lambda e: e.kind == "result" and e.gen == g).result == "alive"


def test_hung_job_hits_time_limit(worker):
    rec = worker.rec
    worker.submit(f"{HERE}:hang", None)
    ev = rec.wait(lambda e: e.kind == "restarted", timeout=10)
    assert ev.error_kind == "timeout"
    assert worker.ready.wait(60)
    g = worker.submit(f"{HERE}:echo_after", {"sleep_s": 0.0, "value": "after"})
    assert rec.wait(lambda e: e.kind == "result" and e.gen == g).result == "after"


def test_result_cache_is_lru():
    c = ResultCache(max_entries=2)
    c.put("a", 1)
    c.put("b", 2)
    assert c.get("a") == 1
    c.put("c", 3)  # evicts b (least recently used)
    assert c.get("b") is None and c.get("a") == 1 and c.get("c") == 3


def test_job_that_kills_the_process_twice_is_dropped(worker):
    rec = worker.rec
    g = worker.submit(f"{HERE}:die", None)
    first = rec.wait(lambda e: e.kind == "restarted" and e.gen == g)
    second = rec.wait(lambda e: e.kind == "restarted" and e.gen == g)
    assert "dropped" not in first.message and "dropped" in second.message
    time.sleep(0.5)
    assert sum(e.kind == "restarted" for e in rec.all) == 2  # no restart loop
    g = worker.submit(f"{HERE}:echo_after", {"sleep_s": 0.0, "value": "alive"})
    assert rec.wait(lambda e: e.kind == "result" and e.gen == g).result == "alive"


def test_a_job_submitted_while_the_process_restarts_is_not_lost():
    """A request arriving between the kill of a hung process and the start of the new one (here: the owner
    reacting to the "restarted" report at once) is sent to the new process, not dropped with the old pipe."""
    rec, box = Recorder(), {}

    def handler(ev):
        rec(ev)
        if ev.kind == "restarted" and "gen" not in box:
            box["gen"] = w.submit(f"{HERE}:echo_after", {"sleep_s": 0.0, "value": "after restart"})

    w = SolverWorker(handler, warmup=f"{HERE}:warm", time_limit_s=1.0, name="test").start()
    try:
        assert w.ready.wait(60)
        w.submit(f"{HERE}:hang", None)
        ev = rec.wait(lambda e: e.kind == "restarted", timeout=15)
        assert ev.error_kind == "timeout" and not ev.retrying  # the hung job itself is dropped
        got = rec.wait(lambda e: e.kind == "result" and e.gen == box.get("gen"), timeout=60)
        assert got.result == "after restart"
    finally:
        w.close()


def test_a_process_dying_while_idle_does_not_rerun_the_finished_job(worker):
    import signal

    rec = worker.rec
    g = worker.submit(f"{HERE}:echo_after", {"sleep_s": 0.0, "value": "once"})
    rec.wait(lambda e: e.kind == "result" and e.gen == g)
    os.kill(worker.pid, signal.SIGKILL)
    ev = rec.wait(lambda e: e.kind == "restarted")
    assert not ev.retrying
    assert worker.ready.wait(60)
    time.sleep(0.5)
    assert sum(e.kind == "result" and e.gen == g for e in rec.all) == 1


def slow_warm():
    time.sleep(2.5)


def test_the_warm_up_does_not_count_against_a_jobs_time_limit():
    """A job sent while the child still compiles (numba: minutes on a loaded machine) is timed from "ready":
    counted from the send, the watchdog killed the warm-up, and the new process compiled again, for ever."""
    rec = Recorder()
    w = SolverWorker(rec, warmup=f"{HERE}:slow_warm", time_limit_s=1.0, name="test").start()
    try:
        g = w.submit(f"{HERE}:echo_after", {"sleep_s": 0.0, "value": "after warm-up"})
        assert rec.wait(lambda e: e.kind == "result" and e.gen == g, timeout=60).result == "after warm-up"
        assert not any(e.kind == "restarted" for e in rec.all), [(e.kind, e.message) for e in rec.all]
    finally:
        w.close()
