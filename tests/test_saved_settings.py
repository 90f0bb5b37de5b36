"""Named settings (one list per server) and private sandboxes kept across a reload, without a browser: the bounds,
bad names and files, the exact round trip (preset changes and an edited pair), two sessions sharing one list,
and the keeper's keys (LRU, age, a second tab, what a browser may answer)."""
import json

import pytest

from dashboard.case_library import CaseLibrary
from dashboard.classroom.firewall import _Gate
from dashboard.classroom.keep import SessionKeeper
from dashboard.saved_settings import (MAX_TOML_BYTES, NAME_MAX_CHARS, SavedSettings, clean_name, entry_of,
                                      open_entry)
from dashboard.session import Lanes, Session
from dashboard.session_saved import reopen_base
from dashboard.settings import case_from_settings, settings_from_case
from fake_gui import FakeClient, FakeGears, FakeGui, FakeLane
from solver.case_io import load_case
from solver.validation import InputError

PRESET = "cnh-28-43"


@pytest.fixture(scope="module")
def base():
    return load_case(PRESET)


def _changed(base):
    s = settings_from_case(base, PRESET, 1.234).replace(
        torque_Nm=321.0, damping_ratio=0.031, seed=987654321, sweep_points=77, sweep_direction="backward",
        start_from="forward branch", error_source="generated from tolerance (seed)", tolerance_um=(11.3, 12.4))
    return case_from_settings(base, s), s


@pytest.mark.parametrize("name, why", [("", "is empty"), ("   ", "is empty"), (None, "must be text"),
                                       ("x" * (NAME_MAX_CHARS + 1), "at most 40"),
                                       ("a\x00b", "control or invisible"), ("evil\u202egnp.exe", "invisible"),
                                       ("zero\u200bwidth", "invisible"), ("line\nbreak\x1b[31m", "control")])
def test_a_bad_name_is_refused_naming_the_field_and_the_allowed_form(name, why):
    with pytest.raises(InputError) as err:
        clean_name(name)
    text = str(err.value)
    assert text.startswith("Setting name ") and why in text, text
    if name not in (None,):
        assert "printable characters" in text


def test_names_are_trimmed_and_may_hold_any_printable_text():
    assert clean_name("  tip  relief\t16 µm ") == "tip relief 16 µm"
    assert clean_name("![x](/etc/passwd) <b>") == "![x](/etc/passwd) <b>"  # data: shown escaped, never a path
    assert clean_name("x" * NAME_MAX_CHARS) == "x" * NAME_MAX_CHARS


def test_a_saved_setting_reopens_exactly(base):
    case, s = _changed(base)
    store = SavedSettings()
    assert store.save(" lab 3 ", case, s) == "lab 3"
    again_case, again = open_entry(store.get("lab 3"))
    assert again_case == case and again == s
    # the preset is the base again (the pair was not edited), and it solves to the saved case
    b, shown, is_preset = reopen_base(CaseLibrary(), again_case, again, "other")
    assert is_preset and b == base and shown == s and case_from_settings(b, shown) == case


def test_an_edited_pair_reopens_exactly_with_the_saved_case_as_its_base(base):
    d = base.to_dict()
    d["pinion"].setdefault("relief", {})["tip_magnitude_m"] = 16e-6
    d["gear"]["face_width_m"] = 0.021
    from solver.case import Case

    edited = Case.from_dict(d)
    s = settings_from_case(edited, PRESET, 1.5).replace(torque_Nm=250.0)
    case = case_from_settings(edited, s)
    entry = entry_of("relief 16", case, s)
    assert "tip_magnitude_m" in entry.setting_toml  # the export's TOML, the pair in it
    got_case, got = open_entry(entry)
    assert got_case == case and got == s
    b, shown, is_preset = reopen_base(CaseLibrary(), got_case, got, PRESET)
    assert not is_preset and case_from_settings(b, shown) == case and shown == s


def test_every_preset_and_error_choice_reopens_exactly_from_the_preset_and_from_the_case_alone():
    import itertools

    from dashboard.params import ERROR_SOURCES

    lib, checked = CaseLibrary(), 0
    for name in lib.names():
        preset = lib.load(name)
        s0 = settings_from_case(preset, name, 1.1).replace(torque_Nm=333.0)
        for on, source, smooth, tol in itertools.product((True, False), ERROR_SOURCES.values(), (False, True),
                                                         (None, (9.9, 12.1))):
            s = s0.replace(errors_enabled=on, error_source=source, smoothing=smooth, **(
                {"tolerance_um": tol} if tol else {}))
            try:
                case = case_from_settings(preset, s)
            except InputError:  # the paper table chosen for a preset that has none
                continue
            got_case, got = open_entry(entry_of("x", case, s))
            assert (got_case, got) == (case, s)
            b, shown, is_preset = reopen_base(lib, got_case, got, name)
            assert is_preset and shown == s and case_from_settings(b, shown) == case
            # a list file from another server: the preset is unknown here, the Case alone is the base
            b, shown, is_preset = reopen_base(lib, got_case, got.replace(preset="elsewhere"), name)
            assert not is_preset and shown.preset == name and case_from_settings(b, shown) == case
            checked += 1
    assert checked > 100


def test_taken_names_a_full_list_and_a_huge_entry_are_refused(base):
    store = SavedSettings(max_entries=3)
    s = settings_from_case(base, PRESET, 1.0)
    for i in range(3):
        store.save(f"v{i}", base, s)
    with pytest.raises(InputError, match="'v1' is taken"):
        store.save("v1", base, s)
    with pytest.raises(InputError, match="at most 3 saved settings and has 3: nothing was saved"):
        store.save("v9", base, s)
    assert store.names() == ["v0", "v1", "v2"]  # the oldest first, none evicted
    from dataclasses import replace

    big = replace(base, name="n" * (MAX_TOML_BYTES + 10))
    with pytest.raises(InputError, match=f"more than the {MAX_TOML_BYTES}"):
        SavedSettings().save("big", big, s)


def test_the_list_file_round_trip_and_a_bad_file_is_named_and_left_as_it_is(base, tmp_path):
    case, s = _changed(base)
    path = tmp_path / "lecture.saved-settings.json"
    store = SavedSettings(path)
    assert store.problem == "" and store.names() == []
    store.save("a", case, s)
    store.save("b", base, settings_from_case(base, PRESET, 1.0))
    again = SavedSettings(path)
    assert again.names() == ["a", "b"] and open_entry(again.get("a")) == (case, s)
    good = path.read_text()
    doc = json.loads(good)
    broken_toml = json.loads(good)
    broken_toml["saved_settings"][0]["setting_toml"] = good[:50]
    bad_state = json.loads(good)
    bad_state["saved_settings"][1]["settings"]["torque_Nm"] = "lots"
    bad_name = json.loads(good)
    bad_name["saved_settings"][1]["name"] = "\u202e"
    repeated = dict(doc, saved_settings=doc["saved_settings"] * 2)
    cases = {"{not json": "not UTF-8 JSON", json.dumps([1]): "must be", json.dumps(dict(doc, version=9)): "must be",
             json.dumps(broken_toml): "entry 1", json.dumps(bad_state): "torque_Nm",
             json.dumps(bad_name): "entry 2: Setting name", json.dumps(repeated): "repeated name"}
    for text, why in cases.items():
        path.write_text(text)
        store = SavedSettings(path)
        assert str(path) in store.problem and why in store.problem and "left as it is" in store.problem, \
            (why, store.problem)
        store.save("new", base, settings_from_case(base, PRESET, 1.0))  # this run keeps it in memory only
        assert path.read_text() == text and store.names() == ["new"]
    path.unlink()
    path.mkdir()
    assert "directory" in SavedSettings(path).problem


def test_a_write_that_fails_keeps_the_entry_for_this_run(base, tmp_path):
    path = tmp_path / "gone" / "x.json"
    store = SavedSettings(path)
    (tmp_path / "gone").write_text("a file where the folder was")
    heard = []
    store.listen(lambda: heard.append(1))
    with pytest.raises(OSError):
        store.save("a", base, settings_from_case(base, PRESET, 1.0))
    assert store.names() == ["a"] and heard == [1]


# --- two sessions on one server's list ---------------------------------------------------------------------------
def _session(store, lanes):
    def lanes_factory(on_point, on_sweep):
        lanes.append(FakeLane(on_point))
        return Lanes(lanes[-1], FakeLane(on_sweep))

    gui = FakeGui()
    s = Session(gui=gui, scene=None, atomic=None, library=CaseLibrary(), preset=PRESET, speed=1.0,
                lanes_factory=lanes_factory, gears=FakeGears(), mc_lane_factory=lambda ev: FakeLane(ev), saved=store)
    assert s.inbox.wait_idle()
    return s, gui


@pytest.fixture
def two_sessions():
    """Two sessions on one list (a server's two private sandboxes); a at T = 432 N m, Ω = 1.37; b at the preset.
    Their point lanes are lanes[0] and lanes[1]."""
    store, lanes = SavedSettings(), []
    a, ga = _session(store, lanes)
    b, gb = _session(store, lanes)
    ga.input("Torque (N m)").user_sets(432.0, FakeClient(1))
    ga.input("Speed Ω").user_sets(1.37, FakeClient(1))
    yield a, ga, b, gb, lanes
    a.close()
    b.close()


def test_a_setting_saved_in_one_session_is_listed_and_opened_exactly_in_another(two_sessions):
    a, ga, b, gb, lanes = two_sessions
    a.gear_form.widgets["pinion.relief.tip_magnitude_m"].user_sets(12.0, FakeClient(1))
    assert a.inbox.wait_idle()
    ga.input("Setting name").user_sets("relief 12 µm", FakeClient(1))
    ga.input("Save setting").user_clicks(FakeClient(1))
    assert a.inbox.wait_idle() and b.inbox.wait_idle()
    assert "saved as 'relief 12 µm'" in a.saved.panel.note.content.replace("&#39;", "'")
    assert gb.input("Saved settings").options == ("—", "relief 12 µm")
    gb.input("Saved settings").user_sets("relief 12 µm", FakeClient(2))
    gb.input("Open").user_clicks(FakeClient(2))
    assert b.inbox.wait_idle()
    assert b.state.case == a.state.case and b.state.settings == a.state.settings
    assert lanes[1].jobs[-1][2].spec == a.state.case  # what b solves now is a's case
    assert gb.input("Torque (N m)").value == 432.0 and gb.input("Speed Ω").value == 1.37
    assert b.gear_form.widgets["pinion.relief.tip_magnitude_m"].value == pytest.approx(12.0)
    assert "opened: relief 12 µm" in b.gear_edit.label
    ga.input("Save setting").user_clicks(FakeClient(1))  # an empty name: refused, said in the note
    assert a.inbox.wait_idle()
    assert "Setting name is empty" in a.saved.panel.note.content


def test_a_viewer_without_control_cannot_save():
    store, lanes = SavedSettings(), []
    a, ga = _session(store, lanes)
    try:
        a.may_control = lambda client: client.client_id == 1
        ga.input("Setting name").user_sets("mine", FakeClient(2))
        ga.input("Save setting").user_clicks(FakeClient(2))
        assert a.inbox.wait_idle()
        assert store.names() == []
        ga.input("Save setting").user_clicks(FakeClient(1))
        assert a.inbox.wait_idle()
        assert store.names() == ["mine"]
    finally:
        a.close()


# --- the private sandboxes' keys ---------------------------------------------------------------------------------
def test_a_key_brings_its_settings_back_once_its_sandbox_left():
    k = SessionKeeper()
    key, kept = k.claim(1, None)
    assert kept is None and len(key) == 22
    k.update(key, ("case", "settings"))
    k.release(key, 1)
    assert k.claim(2, key) == (key, ("case", "settings"))  # the reload: same key, same settings


def test_a_second_tab_gets_a_copy_under_a_new_key():
    k = SessionKeeper()
    key, _ = k.claim(1, None)
    k.update(key, "one")
    other, kept = k.claim(2, key)  # sandbox 1 is still open
    assert kept == "one" and other != key
    k.update(other, "two")
    k.release(key, 1)
    assert k.claim(3, key) == (key, "one")


@pytest.mark.parametrize("answer", [None, 5, ["x"], "", "short", "x" * 22 + "\n", "../../etc/passwd", "A" * 22])
def test_anything_else_a_browser_answers_gets_a_fresh_key(answer):
    k = SessionKeeper()
    key, kept = k.claim(1, answer)
    assert kept is None and key != answer


def test_keys_are_bounded_by_count_and_age():
    now = [0.0]
    k = SessionKeeper(max_keys=3, ttl_s=100.0, clock=lambda: now[0])
    keys = []
    for cid in range(4):
        key, _ = k.claim(cid, None)
        k.update(key, cid)
        k.release(key, cid)
        keys.append(key)
    assert len(k) == 3 and k.claim(9, keys[0])[1] is None  # the least recently used went first
    assert k.claim(10, keys[1])[1] == 1  # a claim is a use
    now[0] = 150.0
    assert k.claim(11, keys[2])[1] is None and len(k) <= 1  # older than the age limit


def test_the_firewall_passes_a_short_storage_reply_only():
    ok = {"type": "LocalStorageGetItemResponseMessage", "value": "A" * 22, "error": None, "request_uuid": "u"}
    assert _Gate._check_storage_reply(None, ok, 100) == ""
    assert _Gate._check_storage_reply(None, dict(ok, value=None, error="SecurityError"), 100) == ""
    for bad in (dict(ok, value="x" * 65), dict(ok, value=3), dict(ok, extra=1), dict(ok, request_uuid=None),
                dict(ok, error="e" * 201)):
        assert _Gate._check_storage_reply(None, bad, 100) != ""


def test_the_exported_setting_toml_uploaded_into_another_session_reopens_exactly(two_sessions):
    from dashboard.panels.exports import ExportSnapshot, export_files

    a, ga, b, gb, lanes = two_sessions
    a.gear_form.widgets["gear.face_width_m"].user_sets(21.0, FakeClient(1))
    assert a.inbox.wait_idle()
    st = a.state
    [(name, content)] = export_files("toml", ExportSnapshot(st.case, st.settings, None, [], []))
    b.gear_form.on_upload(name, content, FakeClient(2))
    assert b.inbox.wait_idle()
    assert lanes[1].jobs[-1][2].spec == a.state.case  # the same Case is solved
    assert b.state.settings.speed == 1.37 and b.state.settings == a.state.settings.replace(
        preset=b.state.settings.preset)
    n = len(lanes[1].jobs)
    for old, new, why in (("speed = 1.37", "speed = 99", "Speed Ω must be <= 5"),
                          ("sweep_points = 120", "sweep_points = [1]", "Sweep points"),
                          ("sweep_stop = 2.5", "sweep_stop = 0.1", "Sweep to Ω must be above")):
        text = content.decode().replace(f"#% dashboard.{old}", f"#% dashboard.{new}")
        b.gear_form.on_upload("bad.toml", text.encode(), FakeClient(2))
        assert b.inbox.wait_idle()
        assert len(lanes[1].jobs) == n and why in b.status.line.get("input_error"), b.status.line.get("input_error")


class _Storage:
    def __init__(self, value=None, fail=None):
        self.value, self.fail, self.written = value, fail, []

    def get_item(self, key, timeout=None):
        if self.fail:
            raise self.fail
        return self.value

    def set_item(self, key, value):
        self.written.append((key, value))


def _sandbox(keeper, cid, storage):
    from types import SimpleNamespace

    from dashboard.classroom.keep import SandboxKeep

    client = SimpleNamespace(client_id=cid, local_storage=storage, flush=lambda: None)
    keep = SandboxKeep(keeper, client)
    session = SimpleNamespace(on_settings=None, state=SimpleNamespace(case="case"))
    restored = []
    keep.attach(session, restore=restored.append)
    keep.thread.join(10)
    return keep, session, restored


def test_a_sandbox_writes_its_key_keeps_its_settings_and_a_reload_restores_them():
    from dashboard.classroom.keep import KEY_NAME

    keeper = SessionKeeper()
    first, session, restored = _sandbox(keeper, 1, _Storage(None))
    [(name, key)] = first.client.local_storage.written
    assert name == KEY_NAME and restored == []
    session.on_settings("settings")  # what the session calls after each accepted change
    first.release()
    again, _, restored = _sandbox(keeper, 2, _Storage(key))
    assert again.client.local_storage.written == [(KEY_NAME, key)] and restored == [("case", "settings")]
    blocked, _, restored = _sandbox(keeper, 3, _Storage(fail=RuntimeError("SecurityError")))
    assert restored == [] and blocked.key not in (None, key)
