import os
from pathlib import Path

# The kernels the install step compiled (Makefile: NUMBA_CACHE_DIR=.numba_cache) are in the checkout's cache; a
# command run without that variable would compile them all again into solver/__pycache__ (~80 s the first time).
# Set before numba is imported (solver.cli imports it only when a command runs); a variable already set wins.
_CACHE = Path(__file__).resolve().parents[1] / ".numba_cache"
if _CACHE.is_dir():
    os.environ.setdefault("NUMBA_CACHE_DIR", str(_CACHE))

from .cli import main  # noqa: E402

raise SystemExit(main())
