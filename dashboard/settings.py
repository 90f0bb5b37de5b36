"""The GUI's validated :class:`Settings`, derived from the parameter table, and their round trip to a ``Case``.

``Settings`` has one field per entry of :data:`dashboard.params.SETTINGS` (same key, same default); it is frozen,
so a value of it can be a cache key and can travel to a solver process. Mappings of a parameter onto a ``Case``
field of another name or unit live in ``_TO_CASE`` / ``_FROM_CASE`` below; a parameter whose ``case_field`` has
the same name and unit needs none.
"""
from __future__ import annotations

import secrets
from dataclasses import field, make_dataclass, replace

from solver.validation import InputError

from .params import BY_KEY, ERROR_SOURCES, ERROR_SPECTRA, SETTINGS

ISO_EDITION = 1995
ISO_GRADES = tuple(range(2, 12))
CUSTOM = "custom"
PAPER_ALPHA_PER_M = 1e8  # Eq. (6): α = 10^8 (1/m), used when smoothing is switched on and the preset has none
DEFAULT_GRADE = 5  # a preset without a K-chart gets ISO 1328-1:1995 grade 5 (Table 1's 8 µm is grade 5)
DEFAULT_RELIEF_TOLERANCE_M = 20e-6  # and Table 1's relief tolerance (not an ISO 1328 quantity)
_TYPES = {"slider": float, "number": float, "int": int, "checkbox": bool, "dropdown": str}


def _replace(self, **changes) -> "Settings":
    return replace(self, **changes)


def _validated(self) -> "Settings":
    """The same settings with every value checked; raises InputError naming the GUI field."""
    for p in SETTINGS:
        if p.key != "preset":  # a preset name is checked by the case library, which knows the names
            p.validate(getattr(self, p.key))
    if self.sweep_stop <= self.sweep_start:
        raise InputError(BY_KEY["sweep_stop"].field, f"must be above 'from' ({self.sweep_start:g}), got "
                                                     f"{self.sweep_stop:g}")
    return self


Settings = make_dataclass(
    "Settings",
    [(p.key, tuple[float, float] if p.pair else _TYPES[p.widget], field(default=p.default)) for p in SETTINGS],
    frozen=True, namespace={"replace": _replace, "validated": _validated,
                            "__doc__": "Everything the solver needs from the GUI (view options excluded); one "
                                       "field per entry of dashboard.params.SETTINGS."})
Settings.__module__ = __name__  # so it pickles by name (make_dataclass's module= needs Python 3.12)


def base_tolerance_um(case) -> tuple[float, float]:
    """The preset's involute tolerances (µm), or the default grade's when the preset has none."""
    if case.tolerance is not None:
        return tuple(round(t.involute_tolerance_m * 1e6, 3) for t in case.tolerance)
    return iso_tolerance_um(case.pair, DEFAULT_GRADE)


# Parameter -> its value read off a Case (where the Case field has another name or unit).
_FROM_CASE = {
    "tolerance_um": base_tolerance_um,
    "smoothing": lambda case: case.smoothing_alpha_per_m is not None,
    # a preset without a published table can only generate its errors
    "error_source": lambda case: ERROR_SOURCES["table" if case.error_source == "table" and case.error_table
                                               else "generated"],
    # a case that does not say gets the dashboard's default, the whole spectrum (solver.case.ERROR_SPECTRA)
    "error_spectrum": lambda case: ERROR_SPECTRA["full" if case.full_spectrum(True) else "mesh"],
}


def settings_from_case(case, preset: str, speed: float, previous: "Settings | None" = None) -> "Settings":
    """The GUI settings a preset (Case) implies; the speed is given, the sweep settings are kept from ``previous``
    (or the table's defaults)."""
    values = {"preset": preset, "speed": float(speed)}
    for p in SETTINGS:
        if p.case_field is None:
            continue
        get = _FROM_CASE.get(p.key)
        value = get(case) if get else getattr(case, p.case_field)
        values[p.key] = value if p.pair else _TYPES[p.widget](value)
    if previous is not None:
        values.update({p.key: getattr(previous, p.key) for p in SETTINGS if p.change == "sweep"})
    return Settings(**values)


def check_fits_the_dashboard(case) -> None:
    """Refuse a case (a preset file, an upload) with a value outside a GUI parameter's allowed range: the widget
    would hold another value than the file's, and the dashboard would solve another case. InputError names the
    GUI field, the case's value and the range (``python -m solver`` takes the case as it is)."""
    s = settings_from_case(case, "", BY_KEY["speed"].default)
    for p in SETTINGS:
        if p.case_field is None:
            continue
        try:
            p.validate(getattr(s, p.key))
        except InputError as err:
            raise InputError(err.field, f"{str(err)[len(err.field) + 1:]}: outside the dashboard's range "
                             f"{p.lo:g} … {p.hi:g}{' ' + p.unit if p.unit else ''}; the case is refused, not "
                             f"clipped (python -m solver takes it)") from None


def case_from_settings(base, settings: "Settings"):
    """The preset's Case with the GUI's values applied (Case.replace validates them again).

    The error source is the GUI's explicit choice: the paper's table ignores the tolerance and the seed (the GUI
    disables them); generated errors are drawn from them.
    """
    changes = {}
    for p in SETTINGS:
        if p.case_field == p.key and p.key in _SAME and getattr(settings, p.key) != getattr(base, p.key):
            changes[p.key] = getattr(settings, p.key)
    from solver.manufacturing.tolerance import GearTolerance

    generated = settings.error_source == ERROR_SOURCES["generated"]
    if settings.errors_enabled and not generated and not base.error_table:
        raise InputError(BY_KEY["error_source"].field, "'paper table': this preset has no published error "
                                                       "table; choose 'generated from tolerance (seed)'")
    source = "generated" if generated else "table"
    # the GUI reads a preset without a table as "generated": only a choice that differs from that reading, or
    # errors switched on, changes the Case (so settings_from_case → case_from_settings gives the preset back)
    chosen = settings.error_source != _FROM_CASE["error_source"](base) or settings.errors_enabled
    if chosen and source != base.error_source:
        changes["error_source"] = source
    if chosen and generated and (tuple(settings.tolerance_um) != base_tolerance_um(base) or base.tolerance is None):
        old = base.tolerance or (GearTolerance(1e-6, DEFAULT_RELIEF_TOLERANCE_M),) * 2
        changes["tolerance"] = tuple(replace(t, involute_tolerance_m=v * 1e-6)
                                     for t, v in zip(old, settings.tolerance_um))
    if settings.error_spectrum != _FROM_CASE["error_spectrum"](base):
        changes["error_spectrum"] = "full" if settings.error_spectrum == ERROR_SPECTRA["full"] else "mesh"
    if settings.smoothing != _FROM_CASE["smoothing"](base):
        changes["smoothing_alpha_per_m"] = PAPER_ALPHA_PER_M if settings.smoothing else None
    return base.replace(**changes) if changes else base


_SAME = tuple(p.key for p in SETTINGS if p.case_field == p.key and p.key not in _FROM_CASE)  # copied as they are


def iso_tolerance_um(pair, grade: int, edition: int = ISO_EDITION) -> tuple[float, float]:
    """ISO 1328-1 total profile tolerance F_α (µm) of the pinion and the gear for a grade."""
    from solver.manufacturing.iso1328 import involute_tolerance_m

    out = []
    for g in (pair.pinion, pair.gear):
        out.append(round(involute_tolerance_m(grade, g.module_m * 1e3, g.module_m * g.teeth * 1e3, edition) * 1e6, 3))
    return tuple(out)


def grade_label(grade: int) -> str:
    return f"ISO 1328-1:{ISO_EDITION} grade {grade}"


def matching_grade(pair, tolerance_um) -> str:
    """The grade label whose tolerances equal these, or 'custom'."""
    for g in ISO_GRADES:
        try:
            if iso_tolerance_um(pair, g) == tuple(tolerance_um):
                return grade_label(g)
        except InputError:
            continue
    return CUSTOM


def new_seed() -> int:
    """A fresh seed for a "new gear set" (shown in the GUI and exported, so the gear set can be reproduced)."""
    return secrets.randbelow(2**31)
