"""A bad --state-file must not stop, hang or mislead the server (issue 10 item 10): read as a regular file only,
at most 64 KB, validated as a whole, one clear line in the terminal and the page, the defaults; a failed write
reported once, never a traceback; a directory or an unwritable place refused at start (exit 2)."""
import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load  # noqa: E402
import viser_client as vc  # noqa: E402

from dashboard.classroom.state_store import (StateFileError, StateStore, settings_from_state,  # noqa: E402
                                             settings_to_state)
from dashboard.settings import Settings  # noqa: E402

GOOD = Settings(preset="cnh-28-43", torque_Nm=300.0, damping_ratio=0.02, speed=1.3, errors_enabled=True,
                tolerance_um=(8.0, 9.5), seed=42, smoothing=False)
PRESETS = ["cnh-28-43"]


def _doc(**state) -> str:
    return json.dumps({"version": 1, "state": dict(settings_to_state(GOOD), **state)})


def _read(path):
    store = StateStore(path)
    return settings_from_state(store.read(), Settings, PRESETS)


def test_good_file_roundtrip(tmp_path):
    p = tmp_path / "s.json"
    p.write_text(_doc())
    assert _read(p) == GOOD
    assert StateStore(tmp_path / "missing.json").read() is None  # first start: no file, no problem


def test_deeply_nested_json_is_refused_not_a_crash(tmp_path):
    p = tmp_path / "s.json"
    p.write_text("[" * 50_000 + "]" * 50_000)  # 100 KB: over the size cap
    with pytest.raises(StateFileError, match="bytes"):
        StateStore(p).read()
    p.write_text('{"version": 1, "state": ' + "[" * 30_000 + "]" * 30_000 + "}")  # under the cap, too deep
    with pytest.raises(StateFileError, match="nested too deeply"):
        StateStore(p).read()


def test_symlink_to_dev_zero_is_refused_not_read(tmp_path):
    p = tmp_path / "s.json"
    p.symlink_to("/dev/zero")
    with pytest.raises(StateFileError, match="not a regular file"):
        StateStore(p).read()


def test_symlink_to_a_regular_file_is_read(tmp_path):
    real = tmp_path / "real.json"
    real.write_text(_doc())
    link = tmp_path / "s.json"
    link.symlink_to(real)
    assert _read(link) == GOOD


def test_fifo_does_not_block(tmp_path):
    p = tmp_path / "s.json"
    os.mkfifo(p)
    out = []
    t = threading.Thread(target=lambda: out.append(_try(lambda: StateStore(p).read())), daemon=True)
    t.start()
    t.join(30)  # blocking would be forever (no writer ever opens the FIFO)
    assert not t.is_alive(), "reading a FIFO blocked"
    assert isinstance(out[0], StateFileError) and "not a regular file" in str(out[0])


def _try(fn):
    try:
        return fn()
    except Exception as exc:
        return exc


def test_directory_at_the_path_is_refused_when_read(tmp_path):
    with pytest.raises(StateFileError, match="directory"):
        StateStore(tmp_path).read()


def test_not_utf8_and_not_an_object(tmp_path):
    p = tmp_path / "s.json"
    p.write_bytes(b'{"version": 1, "state": {"preset": "\xff"}}')
    with pytest.raises(StateFileError, match="UTF-8"):
        StateStore(p).read()
    p.write_text("[1, 2]")
    with pytest.raises(StateFileError, match="JSON object"):
        StateStore(p).read()


def test_preset_path_refused_by_name(tmp_path):
    p = tmp_path / "s.json"
    p.write_text(_doc(preset="../../../etc/passwd"))
    with pytest.raises(StateFileError, match=r"unknown preset '\.\./\.\./\.\./etc/passwd'"):
        _read(p)


@pytest.mark.parametrize("field,value,why", [
    ("speed", True, "finite number"), ("speed", "1.3", "finite number"), ("speed", 99.0, "Speed"),
    ("errors_enabled", 1, "true or false"), ("seed", 1.5, "whole number"), ("seed", -1, "Seed"),
    ("tolerance_um", [8.0], "list of 2"), ("tolerance_um", [8.0, None], "finite number"),
    ("sweep_direction", "sideways", "Sweep direction"), ("preset", 7, "short text"),
])
def test_every_field_is_checked(tmp_path, field, value, why):
    p = tmp_path / "s.json"
    p.write_text(_doc(**{field: value}))
    with pytest.raises(StateFileError, match=why):
        _read(p)


def test_missing_and_unknown_fields_are_refused(tmp_path):
    state = settings_to_state(GOOD)
    del state["seed"]
    with pytest.raises(StateFileError, match="no field 'seed'"):
        settings_from_state(state, Settings, PRESETS)
    with pytest.raises(StateFileError, match="unknown field 'evil'"):
        settings_from_state(dict(settings_to_state(GOOD), evil=1), Settings, PRESETS)


def test_write_failure_is_reported_once_not_raised(tmp_path, capsys):
    path = tmp_path / "s.json"
    told = []
    store = StateStore(path, debounce_s=0.01, on_error=told.append)
    # A directory took the file's place under the running server: the rename onto it fails (root ignores
    # permissions, and a vanished folder is simply made again by the atomic write, so neither can stand in)
    path.mkdir()
    for speed in (1.1, 1.2, 1.3):
        store.save_soon(settings_to_state(GOOD.replace(speed=speed)))
        store.flush()  # no exception out of here (in the server: the timer thread, a traceback per write)
    assert len(told) == 1 and "could not save the state file" in told[0]
    assert capsys.readouterr().err.count("could not save the state file") == 1
    path.rmdir()
    store.save_soon(settings_to_state(GOOD))
    store.flush()
    assert not store.failing and _read(path) == GOOD


def _run(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "run_dashboard.py"), "--no-animation", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_directory_as_state_file_is_a_cli_error(tmp_path):
    r = _run("--state-file", str(tmp_path))
    assert r.returncode == 2 and "--state-file" in r.stderr and "is a directory" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


def test_unwritable_place_is_a_cli_error():
    for place in ("/proc/spurdyn-state.json", "/sys/spurdyn-state.json"):  # unwritable even for root
        r = _run("--state-file", place, "--port", str(bench_load.free_port()))
        assert r.returncode == 2 and "cannot write in" in r.stderr and "Traceback" not in r.stderr, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1


def _make_bad(kind: str, path: Path) -> None:
    if kind == "nested":
        path.write_text('{"version": 1, "state": ' + "[" * 30_000 + "]" * 30_000 + "}")
    elif kind == "dev-zero":
        path.symlink_to("/dev/zero")
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "preset-path":
        path.write_text(_doc(preset="../../../etc/passwd"))


@pytest.mark.timeout(300)
@pytest.mark.parametrize("kind,why", [("nested", "nested too deeply"), ("dev-zero", "not a regular file"),
                                      ("fifo", "not a regular file"), ("preset-path", "unknown preset")])
def test_server_starts_with_defaults_and_says_why(tmp_path, kind, why):
    state = tmp_path / "room.json"
    _make_bad(kind, state)
    server = bench_load.Server("--no-animation", "--state-file", str(state))
    loop = vc.Loop()
    try:
        (c,) = vc.connect_many(loop, server.url, 1)
        assert loop.wait(lambda: why in c.status() and "starting from the defaults" in c.status(), 30), c.status()
        warnings = [ln for ln in server.log_text().splitlines() if "state file" in ln]
        assert len(warnings) == 1 and why in warnings[0], server.log_text()
        assert "Traceback" not in server.log_text()
        assert c.find("Speed Ω").value == pytest.approx(1.0)  # the defaults
        loop.run(c.set_value(c.find("Speed Ω").uuid, 1.456))  # the next write replaces the bad file
        assert loop.wait(lambda: state.is_file() and not state.is_symlink() and "1.456" in state.read_text(), 30)
        saved = json.loads(state.read_text())["state"]
        assert saved["preset"] == "cnh-28-43"  # not ../../../etc/passwd written back
        assert not server.log_errors(), server.log_errors()
    finally:
        loop.close()
        server.stop()


@pytest.mark.timeout(300)
def test_named_settings_are_kept_beside_the_state_file_across_a_restart(tmp_path):
    state = tmp_path / "room.json"
    listed = tmp_path / "room.saved-settings.json"
    server = bench_load.Server("--no-animation", "--state-file", str(state))
    loop = vc.Loop()
    try:
        (c,) = vc.connect_many(loop, server.url, 1)
        loop.run(c.set_value(c.find("Torque (N m)").uuid, 333.0))
        loop.run(c.set_value(c.find("Setting name").uuid, "lecture A"))
        loop.run(c.click(c.find("Save setting").uuid))
        assert loop.wait(lambda: listed.is_file() and "lecture A" in listed.read_text(), 30)
        assert "torque_Nm = 333.0" in json.loads(listed.read_text())["saved_settings"][0]["setting_toml"]
    finally:
        loop.close()
        server.stop()
    server = bench_load.Server("--no-animation", "--state-file", str(state))
    loop = vc.Loop()
    try:
        (c,) = vc.connect_many(loop, server.url, 1)
        assert tuple(c.find("Saved settings").props.get("options")) == ("—", "lecture A")
        assert not server.log_errors(), server.log_errors()
    finally:
        loop.close()
        server.stop()
    listed.write_text("{broken")  # a bad list file: named in one line, left as it is
    server = bench_load.Server("--no-animation", "--state-file", str(state))
    try:
        warnings = [ln for ln in server.log_text().splitlines() if "saved settings file" in ln]
        assert len(warnings) == 1 and "not UTF-8 JSON" in warnings[0] and "left as it is" in warnings[0]
        assert listed.read_text() == "{broken"
    finally:
        server.stop()
