"""The CLI's promise under hostile input (issue 10 item 12): one line naming the field, exit 2, nothing written.

Each case runs ``python -m solver`` in a child with a 3 GB address-space limit (before the fix, tiny speeds, a huge
--smoothing and /dev/zero as a preset ended in MemoryError tracebacks after filling the memory)."""
import os
import resource
import socket
import subprocess
import sys
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LIMIT_BYTES = 3 << 30


def _limit():
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT_BYTES, LIMIT_BYTES))


def solver(*argv, timeout_s=120) -> subprocess.CompletedProcess:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(ROOT / ".numba_cache"))
    return subprocess.run([sys.executable, "-m", "solver", *map(str, argv)], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=timeout_s, preexec_fn=_limit)


def refused(r, *words) -> str:
    """Assert the promise and return the message."""
    assert r.returncode == 2, (r.returncode, r.stderr[-600:])
    assert "Traceback" not in r.stderr, r.stderr[-600:]
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr[-600:]
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def test_non_utf8_toml(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"\xff\xfe[dimensionless]\n")
    refused(solver("simulate", bad, "--speed", "1"), "MODEL", "UTF-8", "bad.toml")


def test_deeply_nested_toml(tmp_path):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    refused(solver("simulate", deep, "--speed", "1"), "MODEL", "nested too deeply")
    deep2 = tmp_path / "deep-preset"  # no .toml suffix: read as a physical preset
    deep2.write_text(deep.read_text())
    refused(solver("simulate", deep2, "--speed", "1"), "PRESET", "nested too deeply")


def test_dev_zero_as_a_preset(tmp_path):
    refused(solver("simulate", "/dev/zero", "--speed", "1"), "PRESET", "not a regular file")
    link = tmp_path / "zero.toml"
    link.symlink_to("/dev/zero")
    refused(solver("simulate", link, "--speed", "1"), "MODEL", "not a regular file")


def test_output_to_a_directory(tmp_path):
    refused(solver("simulate", "cnh-28-43", "--speed", "1", "--json", tmp_path), "--json", "is a directory")
    refused(solver("errors", "cnh-28-43", "--json", tmp_path), "--json", "is a directory")


def test_output_to_an_unwritable_place():
    for place in ("/proc/spurdyn.json", "/sys/spurdyn.json"):  # unwritable even for root
        refused(solver("simulate", "cnh-28-43", "--speed", "1", "--json", place), "--json", "cannot be written")


def test_tiny_speed():
    msg = refused(solver("simulate", "cnh-28-43", "--speed", "1e-9"), "--speed", "at least")
    assert "1e-09" in msg
    refused(solver("sweep", "cnh-28-43", "--from", "1e-9", "--to", "1", "--points", "3"), "--from", "at least")


def test_huge_smoothing_runs_at_the_cost_of_the_papers(tmp_path):
    """α·2b = 1e12 once asked for 10^10 steps a mesh period and was refused; the adaptive step (solver/smooth.py)
    steps over the band as over a jump of the third derivative, so it costs what the paper's 3.1e4 costs and
    answers as the exact dead zone does."""
    import json

    out = {}
    for name, extra in (("exact", ()), ("sharp", ("--smoothing", "1e12"))):
        f = tmp_path / f"{name}.json"
        # a cold numba cache compiles the kernels in the child first (~100 s on this loaded 2-core machine)
        r = solver("simulate", "cnh-28-43", "--speed", "1", "--json", f, *extra, timeout_s=600)
        assert r.returncode == 0, r.stderr[-600:]
        out[name] = json.loads(f.read_text())
    assert out["sharp"]["status"] == "periodic" and out["sharp"]["period"] == out["exact"]["period"]
    assert abs(out["sharp"]["max"] - out["exact"]["max"]) < 1e-6


def test_reproduce_out_is_a_file(tmp_path):
    f = tmp_path / "report"
    f.write_text("x")
    refused(solver("reproduce", "--out", f, "--quick", "--no-progress"), "--out", "folder")
    assert f.read_text() == "x"


def test_json_is_not_written_when_csv_fails(tmp_path):
    out = tmp_path / "out.json"
    refused(solver("simulate", "cnh-28-43", "--speed", "1", "--json", out, "--csv", tmp_path), "--csv")
    assert not out.exists() and list(tmp_path.iterdir()) == []  # nothing, not even a temporary


def test_write_all_is_all_or_nothing(tmp_path):
    """A writer failing after another produced its file (disk full): neither appears, no temporary is left."""
    from solver.fileio import write_atomic
    from solver.cli.outputs import write_all
    from solver.validation import InputError

    def full_disk(path):
        raise OSError(28, "No space left on device")
    with pytest.raises(InputError, match="--csv cannot be written.*No space left"):
        write_all([("--json", tmp_path / "a.json", lambda p: write_atomic(p, "{}")),
                   ("--csv", tmp_path / "a.csv", full_disk)])
    assert list(tmp_path.iterdir()) == []
    write_all([("--json", tmp_path / "a.json", lambda p: write_atomic(p, "{}")), ("--csv", None, full_disk)])
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


MC = ["montecarlo", "cnh-28-43", "--realizations", "2", "--points", "4", "--workers", "1", "--no-progress"]


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_scheduler_closed_port():
    port = _closed_port()
    refused(solver(*MC, "--scheduler", f"tcp://127.0.0.1:{port}"), "--scheduler", f"127.0.0.1:{port}",
            "cannot connect")


def test_scheduler_malformed_address():
    for bad in ("tcp://127.0.0.1:notaport", "tcp://127.0.0.1:99999", "127.0.0.1", "tls://h:1"):
        refused(solver(*MC, "--scheduler", bad), "--scheduler", "tcp://HOST:PORT" if "99999" not in bad else "port")


def test_scheduler_that_never_answers():
    """A listener that accepts and stays silent: refused within the connect time, naming the address."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    port = srv.getsockname()[1]
    held = []
    stop = threading.Event()

    def accept():
        srv.settimeout(0.2)
        while not stop.is_set():
            try:
                held.append(srv.accept()[0])
            except OSError:
                pass
    t = threading.Thread(target=accept, daemon=True)
    t.start()
    try:
        r = solver(*MC, "--scheduler", f"tcp://127.0.0.1:{port}", "--connect-timeout-s", "2", timeout_s=90)
        refused(r, "--scheduler", f"127.0.0.1:{port}", "did not answer")
    finally:
        stop.set()
        t.join(5)
        for c in held:
            c.close()
        srv.close()
