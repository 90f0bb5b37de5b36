"""The long-forcing-period path (solver/hunting.py) against the general one it replaces for the full error spectrum.

The reference file holds the general path's (SolverOptions(long_period="poincare"), the solver before the change)
200-speed forward sweep of cnh-28-43 with the full spectrum of errors seed 0; the small models below compare both
paths in the same run.
"""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from solver.model import Model
from solver.options import SolverOptions, pack
from solver.simulate import simulate
from solver.sweep import sweep
from solver.validation import InputError

REFERENCE = Path(__file__).parent / "data" / "full_spectrum_cnh-28-43_seed0.json"
POINCARE = SolverOptions(long_period="poincare")


def _many_harmonic_model(ne=64, count=80, seed=5, zeta=0.02):
    """An error with a forcing period of ne mesh cycles and `count` harmonics (the fast path's domain)."""
    rng = np.random.default_rng(seed)
    amp = 0.006 * rng.random(count) / (1.0 + np.arange(count) / ne)
    err = tuple((float(a), float(g)) for a, g in zip(amp, 2 * np.pi * rng.random(count)))
    return Model(damping_ratio=zeta, load=0.12, stiffness=((0.12, 0.4), (0.04, 1.3)), error=err,
                 error_period_mesh_cycles=ne, backside_phase=0.9)


def _full_spectrum_model():
    from solver.case_io import load_case
    from solver.manufacturing.generate import generate_errors

    case = load_case("cnh-28-43")
    es = generate_errors(case.pair, case.tolerance, 0)
    full, n_e = es.model_error(full_spectrum=True)
    return case.replace(errors_enabled=False).to_model().replace(error=full, error_period_mesh_cycles=n_e)


def test_error_interpolation_matches_the_harmonic_sums():
    """ē, ē', ē'' off the grid from the node table agree with the sums over every harmonic to ~1e-9."""
    from solver.coefficients import error_interp
    from solver.integrator import base_for

    model = _many_harmonic_model()
    speed, n = 1.3, 40
    packed = pack(model, speed, n, SolverOptions())
    et = base_for(model, n, packed)[5]
    period = 2 * np.pi * model.error_period_mesh_cycles / speed
    t = np.random.default_rng(1).random(300) * period
    got = np.array([error_interp(float(x), speed, model.error_period_mesh_cycles, et) for x in t])
    for k in range(3):
        want = model.error_value(t, speed, derivative=k)
        assert np.max(np.abs(got[:, k] - want)) < 1e-8 * np.abs(want).max()


def test_coarse_tables_equal_the_full_ones():
    """prepare_long's coarse maps and offsets are prepare_from's: drive contact's tabulated, the other regimes'
    from their factors on demand (the same bits as the table); its on-demand sub-step offsets to round-off."""
    from solver.hunting import prepare_long
    from solver.integrator import base_for
    from solver.rk4 import prepare_from, sub_offset
    from solver.switching import coarse_offset

    model = _many_harmonic_model()
    speed, n = 0.9, 40
    packed = pack(model, speed, n, SolverOptions())
    par, ipar = packed[0], packed[1]
    kd, kb, g2, g0, g1, et = base_for(model, n, packed)
    A0, B0, E0 = prepare_from(par, ipar, kd, kb, g2, g0, g1, speed ** 2, speed)
    nf = n * model.error_period_mesh_cycles
    m = int(ipar[2])
    G = base_for(model, n, packed, step_samples=True)[2]
    # the node rows: interpolated within each step they give the samples in time order (2m a step) to round-off
    from solver.coefficients import _quintic_basis, node_second_derivative
    assert G.shape == (3 * (nf + 1),)
    for k in (0, 7, nf - 1):
        for j in range(2 * m + 1):
            got = node_second_derivative(G, nf + 1, k, *_quintic_basis(j / (2 * m)))
            assert abs(got - g2[2 * m * k + j]) <= 1e-14 * np.abs(g2).max()
    A1, B1, E1, W, F = prepare_long(par, ipar, kd, kb, G, g0, g1, speed ** 2, speed)
    assert np.array_equal(A0[:, n:], A1[:, n:]) and np.array_equal(E0, E1)
    assert np.allclose(A0[:, :n], A1[:, :n], rtol=0, atol=1e-13)
    assert B1.shape == (3, nf, 2)
    scale = np.abs(B0[:, :nf]).max()
    assert np.max(np.abs(B0[2, :nf] - B1[2])) < 1e-13 * scale
    for r in range(3):
        on_demand = np.array([coarse_offset(r, kf, F, G, n, nf, speed ** 2) for kf in range(nf)])
        assert np.max(np.abs(B0[r, :nf] - on_demand)) < 1e-13 * scale
    assert np.array_equal(on_demand, B1[2])  # the same products in the same order
    lz = (W, G, kd, kb, et, F)
    for rr in range(3):
        for kf in (0, 1, n + 3, nf - 1):
            for i in range(int(ipar[2])):
                got, want = sub_offset(rr, kf, i, B1, lz, par, ipar), sub_offset(rr, kf, i, B0, lz, par, ipar)
                assert np.allclose(got, want, rtol=0, atol=1e-14 * scale)


def test_fast_path_matches_the_general_one_on_a_small_model():
    """Same sweep by both paths: maxima within 1e-8, both periodic with the forcing period; fewer transient
    periods on the fast path."""
    model = _many_harmonic_model()
    speeds = np.linspace(0.6, 1.8, 7)
    fast = sweep(model, speeds, "forward")
    ref = sweep(model, speeds, "forward", options=POINCARE)
    assert list(fast.status) == list(ref.status) == ["periodic"] * speeds.size
    assert np.array_equal(fast.period, ref.period)
    assert np.max(np.abs(fast.max - ref.max) / np.abs(ref.max)) < 1e-8
    assert np.all(fast.transient_periods <= ref.transient_periods)
    a, b = simulate(model, 1.1), simulate(model, 1.1, options=POINCARE)
    assert a.status == b.status == "periodic" and a.period == b.period == 64
    assert abs(a.max - b.max) < 1e-8 * abs(b.max) and abs(a.poincare_x[0] - b.poincare_x[0]) < 1e-8
    assert a.record_periods == 64 and a.x.size == 64 * a.steps_per_period


def test_full_spectrum_sweep_matches_the_reference():
    """cnh-28-43, errors seed 0, all 4096 lines: the 200-speed forward sweep against the general path's result
    (median relative difference of max x̄ ≤ 1e-6, every periodic speed ≤ 1e-4; the first Poincaré point too)."""
    ref = json.loads(REFERENCE.read_text())
    w = sweep(_full_spectrum_model(), np.array(ref["speed"]), "forward")
    rmax = np.array(ref["max"])
    rel = np.abs(w.max - rmax) / np.abs(rmax)
    assert np.median(rel) <= 1e-6
    periodic = (np.array(ref["status"]) == "periodic") & (w.status == "periodic")
    assert periodic.sum() >= 0.9 * rmax.size
    assert np.all(rel[periodic] <= 1e-4)
    x0 = np.array(ref["poincare_x0"])
    assert np.all(np.abs(w.poincare[periodic, 0] - x0[periodic]) <= 1e-4 * np.abs(x0[periodic]))


def test_full_spectrum_simulation_from_rest_matches_the_reference():
    ref = json.loads(REFERENCE.read_text())["simulate"]
    model = _full_spectrum_model()
    for speed, want in ref.items():
        r = simulate(model, float(speed))
        assert r.status == want["status"] and r.period == want["period"]
        assert math.isclose(r.max, want["max"], rel_tol=1e-6) and math.isclose(r.min, want["min"], rel_tol=1e-6)
        assert math.isclose(r.poincare_x[0], want["px0"], rel_tol=1e-6)


def test_weak_damping_uses_newton_and_still_agrees():
    """ζ small: one forcing period does not damp the transient; Newton's step on the period map closes the orbit
    (status periodic, a stable fixed point) at the general path's answer."""
    model = _many_harmonic_model(zeta=0.0005)
    a = simulate(model, 0.7)
    b = simulate(model, 0.7, options=POINCARE)
    assert a.status == "periodic" and b.status == "periodic"
    assert abs(a.max - b.max) < 1e-6 * abs(b.max)
    assert a.transient_periods < b.transient_periods


def test_bad_long_period_option():
    with pytest.raises(InputError, match="long_period"):
        SolverOptions(long_period="fast")


def test_cli_runs_generated_errors_with_the_full_spectrum_unless_told(tmp_path):
    """`simulate` on a preset with generated errors: the hunting-cycle spectrum by default (period 1204 mesh
    periods for 28/43), the mesh harmonics with --mesh-harmonics-only (the paper's reduction: period 1)."""
    from solver.cli import main

    root = Path(__file__).resolve().parents[1]
    text = (root / "presets" / "cnh-28-43.toml").read_text()
    assert 'source = "table"' in text
    preset = tmp_path / "generated.toml"
    preset.write_text(text.replace('source = "table"', 'source = "generated"', 1))
    out = {}
    for name, extra in (("full", []), ("mesh", ["--mesh-harmonics-only"])):
        path = tmp_path / f"{name}.json"
        assert main(["simulate", str(preset), "--speed", "1.0", "--json", str(path)] + extra) == 0
        out[name] = json.loads(path.read_text())
    assert out["full"]["period"] == 1204 and out["mesh"]["period"] == 1
    assert out["full"]["max"] > out["mesh"]["max"]


def test_lead_in_shortens_the_transient_and_keeps_the_phase():
    """From rest the first record follows a lead-in of fewer than N_e mesh periods (the response is the general
    path's); the record still starts at forcing phase 0, so ē along the record is the model's ē(τ); a given
    initial state is kept at phase 0 (no lead-in: whole forcing periods of transient). N_e = 512: the lead-in
    (≈ 240 mesh periods here) is shorter than a forcing period."""
    model = _many_harmonic_model(ne=512)
    ne = model.error_period_mesh_cycles
    a, ref = simulate(model, 1.1), simulate(model, 1.1, options=POINCARE)
    assert 0 < a.transient_periods < ne and a.status == "periodic"
    assert abs(a.max - ref.max) < 1e-8 * abs(ref.max)
    assert np.max(np.abs(a.error - model.error_value(a.tau, 1.1))) < 1e-9 * np.abs(a.error).max()
    b = simulate(model, 1.1, initial_state=tuple(ref.final_state))
    assert b.transient_periods % ne == 0 and abs(b.max - ref.max) < 1e-8 * abs(ref.max)


def test_record_periods_is_honoured_on_the_long_period_path():
    """options.record_periods rounds up to whole forcing periods; the periodic record repeats itself and its
    statistics are the one-period record's."""
    model = _many_harmonic_model()
    ne = model.error_period_mesh_cycles
    one = simulate(model, 1.1)
    long = simulate(model, 1.1, options=SolverOptions(record_periods=2 * ne + 3))
    assert long.record_periods == 3 * ne and long.x.size == 3 * ne * long.steps_per_period
    assert long.poincare_x.size == 3 * ne
    assert np.allclose(long.poincare_x[:ne], long.poincare_x[2 * ne:], rtol=0, atol=1e-9)
    assert math.isclose(long.max, one.max, rel_tol=1e-9) and math.isclose(long.rms, one.rms, rel_tol=1e-9)
    assert np.allclose(long.contact_fraction, one.contact_fraction, atol=1e-9)


def test_case_error_spectrum_field_round_trips_and_decides_the_default():
    """errors.spectrum in a case: validated by name, written only when set, read back; to_model() follows it
    (unset: the mesh harmonics), and the command line's model loader defaults to the whole spectrum."""
    from solver.case import Case
    from solver.case_io import load_case
    from solver.model_source import load_model

    case = load_case("cnh-28-43").replace(error_source="generated")
    assert case.error_spectrum is None and case.to_model().error_period_mesh_cycles == 1
    full = case.replace(error_spectrum="full")
    assert full.to_model().error_period_mesh_cycles == 1204
    assert full.to_model(full_spectrum=False).error_period_mesh_cycles == 1
    again = Case.from_dict(full.to_dict())
    assert again == full and "spectrum" not in case.to_dict()["errors"]
    with pytest.raises(InputError, match="errors.spectrum"):
        case.replace(error_spectrum="sidebands")
    d = case.to_dict()
    d["errors"]["spectrum"] = 3
    with pytest.raises(InputError, match="errors.spectrum"):
        Case.from_dict(d)
    assert case.full_spectrum(True) and not case.replace(error_spectrum="mesh").full_spectrum(True)
    assert load_model("cnh-28-43", full_spectrum=None).error_period_mesh_cycles == 1  # tabulated errors: no effect


def test_error_rate_of_a_record_is_the_harmonic_sum():
    """The dynamic factor's ē' along a long-forcing-period record (the solver's table, one lookup a sample) is
    the model's harmonic sum on the record's τ, after a lead-in too."""
    from solver.analysis.dynamic_factor import _error_rate

    model = _many_harmonic_model(ne=512)
    resp = simulate(model, 1.1)
    assert resp.transient_periods % 512 != 0  # the record followed a lead-in
    want = model.error_value(np.asarray(resp.tau), 1.1, derivative=1)
    assert np.max(np.abs(_error_rate(model, resp) - want)) < 1e-9 * np.abs(want).max()


def test_without_errors_repeats_every_mesh_period():
    """Perfect teeth force nothing over the hunting cycle: the reference runs of the dashboard ('no errors') get
    N_e = 1, so their periods are mesh periods (they came out as 64 here, and took the general path's 3 cycles)."""
    model = _many_harmonic_model().without_errors()
    assert model.error == () and model.error_period_mesh_cycles == 1
    assert simulate(model, 1.1).period == 1


def test_backward_sweep_joined_to_the_forward_one_agrees_with_an_independent_one():
    """cnh-28-43 with the full spectrum: a backward sweep joined to the forward sweep (sweep's join) gives the
    independent backward sweep's statuses and maxima (≤ 1e-9 at every speed periodic in both) with shorter
    transients where it joins; where the two directions differ (hysteresis) it keeps its own branch."""
    model = _full_spectrum_model()
    speeds = np.linspace(0.5, 2.0, 60)
    fwd = sweep(model, speeds, "forward")
    alone = sweep(model, speeds, "backward")
    joined = sweep(model, speeds, "backward", join=fwd)
    assert list(joined.status) == list(alone.status)
    periodic = (alone.status == "periodic")
    assert periodic.sum() >= 50
    rel = np.abs(joined.max - alone.max) / np.abs(alone.max)
    assert np.all(rel[periodic] <= 1e-9)
    took = joined.transient_periods < alone.transient_periods
    assert took.sum() >= 0.8 * speeds.size  # most speeds joined the forward orbit
    # a joined speed holds the forward record exactly; a speed of a hysteresis loop its own
    f_at = {s: i for i, s in enumerate(fwd.speed)}
    branch = [np.abs(alone.max[i] - fwd.max[f_at[s]]) > 1e-6 * abs(alone.max[i]) for i, s in enumerate(alone.speed)]
    for i, s in enumerate(joined.speed):
        if took[i]:
            assert joined.max[i] == fwd.max[f_at[s]] and not branch[i]
        if branch[i]:
            assert not took[i] and rel[i] <= 1e-9


def test_join_must_be_the_other_direction_over_the_same_speeds():
    model = _many_harmonic_model()
    speeds = np.linspace(0.6, 1.8, 5)
    fwd = sweep(model, speeds, "forward")
    with pytest.raises(InputError, match="join"):
        sweep(model, speeds, "forward", join=fwd)
    with pytest.raises(InputError, match="join"):
        sweep(model, speeds[:4], "backward", join=fwd)
    joined, alone = sweep(model, speeds, "backward", join=fwd), sweep(model, speeds, "backward")
    assert list(joined.status) == list(alone.status) and np.array_equal(joined.max, alone.max)
