"""Small pieces of a dashboard session that need no viser: the case library, the status line, info texts."""
from __future__ import annotations

import math
import threading
from pathlib import Path

from solver.validation import InputError

from .controls import case_from_settings
from .plain_text import plain


class CaseLibrary:
    """The bundled presets plus files given on the command line (label → path), loaded once and kept."""

    def __init__(self, extra: dict[str, str] | None = None):
        from presets.loader import preset_names

        self._extra = dict(extra or {})
        self._names = list(self._extra) + [n for n in preset_names() if n not in self._extra]
        self._cache: dict[str, object] = {}
        self._lock = threading.Lock()

    def names(self) -> list[str]:
        return list(self._names)

    def load(self, name: str):
        """The Case of a preset name or file label (InputError if unknown or invalid)."""
        from presets.loader import load_case

        with self._lock:
            if name in self._cache:
                return self._cache[name]
        if name not in self._names:
            raise InputError("Preset", f"unknown preset {name!r} (known: {', '.join(self._names)})")
        case = load_case(self._extra.get(name, name))
        with self._lock:
            self._cache[name] = case
        return case

    @staticmethod
    def label_for_file(path: str) -> str:
        return f"file: {Path(path).name}"


def case_for(base, settings):
    """The Case the GUI describes (validated by Case.replace; InputError otherwise)."""
    return case_from_settings(base, settings)


class StatusLine:
    """What is computing, the last solve time, warnings and errors: one markdown block, thread-safe."""

    # "input_error": a value the dashboard refused. It stays until the settings actually change (a request that
    # re-runs the same settings, e.g. Apply after a refused value snapped back, must not hide why it was refused).
    # "error": what the solver or the server reported; the next request clears it.
    ORDER = ("point", "sweep", "warning", "sweep_warning", "input_error", "error", "ready", "presenter")

    def __init__(self):
        self._parts: dict[str, str] = {k: "" for k in self.ORDER}
        self._lock = threading.Lock()

    def set(self, **parts: str) -> None:
        with self._lock:
            for k, v in parts.items():
                self._parts[k] = v

    def get(self, key: str) -> str:
        return self._parts.get(key, "")

    def render(self) -> str:
        with self._lock:
            p = dict(self._parts)
        lines = []
        head = " · ".join(x for x in (p["point"], p["sweep"]) if x) or "starting the solver…"
        lines.append(f"**Status:** {head}")
        for key, sign in (("warning", "⚠"), ("sweep_warning", "⚠"), ("input_error", "⛔"), ("error", "⛔")):
            if p[key]:
                lines.append(f"{sign} {plain(p[key])}")
        if p["ready"]:
            lines.append(f"<small>{p['ready']}</small>")
        if p["presenter"]:  # who controls the shared state (issue 7)
            lines.append(f"<small>{plain(p['presenter'])}</small>")
        return "  \n".join(lines)

    @staticmethod
    def error_source_text(case) -> str:
        if not case.errors_enabled:
            return "Errors **off** (perfect gears)."
        if case.error_source == "table":
            if not case.error_table:
                return "Errors on, but the preset's error table is empty."
            return (f"Errors: the preset's published table ({len(case.error_table)} mesh harmonics). Changing "
                    f"the tolerance or the seed switches to errors generated from them.")
        tol = " / ".join(f"{t.involute_tolerance_m * 1e6:.1f}" for t in case.tolerance)
        return f"Errors generated from the K-chart: involute tolerance {tol} µm (pinion / gear), seed {case.seed}."


def pair_text(case) -> str:
    p = case.pair
    relief = "with relief" if (p.pinion.relief.is_modified or p.gear.relief.is_modified) else "no relief"
    return (f"z = {p.pinion.teeth}/{p.gear.teeth} · m = {p.pinion.module_m * 1e3:g} mm · a = {p.a_m * 1e3:.2f} mm · "
            f"2b = {p.backlash_loa_m * 1e3:.3f} mm · ε = {p.contact_ratio:.3f} · {relief}  \n"
            f"<small>{plain(case.description or case.name, max_chars=400)}</small>")


def rpm_text(result, speed: float) -> str:
    """Pinion rpm and mesh frequency beside the speed slider (they need ω_n, i.e. the solved model)."""
    sc = result.scale
    if sc is None:
        return f"Ω = {speed:.3f} (dimensionless model: no rpm)"
    rpm = sc.pinion_rpm(speed)
    f_mesh = speed * sc.omega_n_rad_s / (2 * math.pi)
    return (f"Ω = {speed:.3f} → pinion **{rpm:,.0f} rpm**, mesh {f_mesh / 1e3:.2f} kHz  \n"
            f"<small>ω_n = {sc.omega_n_rad_s:.4g} rad/s, load F = {result.load:.3f} (× k0·2b)</small>")
