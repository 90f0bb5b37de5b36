"""run_dashboard.py arguments: clear errors and exit code 2, a busy port is an error, a warning off loopback."""
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run(*args, timeout=60):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(ROOT / ".numba_cache"))
    return subprocess.run([sys.executable, str(ROOT / "run_dashboard.py"), *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("args, message", [
    (["--port", "70000"], "--port must be in 1..65535"),
    (["--port", "abc"], "invalid int value"),
    (["--preset", "no-such-preset"], "unknown preset 'no-such-preset'"),
    (["--preset", "missing-file.toml"], "file not found"),
    (["--speed", "nan"], "--speed must be finite"),
    (["--speed", "-1"], "--speed must be >= 0.05"),
    (["--bogus"], "unrecognized arguments"),
])
def test_bad_arguments_exit_2_with_one_clear_line(args, message):
    r = run(*args)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr and "Traceback" not in r.stderr


def test_bad_preset_file_is_reported(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n[operating]\ntorque_Nm = -5\n")
    r = run("--preset", str(bad))
    assert r.returncode == 2 and "bad.toml" in r.stderr and "Traceback" not in r.stderr


def test_busy_port_is_an_error_and_other_hosts_warn():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        r = run("--port", str(port))
        assert r.returncode == 2 and f"{port} is already in use" in r.stderr
        r = run("--host", "0.0.0.0", "--port", str(port))  # the wildcard address overlaps the busy loopback port
        assert "WARNING" in r.stderr and "CONTROL" in r.stderr
        assert r.returncode == 2 and "already in use" in r.stderr


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _start(*args, **popen):
    """run_dashboard.py started, read up to its 'dashboard on' line; returns (process, lines read)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(ROOT / ".numba_cache"), PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, str(ROOT / "run_dashboard.py"), "--port", str(_free_port()),
                             "--no-animation", *args], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, **popen)
    out = []
    for line in proc.stdout:
        out.append(line)
        if "spurdyn dashboard on" in line:
            break
    return proc, "".join(out)


def _ignore_sigint():  # what a shell does to a program it starts in the background (a CI runner's `cmd &`)
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def test_exported_setting_file_starts_the_dashboard_where_it_was(tmp_path):
    import signal

    from dashboard.settings import case_from_settings, settings_from_case
    from dashboard.export import setting_toml
    from solver.case_io import load_case

    base = load_case("cnh-28-43")
    s = settings_from_case(base, "cnh-28-43", 1.234).replace(seed=77, sweep_points=40)
    path = tmp_path / "lecture.toml"
    path.write_text(setting_toml(case_from_settings(base, s), s))
    proc, out = _start("--preset", str(path))
    try:
        assert "preset file: lecture.toml, Ω = 1.234" in out, out
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)


@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_ctrl_c_and_sigterm_stop_the_server_cleanly_even_when_sigint_was_inherited_ignored(signame):
    import signal

    proc, out = _start(preexec_fn=_ignore_sigint)
    try:
        assert "spurdyn dashboard on" in out, out
        proc.send_signal(getattr(signal, signame))
        rest, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, rest
    assert "Server stopped" in rest and "Traceback" not in rest, rest


def test_exported_setting_reproduces_the_dashboard_solve_through_the_solver_cli(tmp_path):
    import json

    from dashboard.settings import case_from_settings, settings_from_case
    from dashboard.export import read_dashboard_comments, setting_toml
    from dashboard.jobs import PointRequest, point
    from solver.case_io import load_case

    base = load_case("cnh-28-43")
    s = settings_from_case(base, "cnh-28-43", 1.3).replace(seed=5, torque_Nm=420.0)
    case = case_from_settings(base, s)
    path = tmp_path / "setting.toml"
    path.write_text(setting_toml(case, s))
    speed = read_dashboard_comments(path.read_text())["speed"]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(ROOT / ".numba_cache"))
    r = subprocess.run([sys.executable, "-m", "solver", "simulate", str(path), "--speed", repr(speed), "--json",
                        str(tmp_path / "out.json")], cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    cli = json.loads((tmp_path / "out.json").read_text())
    mine = point(PointRequest(case, speed)).response  # what the dashboard showed for this setting
    assert cli["max"] == mine.max and cli["min"] == mine.min and cli["period"] == mine.period


def test_port_check_resolves_the_host():
    from dashboard.app import port_is_free
    from solver.validation import InputError

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        assert not port_is_free("127.0.0.1", s.getsockname()[1])
        assert not port_is_free("localhost", s.getsockname()[1])  # every address it resolves to is tried
    with pytest.raises(InputError, match="cannot be resolved"):
        port_is_free("no-such-host.invalid", 8080)
