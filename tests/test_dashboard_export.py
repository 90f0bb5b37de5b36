"""Settings ↔ Case, and the exports: the setting TOML reopens exactly (seed included), CSV/JSON/HTML are sound."""
import json
import math

import numpy as np
import pytest

from dashboard.params import BY_KEY, as_whole
from dashboard.settings import Settings, case_from_settings, iso_tolerance_um, matching_grade, settings_from_case
from dashboard.export import (data_json, figures_html, point_csv, read_dashboard_comments, setting_toml,
                              sweeps_csv)
from dashboard.jobs import PointRequest, SweepRequest, point, sweep
from solver.validation import InputError


@pytest.fixture(scope="module")
def base():
    from solver.case_io import load_case

    return load_case("cnh-28-43")


def test_unchanged_settings_give_the_preset_case(base):
    s = settings_from_case(base, "cnh-28-43", 1.0)
    assert case_from_settings(base, s) == base


def test_gui_changes_map_to_case_fields(base):
    s = settings_from_case(base, "cnh-28-43", 1.0)
    c = case_from_settings(base, s.replace(torque_Nm=200.0, damping_ratio=0.05, smoothing=True))
    assert (c.torque_Nm, c.damping_ratio, c.error_source) == (200.0, 0.05, "table")
    assert c.smoothing_alpha_per_m == 1e8
    # the error source is an explicit choice: a seed or a tolerance alone no longer swaps the paper's table
    assert case_from_settings(base, s.replace(seed=42)).error_source == "table"
    gen = s.replace(error_source="generated from tolerance (seed)")
    c = case_from_settings(base, gen.replace(seed=42))
    assert c.seed == 42 and c.error_source == "generated"
    c = case_from_settings(base, gen.replace(tolerance_um=(12.0, 13.0)))
    assert [t.involute_tolerance_m for t in c.tolerance] == pytest.approx([12e-6, 13e-6])
    assert c.tolerance[0].relief_tolerance_m == base.tolerance[0].relief_tolerance_m
    assert c.error_source == "generated"


def test_preset_without_tolerance_gets_grade_5_when_errors_switched_on():
    from solver.case_io import load_case

    kb = load_case("kahraman-blankenship-50-50")
    s = settings_from_case(kb, "kb", 1.0)
    assert s.tolerance_um == iso_tolerance_um(kb.pair, 5) and not s.errors_enabled
    assert case_from_settings(kb, s) == kb
    c = case_from_settings(kb, s.replace(errors_enabled=True))
    assert c.errors_enabled and c.error_source == "generated" and c.tolerance is not None
    assert len(c.to_model().error) > 0


def test_iso_grade_tolerance(base):
    assert iso_tolerance_um(base.pair, 5)[0] == 8.0  # Table 1: the pinion's 8 µm is grade 5 (reading notes)
    assert matching_grade(base.pair, iso_tolerance_um(base.pair, 7)).endswith("grade 7")
    assert matching_grade(base.pair, (3.3, 4.4)) == "custom"


@pytest.mark.parametrize("bad", [dict(torque_Nm=-5.0), dict(torque_Nm=float("nan")), dict(torque_Nm=1e9),
                                 dict(damping_ratio=-0.1), dict(speed=0.0), dict(sweep_points=10**9),
                                 dict(sweep_start=2.0, sweep_stop=1.0), dict(tolerance_um=(0.0, 8.0)),
                                 dict(sweep_direction="sideways"), dict(seed=-1)])
def test_bad_gui_values_name_the_field(base, bad):
    s = settings_from_case(base, "cnh-28-43", 1.0).replace(**bad)
    with pytest.raises(InputError) as err:
        s.validated()
    assert str(err.value).split()[0] in ("Torque", "Damping", "Speed", "Sweep", "Involute", "Seed")


def test_as_whole():
    assert as_whole("Seed", 7.0) == 7
    for v in (float("nan"), 2.5, None, "x"):
        with pytest.raises(InputError):
            as_whole("Seed", v)


def test_setting_toml_reopens_exactly(base, tmp_path):
    from solver.case_io import load_case
    from solver.model_source import load_model

    s = settings_from_case(base, "cnh-28-43", 1.234).replace(seed=987654321, sweep_points=77,
                                                              sweep_direction="backward", torque_Nm=321.0,
                                                              error_source="generated from tolerance (seed)")
    case = case_from_settings(base, s)
    path = tmp_path / "mine.toml"
    path.write_text(setting_toml(case, s))
    again = load_case(path)
    assert again == case and again.seed == 987654321 and again.error_source == "generated"
    view = read_dashboard_comments(path.read_text())
    assert view == {"speed": 1.234, "sweep_start": s.sweep_start, "sweep_stop": s.sweep_stop, "sweep_points": 77,
                    "sweep_direction": "backward", "sweep_reference": True, "start_from": "rest"}
    assert load_model(str(path)) == case.to_model()  # what `python -m solver ... FILE` builds


def test_data_exports(base, tmp_path):
    s = settings_from_case(base, "cnh-28-43", 1.1)
    res = point(PointRequest(base, 1.1))
    csv = point_csv(res.response).splitlines()
    assert csv[1].startswith("tau,") and len(csv) == 2 + len(res.response.tau)
    row = csv[2].split(",")
    assert float(row[2]) == res.response.x[0] and int(row[6]) == res.response.contact[0]
    bundle = sweep(SweepRequest(base, 0.8, 1.4, 6, "forward", False), None)
    scsv = sweeps_csv(bundle.runs).splitlines()
    assert len(scsv) == 1 + 6 and scsv[1].startswith("forward,0,")
    d = json.loads(data_json(setting_toml(base, s), res, bundle.runs))
    assert d["point"]["speed"] == pytest.approx(1.1) and len(d["sweeps"]) == 1
    assert "[operating]" in d["setting_toml"]
    from dashboard import figures as F

    html = figures_html([("Time", F.time_history(res.response)), ("none", None)])
    assert html.startswith("<!DOCTYPE html>") and html.count("<h2>") == 1 and len(html) > 3_000_000  # plotly.js inline


def test_every_iso_grade_fits_the_tolerance_slider(base):
    from dashboard.settings import ISO_GRADES

    for g in ISO_GRADES:
        for v in iso_tolerance_um(base.pair, g):
            assert BY_KEY["tolerance_um"].to_track(v) == v  # the slider can show it exactly (no silent rounding)
