"""Issue 13: warm at first start (kernels cached by the install step, honest progress, read-only installs) and the
3D animation never in the way of an answer (no scene message while a request is on its way)."""
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from dashboard.case_library import CaseLibrary
from dashboard.session import Lanes, Session
from dashboard.worker import Event
from fake_gui import FakeClient, FakeGears, FakeGui, FakeLane

ROOT = Path(__file__).resolve().parents[1]


# --- the 3D animation holds while an answer is on its way ---------------------------------------------------------
class _Handle:
    def __init__(self, log, name, **kw):
        self._log, self._name = log, name
        self.__dict__.update({k: kw.get(k) for k in ("visible", "color", "colors", "text")})

    def __setattr__(self, key, value):
        if not key.startswith("_"):
            self._log.append((time.monotonic(), self._name, key))
        object.__setattr__(self, key, value)

    def remove(self):
        pass


class _RecordingScene:
    """viser's scene API as far as GearScene uses it; every property assignment (a scene message) is logged."""

    def __init__(self):
        self.log = []

    def _add(self, name, *args, **kw):
        return _Handle(self.log, name, **kw)

    add_frame = add_mesh_simple = add_line_segments = add_label = _add


def _pair():
    from solver.case_io import load_case

    return load_case("cnh-28-43").pair


def _wait_for(pred, timeout=20.0):
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if pred():
            return True
        time.sleep(0.02)
    return False


def test_scene_sends_no_orientation_while_held_and_resumes_after():
    from dashboard.scene3d import GearScene

    scene = _RecordingScene()
    gs = GearScene(scene, fps=50)
    gs.set_pair(_pair())
    gs.start()
    try:
        wxyz = lambda: [e for e in scene.log if e[2] == "wxyz"]  # noqa: E731
        n0 = len(wxyz())
        assert _wait_for(lambda: len(wxyz()) > n0 + 4), "the animation does not run"
        gs.hold(seconds=30.0)
        t_held = time.monotonic()
        time.sleep(0.6)  # 30 frame periods at 50 fps
        assert [e for e in wxyz() if e[0] > t_held] == [], "orientation messages sent while a request is on its way"
        assert gs.held
        gs.resume(after_s=0.2)
        t_resumed = time.monotonic()
        assert _wait_for(lambda: any(e[0] > t_resumed for e in wxyz())), "the animation did not resume"
        first = min(e[0] for e in wxyz() if e[0] > t_resumed)
        assert first >= t_resumed + 0.2, "resumed before the browser could apply the answer"
    finally:
        gs.stop()


def test_a_hold_lapses_by_itself():
    from dashboard.scene3d import GearScene

    scene = _RecordingScene()
    gs = GearScene(scene, fps=50)
    gs.set_pair(_pair())
    gs.hold(seconds=0.2)  # an answer that never comes
    gs.start()
    try:
        t0 = time.monotonic()
        assert _wait_for(lambda: any(e[0] > t0 and e[2] == "wxyz" for e in scene.log))
        assert not gs.held
    finally:
        gs.stop()


def test_a_new_gear_pair_gets_its_pose_even_while_held():
    from dashboard.scene3d import GearScene

    scene = _RecordingScene()
    gs = GearScene(scene, fps=50)
    gs.hold(seconds=30.0)  # a preset switch is also a request on its way
    gs.set_pair(_pair())
    assert any(e[1] == "/gears/wheel" and e[2] == "wxyz" for e in scene.log)


@pytest.fixture
def make():
    made = []

    def build(ready=None):
        gui, gears, lanes = FakeGui(), FakeGears(), {}

        def lanes_factory(on_point, on_sweep):
            lanes["point"], lanes["sweep"] = FakeLane(on_point), FakeLane(on_sweep)
            if ready is not None:
                lanes["point"].ready = ready
            return Lanes(lanes["point"], lanes["sweep"])

        s = Session(gui=gui, scene=None, atomic=None, library=CaseLibrary(), preset="cnh-28-43", speed=1.0,
                    lanes_factory=lanes_factory, gears=gears)
        made.append(s)
        assert s.inbox.wait_idle()
        return s, gui, lanes["point"], gears

    yield build
    for s in made:
        s.close()


def _answer_latest(s, lane):
    from dashboard.jobs import point

    gen, _, req = lane.jobs[-1]
    lane.answer(gen, point(req))
    assert s.inbox.wait_idle(10.0)


def test_session_holds_the_animation_from_request_to_drawn_answer(make):
    s, gui, pl, gears = make()
    assert gears.held and gears.holds == 2  # the first point request and the first sweep are on their way
    _answer_latest(s, pl)
    assert not gears.held
    gui.input("Speed Ω").user_sets(1.3, FakeClient())
    assert s.inbox.wait_idle()
    assert gears.held and gears.holds == 3
    _answer_latest(s, pl)
    assert not gears.held and gears.responses  # drawn, then resumed


def test_a_sweep_holds_the_animation_until_its_fine_pass_is_drawn(make):
    import dataclasses

    from dashboard.jobs import SweepRequest, sweep

    s, gui, pl, gears = make()
    _answer_latest(s, pl)
    gui.input("Apply sweep settings").user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    assert gears.held
    sl = s.lanes.sweep
    gen, _, _ = sl.jobs[-1]
    bundle = sweep(SweepRequest(s.case, 0.8, 1.4, 6, "forward", False), None)
    sl.on_event(Event("partial", gen=gen, result=dataclasses.replace(bundle, final=False)))
    assert s.inbox.wait_idle()
    assert gears.held  # the coarse pass is drawn, the fine one is on its way
    sl.answer(gen, bundle)
    assert s.inbox.wait_idle()
    assert not gears.held


# --- warm at first start ------------------------------------------------------------------------------------------
def test_countdown_while_the_solver_compiles_then_ready(make, monkeypatch):
    from dashboard.worker import Event
    from solver import precompile

    # a known estimate: this machine's measured one may be under a second, and past before the page is read
    monkeypatch.setattr(precompile, "estimate", lambda: precompile.Estimate(False, 60.0, "a test's estimate"))
    ready = threading.Event()
    s, gui, pl, _ = make(ready=ready)
    # the estimate is read on the countdown's own thread (it imports numba), then shown through the inbox
    assert _wait_for(lambda: " s left" in gui.markdowns[1].content), gui.markdowns[1].content
    text = gui.markdowns[1].content
    assert "compiling the solver" in text or "loading the compiled solver" in text
    ready.set()
    pl.on_event(Event("ready", seconds=1.0))
    assert s.inbox.wait_idle()
    time.sleep(1.5)  # a countdown tick after "ready" must not bring the countdown back
    assert s.inbox.wait_idle()
    text = gui.markdowns[1].content
    assert "solver ready" in text and "left" not in text and "compiling" not in text


def test_no_countdown_when_the_lane_is_ready(make):
    ready = threading.Event()
    ready.set()
    s, gui, *_ = make(ready=ready)
    assert s._warmup is None and "compiling" not in gui.markdowns[1].content


def test_estimate_text_never_counts_below_zero():
    from solver.precompile import Estimate

    e = Estimate(cached=False, seconds=12.0, basis="measured here")
    assert e.text(0.0).startswith("compiling the solver, 12 s left")
    late = e.text(20.0)
    assert "left" not in late and "taking longer than the 12 s expected" in late and "20 s so far" in late
    assert Estimate(True, 2.0, "x").text(0.0).startswith("loading the compiled solver")
    assert "taking longer than expected (under 1 s)" in Estimate(True, 0.3, "x").text(2.0)


def test_kernels_cached_follows_the_stale_cache_stamp(tmp_path, monkeypatch):
    from solver import precompile
    from solver.precompile import warm_kernels

    warm_kernels()  # the session's cache (tests/conftest.py) holds them now
    folder = precompile.cache_folder()
    from solver.rk4 import prepare

    assert folder == Path(prepare._cache._cache_path)  # the numba-free path is numba's own
    assert folder is not None and precompile.kernels_cached()
    copy = tmp_path / "cache"
    shutil.copytree(folder, copy)
    monkeypatch.setattr(precompile, "cache_folder", lambda: copy)
    assert precompile.kernels_cached()
    (copy / "solver-kernels.sha1").write_text("an edit of a kernel module")  # what solver.jit's guard compares
    assert not precompile.kernels_cached()
    shutil.copy(folder / "solver-kernels.sha1", copy / "solver-kernels.sha1")
    for f in copy.glob("rk4.*.nbi"):  # an index older than its source: numba recompiles that module
        os.utime(f, (0, 0))
    assert not precompile.kernels_cached()


def test_record_then_estimate_uses_the_measured_time(tmp_path, monkeypatch):
    from solver import precompile

    monkeypatch.setattr(precompile, "cache_folder", lambda: tmp_path)
    monkeypatch.setattr(precompile, "kernels_cached", lambda: False)
    precompile.record(42.0, cached=False, load_average=os.getloadavg()[0])
    e = precompile.estimate()
    assert not e.cached and "measured here" in e.basis
    assert 42.0 * 0.5 < e.seconds < 42.0 * 2  # the load scaling between two readings a moment apart


@pytest.mark.skipif(os.geteuid() != 0 or shutil.which("setpriv") is None,
                    reason="needs root to run the check as an unprivileged user (root ignores file permissions)")
def test_read_only_install_compiles_in_memory(tmp_path):
    """A read-only install: the source tree, NUMBA_CACHE_DIR (with a prebuilt cache in it) and the home folder
    are not writable by the user (nobody). Before: numba raised "no locator available" at import."""
    from solver.precompile import cache_folder, warm_kernels

    warm_kernels()
    ro_cache = tmp_path / "cache"
    shutil.copytree(cache_folder().parent, ro_cache)
    for p in [ro_cache, *ro_cache.rglob("*")]:
        p.chmod(0o555 if p.is_dir() else 0o444)
    tmp_path.chmod(0o755)
    code = ("import solver.jit as j, solver.simulate, solver.sweep\n"
            "from solver.coefficients import regime_of\n"
            "assert regime_of(0.7) == 1 and regime_of(0.0) == 0 and regime_of(-0.7) == -1\n"
            "print('CACHING', j.CACHING)\n")
    env = dict(PATH=os.environ.get("PATH", ""), HOME="/nonexistent", NUMBA_CACHE_DIR=str(ro_cache),
               PYTHONPATH=str(ROOT), PYTHONDONTWRITEBYTECODE="1")
    before = sorted(p.name for p in ro_cache.rglob("*"))
    r = subprocess.run(["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", sys.executable, "-c", code],
                       cwd="/", env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "CACHING False" in r.stdout
    assert sorted(p.name for p in ro_cache.rglob("*")) == before  # the stale-cache guard deleted nothing
