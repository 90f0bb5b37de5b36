"""The presenter key against a guesser, over the wire (issue 10 item 3): the lock-out holds across reconnects and
per remote address (two addresses on loopback: 127.0.0.1 and 127.0.0.x), a server-wide budget bounds many
addresses, and the key never reaches a log file or a solver process's environment."""
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load  # noqa: E402
import viser_client as vc  # noqa: E402

KEY = "k9vq-wire-test-7hmx"


def guess(loop, url, key, source_ip=None) -> str:
    """One fresh connection from ``source_ip``: type ``key``, press Unlock; the panel's answer."""
    async def go():
        c = await vc.RawClient(url, source_ip=source_ip).connect()
        try:
            await vc.wait_until(lambda: c.has(bench_load.KEY_LABEL), 30)
            role = [x for x in c.components.values() if x.type == "GuiMarkdownMessage" and "Viewing" in x.text]
            await c.set_value(c.find(bench_load.KEY_LABEL).uuid, key)
            await c.click(c.find(bench_load.UNLOCK_LABEL).uuid)
            answered = lambda: any(("Not accepted" in x.text or "have control" in x.text) for x in c.components.values()
                                   if x.type == "GuiMarkdownMessage")
            await vc.wait_until(answered, 20)
            texts = [x.text for x in c.components.values() if x.type == "GuiMarkdownMessage"
                     and ("Not accepted" in x.text or "have control" in x.text)]
            return texts[0] if texts else (role[0].text if role else "")
        finally:
            await c.close()
    return loop.run(go(), timeout=60)


@pytest.fixture(scope="module")
def server():
    s = bench_load.Server("--no-animation", "--mode", "shared", env={"SPURDYN_PRESENTER_KEY": KEY})
    yield s
    s.stop()


def test_lockout_holds_across_reconnects_and_not_for_another_address(server):
    loop = vc.Loop()
    try:
        answers = [guess(loop, server.url, f"wrong-{i}", "127.0.0.1") for i in range(4)]  # 4 connections
        assert all("wrong key" in a for a in answers), answers
        assert "try again in" in answers[3]  # the 4th wrong key from this address locks it
        # A 5th connection from the same address, with the RIGHT key: refused unchecked (was: a fresh count).
        again = guess(loop, server.url, KEY, "127.0.0.1")
        assert "try again in" in again and "have control" not in again
        assert re.search(r"try again in \d+ s", again)
        # Another remote address is not locked out by the first one.
        assert "have control" in guess(loop, server.url, KEY, "127.0.0.2")
        assert not server.log_errors(), server.log_errors()
    finally:
        loop.close()


def test_many_addresses_meet_the_server_wide_budget(server):
    loop = vc.Loop()
    try:
        fresh_refused = None
        for i in range(3, 40):  # each address spends its 3 free wrong keys; 30 empty the server-wide bucket
            ip = f"127.0.0.{i}"
            first = guess(loop, server.url, f"nope-{i}", ip)
            if "try again in" in first and "wrong key" not in first:
                fresh_refused = ip  # a fresh address's very first key was not even checked
                break
            for j in range(2):
                guess(loop, server.url, f"nope-{i}-{j}", ip)
        assert fresh_refused is not None
        assert KEY not in server.log_text()
    finally:
        loop.close()


def _children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            out += [int(x) for x in (task / "children").read_text().split()]
        except OSError:
            pass
    return out


def test_solver_processes_do_not_inherit_the_key(server):
    deadline = time.monotonic() + 60
    kids = []
    while time.monotonic() < deadline and not kids:
        kids = _children(server.proc.pid)
        time.sleep(0.2)
    assert kids, "the server has no solver processes"
    seen = 0
    for pid in kids:  # multiprocessing spawn: a resource tracker and the solver workers
        try:
            env = Path(f"/proc/{pid}/environ").read_bytes()
        except OSError:
            continue
        seen += 1
        assert b"SPURDYN_PRESENTER_KEY" not in env and KEY.encode() not in env
    assert seen


def test_generated_key_never_goes_to_a_redirected_output(tmp_path):
    """No terminal (a new session, output to a file): the key is not written there; the server says why."""
    log = tmp_path / "server.log"
    port = bench_load.free_port()
    env = dict(os.environ, NUMBA_CACHE_DIR=str(ROOT / ".numba_cache"), PYTHONUNBUFFERED="1")
    env.pop("SPURDYN_PRESENTER_KEY", None)
    with open(log, "w") as out:
        proc = subprocess.Popen([sys.executable, str(ROOT / "run_dashboard.py"), "--no-animation", "--port",
                                 str(port), "--presenter-key", "auto"], cwd=ROOT, env=env, stdout=out,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)
        try:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline and proc.poll() is None and "dashboard on" not in log.read_text():
                time.sleep(0.2)
        finally:
            if proc.poll() is None:
                proc.terminate()
            proc.wait(30)
    text = log.read_text()
    assert "Presenter key:" not in text
    assert not re.search(r"\b[a-z2-9]{4}(-[a-z2-9]{4}){2,}\b", text), text
    assert proc.returncode == 2 and "there is none" in text, text


def test_key_on_the_command_line_is_refused():
    r = subprocess.run([sys.executable, str(ROOT / "run_dashboard.py"), "--presenter-key", "my-secret-key-123"],
                       cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "ps" in r.stderr and "my-secret-key-123" not in r.stderr + r.stdout
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_key_file(tmp_path):
    from dashboard.classroom.key_source import read_key_file
    from solver.validation import InputError

    good = tmp_path / "key"
    good.write_text("abcd-efgh-jkmn\n")
    assert read_key_file(str(good)) == "abcd-efgh-jkmn"
    big = tmp_path / "big"
    big.write_text("x" * 5000)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    zero = tmp_path / "zero"
    zero.symlink_to("/dev/zero")
    short = tmp_path / "short"
    short.write_text("abc\n")
    for path, why in ((big, "bytes"), (fifo, "not a regular file"), (zero, "not a regular file"),
                      (tmp_path, "directory"), (tmp_path / "missing", "not found"), (short, "at least")):
        with pytest.raises(InputError, match=why):
            read_key_file(str(path))
