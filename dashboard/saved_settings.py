"""Named settings, one list per server: saved by one browser, opened by any (no viser here; the widgets are
dashboard/panels/saved_panel.py).

An entry is what the setting export and the state file already write, nothing new: the setting TOML
(``export.setting_toml``: the full Case, seed and an edited or uploaded pair included, then the speed and sweep as
comments) and the Settings as the state file keeps them (``state_store.settings_to_state``: the slider values a
Case does not hold, such as an unused tolerance, and the preset the dropdown shows). Opening parses both back
through the same readers (``case_from_toml_text``, ``settings_from_state``), so an entry reopens exactly, and an
entry from a file is data checked like an uploaded TOML.

Bounds: a name is 1-40 printable characters (shown as plain text only), at most ``MAX_ENTRIES`` entries (the
list keeps the oldest first; a save over the limit is refused, nothing is evicted: in a shared list an eviction
would drop someone else's setting), at most ``MAX_TOML_BYTES`` of TOML an entry. Names are unique: a second save
under a taken name is refused (in private mode any sandbox saves, and must not overwrite another's).

Persistence (optional, ``path``): the whole list as one JSON file written atomically (solver/fileio.write_atomic)
after each save. A file that cannot be used at start is named in one line and *not* written this run, so nothing
in it is lost; the list then starts empty.
"""
from __future__ import annotations

import json
import threading
import time
import unicodedata
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from solver.validation import InputError

NAME_FIELD = "Setting name"
NAME_MAX_CHARS = 40
MAX_ENTRIES = 50
MAX_TOML_BYTES = 64 * 1024  # a preset's TOML is 2-4 kB; an uploaded pair is bounded by the same 64 kB
FILE_VERSION = 1
MAX_FILE_BYTES = MAX_ENTRIES * (MAX_TOML_BYTES + 4096) + 4096


@dataclass(frozen=True)
class SavedSetting:
    name: str
    setting_toml: str
    settings_state: dict
    saved_unix_s: float


def clean_name(text) -> str:
    """The name as saved, or InputError naming the field and the allowed form."""
    if not isinstance(text, str):
        raise InputError(NAME_FIELD, "must be text")
    name = " ".join(text.split())  # runs of spaces and tabs as one space, none at the ends
    allowed = f"1 to {NAME_MAX_CHARS} printable characters (letters, digits, spaces, punctuation)"
    if not name:
        raise InputError(NAME_FIELD, f"is empty: type {allowed}")
    if len(name) > NAME_MAX_CHARS:
        raise InputError(NAME_FIELD, f"is {len(name)} characters long: at most {NAME_MAX_CHARS} ({allowed})")
    # printable and no format characters (bidi overrides, zero-width): a name reads as what it is
    if any(not ch.isprintable() or unicodedata.category(ch) == "Cf" for ch in name):
        raise InputError(NAME_FIELD, f"holds a control or invisible character: {allowed}")
    return name


def entry_of(name: str, case, settings) -> SavedSetting:
    """An entry of a Case and its Settings, written by the export's and the state file's own code."""
    from .classroom.state_store import settings_to_state
    from .export import setting_toml

    text = setting_toml(case, settings)
    if len(text.encode()) > MAX_TOML_BYTES:
        raise InputError(NAME_FIELD, f"{name!r}: this setting's TOML is {len(text.encode())} bytes, more than "
                                     f"the {MAX_TOML_BYTES} a saved setting may hold")
    return SavedSetting(name, text, settings_to_state(settings), time.time())


def open_entry(entry: SavedSetting):
    """(Case, Settings) of an entry, through the readers an upload and the state file use; InputError if it
    does not read back (a hand-edited file)."""
    from .classroom.state_store import StateFileError, settings_from_state
    from .settings import Settings
    from solver.case_io import case_from_toml_text

    source = f"saved setting {entry.name!r}"
    case = case_from_toml_text(entry.setting_toml, source=source)
    try:
        settings = settings_from_state(entry.settings_state, Settings)
    except StateFileError as err:
        raise InputError(source, f"its settings {err}") from None
    return case, settings


class SavedSettings:
    """The server's list of named settings (thread-safe). ``listen(fn)``: ``fn()`` after every change (each
    session then refreshes its dropdown on its own thread)."""

    def __init__(self, path: str | Path | None = None, *, max_entries: int = MAX_ENTRIES):
        self.max_entries = max_entries
        self.path = Path(path) if path is not None else None
        self.problem = ""  # why the file was not used (then it is not written either)
        self._lock = threading.Lock()
        self._entries: dict[str, SavedSetting] = {}  # insertion order: oldest first
        self._listeners: list[Callable[[], None]] = []
        if self.path is not None:
            try:
                self._entries = _read_file(self.path, max_entries)
            except InputError as err:
                self.problem = (f"saved settings file not used: {err}; the list starts empty and the file is left "
                                f"as it is")
                self.path = None  # nothing in the file is lost

    def names(self) -> list[str]:
        with self._lock:
            return list(self._entries)

    def get(self, name: str) -> SavedSetting:
        with self._lock:
            entry = self._entries.get(name)
        if entry is None:
            raise InputError("Saved settings", f"there is no setting named {name!r} on this server")
        return entry

    def save(self, name, case, settings) -> str:
        """Add a named entry; returns the name as saved. InputError: a bad or taken name, a full list."""
        name = clean_name(name)
        entry = entry_of(name, case, settings)
        with self._lock:
            if name in self._entries:
                raise InputError(NAME_FIELD, f"{name!r} is taken on this server: choose another name")
            if len(self._entries) >= self.max_entries:
                raise InputError(NAME_FIELD, f"the server keeps at most {self.max_entries} saved settings and "
                                             f"has {len(self._entries)}: nothing was saved")
            self._entries[name] = entry
            snapshot = list(self._entries.values())
            listeners = list(self._listeners)
        try:
            if self.path is not None:
                _write_file(self.path, snapshot)  # an OSError goes to the caller, who shows it
        finally:  # written or not, the entry is in the list for this run: every session shows it
            for fn in listeners:
                fn()
        return name

    def listen(self, fn: Callable[[], None]) -> Callable[[], None]:
        """Register ``fn``; returns the function that unregisters it."""
        with self._lock:
            self._listeners.append(fn)

        def stop() -> None:
            with self._lock:
                if fn in self._listeners:
                    self._listeners.remove(fn)
        return stop


def _write_file(path: Path, entries) -> None:
    from solver.fileio import write_atomic

    doc = {"version": FILE_VERSION, "saved_settings": [
        {"name": e.name, "saved_unix_s": e.saved_unix_s, "setting_toml": e.setting_toml,
         "settings": e.settings_state} for e in entries]}
    write_atomic(path, json.dumps(doc, indent=1))


def _read_file(path: Path, max_entries: int) -> dict:
    """The entries of a saved-settings file ({} when missing); InputError with one line saying what is wrong.
    Each entry is opened once here, so a list never offers a setting that cannot be opened."""
    from .classroom.small_file import FileProblem, read_small_file

    field = str(path)
    try:
        data = read_small_file(path, MAX_FILE_BYTES)
    except FileNotFoundError:
        return {}
    except FileProblem as err:
        raise InputError(field, str(err)) from None
    try:
        doc = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as err:
        raise InputError(field, f"is not UTF-8 JSON ({type(err).__name__})") from None
    if not isinstance(doc, dict) or doc.get("version") != FILE_VERSION or not isinstance(
            doc.get("saved_settings"), list):
        raise InputError(field, f'must be {{"version": {FILE_VERSION}, "saved_settings": [...]}}')
    items = doc["saved_settings"]
    if len(items) > max_entries:
        raise InputError(field, f"holds {len(items)} settings, more than the {max_entries} allowed")
    out: dict[str, SavedSetting] = {}
    for i, item in enumerate(items):
        where = f"entry {i + 1}"
        if not isinstance(item, dict) or set(item) != {"name", "saved_unix_s", "setting_toml", "settings"}:
            raise InputError(field, f"{where} must have exactly name, saved_unix_s, setting_toml, settings")
        try:
            name = clean_name(item["name"])
        except InputError as err:
            raise InputError(field, f"{where}: {err}") from None
        text, state, when = item["setting_toml"], item["settings"], item["saved_unix_s"]
        if (not isinstance(text, str) or len(text.encode()) > MAX_TOML_BYTES or not isinstance(state, dict)
                or isinstance(when, bool) or not isinstance(when, (int, float)) or name in out):
            raise InputError(field, f"{where} ({name!r}): a bad setting_toml, settings or saved_unix_s, or a "
                                    f"repeated name")
        entry = SavedSetting(name, text, state, float(when))
        try:
            open_entry(entry)
        except InputError as err:
            raise InputError(field, f"{where}: {err}") from None
        out[name] = entry
    return out
