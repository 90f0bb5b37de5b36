"""The shared mode's state file.

:class:`StateStore`: the shared mode's settings in a JSON file, written atomically (temp file, fsync,
  ``os.replace``) at most every ``debounce_s`` while the presenter drags, and read back at start
  (``--state-file``), so a server restarted during a lecture comes back where it was and the browsers, which
  reconnect by themselves, show that state.

A bad file must not stop or hang the start: it is read as a regular file only, at most
``MAX_STATE_BYTES``, without blocking (small_file.py), and validated as a whole (:func:`settings_from_state`):
every field present, of its type and in range, no unknown field, the preset one the server knows. Anything
wrong: :class:`StateFileError` with one line saying why, and the caller starts from the defaults. A symlink to a
regular file is read; the first write replaces the link itself by a regular file (``os.replace``). A failed
write is reported once through ``on_error`` (never a traceback from the timer thread), again only after a
write succeeded in between.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import threading
import time
import typing
from pathlib import Path
from typing import Callable

from .small_file import FileProblem, read_small_file

from solver.fileio import write_atomic

STATE_VERSION = 1
MAX_STATE_BYTES = 64 * 1024  # a real state file is < 1 KB


class StateFileError(ValueError):
    """The state file exists but cannot be used (one line: why)."""


def _shown(value) -> str:
    """A value from the file, short, for a message (the status line escapes markdown itself)."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


class StateStore:
    """A small JSON state file, written atomically and debounced.

    Args:
        path: the file. Its directory must exist.
        debounce_s: a burst of changes is written once, this long after the first of them.
    """

    def __init__(self, path: str | os.PathLike, debounce_s: float = 0.5, on_error: Callable[[str], None] | None = None):
        self.path = Path(path)
        self.debounce_s = debounce_s
        self.on_error = on_error  # on_error(one line) at the first failed write of a run of failures
        self.failing = False
        self._lock = threading.Lock()
        self._pending: dict | None = None
        self._timer: threading.Timer | None = None
        self.writes = 0

    def read(self) -> dict | None:
        """The saved state (the file's "state" object), None when there is no file; StateFileError otherwise."""
        try:
            data = read_small_file(self.path, MAX_STATE_BYTES)
        except FileNotFoundError:
            return None
        except FileProblem as err:
            raise StateFileError(str(err)) from None
        try:
            doc = json.loads(data.decode("utf-8"))
        except UnicodeDecodeError:
            raise StateFileError("is not UTF-8 text") from None
        except RecursionError:
            raise StateFileError("is nested too deeply to be a state file") from None
        except ValueError as err:
            raise StateFileError(f"is not valid JSON ({err})") from None
        if not isinstance(doc, dict):
            raise StateFileError(f"must hold a JSON object, got {type(doc).__name__}")
        if doc.get("version") != STATE_VERSION:
            raise StateFileError(f"has version {_shown(doc.get('version'))}, this server reads {STATE_VERSION}")
        if not isinstance(doc.get("state"), dict):
            raise StateFileError('has no "state" object')
        return doc["state"]

    def load(self) -> dict | None:
        """The saved state, or None when there is no usable file (missing, unreadable, other version)."""
        try:
            return self.read()
        except StateFileError:
            return None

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
        if state is None:
            return
        try:
            self.write(state)
        except (OSError, ValueError) as err:  # a full disk, a directory there, a removed folder: tell, go on
            if not self.failing:
                self.failing = True
                why = getattr(err, "strerror", None) or str(err)
                text = f"could not save the state file {self.path}: {why} (later changes are not saved either)"
                print(f"warning: {text}", file=sys.stderr, flush=True)
                if self.on_error is not None:
                    self.on_error(text)
            return
        self.failing = False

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


def settings_from_state(state: dict, settings_cls, presets=None):
    """Settings from saved data, checked as a whole; StateFileError naming the first field that does not fit.

    ``presets``: the names the server knows (None: not checked). Every field of ``settings_cls`` must be there
    with its type (a bool is not a number, a number not a bool), nothing else may be."""
    from solver.validation import InputError

    fields = {f.name: f for f in dataclasses.fields(settings_cls)}
    hints = typing.get_type_hints(settings_cls)
    unknown = sorted(set(state) - set(fields))
    if unknown:
        raise StateFileError(f"has an unknown field {_shown(unknown[0])}")
    kw = {}
    for name in fields:
        if name not in state:
            raise StateFileError(f"has no field {name!r}")
        kw[name] = _typed(name, hints[name], state[name])
    if presets is not None and kw["preset"] not in presets:
        raise StateFileError(f"names an unknown preset {_shown(kw['preset'])}")
    try:
        return settings_cls(**kw).validated()
    except InputError as err:
        raise StateFileError(str(err)) from None


def _typed(name: str, hint, value):
    """``value`` as the field's type, or StateFileError."""
    def number(v):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise StateFileError(f"field {name!r} must be a finite number, got {_shown(v)}")
        return float(v)
    if hint is bool:
        if not isinstance(value, bool):
            raise StateFileError(f"field {name!r} must be true or false, got {_shown(value)}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise StateFileError(f"field {name!r} must be a whole number, got {_shown(value)}")
        return value
    if hint is float:
        return number(value)
    if hint is str:
        if not isinstance(value, str) or len(value) > 200:
            raise StateFileError(f"field {name!r} must be a short text, got {_shown(value)}")
        return value
    if typing.get_origin(hint) is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, list) or len(value) != len(args):
            raise StateFileError(f"field {name!r} must be a list of {len(args)} numbers, got {_shown(value)}")
        return tuple(number(v) for v in value)
    raise StateFileError(f"field {name!r} has a type this reader does not know")
