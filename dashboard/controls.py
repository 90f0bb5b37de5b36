"""GUI controls → a frozen :class:`Settings` (validated), and Settings ↔ Case.

The controls are built on any viser GUI API object (``server.gui`` for the shared mode, ``client.gui`` for a
private sandbox), so a later multi-user mode can give each browser its own set, or disable them for viewers
(:meth:`Controls.set_enabled`). Values arriving from the browser are validated here with solver.validation: a
slider's number box accepts typed numbers beyond the slider range, and raw GUI messages can carry anything.
"""
from __future__ import annotations

import math
import secrets
from dataclasses import dataclass, replace

from solver.validation import InputError, in_range, integer

ISO_EDITION = 1995
ISO_GRADES = tuple(range(2, 12))
CUSTOM = "custom"
DIRECTIONS = ("both", "forward", "backward")
PAPER_ALPHA_PER_M = 1e8  # Eq. (6): α = 10^8 (1/m), used when smoothing is switched on and the preset has none
LIMITS = dict(torque_Nm=(1.0, 2000.0), damping_ratio=(0.0, 0.5), speed=(0.05, 5.0), tolerance_um=(0.5, 100.0),
              sweep_points=(2, 1000))
SLIDER = dict(torque_Nm=(10.0, 1000.0, 1.0), damping_ratio=(0.0, 0.2, 0.001), speed=(0.2, 3.0, 0.001),
              tolerance_um=(1.0, 100.0, 0.1))  # 0.1 µm: ISO 1328 rounds small tolerances to 0.1 µm


@dataclass(frozen=True)
class Settings:
    """Everything the solver needs from the GUI (view options excluded)."""

    preset: str
    torque_Nm: float
    damping_ratio: float
    speed: float
    errors_enabled: bool
    tolerance_um: tuple[float, float]  # involute tolerance (pinion, gear), µm
    seed: int
    smoothing: bool
    sweep_start: float = 0.5
    sweep_stop: float = 2.5
    sweep_points: int = 120
    sweep_direction: str = "both"
    sweep_reference: bool = True

    def replace(self, **kw) -> "Settings":
        return replace(self, **kw)

    def validated(self) -> "Settings":
        """The same settings with every number checked; raises InputError naming the GUI field."""
        lo, hi = LIMITS["torque_Nm"]
        in_range("Torque (N m)", self.torque_Nm, lo=lo, hi=hi, unit="N m")
        in_range("Damping ratio ζ", self.damping_ratio, lo=0.0, hi=LIMITS["damping_ratio"][1])
        lo, hi = LIMITS["speed"]
        in_range("Speed Ω", self.speed, lo=lo, hi=hi)
        for who, v in zip(("pinion", "gear"), self.tolerance_um):
            in_range(f"Involute tolerance ({who}, µm)", v, lo=LIMITS["tolerance_um"][0], hi=LIMITS["tolerance_um"][1])
        integer("Seed", self.seed, lo=0, hi=2**63 - 1)
        a = in_range("Sweep from Ω", self.sweep_start, lo=LIMITS["speed"][0], hi=LIMITS["speed"][1])
        b = in_range("Sweep to Ω", self.sweep_stop, lo=LIMITS["speed"][0], hi=LIMITS["speed"][1])
        if b <= a:
            raise InputError("Sweep to Ω", f"must be above 'from' ({a:g}), got {b:g}")
        integer("Sweep points", self.sweep_points, lo=LIMITS["sweep_points"][0], hi=LIMITS["sweep_points"][1])
        if self.sweep_direction not in DIRECTIONS:
            raise InputError("Sweep direction", f"must be one of {DIRECTIONS}, got {self.sweep_direction!r}")
        return self


def as_int(field: str, value) -> int:
    """An integer from a GUI number (floats that are whole numbers are accepted; NaN, None, 2.5 are not)."""
    if isinstance(value, float):
        if not math.isfinite(value) or value != int(value):
            raise InputError(field, f"must be a whole number, got {value!r}")
        value = int(value)
    return integer(field, value)


DEFAULT_GRADE = 5  # a preset without a K-chart gets ISO 1328-1:1995 grade 5 (Table 1's 8 µm is grade 5)
DEFAULT_RELIEF_TOLERANCE_M = 20e-6  # and Table 1's relief tolerance (not an ISO 1328 quantity)


def base_tolerance_um(case) -> tuple[float, float]:
    """The preset's involute tolerances (µm), or the default grade's when the preset has none."""
    if case.tolerance is not None:
        return tuple(round(t.involute_tolerance_m * 1e6, 3) for t in case.tolerance)
    return iso_tolerance_um(case.pair, DEFAULT_GRADE)


def settings_from_case(case, preset: str, speed: float, previous: Settings | None = None) -> Settings:
    """The GUI settings a preset (Case) implies; sweep settings are kept from ``previous``."""
    tol = base_tolerance_um(case)
    s = Settings(preset=preset, torque_Nm=float(case.torque_Nm), damping_ratio=float(case.damping_ratio),
                 speed=float(speed), errors_enabled=bool(case.errors_enabled), tolerance_um=tol,
                 seed=int(case.seed), smoothing=case.smoothing_alpha_per_m is not None)
    if previous is not None:
        s = s.replace(sweep_start=previous.sweep_start, sweep_stop=previous.sweep_stop,
                      sweep_points=previous.sweep_points, sweep_direction=previous.sweep_direction,
                      sweep_reference=previous.sweep_reference)
    return s


def case_from_settings(base, settings: Settings, *, base_settings: Settings | None = None):
    """The preset's Case with the GUI's values applied (Case.replace validates them again).

    Tolerance and seed only matter for generated errors: when the user changes either, a preset that uses the
    paper's published error table switches to errors generated from the tolerance and seed (said in the status).
    """
    changes = {}
    if settings.torque_Nm != base.torque_Nm:
        changes["torque_Nm"] = settings.torque_Nm
    if settings.damping_ratio != base.damping_ratio:
        changes["damping_ratio"] = settings.damping_ratio
    if settings.errors_enabled != base.errors_enabled:
        changes["errors_enabled"] = settings.errors_enabled
    from solver.manufacturing.tolerance import GearTolerance

    tol_changed = tuple(settings.tolerance_um) != base_tolerance_um(base)
    if settings.seed != base.seed:
        changes["seed"] = settings.seed
    # Generated errors are needed when the user changed tolerance or seed, or switched errors on for a preset
    # whose table is empty (no published errors): then the tolerance must exist.
    need_generated = settings.errors_enabled and (tol_changed or "seed" in changes or
                                                  (base.error_source == "table" and not base.error_table))
    if tol_changed or (need_generated and base.tolerance is None):
        old = base.tolerance or (GearTolerance(1e-6, DEFAULT_RELIEF_TOLERANCE_M),) * 2
        changes["tolerance"] = tuple(replace(t, involute_tolerance_m=v * 1e-6)
                                     for t, v in zip(old, settings.tolerance_um))
    if need_generated and base.error_source != "generated":
        changes["error_source"] = "generated"
    preset_smooth = base.smoothing_alpha_per_m is not None
    if settings.smoothing != preset_smooth:
        changes["smoothing_alpha_per_m"] = PAPER_ALPHA_PER_M if settings.smoothing else None
    return base.replace(**changes) if changes else base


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


class Controls:
    """The dashboard's input widgets on a viser GUI API, reporting changes as ``on_change(kind, client)``.

    kinds: "preset", "case" (torque, damping, errors, tolerance, seed, smoothing), "speed", "grade", "new_set",
    "sweep" (the Apply button), "view" (plot toggles), "animation". Programmatic updates (:meth:`show`) are muted
    so they do not re-enter the callbacks.
    """

    def __init__(self, gui, *, presets: list[str], settings: Settings, on_change):
        self.gui, self.on_change, self._muted = gui, on_change, 0
        self._tol_pair = tuple(settings.tolerance_um)
        t_lo, t_hi, t_step = SLIDER["torque_Nm"]
        with gui.add_folder("Gear pair"):
            self.preset = gui.add_dropdown("Preset", tuple(presets), initial_value=settings.preset,
                                           hint="a paper case or a teaching case; switching loads all its values")
            self.pair_info = gui.add_markdown("")
        with gui.add_folder("Operating point"):
            self.torque = gui.add_slider("Torque (N m)", t_lo, t_hi, t_step, _clip(settings.torque_Nm, "torque_Nm"),
                                         hint="pinion torque T_g1 in N m (changes the mesh stiffness too)")
            self.zeta = gui.add_slider("Damping ratio ζ", *SLIDER["damping_ratio"],
                                       _clip(settings.damping_ratio, "damping_ratio"), hint="ζ = c/(2 m_e ω_n)")
            self.speed = gui.add_slider("Speed Ω", *SLIDER["speed"], _clip(settings.speed, "speed"),
                                        hint="Ω = ω_mesh/ω_n (dimensionless); the pinion rpm is shown below")
            self.rpm = gui.add_markdown("")
        with gui.add_folder("Manufacturing errors"):
            self.errors = gui.add_checkbox("Errors on", settings.errors_enabled,
                                           hint="profile errors inside the K-chart tolerance")
            self.tol = gui.add_slider("Involute tolerance (µm)", *SLIDER["tolerance_um"],
                                      _clip(settings.tolerance_um[0], "tolerance_um"),
                                      hint="K-chart involute band Δ_i of both gears, µm")
            self.grade = gui.add_dropdown("ISO 1328 grade", (CUSTOM,) + tuple(grade_label(g) for g in ISO_GRADES),
                                          initial_value=CUSTOM, hint="sets each gear's F_α from ISO 1328-1:1995")
            self.seed = gui.add_number("Seed", int(settings.seed), step=1, hint="random draw of the tooth profiles")
            self.new_set = gui.add_button("New gear set", hint="a new random seed: another gear pair, same tolerance")
            self.error_info = gui.add_markdown("")
            self.smoothing = gui.add_checkbox("Smoothing (tanh, Eq. 6)", settings.smoothing,
                                              hint="the paper's tanh smoothing of the backlash (α = 1e8 /m)")
        with gui.add_folder("Sweep (amplitude–frequency)", expand_by_default=False):
            self.sw_start = gui.add_number("From Ω", settings.sweep_start, step=0.01)
            self.sw_stop = gui.add_number("To Ω", settings.sweep_stop, step=0.01)
            self.sw_points = gui.add_number("Points", settings.sweep_points, step=1)
            self.sw_dir = gui.add_dropdown("Direction", DIRECTIONS, initial_value=settings.sweep_direction)
            self.sw_ref = gui.add_checkbox("Compare without errors", settings.sweep_reference)
            self.sw_apply = gui.add_button("Apply sweep settings")
        with gui.add_folder("View"):
            self.show_error = gui.add_checkbox("Show e(t)", True)
            self.show_contact = gui.add_checkbox("Show contact state", False)
            self.animate = gui.add_checkbox("Animate 3D", True)
            self.rate = gui.add_slider("Slow motion (mesh cycles/s)", 0.05, 5.0, 0.05, 0.5,
                                       hint="animation rate: mesh cycles shown per second of real time")
            self.magnify = gui.add_slider("DTE magnification ×", 1.0, 200.0, 1.0, 20.0,
                                          hint="the vibration about the mean deflection, magnified for the eye")
        self._wire()

    def _wire(self) -> None:
        groups = {"preset": [self.preset], "case": [self.torque, self.zeta, self.errors, self.tol, self.seed,
                                                     self.smoothing],
                  "speed": [self.speed], "grade": [self.grade], "view": [self.show_error, self.show_contact],
                  "animation": [self.animate, self.rate, self.magnify]}
        for kind, handles in groups.items():
            for h in handles:
                h.on_update(self._cb(kind))
        self.new_set.on_click(self._cb("new_set"))
        self.sw_apply.on_click(self._cb("sweep"))

    def _cb(self, kind: str):
        def cb(event) -> None:
            if self._muted or event.client is None:  # programmatic update: not a user action
                return
            if kind == "case" and event.target is self.tol:
                self._tol_pair = (float(self.tol.value),) * 2  # the slider sets both gears
            self.on_change(kind, event.client)
        return cb

    def read_tolerance(self) -> tuple[float, float]:
        tol = float(self.tol.value)
        return self._tol_pair if math.isclose(self._tol_pair[0], tol) else (tol, tol)

    def read(self) -> Settings:
        """The current GUI values as validated Settings (InputError names the field)."""
        tol_pair = self.read_tolerance()
        return Settings(
            preset=str(self.preset.value), torque_Nm=self.torque.value, damping_ratio=self.zeta.value,
            speed=self.speed.value, errors_enabled=bool(self.errors.value), tolerance_um=tuple(tol_pair),
            seed=as_int("Seed", self.seed.value), smoothing=bool(self.smoothing.value),
            sweep_start=self.sw_start.value, sweep_stop=self.sw_stop.value,
            sweep_points=as_int("Sweep points", self.sw_points.value), sweep_direction=str(self.sw_dir.value),
            sweep_reference=bool(self.sw_ref.value)).validated()

    def raw_values(self) -> tuple[str, ...]:
        """Every input's value as the widgets hold it now (repr: NaN compares equal to itself here)."""
        return tuple(repr(h.value) for h in self._inputs())

    def show(self, s: Settings, *, grade: str | None = None) -> None:
        """Put settings into the widgets without triggering the callbacks."""
        self._muted += 1
        try:
            self.preset.value = s.preset
            self.torque.value = _clip(s.torque_Nm, "torque_Nm")
            self.zeta.value = _clip(s.damping_ratio, "damping_ratio")
            self.speed.value = _clip(s.speed, "speed")
            self.errors.value = s.errors_enabled
            self._tol_pair = tuple(s.tolerance_um)
            self.tol.value = _clip(s.tolerance_um[0], "tolerance_um")
            self.seed.value = int(s.seed)
            self.smoothing.value = s.smoothing
            self.sw_start.value, self.sw_stop.value = s.sweep_start, s.sweep_stop
            self.sw_points.value, self.sw_dir.value = s.sweep_points, s.sweep_direction
            self.sw_ref.value = s.sweep_reference
            if grade is not None:
                self.grade.value = grade
        finally:
            self._muted -= 1

    def set_speed(self, speed: float) -> None:
        self._muted += 1
        try:
            self.speed.value = _clip(speed, "speed")
        finally:
            self._muted -= 1

    def set_enabled(self, enabled: bool) -> None:
        """Enable or disable every input (a presenter lock can use this)."""
        for h in self._inputs() + (self.new_set, self.sw_apply):
            h.disabled = not enabled

    def _inputs(self) -> tuple:
        """The inputs that define the solved case and the sweep (not the view toggles, not the buttons)."""
        return (self.preset, self.torque, self.zeta, self.speed, self.errors, self.tol, self.grade, self.seed,
                self.smoothing, self.sw_start, self.sw_stop, self.sw_points, self.sw_dir, self.sw_ref)


def _clip(value: float, name: str) -> float:
    lo, hi, step = SLIDER[name]
    v = min(max(float(value), lo), hi)
    return round(round(v / step) * step, 6)
