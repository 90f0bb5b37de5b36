"""A refused value shown at its field: the widget outlined in red and the reason written under its label.

viser 1.1.1 has no error state for an input. What it has: ``add_html`` (inserted with innerHTML, so a ``<style>``
element applies to the whole page of that client) and inputs whose DOM ``id`` is the handle's uuid, with a
``<label for=uuid>``. So one HTML handle holds a style sheet with a rule per refused field. The reason is put
into a CSS string (``content:``), every character outside [A-Za-z0-9 ] written as a CSS escape: whatever the
text holds (it quotes the value a client sent), it stays text and cannot end the style element.
"""
from __future__ import annotations

RED = "#d62728"


def css_string(text: str) -> str:
    """``text`` as a quoted CSS string of plain characters and hex escapes."""
    out = []
    for ch in " ".join(str(text).split()):
        # a hex escape swallows one following space: a space after it ends it, and the text's own spaces stay
        out.append(ch if (ch.isascii() and (ch.isalnum() or ch == " ")) else f"\\{ord(ch):06x} ")
    return '"' + "".join(out) + '"'


def _uuid(handle) -> str:
    uuid = str(handle._impl.uuid)
    if not all(c.isalnum() or c in "-_" for c in uuid):  # viser's uuids are hex; anything else is not ours
        raise ValueError(f"unexpected uuid {uuid!r}")
    return uuid


class FieldMarks:
    """Args:
        gui: the GUI the fields live on (the style applies to the clients of that GUI).
    """

    def __init__(self, gui):
        self.marked: dict[str, str] = {}  # uuid -> reason
        self.html = gui.add_html("")

    def mark(self, handle, reason: str) -> None:
        self.marked = {_uuid(handle): reason}  # one refusal at a time: the newest replaces the previous
        self._show()

    def clear(self) -> None:
        if self.marked:
            self.marked = {}
            self._show()

    def _show(self) -> None:
        rules = []
        for uuid, reason in self.marked.items():
            sel = f'[id="{uuid}"]'
            rules.append(f"{sel}, {sel} input {{ outline: 2px solid {RED}; outline-offset: 1px; border-radius: 4px; }}")
            rules.append(f'label[for="{uuid}"] {{ color: {RED}; }}')
            # The note goes in the flow under the field's row (the row's box holds the label's column and the
            # input): positioned absolutely it covered the next row. The rows under it move down while it stands.
            rules.append(f'div:has(> div > div > p > label[for="{uuid}"])::after {{ content: {css_string("refused: " + reason)}; '
                         f"display: block; color: {RED}; font-size: 0.72em; line-height: 1.25; white-space: normal; "
                         f"padding-top: 2px; }}")
        self.html.content = f"<style>{' '.join(rules)}</style>" if rules else ""
