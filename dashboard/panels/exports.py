"""The export buttons: each file goes to the browser that clicked, built from a snapshot of the session.

Anyone may click them (a viewer's download changes nothing for the others), so their handles are the guard's
exempt inputs: :meth:`ExportsPanel.handles`.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..export import data_json, figures_html, point_csv, setting_toml, sweeps_csv
from ..export_gate import GATE

KINDS = {  # key -> (button label, hint)
    "html": ("Figures (HTML)", "all current plots in one offline HTML file"),
    "csv": ("Data (CSV)", "time history, and the sweep if there is one"),
    "json": ("Data (JSON)", "setting, point solve and sweeps"),
    "toml": ("Setting (TOML)", "reopen with run_dashboard.py --preset FILE"),
}


@dataclass(frozen=True)
class ExportSnapshot:
    """What an export is made of, taken in one go on the session's thread."""

    case: object
    settings: object
    point_result: object
    sweep_runs: list
    figures: list  # (title, figure)


def export_files(kind: str, snap: ExportSnapshot) -> list[tuple[str, bytes]]:
    """(filename, content) pairs of an export (what the buttons send)."""
    name = snap.case.name
    if kind == "toml":
        return [(f"{name}.toml", setting_toml(snap.case, snap.settings).encode())]
    if kind == "html":
        return [(f"{name}-figures.html", figures_html(snap.figures, title=f"spurdyn: {name}").encode())]
    if kind == "csv":
        out = []
        if snap.point_result is not None:
            out.append((f"{name}-time.csv", point_csv(snap.point_result.response).encode()))
        if snap.sweep_runs:
            out.append((f"{name}-sweep.csv", sweeps_csv(snap.sweep_runs).encode()))
        return out
    if kind == "json":
        text = data_json(setting_toml(snap.case, snap.settings), snap.point_result, snap.sweep_runs)
        return [(f"{name}-data.json", text.encode())]
    raise ValueError(f"unknown export kind {kind!r}")


def send_export(kind: str, snap: ExportSnapshot, client, *, on_error) -> None:
    """Build the files on the one export thread, at most one export per client at a time (dashboard/export_gate.py
    bounds the memory), and send them to that client; a failure is reported by ``on_error(text)``."""
    def build_and_send():
        try:
            files = export_files(kind, snap)
        except Exception as exc:  # an export must never take the server down
            on_error(f"export failed: {exc}")
            return
        for filename, content in files:
            client.send_file_download(filename, content, save_immediately=True)

    GATE.submit(client.client_id, client, build_and_send)


class ExportsPanel:
    """Args:
        gui: ``server.gui`` or ``client.gui``.
        on_export: ``on_export(kind, client)`` when a button is clicked (viser's callback threads).
    """

    def __init__(self, gui, *, on_export):
        self.buttons = {}
        with gui.add_folder("Export", expand_by_default=False):
            for kind, (label, hint) in KINDS.items():
                self.buttons[kind] = gui.add_button(label, hint=hint)
        for kind, button in self.buttons.items():
            button.on_click(lambda event, kind=kind: on_export(kind, event.client) if event.client else None)

    def handles(self) -> list:
        return list(self.buttons.values())
