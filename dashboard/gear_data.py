"""The gear pair as a form shows it, and back: display units, the loader's validation, an uploaded TOML, checks.

No viser here (the widgets are dashboard/panels/gear_form.py). Every value the form sends goes through
``Case.from_dict``, the same loader a preset file goes through, so a refusal names the schema field
(``pinion.tip_diameter_m must be ...``) and the form marks the widget that holds it (:func:`form_key_of`).

Units: the form shows mm, µm and degrees (what a drawing gives); the Case holds SI. Each :class:`GearField` says
its scale, so the round trip is one multiplication each way.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass

from solver.gears.relief import KINDS as RELIEF_KINDS
from solver.validation import InputError

UPLOAD_MAX_BYTES = 64 * 1024  # a preset is 2-4 kB; 64 kB leaves room for a long error table and comments
NAME_MAX_CHARS = 80  # an uploaded file's name, as shown and used in messages


@dataclass(frozen=True)
class GearField:
    """One number of the form. ``path``: where it lives in ``Case.to_dict()`` ("pinion", "relief", key) or
    ("pair", key); ``scale``: SI value = shown value × scale."""

    key: str  # the widget's key: "pinion.tip_diameter_m"
    name: str
    unit: str
    path: tuple
    scale: float = 1.0
    step: float = 0.001
    integer: bool = False
    choices: tuple = ()  # a text field (a dropdown): its allowed values

    @property
    def label(self) -> str:
        return f"{self.name} ({self.unit})" if self.unit else self.name


def _gear_fields(which: str) -> tuple[GearField, ...]:
    w = which
    return (
        GearField(f"{w}.teeth", "Teeth z", "", (w, "teeth"), step=1, integer=True),
        GearField(f"{w}.profile_shift", "Profile shift x", "", (w, "profile_shift"), step=0.001),
        GearField(f"{w}.tip_diameter_m", "Tip diameter d_a", "mm", (w, "tip_diameter_m"), 1e-3, 0.001),
        GearField(f"{w}.root_diameter_m", "Root diameter d_f", "mm", (w, "root_diameter_m"), 1e-3, 0.001),
        GearField(f"{w}.face_width_m", "Face width b", "mm", (w, "face_width_m"), 1e-3, 0.1),
        GearField(f"{w}.rack_tip_radius_m", "Hob tip radius ρ_fP", "mm", (w, "rack_tip_radius_m"), 1e-3, 0.001),
        GearField(f"{w}.bore_diameter_m", "Bore d_int", "mm", (w, "bore_diameter_m"), 1e-3, 0.1),
        GearField(f"{w}.inertia_kg_m2", "Inertia J", "kg m²", (w, "inertia_kg_m2"), 1.0, 1e-5),
        GearField(f"{w}.relief.tip_magnitude_m", "Tip relief C_a", "µm", (w, "relief", "tip_magnitude_m"), 1e-6, 0.1),
        GearField(f"{w}.relief.tip_start_roll_deg", "Tip relief start ξ", "deg",
                  (w, "relief", "tip_start_roll_deg"), 1.0, 0.01),
        GearField(f"{w}.relief.kind", "Relief shape", "", (w, "relief", "kind"), choices=RELIEF_KINDS),
        GearField(f"{w}.relief.root_magnitude_m", "Root relief C_f", "µm", (w, "relief", "root_magnitude_m"), 1e-6,
                  0.1),
        GearField(f"{w}.relief.root_start_roll_deg", "Root relief start ξ", "deg",
                  (w, "relief", "root_start_roll_deg"), 1.0, 0.01),
        GearField(f"{w}.relief.root_end_roll_deg", "Root relief end ξ", "deg", (w, "relief", "root_end_roll_deg"),
                  1.0, 0.01),
        GearField(f"{w}.youngs_modulus_Pa", "Young's modulus E", "GPa", (w, "youngs_modulus_Pa"), 1e9, 1.0),
        GearField(f"{w}.poisson_ratio", "Poisson's ratio ν", "", (w, "poisson_ratio"), 1.0, 0.01),
    )


PAIR_FIELDS: tuple[GearField, ...] = (
    GearField("module_m", "Module m", "mm", ("pinion", "module_m"), 1e-3, 0.001),
    GearField("pressure_angle_deg", "Pressure angle α", "deg", ("pinion", "pressure_angle_deg"), 1.0, 0.1),
    GearField("pair.backlash_m", "Backlash 2b (line of action)", "µm", ("pair", "backlash_m"), 1e-6, 0.1),
    GearField("pair.centre_distance_m", "Centre distance a", "mm", ("pair", "centre_distance_m"), 1e-3, 0.001),
)
PINION_FIELDS, GEAR_FIELDS = _gear_fields("pinion"), _gear_fields("gear")
FIELDS: tuple[GearField, ...] = PAIR_FIELDS + PINION_FIELDS + GEAR_FIELDS
BY_KEY = {f.key: f for f in FIELDS}
_SHARED = ("module_m", "pressure_angle_deg")  # one value for both gears (a spur pair meshes only if they agree)


def _get(d: dict, path: tuple):
    for k in path:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def form_values(case) -> dict[str, float]:
    """The form's values (display units) of a Case. Backlash and centre distance are both shown: the one the
    case does not hold is derived (the operating pair's 2b or a)."""
    d = case.to_dict()
    out = {}
    for f in FIELDS:
        v = _get(d, f.path)
        if f.key == "pair.backlash_m":
            v = case.pair.backlash_loa_m
        elif f.key == "pair.centre_distance_m":
            v = case.pair.a_m
        elif f.key.endswith("profile_shift") and v is None:
            v = _gear(case, f.key).generating_shift  # a drawing given by thickness: its equivalent shift
        out[f.key] = v if f.choices else int(v) if f.integer else round(float(v) / f.scale, 9)
    return out


def _gear(case, key: str):
    return case.pair.pinion if key.startswith("pinion") else case.pair.gear


def case_from_form(case, values: dict):
    """The Case with the form's values (display units) applied where they differ from ``case``'s, validated by
    the loader as a whole (a drawing change often needs two fields: teeth, then the tip diameter). InputError names
    the schema field. Backlash and centre distance: the one that was changed is the one the pair then holds."""
    shown = form_values(case)
    d = copy.deepcopy(case.to_dict())
    for key, value in values.items():
        f = BY_KEY.get(key)
        if f is None:
            raise InputError(key, "is not a gear-pair field")
        if f.choices:
            if value not in f.choices:
                raise InputError(_schema_name(f), f"must be one of {f.choices}, got {value!r}")
            if value != shown[key]:
                d[f.path[0]][f.path[1]][f.path[2]] = value
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
            raise InputError(_schema_name(f), f"must be a number, got {value!r}")
        if f.integer and float(value) != int(value):
            raise InputError(_schema_name(f), f"must be a whole number, got {value!r}")
        if _same(value, shown[key]):
            continue
        si = int(value) if f.integer else float(value) * f.scale
        if key in _SHARED:
            for which in ("pinion", "gear"):
                d[which][f.path[-1]] = si
        elif f.path[0] == "pair":
            d["pair"] = {f.path[1]: si}
        else:
            target = d
            for k in f.path[:-1]:
                target = target.setdefault(k, {})
            target[f.path[-1]] = si
            if key.endswith("profile_shift"):
                target.pop("tooth_thickness_m", None)  # the shift typed is the tooth's: no second definition
    return from_dict(d)


def _same(a, b) -> bool:
    return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)


def from_dict(d: dict):
    """Case.from_dict (the loader) on a form's dict; its InputError is passed on as it is."""
    from solver.case import Case

    return Case.from_dict(d)


def _schema_name(f: GearField) -> str:
    return ".".join(f.path)


def form_key_of(field: str) -> str | None:
    """The form key an InputError's field refers to ("pinion.tip_diameter_m", "gear.relief.tip_start_roll_deg",
    "pair.backlash_m", "gear.module_m"), or None (a field the form does not show, e.g. contact_ratio)."""
    field = field.strip()
    if field in BY_KEY:
        return field
    for shared in _SHARED:
        if field.endswith("." + shared) or field == shared:
            return shared
    return f"pair.{field}" if f"pair.{field}" in BY_KEY else None


def safe_name(name) -> str:
    """An uploaded file's name as a label: printable characters only, bounded (never used as a path)."""
    text = "".join(ch for ch in str(name) if ch.isprintable())
    text = text.replace("/", "_").replace("\\", "_").strip() or "upload.toml"
    return text if len(text) <= NAME_MAX_CHARS else text[:NAME_MAX_CHARS - 3] + "..."


def case_from_upload(name, content: bytes, max_bytes: int = UPLOAD_MAX_BYTES):
    """The Case of an uploaded TOML (bytes in memory: never a path). InputError for a file that is too large,
    not UTF-8, not TOML, or not a valid case (the loader's message, naming the field)."""
    from solver.case_io import case_from_toml_text

    shown = safe_name(name)
    if not isinstance(content, (bytes, bytearray)):
        raise InputError("upload", f"{shown}: no file content")
    if len(content) > max_bytes:
        raise InputError("upload", f"{shown} is larger than {max_bytes} bytes ({len(content)})")
    try:
        text = bytes(content).decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError("upload", f"{shown} is not UTF-8 text (byte {err.start})") from None
    return case_from_toml_text(text, source=shown)


@dataclass(frozen=True)
class GeometryCheck:
    ok: bool
    lines: tuple[str, ...]


def geometry_checks(pair) -> GeometryCheck:
    """What a gear engineer checks as the drawing is typed: contact ratio, undercut margin, interference margin
    (contact start/end against the form circles), tip clearances, backlash. A valid GearPair passed the hard
    limits already (the loader refuses undercut, interference, ε_α < 1): these are the margins to them."""
    p, g = pair.pinion, pair.gear
    eps = pair.contact_ratio
    lines = [f"ε_α = {eps:.3f} ({'≥ 1.2' if eps >= 1.2 else 'below 1.2: little overlap'}) · "
             f"a = {pair.a_m * 1e3:.3f} mm · α_w = {pair.operating_pressure_angle_deg:.2f}° · "
             f"2b = {pair.backlash_loa_m * 1e6:.1f} µm"]
    for name, gear in (("pinion", p), ("gear", g)):
        lines.append(f"{name}: undercut margin {-gear.undercut_depth_m * 1e3:.3f} mm (> 0: none) · "
                     f"tip thickness {gear.tip_thickness_m * 1e3:.3f} mm")
    start_margin = math.degrees((pair.path_start_m - pair.pinion_form_roll_m) / p.base_radius_m)
    end_margin = math.degrees((pair.line_of_action_m - pair.path_end_m - pair.gear_form_roll_m) / g.base_radius_m)
    lines.append(f"interference margin (roll angle above the form circle): pinion {start_margin:.2f}°, "
                 f"gear {end_margin:.2f}° (> 0: none)")
    return GeometryCheck(ok=eps >= 1.0 and start_margin >= 0 and end_margin >= 0, lines=tuple(lines))
