"""Read and validate physical cases from TOML: `load_case(name_or_path) -> Case`, `case_from_toml_text(text)`.

Every error is an InputError naming the file, the field and the value (the schema is `solver.case.Case.from_dict`,
documented in presets/README.md). Unknown fields and malformed TOML are errors. A name without a path is looked up
among the bundled presets (`presets.preset_path`).
"""
from __future__ import annotations

from pathlib import Path

from presets import preset_names, preset_path

from .case import Case
from .validation import InputError

def case_file(name_or_path: str | Path) -> Path:
    """The file of a preset name, or the given path (which must exist)."""
    spec = str(name_or_path)
    shown = spec if len(spec) <= 80 else spec[:77] + "..."
    path = Path(spec)
    if path.suffix == ".toml" or file_exists(path) or "/" in spec:
        if not file_exists(path):
            raise InputError("PRESET", f"file not found: {shown}")
        return path
    candidate = preset_path(spec)
    if candidate is None:
        raise InputError("PRESET", f"unknown preset {shown!r} (known: {', '.join(preset_names())})")
    return candidate


def file_exists(path: Path) -> bool:
    """Path.exists() that treats a name the file system refuses (too long, NUL byte) as no such file."""
    try:
        return path.exists()
    except (OSError, ValueError):
        return False


def case_from_toml_text(text: str, *, source: str = "<string>") -> Case:
    """Parse and validate TOML text (the dashboard's import path)."""
    from .textfile import parse_toml

    data = parse_toml(text, "PRESET", source)
    if "dimensionless" in data:
        raise InputError("dimensionless", f"table found in {source}: that is a dimensionless model, not a physical "
                         "preset (load it with solver.model_source.load_model)")
    try:
        return Case.from_dict(data)
    except InputError as err:
        raise err.with_source(source) from None


def load_case(name_or_path: str | Path) -> Case:
    """The validated Case of a preset name (`python -m solver presets`) or a TOML file path."""
    path = case_file(name_or_path)
    from .textfile import read_input_text

    text = read_input_text(path, "PRESET")
    return case_from_toml_text(text, source=str(path))
