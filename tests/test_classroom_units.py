"""Unit tests of the classroom pieces that need no server: presenter lock, client limit, fair queue, state file."""
import threading
import time

import pytest

from dashboard.classroom.access import PresenterLock, generate_key
from dashboard.classroom.client_limit import ClientLimiter
from dashboard.classroom.fair_queue import FairScheduler
from fake_executors import FakeExecutor


# --- presenter lock ---
class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_generated_key_is_random_readable_and_128_bits():
    from dashboard.classroom.access import KEY_ALPHABET, key_bits

    keys = {generate_key() for _ in range(50)}
    assert len(keys) == 50
    for k in keys:
        groups = k.split("-")
        assert all(len(g) == 4 for g in groups) and not set(k) & set("0o1li")
        assert set(k.replace("-", "")) <= set(KEY_ALPHABET)
        assert len(KEY_ALPHABET) ** len(k.replace("-", "")) >= 2**128  # the entropy of this very key's format
    assert key_bits() >= 128


def test_unlock_handover_release():
    changes = []
    lock = PresenterLock("sesame", on_change=lambda a, b: changes.append((a, b)))
    assert not lock.generated and lock.presenter is None
    ok, msg = lock.try_unlock(1, "wrong", source="10.0.0.1")
    assert not ok and msg == "wrong key"  # nothing about tries left or how close the guess was
    assert lock.try_unlock(1, " sesame ", source="10.0.0.1")[0] and lock.is_presenter(1) and not lock.is_presenter(2)
    assert not lock.is_presenter(None)  # programmatic updates are not a client
    assert not lock.hand_over(2, 3)  # only the presenter hands over
    assert lock.hand_over(1, 2) and lock.is_presenter(2) and not lock.is_presenter(1)
    ok, msg = lock.try_unlock(3, "sesame")  # the key holder can always take control back
    assert ok and "taken over" in msg and lock.is_presenter(3)
    lock.release(2)
    assert lock.is_presenter(3)
    lock.release(3)
    assert lock.presenter is None
    assert changes == [(None, 1), (1, 2), (2, 3), (3, None)]


def test_refusals_are_the_same_whatever_the_guess():
    lock = PresenterLock("k3y-k3y-k3y-k3y", free_attempts=100)
    msgs = {lock.try_unlock(1, guess, source="a")[1] for guess in ("", "k", "k3y-k3y-k3y-k3", "k3y-k3y-k3y-k3y-",
                                                                      "x" * 1000, "K3Y-K3Y-K3Y-K3Y")}
    assert msgs == {"wrong key"}


def test_lockout_per_address_backs_off_exponentially_across_connections():
    clock = FakeClock()
    lock = PresenterLock("k3y", free_attempts=3, backoff_start_s=2, clock=clock)
    for cid in (1, 2, 3):  # three connections (a reconnect each time) from one address
        assert lock.try_unlock(cid, "x", source="10.0.0.7") == (False, "wrong key")
    ok, msg = lock.try_unlock(4, "y", source="10.0.0.7")  # a fourth connection: still the same address
    assert not ok and msg == "wrong key: try again in 2 s"
    assert lock.try_unlock(5, "k3y", source="10.0.0.7") == (False, "try again in 2 s")  # not even checked
    assert lock.try_unlock(6, "k3y", source="10.0.0.8")[0]  # another address is not affected
    waits = []
    for _ in range(5):  # each further wrong key doubles the wait
        clock.t += waits[-1] if waits else 2.0
        ok, msg = lock.try_unlock(9, "z", source="10.0.0.7")
        waits.append(float(msg.rsplit(" ", 2)[1]))
    assert waits == [4, 8, 16, 32, 64]
    clock.t += 64
    assert lock.try_unlock(9, "k3y", source="10.0.0.7")[0]
    assert lock.try_unlock(10, "x", source="10.0.0.7") == (False, "wrong key")  # success forgave the count


def test_server_wide_budget_bounds_many_addresses():
    clock = FakeClock()
    lock = PresenterLock("k3y", free_attempts=3, server_burst=30, server_refill_s=6, clock=clock)
    for i in range(10):  # 10 addresses, 3 free wrong keys each: the server-wide bucket is empty
        for _ in range(3):
            assert not lock.try_unlock(i, "x", source=f"10.0.1.{i}")[0]
    assert lock.checked == 30
    ok, msg = lock.try_unlock(99, "k3y", source="10.0.2.1")  # a fresh address, even with the right key, waits
    assert not ok and msg == "try again in 6 s" and lock.checked == 30
    clock.t = 6.0  # one token back: one more key is checked
    assert lock.try_unlock(99, "k3y", source="10.0.2.1")[0]
    # Long-run: 1000 addresses guessing for 10 minutes get 10 a minute, not 1000 × 3.
    lock2 = PresenterLock("k3y", server_burst=30, server_refill_s=6, clock=clock)
    clock.t = 0.0
    for step in range(600):
        clock.t = float(step)
        for j in range(20):
            lock2.try_unlock(j, "x", source=f"10.{step % 50}.{j}.1")
    assert lock2.checked <= 30 + 600 / 6 + 1


def test_one_address_cannot_empty_the_server_budget():
    clock = FakeClock()
    lock = PresenterLock("k3y", clock=clock)  # the defaults
    for step in range(3600):  # one address guessing as fast as it is answered, for an hour
        clock.t = step / 10
        lock.try_unlock(1, "x", source="10.9.9.9")
    assert lock.try_unlock(2, "k3y", source="10.0.0.2")[0]  # the presenter, elsewhere, gets in at once


def test_remote_source_groups_ipv6_by_64():
    from dashboard.classroom.remote import source_of

    assert source_of("127.0.0.2") == "127.0.0.2"
    assert source_of("::ffff:10.1.2.3") == "10.1.2.3"
    assert source_of("2001:db8:1:2:aaaa::1") == source_of("2001:db8:1:2:bbbb::9") == "2001:db8:1:2::/64"
    assert source_of("2001:db8:1:3::1") != source_of("2001:db8:1:2::1")


def test_empty_key_refused():
    with pytest.raises(ValueError):
        PresenterLock("  ")


# --- client limit ---
def test_client_limiter():
    lim = ClientLimiter(2)
    assert lim.admit("a") and lim.admit("b") and lim.admit("a")
    assert not lim.admit("c") and lim.refused == 1
    assert "full" in lim.full_notice() and "--max-clients 2" in lim.full_notice()
    lim.release("a")
    assert lim.admit("c") and lim.count == 2
    assert ClientLimiter(None).admit("x")
    with pytest.raises(ValueError):
        ClientLimiter(0)


# --- fair scheduler (fake executors: threads that sleep for the requested duration) ---
def _run_clients(n_clients, jobs_each, seconds, n_workers):
    sched = FairScheduler(n_workers, FakeExecutor)
    got = {c: [] for c in range(n_clients)}
    done = threading.Event()
    lanes = {}

    def handler_for(c):
        def handler(ev):
            if ev.kind == "result" and not ev.stale:
                got[c].append(ev.result)
                if len(got[c]) < jobs_each:  # the client asks for its next sweep when the last one arrived
                    lanes[c].submit("f", {"seconds": seconds, "tag": (c, len(got[c]))})
                if all(len(v) >= jobs_each for v in got.values()):
                    done.set()
        return handler

    for c in range(n_clients):
        lanes[c] = sched.lane(c, "sweep", handler_for(c))
    for c in range(n_clients):
        lanes[c].submit("f", {"seconds": seconds, "tag": (c, 0)})
    assert done.wait(60), {c: len(v) for c, v in got.items()}
    return sched, got


def test_round_robin_gives_every_client_its_share():
    n, k, dt = 10, 2, 0.02
    sched, got = _run_clients(n, 5, dt, k)
    stats = sched.fairness()
    assert all(len(v) == 5 for v in got.values())
    assert all(s["started"] == 5 for s in stats.values())
    # Round-robin with one job per client: a job waits for at most one job of every other client, shared by
    # the k workers: ceil((n - 1) / k) job durations (plus scheduling slack on a loaded machine).
    bound = -(-(n - 1) // k) * dt
    worst = max(s["max_wait_s"] for s in stats.values())
    assert worst <= bound + 0.25, (worst, bound)


def test_newest_request_replaces_pending_and_cancels_running():
    sched = FairScheduler(1, FakeExecutor)
    events = []
    lane = sched.lane("a", "sweep", events.append)
    other = sched.lane("b", "sweep", lambda ev: None)
    other.submit("f", {"seconds": 0.3, "tag": "b0"})  # occupies the only worker
    for i in range(5):
        lane.submit("f", {"seconds": 0.01, "tag": f"a{i}"})  # only the newest stays pending
    assert sched.pending_count == 1 and sched.stats["a"].replaced == 4
    deadline = time.monotonic() + 5
    while not any(e.kind == "result" for e in events) and time.monotonic() < deadline:
        time.sleep(0.01)
    results = [e.result for e in events if e.kind == "result"]
    assert results == ["a4"] and not events[-1].stale
    # A running cancellable job is stopped by a newer request of the same lane.
    lane.submit("f", {"seconds": 5.0, "tag": "long", "cancellable": True})
    time.sleep(0.05)
    t0 = time.monotonic()
    lane.submit("f", {"seconds": 0.01, "tag": "short"})
    while not any(e.kind == "result" and e.result == "short" for e in events) and time.monotonic() < t0 + 5:
        time.sleep(0.01)
    assert time.monotonic() - t0 < 1.0


def test_cached_result_is_served_without_queueing():
    sched = FairScheduler(1, FakeExecutor)
    events = []
    lane = sched.lane("a", "point", events.append)
    lane.submit("f", {"seconds": 0.01, "tag": "x"}, key=("k", 1))
    deadline = time.monotonic() + 5
    while not events and time.monotonic() < deadline:
        time.sleep(0.01)
    jobs = sched.executors[0].jobs
    lane.submit("f", {"seconds": 0.01, "tag": "x"}, key=("k", 1))
    assert events[-1].cached and events[-1].result == "x" and sched.executors[0].jobs == jobs


def test_dropped_client_frees_its_slots():
    sched = FairScheduler(1, FakeExecutor)
    seen = []
    a = sched.lane("a", "sweep", seen.append)
    sched.lane("b", "sweep", lambda ev: None).submit("f", {"seconds": 0.2, "tag": "b"})
    a.submit("f", {"seconds": 0.01, "tag": "a"})
    sched.drop_client("a")
    assert sched.pending_count == 0
    time.sleep(0.4)
    assert seen == [] and "a" not in sched.running_clients()


# --- state file ---
def test_state_store_atomic_debounced_roundtrip(tmp_path):
    from dashboard.settings import Settings
    from dashboard.classroom.state_store import StateStore, settings_from_state, settings_to_state

    path = tmp_path / "state.json"
    store = StateStore(path, debounce_s=0.5)  # far longer than the 20 calls below take, even on a loaded machine
    assert store.load() is None
    s = Settings(preset="cnh-28-43", torque_Nm=300.0, damping_ratio=0.02, speed=1.3, errors_enabled=True,
                 tolerance_um=(8.0, 9.5), seed=42, smoothing=False)
    for i in range(20):  # a drag: many changes, one write
        store.save_soon(settings_to_state(s.replace(speed=1.0 + i / 100)))
    deadline = time.monotonic() + 10
    while store.writes == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.7)  # a second write, if the debounce failed, would have happened by now
    assert store.writes == 1
    back = settings_from_state(store.load(), Settings)
    assert back == s.replace(speed=1.19)
    assert [p.name for p in tmp_path.iterdir()] == ["state.json"]  # no temp file left behind
    path.write_text("{not json")
    assert store.load() is None
    path.write_text('{"version": 99, "state": {}}')
    assert store.load() is None
    from dashboard.classroom.state_store import StateFileError
    with pytest.raises(StateFileError, match="speed"):
        settings_from_state(dict(settings_to_state(s), speed=float("nan")), Settings)


# --- private sessions: connect/disconnect races ---
class _Client:
    def __init__(self, cid):
        self.client_id = cid


class _Session:
    def __init__(self):
        self.closed = False

    def close(self):
        self.closed = True


def test_private_sessions_free_on_disconnect_even_while_building():
    from dashboard.classroom.private import PrivateSessions

    dropped, refused, made = [], [], {}
    gate = threading.Event()

    def make(client):
        if client.client_id == 2:
            gate.wait(5)  # client 2 is slow to build
        made[client.client_id] = _Session()
        return made[client.client_id]

    ps = PrivateSessions(make, drop_client=dropped.append, limiter=ClientLimiter(2),
                         on_refused=lambda c: refused.append(c.client_id))
    ps.connect(_Client(1))
    t = threading.Thread(target=ps.connect, args=(_Client(2),))
    t.start()
    time.sleep(0.05)
    ps.connect(_Client(3))  # over the limit (1 and 2 are admitted)
    assert refused == [3]
    ps.disconnect(_Client(2))  # leaves while being built
    gate.set()
    t.join(5)
    assert made[2].closed and 2 in dropped and 2 not in ps.sessions
    ps.disconnect(_Client(1))
    assert made[1].closed and ps.count == 0 and ps.limiter.count == 0
    ps.disconnect(_Client(3))  # a refused client leaving is harmless
    assert ps.limiter.count == 0 and ps.freed == 2


def test_identical_requests_of_many_clients_run_once():
    sched = FairScheduler(2, FakeExecutor)
    from dashboard.result_cache import ResultCache

    cache = ResultCache(8)
    got = {}
    lanes = [sched.lane(c, "sweep", lambda ev, c=c: got.setdefault(c, []).append(ev), cache=cache)
             for c in range(12)]
    for lane in lanes:  # everybody opens the default preset at once
        lane.submit("f", {"seconds": 0.2, "tag": "default"}, key=("sweep", "default"))
    deadline = time.monotonic() + 5
    while len(got) < 12 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert sorted(got) == list(range(12))
    assert all(evs[-1].kind == "result" and evs[-1].result == "default" and not evs[-1].stale for evs in got.values())
    assert sum(ex.jobs for ex in sched.executors) == 1
    # The leader leaves: the job keeps running for the riders.
    got.clear()
    for lane in lanes[:3]:
        lane.submit("f", {"seconds": 0.3, "tag": "b"}, key=("sweep", "b"))
    time.sleep(0.05)
    sched.drop_client(0)
    deadline = time.monotonic() + 5
    while len(got) < 2 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert sorted(got) == [1, 2] and all(evs[-1].result == "b" for evs in got.values())


def _wait_results(events: dict, names, timeout_s: float = 5.0) -> dict:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if all(any(e.kind == "result" and not e.stale for e in events[n]) for n in names):
            break
        time.sleep(0.01)
    return {n: [(e.kind, e.result, e.stale) for e in events[n]] for n in names}


def _dispatch_from_another_thread(sched) -> None:
    """What the executor's reader thread does after a job ends, run while the caller is inside the scheduler;
    it waits (briefly) for the scheduler's lock if the caller holds it, as a real second thread would."""
    t = threading.Thread(target=sched._dispatch, daemon=True)
    t.start()
    t.join(0.3)


def test_a_request_started_by_another_thread_is_not_cancelled_by_its_own_submit():
    """The private-mode stall (one of ten clients stuck at "sweep: queued"): a submit put its job in
    the queue, another thread's dispatch started it, then the submit's cancel of the lane's *older* running job
    matched this new job and stopped it; the lane never heard back."""
    sched = FairScheduler(1, FakeExecutor)
    events = {"a": []}
    lane = sched.lane("a", "sweep", events["a"].append)
    inner = sched._cancel_running

    def cancel_with_a_concurrent_dispatch(match):
        _dispatch_from_another_thread(sched)
        inner(match)
    sched._cancel_running = cancel_with_a_concurrent_dispatch
    lane.submit("f", {"seconds": 0.01, "tag": "a0", "cancellable": True})
    got = _wait_results(events, ["a"])
    assert ("result", "a0", False) in got["a"], got


def test_a_cancel_never_stops_the_next_job_given_to_that_executor():
    """Cancelling a running job frees its executor; the executor's cancel must reach it before any other
    thread can hand it a new job, or that new job (another client's) is the one cancelled."""
    events = {"a": [], "b": []}
    sched = FairScheduler(1, FakeExecutor)
    a = sched.lane("a", "sweep", events["a"].append)
    b = sched.lane("b", "sweep", events["b"].append)
    a.submit("f", {"seconds": 5.0, "tag": "a-long", "cancellable": True})
    b.submit("f", {"seconds": 0.01, "tag": "b0", "cancellable": True})  # waits for the only executor
    ex = sched.executors[0]
    inner = ex.cancel

    def cancel_with_a_concurrent_dispatch():
        _dispatch_from_another_thread(sched)
        return inner()
    ex.cancel = cancel_with_a_concurrent_dispatch
    a.submit("f", {"seconds": 0.01, "tag": "a1", "cancellable": True})  # supersedes a-long
    got = _wait_results(events, ["a", "b"])
    assert ("result", "a1", False) in got["a"] and ("result", "b0", False) in got["b"], got


def test_an_older_submit_arriving_late_does_not_replace_the_newer():
    """Two threads submitting to one lane may reach the queue out of order: the newest generation stays."""
    events = {"a": []}
    sched = FairScheduler(1, FakeExecutor)
    sched.lane("b", "sweep", lambda ev: None).submit("f", {"seconds": 0.2, "tag": "b"})  # keeps the executor busy
    a = sched.lane("a", "sweep", events["a"].append)
    from dashboard.classroom.fair_queue import Job

    a._gen = 2  # generations 1 and 2 were handed out; 2 reaches the queue first
    sched._enqueue(Job("a", "sweep", 2, "f", {"seconds": 0.01, "tag": "new"}, None, time.monotonic()))
    sched._enqueue(Job("a", "sweep", 1, "f", {"seconds": 0.01, "tag": "old"}, None, time.monotonic()))
    got = _wait_results(events, ["a"])
    assert got["a"] == [("result", "new", False)], got


def test_viser_push_race_is_absorbed():
    """viser 1.1.1's push() calls asyncio.Event.set() off the loop thread; the race raises 'deque mutated during
    iteration' after the message is buffered. The compat wrapper must absorb it and still wake the loop."""
    import asyncio

    import dashboard.viser_compat  # noqa: F401
    from viser.infra._async_message_buffer import AsyncMessageBuffer
    from viser import _messages

    loop = asyncio.new_event_loop()
    buf = AsyncMessageBuffer(loop, persistent_messages=False)

    class RacyEvent(asyncio.Event):
        calls = 0

        def set(self):
            RacyEvent.calls += 1
            if RacyEvent.calls == 1:
                raise RuntimeError("deque mutated during iteration")
            super().set()

    buf.message_event = RacyEvent()
    buf.push(_messages.GuiUpdateMessage("u1", {"value": 1.0}))  # does not raise
    assert len(buf.message_from_id) == 1
    loop.run_until_complete(asyncio.sleep(0))  # the scheduled wake-up runs
    assert buf.message_event.is_set()
    with pytest.raises(RuntimeError, match="other"):
        buf.message_event = type("E", (asyncio.Event,), {"set": lambda self: (_ for _ in ()).throw(
            RuntimeError("other"))})()
        buf.push(_messages.GuiUpdateMessage("u2", {"value": 2.0}))
    loop.close()


def test_a_private_lane_is_ready_only_once_a_solver_process_is():
    """A sandbox opened while the solver processes compile shows the countdown (Session._start asks the lane)."""
    sched = FairScheduler(2, FakeExecutor)
    for ex in sched.executors:
        ex.ready = threading.Event()
    lane = sched.lane("c1", "point", lambda ev: None)
    assert not lane.ready.is_set()
    sched.executors[1].ready.set()
    assert lane.ready.is_set()
