"""The solver's kernel modules and the hash of their sources together, without importing numba (the dashboard's
server reads it to tell whether the cache is current; solver.jit's stale-cache guard stamps the cache with it)."""
from __future__ import annotations

import hashlib
from pathlib import Path

KERNEL_MODULES = ("coefficients", "rk4", "switching", "smooth", "periodicity", "steady", "hunting", "runner")


def source_hash() -> str:
    """SHA-1 of the kernel modules' sources together: the stamp the cache is valid for."""
    here = Path(__file__).parent
    return hashlib.sha1(b"".join((here / f"{m}.py").read_bytes() for m in KERNEL_MODULES)).hexdigest()
