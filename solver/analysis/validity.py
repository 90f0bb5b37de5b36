"""Responses the model cannot stand behind: unbounded growth (parametric instability) and beyond-validity amplitude.

Why a growth-rate test and not only NaN: once the teeth hit both flanks with an amplitude A ≫ ½ the offsets ±½,
the load F and the error ē are small against A and the equation of motion tends to the homogeneous system
z'' + 2ζz' + k_d(τ) z = 0 (z > 0) / k_b(τ) z = 0 (z < 0), which is linear in A. Its growth rate per mesh period
λ∞ (the largest Lyapunov exponent of that cone system) does not depend on A: where λ∞ > 0 the mesh-stiffness
variation pumps more energy per cycle than damping removes, and any response that reaches double-sided contact
grows geometrically, without bound (a parametric instability of the mesh stiffness). Without the stiffness
variation λ∞ = −2πζ/Ω exactly (the damped free decay over one mesh period), which is what this measures away
from the unstable zones. A speed is `unbounded` when the trajectory's envelope grows over the record *and* λ∞ > 0
there: the observed growth has the physical cause, so a bounded chaotic burst is not mistaken for it.

Beyond validity: the mesh stiffness is the loaded tooth contact analysis at the nominal load and the contact stays
on the involute inside the path of contact; both hold for tooth compressions |z| − ½ of the order of the
backlash. `MAX_COMPRESSION_BACKLASHES` is that bound: for the paper's pairs 2b ≈ 0.31 mm and the static
compression is F·2b ≈ 0.01–0.05 mm, so two backlashes is ≥ 12× the static tooth force, far past what the stiffness
model was computed for (and past the teeth's strength). Bounded orbits beyond it are model solutions, but shown as
"outside the model's validity", never as data.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# The amplitude at which λ∞ is measured (in backlashes): the offsets ±½ and F are then 1e-6 of the state, so the
# cone system is reproduced to that relative accuracy; far from the 1e6 divergence bound of the integrator's sweep.
PROBE_AMPLITUDE = 1.0e4
# λ∞ from BLOCKS blocks of BLOCK_PERIODS mesh periods, the first SKIP_BLOCKS dropped (the state direction settles
# on the dominant Floquet direction within a few periods: |λ2 − λ1| is O(0.1) per period away from the boundary).
BLOCK_PERIODS, BLOCKS, SKIP_BLOCKS = 5, 24, 4
# The trajectory's envelope must grow through each of ENVELOPE_PARTS equal parts of the record.
ENVELOPE_PARTS = 4
MAX_COMPRESSION_BACKLASHES = 2.0

OK, UNBOUNDED, BEYOND = "ok", "unbounded", "beyond_validity"


def large_amplitude_growth(model, speed: float, *, options=None) -> float:
    """λ∞: growth rate per mesh period of a response of amplitude ≫ ½ (double-sided contact), from the period map.

    The state is renormalised to PROBE_AMPLITUDE after each block (the cone system is linear in the amplitude).
    """
    from ..integrator import period_map

    x = np.array([PROBE_AMPLITUDE, 0.0])
    logs = []
    for b in range(BLOCKS):
        y, _ = period_map(model, float(speed), x, n_periods=BLOCK_PERIODS, with_jacobian=False, options=options)
        r = math.hypot(y[0], y[1]) / math.hypot(x[0], x[1])
        if b >= SKIP_BLOCKS:
            logs.append(math.log(r) / BLOCK_PERIODS)
        x = y * (PROBE_AMPLITUDE / math.hypot(y[0], y[1]))
    return float(np.mean(logs))


def envelope_grows(samples) -> bool:
    """True when max |sample| rises through each of ENVELOPE_PARTS consecutive parts of the record (non-finite
    samples, the integrator's overflow, count as growth)."""
    s = np.asarray(samples, float)
    s = s[~np.isnan(s)] if np.isfinite(s).any() else s
    if s.size and not np.all(np.isfinite(s)):
        return True
    if s.size < 2 * ENVELOPE_PARTS:
        return False
    env = [float(np.max(np.abs(p))) for p in np.array_split(s, ENVELOPE_PARTS)]
    return all(b > a for a, b in zip(env, env[1:])) and env[-1] > 1.0  # beyond the backlash, not a transient ripple


def verdicts(model, speeds, status, maxima, minima, poincare) -> tuple[list[str], np.ndarray]:
    """Per speed: (OK | UNBOUNDED | BEYOND, λ∞ where computed, else NaN).

    Diverged speeds (non-finite, or past the integrator's bound) are unbounded; a not-periodic speed whose
    envelope grows is unbounded if λ∞ > 0 there; a bounded response with a compression beyond the validity bound
    is BEYOND.
    """
    out, lam = [], np.full(len(speeds), np.nan)
    for i, s in enumerate(speeds):
        st = str(status[i])
        if st in ("diverged", UNBOUNDED) or (st == "not_periodic" and envelope_grows(poincare[i])):
            lam[i] = large_amplitude_growth(model, float(s))
            out.append(UNBOUNDED if st in ("diverged", UNBOUNDED) or lam[i] > 0 else OK)
        else:
            out.append(OK)
        if out[-1] == OK and np.isfinite(maxima[i]) and max(maxima[i], -minima[i]) - 0.5 > MAX_COMPRESSION_BACKLASHES:
            out[-1] = BEYOND
    return out, lam


@dataclass(frozen=True)
class Span:
    """A run of consecutive speeds with one verdict (lo ≤ hi, the sweep's own speeds)."""

    kind: str
    lo: float
    hi: float

    def text(self) -> str:
        where = f"Ω {self.lo:.3f}" if self.lo == self.hi else f"Ω {self.lo:.3f}–{self.hi:.3f}"
        if self.kind == UNBOUNDED:
            return (f"{where}: the response grows without bound (parametric instability of the mesh stiffness): "
                    "outside the model's validity")
        return (f"{where}: the teeth are compressed by more than {MAX_COMPRESSION_BACKLASHES:g} backlashes (next to "
                "the parametric instability): outside the model's validity")

    def to_dict(self) -> dict:
        return {"kind": self.kind, "from": self.lo, "to": self.hi, "text": self.text()}


def spans(speeds, verdict) -> list[Span]:
    """The runs of UNBOUNDED and BEYOND speeds, in increasing Ω."""
    order = np.argsort(np.asarray(speeds, float))
    sp = np.asarray(speeds, float)[order]
    vd = [verdict[i] for i in order]
    out, i = [], 0
    while i < len(sp):
        if vd[i] == OK:
            i += 1
            continue
        j = i
        while j + 1 < len(sp) and vd[j + 1] == vd[i]:
            j += 1
        out.append(Span(vd[i], float(sp[i]), float(sp[j])))
        i = j + 1
    return out


def sweep_spans(sweep) -> list[Span]:
    """The invalid spans of a SweepResult (its status already carries the verdict, see solver.sweep)."""
    st = [str(s) for s in sweep.status]
    kind = [UNBOUNDED if s in ("diverged", UNBOUNDED) else BEYOND if s == BEYOND else OK for s in st]
    return spans(sweep.speed, kind)
