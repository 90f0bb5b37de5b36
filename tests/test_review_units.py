"""The pure parts of the design review: the gear form's round trip through the loader, the field mapping of the
loader's messages, the units conversion of a figure (against solver/units.py), key numbers and their difference."""
import math

import numpy as np
import pytest

from dashboard import units_view
from dashboard.baseline import Snapshot, Variants, comparison_rows, difference_pct
from dashboard.figures.base import Fig, path_spans, scale_path
from dashboard.gear_data import BY_KEY, case_from_form, form_key_of, form_values, geometry_checks
from presets import preset_names
from solver import units
from solver.case_io import load_case
from solver.validation import InputError


@pytest.mark.parametrize("name", preset_names())
def test_form_values_go_back_to_the_same_case(name):
    case = load_case(name)
    assert case_from_form(case, form_values(case)) == case
    assert geometry_checks(case.pair).ok


def test_one_field_changes_one_schema_value_in_si():
    case = load_case("cnh-28-43")
    v = form_values(case) | {"gear.face_width_m": 18.5, "module_m": 3.0}
    out = case_from_form(case, v)
    assert out.pair.gear.face_width_m == pytest.approx(0.0185) and out.pair.pinion.face_width_m == 0.02
    v = form_values(case) | {"pair.backlash_m": 250.0}  # typed backlash: the pair now holds it
    out = case_from_form(case, v)
    assert out.pair.centre_distance_m is None and out.pair.backlash_loa_m == pytest.approx(250e-6, rel=1e-6)


@pytest.mark.parametrize("key, value, field", [
    ("pinion.teeth", 40, "pinion.tip_diameter_m"),
    ("module_m", 300.0, "pinion.module_m"),
    ("pinion.teeth", 28.5, "pinion.teeth"),
    ("gear.relief.tip_start_roll_deg", 80.0, "gear.relief.tip_start_roll_deg"),
    ("pair.centre_distance_m", 50.0, "pair.centre_distance_m"),
    ("pinion.face_width_m", float("nan"), "pinion.face_width_m"),
])
def test_refusals_name_a_field_the_form_shows(key, value, field):
    case = load_case("cnh-28-43")
    with pytest.raises(InputError) as err:
        case_from_form(case, form_values(case) | {key: value})
    assert err.value.field == field and form_key_of(err.value.field) in BY_KEY


def test_units_conversion_matches_solver_units_and_leaves_other_axes():
    from dashboard.jobs import PointRequest, point

    scale = point(PointRequest(load_case("cnh-28-43"), 1.0)).scale
    fig = Fig()
    fig.add_trace({"type": "scatter", "x": np.array([0.5, 1.0, 2.0]), "y": np.array([0.4, 0.6, 1.2])})
    fig.add_trace({"type": "scatter", "x": [0.5, 1.0], "y": [0.1, 0.9], "yaxis": "y2"})
    fig.line(1.0, axis="x")
    fig.band(-0.5, 0.5)
    fig.update_layout(yaxis=dict(range=[0.0, 1.5]), yaxis2=dict(range=[0, 1]))
    out = units_view.to_physical("af", fig, scale, 1.0)
    np.testing.assert_allclose(out.data[0]["x"], units.pinion_rpm([0.5, 1.0, 2.0], scale))
    np.testing.assert_allclose(out.data[0]["y"], units.dte_um([0.4, 0.6, 1.2], scale))
    assert out.data[1]["y"] == [0.1, 0.9]  # the probability axis stays
    np.testing.assert_allclose(out.data[1]["x"], units.pinion_rpm([0.5, 1.0], scale))
    assert out.layout["shapes"][0]["x0"] == pytest.approx(float(units.pinion_rpm(1.0, scale)))
    assert out.layout["shapes"][1]["y1"] == pytest.approx(float(units.dte_um(0.5, scale)))
    assert out.layout["yaxis2"]["range"] == [0, 1]
    assert fig.data[0]["x"][1] == 1.0  # the raw figure is untouched (the baseline keeps it)
    t = units_view.to_physical("time", fig, scale, 1.3)
    f_m = float(units.mesh_frequency_hz(1.3, scale))
    np.testing.assert_allclose(t.data[0]["x"], np.array([0.5, 1.0, 2.0]) * 1e3 / f_m)
    assert units_view.to_physical("af", fig, None, 1.0) is fig  # a dimensionless model: as it is


def test_shaded_spans_convert_on_the_time_axis_only():
    """The time history's contact spans are one path shape (x in mesh cycles, y over the paper): in ms, its x
    scales and its paper y stays."""
    from dashboard.jobs import PointRequest, point

    scale = point(PointRequest(load_case("cnh-28-43"), 1.0)).scale
    fig = Fig().spans([(1.0, 1.25), (2.5, 3.0e-5 + 3.0)], color="#abcdef", name="contact lost")
    assert path_spans(fig.layout["shapes"][0]["path"]) == [(1.0, 1.25), (2.5, 3.00003)]
    out = units_view.to_physical("time", fig, scale, 1.3)
    ms = 1e3 / float(units.mesh_frequency_hz(1.3, scale))
    np.testing.assert_allclose(path_spans(out.layout["shapes"][0]["path"]), [(ms, 1.25 * ms), (2.5 * ms, 3.00003 * ms)])
    assert scale_path("M1.0,0L2.0,0L2.0,1L1.0,1Z", 10.0) == "M10.0,0.0L20.0,0.0L20.0,1.0L10.0,1.0Z"
    assert Fig().spans([], color="#abcdef", name="none").layout["shapes"] == []


def test_ghost_and_names_are_inert_text():
    fig, ghost = Fig(), Fig()
    fig.add_trace({"type": "scatter", "x": [1, 2], "y": [1, 2], "name": "max"})
    ghost.add_trace({"type": "scatter", "x": [1, 2], "y": [2, 3], "name": "max", "fill": "tonexty"})
    out = units_view.add_ghost(fig, ghost, legend="baseline: <img src=x onerror=alert(1)> · now: a&b")
    names = [tr["name"] for tr in out.data]
    assert names == ["baseline: ‹img src=x onerror=alert(1)›", "now: a＆b", "max"]
    assert "fill" not in out.data[0] and len(fig.data) == 1


def test_a_legend_in_columns_names_both_under_the_title():
    """The speed diagrams' legend has two columns: the long names go under the title (one line each, cut to fit),
    never into the next column; the ghost keeps a short entry."""
    fig, ghost = Fig(), Fig()
    fig.add_trace({"type": "scatter", "x": [1, 2], "y": [1, 2], "name": "forward (max, min)"})
    ghost.add_trace({"type": "scatter", "x": [1, 2], "y": [2, 3], "name": "forward (max, min)"})
    fig.update_layout(title=dict(text="Amplitude–frequency"), legend=dict(entrywidth=0.46, entrywidthmode="fraction"))
    long_now = "now: cnh-28-43, tip relief 4/18 µm, 470 N m (edited in the browser) and a very long tail <b>"
    out = units_view.add_ghost(fig, ghost, legend=f"baseline: cnh-28-43 <i> · {long_now}")
    assert [tr["name"] for tr in out.data] == ["baseline (grey dots)", "forward (max, min)"]
    assert out.layout["title"]["text"] == "Amplitude–frequency"
    assert out.layout["legend"]["title"]["side"] == "top"
    base, now = out.layout["legend"]["title"]["text"].split("<br>")
    assert base == "baseline: cnh-28-43 ‹i›"
    assert now.startswith("now: cnh-28-43, tip relief 4/18 µm") and now.endswith("…")
    assert len(now) == units_view.TITLE_LINE_CHARS and "<b>" not in now


def test_key_numbers_difference_and_variants_bound():
    assert difference_pct(200.0, 210.0) == pytest.approx(5.0)
    assert math.isnan(difference_pct(0.0, 1.0)) and math.isnan(difference_pct(float("nan"), 1.0))
    v = Variants()
    for i in range(9):
        v.add(Snapshot("same", None, None, None, None, None, None))
    assert len(v.names()) == 6 and v.names()[-1] == "same (9)"
    empty = Snapshot("x", None, None, None, None, None, None)
    rows = comparison_rows(None, empty)
    assert all(r[1] == "—" and r[3] == "—" for r in rows)
