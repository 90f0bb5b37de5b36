"""Named settings on a Session (its inbox thread): save the current setting under a name, open one of the server's
list, and reopen a (Case, Settings) exactly (a named setting, or a private sandbox restored after a reload).

Reopening: when the saved Case is the preset's with the saved Settings applied, the preset is the base (the form
shows "as the preset"); otherwise (an edited or uploaded pair) the saved Case itself is the base. Either way the
session then solves ``case_from_settings(base, settings)``, which is the saved Case.
"""
from __future__ import annotations

from solver.validation import InputError

from .panels.saved_panel import NONE, SavedPanel
from .saved_settings import SavedSettings, open_entry
from .settings import case_from_settings, settings_from_case


def reopen_base(library, case, settings, current_preset: str):
    """(base Case, Settings, True if the base is the preset) that solve to ``case`` with the widgets showing
    ``settings``. A preset this server does not know (a list file from another server) keeps the current one in
    the dropdown: the Case is complete without it."""
    if settings.preset not in library.names():
        settings = settings.replace(preset=current_preset)
    else:
        try:
            base = library.load(settings.preset)
        except InputError:
            base = None
        if base is not None and case_from_settings(base, settings) == case:
            return base, settings, True
    if case_from_settings(case, settings) != case:  # widgets that the Case overrides: read them off the Case
        settings = settings_from_case(case, settings.preset, settings.speed, previous=settings).replace(
            start_from=settings.start_from)
    return case, settings, False


def reopen(library, state, use_case, case, settings, label: str) -> None:
    """Show and solve exactly this (Case, Settings) on a session (its inbox thread); ``label`` names where the
    pair came from if it is not the preset's."""
    base, settings, is_preset = reopen_base(library, case, settings, state.settings.preset)
    use_case(base, "" if is_preset else label, settings=settings)


class SavedView:
    """Args: gui; store (SavedSettings); state; library; post(fn, *args) (the inbox); allowed(client) (the
    presenter check: saving and opening are control actions); use_case(base, label, settings=...) (the session
    takes a base Case with these settings and solves it; ``label`` says where the pair came from)."""

    def __init__(self, gui, *, store: SavedSettings, state, library, post, allowed, use_case):
        self.store, self.state, self.library = store, state, library
        self._post, self._allowed, self._use_case = post, allowed, use_case
        self.panel = SavedPanel(gui, on_action=self.action, hint=store.problem)
        self.panel.set_names(store.names())
        self._unlisten = store.listen(lambda: self._post(self.refresh))

    def action(self, kind: str, client) -> None:  # viser's callback threads
        if self._allowed(client):
            self._post(self.save if kind == "save" else self.open)

    def refresh(self) -> None:
        self.panel.set_names(self.store.names())

    def save(self) -> None:
        st = self.state
        try:
            name = self.store.save(self.panel.name.value, st.case, st.settings)
        except InputError as err:
            self.panel.say(f"not saved: {err}", refused=True)
            return
        except OSError as err:  # the list file: kept in memory, not on disk
            self.panel.say(f"saved for this run only; the file could not be written ({err.strerror or err})",
                           refused=True)
            return
        self.panel.name.value = ""
        self.refresh()
        self.panel.choice.value = name
        self.panel.say(f"saved as {name!r}: everyone on this server can open it")

    def open(self) -> None:
        name = str(self.panel.choice.value)
        if name == NONE:
            self.panel.say("choose a setting in the list first", refused=True)
            return
        try:
            case, settings = open_entry(self.store.get(name))
        except InputError as err:
            self.panel.say(f"not opened: {err}", refused=True)
            return
        self.reopen(case, settings, f"opened: {name}")
        self.panel.say(f"opened {name!r}")

    def reopen(self, case, settings, label: str) -> None:
        reopen(self.library, self.state, self._use_case, case, settings, label)

    def close(self) -> None:
        self._unlisten()
