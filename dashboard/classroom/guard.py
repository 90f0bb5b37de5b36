"""The server-side guard in front of viser's GUI message handlers: presenter-only inputs and well-typed values.

viser applies a client's update to the shared handle and broadcasts it to everyone *before* any ``on_update``
callback runs, and a raw websocket that never sent a camera message changes the value without any callback at
all. So a check inside callbacks alone cannot stop a viewer: the guard drops a protected update from a
non-presenter before viser sees it, and sends that one client the current value back (its widget snaps back).
"""
from __future__ import annotations

from typing import Callable, Iterable

from ..plain_text import shown as short_repr


class GuiGuard:
    """A filter in front of viser's GUI message handlers: presenter-only inputs and well-typed values.

    Args:
        interface: where viser registered its handlers: ``server._websock_server`` for ``server.gui``,
            ``client._websock_connection`` for a ``client.gui``.
        gui: the GUI API whose inputs are guarded (``server.gui`` or ``client.gui``).
        allowed: ``allowed(client_id) -> bool`` for protected inputs (e.g. ``lock.is_presenter``); None = everyone.
        send: ``send(client_id, message)`` to one connection (to snap a refused widget back).
        exempt: uuids anyone may use (exports: a download goes to the clicker only).
        on_rejected: ``on_rejected(client_id, handle, value, reason)`` for a value of the wrong type (None, a
            string for a number, NaN for an integer field...): the caller shows ``reason`` in the status line.

    What is dropped, before viser changes or broadcasts anything:
    * any property other than ``value`` (a browser only sends values; a crafted ``{"disabled": false}`` or
      ``{"label": ...}`` would otherwise be applied and broadcast to everyone);
    * protected inputs from a client that is not ``allowed``;
    * values viser cannot cast to the input's type (its cast raises inside the event loop, a logged traceback),
      integers that are not whole numbers, dropdown values that are not among the options.
    """

    def __init__(self, interface, gui, *, allowed: Callable[[object], bool] | None = None,
                 send: Callable | None = None, exempt: Iterable[str] = (), on_rejected: Callable | None = None):
        from viser import _messages

        self.gui, self.allowed, self._send = gui, allowed, send
        self.exempt = set(exempt)
        self.on_rejected = on_rejected
        self.dropped = 0  # protected updates from clients without control
        self.rejected = 0  # malformed values
        self._msgs = _messages
        handlers = interface._incoming_handlers  # viser 1.1.1 internals: the only place before the state changes
        for cls in (_messages.GuiUpdateMessage, _messages.GuiButtonHoldMessage, _messages.GuiFormSubmitMessage):
            inner = list(handlers.get(cls, []))
            if inner:
                handlers[cls] = [self._wrap(h) for h in inner]

    def _handle(self, uuid):
        return self.gui._gui_input_handle_from_uuid.get(uuid)

    def _wrap(self, inner):
        import inspect

        guard = self

        async def guarded(client_id, message):
            handle = guard._handle(getattr(message, "uuid", None))
            if handle is not None and not guard.check(client_id, handle, message):
                return
            out = inner(client_id, message)
            if inspect.isawaitable(out):
                await out

        return guarded

    def check(self, client_id, handle, message) -> bool:
        """True to let viser apply the message."""
        protected = handle._impl.uuid not in self.exempt
        if protected and self.allowed is not None and not self.allowed(client_id):
            self.dropped += 1
            self._restore(client_id, handle)
            return False
        updates = getattr(message, "updates", None)
        if updates is None:  # button hold / form submit: no value to check
            return True
        if set(updates) - {"value"}:
            self.dropped += 1
            self._restore(client_id, handle, props=set(updates) - {"value"})
            return False
        if "value" in updates:
            reason = bad_value(handle, updates["value"])
            if reason:
                self.rejected += 1
                self._restore(client_id, handle)
                if self.on_rejected is not None:
                    try:
                        self.on_rejected(client_id, handle, updates["value"], reason)
                    except Exception:  # reporting must not break the connection
                        import traceback

                        traceback.print_exc()
                return False
        return True

    def _restore(self, client_id, handle, props=()) -> None:
        """Send the sender alone the current state, so its widget shows the shared state again."""
        if self._send is None:
            return
        impl = handle._impl
        updates = {p: getattr(impl.props, p) for p in props if hasattr(impl.props, p)}
        if not impl.is_button:
            updates["value"] = impl.value
        if updates:
            self._send(client_id, self._msgs.GuiUpdateMessage(impl.uuid, updates))


def bad_value(handle, value) -> str:
    """Why viser (or the dashboard) cannot take ``value`` for this input, or '' if it can."""
    impl = handle._impl
    if impl.is_button:
        return ""
    label = getattr(impl.props, "label", "") or "input"
    current = impl.value
    shown = short_repr(value)  # bounded: a 30 KB list once became a 30 KB status line
    if isinstance(current, bool):
        return "" if isinstance(value, bool) else f"{label} must be on or off, got {shown}"
    if isinstance(current, (int, float)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f"{label} must be a number, got {shown}"
        if isinstance(current, int):
            if value != value or value in (float("inf"), float("-inf")) or value != int(value):
                return f"{label} must be a whole number, got {shown}"
            if abs(value) > 2**53:  # a browser's integers end there; beyond 2**64 msgpack cannot even send it back
                return f"{label} must be at most 2^53 in size, got {shown}"
        return ""
    if isinstance(current, str):
        if not isinstance(value, str):
            return f"{label} must be text, got {shown}"
        options = getattr(impl.props, "options", None)
        if options is not None and value not in options:
            return f"{label}: {shown} is not one of the choices"
        return ""
    if isinstance(current, tuple):
        if not isinstance(value, (list, tuple)) or len(value) != len(current):
            return f"{label} must have {len(current)} values, got {shown}"
        typ = type(current[0]) if current else None
        if typ in (int, float) and not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return f"{label} must be numbers, got {shown}"
    return ""


def send_to_client(server, client_id, message) -> bool:
    """Queue a message on one connection's private buffer (viser 1.1.1 internals); False if it is gone."""
    state = server._websock_server._client_state_from_id.get(client_id)
    if state is None:
        return False
    state.message_buffer.push(message)
    return True


def set_disabled_for(server, client_id, uuids: Iterable[str], disabled: bool) -> None:
    """Enable or disable shared inputs in ONE browser (the shared state keeps them disabled for everyone else)."""
    from viser import _messages

    for uuid in uuids:
        send_to_client(server, client_id, _messages.GuiUpdateMessage(uuid, {"disabled": disabled}))
