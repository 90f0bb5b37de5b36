"""A case loaded whole (a preset from the dropdown, an uploaded TOML): its values are kept, never clipped by a
slider's track, a value outside the dashboard's ranges is refused with the range named, and the preset dropdown
says where the pair comes from.
"""
import pytest

from dashboard.case_library import CaseLibrary
from dashboard.session import Lanes, Session
from fake_gui import FakeClient, FakeGears, FakeGui, FakeLane
from solver.case_io import load_case
from test_review_session import session, text  # noqa: F401  (the fixture)

KB = "kb-50-50-linear"  # 1500 N m: above the torque slider's 10 … 1000 N m track


def torque_solved(pl) -> float:
    return pl.jobs[-1][2].spec.torque_Nm


def test_a_preset_above_the_torque_track_is_solved_at_its_torque(session):
    s, gui, pl, gears = session
    s.controls.widgets["preset"].user_sets(KB, FakeClient())
    assert s.inbox.wait_idle()
    assert load_case(KB).torque_Nm == 1500.0
    assert torque_solved(pl) == 1500.0 and s.state.settings.torque_Nm == 1500.0
    slider = s.controls.widgets["torque_Nm"]
    assert slider.value == 1500.0 and slider.max >= 1500.0
    # a later case change reads the slider: still the case's torque
    s.controls.widgets["damping_ratio"].user_sets(0.03, FakeClient())
    assert s.inbox.wait_idle()
    assert torque_solved(pl) == 1500.0
    # back to a preset inside the track: the track is the declared one again
    s.controls.widgets["preset"].user_sets("cnh-28-43", FakeClient())
    assert s.inbox.wait_idle()
    assert torque_solved(pl) == 470.0 and slider.max == 1000.0


def test_an_uploaded_case_keeps_its_torque_and_one_outside_the_range_is_refused(session):
    s, gui, pl, gears = session
    up = load_case("cnh-28-43").replace(torque_Nm=1234.5)
    s.gear_form.on_upload("heavy.toml", up.to_toml().encode(), FakeClient())
    assert s.inbox.wait_idle()
    assert torque_solved(pl) == 1234.5  # neither clipped to 1000 nor rounded to the slider's 1 N m step
    n, base = len(pl.jobs), s.state.base_case
    over = up.replace(torque_Nm=5000.0)
    s.gear_form.on_upload("over.toml", over.to_toml().encode(), FakeClient())
    assert s.inbox.wait_idle()
    assert len(pl.jobs) == n and s.state.base_case is base  # nothing changed
    shown = text(s.gear_form.checks) + " " + " ".join(text(h) for h in gui.markdowns + gui.htmls)
    assert "Torque (N m)" in shown and "range 1 … 2000 N m" in shown and "5000" in shown


def test_a_preset_file_outside_the_range_is_refused_by_the_library(tmp_path):
    path = tmp_path / "over.toml"
    path.write_text(load_case(KB).replace(torque_Nm=5000.0).to_toml())
    lib = CaseLibrary({"file: over.toml": str(path)})
    with pytest.raises(Exception, match=r"Torque \(N m\).*range 1 … 2000 N m"):
        lib.load("file: over.toml")


def test_a_session_started_on_a_heavy_preset_shows_its_torque():
    gui, lanes = FakeGui(), {}

    def lanes_factory(on_point, on_sweep):
        lanes["point"], lanes["sweep"] = FakeLane(on_point), FakeLane(on_sweep)
        return Lanes(lanes["point"], lanes["sweep"])

    s = Session(gui=gui, scene=None, atomic=None, library=CaseLibrary(), preset=KB, speed=1.0,
                lanes_factory=lanes_factory, gears=FakeGears())
    try:
        assert s.inbox.wait_idle()
        assert torque_solved(lanes["point"]) == 1500.0 and s.controls.widgets["torque_Nm"].max >= 1500.0
    finally:
        s.close()


def test_after_an_upload_the_preset_dropdown_names_the_file(session):
    s, gui, pl, gears = session
    dropdown = s.controls.widgets["preset"]
    other = load_case(KB)
    s.gear_form.on_upload("kb <mine>.toml", other.to_toml().encode(), FakeClient())
    assert s.inbox.wait_idle()
    assert dropdown.value == "uploaded: kb <mine>.toml" and dropdown.options[0] == dropdown.value
    assert s.state.settings.preset == "cnh-28-43"  # the settings keep a preset's name (state file)
    # a slider change re-reads the dropdown: the uploaded pair stays, the entry too
    s.controls.widgets["damping_ratio"].user_sets(0.03, FakeClient())
    assert s.inbox.wait_idle()
    assert pl.jobs[-1][2].spec.pair == other.pair and dropdown.value == "uploaded: kb <mine>.toml"
    # the entry chosen again (a browser may resend it): nothing reloads
    n = len(pl.jobs)
    dropdown.user_sets("uploaded: kb <mine>.toml", FakeClient())
    assert s.inbox.wait_idle()
    assert len(pl.jobs) == n
    # a preset chosen: the entry goes
    dropdown.user_sets("cnh-28-43", FakeClient())
    assert s.inbox.wait_idle()
    assert dropdown.value == "cnh-28-43" and not any(o.startswith("uploaded:") for o in dropdown.options)
    assert pl.jobs[-1][2].spec.pair == load_case("cnh-28-43").pair


def test_after_a_gear_edit_the_dropdown_says_so_and_choosing_the_preset_reverts(session):
    s, gui, pl, gears = session
    dropdown = s.controls.widgets["preset"]
    s.gear_form.widgets["pinion.relief.tip_magnitude_m"].user_sets(5.0, FakeClient())
    assert s.inbox.wait_idle()
    assert dropdown.value == "edited in the browser"
    dropdown.user_sets("cnh-28-43", FakeClient())
    assert s.inbox.wait_idle()
    assert pl.jobs[-1][2].spec.pair.pinion.relief.tip_magnitude_m == pytest.approx(16e-6)
    assert dropdown.value == "cnh-28-43"


# --- the gear form's root relief, material and inertia fields ---
def field(s, key):
    return s.gear_form.widgets.get(key) or s.gear_form.extras[key]


def marked(s, key) -> str:
    return s.marks.marked.get(field(s, key)._impl.uuid, "")


def test_root_relief_fields_solve_the_new_relief_and_a_bad_one_is_marked(session):
    s, gui, pl, gears = session
    field(s, "gear.relief.root_magnitude_m").user_sets(10.0, FakeClient())
    assert s.inbox.wait_idle()
    relief = pl.jobs[-1][2].spec.pair.gear.relief
    assert relief.root_magnitude_m == pytest.approx(10e-6) and relief.root_end_roll_deg == pytest.approx(20.576)
    n = len(pl.jobs)
    field(s, "pinion.relief.root_end_roll_deg").user_sets(25.0, FakeClient())  # above the start (23.471°)
    assert s.inbox.wait_idle()
    assert len(pl.jobs) == n
    assert "must be below root_start_roll_deg" in marked(s, "pinion.relief.root_end_roll_deg")


def test_a_named_material_sets_e_and_nu_and_custom_values_are_range_checked(session):
    s, gui, pl, gears = session
    assert field(s, "gear.material").value == "steel"  # Table 1: E = 206 GPa, ν = 0.3
    field(s, "gear.material").user_sets("grey cast iron (GJL)", FakeClient())
    assert s.inbox.wait_idle()
    gear = pl.jobs[-1][2].spec.pair.gear
    assert (gear.youngs_modulus_Pa, gear.poisson_ratio) == (126e9, 0.3)
    assert pl.jobs[-1][2].spec.pair.pinion.youngs_modulus_Pa == 206e9
    assert field(s, "gear.youngs_modulus_Pa").value == 126.0 and field(s, "gear.density_kg_m3").value == 7200.0
    field(s, "pinion.youngs_modulus_Pa").user_sets(190.0, FakeClient())  # a drawing's own value: custom
    assert s.inbox.wait_idle()
    assert pl.jobs[-1][2].spec.pair.pinion.youngs_modulus_Pa == pytest.approx(190e9)
    assert field(s, "pinion.material").value == "custom"
    n = len(pl.jobs)
    field(s, "pinion.youngs_modulus_Pa").user_sets(2000.0, FakeClient())
    field(s, "pinion.poisson_ratio").user_sets(0.3, FakeClient())  # another box: the draft is still refused
    assert s.inbox.wait_idle()
    assert len(pl.jobs) == n and "youngs_modulus_Pa must be <= 1e+12 Pa" in marked(s, "pinion.youngs_modulus_Pa")


def test_inertia_from_density_is_the_disc_value_and_a_bad_density_is_marked(session):
    from dashboard.materials import disc_inertia_kg_m2

    s, gui, pl, gears = session
    field(s, "pinion.density_kg_m3").user_sets(100.0, FakeClient())
    assert s.inbox.wait_idle()
    assert "pinion.density_kg_m3 must be >= 500 kg/m³" in marked(s, "pinion.density_kg_m3")
    field(s, "pinion.density_kg_m3").user_sets(7850.0, FakeClient())
    field(s, "pinion.inertia_from_density").user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    pinion = pl.jobs[-1][2].spec.pair.pinion
    expected = 7850.0 * 3.141592653589793 * 0.020 * (0.084**4 - 0.040**4) / 32  # ρ π b (d⁴ − d_bore⁴)/32
    assert pinion.inertia_kg_m2 == pytest.approx(expected, rel=1e-5)
    assert disc_inertia_kg_m2(pinion, 7850.0) == pytest.approx(expected)
    assert "a disc of ρ = 7850 kg/m³" in text(s.gear_form.checks)


def test_an_upload_with_a_bad_material_names_the_field(session):
    s, gui, pl, gears = session
    bad = load_case("cnh-28-43").to_toml().replace("poisson_ratio = 0.3", "poisson_ratio = 0.6", 1)
    s.gear_form.on_upload("nu.toml", bad.encode(), FakeClient())
    assert s.inbox.wait_idle()
    assert "pinion.poisson_ratio must be < 0.5" in marked(s, "pinion.poisson_ratio")


def test_the_relief_shape_is_a_choice_of_the_loader_and_goes_into_the_report(session):
    from dashboard.review_report import input_rows

    s, gui, pl, gears = session
    field(s, "gear.relief.kind").user_sets("parabolic", FakeClient())
    assert s.inbox.wait_idle()
    case = pl.jobs[-1][2].spec
    assert case.pair.gear.relief.kind == "parabolic" and case.pair.pinion.relief.kind == "linear"
    rows = dict((r[0], r[2]) for r in input_rows(s.review.snapshot("now"), None))
    assert rows["gear.relief.kind"] == "parabolic" and rows["gear.relief.root_magnitude_m (µm)"] == "18"
    n = len(pl.jobs)
    field(s, "gear.relief.kind").user_sets("cubic", FakeClient())  # a crafted value: the loader's choices only
    assert s.inbox.wait_idle()
    assert len(pl.jobs) == n and "must be one of ('linear', 'parabolic')" in marked(s, "gear.relief.kind")
