"""Where a Model comes from: a preset name, a physical preset TOML or a dimensionless TOML (`load_model(spec)`).

A TOML file with a `[dimensionless]` table is a :class:`~solver.model.Model` directly (it accepts no other
table). Anything else is a physical preset (gear data, torque, damping, tolerance), read by
:func:`solver.case_io.load_case` and turned into a Model by ``Case.to_model()``.
"""
from __future__ import annotations

from pathlib import Path

from .model import Model
from .validation import InputError, in_range


def read_toml(path: Path) -> dict:
    """Parse a TOML file; a missing, special, oversized, non-UTF-8 or invalid file is an InputError naming it."""
    from .textfile import parse_toml, read_input_text

    return parse_toml(read_input_text(path, "MODEL"), "MODEL", str(path))


def load_model(spec: str, *, torque_Nm: float | None = None, damping_ratio: float | None = None,
               errors: bool = True, full_spectrum: bool | None = False) -> Model:
    """The Model for `spec` (preset name or TOML path), with the command-line overrides applied.

    Args:
        spec: a preset name (`python -m solver presets` lists them) or a path to a TOML file.
        torque_Nm: pinion torque override (physical presets only: it changes the mesh stiffness too).
        damping_ratio: ζ override.
        errors: False drops the manufacturing-error harmonics.
        full_spectrum: generated errors excite with their whole hunting-cycle spectrum (Case.to_model); None:
            the case's `errors.spectrum`, else the whole spectrum (the command line's default); no effect on
            tabulated errors and dimensionless models.
    """
    from .case_io import file_exists, load_case  # physical presets (gear data): solver.gears builds them

    path = Path(spec)
    if path.suffix == ".toml" and file_exists(path):
        data = read_toml(path)
        if "dimensionless" in data:
            extra = sorted(set(data) - {"dimensionless"})
            if extra:
                raise InputError(extra[0], f"is not allowed beside [dimensionless] in {path}")
            if torque_Nm is not None:
                raise InputError("--torque", "applies to physical presets only; a dimensionless model has a load F")
            model = Model.from_dict(data["dimensionless"], source=str(path))
            if damping_ratio is not None:
                model = model.replace(damping_ratio=in_range("--damping", damping_ratio, lo=0.0))
            return model if errors else model.without_errors()
    elif path.suffix == ".toml":
        raise InputError("MODEL", f"file not found: {str(path)[:80]}")
    case = load_case(spec)
    changes = {}
    if torque_Nm is not None:
        changes["torque_Nm"] = torque_Nm
    if damping_ratio is not None:
        changes["damping_ratio"] = damping_ratio
    if not errors:
        changes["errors_enabled"] = False
    if changes:
        case = case.replace(**changes)
    return case.to_model(full_spectrum=case.full_spectrum(True) if full_spectrum is None else full_spectrum)
