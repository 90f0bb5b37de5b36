"""The private mode's fair queue on real solver processes: a hung job and a crashing job are reported to the
client that sent them, the process is restarted, and the other clients' work goes on (no stuck queue)."""
import os
import threading
import time

from dashboard.classroom.fair_queue import FairScheduler
from dashboard.worker import SolverWorker


def warm():
    """The pool's warm-up here: it imports this module in each child before "ready", so the jobs' 2 s limit is
    theirs alone (the import takes seconds on a loaded machine)."""


def hang(request, ctx=None):  # runs in the solver process
    time.sleep(600)


def die(request, ctx=None):
    os._exit(3)  # a segfault, an OOM kill


def echo(request, ctx=None):
    return request


def _collect():
    events, cond = [], threading.Condition()

    def handler(ev):
        with cond:
            events.append(ev)
            cond.notify_all()

    def wait_for(pred, timeout_s=60):
        deadline = time.monotonic() + timeout_s
        with cond:
            while not any(pred(e) for e in events):
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                cond.wait(left)
        return True
    return events, handler, wait_for


def test_hung_and_crashing_jobs_do_not_stall_the_queue():
    sched = FairScheduler(1, lambda cb: SolverWorker(cb, warmup="test_classroom_supervisor:warm", time_limit_s=2.0, name="test-pool").start())
    try:
        a_events, a, a_wait = _collect()
        b_events, b, b_wait = _collect()
        c_events, c, c_wait = _collect()
        lane_a, lane_b = sched.lane("a", "sweep", a), sched.lane("b", "sweep", b)
        lane_c = sched.lane("c", "sweep", c)
        lane_a.submit("test_classroom_supervisor:hang", None)
        lane_b.submit("test_classroom_supervisor:echo", "b-result")
        assert a_wait(lambda e: e.kind == "restarted" and e.error_kind == "timeout")
        assert b_wait(lambda e: e.kind == "result" and e.result == "b-result")
        assert not any(e.kind == "restarted" for e in b_events)  # only the sender hears of its job's fate
        # A job that kills its process twice is retried once, then dropped and reported; the queue moves on.
        lane_c.submit("test_classroom_supervisor:die", None)
        lane_b.submit("test_classroom_supervisor:echo", "b-again")
        assert c_wait(lambda e: e.kind == "restarted" and "dropped" in e.message, 90)
        assert b_wait(lambda e: e.kind == "result" and e.result == "b-again", 90)
        assert sched.executors[0].restarts >= 3
        # And the pool still serves.
        lane_a.submit("test_classroom_supervisor:echo", "a-after")
        assert a_wait(lambda e: e.kind == "result" and e.result == "a-after")
    finally:
        sched.close()
