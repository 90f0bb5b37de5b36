"""The info lines beside the controls: the gear pair, the speed in rpm, where the errors come from."""
from __future__ import annotations

import math

from ..plain_text import plain

# what the GUI may have changed since the preset, as it names them
_CHANGED = (("torque_Nm", "torque {:g} N m"), ("damping_ratio", "ζ = {:g}"))


def pair_text(case, settings=None, base=None) -> str:
    """The pair's geometry and the preset's description; when the sliders moved off the preset's values, the
    description says so (it quotes the preset's torque, which is no longer the one solved)."""
    p = case.pair
    relief = "with relief" if (p.pinion.relief.is_modified or p.gear.relief.is_modified) else "no relief"
    changed = []
    if settings is not None and base is not None:
        changed = [fmt.format(getattr(settings, key)) for key, fmt in _CHANGED
                   if getattr(settings, key) != getattr(base, key)]
    about = f"preset: {case.description or case.name}"
    if changed:
        about += f" (now changed: {', '.join(changed)})"
    return (f"z = {p.pinion.teeth}/{p.gear.teeth} · m = {p.pinion.module_m * 1e3:g} mm · a = {p.a_m * 1e3:.2f} mm · "
            f"2b = {p.backlash_loa_m * 1e3:.3f} mm · ε = {p.contact_ratio:.3f} · {relief}  \n"
            f"<small>{plain(about, max_chars=400)}</small>")


def rpm_text(result, speed: float) -> str:
    """Pinion rpm and mesh frequency beside the speed slider (they need ω_n, i.e. the solved model)."""
    sc = result.scale
    if sc is None:
        return f"Ω = {speed:.3f} (dimensionless model: no rpm)"
    rpm = sc.pinion_rpm(speed)
    f_mesh = speed * sc.omega_n_rad_s / (2 * math.pi)
    return (f"Ω = {speed:.3f} → pinion **{rpm:,.0f} rpm**, mesh {f_mesh / 1e3:.2f} kHz  \n"
            f"<small>ω_n = {sc.omega_n_rad_s:.4g} rad/s, load F = {result.load:.3f} (× k0·2b)</small>")


def table_locks_text() -> str:
    return "the paper's error table is fixed: tolerance and seed apply to generated errors only"


def error_source_text(case, rms_um: float | None = None) -> str:
    """Where the errors come from, and the rms of the composite error ē of the model solved (µm)."""
    rms = f" Composite error rms **{rms_um:.2f} µm**." if rms_um is not None else ""
    if not case.errors_enabled:
        return "Errors **off** (perfect gears)."
    if case.error_source == "table":
        if not case.error_table:
            return "Errors on, but the preset's error table is empty."
        return (f"Errors: the paper's published table ({len(case.error_table)} mesh harmonics); "
                f"{table_locks_text()}.{rms}")
    tol = " / ".join(f"{t.involute_tolerance_m * 1e6:.1f}" for t in case.tolerance)
    return (f"Errors generated from the K-chart: involute tolerance {tol} µm (pinion / gear), seed {case.seed}."
            f"{rms}")
