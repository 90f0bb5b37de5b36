"""The dense Poincaré section's controls under the phase portrait: run it, cancel it, and one fixed line saying
what it is doing (its progress, its result, or why it was refused)."""
from __future__ import annotations

from ..chaos import SECTION_POINTS
from ..plain_text import plain_html

RUN_LABEL = f"Dense Poincaré section ({SECTION_POINTS} mesh periods)"
CANCEL_LABEL = "Cancel section"


class SectionControls:
    """Args:
        gui: the GUI to add to (inside the phase portrait's tab).
        on_action: ``on_action("run" | "cancel", client)`` on viser's callback threads.
    """

    def __init__(self, gui, *, on_action):
        self.run = gui.add_button(RUN_LABEL, hint="the attractor sampled once a mesh period from the point solve's "
                                                  "final state, as the paper's Figs. 9-10; runs beside the sweeps")
        self.cancel = gui.add_button(CANCEL_LABEL, disabled=True)
        self.note = gui.add_html(note_line(""))

        @self.run.on_click
        def _(event) -> None:
            if event.client is not None:
                on_action("run", event.client)

        @self.cancel.on_click
        def _(event) -> None:
            if event.client is not None:
                on_action("cancel", event.client)

    def show(self, text: str, *, running: bool, refused: bool = False) -> None:
        """The line under the buttons; ``running`` enables Cancel."""
        content = note_line(text, refused)
        if self.note.content != content:
            self.note.content = content
        if self.cancel.disabled == running:
            self.cancel.disabled = not running

    def handles(self) -> list:
        return [self.run, self.cancel]


def note_line(text: str, refused: bool = False) -> str:
    """One fixed line of plain text under a control (red when ``refused``), escaped."""
    color = "#b3261e" if refused else "#444"
    return (f'<div style="min-height:1.3em;font-size:0.85em;color:{color}">'
            f'{plain_html(text, 300) or "&nbsp;"}</div>')
