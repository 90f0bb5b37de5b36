"""Presets: every bundled file loads, round-trips exactly, and the loader rejects bad files with named fields."""
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from presets import DEFAULT_PRESET, preset_names
from solver.case import Case
from solver.case_io import case_from_toml_text, load_case
from solver.model_source import load_model
from solver.validation import InputError

ROOT = Path(__file__).resolve().parents[1]
NAMES = ["cnh-28-43", "cnh-28-43-unmodified", "cnh-28-43-low-torque", "kahraman-blankenship-50-50"]


def test_the_four_paper_presets_exist():
    assert set(NAMES) <= set(preset_names())
    assert preset_names()[0] == DEFAULT_PRESET == "cnh-28-43"


@pytest.mark.parametrize("name", NAMES)
def test_round_trip_is_exact(name):
    case = load_case(name)
    text = case.to_toml()
    again = case_from_toml_text(text)
    assert again == case
    assert again.to_toml() == text
    assert again.seed == case.seed and again.error_table == case.error_table


def test_round_trip_keeps_changes(tmp_path):
    case = load_case("cnh-28-43").replace(seed=123456789, torque_Nm=321.5, error_source="generated",
                                          smoothing_alpha_per_m=1e8, backside_phase_rad=1.5942)
    path = tmp_path / "exported.toml"
    path.write_text(case.to_toml())
    assert load_case(str(path)) == case


def test_preset_contents():
    c = load_case("cnh-28-43")
    assert c.torque_Nm == 470.0 and c.damping_ratio == 0.01 and c.error_source == "table"
    assert c.error_table == ((6.88e-2, 0.935), (1.87e-2, 1.99), (1.75e-2, 2.52), (1.60e-2, 2.88))
    assert c.tolerance[0].involute_tolerance_m == 8e-6 and c.tolerance[1].relief_tolerance_m == 20e-6
    assert c.pair.pinion.relief.is_modified and c.pair.gear.relief.tip_magnitude_m == 18e-6
    low = load_case("cnh-28-43-low-torque")
    assert low.torque_Nm == 100.0 and low.error_table[3] == (1.38e-2, 2.97)
    assert not load_case("cnh-28-43-unmodified").pair.pinion.relief.is_modified
    kb = load_case("kahraman-blankenship-50-50")
    assert kb.torque_Nm == 340.0 and not kb.errors_enabled and kb.pair.pinion.teeth == 50


def test_to_model_bridge():
    case = load_case("cnh-28-43")
    st, model = case.stiffness(), case.to_model()
    two_b = case.pair.backlash_loa_m
    # Eq. (3) with T_g2 = T_g1 d2/d1 reduces to the tooth force T/r_b1; F = T_g/(k0 2b)
    assert model.load == pytest.approx(470.0 / case.pair.pinion.base_radius_m / (st.k_mean * two_b), rel=1e-12)
    assert model.stiffness[0][0] == pytest.approx(st.harmonics[0][0] / st.k_mean, rel=1e-12)
    assert len(model.stiffness) == 6 and model.error == case.error_table
    assert model.backside_phase == pytest.approx(st.backside_phase)
    assert model.scale.omega_n_rad_s == pytest.approx(st.omega_n) and model.scale.backlash_m == two_b
    assert load_case("kahraman-blankenship-50-50").to_model().error == ()
    # the shared entry point of the CLI uses it, with overrides
    m2 = load_model("cnh-28-43", torque_Nm=200.0, errors=False)
    assert m2.error == () and m2.load < model.load


def test_generated_errors_are_reproducible():
    case = load_case("cnh-28-43").replace(error_source="generated", seed=7)
    a, b = case.to_model(), case.replace(seed=7).to_model()
    assert a.error == b.error and len(a.error) == case.n_error_harmonics
    assert case.replace(seed=8).to_model().error != a.error


def _edit(text, old, new):
    assert old in text
    return text.replace(old, new, 1)


@pytest.fixture
def cnh_text():
    return (ROOT / "presets" / "cnh-28-43.toml").read_text()


def _load(tmp_path, text):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return load_case(str(path)), path


@pytest.mark.parametrize("old,new,pattern", [
    ("teeth = 28", "teeth = 28\ncolour = \"red\"", r"bad.toml: pinion.colour is not a known field"),
    ("teeth = 28", "teeth = \"28\"", r"bad.toml: pinion.teeth must be an integer, got '28'"),
    ("module_m = 0.003", "module_m = 3.0", r"bad.toml: pinion.module_m must be <= 0.1 m, got 3 m"),
    ("tip_magnitude_m = 16.0e-6", "tip_magnitude_m = -16.0e-6",
     r"bad.toml: pinion.relief.tip_magnitude_m must be >= 0 m, got -1.6e-05 m"),
    ("torque_Nm = 470.0", "torque_Nm = -5.0", r"bad.toml: torque_Nm must be > 0 N m, got -5 N m"),
    ("damping_ratio = 0.01\n", "", r"bad.toml: operating.damping_ratio is required"),
    ("contact = \"weber\"", "contact = \"magic\"", r"bad.toml: stiffness.contact must be one of"),
    ("source = \"table\"", "source = \"measured\"", r"bad.toml: errors.source must be one of"),
    ("centre_distance_m = 0.111", "centre_distance_m = 0.1095", r"bad.toml: pair.centre_distance_m too small: the teeth overlap"),
    ("tip_diameter_m = 0.0931", "tip_diameter_m = 0.0780", r"bad.toml: pinion.tip_diameter_m must exceed the base diameter 0.0789342 m .*got 0.078 m"),
    ("[errors]", "[errorz]", r"bad.toml: errorz is not a known field"),
    ("relief_tolerance_m = 20.0e-6\n\n[gear]", "\n[gear]", r"bad.toml: pinion.tolerance.relief_tolerance_m is "
                                                           r"required"),
])
def test_loader_errors_name_file_field_and_value(tmp_path, cnh_text, old, new, pattern):
    with pytest.raises(InputError, match=pattern):
        _load(tmp_path, _edit(cnh_text, old, new))


def test_malformed_toml_and_missing_files(tmp_path, cnh_text):
    with pytest.raises(InputError, match=r"is not valid TOML \(.*bad.toml\)"):
        _load(tmp_path, cnh_text + "\n[[broken\n")
    with pytest.raises(InputError, match=r"file not found"):
        load_case(str(tmp_path / "missing.toml"))
    with pytest.raises(InputError, match=r"unknown preset 'nope' \(known: cnh-28-43"):
        load_case("nope")


def test_case_replace_validates():
    case = load_case("cnh-28-43")
    with pytest.raises(InputError, match=r"^damping_ratio must be >= 0"):
        case.replace(damping_ratio=-0.1)
    with pytest.raises(InputError, match=r"^colour is not a Case field"):
        case.replace(colour="red")
    assert isinstance(case.replace(torque_Nm=200.0), Case)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "solver", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)


def test_cli_presets_lists_one_line_each():
    r = _cli("presets")
    assert r.returncode == 0
    lines = r.stdout.strip().splitlines()
    assert len(lines) == len(preset_names())
    assert lines[0].startswith("cnh-28-43 (default): 28/43 teeth")


def test_cli_stiffness_json(tmp_path):
    out = tmp_path / "k.json"
    r = _cli("stiffness", "kahraman-blankenship-50-50", "--json", str(out), "--torque", "200")
    assert r.returncode == 0, r.stderr
    d = json.loads(out.read_text())
    for key in ("mesh_position", "k", "ste", "k_mean", "k_min", "k_max", "k_pp", "ste_pp", "omega_n",
                "contact_ratio", "harmonics", "iso6336_c_gamma"):
        assert key in d
    assert d["torque_Nm"] == 200.0 and len(d["k"]) == len(d["mesh_position"]) == 240
    assert d["k_pp"] == pytest.approx(d["k_max"] - d["k_min"]) and len(d["harmonics"]) == 6
    assert math.isclose(d["k_mean"], sum(d["k"]) / len(d["k"]), rel_tol=1e-12)
    bad = _cli("stiffness", "cnh-28-43", "--torque", "-1")
    assert bad.returncode == 2 and bad.stderr.startswith("error: torque_Nm must be > 0")


def test_backlash_instead_of_centre_distance(tmp_path, cnh_text):
    text = _edit(cnh_text, "centre_distance_m = 0.111", "backlash_m = 0.312e-3  # Table 1's 2b")
    case, _ = _load(tmp_path, text)
    assert case.pair.centre_distance_m is None and case.pair.backlash_loa_m == pytest.approx(0.312e-3, rel=1e-9)
    assert 0.111 < case.pair.a_m < 0.1111
    assert case_from_toml_text(case.to_toml()) == case
    with pytest.raises(InputError, match=r"centre_distance_m or backlash_m must be given, exactly one"):
        _load(tmp_path, _edit(text, "backlash_m = 0.312e-3", "backlash_m = 0.312e-3\ncentre_distance_m = 0.111"))


def test_parabolic_relief_preset(tmp_path, cnh_text):
    text = cnh_text.replace('kind = "linear"', 'kind = "parabolic"')
    case, _ = _load(tmp_path, text)
    assert case.pair.pinion.relief.kind == "parabolic"
    lin, par = load_case("cnh-28-43").stiffness(), case.stiffness()
    plain = load_case("cnh-28-43-unmodified").stiffness()
    # a parabolic relief of the same magnitude removes less material inside the path: its STE lies between
    assert lin.ste.mean() > par.ste.mean() > plain.ste.mean() - 1e-12


def test_too_low_torque_names_the_torque():
    case = load_case("cnh-28-43").replace(torque_Nm=1.0)
    with pytest.raises(InputError, match=r"^torque_Nm is too low for this gear pair with 6 stiffness harmonics"):
        case.to_model()
    import dataclasses

    more = case.replace(stiffness_options=dataclasses.replace(case.stiffness_options, n_harmonics=16))
    assert more.to_model().min_stiffness() > 0
