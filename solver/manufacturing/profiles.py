"""Random tooth profiles inside a K-chart (Fig. 4 of the paper), one per tooth, reproducible from a seed.

Each tooth gets `points` simulated measurements at equally spaced roll angles over the active profile (a profile
tester steps the roll angle evenly), drawn inside the band [lower(ξ), upper(ξ)] of its K-chart, with at least one
point on the lower allowance curve (the paper's rule). The profile between the points is an analytical expansion
(the paper: a Fourier series) evaluated wherever the composite error needs it.

Rules the paper leaves open, each a named option (ProfileOptions) with its default and the reason:
  distribution  "uniform": every value in the band equally likely. The paper gives no distribution; uniform is
                the maximum-entropy law for a bounded quantity and the one a tolerance band alone implies.
  touch         how the "one point on the lower curve" rule is met.
                "shift" (default): draw every point in the band, then move the whole profile towards the lower
                curve until its closest point touches it. The offset removed is a uniform lack of material over
                the flank, i.e. a thickness/spacing error, which is exactly what the paper says the rule avoids.
                "pin": one point, chosen at random, is put on the lower curve; the others keep their draw.
  expansion     the analytical profile through the points (the paper: "expanded in Fourier series").
                "fourier" (default): the periodic trigonometric interpolant of the points, exact at every point
                (the literal reading of the paper).
                "cosine": the cosine series of the even extension (DCT-I interpolation), which avoids the periodic
                series' implied jump between the tip and root values.
                "linear": straight lines between the points.
                Measured on Table 1 (200 teeth, 2000 roll angles, docs/errors.md): between the points the two
                series leave the band on about 8% of the flank, by up to 1.1-1.5 band widths (white-noise data
                interpolated by a trigonometric polynomial overshoots); linear leaves it only at the steps of the
                band where a segment changes (Δ_t → Δ_i) and never goes below a convex lower curve. The paper
                says it puts no restriction on the profile curvature; we keep its Fourier series as the default.
Randomness: numpy Generator(PCG64(SeedSequence(seed))); the pinion's teeth are drawn first, then the gear's, each
tooth's points in roll-angle order. The same seed gives the same gear set on any machine and any worker count.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.fft import dct

from ..validation import InputError, integer
from .kchart import KChart

DISTRIBUTIONS = ("uniform",)
TOUCH_RULES = ("shift", "pin")
EXPANSIONS = ("cosine", "fourier", "linear")


@dataclass(frozen=True)
class ProfileOptions:
    points: int = 20  # measurements per tooth (the paper's 20)
    distribution: str = "uniform"
    touch: str = "shift"
    expansion: str = "fourier"

    def __post_init__(self):
        integer("profile.points", self.points, lo=2, hi=10_000)
        for name, allowed in (("distribution", DISTRIBUTIONS), ("touch", TOUCH_RULES), ("expansion", EXPANSIONS)):
            if getattr(self, name) not in allowed:
                raise InputError(f"profile.{name}", f"must be one of {allowed}, got {getattr(self, name)!r}")


@dataclass(frozen=True, eq=False)
class ToothProfiles:
    """Simulated measurements of every tooth of one gear: deviation_m[tooth, point] at roll_deg[point] (m)."""

    chart: KChart
    roll_deg: np.ndarray  # (points,) equally spaced over the active profile
    deviation_m: np.ndarray  # (teeth, points), positive = lack of material, inside the chart's band
    expansion: str = "fourier"

    @property
    def teeth(self) -> int:
        return self.deviation_m.shape[0]

    def manufacturing_m(self) -> np.ndarray:
        """The measured points minus the design (relieved) profile: the manufacturing error alone (m)."""
        return self.deviation_m - self.chart.design_m(self.roll_deg)

    def evaluate(self, roll_deg, *, include_design: bool = True) -> np.ndarray:
        """The expanded profile of every tooth at roll angles ξ (deg): array (teeth, len(ξ)) in m.

        The expansion is of the manufacturing error (points minus design); the design relief, exact, is added back
        when `include_design` (then the result is the deviation from the true involute, as a K-chart plots it).
        ξ outside the measured range is clamped to it (the chart ends at the active profile).
        """
        xi = np.atleast_1d(np.asarray(roll_deg, dtype=float))
        lo, hi = self.roll_deg[0], self.roll_deg[-1]
        xi = np.clip(xi, lo, hi)
        out = self._expand(self.manufacturing_m(), (xi - lo) / (hi - lo) * (self.roll_deg.size - 1))
        return out + self.chart.design_m(xi) if include_design else out

    def _expand(self, y: np.ndarray, t: np.ndarray) -> np.ndarray:
        """The chosen expansion of rows y (teeth, n) at index positions t ∈ [0, n−1]."""
        n = y.shape[1]
        if self.expansion == "linear":
            return np.stack([np.interp(t, np.arange(n), row) for row in y])
        if self.expansion == "cosine":
            # DCT-I interpolation:
            # f(t) = [Y0 + Y_{n−1} cos(πt) + 2 Σ_{m=1}^{n−2} Y_m cos(πmt/(n−1))] / (2(n−1))
            coef = dct(y, type=1, axis=1) / (2.0 * (n - 1))
            coef[:, 1:-1] *= 2.0
            basis = np.cos(np.pi * np.outer(np.arange(n), t) / (n - 1))  # (n, len ξ)
            return coef @ basis
        # periodic trigonometric interpolation with period n (index units), exact at the points
        spec = np.fft.rfft(y, axis=1) / n
        m = np.arange(spec.shape[1])
        w = np.where((m == 0) | ((n % 2 == 0) & (m == n // 2)), 1.0, 2.0)
        phase = 2.0 * np.pi * np.outer(m, t) / n
        return (w * spec.real) @ np.cos(phase) - (w * spec.imag) @ np.sin(phase)


def draw_profiles(chart: KChart, teeth: int, rng: np.random.Generator,
                  options: ProfileOptions | None = None) -> ToothProfiles:
    """Random measured profiles for `teeth` teeth of the gear whose K-chart is `chart`.

    Args:
        chart: the gear's K-chart (band and active profile).
        teeth: number of teeth Z.
        rng: the generator to draw from (advanced by teeth × points uniform draws, plus teeth for "pin").
        options: ProfileOptions (defaults: 20 points, uniform, shift, fourier).
    Returns:
        ToothProfiles; every point satisfies lower ≤ deviation ≤ upper and each tooth has one point on lower.
    """
    opt = options or ProfileOptions()
    teeth = integer("teeth", teeth, lo=1, hi=100_000)
    xi = np.linspace(chart.low_roll_deg, chart.high_roll_deg, opt.points)
    lower, width = chart.lower_m(xi), chart.band_width_m(xi)
    u = rng.random((teeth, opt.points))  # uniform in [0, 1): fraction of the band above the lower curve
    excess = u * width  # lack of material beyond the lower curve (m)
    if opt.touch == "shift":
        excess = excess - excess.min(axis=1, keepdims=True)
    else:
        pinned = rng.integers(0, opt.points, size=teeth)
        excess[np.arange(teeth), pinned] = 0.0
    return ToothProfiles(chart=chart, roll_deg=xi, deviation_m=lower + excess, expansion=opt.expansion)


def make_rng(seed) -> np.random.Generator:
    """The project's generator for a seed (int ≥ 0 or a SeedSequence)."""
    if isinstance(seed, np.random.SeedSequence):
        return np.random.Generator(np.random.PCG64(seed))
    seed = integer("seed", seed, lo=0, hi=2**63 - 1)
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
