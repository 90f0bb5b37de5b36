"""The design review report: one HTML file that opens offline (plotly.js inlined once).

Contents: the inputs table (gear data of the baseline and now, the operating point, the options, spurdyn's version
and the date), every figure as drawn (now, with the baseline as a grey ghost), the key-numbers table and the
notes. Every text from a user or a file (names, notes, the case's name and description) is HTML-escaped and
bounded; nothing of it becomes markup.
"""
from __future__ import annotations

import datetime
import html

from .export import figure_sections
from .gear_data import FIELDS, form_values

NOTES_MAX_CHARS = 4000


def _esc(text, max_chars: int = 300) -> str:
    s = str(text)
    if len(s) > max_chars:
        s = s[:max_chars] + "…"
    return html.escape(s, quote=True)


def version() -> str:
    try:
        from importlib.metadata import version as v

        return v("spurdyn")
    except Exception:  # not installed as a package: say so rather than invent a number
        return "unknown (not installed as a package)"


def _table(rows, head) -> str:
    """Rows of plain text; a row whose baseline and now differ is marked (class "changed")."""
    out = ["<table><tr>" + "".join(f"<th>{_esc(h)}</th>" for h in head) + "</tr>"]
    for r in rows:
        changed = len(r) >= 3 and r[1] not in ("—", r[2])
        out.append(f"<tr{' class=changed' if changed else ''}>" + "".join(f"<td>{_esc(c)}</td>" for c in r)
                   + "</tr>")
    return "\n".join(out) + "</table>"


def _shown(value) -> str:
    return value if isinstance(value, str) else f"{value:.6g}"  # the relief shape is text


def input_rows(now, baseline) -> list[tuple[str, str, str]]:
    """(input, baseline, now) rows: gear data in the form's units, operating point, errors, options."""
    vn = form_values(now.case)
    vb = form_values(baseline.case) if baseline is not None else {}
    rows = [("case", baseline.case.name if baseline else "—", now.case.name)]
    for f in FIELDS:
        label = f"{'.'.join(f.path)} ({f.unit})" if f.unit else ".".join(f.path)
        rows.append((label, _shown(vb[f.key]) if f.key in vb else "—", _shown(vn[f.key])))

    def op(snap):
        if snap is None:
            return {}
        c, s = snap.case, snap.settings
        return {"torque (N m)": f"{c.torque_Nm:g}", "damping ratio ζ": f"{c.damping_ratio:g}",
                "speed Ω": f"{s.speed:.4f}", "errors": (f"{c.error_source}" if c.errors_enabled else "off"),
                "error seed": str(c.seed), "involute tolerance (µm)": ", ".join(
                    f"{t.involute_tolerance_m * 1e6:g}" for t in c.tolerance) if c.tolerance else "—",
                "smoothing α (1/m)": f"{c.smoothing_alpha_per_m:g}" if c.smoothing_alpha_per_m else "exact dead zone",
                "stiffness options": ", ".join(f"{k}={v}" for k, v in c.stiffness_options.to_dict().items()),
                "sweep": f"Ω {s.sweep_start:g}–{s.sweep_stop:g}, {s.sweep_points} points, {s.sweep_direction}"}
    on, ob = op(now), op(baseline)
    for k, v in on.items():
        rows.append((k, ob.get(k, "—"), v))
    return rows


def review_html(*, now, baseline, figures, rows, notes: str, legend: str) -> str:
    """The report page. ``figures``: (title, Fig or None); ``rows``: the key-numbers table (comparison_rows)."""
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    parts = [f"<p>spurdyn {_esc(version())} · {date} · {_esc(legend or 'no baseline pinned')}</p>",
             "<h2>Inputs</h2>", _table(input_rows(now, baseline), ("input", "baseline", "now")),
             "<h2>Key numbers</h2>", _table(rows, ("quantity", "baseline", "now", "difference")),
             "<h2>Notes</h2>", f"<pre class='notes'>{_esc(notes, NOTES_MAX_CHARS) or '(none)'}</pre>",
             "<h2>Figures</h2>"]
    parts += figure_sections([(_esc(title), fig) for title, fig in figures], heading="h3")
    style = ("body{font-family:sans-serif;max-width:1000px;margin:auto}table{border-collapse:collapse;"
             "font-size:0.9em}td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}"
             ".notes{white-space:pre-wrap;background:#f6f6f6;padding:6px}tr.changed td{font-weight:bold;"
             "background:#fff6d6}")
    title = f"spurdyn design review: {_esc(now.case.name)}"
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{title}</title><style>{style}</style>"
            f"</head><body><h1>{title}</h1>\n" + "\n".join(parts) + "</body></html>\n")
