"""Amplitude spectrum of a steady record: Hann window, one-sided, frequency in multiples of the mesh frequency.

The record must span a whole number of forcing periods (the solver records so), so every harmonic of the
forcing falls exactly on a bin. The window's coherent gain is divided out: a sinusoid of amplitude a shows a peak
of a at its bin (spread over the two neighbours at half-amplitude, the Hann main lobe). The mean is removed
before windowing and reported at frequency 0.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=8)
def _hann(n: int) -> tuple[np.ndarray, float]:
    """The periodic Hann window of n samples and its sum, read-only: a hunting-cycle record has ~10⁵ samples and
    np.hanning's cosines took ~6 ms of each simulation of a new realisation (same length every time)."""
    w = np.hanning(n + 1)[:-1]  # periodic Hann: exact for a whole number of periods
    w.flags.writeable = False
    return w, float(w.sum())


def amplitude_spectrum(signal, samples_per_mesh_period: int) -> tuple[np.ndarray, np.ndarray]:
    """(frequency in multiples of ω_m, amplitude) of a uniformly sampled record.

    Args:
        signal: samples over a whole number of forcing periods, without the closing endpoint.
        samples_per_mesh_period: samples in one mesh period (the solver's N).
    """
    y = np.asarray(signal, dtype=float)
    if y.ndim != 1 or y.size < 2:
        raise ValueError("signal must be a 1-D array of at least 2 samples")
    n = y.size
    mean = float(y.mean())
    w, w_sum = _hann(n)
    spec = np.fft.rfft((y - mean) * w)
    amp = 2.0 * np.abs(spec) / w_sum
    amp[0] = abs(mean)
    freq = np.fft.rfftfreq(n, d=1.0 / samples_per_mesh_period)
    return freq, amp
