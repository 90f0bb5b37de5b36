"""The CLI contract: `python -m solver simulate|sweep MODEL ...`, JSON/CSV outputs, bad input -> exit 2."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASE = Path(__file__).parent / "data" / "core_case.toml"


def run(*args):
    """The real command line, in a subprocess."""
    return subprocess.run([sys.executable, "-m", "solver", *map(str, args)], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


class _Result:
    def __init__(self, returncode, stderr):
        self.returncode, self.stderr = returncode, stderr


def run_inprocess(capsys, *args):
    """The same entry point as `python -m solver` (solver.cli.main), without starting an interpreter."""
    from solver.cli import main

    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:  # argparse errors
        code = exc.code
    return _Result(code, capsys.readouterr().err)


def toml(tmp_path, body):
    p = tmp_path / "m.toml"
    p.write_text("[dimensionless]\n" + body)
    return p


def test_simulate_json_and_csv(tmp_path):
    out, csv = tmp_path / "s.json", tmp_path / "s.csv"
    r = run("simulate", CASE, "--speed", 1.2, "--json", out, "--csv", csv)
    assert r.returncode == 0, r.stderr
    d = json.loads(out.read_text())
    for key in ("tau", "x", "dx", "poincare", "max", "min", "rms", "period"):
        assert key in d
    assert d["period"] == 1 and len(d["tau"]) == len(d["x"])
    assert csv.read_text().splitlines()[0] == "tau,x,dx,z,error,contact"


def test_simulate_of_a_diverging_response_writes_its_status(tmp_path):
    """A response that grows without bound is a result (status "diverged" in the JSON, exit 0) with one line on
    stderr, not an input error (exit 2)."""
    out = tmp_path / "d.json"
    model = toml(tmp_path, "damping_ratio = 0.005\nload = 0.05\nstiffness = [[0.5, 0.0]]\n")
    r = run("simulate", model, "--speed", 1.8, "--json", out)
    assert r.returncode == 0, r.stderr
    d = json.loads(out.read_text())
    assert d["status"] == "diverged" and d["max"] is None and d["period"] is None
    assert "grows without bound at speed 1.8" in d["message"]
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: the response grows without bound at speed 1.8")
    assert r.stdout == ""


def test_sweep_json_and_overrides(tmp_path):
    out, csv = tmp_path / "w.json", tmp_path / "w.csv"
    r = run("sweep", CASE, "--from", 0.5, "--to", 2.0, "--points", 12, "--direction", "backward",
            "--damping", 0.03, "--errors", "off", "--json", out, "--csv", csv)
    assert r.returncode == 0, r.stderr
    d = json.loads(out.read_text())
    for key in ("speed", "max", "min", "rms", "poincare", "period", "direction"):
        assert key in d
    assert d["direction"] == "backward" and d["speed"][0] == 2.0 and len(d["speed"]) == 12
    assert all(p is None or isinstance(p, int) for p in d["period"])
    assert d["model"]["damping_ratio"] == 0.03 and d["model"]["error"] == []
    assert len(csv.read_text().splitlines()) == 13


BAD = [
    ("damping_ratio = -0.1\nload = 0.1\n", [], "damping_ratio"),
    ("damping_ratio = 0.02\nload = 0.0\n", [], "load"),
    ("damping_ratio = 0.02\nload = -1.0\n", [], "load"),
    ("damping_ratio = 0.02\nload = 0.1\nstiffness = [[0.7, 0.0], [0.5, 3.14159]]\n", [], "stiffness"),
    ("damping_ratio = 0.02\nload = nan\n", [], "load"),
    ("damping_ratio = 0.02\nload = 0.1\ndampng = 3\n", [], "dampng"),
    ("damping_ratio = 0.02\nload = 0.1\n", ["--damping", "-0.5"], "--damping"),
    ("damping_ratio = 0.02\nload = 0.1\n", ["--damping", "nan"], "--damping"),
    ("damping_ratio = 0.02\nload = 0.1\n", ["--torque", "100"], "--torque"),
]


@pytest.mark.parametrize("body,extra,field", BAD)
def test_bad_model_input_exit_2(tmp_path, capsys, body, extra, field):
    r = run_inprocess(capsys, "simulate", toml(tmp_path, body), "--speed", 1.0, *extra)
    assert r.returncode == 2
    assert field in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("body,args,field", [
    ("damping_ratio = -0.1\nload = 0.1\n", ["--speed", 1.0], "damping_ratio"),
    ("damping_ratio = 0.02\nload = 0.1\nstiffness = [[0.7, 0.0], [0.5, 3.14159]]\n", ["--speed", 1.0], "stiffness"),
    ("damping_ratio = 0.02\nload = 0.1\n", ["--speed", 0], "--speed"),
])
def test_bad_input_exit_2_subprocess(tmp_path, body, args, field):
    """The same through a real `python -m solver` process: exit code 2, one line, no traceback."""
    r = run("simulate", toml(tmp_path, body), *args)
    assert r.returncode == 2
    assert field in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("args,field", [
    (["simulate", CASE, "--speed", 0], "--speed"),
    (["simulate", CASE, "--speed", -1.2], "--speed"),
    (["simulate", CASE, "--speed", "nan"], "--speed"),
    (["sweep", CASE, "--from", 0, "--to", 2], "--from"),
    (["sweep", CASE, "--from", 0.5, "--to", -2], "--to"),
    (["sweep", CASE, "--from", 0.5, "--to", 2, "--points", 0], "--points"),
    (["simulate", "missing_model.toml", "--speed", 1], "MODEL"),
])
def test_bad_speed_input_exit_2(capsys, args, field):
    r = run_inprocess(capsys, *args)
    assert r.returncode == 2
    assert field in r.stderr and "Traceback" not in r.stderr


def test_no_output_left_on_error(tmp_path, capsys):
    out = tmp_path / "x.json"
    r = run_inprocess(capsys, "simulate", CASE, "--speed", -1, "--json", out)
    assert r.returncode == 2 and not out.exists()


def test_the_command_line_uses_the_installed_kernel_cache():
    """`python -m solver` without NUMBA_CACHE_DIR reads the cache the install step compiled (the checkout's
    .numba_cache) instead of compiling every kernel again; a variable already set is kept."""
    import os

    probe = ("import os, runpy, sys\nsys.argv = ['solver', '--help']\ntry:\n    runpy.run_module('solver', "
             "run_name='__main__')\nexcept SystemExit:\n    pass\nprint(os.environ.get('NUMBA_CACHE_DIR'))\n")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    installed = str(ROOT / ".numba_cache") if (ROOT / ".numba_cache").is_dir() else "None"  # (make's install step)
    for given, want in ((None, installed), ("/tmp/elsewhere", "/tmp/elsewhere")):
        if given:
            env["NUMBA_CACHE_DIR"] = given
        out = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, env=env, capture_output=True, text=True,
                             timeout=120)
        assert out.stdout.strip().splitlines()[-1] == want
