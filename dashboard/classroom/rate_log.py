"""A log that rate-limits repeats: one line per kind per interval, then a count of what it left out.

Why: a hostile client can make the server report the same thing thousands of times a second (2000 bad messages grew
the log by 3.1 MB); the operator needs to see that it happened and how often, not every copy.
"""
from __future__ import annotations

import threading
import time

INTERVAL_S = 10.0  # why: at most one line per kind in 10 s is readable and bounds the log to a few kB a minute


class RateLimitedLog:
    """``line(kind, text)`` writes ``text`` unless a line of the same ``kind`` was written in the last ``interval_s``;
    the next line written for that kind says how many were suppressed."""

    def __init__(self, stream, interval_s: float = INTERVAL_S, clock=time.monotonic):
        self.stream, self.interval_s, self._clock = stream, interval_s, clock
        self._last: dict[str, float] = {}
        self._suppressed: dict[str, int] = {}
        self._lock = threading.Lock()
        self.written = 0

    def line(self, kind: str, text: str) -> bool:
        now = self._clock()
        with self._lock:
            last = self._last.get(kind)
            if last is not None and now - last < self.interval_s:
                self._suppressed[kind] = self._suppressed.get(kind, 0) + 1
                return False
            self._last[kind] = now
            n = self._suppressed.pop(kind, 0)
            self.written += 1
        more = f" [{n} more like this in the last {self.interval_s:.0f} s not shown]" if n else ""
        try:
            self.stream.write(text[:300] + more + "\n")
            self.stream.flush()
        except (OSError, ValueError):  # a closed terminal must not break the server
            pass
        return True
