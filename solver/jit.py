"""numba settings shared by the solver's kernels, and a guard against stale cached machine code.

numba's on-disk cache (cache=True) keys each compiled function on its own source file only. The kernels inline
one another across the modules of kernel_sources.KERNEL_MODULES (coefficients.py, rk4.py, …, runner.py), so
after an edit in one file the cached code of the others would be stale. :func:`drop_stale_cache` keeps a hash of
all of them next to the cache and drops every kernel module's cached code when it changes.

numba raises at decoration time (RuntimeError "no locator available") when none of its cache folders can be
written: NUMBA_CACHE_DIR, the source tree's __pycache__, the user's cache. A read-only install then compiles in
memory instead (``CACHING`` False), which costs the compile time in every process but works.
"""
from __future__ import annotations

from pathlib import Path


def _probe():  # never compiled: only its cache locator is looked up
    return 0


def _can_cache() -> bool:
    """True if numba finds a writable cache folder for a function of this package (same locators as the kernels)."""
    import numba

    try:
        numba.njit(cache=True)(_probe)
    except RuntimeError:
        return False
    return True


CACHING = _can_cache()
JIT = dict(cache=CACHING, nogil=True, error_model="numpy")
# Kernels that allocate nothing are compiled without numba's reference counting: a function that merely *contains*
# a call passing arrays gets atomic incref/decref on every call (measured: 3 ns -> 60-200 ns a step).
HOT = dict(JIT, _nrt=False)

from .kernel_sources import KERNEL_MODULES, source_hash  # noqa: E402,F401  (numba-free, read by the dashboard)


def drop_stale_cache(any_dispatcher) -> None:
    """Delete the cached kernels of every module in KERNEL_MODULES if any of their sources changed."""
    try:
        src = source_hash()
        folder = Path(any_dispatcher._cache._cache_path)
        stamp = folder / "solver-kernels.sha1"
        if stamp.exists() and stamp.read_text() == src:
            return
        for m in KERNEL_MODULES:
            for f in folder.glob(f"{m}.*.nb[ic]"):
                f.unlink(missing_ok=True)
        folder.mkdir(parents=True, exist_ok=True)
        stamp.write_text(src)
    except (OSError, AttributeError):
        pass  # no cache folder (read-only install): numba compiles in memory
