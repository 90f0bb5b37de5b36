"""The gear pair typed or uploaded in the browser, applied to a Session (its inbox thread).

An edit of the form is validated with the loader (``Case.from_dict``) together with the other boxes of the form:
a drawing change often needs two fields (more teeth, then a larger tip diameter), so a refused draft stays in the
boxes, the field the loader names is outlined with its message, and the plots keep the last accepted pair until
the draft is valid again (then it is solved at once). An uploaded TOML is parsed in memory as data
(``gear_data.case_from_upload``: bounded, UTF-8, the loader); a refused file changes nothing.
"""
from __future__ import annotations

from solver.validation import InputError

from .settings import check_fits_the_dashboard
from .export import read_view
from .gear_data import case_from_form, case_from_upload, form_key_of, geometry_checks, safe_name
from .materials import MATERIALS, checked_density, disc_inertia_kg_m2
from .panels.gear_form import DENSITY, GEARS, INERTIA_FROM_DENSITY, MATERIAL


def drawn_geometry(pair) -> tuple:
    """What the 3D view draws of a pair (the teeth are drawn without relief, mass and inertia do not show)."""
    keep = ("teeth", "module_m", "pressure_angle_deg", "tip_diameter_m", "root_diameter_m", "face_width_m",
            "rack_tip_radius_m", "bore_diameter_m", "profile_shift", "tooth_thickness_m")
    return tuple(getattr(g, k) for g in (pair.pinion, pair.gear) for k in keep) + (pair.a_m,)


class GearEditing:
    """Args:
        state: the session's SessionState; form: the GearForm; marks, status: the FieldMarks and StatusPanel.
        use_pair(case): the session takes an edited case as its base (same settings), and solves it.
        use_case(case, label): the session takes an uploaded case like a preset (its settings too).
        raw_inputs(): the session's other inputs as the widgets hold them (a refusal stays until they change).
        show_source(entry, preset): the preset dropdown names where the pair comes from (ControlsPanel).
    """

    def __init__(self, *, state, form, marks, status, use_pair, use_case, raw_inputs, show_source=None):
        self.state, self.form, self.marks, self.status = state, form, marks, status
        self._use_pair, self._use_case, self._raw_inputs = use_pair, use_case, raw_inputs
        self._show_source = show_source or (lambda entry, preset: None)
        self.label = ""  # "edited in the browser", "uploaded: x.toml" (empty: the preset as it is)
        self.show_checks()

    def show_checks(self, refused: str = "") -> None:
        case = self.state.base_case
        self.form.show_checks(self._source() + geometry_checks(case.pair).lines + self._inertia_lines(case),
                              refused=refused)

    def _source(self) -> tuple[str, ...]:
        """Where the pair shown comes from (the preset dropdown says it too: ``label`` as its entry)."""
        return (f"pair: {self.label or 'as the preset ' + self.state.settings.preset}",)

    def preset_loaded(self) -> None:
        """A preset (or an uploaded case) became the base: the form shows it, the dropdown says where it is from."""
        self.form.show(self.state.base_case)
        self._show_source(self.label, self.state.settings.preset)
        self.show_checks()

    def field_changed(self, key: str) -> None:
        which, _, action = key.partition(".")
        if action in (MATERIAL, DENSITY, INERTIA_FROM_DENSITY):
            self._material_action(which, action)
            return
        values = {k: self.form.value(k) for k in self.form.widgets}
        try:
            case = case_from_form(self.state.base_case, values)
        except InputError as err:
            self._refuse(str(err), form_key_of(err.field) or key)
            return
        if self.label != "edited in the browser":
            self.label = "edited in the browser"
            self._show_source(self.label, self.state.settings.preset)  # choosing the preset again reloads it
        self.form.show(case)  # derived values (the other of backlash / centre distance) follow
        self.marks.clear()
        self.status.set(input_error="")
        self.show_checks_of(case)
        self._use_pair(case)

    def show_checks_of(self, case) -> None:
        self.form.show_checks(self._source() + geometry_checks(case.pair).lines + self._inertia_lines(case))

    # --- material and inertia (form helpers: they write E, ν or J, then the edit goes through the loader) ---
    def _material_action(self, which: str, action: str) -> None:
        if action == MATERIAL:
            name = str(self.form.value(f"{which}.{MATERIAL}"))
            if name not in MATERIALS:  # custom: E and ν stay as typed
                return
            m = MATERIALS[name]
            self.form.widgets[f"{which}.youngs_modulus_Pa"].value = round(m.youngs_modulus_Pa / 1e9, 9)
            self.form.widgets[f"{which}.poisson_ratio"].value = m.poisson_ratio
            self.form.extras[f"{which}.{DENSITY}"].value = m.density_kg_m3
            self.field_changed(f"{which}.youngs_modulus_Pa")
            return
        density_key = f"{which}.{DENSITY}"
        try:
            rho = checked_density(density_key, self.form.value(density_key))
        except InputError as err:
            self._refuse(str(err), density_key)
            return
        self.marks.clear()
        if action == INERTIA_FROM_DENSITY:
            gear = getattr(self.state.base_case.pair, which)
            self.form.widgets[f"{which}.inertia_kg_m2"].value = float(f"{disc_inertia_kg_m2(gear, rho):.6g}")
            self.field_changed(f"{which}.inertia_kg_m2")
        else:
            self.show_checks()

    def _inertia_lines(self, case) -> tuple[str, ...]:
        out = []
        for which in GEARS:
            gear = getattr(case.pair, which)
            try:
                rho = checked_density("", self.form.value(f"{which}.{DENSITY}"))
            except InputError:
                continue
            out.append(f"{which}: J = {gear.inertia_kg_m2:.3g} kg m² (a disc of ρ = {rho:g} kg/m³ to the pitch "
                       f"circle: {disc_inertia_kg_m2(gear, rho):.3g} kg m²)")
        return tuple(out)

    def upload(self, name, content) -> None:
        shown = safe_name(name)
        try:
            case = case_from_upload(name, content)
            check_fits_the_dashboard(case)  # e.g. 5000 N m: refused with the range, never clipped by the slider
            view = read_view(bytes(content).decode("utf-8"))  # an exported setting's speed and sweep
        except InputError as err:
            reason = str(err)
            key = form_key_of(err.field)
            if key is not None:  # the field the loader names, outlined in the form (its value is unchanged)
                self.marks.mark(self.form.widgets[key], f"upload {shown}: {reason}")
                self.state.inputs_at_error = self._raw_inputs()
            self.status.set(input_error=f"upload refused, nothing changed: {reason}")
            self.show_checks(refused=reason)
            return
        self.label = f"uploaded: {shown}"
        self._use_case(case, self.label, view=view)
        self.status.set(input_error="")

    def _refuse(self, reason: str, key: str) -> None:
        self.marks.mark(self.form.widgets.get(key) or self.form.extras[key], reason)
        self.state.inputs_at_error = self._raw_inputs()  # the mark stays until an input changes
        self.status.set(input_error=f"{reason} (the plots keep the last accepted pair)")
        self.show_checks(refused=reason)
