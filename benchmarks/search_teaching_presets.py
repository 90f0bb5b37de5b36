"""How the teaching presets were found: a grid of torque × damping on the existing pairs, a forward and a
backward 200-speed sweep over Ω 0.5–2.5 each, printing the regimes present, the hysteresis (largest forward −
backward difference of max x̄), the non-periodic count, the periods and the statuses. Run:
``.venv/bin/python benchmarks/search_teaching_presets.py``. The chaos candidates were then checked with
solver.analysis.sweep_analysis.analyze_sweep (500 mesh periods a speed). Nothing was tuned to a figure."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import time, numpy as np, itertools
from solver.case_io import load_case
from solver.sweep import sweep
from solver.analysis.regimes import classify_sweep
sp = np.linspace(0.5, 2.5, 200)
for name in ["cnh-28-43", "cnh-28-43-low-torque", "kahraman-blankenship-50-50"]:
    base = load_case(name)
    for T, z in itertools.product([30, 60, 100, 200, 470, 1500, 3000], [0.005, 0.01, 0.02]):
        c = base.replace(torque_Nm=float(T), damping_ratio=z)
        m = c.to_model()
        f = sweep(m, sp, "forward"); b = sweep(m, sp[::-1], "backward")
        regs = set(classify_sweep(f.contact_fraction)) | set(classify_sweep(b.contact_fraction))
        bmax = b.max[::-1]
        hyst = np.nanmax(np.abs(f.max - bmax))
        nper = int((f.period == 0).sum() + (b.period == 0).sum())
        pers = sorted(set(f.period.tolist()) | set(b.period.tolist()))
        bad = sorted(set(f.status) | set(b.status))
        print(f"{name[:12]} T={T:5} z={z}: F={m.load:.3f} regs={sorted(r[:6] for r in regs)} hyst={hyst:.3f} nonper={nper} periods={pers} status={bad}", flush=True)
