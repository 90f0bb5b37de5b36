"""The speeds worth a look in a pair of sweeps: jumps, contact-loss and backside-impact edges, period changes,
chaotic bands and unbounded ranges, each with its Ω (the dashboard only formats them).

Jumps: where the forward and the backward sweep disagree the response has two coexisting branches (a hysteresis
loop); each sweep leaves the loop by a jump at the end it runs into (the forward sweep at the loop's upper speed,
the backward at its lower one). Up or down is the sign of that sweep's change in max x̄ across the jump.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bifurcation import true_runs
from .regimes import DOUBLE_SIDED, NO_IMPACT, classify_sweep
from .validity import sweep_spans

# Two branches differ when their max x̄ differ by more than this (in backlashes): far above the period test's
# relative 1e-6 and the integrator's accuracy, far below any jump a plot shows (the paper's jumps are ~0.3).
BRANCH_TOL = 0.02


@dataclass(frozen=True)
class Notable:
    what: str
    speed: float
    direction: str = ""

    def to_dict(self) -> dict:
        return {"what": self.what, "speed": self.speed, "direction": self.direction}


def _ordered(res):
    order = np.argsort(np.asarray(res.speed, float))
    return order, np.asarray(res.speed, float)[order]


def _ok(res, order):
    return np.array([str(res.status[i]) in ("periodic", "not_periodic") for i in order])


def hysteresis_jumps(forward, backward, *, tol: float = BRANCH_TOL) -> list[Notable]:
    """Jump-up and jump-down speeds of each loop where the two sweeps (same grid) differ."""
    of, sf = _ordered(forward)
    ob, sb = _ordered(backward)
    if sf.shape != sb.shape or not np.allclose(sf, sb):
        return []
    mf, mb = np.asarray(forward.max, float)[of], np.asarray(backward.max, float)[ob]
    ok = _ok(forward, of) & _ok(backward, ob) & np.isfinite(mf) & np.isfinite(mb)
    differ = ok & (np.abs(mf - mb) > tol)
    out = []
    for i, j in true_runs(differ):
        if j + 1 < differ.size and ok[j + 1]:  # forward leaves the loop between j and j + 1
            out.append(Notable(f"jump-{'up' if mf[j + 1] > mf[j] else 'down'} (forward)", float(sf[j + 1]), "forward"))
        if i > 0 and ok[i - 1]:  # backward leaves it between i and i − 1
            out.append(Notable(f"jump-{'up' if mb[i - 1] > mb[i] else 'down'} (backward)", float(sf[i - 1]),
                               "backward"))
    return out


def edges(res, chaotic=None) -> list[Notable]:
    """Onset and end of contact loss and of backside impact, period changes and chaotic bands along one sweep,
    in the order it ran."""
    d = str(res.direction)
    sp = np.asarray(res.speed, float)
    ok = np.array([str(s) in ("periodic", "not_periodic") for s in res.status])
    regime = classify_sweep(res.contact_fraction)
    loss = np.array([r != NO_IMPACT for r in regime])
    back = np.array([r == DOUBLE_SIDED for r in regime])
    period = np.asarray(res.period, int)
    chaos = np.zeros(sp.size, bool) if chaotic is None else np.asarray(chaotic, bool)
    out = []
    for i in range(1, sp.size):
        if not (ok[i] and ok[i - 1]):
            continue
        s = float(sp[i])
        for flag, name in ((loss, "contact loss"), (back, "backside impact")):
            if flag[i] != flag[i - 1]:
                out.append(Notable(f"{name} {'begins' if flag[i] else 'ends'} ({d})", s, d))
        if chaos[i] != chaos[i - 1]:
            out.append(Notable(f"chaotic band {'begins' if chaos[i] else 'ends'} ({d})", s, d))
        elif period[i] != period[i - 1] and not chaos[i]:
            what = "not periodic" if period[i] == 0 else f"period {period[i]}T"
            out.append(Notable(f"{what} begins ({d})", s, d))
    return out


def notable_speeds(runs, chaotic: dict | None = None, *, max_items: int = 24) -> list[Notable]:
    """All notable speeds of the with-error runs [(label, SweepResult, is_reference)], sorted by Ω.

    chaotic: optional {label: bool array per speed} (from solver.analysis.sweep_analysis).
    """
    items = [r for r in runs if not r[2]] or list(runs)
    out = []
    for label, res, _ in items:
        mx = np.where([str(s) in ("periodic", "not_periodic") for s in res.status], np.asarray(res.max, float), np.nan)
        if np.isfinite(mx).any():  # of the speeds that are data
            i = int(np.nanargmax(mx))
            out.append(Notable(f"largest amplitude ({label})", float(res.speed[i]), str(res.direction)))
        out += edges(res, (chaotic or {}).get(label))
        for span in sweep_spans(res):
            out.append(Notable(span.text() + f" ({label})", span.lo, str(res.direction)))
    fw = [r for _, r, _ in items if str(r.direction) == "forward"]
    bw = [r for _, r, _ in items if str(r.direction) == "backward"]
    if fw and bw:
        out += hysteresis_jumps(fw[0], bw[0])
    out.sort(key=lambda n: n.speed)
    return out[:max_items]
