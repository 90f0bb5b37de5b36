"""Result objects: frozen dataclasses of numpy arrays that round-trip through dicts, JSON and NPZ.

JSON has no NaN: NaN becomes null, and the NaN-padded (n, m) Poincaré arrays of a sweep become a list per speed
of the valid samples only (`poincare` holds x̄, `poincare_dx` x̄'). `period` is an int or null in JSON.
"""
from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, fields

import numpy as np

from .fileio import json_safe, write_atomic, write_json

# field kinds: f = float, i = int, s = str, oi = int or None, a = float array, ia = int array, ba = int8 array,
# sa = str array, ra = NaN-padded ragged 2-D float array, oa = float array or None (an optional field: absent in a
# file means None)
_RESPONSE_KINDS = dict(speed="f", tau="a", x="a", dx="a", z="a", error="a", contact="ba", contact_fraction="a",
                       poincare_x="a", poincare_dx="a", max="f", min="f", rms="f", peak_to_peak="f",
                       period="oi", spectrum_frequency="a", spectrum_amplitude="a", transient_periods="i",
                       status="s", message="s", final_state="a", steps_per_period="i", record_periods="i")
_SWEEP_KINDS = dict(speed="a", direction="s", max="a", min="a", rms="a", poincare="ra", poincare_dx="ra",
                    period="ia", contact_fraction="a", transient_periods="ia", status="sa", final_state="a",
                    steps_per_period="ia", k_v="oa")


def _encode(kind, value):
    if kind == "oa":
        return None if value is None else _encode("a", value)
    if kind in ("f",):
        return json_safe(float(value))
    if kind in ("i",):
        return int(value)
    if kind == "oi":
        return None if value is None else int(value)
    if kind == "s":
        return str(value)
    if kind == "ra":
        return [[float(v) for v in row if np.isfinite(v)] for row in np.asarray(value)]
    if kind == "sa":
        return [str(v) for v in value]
    if kind in ("ia", "ba"):
        return np.asarray(value).astype(int).tolist()
    return json_safe(np.asarray(value, dtype=float).tolist())


def _decode(kind, value):
    if kind == "oa":
        return None if value is None else _decode("a", value)
    if kind == "f":
        return math.nan if value is None else float(value)
    if kind == "i":
        return int(value)
    if kind == "oi":
        return None if value is None else int(value)
    if kind == "s":
        return str(value)
    if kind == "ra":
        rows = [list(r) for r in value]
        width = max((len(r) for r in rows), default=0)
        out = np.full((len(rows), width), np.nan)
        for i, r in enumerate(rows):
            out[i, :len(r)] = r
        return out
    if kind == "sa":
        return np.array([str(v) for v in value], dtype=str)
    if kind == "ia":
        return np.array(value, dtype=np.int64)
    if kind == "ba":
        return np.array(value, dtype=np.int8)
    return np.array(_none_to_nan(value), dtype=float)


def _none_to_nan(value):
    if isinstance(value, list):
        return [_none_to_nan(v) for v in value]
    return math.nan if value is None else value


class _Serialisable:
    _KINDS: dict = {}

    def to_dict(self) -> dict:
        """A JSON-ready dict (lists, floats, ints, strings, None)."""
        return {f.name: _encode(self._KINDS[f.name], getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_dict(cls, d: dict):
        """Inverse of to_dict (extra keys such as the `poincare` alias of a Response are ignored)."""
        return cls(**{f.name: _decode(cls._KINDS[f.name], d.get(f.name) if cls._KINDS[f.name] == "oa" else d[f.name])
                      for f in fields(cls)})

    def save_json(self, path) -> None:
        write_json(path, self.to_dict())

    @classmethod
    def load_json(cls, path):
        with open(path) as f:
            return cls.from_dict(json.load(f))

    def save_npz(self, path) -> None:
        """NumPy archive (exact floats, NaN kept). Written atomically."""
        import io

        arrays = {}
        for f in fields(self):
            kind, value = self._KINDS[f.name], getattr(self, f.name)
            if kind == "oi":
                arrays[f.name] = np.array(-1 if value is None else value)
            elif kind == "oa" and value is None:
                continue  # absent: None
            else:
                arrays[f.name] = np.asarray(value)
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        write_atomic(path, buf.getvalue())

    @classmethod
    def load_npz(cls, path):
        with np.load(path, allow_pickle=False) as data:
            out = {}
            for f in fields(cls):
                if cls._KINDS[f.name] == "oa" and f.name not in data:
                    out[f.name] = None
                    continue
                kind, value = cls._KINDS[f.name], data[f.name]
                if kind == "f":
                    out[f.name] = float(value)
                elif kind == "i":
                    out[f.name] = int(value)
                elif kind == "oi":
                    out[f.name] = None if int(value) < 0 else int(value)
                elif kind == "s":
                    out[f.name] = str(value)
                else:
                    out[f.name] = np.array(value)
            return cls(**out)

    def replace(self, **changes):
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True, eq=False)
class Response(_Serialisable):
    """The steady response at one speed (see docs/solver.md for every field).

    Time history on the coarse grid (N points a mesh period) over `record_periods` mesh periods of the steady
    state: tau, x (x̄), dx (x̄'), z (x̄ − ē), error (ē), contact (+1 drive, 0 free, −1 backside). Poincaré samples
    (x̄, x̄') at τ = 2πn/Ω over the record. max/min/rms/peak_to_peak of x̄ over the record (max/min located between
    grid points). period in mesh periods (None: not periodic within the cap). Spectrum of x̄ (Hann window over the
    whole record, a whole number of forcing periods), frequencies in multiples of the mesh frequency, amplitudes in
    units of 2b (a sinusoid of amplitude a shows as a; the mean is at frequency 0).
    """

    _KINDS = _RESPONSE_KINDS
    speed: float
    tau: np.ndarray
    x: np.ndarray
    dx: np.ndarray
    z: np.ndarray
    error: np.ndarray
    contact: np.ndarray
    contact_fraction: np.ndarray  # (3,) time fraction [drive, free, backside]
    poincare_x: np.ndarray
    poincare_dx: np.ndarray
    max: float
    min: float
    rms: float
    peak_to_peak: float
    period: int | None
    spectrum_frequency: np.ndarray
    spectrum_amplitude: np.ndarray
    transient_periods: int
    status: str
    message: str
    final_state: np.ndarray  # (z, z') at the end of the record (a forcing-period boundary)
    steps_per_period: int
    record_periods: int

    def to_dict(self) -> dict:
        d = super().to_dict()
        d["poincare"] = d["poincare_x"]  # the CLI contract's name
        return d


@dataclass(frozen=True, eq=False)
class SweepResult(_Serialisable):
    """A speed sweep with continuation, in the order it was run (forward: increasing Ω, backward: decreasing).

    poincare / poincare_dx: (n, m) x̄ / x̄' Poincaré samples per speed, NaN-padded (p samples when periodic with
    period p, else options.nonperiodic_samples). period: (n,) int, 0 = not periodic. contact_fraction: (n, 3)
    [drive, free, backside]. status: per speed "periodic", "not_periodic" or "diverged" (unbounded: max, min, rms
    NaN, and the next speed restarts from static equilibrium). final_state: (n, 2) (z, z'). k_v: (n,) the dynamic
    factor over each speed's steady record when the sweep was asked for it (sweep's dynamic_factor), else None.
    """

    _KINDS = _SWEEP_KINDS
    speed: np.ndarray
    direction: str
    max: np.ndarray
    min: np.ndarray
    rms: np.ndarray
    poincare: np.ndarray
    poincare_dx: np.ndarray
    period: np.ndarray
    contact_fraction: np.ndarray
    transient_periods: np.ndarray
    status: np.ndarray
    final_state: np.ndarray
    steps_per_period: np.ndarray
    k_v: np.ndarray | None = None

    def to_dict(self) -> dict:
        d = super().to_dict()
        d["period"] = [None if p == 0 else int(p) for p in self.period]  # the CLI contract: int or null
        return d

    @classmethod
    def from_dict(cls, d: dict):
        d = dict(d)
        d["period"] = [0 if p is None else p for p in d["period"]]
        return super().from_dict(d)
