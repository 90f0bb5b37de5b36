"""The dashboard with the whole error spectrum: the "Error spectrum" choice, the point solve over the hunting cycle,
the named sidebands and the sweep's chaos analysis without iterating periodic speeds."""
import math

import numpy as np
import pytest

from dashboard.chaos import chaos_badge, classify
from dashboard.figures import point as figures_point
from dashboard.figures.sidebands import shaft_orders, sideband_peaks, sideband_text
from dashboard.jobs import PointRequest, model_of, point
from dashboard.params import ERROR_SPECTRA
from dashboard.settings import case_from_settings, settings_from_case
from solver.case_io import load_case
from solver.sweep import sweep


@pytest.fixture(scope="module")
def generated():
    return load_case("cnh-28-43").replace(error_source="generated")


def test_error_spectrum_choice_round_trips(generated):
    """A case that does not say gets the dashboard's default, the whole spectrum; choosing the mesh harmonics
    writes it into the case, and the case reads back as the same choice."""
    s = settings_from_case(generated, "cnh-28-43", 1.0)
    assert s.error_spectrum == ERROR_SPECTRA["full"]
    assert case_from_settings(generated, s) == generated
    mesh = case_from_settings(generated, s.replace(error_spectrum=ERROR_SPECTRA["mesh"]))
    assert mesh.error_spectrum == "mesh"
    assert settings_from_case(mesh, "cnh-28-43", 1.0).error_spectrum == ERROR_SPECTRA["mesh"]
    assert model_of(generated)[0].error_period_mesh_cycles == 1204  # lcm(28, 43)
    assert model_of(mesh)[0].error_period_mesh_cycles == 1
    table = load_case("cnh-28-43")  # the paper's table: no spectrum to choose
    assert model_of(table)[0].error_period_mesh_cycles == 1


def test_point_over_the_hunting_cycle_names_its_sidebands(generated):
    res = point(PointRequest(generated, 1.0, None))
    resp = res.response
    assert resp.status == "periodic" and resp.period == 1204
    assert chaos_badge(res) == "regular: periodic over the hunting cycle (1204 T)"
    peaks = sideband_peaks(resp.spectrum_frequency, resp.spectrum_amplitude, 28, 43)
    assert len(peaks) == 6
    for f, a, text in peaks:  # every name gives back the line's frequency
        k, j, l = shaft_orders(f, 28, 43)
        assert abs(k + j / 28 + l / 43 - f) < 0.25 / 1204 and (j or l) and text == sideband_text(k, j, l)
    fig = figures_point.spectrum(resp, teeth=(28, 43))
    texts = [ann["text"] for ann in fig.layout["annotations"]]
    assert peaks[0][2] in texts and "pinion, gear rotation" in fig.layout["xaxis"]["title"]["text"]
    assert not any("f<sub>p</sub>" in ann.get("text", "")
                   for ann in figures_point.spectrum(resp).layout.get("annotations", []))


def test_sideband_names():
    assert shaft_orders(1 - 7 / 43, 28, 43) == (1, 0, -7)
    assert shaft_orders(2 + 3 / 28, 28, 43) == (2, 3, 0)
    assert shaft_orders(1 + 1 / 28 - 1 / 43, 28, 43) == (1, 1, -1)
    assert shaft_orders(0.5, 28, 43) is None  # 14 pinion orders: past MAX_ORDER, left unnamed
    assert sideband_text(1, 0, -7) == "f<sub>m</sub> − 7f<sub>g</sub>"
    assert sideband_text(2, 3, 1) == "2f<sub>m</sub> + 3f<sub>p</sub> + f<sub>g</sub>"
    assert sideband_text(0, -1, 0) == "−f<sub>p</sub>"
    f = np.linspace(0, 2, 2409)
    a = np.full_like(f, 1e-6)
    a[np.argmin(abs(f - 1))] = 1.0  # the mesh harmonic: not a sideband
    a[np.argmin(abs(f - (1 + 2 / 28)))] = 0.1
    assert [t for _, _, t in sideband_peaks(f, a, 28, 43)] == ["f<sub>m</sub> + 2f<sub>p</sub>"]


def test_periodic_speeds_of_the_hunting_cycle_are_not_iterated(generated):
    """The chaos analysis would iterate 10 hunting cycles a speed; a periodic speed is regular without it."""
    model = model_of(generated)[0]
    res = sweep(model, np.linspace(0.8, 1.2, 4), "forward")
    assert list(res.status) == ["periodic"] * 4
    cl = classify(model, res)
    assert not cl.chaotic.any() and np.isnan(cl.lyapunov).all()
    mesh = model_of(generated.replace(error_spectrum="mesh"))[0]
    cm = classify(mesh, sweep(mesh, np.linspace(0.8, 1.2, 4), "forward"))
    assert np.isfinite(cm.lyapunov).all() and all(v < 0 for v in cm.lyapunov)  # the short period: iterated
    assert not math.isnan(cm.lyapunov[0])
