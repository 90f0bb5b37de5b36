"""Dynamic mesh force and K_v (solver/analysis/dynamic_factor.py) against closed forms; physical units."""
import math

import numpy as np
import pytest

from solver.analysis.dynamic_factor import dynamic_factor, mesh_force, mesh_force_N, static_force_N
from solver.case_io import load_case
from solver.model import Model
from solver.simulate import simulate
from solver import units


def _linear_amplitude(e, zeta, speed):
    """Steady amplitude A of w'' + 2ζw' + w = E Ω² cos Ωτ (w = z − 1/2 − F; the error enters as −ē'')."""
    return e * speed**2 / math.hypot(1.0 - speed**2, 2.0 * zeta * speed)


@pytest.mark.parametrize("speed,load", [(0.8, 1.0), (1.0, 2.0), (1.3, 1.0)])
def test_kv_matches_the_linear_oscillator(speed, load):
    # κ = 1 and F > A: the flanks never separate, Eq. (1) is the linear oscillator. The mesh force
    # κ g(z) + 2ζ z' = F + w + 2ζ w' has amplitude A·sqrt(1 + (2ζΩ)²) (w and w' are in quadrature), so
    # K_v = 1 + A sqrt(1 + (2ζΩ)²)/F with damping counted and 1 + A/F for the elastic force alone.
    e, zeta = 0.1, 0.05
    model = Model(damping_ratio=zeta, load=load, error=((e, 0.3),))
    resp = simulate(model, speed)
    assert resp.status == "periodic" and resp.contact_fraction[1] == 0.0 and resp.contact_fraction[2] == 0.0
    a = _linear_amplitude(e, zeta, speed)
    assert a < load  # the premise: no contact loss
    kv = dynamic_factor(model, resp)
    assert kv.k_v == pytest.approx(1.0 + a * math.hypot(1.0, 2.0 * zeta * speed) / load, rel=2e-5)
    assert dynamic_factor(model, resp, damping="none").k_v == pytest.approx(1.0 + a / load, rel=2e-5)
    # in permanent contact "in_contact" and "always" are the same force
    assert dynamic_factor(model, resp, damping="always").k_v == pytest.approx(kv.k_v, rel=1e-12)
    assert kv.coast_peak == 0.0
    assert kv.min_force == pytest.approx(1.0 - a * math.hypot(1.0, 2.0 * zeta * speed) / load, rel=1e-3)


def test_mean_force_is_the_static_force_with_contact_loss():
    # Over a periodic orbit x̄'' has zero mean, so Eq. (1) gives mean(κ g + 2ζ z') = F exactly, whatever the
    # stiffness variation and the impacts. Case: the paper's pair with its Table 3 errors near resonance.
    case = load_case("cnh-28-43")
    model = case.to_model()
    resp = simulate(model, 1.0)
    assert resp.status == "periodic"
    f = mesh_force(model, resp, damping="always")
    assert np.mean(f) == pytest.approx(model.load, rel=2e-3)
    force = mesh_force_N(model, resp, static_force_N(case), damping="always")
    assert np.mean(force) == pytest.approx(case.torque_Nm / case.pair.pinion.base_radius_m, rel=2e-3)
    kv = dynamic_factor(model, resp, static_force_N=static_force_N(case))
    assert kv.k_v > 1.0 and kv.max_force_N == pytest.approx(kv.k_v * static_force_N(case))
    # in free flight the default counts no force
    free = np.abs(resp.z) <= 0.5
    if free.any():
        assert np.all(mesh_force(model, resp)[free] == 0.0)


def test_units_round_trip_and_match_the_scale():
    case = load_case("cnh-28-43")
    scale = case.to_model().scale
    speeds = np.array([0.5, 1.0, 2.0])
    rpm = units.pinion_rpm(speeds, scale)
    assert rpm[1] == pytest.approx(scale.pinion_rpm(1.0))
    # Ω = 1: mesh frequency = ω_n/2π; pinion speed = mesh frequency / Z1
    assert units.mesh_frequency_hz(1.0, scale) == pytest.approx(scale.omega_n_rad_s / (2 * math.pi))
    assert rpm[1] == pytest.approx(60 * scale.omega_n_rad_s / (2 * math.pi) / 28)
    assert units.gear_rpm(1.0, scale, 43) == pytest.approx(rpm[1] * 28 / 43)
    assert np.allclose(units.speed_from_pinion_rpm(rpm, scale), speeds)
    assert np.allclose(units.speed_from_mesh_frequency_hz(units.mesh_frequency_hz(speeds, scale), scale), speeds)
    assert units.dte_um(1.0, scale) == pytest.approx(case.pair.backlash_loa_m * 1e6)
    assert units.dte_bar_from_um(units.dte_um(0.7, scale), scale) == pytest.approx(0.7)
    assert units.time_s(scale.omega_n_rad_s, scale) == pytest.approx(1.0)
    from solver.validation import InputError
    with pytest.raises(InputError, match="scale"):
        units.pinion_rpm(1.0, None)


def test_cli_dynamic_factor(tmp_path, capsys):
    import json

    from solver.cli import main

    out = tmp_path / "kv.json"
    assert main(["dynamic-factor", "cnh-28-43", "--grade", "5", "--from", "0.9", "--to", "1.1", "--points", "3",
                 "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert [r["speed"] for r in data["rows"]] == pytest.approx([0.9, 1.0, 1.1])
    row = data["rows"][1]
    assert row["iso"]["resonance_ratio"] == pytest.approx(1.0) and row["iso"]["range"] == "main resonance"
    assert row["max_force_N"] == pytest.approx(row["k_v"] * data["static_force_N"])
    assert row["max_dte_um"] == pytest.approx(row["max_x"] * load_case("cnh-28-43").pair.backlash_loa_m * 1e6)
    assert "K_v ISO" in capsys.readouterr().out
    assert main(["dynamic-factor", "cnh-28-43", "--grade", "14", "--points", "2"]) == 2
