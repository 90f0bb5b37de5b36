"""Imported by the Monte Carlo's fork server: loads the compiled sweep kernels once (numba cache), so every worker
process forked from the server starts warm instead of loading them again (≈ 1–2 s a worker on this machine)."""
import numpy as np

from ..model import Model
from ..sweep import sweep

sweep(Model(damping_ratio=0.05, load=0.1, stiffness=((0.1, 0.0),), error=((0.01, 0.0),)), np.array([1.0, 1.1]))
