"""The input widgets, built from the parameter table (:mod:`dashboard.params`) on any viser GUI API.

``server.gui`` for the shared mode, ``client.gui`` for a private sandbox. Widgets are kept by parameter key
(``panel.widgets["torque_Nm"]``). A user's change is reported as ``on_change(kind, client)`` with the kind from the
table ("case", "speed", "preset", "view", "animation") or of the extra controls ("grade", "new_set", "sweep" for
the Apply button). Values are validated by ``Settings.validated``: a slider's number box accepts typed numbers
beyond its track, and raw GUI messages can carry anything.
"""
from __future__ import annotations

import math

from ..params import BY_KEY, SETTINGS, SWEEP_FOLDER, VIEW, Param, as_whole
from ..settings import CUSTOM, ISO_GRADES, Settings, grade_label



class ControlsPanel:
    """The dashboard's inputs on a viser GUI API.

    Args:
        gui: ``server.gui`` or ``client.gui``.
        presets: the preset dropdown's choices.
        settings: the initial values.
        on_change: ``on_change(kind, client)``, called on viser's callback threads for user actions only.
    """

    def __init__(self, gui, *, presets: list[str], settings: Settings, on_change):
        self.on_change = on_change
        self.widgets: dict = {}
        self.folders: dict = {}  # folder name -> handle (other panels add to a folder: the gear form)
        self._tol_pair = tuple(settings.tolerance_um)  # one slider shows both gears' tolerance; keep the pair
        self._presets = tuple(presets)
        self._source = ""  # the preset dropdown's extra entry while the pair is not a preset's ("uploaded: x.toml")
        options = {"preset": self._presets}
        folders: dict[str, list[Param]] = {}
        for p in SETTINGS + VIEW:
            folders.setdefault(p.folder, []).append(p)
        initial = {p.key: getattr(settings, p.key) for p in SETTINGS} | {p.key: p.default for p in VIEW}
        for folder, params in folders.items():
            with gui.add_folder(folder, expand_by_default=folder != SWEEP_FOLDER) as self.folders[folder]:
                for p in params:
                    self.widgets[p.key] = _add_widget(gui, p, initial[p.key], options.get(p.key, p.options))
                    self._add_extras_after(gui, p.key)
                if folder == SWEEP_FOLDER:
                    self.sweep_apply = gui.add_button("Apply sweep settings")
        self._wire()

    def _add_extras_after(self, gui, key: str) -> None:
        """The controls that are not parameters: info lines, the grade picker, buttons."""
        if key == "preset":
            self.pair_info = gui.add_markdown("")
        elif key == "speed":
            self.rpm = gui.add_markdown("")
        elif key == "tolerance_um":
            self.grade = gui.add_dropdown("ISO 1328 grade", (CUSTOM,) + tuple(grade_label(g) for g in ISO_GRADES),
                                          initial_value=CUSTOM, hint="sets each gear's F_α from ISO 1328-1:1995")
        elif key == "seed":
            self.new_set = gui.add_button("New gear set", hint="a new random seed: another gear pair, same tolerance")
            self.error_info = gui.add_markdown("")
        elif key == "magnify":
            self.reset_view = gui.add_button("Reset 3D view", hint="frame both gears again (your view only)")

    def _wire(self) -> None:
        for p in SETTINGS + VIEW:
            if p.change != "sweep":  # sweep settings wait for the Apply button
                self.widgets[p.key].on_update(self._cb(p.change, p.key))
        self.grade.on_update(self._cb("grade"))
        self.new_set.on_click(self._cb("new_set"))
        self.sweep_apply.on_click(self._cb("sweep"))
        self.reset_view.on_click(self._cb("reset_view"))

    def _cb(self, kind: str, key: str = ""):
        def cb(event) -> None:
            if event.client is None:  # a programmatic update (show, set_speed): not a user action
                return
            if key == "preset" and self._source and self.widgets[key].value == self._source:
                return  # the pair already comes from there
            if key == "tolerance_um" and not isinstance(self.widgets[key].value, (int, float)):
                pass  # not a number: read() refuses it
            elif key == "tolerance_um":
                self._tol_pair = (float(self.widgets[key].value),) * 2  # the slider sets both gears
            self.on_change(kind, event.client)
        return cb

    # --- reading ---
    def value(self, key: str):
        return self.widgets[key].value

    def read_tolerance(self) -> tuple[float, float]:
        tol = self.widgets["tolerance_um"].value
        if not isinstance(tol, (int, float)) or isinstance(tol, bool):
            return (tol, tol)  # validated (and refused) with the rest
        tol = float(tol)
        return self._tol_pair if math.isclose(self._tol_pair[0], tol) else (tol, tol)

    def read(self) -> Settings:
        """The current GUI values as validated Settings (InputError names the field)."""
        values = {}
        for p in SETTINGS:
            v = self.widgets[p.key].value
            if p.pair:
                v = self.read_tolerance()
            elif p.widget == "int":
                v = as_whole(p.field, v)
            elif p.widget == "checkbox":
                v = bool(v)
            elif p.widget == "dropdown":
                v = str(v)
            if p.key == "preset" and self._source and v == self._source:
                v = self._source_preset  # the settings keep a preset's name (state file, saved settings)
            values[p.key] = v
        return Settings(**values).validated()

    def raw_values(self) -> tuple[str, ...]:
        """Every input of the case and the sweep as the widgets hold it now (repr: NaN equals itself here)."""
        return tuple(repr(self.widgets[p.key].value) for p in SETTINGS) + (repr(self.grade.value),)

    # --- showing (programmatic: callbacks see client None and ignore it) ---
    def show(self, s: Settings, *, grade: str | None = None) -> None:
        """Put settings into the widgets."""
        self._tol_pair = tuple(s.tolerance_um)
        for p in SETTINGS:
            self._put(p, getattr(s, p.key))
        if grade is not None:
            self.grade.value = grade

    def param_of(self, field: str) -> Param | None:
        """The parameter an InputError's field names ("Torque (N m)", "Involute tolerance (pinion, µm)")."""
        for p in SETTINGS:
            if field in (p.field, p.label) or (p.pair and field.startswith(p.name + " (")):
                return p
        return None

    def restore(self, key: str, s: Settings) -> None:
        """Put one widget back to the last accepted value (a refused value must not stay in the box or move the
        slider's thumb to the end of its track while the plots show another value)."""
        p = BY_KEY[key]
        if p.pair:
            self._tol_pair = tuple(s.tolerance_um)
        self._put(p, getattr(s, key))

    def show_source(self, entry: str, preset: str) -> None:
        """The preset dropdown says where the pair comes from: ``entry`` ("uploaded: x.toml", plain text, bounded)
        as its first choice while the pair is not ``preset``'s as it is; "" puts the preset names back."""
        self._source, self._source_preset = entry, preset
        h = self.widgets["preset"]
        options = ((entry,) if entry else ()) + self._presets
        if tuple(h.options) != options:
            h.options = options
        h.value = entry or preset

    def put(self, key: str, value) -> None:
        """One parameter's value into its widget (a slider's track widened to hold it)."""
        self._put(BY_KEY[key], value)

    def _put(self, p: Param, value) -> None:
        """A value into its widget; a slider's track is widened to hold it (never clipped: see Param.track_for)."""
        h = self.widgets[p.key]
        if p.key == "preset" and self._source:
            self._source_preset, value = value, self._source
        if p.widget == "slider":
            lo, hi = p.track_for(value[0] if p.pair else value)
            if (h.min, h.max) != (lo, hi):
                h.min, h.max = lo, hi
        h.value = _widget_value(p, value)

    def errors_from_table(self, table: bool, why: str) -> None:
        """The tolerance, grade, seed, error spectrum and New gear set apply to generated errors only: disabled
        for the table, and their hints say why."""
        for h in (self.widgets["tolerance_um"], self.grade, self.widgets["seed"], self.widgets["error_spectrum"],
                  self.new_set):
            h.disabled = table
        self.widgets["tolerance_um"].hint = why if table else BY_KEY["tolerance_um"].hint

    def set_speed(self, speed: float) -> None:
        self._put(BY_KEY["speed"], speed)

    def handles(self) -> list:
        """Every input handle of this panel (for the guard's lists)."""
        return list(self.widgets.values()) + [self.grade, self.new_set, self.sweep_apply, self.reset_view]


def _widget_value(p: Param, value):
    if p.pair:
        value = value[0]
    if p.widget == "slider":  # on the track widened to it (Param.track_for), exactly: a case's 470.5 N m stays
        lo, hi = p.track_for(value)
        return round(min(max(float(value), lo), hi), 9)
    if p.widget == "int":
        return int(value)
    return value


def _add_widget(gui, p: Param, value, options: tuple):
    hint = p.hint or None
    shown = _widget_value(p, value)
    if p.widget == "slider":
        lo, hi = p.track_for(shown)
        return gui.add_slider(p.label, lo, hi, p.track[2], shown, hint=hint)
    if p.widget in ("number", "int"):
        h = gui.add_number(p.label, shown, step=p.track[2], hint=hint)
        if p.widget == "int":
            # viser derives 0 decimals from step 1, and the browser then dropped the point: "12.5" arrived as 125.
            # Decimals allowed, so a non-whole number reaches the server and is refused, not silently changed.
            h.precision = 3
        return h
    if p.widget == "checkbox":
        return gui.add_checkbox(p.label, bool(shown), hint=hint)
    if p.widget == "dropdown":
        return gui.add_dropdown(p.label, tuple(options), initial_value=shown, hint=hint)
    raise ValueError(f"{p.key}: unknown widget kind {p.widget!r}")
