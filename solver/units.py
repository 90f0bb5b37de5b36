"""Physical units for dimensionless results: speed axes (rpm, Hz), time (s), DTE (µm), mesh force (N).

The model's normalisation (solver/model.py): τ = ω_n t, Ω = ω_m/ω_n, x̄ = x/(2b). With the PhysicalScale the
Case attaches (2b, ω_n of Eq. (2) with base diameters, Z1):

    mesh frequency   f_m  = Ω ω_n / (2π)                 Hz
    pinion speed     n_1  = 60 f_m / Z1                   rpm   (ω_m = Z1 ω_1, Eq. 8)
    gear speed       n_2  = 60 f_m / Z2                   rpm
    time             t    = τ / ω_n                       s
    DTE              x    = x̄ · 2b                        m
Every function takes numpy arrays or floats and returns the same shape; they invert each other exactly.
"""
from __future__ import annotations

import math

import numpy as np

from .validation import InputError

TWO_PI = 2.0 * math.pi


def _scale(scale):
    if scale is None:
        raise InputError("scale", "the model has no physical scale (it was not built from a gear pair): "
                         "speeds and amplitudes exist only in dimensionless form")
    return scale


def mesh_frequency_hz(speed, scale):
    """f_m (Hz) at Ω = speed."""
    return np.asarray(speed, dtype=float) * _scale(scale).omega_n_rad_s / TWO_PI


def speed_from_mesh_frequency_hz(frequency_hz, scale):
    """Ω at the mesh frequency f_m (Hz)."""
    return np.asarray(frequency_hz, dtype=float) * TWO_PI / _scale(scale).omega_n_rad_s


def pinion_rpm(speed, scale):
    """Pinion speed n_1 (rpm) at Ω = speed (the same as PhysicalScale.pinion_rpm, vectorised)."""
    return 60.0 * mesh_frequency_hz(speed, scale) / _scale(scale).pinion_teeth


def speed_from_pinion_rpm(speed_rpm, scale):
    """Ω at the pinion speed n_1 (rpm)."""
    return speed_from_mesh_frequency_hz(np.asarray(speed_rpm, dtype=float) * _scale(scale).pinion_teeth / 60.0,
                                        scale)


def gear_rpm(speed, scale, gear_teeth: int):
    """Gear (wheel) speed n_2 (rpm): the PhysicalScale does not carry Z2, the caller gives it."""
    if int(gear_teeth) != gear_teeth or gear_teeth < 1:
        raise InputError("gear_teeth", f"must be a positive whole number, got {gear_teeth!r}")
    return 60.0 * mesh_frequency_hz(speed, scale) / gear_teeth


def time_s(tau, scale):
    """Physical time t (s) of the dimensionless time τ."""
    return np.asarray(tau, dtype=float) / _scale(scale).omega_n_rad_s


def dte_um(x_bar, scale):
    """Dynamic transmission error x (µm) from x̄ = x/(2b)."""
    return np.asarray(x_bar, dtype=float) * _scale(scale).backlash_m * 1e6


def dte_bar_from_um(x_um, scale):
    """x̄ from the DTE in µm."""
    return np.asarray(x_um, dtype=float) * 1e-6 / _scale(scale).backlash_m
