"""From tolerances and a seed to the error excitation of the solver: `generate_errors` (Section 3 of the paper).

K-charts (kchart.py) → random measured profiles per tooth (profiles.py) → composite error over the hunting cycle
and its DFT (composite.py) → ErrorSet: the paper's mesh harmonics (E_j/2b, γ_j) for Model.error, or the full
spectrum with its shaft-frequency sidebands (Model.error with error_period_mesh_cycles = hunting cycles).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..validation import InputError, integer
from .composite import CompositeOptions, CompositeSpectrum, composite_error
from .kchart import KChart, kcharts_for_path
from .path import MeshPath
from .profiles import ProfileOptions, ToothProfiles, draw_profiles, make_rng
from .tolerance import GearTolerance


@dataclass(frozen=True)
class ErrorOptions:
    """Every choice of the generator (see profiles.py, kchart.py, composite.py for the reasons of the defaults)."""

    profile: ProfileOptions = field(default_factory=ProfileOptions)
    composite: CompositeOptions = field(default_factory=CompositeOptions)
    band: str = "above"  # K-chart band placement, kchart.BANDS
    harmonics: int = 4  # mesh harmonics kept by the paper's reduction (Tables 3, 4: four)

    def __post_init__(self):
        if not isinstance(self.profile, ProfileOptions):
            raise InputError("options.profile", "must be a ProfileOptions")
        if not isinstance(self.composite, CompositeOptions):
            raise InputError("options.composite", "must be a CompositeOptions")
        integer("options.harmonics", self.harmonics, lo=1, hi=self.composite.samples_per_mesh_cycle // 2)

    @classmethod
    def from_dict(cls, d: dict | None) -> "ErrorOptions":
        """Flat keys: points, distribution, touch, expansion, combine, samples_per_mesh_cycle, include_relief,
        band, harmonics (unknown keys are errors)."""
        from ..validation import no_unknown_keys

        d = dict(d or {})
        prof_keys = {"points", "distribution", "touch", "expansion"}
        comp_keys = {"combine", "samples_per_mesh_cycle", "include_relief"}
        no_unknown_keys("errors", d, prof_keys | comp_keys | {"band", "harmonics"})
        return cls(profile=ProfileOptions(**{k: d[k] for k in prof_keys if k in d}),
                   composite=CompositeOptions(**{k: d[k] for k in comp_keys if k in d}),
                   **{k: d[k] for k in ("band", "harmonics") if k in d})

    def to_dict(self) -> dict:
        p, c = self.profile, self.composite
        return {"points": p.points, "distribution": p.distribution, "touch": p.touch, "expansion": p.expansion,
                "combine": c.combine, "samples_per_mesh_cycle": c.samples_per_mesh_cycle,
                "include_relief": c.include_relief, "band": self.band, "harmonics": self.harmonics}


@dataclass(frozen=True, eq=False)
class ErrorSet:
    """One realisation of the manufacturing errors of a gear pair.

    harmonics: ((E_j/2b, γ_j), …) j = 1…options.harmonics: the paper's reduction (Model.error with N_e = 1).
    rms_m: rms of the composite error over the hunting cycle (mean included; std_m has it removed).
    composite_m: (hunting_cycles, samples_per_mesh_cycle) samples, u = n + k/M mesh cycles.
    profiles: (pinion, gear) ToothProfiles. spectrum: CompositeSpectrum (every harmonic of the hunting cycle).
    """

    harmonics: tuple[tuple[float, float], ...]
    rms_m: float
    composite_m: np.ndarray
    hunting_cycles: int
    profiles: tuple[ToothProfiles, ToothProfiles]
    spectrum: CompositeSpectrum
    seed: int
    backlash_m: float
    options: ErrorOptions

    @property
    def mean_m(self) -> float:
        return float(self.composite_m.mean())

    @property
    def std_m(self) -> float:
        return float(self.composite_m.std())

    @property
    def charts(self) -> tuple[KChart, KChart]:
        return self.profiles[0].chart, self.profiles[1].chart

    def model_error(self, *, full_spectrum: bool = False, max_order: float | None = None):
        """(error, error_period_mesh_cycles) for :class:`~solver.model.Model`.

        Default: the paper's mesh harmonics with N_e = 1. full_spectrum: every harmonic of the hunting cycle up to
        `max_order` mesh orders, normalised by 2b, with N_e = hunting cycles. By default max_order is
        options.harmonics + 0.5 (the mesh harmonics kept and their sidebands), capped so that the list fits
        Model's limit (MAX_HARMONICS: 4096 harmonics of the hunting cycle, 3.4 mesh orders for 28/43).
        Lines that are zero but for rounding (< 1e-12 of the largest) are set to exactly 0: with the "paper" and
        "sum" rules the composite is a Z1-periodic plus a Z2-periodic sequence, so only the shaft orders of each
        gear carry energy and most of the list is zero.
        """
        if not full_spectrum:
            return self.harmonics, 1
        from ..model import MAX_HARMONICS

        top = self.options.harmonics + 0.5 if max_order is None else max_order
        h = self.spectrum.harmonics(top)[:MAX_HARMONICS]
        amp = np.array([a for a, _ in h]) / self.backlash_m
        amp[amp < 1e-12 * amp.max(initial=0.0)] = 0.0
        return tuple((float(a), float(g) if a > 0 else 0.0) for a, (_, g) in zip(amp, h)), self.hunting_cycles

    def to_dict(self, *, include_samples: bool = True) -> dict:
        """JSON-ready: the fields the `errors` command writes."""
        out = {
            "seed": self.seed,
            "harmonics": [list(h) for h in self.harmonics],
            "rms": self.rms_m, "mean": self.mean_m, "std": self.std_m,
            "hunting_cycles": self.hunting_cycles,
            "samples_per_mesh_cycle": self.spectrum.samples_per_mesh_cycle,
            "backlash_m": self.backlash_m,
            "mesh_energy_fraction": self.spectrum.mesh_fraction(),
            "options": self.options.to_dict(),
        }
        if include_samples:
            out["composite"] = self.composite_m.reshape(-1).tolist()
            out["profiles"] = {name: {"roll_deg": p.roll_deg.tolist(), "deviation_m": p.deviation_m.tolist(),
                                      "design_m": p.chart.design_m(p.roll_deg).tolist(),
                                      "lower_m": p.chart.lower_m(p.roll_deg).tolist(),
                                      "upper_m": p.chart.upper_m(p.roll_deg).tolist()}
                               for name, p in zip(("pinion", "gear"), self.profiles)}
            out["kchart"] = {name: _chart_curves(p) for name, p in zip(("pinion", "gear"), self.profiles)}
            top = min(self.options.harmonics + 0.5, (self.spectrum.amplitude_m.size - 1) / self.hunting_cycles)
            keep = self.spectrum.frequency_mesh_orders <= top
            out["spectrum"] = {"frequency_mesh_orders": self.spectrum.frequency_mesh_orders[keep].tolist(),
                               "amplitude_m": self.spectrum.amplitude_m[keep].tolist(),
                               "phase_rad": self.spectrum.phase_rad[keep].tolist()}
        return out


def generate_errors_on_path(path: MeshPath, reliefs, tolerances, seed, *,
                            options: ErrorOptions | None = None) -> ErrorSet:
    """The core of :func:`generate_errors`, on plain numbers.

    Args:
        path: the path of contact (MeshPath). reliefs: (Relief, Relief). tolerances: (GearTolerance, GearTolerance).
        seed: int ≥ 0; the same seed gives the same ErrorSet on every machine.
        options: ErrorOptions (defaults: the paper's procedure, with the reasons in the modules' docstrings).
    """
    opt = options or ErrorOptions()
    tolerances = _two("tolerances", tolerances, GearTolerance)
    charts = kcharts_for_path(path, _two("reliefs", reliefs, None), tolerances, band=opt.band)
    rng = make_rng(seed)
    profiles = tuple(draw_profiles(charts[i], path.teeth[i], rng, opt.profile) for i in (0, 1))
    samples = composite_error(path, profiles[0], profiles[1], opt.composite)
    spectrum = CompositeSpectrum.of(samples)
    b = path.backlash_m
    harmonics = tuple((a / b, g) for a, g in spectrum.mesh_harmonics(opt.harmonics))
    return ErrorSet(harmonics=harmonics, rms_m=float(np.sqrt(np.mean(samples**2))), composite_m=samples,
                    hunting_cycles=samples.shape[0], profiles=profiles, spectrum=spectrum,
                    seed=int(seed), backlash_m=b, options=opt)


def generate_errors(pair, tolerances, seed, *, options: ErrorOptions | None = None) -> ErrorSet:
    """Manufacturing errors of a gear pair (solver.gears GearPair) for its tolerances and a seed.

    Args:
        pair: the GearPair (path of contact, reliefs, 2b come from it; see glue.path_for_pair).
        tolerances: (GearTolerance of the pinion, of the gear).
        seed: int ≥ 0.
        options: ErrorOptions.
    """
    from .glue import path_for_pair, reliefs_for_pair

    return generate_errors_on_path(path_for_pair(pair), reliefs_for_pair(pair), tolerances, seed, options=options)


def _chart_curves(prof: ToothProfiles, points: int = 200) -> dict:
    """Fig. 3 / Fig. 4 data: the K-chart curves and tooth 0's expanded profile on a dense roll-angle grid."""
    c = prof.chart.curves(points)
    out = {k: v.tolist() for k, v in c.items()}
    out["tooth0_expansion_m"] = prof.evaluate(c["roll_deg"])[0].tolist()
    return out


def _two(name, value, kind):
    try:
        a, b = value
    except (TypeError, ValueError):
        raise InputError(name, f"must be a pair (pinion, gear), got {value!r}") from None
    if kind is not None:
        for i, v in enumerate((a, b)):
            if not isinstance(v, kind):
                raise InputError(f"{name}[{i}]", f"must be a {kind.__name__}, got {type(v).__name__}")
    return a, b
