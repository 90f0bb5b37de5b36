"""The presets the dashboard offers: the bundled ones plus files given on the command line, loaded once."""
from __future__ import annotations

import threading
from pathlib import Path

from solver.validation import InputError

from .settings import check_fits_the_dashboard


class CaseLibrary:
    """The bundled presets plus files given on the command line (label → path), loaded once and kept."""

    def __init__(self, extra: dict[str, str] | None = None):
        from presets import preset_names

        self._extra = dict(extra or {})
        self._names = list(self._extra) + [n for n in preset_names() if n not in self._extra]
        self._cache: dict[str, object] = {}
        self._lock = threading.Lock()

    def names(self) -> list[str]:
        return list(self._names)

    def load(self, name: str):
        """The Case of a preset name or file label (InputError if unknown, invalid, or outside the GUI's ranges)."""
        from solver.case_io import load_case

        with self._lock:
            if name in self._cache:
                return self._cache[name]
        if name not in self._names:
            raise InputError("Preset", f"unknown preset {name!r} (known: {', '.join(self._names)})")
        case = load_case(self._extra.get(name, name))
        check_fits_the_dashboard(case)
        with self._lock:
            self._cache[name] = case
        return case

    @staticmethod
    def label_for_file(path: str) -> str:
        return f"file: {Path(path).name}"
