"""Fingerprints of what the program computes, to show a refactoring changed no number (bit-identical).

For every bundled preset and tests/data/core_case.toml: the model's coefficients, the mesh stiffness (physical
presets), one generated error set (physical presets, seed 7), a forward and a backward sweep of 40 speeds over
0.5 <= Ω <= 2, the period map with its tangent at three speeds and `simulate` at three speeds. Each item is the
sha256 of its arrays' bytes (np.ascontiguousarray(a).tobytes(), strings as UTF-8), one line per item, then the
sha256 of all the lines. Compare two runs with `diff`.

Run: .venv/bin/python benchmarks/result_hashes.py [--json OUT]
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))

SPEEDS = np.linspace(0.5, 2.0, 40)
MAP_SPEEDS = (0.8, 1.2, 1.7)
SIM_SPEEDS = (0.9, 1.3, 1.8)
EXTRA_CASES = {"core_case": ROOT / "tests" / "data" / "core_case.toml"}


def digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        if isinstance(a, str):
            h.update(a.encode("utf-8"))
        else:
            arr = np.asarray(a)
            h.update(str(arr.dtype).encode() + str(arr.shape).encode())
            h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def sources():
    """(name, spec for the model loader, physical Case or None)."""
    from presets import preset_names
    from solver.case_io import load_case

    for name in preset_names():
        yield name, name, load_case(name)
    for name, path in EXTRA_CASES.items():
        yield name, str(path), None


def items():
    from solver.integrator import period_map
    from solver.manufacturing.generate import generate_errors
    from solver.model_source import load_model
    from solver.simulate import simulate
    from solver.sweep import sweep

    for name, spec, case in sources():
        model = load_model(spec)
        yield f"{name} model", digest(np.array(model.stiffness, float), np.array(model.error, float),
                                      np.array([model.damping_ratio, model.load, model.backside_phase,
                                                model.error_period_mesh_cycles], float))
        if case is not None:
            st = case.stiffness()
            yield f"{name} stiffness", digest(st.mesh_position, st.k, st.ste, st.load_share, st.pair_position_m,
                                              st.coast_k, np.array(st.harmonics, float),
                                              np.array([st.force_N, st.backside_phase, st.omega_n,
                                                        st.omega_n_pitch, st.contact_ratio], float))
            if case.tolerance is not None:
                es = generate_errors(case.pair, case.tolerance, 7)
                yield f"{name} errors seed 7", digest(np.array(es.harmonics, float), es.composite_m,
                                                      np.array([es.rms_m, es.hunting_cycles], float))
        for direction in ("forward", "backward"):
            r = sweep(model, SPEEDS, direction)
            yield f"{name} sweep {direction}", digest(r.speed, r.max, r.min, r.rms, r.poincare, r.poincare_dx,
                                                      r.period, r.contact_fraction, r.transient_periods,
                                                      "|".join(r.status.tolist()), r.final_state,
                                                      r.steps_per_period)
        for s in MAP_SPEEDS:
            state, jac = period_map(model, s, (model.static_equilibrium(), 0.0), n_periods=3)
            yield f"{name} period_map {s}", digest(state, jac)
        for s in SIM_SPEEDS:
            r = simulate(model, s)
            yield f"{name} simulate {s}", digest(r.tau, r.x, r.dx, r.z, r.error, r.contact, r.contact_fraction,
                                                 r.poincare_x, r.poincare_dx, r.spectrum_frequency,
                                                 r.spectrum_amplitude, r.final_state,
                                                 np.array([r.max, r.min, r.rms, r.period or 0,
                                                           r.transient_periods], float), r.status)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", metavar="OUT", help="also write {item: sha256, 'total': sha256} here")
    args = ap.parse_args(argv)
    out = {}
    for label, h in items():
        out[label] = h
        print(f"{h}  {label}", flush=True)
    total = hashlib.sha256("\n".join(f"{h}  {k}" for k, h in out.items()).encode()).hexdigest()
    print(f"{total}  TOTAL ({len(out)} items)")
    if args.json:
        Path(args.json).write_text(json.dumps({**out, "total": total}, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
