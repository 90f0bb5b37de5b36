"""The child side of a solver lane (dashboard/worker.py has the protocol): a listener thread keeps the newest job
in a one-slot mailbox, the main loop runs it and answers result / cancelled / error. Runs in the spawned process.
"""
from __future__ import annotations

import importlib
import os
import threading
import time
import traceback
from typing import Any, Callable


class JobContext:
    """Handed to a job function in the child: progress, cancellation and progressive (partial) results."""

    def __init__(self, gen: int, latest: Callable[[], int], send: Callable[[tuple], None]):
        self.gen = gen
        self._latest = latest
        self._send = send

    def should_stop(self) -> bool:
        return self._latest() != self.gen

    def progress(self, done: int, total: int) -> None:
        self._send(("progress", self.gen, int(done), int(total)))

    def partial(self, result: Any) -> None:
        self._send(("partial", self.gen, result))


def _resolve(spec: str) -> Callable:
    module, _, name = spec.partition(":")
    return getattr(importlib.import_module(module), name)


def child_main(conn, warmup: str | None) -> None:  # pragma: no cover - runs in the spawned process
    send_lock = threading.Lock()
    mailbox: dict[str, Any] = {"job": None, "latest": 0}
    cond = threading.Condition()

    def send(msg: tuple) -> None:
        with send_lock:
            conn.send(msg)

    def listen() -> None:
        while True:
            try:
                msg = conn.recv()
            except (EOFError, OSError):
                os._exit(0)  # the parent is gone: nothing left to serve
            with cond:
                dropped = mailbox["job"] if msg[0] in ("job", "cancel") else None
                if msg[0] == "job":
                    mailbox["job"], mailbox["latest"] = msg, msg[1]
                elif msg[0] == "cancel":
                    mailbox["job"], mailbox["latest"] = None, msg[1]
                if dropped is not None:  # never started: answered, so the parent's count of open jobs holds
                    send(("cancelled", dropped[1]))
                elif msg[0] == "stop":
                    os._exit(0)
                cond.notify()

    threading.Thread(target=listen, daemon=True, name="worker-listen").start()
    t0 = time.perf_counter()
    err = ""
    if warmup:
        try:
            _resolve(warmup)()
        except Exception as exc:  # reported, the worker still serves (the first job then pays the compile)
            err = f"{type(exc).__name__}: {exc}"
    send(("ready", time.perf_counter() - t0, err))

    from solver.cancel import Cancelled
    from solver.validation import InputError

    while True:
        with cond:
            while mailbox["job"] is None:
                cond.wait()
            _, gen, fn_spec, request = mailbox["job"]
            mailbox["job"] = None
        ctx = JobContext(gen, lambda: mailbox["latest"], send)
        t1 = time.perf_counter()
        try:
            result = _resolve(fn_spec)(request, ctx)
        except InputError as exc:
            send(("error", gen, "input", str(exc)))
            continue
        except Cancelled:  # the job saw should_stop() True: superseded, not a failure
            send(("cancelled", gen))
            continue
        except Exception as exc:
            tb = traceback.format_exc(limit=-3)
            send(("error", gen, "crash", f"{type(exc).__name__}: {exc}\n{tb}"))
            continue
        send(("result", gen, result, time.perf_counter() - t1))
