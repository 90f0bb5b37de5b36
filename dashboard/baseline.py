"""Baseline and variants of a design review: a frozen result, its key numbers, and the difference to now.

A :class:`Snapshot` is what "pin as baseline" keeps: the case, the settings, the point result's engineer's numbers,
the sweeps and the raw (dimensionless, undecorated) figures, so every plot can show it as a ghost later.
:func:`key_numbers` reads the numbers a gear engineer compares; :func:`comparison_rows` puts two snapshots side by
side with the difference in %. Plain data, no viser. Names a user types are bounded here and escaped where shown.
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field

import numpy as np

MAX_VARIANTS = 6  # kept per session (the oldest goes first); the issue asks for at least two
NAME_MAX_CHARS = 60
NO_NAME = "variant"


@dataclass
class Snapshot:
    name: str
    case: object
    settings: object
    scale: object  # the model's PhysicalScale (None: dimensionless)
    stiffness: object  # MeshStiffness or None
    dynamic: object  # DynamicFactor or None
    iso: object  # IsoKv or None
    sweep_runs: list = field(default_factory=list)
    figures: dict = field(default_factory=dict)  # plot key -> raw Fig


def describe(case) -> str:
    """A short description of a case for a legend: name, tip relief of both gears, torque."""
    p, g = case.pair.pinion.relief, case.pair.gear.relief
    relief = ("no relief" if not (p.is_modified or g.is_modified)
              else f"tip relief {p.tip_magnitude_m * 1e6:.3g}/{g.tip_magnitude_m * 1e6:.3g} µm")
    return f"{case.name}, {relief}, {case.torque_Nm:g} N m"


def bounded_name(text, fallback: str) -> str:
    s = " ".join(str(text or "").split())
    s = "".join(ch for ch in s if ch.isprintable())
    return (s[:NAME_MAX_CHARS] if s else fallback)


class Variants:
    """At most MAX_VARIANTS named snapshots, newest last; one of them may be the baseline."""

    def __init__(self):
        self._items: collections.OrderedDict[str, Snapshot] = collections.OrderedDict()
        self._used: dict[str, int] = {}  # name -> times given (a name is never given twice in a session)
        self.baseline: str | None = None

    def add(self, snap: Snapshot) -> str:
        n = self._used.get(snap.name, 0) + 1
        self._used[snap.name] = n
        name = snap.name if n == 1 else f"{snap.name} ({n})"  # a second "variant" is "variant (2)"
        snap.name = name
        self._items[name] = snap
        while len(self._items) > MAX_VARIANTS:
            old, _ = self._items.popitem(last=False)
            if old == self.baseline:
                self.baseline = None
        return name

    def names(self) -> list[str]:
        return list(self._items)

    def get(self, name: str | None) -> Snapshot | None:
        return self._items.get(name) if name else None

    @property
    def current(self) -> Snapshot | None:
        return self.get(self.baseline)


def _sweep_runs_with_errors(runs):
    return [(label, res) for label, res, ref in runs if not ref]


def _peak(runs):
    best = (math.nan, math.nan)
    for _, res in _sweep_runs_with_errors(runs):
        mx = np.asarray(res.max, float)
        if np.any(np.isfinite(mx)):
            i = int(np.nanargmax(mx))
            if not mx[i] <= best[0]:
                best = (float(mx[i]), float(res.speed[i]))
    return best


def _contact_loss_range(runs):
    speeds = [float(s) for _, res in _sweep_runs_with_errors(runs)
              for s, cf in zip(res.speed, np.asarray(res.contact_fraction)) if cf[1] > 0]
    return (min(speeds), max(speeds)) if speeds else None


def key_numbers(snap: Snapshot) -> dict:
    """name -> (value, unit, text): the numbers of the key-numbers table (NaN where the snapshot has none)."""
    nan = math.nan
    st, sc = snap.stiffness, snap.scale
    two_b_um = sc.backlash_m * 1e6 if sc is not None else nan
    rpm = (60.0 * sc.omega_n_rad_s / (2 * math.pi) / sc.pinion_teeth) if sc is not None else nan
    peak_x, peak_speed = _peak(snap.sweep_runs)
    loss = _contact_loss_range(snap.sweep_runs)
    out = {
        "k_mean": (st.k_mean * 1e-6 if st else nan, "N/µm"),
        "k_pp": (st.k_pp * 1e-6 if st else nan, "N/µm"),
        "STE_pp": (st.ste_pp * 1e6 if st else nan, "µm"),
        "peak DTE (sweep)": (peak_x * two_b_um, "µm"),
        "speed of the peak": (peak_speed * rpm, "rpm"),
        "contact loss from": ((loss[0] * rpm) if loss else nan, "rpm"),
        "contact loss to": ((loss[1] * rpm) if loss else nan, "rpm"),
        "K_v (spurdyn, at Ω)": (snap.dynamic.k_v if snap.dynamic is not None else nan, ""),
        "K_v (ISO 6336-1 B, at Ω)": (snap.iso.k_v if snap.iso is not None else nan, ""),
    }
    return out


def _fmt(v: float) -> str:
    if not math.isfinite(v):
        return "—"
    return f"{v:.4g}" if abs(v) < 1e3 else f"{v:.0f}"


def difference_pct(base: float, now: float) -> float:
    if not (math.isfinite(base) and math.isfinite(now)) or base == 0:
        return math.nan
    return 100.0 * (now - base) / abs(base)


def comparison_rows(base: Snapshot | None, now: Snapshot) -> list[tuple[str, str, str, str]]:
    """(quantity with unit, baseline, now, difference %) rows, plain text. No baseline: its column is "—"."""
    kn = key_numbers(now)
    kb = key_numbers(base) if base is not None else {}
    rows = []
    for name, (v, unit) in kn.items():
        b = kb.get(name, (math.nan, unit))[0]
        d = difference_pct(b, v)
        label = f"{name} ({unit})" if unit else name
        rows.append((label, _fmt(b), _fmt(v), "—" if not math.isfinite(d) else f"{d:+.1f} %"))
    return rows
