"""A token bucket: the wire firewall's message budgets per connection (dashboard/classroom/firewall.py)."""
from __future__ import annotations

import time


class TokenBucket:
    """``rate_per_s`` tokens a second up to ``capacity``; ``take()`` spends one if there is one."""

    __slots__ = ("rate", "capacity", "tokens", "t", "_clock")

    def __init__(self, rate_per_s: float, capacity: float, clock=time.monotonic):
        self.rate, self.capacity, self.tokens, self._clock = rate_per_s, capacity, capacity, clock
        self.t = clock()

    def _refill(self) -> None:
        now = self._clock()
        self.tokens = min(self.capacity, self.tokens + (now - self.t) * self.rate)
        self.t = now

    def take(self) -> bool:
        self._refill()
        if self.tokens >= 1.0:
            self.tokens -= 1.0
            return True
        return False

    def wait_s(self) -> float:
        """Seconds until a token is there (0 if one is)."""
        self._refill()
        return 0.0 if self.tokens >= 1.0 else (1.0 - self.tokens) / self.rate
