"""Issue 10, the limits on what one connection may cost, over raw websockets (tests/viser_client.py).

5  --max-clients counts connections: ones that never send a camera message count, the one over is closed
7  a flood from one connection: it is cut off (code 1008), another client is still answered; 2000 bad messages
   add a few lines to the log, not one per message
9  a private-mode slider flood (20,000 updates) does not starve another sandbox; GUI updates are coalesced per
   input (newest wins) and applied at a bounded rate
4  the upload mechanism: only an input that opted in takes a file, within its size cap and file type
8  text values longer than the firewall's cap never reach a handler
1  plain(): viser's image regex can no longer match escaped text
"""
import asyncio
import io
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

SPEED = "Speed Ω"


def _serve(**kw):
    from dashboard.app import serve

    return serve(port=bench_load.free_port(), animation=False, **kw)


def _close(loop, d):
    loop.close()
    time.sleep(0.5)
    d.close()


def test_max_clients_counts_connections_without_a_camera():
    d, loop = _serve(max_clients=2), vc.Loop()
    url = f"http://127.0.0.1:{d.port}/"
    try:
        a, b = wa.connect(loop, url, 2, camera=False)
        (c,) = wa.connect(loop, url, camera=False)
        assert loop.wait(lambda: c.closed, 10), "a third connection over --max-clients 2 stayed open"
        assert c.close_code == 1008
        assert not a.closed and not b.closed
        (browser,) = wa.connect(loop, url)  # one that does send a camera: told so in the page, then closed
        assert loop.wait(lambda: bool(browser.markdown_containing("dashboard is full")), 15)
        loop.run(a.close())
        time.sleep(0.5)
        (e,) = wa.connect(loop, url, camera=False)  # a slot is free again
        time.sleep(4.0)
        assert not e.closed
    finally:
        _close(loop, d)


def test_flooder_is_cut_off_and_others_are_answered():
    d, loop = _serve(), vc.Loop()
    url = f"http://127.0.0.1:{d.port}/"
    try:
        other, flooder = wa.connect(loop, url, 2)
        wa.first_plot(loop, [other])

        async def flood():
            cam = vc.encode_message(vc.camera_message())
            try:
                for _ in range(20_000):
                    await flooder._ws.send(cam)
            except Exception:  # closed by the server mid-flood
                pass
        fut = loop.submit(flood())
        loop.run(other.set_value(other.find(SPEED).uuid, 1.321))
        assert loop.wait(lambda: flooder.closed, 20), "the flooding connection was not closed"
        assert flooder.close_code == 1008
        assert wa.plot_for_speed(loop, other, 1.321, 60)
        fut.result(30)
        assert not other.closed
    finally:
        _close(loop, d)


def test_bad_messages_do_not_flood_the_log():
    server, loop = bench_load.Server("--no-animation"), vc.Loop()  # a real server process: its log file
    try:
        (c,) = wa.connect(loop, server.url)
        torque = c.find("Torque (N m)").uuid
        time.sleep(1.0)
        before = server.log_path.stat().st_size

        async def bad():
            try:
                for i in range(1000):  # 2000 messages: uploads whose parts do not add up to the declared size
                    await c.send({"type": "FileTransferStartUpload", "source_component_uuid": torque,
                                  "transfer_uuid": f"t{i}", "filename": f"f{i}.toml", "mime_type": "text/plain",
                                  "part_count": 1, "size_bytes": 10})
                    await c.send({"type": "FileTransferPart", "source_component_uuid": torque,
                                  "transfer_uuid": f"t{i}", "part_index": 0, "content": b"12345"})
            except Exception:  # cut off by the server
                pass
        loop.run(bad(), timeout=60)
        time.sleep(2.0)
        grown = server.log_path.stat().st_size - before
        assert grown < 4000, f"{grown} bytes of log for 2000 bad messages:\n{server.log_text()[-2000:]}"
        assert server.proc.poll() is None
    finally:
        loop.close()
        server.stop()


def test_private_slider_flood_does_not_starve_another_sandbox():
    server, loop = bench_load.Server("--no-animation", "--mode", "private"), vc.Loop()
    try:
        a, b = wa.connect(loop, server.url, 2)
        wa.first_plot(loop, [a, b])
        sa, sb = a.find(SPEED).uuid, b.find(SPEED).uuid

        async def flood():  # about 10,000 distinct values a second for 6 s (the issue: 20,000 in 1-2 s)
            t0, i = time.monotonic(), 0
            try:
                while time.monotonic() - t0 < 6.0:
                    i += 1
                    if i % 100 == 0:
                        await asyncio.sleep(0.01)
                    await a._ws.send(vc.encode_message({"type": "GuiUpdateMessage", "uuid": sa,
                                                        "updates": {"value": round(0.6 + (i % 15000) * 1e-4, 4)}}))
            except Exception:  # cut off by the server
                pass
        fut = loop.submit(flood())
        time.sleep(1.0)
        for v in (1.357, 1.468):  # before 4acdbe2's fix: 12 s, then no answer within 90 s
            loop.run(b.set_value(sb, v))
            assert wa.plot_for_speed(loop, b, v, 10), f"the other sandbox got no answer to {v} within 10 s"
        fut.result(60)
    finally:
        loop.close()
        server.stop()


# --- the mechanisms, on a bare viser server with the firewall -------------------------------------------------------
@pytest.fixture()
def bare():
    import viser

    from dashboard.classroom.firewall import Firewall

    server = viser.ViserServer(host="127.0.0.1", port=bench_load.free_port(), verbose=False)
    fw = Firewall(server, log=None)
    loop = vc.Loop()
    yield server, fw, loop, f"http://127.0.0.1:{server.get_port()}/"
    loop.close()
    time.sleep(0.3)
    server.stop()


def test_gui_updates_are_coalesced_newest_wins(bare):
    server, fw, loop, url = bare
    slider = server.gui.add_slider("s", 0, 1000, 1, 0)
    text = server.gui.add_text("t", "")
    seen, texts = [], []
    slider.on_update(lambda ev: seen.append(slider.value))
    text.on_update(lambda ev: texts.append(text.value))
    (c,) = wa.connect(loop, url)

    async def burst():
        for i in range(1, 301):  # within the message budget, far above the GUI rate
            await c.set_value(slider._impl.uuid, float(i))
        await c.set_value(text._impl.uuid, "y" * 201)  # over the text cap: dropped
        await asyncio.sleep(0.2)
        await c.set_value(text._impl.uuid, "z" * 200)
    loop.run(burst())
    assert loop.wait(lambda: slider.value == 300.0 and text.value == "z" * 200, 10), (slider.value, text.value)
    time.sleep(0.5)
    assert len(seen) <= 12, f"{len(seen)} of 300 updates applied"
    assert seen[-1] == 300.0
    assert texts == ["z" * 200]


def test_uploads_only_where_opted_in(bare):
    server, fw, loop, url = bare
    got, ready = [], []

    @server.on_client_connect
    def _(client):
        up = client.gui.add_upload_button("Design review (TOML)")
        fw.allow_upload(up, max_bytes=1_000_000, suffixes=(".toml",))
        up.on_upload(lambda ev: got.append((up.value.name, len(up.value.content))))
        ready.append(up._impl.uuid)
    other = server.gui.add_number("Torque", 1.0)
    (c,) = wa.connect(loop, url)
    assert loop.wait(lambda: bool(ready), 10)
    uuid = ready[0]

    async def upload(target, name, size, parts):
        tid = f"{name}-{size}"
        await c.send({"type": "FileTransferStartUpload", "source_component_uuid": target, "transfer_uuid": tid,
                      "filename": name, "mime_type": "application/toml", "part_count": parts, "size_bytes": size})
        chunk = size // parts
        for i in range(parts):
            await c.send({"type": "FileTransferPart", "source_component_uuid": target, "transfer_uuid": tid,
                          "part_index": i, "content": b"a" * chunk})
            await asyncio.sleep(0.02)
    loop.run(upload(uuid, "a.toml", 100_000, 2))
    assert loop.wait(lambda: got == [("a.toml", 100_000)], 10), got
    loop.run(upload(uuid, "big.toml", 2_000_000, 4))  # over the cap
    loop.run(upload(uuid, "c.exe", 10, 1))  # not a .toml
    loop.run(upload(other._impl.uuid, "d.toml", 10, 1))  # an input that did not opt in
    time.sleep(1.0)
    assert got == [("a.toml", 100_000)]
    assert other.value == 1.0


def test_plain_text_defeats_vipers_image_regex(tmp_path):
    import imageio.v3 as iio
    import numpy as np
    from viser._gui_handles import _parse_markdown

    from dashboard.plain_text import plain

    png = tmp_path / "s.png"
    iio.imwrite(png, np.zeros((2, 2, 3), dtype=np.uint8))
    assert "base64" in _parse_markdown(f"![x]({png})", None)  # what viser does with raw text
    attack = f"![x]({png}) ![](x.png) !\\[y]({png}) <img src=x onerror=alert(1)>"
    out = plain(attack)
    assert "![" not in out
    assert "<" not in out.replace("\\<", "")  # every < escaped: shown as text, never a tag
    assert _parse_markdown(out, None) == out  # viser's regex finds nothing to resolve
    assert len(plain("x" * 10_000)) <= 201
    assert "\n" not in plain("a\nb\r\n# heading")


def test_plain_html_defeats_vipers_image_regex_and_renders_as_the_text(tmp_path):
    """The status block is an HTML block inside markdown: there, backslash escapes do not apply."""
    import html

    import imageio.v3 as iio
    import numpy as np
    from viser._gui_handles import _parse_markdown

    from dashboard.plain_text import plain_html

    png = tmp_path / "s.png"
    iio.imwrite(png, np.zeros((2, 2, 3), dtype=np.uint8))
    attack = f"![x]({png}) <img src=x onerror=alert(1)> &amp; \\` it's"
    out = plain_html(attack)
    assert "![" not in out and "<" not in out and not set("[]()`\\'\"") & set(out)
    assert _parse_markdown(out, None) == out  # viser's regex finds nothing to resolve
    assert html.unescape(out) == attack  # a browser shows exactly the text
    assert len(html.unescape(plain_html("x" * 10_000))) <= 201


def test_rate_limited_log_counts_what_it_left_out():
    from dashboard.classroom.rate_log import RateLimitedLog

    t = [0.0]
    buf = io.StringIO()
    log = RateLimitedLog(buf, interval_s=10.0, clock=lambda: t[0])
    for _ in range(2000):
        log.line("bad", "firewall: bad message")
    t[0] = 11.0
    log.line("bad", "firewall: bad message")
    lines = buf.getvalue().splitlines()
    assert len(lines) == 2
    assert "1999 more like this" in lines[1]
