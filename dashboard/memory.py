"""Giving freed memory back to the operating system.

What was measured (benchmarks/bench_memory.py, tracemalloc in the server): after 30 HTML exports, or 8 rounds of
private-mode clients coming and going, the Python objects were gone (Sessions, client handles and threads all
freed; tracemalloc +10 MB) but the server's RSS stayed 300–1000 MB up. The rest was free memory that glibc's
malloc keeps: viser runs callbacks on a 32-thread pool, every thread gets its own malloc arena, and a freed
multi-megabyte block (an export's copies of plotly.js, a pickled result, a serialized message window) stays in
that arena. ``malloc_trim(0)`` returned it at once (363 → 131 MB).

So: big blocks are always mapped (a fixed mmap threshold, not glibc's sliding one that rises to the largest block
freed so far: then every later 5 MB string lives in an arena), and the arenas are trimmed after the events that
free a lot (an export sent, a client gone). Assumption: Linux with glibc; elsewhere both are no-ops.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import threading

MMAP_THRESHOLD_BYTES = 1 << 20  # blocks ≥ 1 MiB get their own mapping, unmapped when freed
_M_MMAP_THRESHOLD = -3  # glibc's mallopt parameter number (malloc.h)

_lock = threading.Lock()
_libc = None
_loaded = False


def _glibc():
    global _libc, _loaded
    with _lock:
        if not _loaded:
            _loaded = True
            try:
                lib = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
                _libc = lib if hasattr(lib, "malloc_trim") and hasattr(lib, "mallopt") else None
            except OSError:
                _libc = None
    return _libc


def map_large_blocks(threshold_bytes: int = MMAP_THRESHOLD_BYTES) -> bool:
    """Fix the mmap threshold of this process (call once, early, in the server). True if applied."""
    lib = _glibc()
    return bool(lib is not None and lib.mallopt(_M_MMAP_THRESHOLD, int(threshold_bytes)) == 1)


def release_free_memory() -> bool:
    """Return the free pages of every malloc arena to the OS (a few ms). True if glibc did release some."""
    lib = _glibc()
    return bool(lib is not None and lib.malloc_trim(0) == 1)
