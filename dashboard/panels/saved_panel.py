"""The "Save and share" folder: a name box and Save, the server's list and Open, and one line saying what happened.

User actions are reported as ``on_action("save" | "open", client)`` on viser's callback threads. Names in the
list are clients' text: a dropdown shows its options as text (never markdown), and the note line escapes them.
"""
from __future__ import annotations

from ..saved_settings import NAME_FIELD, NAME_MAX_CHARS
from .section import note_line

FOLDER = "Save and share"
NONE = "—"
SAVE_LABEL, OPEN_LABEL, LIST_LABEL = "Save setting", "Open", "Saved settings"


class SavedPanel:
    def __init__(self, gui, *, on_action, hint: str = ""):
        with gui.add_folder(FOLDER, expand_by_default=False):
            self.name = gui.add_text(NAME_FIELD, "", hint=f"up to {NAME_MAX_CHARS} characters; everyone on this "
                                                          f"server sees the name in the list")
            self.save = gui.add_button(SAVE_LABEL, hint="keep the current setting (gear pair, operating point, "
                                                        "errors, sweep) under this name, for everyone here")
            self.choice = gui.add_dropdown(LIST_LABEL, (NONE,), initial_value=NONE,
                                           hint="settings saved on this server, the oldest first")
            self.open = gui.add_button(OPEN_LABEL, hint="load the chosen setting (it replaces the current one)")
            self.note = gui.add_html(note_line(hint))
        self.save.on_click(lambda event: on_action("save", event.client) if event.client else None)
        self.open.on_click(lambda event: on_action("open", event.client) if event.client else None)

    def set_names(self, names) -> None:
        options = (NONE, *names)
        if tuple(self.choice.options) != options:
            self.choice.options = options
        if self.choice.value not in options:
            self.choice.value = NONE

    def say(self, text: str, *, refused: bool = False) -> None:
        content = note_line(text, refused)
        if self.note.content != content:
            self.note.content = content
