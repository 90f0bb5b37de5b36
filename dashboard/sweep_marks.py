"""What the sweep figures need beyond the numbers: which speeds are data, their regime class, and the marks and
words for the speeds the model cannot stand behind (solver.analysis.validity)."""
from __future__ import annotations

import numpy as np

from solver.analysis.regimes import classify_sweep
from solver.analysis.validity import BEYOND, UNBOUNDED, sweep_spans

DATA_STATUS = ("periodic", "not_periodic")
# (legend name, per-run name, marker symbol, colour): one legend entry per kind (a run's label made the entry too
# long for a two-column legend), the run in each mark's own name and hover
INVALID_STYLE = {UNBOUNDED: ("grows without bound", "unbounded", "triangle-up", "#b00020"),
                 BEYOND: ("outside the model's validity", "beyond validity", "triangle-up-open", "#b00020")}


def valid_mask(res) -> np.ndarray:
    """True at the speeds whose numbers are data (bounded, within the model's validity)."""
    return np.array([str(s) in DATA_STATUS for s in res.status], dtype=bool)


def _kind(status: str) -> str | None:
    if status in ("diverged", UNBOUNDED):
        return UNBOUNDED
    return BEYOND if status == BEYOND else None


def regime_labels(res) -> list[str]:
    """Impact regime per speed, "chaotic" where the sweep carries a positive chaos verdict (ClassifiedSweep)."""
    labels = classify_sweep(res.contact_fraction)
    chaotic = getattr(res, "chaotic", None)
    if chaotic is not None:
        labels = ["chaotic" if c else lab for lab, c in zip(labels, np.asarray(chaotic, bool))]
    return labels


def chaotic_flags(runs) -> dict:
    """{label: chaotic per speed} of the runs that carry the chaos analysis."""
    return {label: np.asarray(res.chaotic, bool) for label, res, _ in runs
            if getattr(res, "chaotic", None) is not None}


def mark_invalid(fig, runs, y_range) -> None:
    """Invalid speeds as marks on the top edge of the plot (paper y = 1, so they never stretch the autorange),
    and one plain-words line per range."""
    spans, seen, legends = [], set(), set()
    for label, res, _ in runs:
        kinds = [_kind(str(s)) for s in res.status]
        for kind, (legend, name, symbol, color) in INVALID_STYLE.items():
            sel = np.array([k == kind for k in kinds])
            if not sel.any():
                continue
            xs = np.asarray(res.speed, float)[sel]
            marker = dict(color=color, size=8, symbol=symbol)
            if kind not in legends:  # the legend's entry: no data of its own
                legends.add(kind)
                fig.add_trace({"type": "scatter", "x": [None], "y": [None], "mode": "markers", "name": legend,
                               "legendgroup": kind, "marker": marker, "hoverinfo": "skip"})
            # a scatter cannot use paper coordinates: a hidden fixed axis 0…1 over the plot holds the edge marks
            fig.add_trace({"type": "scatter", "x": xs.astype(np.float32), "y": np.ones(xs.size, np.float32),
                           "yaxis": "y9", "mode": "markers", "name": f"{label}: {name}", "cliponaxis": False,
                           "legendgroup": kind, "showlegend": False, "marker": marker,
                           "hovertemplate": f"{label}: {legend} at Ω = %{{x:.3f}}<extra></extra>"})
            fig.update_layout(yaxis9=dict(overlaying="y", range=[0, 1], visible=False, fixedrange=True))
        for sp in sweep_spans(res):
            key = (sp.kind, round(sp.lo, 6), round(sp.hi, 6))
            if key not in seen:
                seen.add(key)
                spans.append(f"{label}: {sp.text()}")
    shift_px = 0  # stacked in pixels: a fraction of the plot's height overlapped on a short plot
    for text in spans[:3]:
        lines = wrap(text)  # one long line ran off a ~440 px plot
        fig.add_annotation(text="<br>".join(lines), x=0.01, y=0.98, yshift=-shift_px, xref="paper", yref="paper",
                           xanchor="left", yanchor="top", align="left", showarrow=False,
                           font=dict(size=9, color="#b00020"), bgcolor="rgba(255,255,255,0.85)")
        shift_px += 12 * len(lines) + 4


def wrap(text: str, width: int = 70) -> list[str]:
    """``text`` in lines of at most ``width`` characters, broken at spaces."""
    lines, line = [], ""
    for w in text.split():
        if line and len(line) + 1 + len(w) > width:
            lines.append(line)
            line = ""
        line = f"{line} {w}".strip()
    return lines + [line] if line else lines
