"""`python -m solver stiffness PRESET --json OUT [--torque T]`: mesh stiffness and STE from the gear geometry."""
from __future__ import annotations

NAME = "stiffness"
HELP = "mesh stiffness k(theta) and static transmission error from the gear geometry, relief and torque"
DESCRIPTION = (HELP + ". Writes mesh_position (fraction of a mesh cycle), k (N/m), ste (m), k_mean, k_min, k_max, "
               "k_pp (N/m), ste_pp (m), omega_n (rad/s, Eq. 2 with base diameters; omega_n_pitch_convention with "
               "pitch diameters), contact_ratio, harmonics [[k_i N/m, phi_i rad]], iso6336_c_gamma (N/m), "
               "load_share per pair, backside_phase (rad), contact_zones [[u0, u1, pairs on the path]], loaded_pairs, "
               "relief_marks [[u, label]] (docs/engineering.md). --paper-table regenerates docs/stiffness-table.md.")


def add_arguments(p):
    p.add_argument("preset", nargs="?", default=None, metavar="PRESET",
                   help="preset name (python -m solver presets) or a TOML file; default cnh-28-43")
    p.add_argument("--json", metavar="OUT", help="write the result as JSON here")
    p.add_argument("--torque", type=float, metavar="T_NM", help="pinion torque (N m), overrides the preset's")
    p.add_argument("--positions", type=int, help="mesh positions per cycle (default: the preset's, 240)")
    p.add_argument("--harmonics", type=int, help="Fourier harmonics kept (default: the preset's, 6)")
    p.add_argument("--contact", choices=("weber", "hertz"), help="contact law (default: the preset's, weber)")
    p.add_argument("--plane-stress", action="store_true", help="E instead of E/(1-nu^2) (thin faces)")
    p.add_argument("--body-torsion", choices=("coupled", "per_pair"), help="body torsion in series with the "
                   "whole mesh (coupled) or Sainsot's body formula in every pair (per_pair)")
    p.add_argument("--no-corner-contact", action="store_true", help="no tip-corner contact outside the path")
    p.add_argument("--method", choices=("pe", "fe"), default="pe",
                   help="pe: potential-energy compliances (fast, default); fe: finite-element compliance of each whole "
                   "gear (plane strain, bore clamped) with Weber's contact and the same LTCA (solver/gears/fe_stiffness.py)")
    p.add_argument("--fe-divisions", type=int, default=None, metavar="N",
                   help="FE boundary spacing module/N on the loaded teeth (default 12; 6 is coarse, 24 fine)")
    p.add_argument("--fe-table", metavar="MD", nargs="?", const="docs/stiffness-fe-table.md",
                   help="regenerate the PE / FE / paper comparison and the FE mesh convergence (minutes; default "
                   "docs/stiffness-fe-table.md), then exit")
    p.add_argument("--paper-table", metavar="MD", nargs="?", const="docs/stiffness-table.md",
                   help="regenerate the comparison with the paper's figures (default docs/stiffness-table.md)")


def run(args) -> int:
    import dataclasses

    from presets import DEFAULT_PRESET

    from ..case_io import load_case
    from ..validation import InputError
    from ..fileio import write_atomic, write_json
    from .outputs import check_outputs, write_all

    check_outputs([("--paper-table", args.paper_table), ("--json", args.json), ("--fe-table", args.fe_table)])
    if args.fe_table:
        from ..gears.fe_table import fe_table_markdown

        text = fe_table_markdown()
        write_all([("--fe-table", args.fe_table, lambda p: write_atomic(p, text))])
        print(f"wrote {args.fe_table}")
        return 0

    if args.paper_table:
        from ..gears.paper_table import paper_table_markdown

        table = paper_table_markdown()
        if args.json is None:
            write_all([("--paper-table", args.paper_table, lambda p: write_atomic(p, table))])
            print(f"wrote {args.paper_table}")
            return 0
    case = load_case(args.preset or DEFAULT_PRESET)
    changes = {}
    if args.positions is not None:
        changes["positions_per_cycle"] = args.positions
    if args.harmonics is not None:
        changes["n_harmonics"] = args.harmonics
    if args.contact is not None:
        changes["contact"] = args.contact
    if args.plane_stress:
        changes["plane_strain"] = False
    if args.body_torsion is not None:
        changes["body_torsion"] = args.body_torsion
    if args.no_corner_contact:
        changes["corner_contact"] = False
    try:
        opts = dataclasses.replace(case.stiffness_options, **changes)
    except TypeError as err:
        raise InputError("stiffness", str(err)) from None
    case = case.replace(stiffness_options=opts, **({"torque_Nm": args.torque} if args.torque is not None else {}))
    if args.method == "fe":
        import time

        from ..gears.fe_stiffness import FeOptions, fe_mesh_stiffness

        fe = FeOptions(**({"divisions": args.fe_divisions} if args.fe_divisions is not None else {}))
        t0 = time.perf_counter()
        st = fe_mesh_stiffness(case.pair, case.torque_Nm, case.stiffness_options, fe)
        fe_record = {**fe.to_dict(), "seconds": time.perf_counter() - t0}
    else:
        if args.fe_divisions is not None:
            raise InputError("--fe-divisions", "applies only with --method fe")
        st = case.stiffness()
    out = st.to_dict()
    if args.method == "fe":
        out["fe"] = fe_record
    out["preset"] = case.name
    out["geometry"] = case.pair.summary()
    from ..gears.zones import contact_zones, loaded_pairs, relief_marks

    # where one or two pairs are on the path A..E, the pairs actually loaded (corner contact), the relief starts
    out["contact_zones"] = [list(z) for z in contact_zones(case.pair)]
    out["loaded_pairs"] = loaded_pairs(st.load_share).tolist()
    out["relief_marks"] = [list(m) for m in relief_marks(case.pair)]
    write_all([("--paper-table", args.paper_table, lambda p: write_atomic(p, table)),  # None: skipped
               ("--json", args.json, lambda p: write_json(p, out))])
    if args.paper_table:
        print(f"wrote {args.paper_table}")
    print(f"{case.name} [{st.method}]: T = {st.torque_Nm:g} N m, k_mean = {st.k_mean:.4g} N/m (min {st.k_min:.4g}, max "
          f"{st.k_max:.4g}, pp {st.k_pp:.4g}), STE_pp = {st.ste_pp * 1e6:.3g} um, omega_n = {st.omega_n:.4g} rad/s "
          f"(pitch-diameter convention {st.omega_n_pitch:.4g}), eps_alpha = {st.contact_ratio:.4f}, "
          f"psi = {st.backside_phase:.4f} rad, ISO 6336 c_gamma_alpha*b = {st.iso6336_c_gamma:.4g} N/m")
    print_iso_warnings(st.iso6336_warnings)
    return 0


def print_iso_warnings(warnings) -> None:
    """Each condition of ISO 6336-1 method B's stiffness formula the pair violates, on stderr."""
    import sys

    for w in warnings:
        print(f"warning: ISO 6336-1 method B c_gamma_alpha outside its validity: {w}", file=sys.stderr)
