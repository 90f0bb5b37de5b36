"""Presenter control in the shared mode, tested over the wire with raw viser clients (no browser).

A viewer without the key cannot change the shared state: not through its (disabled) widgets, not by sending
GuiUpdateMessages directly (with or without the camera message that makes it a viser "client"), not by sending
crafted properties like ``{"disabled": false}``. The key never reaches any client. The presenter can hand over.
"""
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_load  # noqa: E402
import viser_client as vc  # noqa: E402

KEY = "tq7x-presenter-9k2m"


@pytest.fixture(scope="module")
def room():
    server = bench_load.Server("--no-animation", "--mode", "shared", env={"SPURDYN_PRESENTER_KEY": KEY})
    loop = vc.Loop()
    clients = vc.connect_many(loop, server.url, 3)
    bare = vc.connect_many(loop, server.url, 1, camera=False)[0]  # never becomes a viser "client"
    bench_load.wait_first_plot(loop, clients + [bare])
    yield server, loop, clients, bare
    loop.close()
    server.stop()


def _value(loop, client, label):
    return loop.call(lambda: client.find(label).value)


def test_key_is_not_in_the_server_output_or_any_page(room):
    server, loop, clients, bare = room
    assert KEY not in server.log_text()
    for c in clients + [bare]:
        assert KEY not in loop.call(c.all_text)


def test_viewers_start_disabled_and_cannot_change_anything(room):
    server, loop, (presenter, viewer, other), bare = room
    torque0 = _value(loop, presenter, "Torque (N m)")
    speed0 = _value(loop, presenter, "Speed Ω")
    assert loop.call(lambda: viewer.find("Torque (N m)").props.get("disabled")) is True
    n_plots = len(presenter.plot_updates)
    for attacker in (viewer, bare):
        t = attacker.find("Torque (N m)").uuid
        s = attacker.find("Speed Ω").uuid
        loop.run(attacker.set_value(t, 123.0))
        loop.run(attacker.set_value(s, 2.345))
        loop.run(attacker.send({"type": "GuiUpdateMessage", "uuid": t, "updates": {"disabled": False}}))
        loop.run(attacker.send({"type": "GuiUpdateMessage", "uuid": t, "updates": {"label": "hacked"}}))
        loop.run(attacker.click(attacker.find("New gear set").uuid))
        loop.run(attacker.click(attacker.find("Apply sweep settings").uuid))
    time.sleep(2.0)
    for c in (presenter, other):
        assert _value(loop, c, "Torque (N m)") == torque0
        assert _value(loop, c, "Speed Ω") == speed0
        assert loop.call(lambda c=c: c.find("Torque (N m)").label) == "Torque (N m)"
        assert loop.call(lambda c=c: c.find("Torque (N m)").props.get("disabled")) is True
    assert not any("2.345" in title for _, _, title in presenter.plot_updates[n_plots:])
    # The attacker's own widgets were snapped back to the shared value.
    assert _value(loop, viewer, "Speed Ω") == speed0
    assert not server.log_errors()


def test_a_viewer_cannot_save_or_open_a_named_setting(room):
    server, loop, (presenter, viewer, other), bare = room
    for label in ("Setting name", "Save setting", "Saved settings", "Open"):  # shared inputs: disabled for viewers
        assert loop.call(lambda label=label: viewer.find(label).props.get("disabled")) is True, label
    for attacker in (viewer, bare):
        loop.run(attacker.set_value(attacker.find("Setting name").uuid, "hijack"))
        loop.run(attacker.click(attacker.find("Save setting").uuid))
    time.sleep(1.5)
    for c in (presenter, other):
        assert _value(loop, c, "Setting name") == ""
        assert tuple(loop.call(lambda c=c: c.find("Saved settings").props.get("options"))) == ("—",)
    assert not server.log_errors()


def test_wrong_key_then_presenter_controls_then_hands_over(room):
    server, loop, (presenter, viewer, other), bare = room
    loop.run(presenter.set_value(presenter.find("Presenter key").uuid, "wrong-key"))
    loop.run(presenter.click(presenter.find("Unlock").uuid))
    assert loop.wait(lambda: bool(presenter.markdown_containing("wrong key")))
    bench_load.unlock(loop, presenter, KEY)
    assert loop.wait(lambda: presenter.find("Torque (N m)").props.get("disabled") is False)
    assert viewer.find("Torque (N m)").props.get("disabled") is True  # only the presenter's page is unlocked
    n = len(viewer.plot_updates)
    loop.run(presenter.set_value(presenter.find("Speed Ω").uuid, 1.111))
    assert loop.wait(lambda: any("Ω = 1.111" in t for _, _, t in viewer.plot_updates[n:]), 60)
    # Hand over to the viewer: it gets control, the former presenter loses it.
    options = loop.call(lambda: presenter.find("Hand control to").props.get("options"))
    target = [o for o in options if o.startswith("browser #")]
    assert len(target) == 2  # the viewer and the other client (the bare reader is not a viser client)
    for opt in target:
        loop.run(presenter.set_value(presenter.find("Hand control to").uuid, opt))
        loop.run(presenter.click(presenter.find("Hand over").uuid))
        if loop.wait(lambda: bool(viewer.markdown_containing("You have control")), 5):
            break
        bench_load.unlock(loop, presenter, KEY)  # it was the other client: take control back and try the next
    assert viewer.markdown_containing("You have control")
    assert loop.wait(lambda: viewer.find("Torque (N m)").props.get("disabled") is False)
    assert loop.wait(lambda: presenter.find("Torque (N m)").props.get("disabled") is True)
    speed = _value(loop, viewer, "Speed Ω")
    loop.run(presenter.set_value(presenter.find("Speed Ω").uuid, 2.222))  # the former presenter is refused
    time.sleep(1.0)
    assert _value(loop, other, "Speed Ω") == speed
    assert KEY not in loop.call(viewer.all_text) and KEY not in loop.call(presenter.all_text)
    assert not server.log_errors()
