"""Exact checks: the linear time-invariant case against its closed form, convergence at RK4's order through
crossings, and the tanh smoothing (Eq. 6) approaching the exact dead zone as α grows."""
import numpy as np
import pytest

from core_oracle import Oracle
from solver.integrator import period_map
from solver.model import Model
from solver.options import SolverOptions
from solver.simulate import simulate

ERR = ((0.02, 0.4), (0.01, 1.3), (0.004, 2.0))


def lti_closed_form(model, speed, tau):
    """Steady state of z'' + 2ζz' + (z − 1/2) = F − ē'' (drive contact throughout): x̄ = z + ē, and x̄'."""
    zeta = model.damping_ratio
    x = np.full_like(tau, 0.5 + model.load)
    dx = np.zeros_like(tau)
    for j, (a, g) in enumerate(model.error, start=1):
        w = j * speed
        # particular solution of z'' + 2ζz' + z = a w² cos(wτ − γ): z = Re(H a w² e^{i(wτ−γ)}), plus ē itself
        amp = (a * w * w / (1.0 - w * w + 2j * zeta * w) + a) * np.exp(1j * (w * tau - g))
        x += amp.real
        dx += (1j * w * amp).real
    return x, dx


@pytest.mark.parametrize("speed", [0.4, 0.97, 1.6])
def test_lti_closed_form(speed):
    model = Model(damping_ratio=0.05, load=3.0, error=ERR)  # F ≫ forcing: never leaves the drive contact
    res = simulate(model, speed)
    x, dx = lti_closed_form(model, speed, res.tau)
    assert res.status == "periodic" and res.period == 1
    assert np.allclose(res.contact_fraction, [1.0, 0.0, 0.0])
    scale = np.abs(x - x.mean()).max()
    assert np.max(np.abs(res.x - x)) < 3e-6 * scale  # of the oscillation amplitude (x̄ itself is ≈ 3.5)
    assert np.max(np.abs(res.dx - dx)) < 3e-6 * np.abs(dx).max()
    fine = np.linspace(0.0, 2 * np.pi / speed, 20001)
    xf, _ = lti_closed_form(model, speed, fine)
    assert abs(res.max - xf.max()) < 3e-6 * scale
    assert abs(res.min - xf.min()) < 3e-6 * scale
    assert abs(res.rms - np.sqrt(np.mean(xf[:-1] ** 2))) < 1e-7
    # spectrum: each harmonic's amplitude at its bin (frequency j × mesh)
    for j in (1, 2, 3):
        k = int(np.argmin(np.abs(res.spectrum_frequency - j)))
        a, g = ERR[j - 1]
        w = j * speed
        exact = abs(a * w * w / (1.0 - w * w + 2j * 0.05 * w) + a)
        assert abs(res.spectrum_amplitude[k] - exact) < 3e-6 * scale


def test_convergence_order_through_crossings():
    """Error of the 3-period map (with contact loss: crossings of z = 1/2) falls as h^4."""
    model = Model(damping_ratio=0.02, load=0.125, stiffness=((0.15, 0.0), (0.05, 0.5), (0.02, 1.0)),
                  error=((0.0688, 0.935), (0.0187, 1.99)))
    speed, y0 = 1.3, np.array([0.9, -0.4])
    o = Oracle(model, speed)
    ref = o.flow(y0, 0.0, 3 * o.T)
    steps = [48, 96, 192, 384]
    errs = []
    for n in steps:
        opts = SolverOptions(steps_per_period=n, substeps=1, min_steps_per_period=4)
        got, _ = period_map(model, speed, y0, 3, with_jacobian=False, options=opts)
        errs.append(np.max(np.abs(got - ref)))
    slopes = -np.diff(np.log(errs)) / np.diff(np.log(steps))
    print("errors", errs, "slopes", slopes)
    assert np.all(slopes[:2] > 3.6) and np.all(slopes[:2] < 4.6)
    assert errs[-1] < 1e-8


def test_jacobian_is_the_tangent():
    model = Model(damping_ratio=0.02, load=0.125, stiffness=((0.15, 0.0),), error=((0.0688, 0.935),),
                  backside_phase=0.5)
    y0 = np.array([0.7, 0.3])
    s, jac = period_map(model, 1.1, y0, 2)
    eps = 1e-6
    fd = np.column_stack([(period_map(model, 1.1, y0 + eps * e, 2, False)[0]
                           - period_map(model, 1.1, y0 - eps * e, 2, False)[0]) / (2 * eps) for e in np.eye(2)])
    assert np.max(np.abs(jac - fd)) < 1e-6
    s2, _ = period_map(model, 1.1, period_map(model, 1.1, y0, 1)[0], 1)
    assert np.allclose(s, s2, rtol=0, atol=1e-13)


def test_tanh_smoothing_approaches_exact():
    model = Model(damping_ratio=0.02, load=0.125, stiffness=((0.15, 0.0), (0.05, 0.5)),
                  error=((0.0688, 0.935), (0.0187, 1.99)))
    speed = 1.2
    exact = simulate(model, speed)
    assert exact.contact_fraction[1] > 0.05  # the kink is visited
    diffs = []
    for alpha in (10.0, 100.0, 1000.0):
        res = simulate(model.replace(smoothing=alpha), speed)
        assert res.period == exact.period
        diffs.append(abs(res.max - exact.max))
    print("|max(alpha) - max(exact)|", diffs)
    assert diffs[0] > diffs[1] > diffs[2]
    assert diffs[2] < 2e-3 * exact.max


def test_fft_base_tables_match_recurrences():
    """Many harmonics (an error over several mesh cycles) take the inverse-FFT path: same tables as recurrences."""
    from solver.integrator import FFT_HARMONICS, base_for
    from solver.options import pack
    from solver.rk4 import base_tables

    rng = np.random.default_rng(3)
    err = tuple((float(a), float(g)) for a, g in zip(0.01 * rng.random(FFT_HARMONICS + 8), 6 * rng.random(40)))
    model = Model(damping_ratio=0.02, load=0.2, stiffness=((0.1, 0.3), (0.05, 1.0)), error=err,
                  error_period_mesh_cycles=5, backside_phase=0.7)
    packed = pack(model, 1.1, 40, SolverOptions())
    kd, kb, g2, g0, g1, _ = base_for(model, 40, packed)
    rec = base_tables(*packed)  # at Ω = 1.1: ē'' = Ω² g2, ē' = Ω g1
    for a, b in zip((kd, kb, 1.1 ** 2 * g2, g0, 1.1 * g1), rec):
        assert a.shape == b.shape
        assert np.max(np.abs(a - b)) < 1e-12 * max(1.0, np.abs(b).max())


def test_base_table_cache_is_bounded_in_bytes(monkeypatch):
    """base_for keeps the newest models' tables within BASE_CACHE_BYTES (a Monte Carlo makes a model a
    realisation; a full hunting-cycle spectrum's tables are ~15 MB)."""
    from solver import integrator
    from solver.options import pack

    monkeypatch.setattr(integrator, "_BASE", {})
    monkeypatch.setattr(integrator, "BASE_CACHE_BYTES", 700_000)  # ~210 kB a model here
    rng = np.random.default_rng(5)
    for k in range(6):
        err = tuple((float(a), float(g)) for a, g in zip(0.01 * rng.random(40), 6 * rng.random(40)))
        model = Model(damping_ratio=0.02, load=0.2, stiffness=((0.1, 0.3),), error=err, error_period_mesh_cycles=5)
        packed = pack(model, 1.0, 400, SolverOptions())
        newest = integrator.base_for(model, 400, packed)
        held = sum(a.nbytes for t in integrator._BASE.values() for a in t)
        assert held <= 700_000 and integrator._BASE[(model, 400, int(packed[1][2]), False)] is newest
    assert 1 < len(integrator._BASE) < 6
