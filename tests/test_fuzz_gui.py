"""Fuzzing the dashboard's GUI over the wire: every numeric field (and the dropdowns) with NaN, ±inf, negative,
zero, huge, strings, None, lists; sent as raw GuiUpdateMessages (what any browser, or a script, can send).

After each bad value: the server process lives, the client stays connected, nothing in the server log looks like
an exception, and a value that is out of range shows a message in the status line naming the field. At the end a
valid value still produces a new plot (the server keeps serving). The counts are printed for the report.
"""
import sys
import re
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load  # noqa: E402
import viser_client as vc  # noqa: E402

BAD = [float("nan"), float("inf"), float("-inf"), -1.0, 0.0, 1e308, -1e308, "abc", "nan", "", None, [1, 2], True,
       {"x": 1}]
# label → (kind, button that applies it or None). Values are checked when applied.
NUMERIC = {
    "Torque (N m)": None, "Damping ratio ζ": None, "Speed Ω": None, "Involute tolerance (µm)": None, "Seed": None,
    "From Ω": "Apply sweep settings", "To Ω": "Apply sweep settings", "Points": "Apply sweep settings",
    "Speed from diagram Ω": "Go to this speed", "Slow motion (mesh cycles/s)": None, "DTE magnification ×": None,
}
DROPDOWNS = {"Preset": ["no-such-preset", "", "x" * 3000], "ISO 1328 grade": ["grade 99", "", "custom x"],
             "Direction": ["sideways", ""], "Notable speeds": ["Ω = abc", "max: Ω = 99 x", ""]}


@pytest.fixture(scope="module")
def server():
    s = bench_load.Server("--no-animation")
    yield s
    s.stop()


def _refusals(markdown: str) -> set[str]:
    return set(re.findall(r"Refused: [^<]*", markdown))


@pytest.mark.slow  # 37 s (CI runs it; the default suite reached 9 min 52 s in a fresh clone)
@pytest.mark.timeout(420)
def test_gui_fuzz_over_the_wire(server):
    loop = vc.Loop()
    try:
        (client,) = vc.connect_many(loop, server.url, 1)
        bench_load.wait_first_plot(loop, [client])
        originals = {lab: client.find(lab).value for lab in list(NUMERIC) + list(DROPDOWNS)}
        cases = crashes = 0
        unclear = []
        for label, apply in NUMERIC.items():
            comp = client.find(label)
            for v in BAD:
                cases += 1
                n_md = len(client.markdown_updates)
                refused_before = _refusals(loop.call(client.status))
                loop.run(client.set_value(comp.uuid, v))
                time.sleep(0.15)
                if apply:
                    loop.run(client.click(client.find(apply).uuid))
                    time.sleep(0.15)
                if server.proc.poll() is not None or client.closed:
                    crashes += 1
                    break
                finite_bad = isinstance(v, float) and (v != v or abs(v) == float("inf") or v < 0 or abs(v) > 1e6)
                if finite_bad and label not in ("Slow motion (mesh cycles/s)", "DTE magnification ×"):
                    deadline = time.monotonic() + 10.0  # the message may take a moment on a loaded machine
                    while True:
                        st = loop.call(client.status)
                        shown = loop.call(lambda: [m for _, _, m in client.markdown_updates[n_md:]])
                        # a refusal line this value caused (not one left from the previous value) must be shown
                        if any(_refusals(m) - refused_before for m in shown):
                            break
                        if time.monotonic() > deadline:
                            unclear.append((label, v, st[-120:]))
                            break
                        time.sleep(0.1)
            loop.run(client.set_value(comp.uuid, originals[label]))  # put it back for the next field
            if apply:
                loop.run(client.click(client.find(apply).uuid))
        for label, values in DROPDOWNS.items():
            comp = client.find(label)
            for v in values + BAD[:4]:
                cases += 1
                loop.run(client.set_value(comp.uuid, v))
                time.sleep(0.15)
                if server.proc.poll() is not None or client.closed:
                    crashes += 1
                    break
            loop.run(client.set_value(comp.uuid, originals[label]))
        # Still serving: a valid speed gives a new time-history figure.
        n0 = len(client.plot_updates)
        loop.run(client.set_value(client.find("Speed Ω").uuid, 1.357))

        async def fresh():
            return await vc.wait_until(lambda: any("Ω = 1.357" in t for _, _, t in client.plot_updates[n0:]), 60)
        served = loop.run(fresh(), timeout=90)
        errors = server.log_errors()
        print(f"\nGUI fuzz: {cases} cases, {crashes} crashes (server or connection died), "
              f"{len(unclear)} out-of-range values without a status message, {len(errors)} error lines in the log")
        for line in errors[:15]:
            print("  log:", line[:200])
        for u in unclear[:10]:
            print("  unclear:", u)
        assert crashes == 0 and served
        assert not unclear
        assert not errors, errors[:10]
    finally:
        loop.close()


@pytest.mark.timeout(180)
def test_refused_value_stays_shown_until_the_inputs_change(server):
    """A value the server refused (the widget snaps back) keeps its message when Apply re-runs the same settings;
    a valid change clears it. Before, the re-run's 'sweep done' wiped the message within milliseconds."""
    loop = vc.Loop()
    try:
        (client,) = vc.connect_many(loop, server.url, 1)
        bench_load.wait_first_plot(loop, [client])
        points, apply = client.find("Points"), client.find("Apply sweep settings")
        original = points.value

        loop.run(client.set_value(points.uuid, float("nan")))
        assert loop.wait(lambda: "Refused: Sweep points" in client.status(), 60), client.status()
        n_md = len(client.markdown_updates)
        loop.run(client.click(apply.uuid))  # re-runs the unchanged sweep settings (answered from the cache)
        assert loop.wait(lambda: "sweep done" in client.status() and len(client.markdown_updates) > n_md, 60)
        time.sleep(0.5)
        assert "Refused: Sweep points must be a whole number" in loop.call(client.status)
        loop.run(client.set_value(points.uuid, float(original) + 2))  # a valid new value, then Apply
        loop.run(client.click(apply.uuid))
        assert loop.wait(lambda: "Refused" not in client.status(), 60), client.status()
        loop.run(client.set_value(points.uuid, original))
        loop.run(client.click(apply.uuid))
    finally:
        loop.close()
