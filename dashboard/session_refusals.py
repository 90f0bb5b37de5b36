"""Refused inputs of one Session: said at the field and in the status until the inputs change.

A refused value puts its widget back to the last accepted value. The paper's error table fixes the tolerance and
the seed: their widgets are locked while it is the error source, and a number typed into them anyway (viser 1.1.1
disables a slider's track, not its number box) is put back and said so. Runs on the session's inbox thread.
"""
from __future__ import annotations

from solver.validation import InputError

from .panels.info import table_locks_text
from .params import BY_KEY, ERROR_SOURCES
from .settings import base_tolerance_um, matching_grade

PICKER_FIELD = "Speed from diagram Ω"  # the field name a refused diagram speed is reported under


class Refusals:
    def __init__(self, *, state, controls, marks, status, plots):
        self.state, self.controls, self.marks, self.status, self.plots = state, controls, marks, status, plots

    def report(self, reason: str, field: str | None = None) -> None:
        """Show why a value was refused, at its field too; the widget goes back to the last accepted value."""
        c, st = self.controls, self.state
        p = c.param_of(field) if field else None
        if p is not None:
            c.restore(p.key, st.settings)
            if p.key == "tolerance_um":
                c.grade.value = matching_grade(st.case.pair, st.settings.tolerance_um)
            self.marks.mark(c.widgets[p.key], reason)
        elif field == PICKER_FIELD:
            self.plots.follow_speed(st.settings.speed)
            self.marks.mark(self.plots.pickers[0][0], reason)
        st.inputs_at_error = c.raw_values()  # after the snap back: the line stays until the inputs change
        self.status.set(input_error=reason)

    def report_widget(self, reason: str, handle=None) -> None:
        """A value the wire guard refused before viser applied it ("12.5" for a whole number): at its field too,
        named as the messages name it ("Points" is "Sweep points" outside its folder)."""
        key = next((k for k, h in self.controls.widgets.items() if h is handle), None) if handle is not None else None
        if key is None:
            self.report(reason)
            return
        p = BY_KEY[key]
        if p.field != p.label and reason.startswith(p.label + " "):
            reason = p.field + reason[len(p.label):]
        self.report(reason, p.field)

    def clear(self) -> None:
        """A new request: the solver's last error is over; a refused input only once the inputs differ."""
        self.status.line.set(error="")
        if self.controls.raw_values() != self.state.inputs_at_error:
            self.status.line.set(input_error="")
            self.marks.clear()

    def table_keeps_its_values(self) -> None:
        """With the paper's table the tolerance and the seed are the preset's: a typed one is put back, and said so
        at the field (a value out of range is refused as such by the reading that follows)."""
        c, st = self.controls, self.state
        if str(c.value("error_source")) != ERROR_SOURCES["table"]:
            return
        try:
            BY_KEY["tolerance_um"].validate(c.read_tolerance())
            BY_KEY["seed"].validate(c.value("seed"))
        except InputError:
            return
        fixed = st.settings.replace(tolerance_um=base_tolerance_um(st.base_case), seed=st.base_case.seed)
        shown = {"tolerance_um": c.read_tolerance(), "seed": c.value("seed")}
        typed = [k for k, v in shown.items() if v != getattr(fixed, k)]
        for key in typed:
            c.restore(key, fixed)
        was_table = st.settings.error_source == ERROR_SOURCES["table"]
        if typed and was_table:  # typed while the table was on (not a switch back to the table)
            reason = f"{BY_KEY[typed[0]].field} {table_locks_text()}"
            st.inputs_at_error = c.raw_values()
            self.marks.mark(c.widgets[typed[0]], reason)
            self.status.set(input_error=reason)

    def lock_table_widgets(self) -> None:
        """The paper's table ignores tolerance and seed: their widgets are disabled, saying why."""
        c = self.controls
        c.errors_from_table(str(c.value("error_source")) == ERROR_SOURCES["table"], table_locks_text())
