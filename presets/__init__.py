"""The bundled presets (the paper's gear pairs as TOML files) and how to find them; nothing here reads them.

Reading and validating a file is the solver's job (`solver.case_io.load_case`); this package imports nothing of
ours, so data and science do not depend on each other both ways.
"""
from __future__ import annotations

from pathlib import Path

PRESET_DIR = Path(__file__).resolve().parent
DEFAULT_PRESET = "cnh-28-43"


def preset_names() -> list[str]:
    """Names of the bundled presets, the default first."""
    names = sorted(p.stem for p in PRESET_DIR.glob("*.toml"))
    if DEFAULT_PRESET in names:
        names.remove(DEFAULT_PRESET)
        names.insert(0, DEFAULT_PRESET)
    return names


def preset_path(name: str) -> Path | None:
    """The file of a bundled preset name, None when there is no such preset (a membership test, so a name the file
    system would refuse, too long or with a NUL byte, is simply not found)."""
    return PRESET_DIR / f"{name}.toml" if name in preset_names() else None
