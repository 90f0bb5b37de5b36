"""Plotly figures of the dashboard, as small plain-JSON dicts (see :mod:`.base` for why and how).

``base``: the :class:`Fig` container, colours and limits, downsampling and layout helpers; ``point``: the time
history, phase portrait and spectrum of a point solve; ``sweep``: the amplitude–frequency and bifurcation
diagrams and the notable speeds. Callers use ``from dashboard import figures as F`` and ``F.time_history``.
"""
from .base import (BACK, BACKWARD, CHAOS, DRIVE, FORWARD, FREE, MAX_LINE_POINTS, MAX_MARKERS, Fig, _scatter, empty,
                   mesh_cycles, minmax_downsample, payload_bytes, period_text)
from .point import SPECTRUM_DECADES, phase_portrait, spectrum, time_history
from .sweep import DIRECTION_SYMBOL, REGIME_STYLE, _bifurcation_points, amplitude_frequency, bifurcation, notable_speeds

__all__ = ["BACK", "BACKWARD", "CHAOS", "DRIVE", "FORWARD", "FREE", "MAX_LINE_POINTS", "MAX_MARKERS", "Fig",
           "empty", "mesh_cycles", "minmax_downsample", "payload_bytes", "period_text", "SPECTRUM_DECADES",
           "phase_portrait", "spectrum", "time_history", "DIRECTION_SYMBOL", "REGIME_STYLE", "amplitude_frequency",
           "bifurcation", "notable_speeds"]
