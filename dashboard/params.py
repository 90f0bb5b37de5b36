"""The dashboard's parameters, each declared once: label, unit, allowed range, widget, folder, hint.

Everything else is derived from these two tables: the widgets (:mod:`dashboard.panels.controls`), the validated
:class:`~dashboard.settings.Settings` and its round trip to a ``Case``, the state file and the exported setting.

* ``SETTINGS``: what defines the solved case and the sweep (a field of ``Settings`` each, same key).
* ``VIEW``: how results are shown (plot toggles, animation); not part of ``Settings``, not saved.

Adding a slider is one entry here; if it maps onto a ``Case`` field under another name or unit, one mapping in
``dashboard/settings.py`` (``_TO_CASE``/``_FROM_CASE``). Widgets are found by ``key``, never by label.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from solver.validation import InputError, in_range, integer

DIRECTIONS = ("both", "forward", "backward")
# Where the point solve starts: the static equilibrium, or a swept branch's settled state at the nearest speed
START_FROM = ("rest", "forward branch", "backward branch")
# The Case's error_source, as the GUI names it
ERROR_SOURCES = {"table": "paper table", "generated": "generated from tolerance (seed)"}
# The Case's error_spectrum (generated errors), as the GUI names it; the dashboard's default is the whole spectrum
ERROR_SPECTRA = {"full": "whole hunting cycle (sidebands)", "mesh": "mesh harmonics only (the paper)"}


@dataclass(frozen=True)
class Param:
    """One GUI parameter.

    Args:
        key: the ``Settings`` field and the widget's key (``"torque_Nm"``).
        name: what the GUI shows, without the unit ("Torque").
        unit: shown in brackets after the name and in range messages ("N m"; "" for none).
        widget: "slider" | "number" | "int" | "checkbox" | "dropdown".
        folder: the GUI folder it sits in.
        default: the value when neither a preset nor a saved state gives one.
        lo, hi: the allowed range (validation); a slider's typed number may go past its track up to these.
        track: (min, max, step) of a slider's track; a number box's step as (None, None, step).
        change: what a change of it triggers: "case" (rebuild + solve + sweep), "speed" (a point solve),
            "sweep" (waits for Apply), "preset", "view" (redraw), "animation".
        case_field: the ``Case`` field it maps to (None: not part of a Case: the speed, the sweep, the view).
            A field of another name or unit has its mapping in ``dashboard/settings.py``.
        options: a dropdown's choices.
        pair: the value is a (pinion, gear) pair shown by one widget that sets both (the involute tolerance).
        long_name: how messages name it where the label alone is ambiguous outside its folder ("Sweep points").
    """

    key: str
    name: str
    unit: str
    widget: str
    folder: str
    default: object
    lo: float | None = None
    hi: float | None = None
    track: tuple | None = None
    change: str = "case"
    case_field: str | None = None
    hint: str = ""
    options: tuple = ()
    pair: bool = False
    long_name: str = ""

    @property
    def label(self) -> str:
        """The widget's label, which error messages name too: "Torque (N m)"."""
        return f"{self.name} ({self.unit})" if self.unit else self.name

    @property
    def field(self) -> str:
        """The name error messages give it."""
        return self.long_name or self.label

    def validate(self, value) -> None:
        """Check a value against this parameter's type and range; InputError names the field."""
        name = self.field
        if self.pair:
            if not isinstance(value, (tuple, list)) or len(value) != 2:
                raise InputError(name, f"must be two values (pinion, gear), got {value!r}")
            for who, v in zip(("pinion", "gear"), value):
                in_range(f"{self.name} ({who}, {self.unit})", v, lo=self.lo, hi=self.hi)
        elif self.widget in ("slider", "number"):
            in_range(name, value, lo=self.lo, hi=self.hi, unit=self.unit)
        elif self.widget == "int":
            integer(name, as_whole(name, value), lo=int(self.lo), hi=int(self.hi))
        elif self.widget == "checkbox":
            if not isinstance(value, bool):
                raise InputError(name, f"must be on or off, got {value!r}")
        elif self.widget == "dropdown":
            if not isinstance(value, str):
                raise InputError(name, f"must be text, got {value!r}")
            if self.options and value not in self.options:
                raise InputError(name, f"must be one of {self.options}, got {value!r}")

    def to_track(self, value: float) -> float:
        """A value clipped onto the slider's track and rounded to its step (what the widget can show)."""
        lo, hi, step = self.track
        v = min(max(float(value), lo), hi)
        return round(round(v / step) * step, 6)

    def track_for(self, value) -> tuple[float, float]:
        """The slider's (min, max) that shows ``value``: the declared track, widened to a value inside the allowed
        range (lo … hi). A case's 1500 N m on the 10 … 1000 N m track widens it to 1500: clipped, the dashboard
        would solve another case than the file's."""
        lo, hi, _ = self.track
        if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
            v = float(value)
            lo = min(lo, v if self.lo is None else max(v, self.lo))
            hi = max(hi, v if self.hi is None else min(v, self.hi))
        return lo, hi


def whole_number(value):
    """A GUI number that is a whole float as an int (4.0 -> 4); anything else as it came, for the range check
    (solver.validation.integer) to accept or refuse naming its field."""
    return int(value) if isinstance(value, float) and value.is_integer() else value


def as_whole(field: str, value) -> int:
    """An integer from a GUI number (floats that are whole numbers are accepted; NaN, None, 2.5 are not)."""
    if isinstance(value, float):
        if not math.isfinite(value) or value != int(value):
            raise InputError(field, f"must be a whole number, got {value!r}")
        value = int(value)
    return integer(field, value)


SWEEP_FOLDER = "Sweep (amplitude–frequency)"  # collapsed at start; its settings wait for the Apply button
_OP, _ERR, _SW, _PAIR = "Operating point", "Manufacturing errors", SWEEP_FOLDER, "Gear pair"

SETTINGS: tuple[Param, ...] = (
    Param("preset", "Preset", "", "dropdown", _PAIR, "", change="preset",
          hint="a paper case or a teaching case; switching loads all its values"),
    Param("torque_Nm", "Torque", "N m", "slider", _OP, 100.0, lo=1.0, hi=2000.0, track=(10.0, 1000.0, 1.0),
          case_field="torque_Nm", hint="pinion torque T_g1 in N m (changes the mesh stiffness too)"),
    Param("damping_ratio", "Damping ratio ζ", "", "slider", _OP, 0.02, lo=0.0, hi=0.5, track=(0.0, 0.2, 0.001),
          case_field="damping_ratio", hint="ζ = c/(2 m_e ω_n)"),
    Param("speed", "Speed Ω", "", "slider", _OP, 1.0, lo=0.05, hi=5.0, track=(0.2, 3.0, 0.001), change="speed",
          hint="Ω = ω_mesh/ω_n (dimensionless); the pinion rpm is shown below"),
    Param("start_from", "Start from", "", "dropdown", _OP, "rest", options=START_FROM, change="speed",
          hint="initial state of the point solve: rest (static equilibrium) or the sweep's settled state at the "
               "nearest swept speed; at a speed with coexisting orbits they can settle on different ones"),
    Param("errors_enabled", "Errors on", "", "checkbox", _ERR, True, case_field="errors_enabled",
          hint="profile errors inside the K-chart tolerance"),
    Param("error_source", "Error source", "", "dropdown", _ERR, ERROR_SOURCES["table"],
          options=tuple(ERROR_SOURCES.values()), case_field="error_source",
          hint="the paper's published error table (fixed), or errors drawn from the tolerance with the seed"),
    # 0.1 µm steps: ISO 1328 rounds small tolerances to 0.1 µm
    Param("error_spectrum", "Error spectrum", "", "dropdown", _ERR, ERROR_SPECTRA["full"],
          options=tuple(ERROR_SPECTRA.values()), case_field="error_spectrum",
          hint="generated errors: every line of the hunting cycle (the shaft-order sidebands a measured gear "
               "shows; a sweep takes seconds) or only the mesh harmonics (the paper's reduction; milliseconds)"),
    Param("tolerance_um", "Involute tolerance", "µm", "slider", _ERR, (8.0, 8.0), lo=0.5, hi=100.0,
          track=(1.0, 100.0, 0.1), case_field="tolerance", pair=True,
          hint="K-chart involute band Δ_i of both gears, µm"),
    Param("seed", "Seed", "", "int", _ERR, 0, lo=0, hi=2**63 - 1, track=(None, None, 1), case_field="seed",
          hint="random draw of the tooth profiles"),
    Param("smoothing", "Smoothing (tanh, Eq. 6)", "", "checkbox", _ERR, False, case_field="smoothing_alpha_per_m",
          hint="the paper's tanh smoothing of the backlash (α = 1e8 /m)"),
    Param("sweep_start", "From Ω", "", "number", _SW, 0.5, lo=0.05, hi=5.0, track=(None, None, 0.01),
          change="sweep", long_name="Sweep from Ω"),
    Param("sweep_stop", "To Ω", "", "number", _SW, 2.5, lo=0.05, hi=5.0, track=(None, None, 0.01), change="sweep",
          long_name="Sweep to Ω"),
    Param("sweep_points", "Points", "", "int", _SW, 120, lo=2, hi=1000, track=(None, None, 1), change="sweep",
          long_name="Sweep points"),
    Param("sweep_direction", "Direction", "", "dropdown", _SW, "both", options=DIRECTIONS, change="sweep",
          long_name="Sweep direction"),
    Param("sweep_reference", "Compare without errors", "", "checkbox", _SW, True, change="sweep"),
)

VIEW: tuple[Param, ...] = (
    Param("show_x", "Show x̄(t)", "", "checkbox", "View", False, change="view",
          hint="the dynamic transmission error x̄ beside z̄ = x̄ − ē (contact is decided on z̄)"),
    Param("show_error", "Show ē(t)", "", "checkbox", "View", True, change="view"),
    Param("show_contact", "Show contact strip", "", "checkbox", "View", True, change="view",
          hint="a strip under the time history: drive / free / back"),
    Param("animate", "Animate 3D", "", "checkbox", "View", True, change="animation"),
    Param("rate", "Slow motion (mesh cycles/s)", "", "slider", "View", 0.5, lo=0.05, hi=5.0,
          track=(0.05, 5.0, 0.05), change="animation",
          hint="animation rate: mesh cycles shown per second of real time"),
    Param("magnify", "DTE magnification ×", "", "slider", "View", 20.0, lo=1.0, hi=200.0, track=(1.0, 200.0, 1.0),
          change="animation", hint="the vibration about the mean deflection, magnified for the eye"),
)

BY_KEY: dict[str, Param] = {p.key: p for p in SETTINGS + VIEW}
# What the setting TOML's Case does not hold (the speed, the sweep): exported beside it as comments
NOT_IN_CASE = tuple(p.key for p in SETTINGS if p.change in ("speed", "sweep"))
