"""The status block (what is computing, when the plots were last updated, warnings and refusals) and the sweep
progress bar.

Plain words, and a fixed height: four lines always (the plots; the diagrams; the most important message; who
controls), so a message coming or going never moves the controls under it. Everything in it is
plain text (escaped), whatever supplied it: the one HTML block is the frame.
"""
from __future__ import annotations

from ..plain_text import plain_html

# (part, prefix) of the message line, the most important first: a refused value, a failure, a warning
_MESSAGES = (("input_error", "Refused: "), ("error", "Error: "), ("warning", "Warning: "),
             ("sweep_warning", "Warning: "))
HEIGHT_EM = 5.9  # four lines of 1.45 em; a longer message scrolls inside


class StatusLine:
    """The status parts (the session's thread). ``render()`` gives the block's content."""

    # "input_error": a value the dashboard refused. It stays until the settings actually change (a request that
    # re-runs the same settings, e.g. Apply after a refused value snapped back, must not hide why it was refused).
    # "error": what the solver or the server reported; the next request clears it.
    ORDER = ("point", "sweep", "warning", "sweep_warning", "input_error", "error", "ready", "presenter")

    def __init__(self):
        self._parts: dict[str, str] = {k: "" for k in self.ORDER}

    def set(self, **parts: str) -> None:
        self._parts.update(parts)

    def get(self, key: str) -> str:
        return self._parts.get(key, "")

    def message(self) -> tuple[str, str]:
        """(prefix + text, part) of the line under the head: every message present, the most important first."""
        shown = [(prefix + self._parts[key], key) for key, prefix in _MESSAGES if self._parts[key]]
        if not shown:
            return "", ""
        return " · ".join(text for text, _ in shown), shown[0][1]

    def render(self) -> str:
        p = self._parts
        head = p["point"] or "Plots: starting the solver…"
        msg, key = self.message()
        color = {"input_error": "#b3261e", "error": "#b3261e"}.get(key, "#7a5a00")
        small = " · ".join(x for x in (p["presenter"], p["ready"]) if x)
        return (f'<div data-spurdyn-status style="height:{HEIGHT_EM}em;overflow-y:auto;line-height:1.45em;'
                f'font-size:0.9em">'
                f"<b>Status:</b> {plain_html(head)}<br>{plain_html(p['sweep']) or '&nbsp;'}<br>"
                f'<span style="color:{color}">{plain_html(msg) or "&nbsp;"}</span><br>'
                f'<span style="color:#777;font-size:0.85em">{plain_html(small) or "&nbsp;"}</span></div>')


class StatusPanel:
    """The status block and the progress bar; unchanged text is not re-sent."""

    def __init__(self, gui):
        self.line = StatusLine()
        self._shown = self.line.render()
        self.markdown = gui.add_markdown(self._shown)
        # always there (a bar that comes and goes moves the controls under it): empty and still when idle
        self.progress = gui.add_progress_bar(0.0, animated=False, visible=True)

    def set(self, **parts: str) -> None:
        self.line.set(**parts)
        self.show()

    def show(self) -> None:
        text = self.line.render()
        if text != self._shown:
            self._shown = text
            self.markdown.content = text

    def show_progress(self, percent: float | None) -> None:
        """A percentage, or None: idle (empty, still)."""
        if percent is None:
            self.progress.value, self.progress.animated = 0.0, False
        else:
            self.progress.value, self.progress.animated = percent, True
