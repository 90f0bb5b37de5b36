"""Exports: the current figures as one standalone HTML file, the data as CSV/JSON, the full setting as TOML.

The setting TOML is exactly ``Case.to_toml()`` (so ``python -m solver … FILE`` and ``run_dashboard.py --preset
FILE`` rebuild the same Case, seed included), followed by comment lines ``#% dashboard.<key> = <value>`` holding
what the Case does not (the speed and the sweep settings). TOML readers ignore comments; the dashboard reads them.
"""
from __future__ import annotations

import io
import json
import re

import numpy as np

from solver.fileio import json_default

from . import figures as F
from .params import NOT_IN_CASE

DASHBOARD_KEYS = NOT_IN_CASE  # the speed and the sweep settings
_LINE = re.compile(r"^#% dashboard\.(\w+) = (.+)$")


def setting_toml(case, settings) -> str:
    lines = [case.to_toml().rstrip("\n"), "",
             "# Dashboard view of this case (comments: the case above is complete without them).",
             "# Reopen: python run_dashboard.py --preset THIS_FILE   or   python -m solver simulate THIS_FILE ..."]
    for key in DASHBOARD_KEYS:
        lines.append(f"#% dashboard.{key} = {json.dumps(getattr(settings, key))}")
    return "\n".join(lines) + "\n"


def read_dashboard_comments(text: str) -> dict:
    """The ``#% dashboard.*`` values of a setting TOML (unknown keys are ignored, bad values raise)."""
    from solver.validation import InputError

    out = {}
    for line in text.splitlines():
        m = _LINE.match(line.strip())
        if m and m.group(1) in DASHBOARD_KEYS:
            try:
                out[m.group(1)] = json.loads(m.group(2))
            except json.JSONDecodeError:
                raise InputError(f"dashboard.{m.group(1)}", f"has an unreadable value {m.group(2)!r}") from None
    return out


def read_view(text: str) -> dict:
    """The ``#% dashboard.*`` values of a setting TOML, each checked as its widget checks it (InputError names
    the field): what an uploaded setting brings besides its Case."""
    from solver.validation import InputError

    from .params import BY_KEY

    view = read_dashboard_comments(text)
    for key, value in view.items():
        BY_KEY[key].validate(value)
    start, stop = view.get("sweep_start"), view.get("sweep_stop")
    if start is not None and stop is not None and stop <= start:
        raise InputError(BY_KEY["sweep_stop"].field, f"must be above 'from' ({start:g}), got {stop:g}")
    return view


def figure_sections(figs: list[tuple[str, object]], *, heading: str = "h2") -> list[str]:
    """One HTML section a figure (plotly.js inlined in the first only, so the page opens offline)."""
    parts = []
    for name, fig in figs:
        if fig is None:
            continue
        fig = fig.to_plotly() if hasattr(fig, "to_plotly") else fig
        body = fig.to_html(full_html=False, include_plotlyjs=not parts, default_width="100%",
                           default_height="420px")
        parts.append(f"<{heading}>{name}</{heading}>\n{body}")
    return parts


def figures_html(figs: list[tuple[str, object]], *, title: str = "spurdyn dashboard export") -> str:
    """One self-contained HTML page (plotly.js inlined once, so it opens offline)."""
    parts = figure_sections(figs)
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{title}</title>"
            f"<style>body{{font-family:sans-serif;max-width:1000px;margin:auto}}</style></head><body>"
            f"<h1>{title}</h1>\n" + "\n".join(parts) + "</body></html>\n")


def point_csv(resp) -> str:
    """The time history of a point solve: τ, t/T_mesh, x̄, x̄', z̄, ē, contact state."""
    buf = io.StringIO()
    buf.write(f"# spurdyn point solve at speed {float(resp.speed)!r}; status {resp.status}; period {resp.period}\n")
    buf.write("tau,mesh_cycles,x_over_2b,dx_dtau,z_over_2b,error_over_2b,contact\n")
    cyc = F.mesh_cycles(resp)
    cols = [np.asarray(resp.tau), cyc, np.asarray(resp.x), np.asarray(resp.dx), np.asarray(resp.z),
            np.asarray(resp.error)]
    contact = np.asarray(resp.contact)
    for i in range(len(cyc)):
        buf.write(",".join(repr(float(c[i])) for c in cols) + f",{int(contact[i])}\n")
    return buf.getvalue()


def sweeps_csv(runs) -> str:
    """All sweep runs: label, reference flag, speed, max, min, rms, period (0 = not periodic)."""
    buf = io.StringIO()
    buf.write("run,without_errors,speed,max_x_over_2b,min_x_over_2b,rms_x_over_2b,period\n")
    for label, res, ref in runs:
        for i in range(len(res.speed)):
            buf.write(f"{label},{int(bool(ref))},{float(res.speed[i])!r},{float(res.max[i])!r},"
                      f"{float(res.min[i])!r},{float(res.rms[i])!r},{int(res.period[i])}\n")
    return buf.getvalue()


def data_json(setting_text: str, point_result, runs) -> str:
    d = {"setting_toml": setting_text,
         "point": point_result.response.to_dict() if point_result is not None else None,
         "sweeps": [{"label": label, "without_errors": bool(ref), "result": res.to_dict()} for label, res, ref in runs]}
    return json.dumps(d, allow_nan=False, default=json_default)
