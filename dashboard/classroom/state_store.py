"""The shared mode's state file.

:class:`StateStore`: the shared mode's settings in a JSON file, written atomically (temp file, fsync,
  ``os.replace``) at most every ``debounce_s`` while the presenter drags, and read back at start
  (``--state-file``), so a server restarted during a lecture comes back where it was and the browsers, which
  reconnect by themselves, show that state.
"""
from __future__ import annotations

import dataclasses
import json
import os
import threading
import time
from pathlib import Path

from solver.fileio import write_atomic

STATE_VERSION = 1


class StateStore:
    """A small JSON state file, written atomically and debounced.

    Args:
        path: the file. Its directory must exist.
        debounce_s: a burst of changes is written once, this long after the first of them.
    """

    def __init__(self, path: str | os.PathLike, debounce_s: float = 0.5):
        self.path = Path(path)
        self.debounce_s = debounce_s
        self._lock = threading.Lock()
        self._pending: dict | None = None
        self._timer: threading.Timer | None = None
        self.writes = 0

    def load(self) -> dict | None:
        """The saved state, or None when there is no usable file (missing, unreadable, other version)."""
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(data, dict) or data.get("version") != STATE_VERSION or not isinstance(data.get("state"), dict):
            return None
        return data["state"]

    def save_soon(self, state: dict) -> None:
        with self._lock:
            self._pending = dict(state)
            if self._timer is None:
                self._timer = threading.Timer(self.debounce_s, self.flush)
                self._timer.daemon = True
                self._timer.start()

    def flush(self) -> None:
        with self._lock:
            state, self._pending = self._pending, None
            self._timer = None
        if state is not None:
            self.write(state)

    def write(self, state: dict) -> None:
        """Write now: a reader (or a crash) sees the old file or the new one, never half of one."""
        text = json.dumps({"version": STATE_VERSION, "saved_unix_s": time.time(), "state": state}, indent=1)
        write_atomic(self.path, text)
        self.writes += 1

    def close(self) -> None:
        with self._lock:
            if self._timer is not None:
                self._timer.cancel()
        self.flush()


def settings_to_state(settings) -> dict:
    """A Settings dataclass as JSON-able data (tuples become lists)."""
    return json.loads(json.dumps(dataclasses.asdict(settings)))


def settings_from_state(state: dict, settings_cls):
    """Settings from saved data, validated; InputError/TypeError/ValueError for a file that does not fit."""
    names = {f.name for f in dataclasses.fields(settings_cls)}
    kw = {k: v for k, v in state.items() if k in names}
    if "tolerance_um" in kw:
        kw["tolerance_um"] = tuple(float(v) for v in kw["tolerance_um"])
    return settings_cls(**kw).validated()
