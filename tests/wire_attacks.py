"""Helpers for the wire-level attack tests (tests/test_wire_*.py): an in-process dashboard, a client that records
every message type it receives, and crafted messages for every type viser has a handler for.

In-process (``dashboard.app.serve``) rather than a subprocess so a test can look at (and monkeypatch) the viser
server itself; the solver still runs in its own processes.
"""
from __future__ import annotations

import asyncio
import dataclasses
import typing
from collections import Counter

import viser_client as vc


class Spy(vc.RawClient):
    """A RawClient that also counts every server -> client message type and keeps those of ``keep`` types."""

    keep = ("FileTransferPartAck", "ShareUrlUpdated", "GuiFormDirtyMessage", "FileTransferStartUpload")

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.types: Counter = Counter()
        self.kept: list[dict] = []

    def _apply(self, t, m):
        kind = m.get("type", "")
        self.types[kind] += 1
        if kind in self.keep:
            self.kept.append(m)
        super()._apply(t, m)


def connect(loop: vc.Loop, url: str, n: int = 1, *, camera: bool = True, timeout_s: float = 60.0) -> list[Spy]:
    async def go():
        clients = [Spy(url, camera=camera, name=f"spy{i}") for i in range(n)]
        await asyncio.gather(*(c.connect() for c in clients))
        await asyncio.wait_for(asyncio.gather(*(c.replay_done.wait() for c in clients)), timeout_s)
        return clients
    return loop.run(go(), timeout=timeout_s + 30)


def first_plot(loop: vc.Loop, clients, timeout_s: float = 120.0) -> None:
    ok = loop.wait(lambda: all(any(t.startswith("Time history at") for _, _, t in c.plot_updates) for c in clients),
                   timeout_s)
    assert ok, "not every client received a first time-history plot"


def plot_for_speed(loop: vc.Loop, client, speed: float, timeout_s: float) -> bool:
    """Whether a time-history figure of ``speed`` (3 decimals) reaches ``client`` within ``timeout_s``."""
    want = f"Time history at Ω = {speed:.3f}"
    return loop.wait(lambda: any(t.startswith(want) for _, _, t in client.plot_updates), timeout_s)


def unlock(loop: vc.Loop, client, key: str, timeout_s: float = 20.0) -> None:
    async def go():
        await vc.wait_until(lambda: client.has("Presenter key"), timeout_s)
        await client.set_value(client.find("Presenter key").uuid, key)
        await asyncio.sleep(0.1)
        await client.click(client.find("Unlock").uuid)
        assert await vc.wait_until(lambda: bool(client.markdown_containing("have control")), timeout_s)
    loop.run(go(), timeout=timeout_s + 10)


# --- a well-formed instance of every message class viser has a handler for --------------------------------------------
def _dummy(hint, name: str):
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is str:
        return "x" if "uuid" not in name else "00000000-0000-0000-0000-000000000000"
    if hint is bool:
        return False
    if hint is int:
        return 0
    if hint is float:
        return 0.0
    if hint is bytes:
        return b"x"
    if origin is typing.Literal:
        return args[0]
    if origin is typing.Union:
        return None if type(None) in args else _dummy(args[0], name)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return [_dummy(args[0], name)]
        return [_dummy(a, name) for a in args]
    if origin in (dict, typing.Dict) or hint is dict:
        return {}
    if origin in (list, typing.List):
        return []
    if dataclasses.is_dataclass(hint):
        return {f.name: _dummy(h, f.name) for f, h in zip(dataclasses.fields(hint),
                                                           typing.get_type_hints(hint).values())}
    return None


def crafted(cls, **override) -> dict:
    """A dict a client could send for message class ``cls`` (every field filled with a value of its type)."""
    hints = typing.get_type_hints(cls)
    msg = {f.name: _dummy(hints[f.name], f.name) for f in dataclasses.fields(cls) if f.name in hints and f.init}
    msg.update(override)
    msg["type"] = cls.__name__
    return msg


def handled_classes(server, client_id=None) -> set:
    """Every message class viser registered a handler for: server-level and (if given) that connection's own."""
    out = set(server._websock_server._incoming_handlers)
    client = server._connected_clients.get(client_id) if client_id is not None else None
    if client is not None:
        out |= set(client._websock_connection._incoming_handlers)
    return out


def spy_on_handlers(server, client_id, seen: list) -> None:
    """Record (type name) of every message that reaches any of viser's handlers (prepended, runs first)."""
    def spy(cid, message):
        seen.append(type(message).__name__)
    interfaces = [server._websock_server]
    client = server._connected_clients.get(client_id)
    if client is not None:
        interfaces.append(client._websock_connection)
    for itf in interfaces:
        for cls in list(itf._incoming_handlers):
            itf._incoming_handlers[cls].insert(0, spy)
