"""`python -m solver presets`: list the bundled presets, one line each."""
from __future__ import annotations

NAME = "presets"
HELP = "list the bundled physical presets (the paper's gear pairs), one line each"
DESCRIPTION = HELP + ". Any of them (or a TOML file in the same schema, presets/README.md) is a MODEL for the " \
                     "other commands."


def add_arguments(p):
    p.add_argument("--paths", action="store_true", help="print each preset's file path too")


def run(args) -> int:
    from presets import DEFAULT_PRESET, preset_names, preset_path

    from ..case import physical_summary
    from ..case_io import load_case

    for name in preset_names():
        case = load_case(name)
        s = physical_summary(case)
        mark = " (default)" if name == DEFAULT_PRESET else ""
        line = (f"{name}{mark}: {s['teeth'][0]}/{s['teeth'][1]} teeth, m = {s['module_mm']:g} mm, "
                f"{s['torque_Nm']:g} N m, {s['relief']}, {s['errors']}, eps_alpha = {s['contact_ratio']:.3f}, "
                f"2b = {s['backlash_m'] * 1e3:.3f} mm, zeta = {s['damping_ratio']:g}")
        if args.paths:
            line += f"  [{preset_path(name)}]"
        print(line)
    return 0
