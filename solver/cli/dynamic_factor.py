"""`python -m solver dynamic-factor PRESET --grade Q`: spurdyn's K_v over speed beside ISO 6336-1 method B."""
from __future__ import annotations

NAME = "dynamic-factor"
HELP = "dynamic factor K_v = max dynamic mesh force / static force over speed, with ISO 6336-1:2006 method B"
DESCRIPTION = (HELP + ". Physical presets only. Each row: speed (Omega, pinion rpm, mesh Hz), spurdyn's K_v from "
               "Eq. (1) (forward branch), the peak mesh force (N), the peak DTE (um) and ISO's K_v with its range. "
               "Inputs ISO needs that spurdyn cannot supply: the ISO 1328-1:1995 accuracy grade (--grade, required; "
               "gives f_pb and f_f_alpha), the running-in class and sigma_Hlim (docs/engineering.md).")


def add_arguments(p):
    p.add_argument("preset", metavar="PRESET", help="preset name or physical TOML file")
    p.add_argument("--grade", type=int, required=True, help="ISO 1328-1:1995 accuracy grade (0-12) for f_pb, f_fa")
    p.add_argument("--from", dest="lo", type=float, default=0.5, help="lowest Omega (default 0.5)")
    p.add_argument("--to", dest="hi", type=float, default=2.0, help="highest Omega (default 2.0)")
    p.add_argument("--points", type=int, default=31, help="speeds (default 31)")
    p.add_argument("--torque", type=float, metavar="NM", help="pinion torque (N m), overrides the preset's")
    p.add_argument("--errors", choices=("on", "off"), default="on", help="'off' drops the manufacturing errors")
    p.add_argument("--damping-force", choices=("in_contact", "always", "none"), default="in_contact",
                   help="which damping force counts in the mesh force (default in_contact)")
    p.add_argument("--iso-stiffness", choices=("spurdyn", "iso"), default="spurdyn",
                   help="c_gamma for ISO: spurdyn's k_mean/b (default) or the standard's own")
    p.add_argument("--running-in", choices=("case_hardened", "through_hardened"), default="case_hardened")
    p.add_argument("--sigma-hlim", type=float, default=1500.0, help="sigma_Hlim (MPa) for C_ay / running-in")
    p.add_argument("--json", metavar="OUT", help="write the rows as JSON")


def run(args) -> int:
    import numpy as np

    from ..analysis.dynamic_factor import dynamic_factor_curve, static_force_N
    from ..analysis.iso6336_case import inputs_from_case, iso_kv_at_speed
    from ..case_io import load_case
    from ..fileio import write_json
    from ..units import dte_um, mesh_frequency_hz, pinion_rpm
    from ..validation import InputError, in_range, integer

    integer("--points", args.points, lo=1, hi=10_000)
    in_range("--from", args.lo, lo=0.0, lo_open=True)
    in_range("--to", args.hi, lo=args.lo)
    case = load_case(args.preset)
    if args.torque is not None:
        case = case.replace(torque_Nm=args.torque)
    if args.errors == "off":
        case = case.replace(errors_enabled=False)
    model = case.to_model()
    if model.scale is None:
        raise InputError("preset", "needs a physical case (gear data): a dimensionless model has no static force")
    f_static = static_force_N(case)
    inp = inputs_from_case(case, accuracy_grade=args.grade, stiffness=args.iso_stiffness, running_in=args.running_in,
                           sigma_h_lim_MPa=args.sigma_hlim)
    if args.iso_stiffness == "iso":
        from ..gears.stiffness import iso6336_validity
        from .stiffness import print_iso_warnings

        print_iso_warnings(iso6336_validity(case.pair))
    speeds = np.linspace(args.lo, args.hi, args.points)
    curve = dynamic_factor_curve(model, speeds, damping=args.damping_force, static_force_N=f_static)
    rows = []
    print(f"{case.name}: T = {case.torque_Nm:g} N m, static force {f_static:.1f} N, ISO n_E1 = "
          f"{inp.resonance_rpm:.0f} rpm, grade {args.grade} (f_pb {inp.f_pb_um:g} um, f_fa {inp.f_f_alpha_um:g} um, "
          f"C_a {inp.tip_relief_um:.3g} um)")
    print("   Omega    rpm      f_m Hz   K_v     F_max N  DTE_max um  K_v ISO  ISO range")
    for s, kv in zip(speeds, curve):
        iso = iso_kv_at_speed(inp, s, model.scale)
        rows.append({"speed": float(s), "pinion_rpm": float(pinion_rpm(s, model.scale)),
                     "mesh_frequency_hz": float(mesh_frequency_hz(s, model.scale)), **kv.to_dict(),
                     "max_dte_um": float(dte_um(kv.max_x, model.scale)),
                     "iso": iso.to_dict()})
        print(f"  {s:6.3f} {rows[-1]['pinion_rpm']:8.0f} {rows[-1]['mesh_frequency_hz']:9.1f} {kv.k_v:7.3f} "
              f"{kv.max_force_N:9.0f} {rows[-1]['max_dte_um']:10.2f} {iso.k_v:8.3f}  {iso.range}")
    if args.json:
        write_json(args.json, {"preset": case.name, "static_force_N": f_static, "iso_inputs": inp.__dict__,
                               "rows": rows})
    return 0
