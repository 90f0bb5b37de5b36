"""The lanes' result caches: an LRU map bounded by count and by the bytes of the results it holds."""
from __future__ import annotations

import collections
import threading
from typing import Hashable


# Result caches by bytes. Measured on the default preset: a plain point solve is 0.3 MB, a sweep
# bundle 0.03 MB, so these hold ~100 and ~500; a smoothing solve records on the same grid (solver/smooth.py), so
# it is cached like any other (it once was ≈ 620 MB at Ω = 1, α = 1e8 /m, larger than the cache). Together they are most of what a long-running server may keep (flat within 50 MB).
POINT_CACHE_BYTES = 32 << 20
SWEEP_CACHE_BYTES = 16 << 20


def result_nbytes(value, _depth: int = 0) -> int:
    """The bytes of the arrays in a result (ndarrays, bytes/str, in dataclasses, lists, tuples, dicts): what a
    cached result costs; the Python object overhead around them is small beside it (a point solve: ~100 B of
    scalars, ~10⁵–10⁸ B of arrays)."""
    import numpy as np

    if isinstance(value, np.ndarray):
        return int(value.nbytes)
    if isinstance(value, (bytes, bytearray, str)):
        return len(value)
    if _depth > 8 or value is None or isinstance(value, (int, float, bool, complex)):
        return 0
    if isinstance(value, dict):
        return sum(result_nbytes(v, _depth + 1) for v in value.values())
    if isinstance(value, (list, tuple, set, frozenset)):
        return sum(result_nbytes(v, _depth + 1) for v in value)
    fields = getattr(value, "__dataclass_fields__", None)
    if fields is not None:
        return sum(result_nbytes(getattr(value, f, None), _depth + 1) for f in fields)
    d = getattr(value, "__dict__", None)
    return sum(result_nbytes(v, _depth + 1) for v in d.values()) if isinstance(d, dict) else 0


class ResultCache:
    """A small thread-safe LRU map: returning to an earlier setting is instant.

    Bounded by count and, with ``max_bytes``, by the bytes of the cached results (:func:`result_nbytes`): a
    smoothing point solve was 100–900 MB before its adaptive integrator, and a bound by count alone let 64 such
    entries hold gigabytes.
    A result larger than the whole budget is not cached.
    """

    def __init__(self, max_entries: int = 64, max_bytes: int | None = None):
        self.max_entries = max_entries
        self.max_bytes = max_bytes
        self._data: collections.OrderedDict = collections.OrderedDict()
        self._sizes: dict = {}
        self.nbytes = 0
        self._lock = threading.Lock()
        self.hits = self.misses = 0

    def get(self, key: Hashable):
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                self.hits += 1
                return self._data[key]
            self.misses += 1
            return None

    def put(self, key: Hashable, value) -> None:
        if key is None:
            return
        size = result_nbytes(value) if self.max_bytes is not None else 0
        with self._lock:
            if key in self._data:
                self.nbytes -= self._sizes.pop(key, 0)
                del self._data[key]
            if self.max_bytes is not None and size > self.max_bytes:
                return
            self._data[key] = value
            self._sizes[key] = size
            self.nbytes += size
            while len(self._data) > self.max_entries or (self.max_bytes is not None and self.nbytes > self.max_bytes):
                old, _ = self._data.popitem(last=False)
                self.nbytes -= self._sizes.pop(old, 0)

    def __len__(self) -> int:
        return len(self._data)
