"""The status line (what is computing, the last solve time, warnings and errors) and the sweep progress bar."""
from __future__ import annotations


class StatusLine:
    """What is computing, the last solve time, warnings and errors: one markdown block (the session's thread)."""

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

    def render(self) -> str:
        p = self._parts
        lines = []
        head = " · ".join(x for x in (p["point"], p["sweep"]) if x) or "starting the solver…"
        lines.append(f"**Status:** {head}")
        for key, sign in (("warning", "⚠"), ("sweep_warning", "⚠"), ("input_error", "⛔"), ("error", "⛔")):
            if p[key]:
                lines.append(f"{sign} {_md_escape(p[key])}")
        if p["ready"]:
            lines.append(f"<small>{p['ready']}</small>")
        if p["presenter"]:  # who controls the shared state
            lines.append(f"<small>{_md_escape(p['presenter'])}</small>")
        return "  \n".join(lines)


def _md_escape(text: str) -> str:
    return text.replace("*", "\\*").replace("_", "\\_").replace("<", "&lt;")


class StatusPanel:
    """The status markdown and the progress bar; unchanged text is not re-sent."""

    def __init__(self, gui):
        self.line = StatusLine()
        self._shown = self.line.render()
        self.markdown = gui.add_markdown(self._shown)
        self.progress = gui.add_progress_bar(0.0, animated=True, visible=False)

    def set(self, **parts: str) -> None:
        self.line.set(**parts)
        self.show()

    def show(self) -> None:
        text = self.line.render()
        if text != self._shown:
            self._shown = text
            self.markdown.content = text

    def show_progress(self, percent: float | None) -> None:
        """A percentage, or None to hide the bar."""
        if percent is None:
            self.progress.visible = False
        else:
            self.progress.visible = True
            self.progress.value = percent
