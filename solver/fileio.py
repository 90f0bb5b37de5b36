"""Writing results to files: values strict JSON can hold, and atomic writes (a reader sees the old file or the new
one, never half of one). The CLI, the result objects, the report and the dashboard all write through here."""
from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np


def json_safe(obj, *, digits: int | None = None):
    """``obj`` with NaN and ±inf as None, numpy arrays and tuples as lists, numpy scalars as Python numbers and
    dict keys as strings: what strict JSON can hold. ``digits``: round floats to that many significant digits."""
    if isinstance(obj, dict):
        return {k if isinstance(k, str) else str(k): json_safe(v, digits=digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v, digits=digits) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist(), digits=digits)
    if isinstance(obj, (float, np.floating)):
        if not math.isfinite(obj):
            return None
        return float(obj) if digits is None else float(f"{float(obj):.{digits}g}")
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def json_default(obj):
    """``default=`` for json.dumps: numpy arrays and scalars through :func:`json_safe`; anything else is an error."""
    if isinstance(obj, (np.ndarray, np.generic)):
        return json_safe(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def dumps_json(obj, **kwargs) -> str:
    """Strict JSON text of ``obj`` (NaN and ±inf as null, never bare NaN); kwargs go to json.dumps."""
    return json.dumps(json_safe(obj), allow_nan=False, default=json_default, **kwargs)


def _umask() -> int:
    # read once: os.umask() can only be read by setting it, which would race with files other threads create
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _umask()


def write_atomic(path: str | os.PathLike, data: str | bytes) -> None:
    """Write ``data`` (text as UTF-8, or bytes) to ``path``: a temporary file in the same folder, flushed to disk
    and renamed over ``path``. The folder is created if missing; the file gets the mode an ordinary open() would
    give it; on any failure the temporary file is removed and ``path`` is left as it was."""
    payload = data.encode("utf-8") if isinstance(data, str) else data
    if not isinstance(payload, (bytes, bytearray, memoryview)):
        raise TypeError(f"write_atomic needs str or bytes, got {type(data).__name__}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(payload)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_json(path: str | os.PathLike, data) -> None:
    """Strict JSON (NaN and ±inf, a diverged speed or an unused Poincaré slot, become null), indented, atomic."""
    write_atomic(path, dumps_json(data, indent=1) + "\n")
