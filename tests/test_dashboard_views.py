"""The point-solve views tell the truth: contact on z̄ = x̄ − ē, a smooth orbit, an honest spectrum axis, the
point solve on the diagrams and coexisting orbits named."""
import numpy as np
import pytest

from dashboard import attractors, contact_view as CV, figures as F, overlays
from dashboard.case_library import CaseLibrary
from dashboard.figures.base import path_spans
from dashboard.jobs import PointRequest, SweepRequest, point, sweep


@pytest.fixture(scope="module")
def case():
    return CaseLibrary().load("cnh-28-43")  # the default preset (470 N m, the paper's error table)


@pytest.fixture(scope="module")
def at_1(case):
    return point(PointRequest(case, 1.0)).response  # period 1, contact lost about a third of the time


def _shown(resp, cycles=30.0):
    t = F.mesh_cycles(resp)
    keep = t >= t[-1] - cycles
    return t[keep], keep


def test_the_time_history_plots_z_and_shades_contact_loss_as_the_solver_counts_it(at_1):
    fig = F.time_history(at_1)
    assert fig.data[0]["name"].startswith("z̄")
    t, keep = _shown(at_1)
    z = np.asarray(at_1.z)[keep]
    assert np.asarray(fig.data[0]["y"], float).min() == pytest.approx(z.min(), rel=1e-6)
    lost = [s for s in fig.layout["shapes"] if s.get("name") == "contact lost"]
    assert len(lost) == 1, "the contact-loss intervals are shaded, as one shape"
    spans = path_spans(lost[0]["path"])
    shaded = sum(b - a for a, b in spans) / (t[-1] - t[0])
    assert shaded == pytest.approx(at_1.contact_fraction[1], abs=0.005)
    # the edges sit where z̄ crosses ½ (contact is decided on z̄, not on x̄)
    for a, b in spans[:5]:
        for edge in (a, b):
            if t[0] < edge < t[-1]:
                assert np.interp(edge, t, z) == pytest.approx(0.5, abs=2e-3)
    # ē thin and solid (not dashes); x̄ only on request; the strip under the plot
    e = next(tr for tr in fig.data if tr["name"].startswith("ē"))
    assert "dash" not in e["line"] and e["line"]["width"] < 1
    assert not any(tr["name"].startswith("x̄") for tr in fig.data)
    assert any(tr["name"].startswith("x̄") for tr in F.time_history(at_1, show_x=True).data)
    assert fig.layout["yaxis2"]["domain"][1] < fig.layout["yaxis"]["domain"][0]
    fig.to_plotly()


def test_the_readout_names_contact_loss_backside_and_period(at_1):
    assert CV.readout(at_1, F.period_text(at_1)).startswith(
        "contact lost 32 % of the time · no backside impact · period 1T")


def test_backside_intervals_are_found_on_z_below_minus_half():
    t = np.linspace(0.0, 1.0, 101)
    z = np.cos(2 * np.pi * t)  # drive above ½, free between, back below −½
    c = np.where(z >= 0.5, 1, np.where(z <= -0.5, -1, 0))
    back = CV.intervals(t, z, c, CV.BACK)
    assert len(back) == 1 and back[0][0] == pytest.approx(1 / 3, abs=1e-3) and back[0][1] == pytest.approx(2 / 3, abs=1e-3)
    free = CV.intervals(t, z, c, CV.FREE)
    assert CV.fraction(free, 0, 1) == pytest.approx(1 / 3, abs=2e-3)


def test_the_phase_portrait_is_smooth_and_its_period_is_not_over_the_orbit(at_1):
    fig = F.phase_portrait(at_1)
    x = np.asarray(fig.data[0]["x"], float)
    per_cycle = len(x) / int(at_1.period)
    assert per_cycle >= 150, f"{per_cycle:.0f} points a cycle: faceted"
    # the interpolated curve goes through the solver's samples
    t, keep = _shown(at_1, 1.0)
    assert np.min(np.abs(x[:, None] - np.asarray(at_1.x)[keep][None, :10]), axis=0).max() < 1e-5
    assert not fig.layout["annotations"] and "period 1T" in fig.layout["title"]["text"]


def test_hover_values_carry_units(at_1):
    for fig in (F.time_history(at_1), F.phase_portrait(at_1), F.spectrum(at_1)):
        for tr in fig.data:
            assert "× 2b" in tr["hovertemplate"] or "contact" in tr["hovertemplate"]
            assert "%{y:." in tr["hovertemplate"] or "contact" in tr["hovertemplate"]
    for fig in (F.time_history(at_1), F.spectrum(at_1)):
        assert "_" not in fig.layout["xaxis"]["title"]["text"]  # the modal dropped the underscores


def test_the_spectrum_has_no_artificial_floor(at_1):
    fig = F.spectrum(at_1)
    a = np.asarray(fig.data[0]["y"], float)
    peak = a.max()
    assert not np.any(np.isclose(a, peak * 1e-7, rtol=1e-3)), "values clamped to a floor"
    lo, hi = fig.layout["yaxis"]["range"]
    assert hi - lo == pytest.approx(F.SPECTRUM_DECADES + 0.3) and "not a noise floor" in fig.layout["annotations"][0]["text"]


def test_from_rest_and_from_the_branches_at_1_7_are_different_orbits(case):
    runs = sweep(SweepRequest(case, 1.2, 2.2, 41, "both", False), None).runs
    rest = point(PointRequest(case, 1.7)).response
    assert rest.period == 2
    note = attractors.comparison(rest, runs, attractors.REST)
    assert "another attractor than the swept branches" in note
    init, where = attractors.start_state(runs, attractors.FORWARD, 1.7)
    fwd = point(PointRequest(case, 1.7, init)).response
    assert init is not None and "forward branch" in where
    assert fwd.period == 1 and fwd.max < rest.max - 0.1
    assert attractors.comparison(fwd, runs, attractors.FORWARD) == ""  # the same orbit as the backward branch
    # the point solve on the diagrams at its speed
    af = overlays.point_on_amplitude(F.amplitude_frequency(runs, current_speed=1.7), rest, "rest")
    star = af.data[-1]
    assert star["marker"]["symbol"] == "star" and np.allclose(np.asarray(star["x"], float), 1.7)
    assert np.allclose(np.asarray(star["y"], float), [rest.max, rest.min], atol=1e-6)
    assert af.layout["yaxis"]["range"][1] >= rest.max
    bif = overlays.point_on_bifurcation(F.bifurcation(runs, current_speed=1.7), rest, "rest")
    assert len(np.unique(np.round(np.asarray(bif.data[-1]["y"], float), 4))) == 2  # period 2: two points
    af.to_plotly(), bif.to_plotly()


def test_identical_branches_stay_both_visible(case):
    runs = sweep(SweepRequest(case.replace(errors_enabled=False), 0.8, 1.2, 8, "both", False), None).runs
    af = overlays.separate_branches(F.amplitude_frequency(runs))
    colours = [tr["line"]["color"] for tr in af.data]
    assert colours.index(F.FORWARD) > max(i for i, c in enumerate(colours) if c == F.BACKWARD)  # forward on top
    back = [tr for tr in af.data if tr["line"]["color"] == F.BACKWARD]
    assert all(tr["line"]["width"] > 2 * 1.5 for tr in back)
