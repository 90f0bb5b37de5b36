"""The composite profile error over the hunting cycle (Eq. 9) and its spectrum.

Clock: time t in mesh cycles, on the stiffness's clock (solver.gears.ltca): pair m sits at s = (t − m)·p_b on the
line of action, so at t = 0 pair 0 is at T1 (s = 0) and the error phases γ_j share their origin with the
stiffness phases φ_i. Pair m is pinion tooth m mod Z1 with gear tooth m mod Z2, in contact while
s_A ≤ s ≤ s_E. A pair's error at s is the sum of the two flanks' manufacturing deviations there (positive = lack of
material, along the line of action): e_pair(s) = e_pinion(ξ1(s)) + e_gear(ξ2(s)).

How the pairs in contact combine (`combine`, the paper only says "a sum of profile deviations of teeth in contact"):
  "paper" (default): one pair at a time, each over A → D (one base pitch, ending at the highest point of single
           contact): the paper's note to Fig. 4 ("the combined error for a single pair of teeth in contact is
           calculated in a mesh cycle; the last point considered is the highest one of single tooth contact").
           In the double-contact zone A→B the entering pair is taken, the leaving one (in D→E) ignored.
  "sum":   the plain sum over every pair in contact: in the double-contact zones two pairs' errors add.
  "min":   kinematic transmission error: of the pairs in contact, the one with the least lack of material (the pair
           that sticks out most) makes contact first and governs (rigid teeth).
The hunting cycle is lcm(Z1, Z2) mesh cycles (the paper writes Z1·Z2, equal when coprime); after it every pinion
tooth meets the same gear tooth again, so the composite error is periodic with it, and its DFT over one hunting cycle
is exact (Eq. 9: ω̃_m = ω_m / hunting cycles).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..validation import InputError, integer
from .path import MeshPath
from .profiles import ToothProfiles

COMBINE_RULES = ("paper", "sum", "min")


def hunting_cycle(z1: int, z2: int) -> int:
    """Mesh cycles after which the same pinion tooth meets the same gear tooth again: lcm(Z1, Z2)."""
    z1 = integer("teeth[0]", z1, lo=1)
    z2 = integer("teeth[1]", z2, lo=1)
    return math.lcm(z1, z2)


@dataclass(frozen=True)
class CompositeOptions:
    combine: str = "paper"
    samples_per_mesh_cycle: int = 10  # the paper's "ten points are used to calculate the combined deviation"
    include_relief: bool = False  # False: e(t) holds manufacturing errors only; the relief is in the stiffness (Sec. 3)

    def __post_init__(self):
        if self.combine not in COMBINE_RULES:
            raise InputError("composite.combine", f"must be one of {COMBINE_RULES}, got {self.combine!r}")
        integer("composite.samples_per_mesh_cycle", self.samples_per_mesh_cycle, lo=2, hi=10_000)
        if not isinstance(self.include_relief, bool):
            raise InputError("composite.include_relief", f"must be true or false, got {self.include_relief!r}")


def composite_error(path: MeshPath, pinion: ToothProfiles, gear: ToothProfiles,
                    options: CompositeOptions | None = None) -> np.ndarray:
    """The composite error (m) over one hunting cycle: shape (hunting_cycles, samples_per_mesh_cycle).

    Row n, column k is time t = n + k/M mesh cycles (M samples per cycle, start included, end excluded).
    """
    opt = options or CompositeOptions()
    z1, z2 = path.teeth
    if pinion.teeth != z1 or gear.teeth != z2:
        raise InputError("profiles", f"need {z1} pinion and {z2} gear teeth, got {pinion.teeth} and {gear.teeth}")
    m = opt.samples_per_mesh_cycle
    n = np.arange(hunting_cycle(z1, z2))
    u = np.arange(m) / m
    a, e = path.start_m / path.base_pitch_m, path.end_m / path.base_pitch_m  # A and E in base pitches from T1
    # pair m = n − L is at s = (u + L)·p_b during mesh cycle n; lags L cover every pair that can be in contact
    if opt.combine == "paper":
        lag_sets = [np.ceil(a - u - 1e-12).astype(int)]  # the pair in [A, A + p_b): one lag per sample
    else:
        lag_sets = [np.full(m, lag) for lag in range(int(math.floor(a - 1)), int(math.ceil(e)) + 1)]
    terms = []
    for lags in lag_sets:
        pos = u + lags
        s = pos * path.base_pitch_m
        in_contact = (pos >= a - 1e-12) & (pos <= e + 1e-12)
        if not in_contact.any():
            continue
        s_eval = np.clip(s, path.start_m, path.end_m)
        e1 = pinion.evaluate(path.roll_deg(s_eval, 0), include_design=opt.include_relief)  # (Z1, M)
        e2 = gear.evaluate(path.roll_deg(s_eval, 1), include_design=opt.include_relief)  # (Z2, M)
        pair = n[:, None] - lags[None, :]  # (n_h, M): which pair
        cols = np.arange(m)[None, :]
        value = e1[pair % z1, cols] + e2[pair % z2, cols]
        terms.append(np.where(in_contact, value, np.nan))
    stack = np.stack(terms)
    if opt.combine == "min":
        return np.nanmin(stack, axis=0)
    return np.nansum(stack, axis=0)


@dataclass(frozen=True, eq=False)
class CompositeSpectrum:
    """One-sided spectrum of a periodic sampled signal: e(u) = mean + Σ_q A_q cos(2π q u / N_h − γ_q).

    q counts harmonics of the hunting cycle (N_h mesh cycles): its frequency is q/N_h mesh orders; q = j·N_h is
    mesh harmonic j, the others are the sidebands at multiples of the shaft frequencies.
    """

    hunting_cycles: int
    samples_per_mesh_cycle: int
    mean_m: float
    amplitude_m: np.ndarray  # (N/2 + 1,) A_q, q = 0 … N/2 (A_0 = 0: the mean is kept apart)
    phase_rad: np.ndarray  # γ_q

    @classmethod
    def of(cls, samples: np.ndarray) -> "CompositeSpectrum":
        """DFT of the composite error (hunting_cycles, M) over the whole hunting cycle."""
        n_h, m = samples.shape
        x = samples.reshape(-1)
        total = x.size
        spec = np.fft.rfft(x) / total
        amp = 2.0 * np.abs(spec)
        if total % 2 == 0:
            amp[-1] *= 0.5  # the Nyquist bin has no mirror image
        amp[0] = 0.0
        return cls(hunting_cycles=n_h, samples_per_mesh_cycle=m, mean_m=float(spec[0].real), amplitude_m=amp,
                   phase_rad=-np.angle(spec))

    @property
    def frequency_mesh_orders(self) -> np.ndarray:
        return np.arange(self.amplitude_m.size) / self.hunting_cycles

    def mesh_harmonics(self, count: int = 4) -> tuple[tuple[float, float], ...]:
        """(A_j, γ_j) at mesh harmonics j = 1 … count (m, rad): the paper's reduction (Tables 3 and 4)."""
        count = integer("harmonics", count, lo=1)
        top = (self.amplitude_m.size - 1) // self.hunting_cycles
        if count > top:
            raise InputError("harmonics", f"must be <= {top} with {self.samples_per_mesh_cycle} samples a mesh "
                             f"cycle (Nyquist), got {count}")
        q = np.arange(1, count + 1) * self.hunting_cycles
        return tuple((float(self.amplitude_m[i]), float(self.phase_rad[i])) for i in q)

    def harmonics(self, max_order: float | None = None) -> tuple[tuple[float, float], ...]:
        """Every (A_q, γ_q), q = 1, 2, … up to `max_order` mesh orders (all by default): e(t) with N_e = N_h."""
        stop = (self.amplitude_m.size - 1 if max_order is None
                else int(math.floor(max_order * self.hunting_cycles + 1e-9)))
        stop = min(stop, self.amplitude_m.size - 1)
        return tuple(zip(self.amplitude_m[1:stop + 1].tolist(), self.phase_rad[1:stop + 1].tolist()))

    def evaluate(self, u_mesh_cycles) -> np.ndarray:
        """The Fourier series at times t (mesh cycles): reconstructs the samples exactly at t = k/M."""
        u = np.asarray(u_mesh_cycles, dtype=float)
        q = np.arange(self.amplitude_m.size)
        arg = 2.0 * np.pi * np.multiply.outer(u, q) / self.hunting_cycles - self.phase_rad
        return self.mean_m + np.cos(arg) @ self.amplitude_m

    def mesh_fraction(self) -> float:
        """Share of the AC energy (Σ A²/2) at the mesh harmonics: how much the paper's reduction keeps."""
        energy = self.amplitude_m**2
        mesh = energy[self.hunting_cycles::self.hunting_cycles].sum()
        total = energy.sum()
        return float(mesh / total) if total > 0 else 1.0
