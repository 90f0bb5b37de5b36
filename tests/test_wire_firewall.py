"""Issue 10, the wire-level holes, each attacked over a raw websocket (tests/viser_client.py) on an in-process
dashboard. Every test here failed on 4acdbe2 (before dashboard/classroom/firewall.py and dashboard/plain_text.py).

0  every message type viser has a handler for, crafted: only the camera and GUI value updates reach viser
0/4 uploads into Torque (20 MB of parts): dropped, no ack to anyone, Torque still a number, the lecture goes on
1  a refused value containing ``![x](/path/of/a/server/file.png)``: no base64 of the file reaches any client
2  ShareUrlRequest / ShareUrlDisconnect: ``server.request_share_url`` never called, no share URL sent
4  "form dirty" and other relayed messages never reach another client or a late joiner
8  a 5000-item value of "![" strings: the echoed text stays short
11 crafted values of the wrong type to every input (shared and the own presenter panel): no traceback
"""
import asyncio
import html
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests"))

import bench_load  # noqa: E402
import viser_client as vc  # noqa: E402
import wire_attacks as wa  # noqa: E402

KEY = "wire-test-key-7xq9m2"
TORQUE, SPEED, PRESET = "Torque (N m)", "Speed Ω", "Preset"


@pytest.fixture(scope="module")
def dash():
    from dashboard.app import serve

    d = serve(port=bench_load.free_port(), animation=False, presenter_key=KEY)
    loop = vc.Loop()
    yield d, loop, f"http://127.0.0.1:{d.port}/"
    loop.close()
    time.sleep(0.5)  # the disconnects run their callbacks before the server's thread pool stops
    d.close()


@pytest.fixture(scope="module")
def presenter(dash):
    d, loop, url = dash
    (p,) = wa.connect(loop, url)
    wa.first_plot(loop, [p])
    wa.unlock(loop, p, KEY)
    return p


def _torque_value(d):
    return d.server.gui._gui_input_handle_from_uuid[d.session.controls.widgets["torque_Nm"]._impl.uuid].value


def test_only_camera_and_gui_values_reach_viser(dash, presenter):
    d, loop, url = dash
    (viewer,) = wa.connect(loop, url)
    seen: list[str] = []
    time.sleep(0.5)
    classes = set()
    for cid in list(d.server._connected_clients):  # the viewer's own connection handlers are among them
        wa.spy_on_handlers(d.server, cid, seen)
        classes |= wa.handled_classes(d.server, cid)
    names = sorted(c.__name__ for c in classes)
    assert {"ShareUrlRequest", "FileTransferStartUpload", "FileTransferPart", "GuiFormDirtyMessage"} <= set(names)
    torque = viewer.find(TORQUE).uuid
    for cls in classes:
        over = {}
        if "uuid" in cls.__dataclass_fields__:
            over["uuid"] = torque
        if "source_component_uuid" in cls.__dataclass_fields__:
            over["source_component_uuid"] = torque
        loop.run(viewer.send(wa.crafted(cls, **over)))
    loop.run(viewer.send(vc.camera_message()))
    loop.run(viewer.set_value(viewer.find(SPEED).uuid, 1.0))  # a value update from a viewer: the guard's business
    assert loop.wait(lambda: "ViewerCameraMessage" in seen, 10)
    time.sleep(1.0)
    assert set(seen) <= {"ViewerCameraMessage", "GuiUpdateMessage"}, sorted(set(seen))
    assert isinstance(_torque_value(d), float)


def test_uploads_into_torque_are_dropped_and_nothing_is_broadcast(dash, presenter):
    d, loop, url = dash
    (viewer,) = wa.connect(loop, url)
    torque = viewer.find(TORQUE).uuid
    part = b"\0" * (512 * 1024)

    async def upload():
        await viewer.send({"type": "FileTransferStartUpload", "source_component_uuid": torque,
                           "transfer_uuid": "t-20mb", "filename": "x.bin", "mime_type": "application/octet-stream",
                           "part_count": 40, "size_bytes": 40 * len(part)})
        for i in range(40):  # 20 MB
            await viewer.send({"type": "FileTransferPart", "source_component_uuid": torque,
                               "transfer_uuid": "t-20mb", "part_index": i, "content": part})
            await asyncio.sleep(0.01)
    loop.run(upload(), timeout=120)
    time.sleep(1.5)
    (late,) = wa.connect(loop, url)
    for c in (presenter, viewer, late):
        assert not [m for m in c.kept if m["type"] == "FileTransferPartAck"], c.name
    assert isinstance(_torque_value(d), float)
    # the shared session still works: the presenter's change reaches the viewer as a plot
    loop.run(presenter.set_value(presenter.find(SPEED).uuid, 1.234))
    assert wa.plot_for_speed(loop, viewer, 1.234, 60)


def test_markdown_echo_never_reads_a_server_file(dash, presenter, tmp_path_factory):
    import tempfile

    import imageio.v3 as iio
    import numpy as np

    d, loop, url = dash
    (viewer,) = wa.connect(loop, url)
    folder = tempfile.mkdtemp(dir="/tmp", prefix="w")  # short: a refusal shows the first 40 characters
    secret = Path(folder) / "s.png"
    iio.imwrite(secret, np.full((4, 4, 3), 200, dtype=np.uint8))
    attack = f"![x]({secret})"
    assert len(repr(attack)) < 40
    loop.run(presenter.set_value(presenter.find(PRESET).uuid, attack))
    loop.run(presenter.set_value(presenter.find(TORQUE).uuid, [attack]))
    assert loop.wait(lambda: "not one of the choices" in viewer.status(), 20), viewer.status()
    time.sleep(1.0)
    for c in (presenter, viewer):
        shown = loop.call(lambda: [m for _, _, m in c.markdown_updates])
        assert not [m for m in shown if "data:image" in m or "base64" in m]
    assert str(secret) in html.unescape(viewer.status().replace("\\", ""))  # shown, as text
    secret.unlink()
    Path(folder).rmdir()


def test_share_url_request_is_never_honoured(dash, presenter, monkeypatch):
    d, loop, url = dash
    calls = []
    monkeypatch.setattr(d.server, "request_share_url", lambda *a, **k: calls.append("request"))
    monkeypatch.setattr(d.server, "disconnect_share_url", lambda *a, **k: calls.append("disconnect"))
    (viewer,) = wa.connect(loop, url)
    (bare,) = wa.connect(loop, url, camera=False)
    for c in (viewer, bare):
        loop.run(c.send({"type": "ShareUrlRequest"}))
        loop.run(c.send({"type": "ShareUrlDisconnect"}))
    time.sleep(1.5)
    assert calls == []
    for c in (presenter, viewer, bare):
        assert not [m for m in c.kept if m["type"] == "ShareUrlUpdated"]


def test_relayed_messages_reach_no_other_client(dash, presenter):
    d, loop, url = dash
    viewer, other = wa.connect(loop, url, 2)
    big = "d" * 60_000
    for uuid in ("f" * 36, big):
        loop.run(viewer.send({"type": "GuiFormDirtyMessage", "uuid": uuid}))
    loop.run(viewer.send({"type": "GuiUpdateMessage", "uuid": viewer.find(TORQUE).uuid,
                          "updates": {"value": 10.0}}))  # a viewer's value: never relayed to others
    time.sleep(1.5)
    (late,) = wa.connect(loop, url)
    for c in (presenter, other, late):
        assert not [m for m in c.kept if m["type"] == "GuiFormDirtyMessage"], c.name
    assert loop.call(lambda: other.find(TORQUE).value) != 10.0


def test_echoed_text_stays_short(dash, presenter):
    d, loop, url = dash
    (viewer,) = wa.connect(loop, url)
    n_md = len(viewer.markdown_updates)
    loop.run(presenter.set_value(presenter.find(TORQUE).uuid, ["!["] * 5000))
    loop.run(presenter.set_value(presenter.find(PRESET).uuid, ["!["] * 5000))
    loop.run(presenter.set_value(presenter.find(SPEED).uuid, 1.111))
    assert wa.plot_for_speed(loop, viewer, 1.111, 60)
    sizes = loop.call(lambda: [len(m) for _, _, m in viewer.markdown_updates[n_md:]])
    assert max(sizes, default=0) < 3000, max(sizes)


@pytest.mark.slow  # 56 s: every input of the page gets every bad value at 18 a second (the firewall's GUI rate)
def test_crafted_values_raise_no_traceback(dash, presenter, capfd):
    d, loop, url = dash
    (viewer,) = wa.connect(loop, url)
    capfd.readouterr()
    bad = [None, "abc", [1, 2], {"a": 1}, 2 ** 64 - 1, -(2 ** 63), b"\x00\x01", "browser #x", "browser #"]
    kinds = ("GuiSliderMessage", "GuiNumberMessage", "GuiDropdownMessage", "GuiTextMessage", "GuiCheckboxMessage")
    for c in (presenter, viewer):
        comps = loop.call(lambda: list(c.components.values()))
        inputs = [x for x in comps if x.type in kinds]
        if c is viewer:  # a viewer's updates to shared inputs are dropped before any check; its own panel is not
            inputs = [x for x in inputs if x.label in ("Presenter key", "Hand control to")]
        buttons = [x for x in comps if x.type == "GuiButtonMessage" and x.label in ("Hand over", "Unlock")]
        for v in bad:  # one value to every input, then a pause: GUI updates are applied at most 20 a second
            for x in inputs:
                loop.run(c.send({"type": "GuiUpdateMessage", "uuid": x.uuid, "updates": {"value": v}}))
            time.sleep(len(inputs) / 18.0)
            for b in buttons:
                loop.run(c.click(b.uuid))
        for x in inputs:  # uploads into number (and other) controls
            loop.run(c.send({"type": "FileTransferStartUpload", "source_component_uuid": x.uuid,
                             "transfer_uuid": f"u-{x.uuid}", "filename": "a.toml", "mime_type": "text/plain",
                             "part_count": 1, "size_bytes": 3}))
            loop.run(c.send({"type": "FileTransferPart", "source_component_uuid": x.uuid,
                             "transfer_uuid": f"u-{x.uuid}", "part_index": 0, "content": b"abc"}))
            time.sleep(0.05)
    time.sleep(2.0)
    out = capfd.readouterr()
    text = out.out + out.err
    assert text.count("Traceback") == 0, text[-3000:]
