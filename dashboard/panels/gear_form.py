"""The gear pair's drawing data in the browser: a number box per field (dashboard/gear_data.py), the geometry
checks under them, a TOML download and (where the wire firewall opted it in) a TOML upload.

A user's edit is reported as ``on_field(key, client)``; the session validates it with the loader and either
solves the new pair or marks the field. An upload is reported as ``on_upload(name, content, client)``: bytes in
memory, parsed as data (never written, never a path).
"""
from __future__ import annotations

import threading

from ..gear_data import GEAR_FIELDS, PAIR_FIELDS, PINION_FIELDS, UPLOAD_MAX_BYTES, form_values
from ..materials import CHOICES, density_of, material_of
from ..plain_text import plain

GEARS = ("pinion", "gear")
# The form's own actions, reported as on_field(f"{gear}.{action}"): not case fields
MATERIAL, DENSITY, INERTIA_FROM_DENSITY = "material", "density_kg_m3", "inertia_from_density"


class GearForm:
    """Args:
        gui: the GUI the form lives on; ``folder``: a folder handle to put it in (the "Gear pair" folder).
        case: the initial Case.
        on_field(key, client), on_download(client), on_upload(name, content, client): user actions (viser's
            callback threads).
    """

    def __init__(self, gui, *, case, on_field, on_download, on_upload, folder=None):
        self.on_upload = on_upload
        self.widgets: dict = {}
        self.extras: dict = {}  # "pinion.material", "pinion.density_kg_m3", "pinion.inertia_from_density" -> handle
        self._values = form_values(case)
        self._case = case
        # browsers connect on several threads at once, and a folder handle takes one `with` at a time
        self._folder_lock = threading.Lock()
        if folder is not None:
            with folder:
                self._build(gui)
        else:
            self._build(gui)
        for key, h in (self.widgets | self.extras).items():
            subscribe = h.on_click if key.endswith(INERTIA_FROM_DENSITY) else h.on_update  # a button: clicks
            subscribe(lambda event, key=key: on_field(key, event.client) if event.client is not None else None)
        self.download.on_click(lambda event: on_download(event.client) if event.client is not None else None)

    def _build(self, gui) -> None:
        with gui.add_folder("Gear data (drawing)", expand_by_default=False) as self.folder:
            self.checks = gui.add_markdown("")
            for title, fields in (("Pair", PAIR_FIELDS), ("Pinion", PINION_FIELDS), ("Gear", GEAR_FIELDS)):
                with gui.add_folder(title, expand_by_default=title == "Pair"):
                    for f in fields:
                        if f.key.endswith(".youngs_modulus_Pa"):
                            self._add_material(gui, title.lower())
                        hint = f"{'.'.join(f.path)} of the case TOML (shown in {f.unit or 'units'})"
                        if f.choices:
                            self.widgets[f.key] = gui.add_dropdown(
                                f.label, f.choices, initial_value=self._values[f.key],
                                hint=f"{'.'.join(f.path)}: how tip and root relief grow from their start roll "
                                     "angles (linear: with the distance, parabolic: with its square)")
                            continue
                        h = gui.add_number(f.label, self._values[f.key], step=f.step, hint=hint)
                        if not f.integer:
                            h.precision = 6  # the drawing's digits, not viser's rounding of the step
                        self.widgets[f.key] = h
                    if title != "Pair":
                        self._add_density(gui, title.lower())
            self.download = gui.add_button("Download gear data (TOML)",
                                           hint="the whole case as TOML: reopen with --preset FILE or upload it")

    def _gear(self, which: str):
        return self._case.pair.pinion if which == "pinion" else self._case.pair.gear

    def _add_material(self, gui, which: str) -> None:
        self.extras[f"{which}.{MATERIAL}"] = gui.add_dropdown(
            "Material", CHOICES, initial_value=material_of(self._gear(which)),
            hint="sets E and ν below (handbook values: docs/engineering.md); custom: type a drawing's own")

    def _add_density(self, gui, which: str) -> None:
        h = gui.add_number("Density ρ (kg/m³)", density_of(self._gear(which)), step=10.0,
                           hint="not in the case TOML: only derives the inertia J with the button below")
        self.extras[f"{which}.{DENSITY}"] = h
        self.extras[f"{which}.{INERTIA_FROM_DENSITY}"] = gui.add_button(
            "Set J from ρ, bore, b (disc)", hint="J = ρ π b (d⁴ − d_bore⁴)/32, d the pitch diameter: a plain disc "
                                                "body (no web or hub); replaces the inertia J above")

    def add_upload(self, gui, allow_upload) -> object:
        """An upload button on ``gui`` (a client's own GUI: viser sends the upload's acks on that GUI's channel),
        inside the form's folder, let through by the firewall's ``allow_upload`` (bounded, .toml only)."""
        with self._folder_lock, self.folder:
            up = gui.add_upload_button("Upload gear data (TOML)", mime_type=".toml",
                                       hint=f"a case TOML (at most {UPLOAD_MAX_BYTES // 1024} kB): replaces the pair "
                                            "if the loader accepts it; a refused file changes nothing")
        allow_upload(up, max_bytes=UPLOAD_MAX_BYTES, suffixes=(".toml",))

        @up.on_upload
        def _(event) -> None:
            if event.client is not None:
                self.on_upload(up.value.name, up.value.content, event.client)

        return up

    # --- the session's thread ---
    def show(self, case) -> None:
        """Put a Case's values into the boxes (after a preset, an upload or an accepted edit)."""
        self._values, self._case = form_values(case), case
        for key, h in self.widgets.items():
            if h.value != self._values[key]:
                h.value = self._values[key]
        for which in GEARS:
            name, dens = material_of(self._gear(which)), self.extras[f"{which}.{DENSITY}"]
            if self.extras[f"{which}.{MATERIAL}"].value != name:
                self.extras[f"{which}.{MATERIAL}"].value = name
            rho = density_of(self._gear(which), default=dens.value)  # a custom material keeps the ρ typed
            if dens.value != rho:
                dens.value = rho

    def restore(self, key: str) -> None:
        """A refused value goes back to the last accepted one (the reason stays at the field)."""
        self.widgets[key].value = self._values[key]

    def value(self, key: str):
        return (self.widgets.get(key) or self.extras[key]).value

    def show_checks(self, lines, *, refused: str = "") -> None:
        body = "  \n".join(plain(x) for x in lines)
        if refused:
            body = f"**Refused:** {plain(refused)}" + ("  \n" + body if body else "")
        self.checks.content = body

    def raw_values(self) -> tuple:
        return tuple(repr(h.value) for h in (self.widgets | self.extras).values())

    def handles(self) -> list:
        return list(self.widgets.values()) + list(self.extras.values()) + [self.download]
