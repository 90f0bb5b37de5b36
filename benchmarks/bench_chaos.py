"""Cost of the chaotic class relative to the sweep it classifies (ratio in the same run, warm)."""
import time

import numpy as np

from dashboard.chaos import classify
from solver.case_io import load_case
from solver.sweep import sweep

m = load_case("cnh-28-43-chaos").to_model()
sp = np.linspace(0.5, 2.5, 120)
sweep(m, sp[:4], "forward")
classify(m, sweep(m, sp[:4], "forward"))
t = time.perf_counter()
r = sweep(m, sp, "forward")
t_sweep = time.perf_counter() - t
t = time.perf_counter()
c = classify(m, r)
t_chaos = time.perf_counter() - t
print(f"120-speed sweep {t_sweep * 1e3:.1f} ms, chaos analysis {t_chaos * 1e3:.0f} ms: ratio {t_chaos / t_sweep:.0f}x; "
      f"{int(c.chaotic.sum())} chaotic speeds")
