"""Names for the lines of a response spectrum excited by the whole error spectrum: k·f_m ± j·f_p ± l·f_g.

With the hunting-cycle spectrum (N_e = lcm(z1, z2) mesh cycles) the response has lines at multiples of f_m/N_e
besides the mesh harmonics k·f_m: the shaft-order sidebands a measured gear spectrum shows. f_p = f_m/z1 and
f_g = f_m/z2 are the pinion's and the gear's rotation frequencies, so a line at k + d mesh orders is
k·f_m + j·f_p + l·f_g with j/z1 + l/z2 = d. The name chosen is the one with the fewest shaft orders |j| + |l|
(up to MAX_ORDER each; a pinion order before a gear order on a tie); a line no such name fits keeps its
frequency only.
"""
from __future__ import annotations

import numpy as np

MAX_ORDER = 12  # shaft orders tried on each side of a mesh harmonic
LABELLED = 6  # sideband peaks named in one spectrum, the largest first
PEAK_FRACTION = 1e-3  # a peak below this fraction of the spectrum's largest is not named


def shaft_orders(f_mesh_orders: float, z1: int, z2: int) -> tuple[int, int, int] | None:
    """(k, j, l) with f = k + j/z1 + l/z2 (mesh orders) to within a quarter of the hunting cycle's line
    spacing, the fewest shaft orders first; None when none up to MAX_ORDER fits."""
    ne = int(np.lcm(z1, z2))
    k = int(round(f_mesh_orders))
    offset = (f_mesh_orders - k) * ne  # in lines of the hunting cycle
    best = None
    for j in range(-MAX_ORDER, MAX_ORDER + 1):
        for l in range(-MAX_ORDER, MAX_ORDER + 1):
            if abs(j * (ne // z1) + l * (ne // z2) - offset) < 0.25:
                key = (abs(j) + abs(l), abs(l), -j)
                if best is None or key < best[0]:
                    best = (key, j, l)
    return None if best is None else (k, best[1], best[2])


def sideband_text(k: int, j: int, l: int) -> str:
    """'2f<sub>m</sub> − 3f<sub>p</sub> + f<sub>g</sub>' (plotly's own markup; every part is a number)."""
    parts = [f"{k if k != 1 else ''}f<sub>m</sub>"] if k else []
    for n, sub in ((j, "p"), (l, "g")):
        if n:
            sign = "+" if n > 0 else "−"
            mag = abs(n)
            term = f"{mag if mag != 1 else ''}f<sub>{sub}</sub>"
            parts.append(f"{sign} {term}" if parts else (term if n > 0 else f"−{term}"))
    return " ".join(parts)


def sideband_peaks(f: np.ndarray, a: np.ndarray, z1: int, z2: int) -> list[tuple[float, float, str]]:
    """The largest sideband peaks of a spectrum (f in mesh orders, amplitude a) with their names:
    [(f, a, text)], at most LABELLED, mesh harmonics themselves left out (the axis names them)."""
    f, a = np.asarray(f, float), np.asarray(a, float)
    if a.size < 3 or not np.isfinite(a).any():
        return []
    top = float(np.nanmax(a))
    inner = (a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]) & (a[1:-1] > PEAK_FRACTION * top)
    idx = np.where(inner)[0] + 1
    out = []
    for i in idx[np.argsort(a[idx])[::-1]]:
        orders = shaft_orders(float(f[i]), z1, z2)
        if orders is None or (orders[1] == 0 and orders[2] == 0):
            continue
        out.append((float(f[i]), float(a[i]), sideband_text(*orders)))
        if len(out) == LABELLED:
            break
    return out
