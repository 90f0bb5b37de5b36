"""The dashboard's operating map job (runs in a solver lane's process): solver.analysis.operating_map over the
torques and speeds of a MapRequest, one torque at a time in that process, with progress and cancellation.

The map excites with the errors as the rest of the dashboard does: generated errors with the whole hunting-cycle
spectrum unless the case's *Error spectrum* says mesh harmonics (solver.case.ERROR_SPECTRA; docs/maps.md).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MapRequest:
    spec: object  # the Case (physical: the torque changes its stiffness)
    torques_Nm: tuple
    start: float
    stop: float
    points: int


def operating_map_job(req: MapRequest, ctx=None):
    """The OperatingMap of the request (forward and backward); progress(done torques, total) per torque."""
    from solver.analysis.operating_map import operating_map
    from solver.cancel import Cancelled

    def progress(done: int, total: int) -> None:
        if ctx is None:
            return
        ctx.progress(done, total)
        if ctx.should_stop():
            raise Cancelled("operating map superseded")

    speeds = np.linspace(req.start, req.stop, req.points)
    return operating_map(req.spec, np.asarray(req.torques_Nm, float), speeds, directions=("forward", "backward"),
                         full_spectrum=req.spec.full_spectrum(True), workers=1, progress=progress)
