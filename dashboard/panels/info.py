"""The info lines beside the controls: the gear pair, the speed in rpm, where the errors come from."""
from __future__ import annotations

import math

from .status import _md_escape


def pair_text(case) -> str:
    p = case.pair
    relief = "with relief" if (p.pinion.relief.is_modified or p.gear.relief.is_modified) else "no relief"
    return (f"z = {p.pinion.teeth}/{p.gear.teeth} · m = {p.pinion.module_m * 1e3:g} mm · a = {p.a_m * 1e3:.2f} mm · "
            f"2b = {p.backlash_loa_m * 1e3:.3f} mm · ε = {p.contact_ratio:.3f} · {relief}  \n"
            f"<small>{_md_escape(case.description or case.name)}</small>")


def rpm_text(result, speed: float) -> str:
    """Pinion rpm and mesh frequency beside the speed slider (they need ω_n, i.e. the solved model)."""
    sc = result.scale
    if sc is None:
        return f"Ω = {speed:.3f} (dimensionless model: no rpm)"
    rpm = sc.pinion_rpm(speed)
    f_mesh = speed * sc.omega_n_rad_s / (2 * math.pi)
    return (f"Ω = {speed:.3f} → pinion **{rpm:,.0f} rpm**, mesh {f_mesh / 1e3:.2f} kHz  \n"
            f"<small>ω_n = {sc.omega_n_rad_s:.4g} rad/s, load F = {result.load:.3f} (× k0·2b)</small>")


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
