"""The computations behind the reproduction report: every number the report shows, as JSON-ready dicts.

No plotting here (figures.py) and no wording (paper.py). Each section is a function of the settings that returns
a dict; a section whose inputs are missing (a preset or module not available) returns {"skipped": reason} so the
report says what it left out instead of inventing it.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

CNH, CNH_LOW, KB, CNH_UNMOD = "cnh-28-43", "cnh-28-43-low-torque", "kahraman-blankenship-50-50", "cnh-28-43-unmodified"


@dataclass(frozen=True)
class Settings:
    """Resolution of the report (the defaults fit the ≤ 5 min budget on 2 cores; `quick` for tests)."""

    speed_from: float = 0.5
    speed_to: float = 2.0
    points_fig7: int = 301
    points_fig8: int = 301
    lyapunov_periods: int = 500
    record_periods_fig9: int = 400
    lyapunov_periods_fig9: int = 3000
    mc_realizations: int = 10
    chaos_realizations: int = 10  # error seeds whose 100 N m forward sweep is analysed for chaos
    points_chaos_seeds: int = 151  # speeds of those sweeps (seed 1 keeps the full Fig. 8 grid)
    mc_points: int = 151
    kb_points: int = 201
    workers: int = 2

    @classmethod
    def quick(cls) -> "Settings":
        return cls(points_fig7=31, points_fig8=31, lyapunov_periods=150, record_periods_fig9=100,
                   lyapunov_periods_fig9=400, mc_realizations=2, chaos_realizations=2, points_chaos_seeds=21, mc_points=21, kb_points=21, workers=1)


def _case(name):
    from solver.case_io import load_case

    return load_case(name)


def _clean(a):
    return [None if (v is None or not np.isfinite(v)) else float(v) for v in np.asarray(a, float).ravel()]


def _grid(s: Settings, n: int) -> np.ndarray:
    return np.linspace(s.speed_from, s.speed_to, n)


# --- stiffness (Section 5 opening figures, Table 2 figures) ------------------------------------------------------
PAPER_STIFFNESS = {  # reading-notes table: k_pp (N/m), STE p-p (m), ω_n (rad/s)
    CNH_UNMOD: (1.04e8, 11.65e-6, 3.16e4), CNH: (3.12e7, 5.1e-6, 2.87e4), CNH_LOW: (1.59e8, 13.54e-6, 2.52e4),
    KB: (6.24e7, 5.35e-6, 1.98e4)}


def stiffness_section(s: Settings) -> dict:
    rows = []
    for name, (kpp, ste, wn) in PAPER_STIFFNESS.items():
        try:
            case = _case(name)
        except Exception as err:  # noqa: BLE001 (a missing preset is reported, not fatal)
            rows.append({"case": name, "skipped": f"{type(err).__name__}: {err}"})
            continue
        st = case.stiffness()
        rows.append({"case": name, "torque_Nm": case.torque_Nm, "k_pp": st.k_pp, "ste_pp": st.ste_pp,
                     "k_mean": st.k_mean, "omega_n": st.omega_n, "omega_n_pitch": st.omega_n_pitch,
                     "contact_ratio": st.contact_ratio, "paper_k_pp": kpp, "paper_ste_pp": ste, "paper_omega_n": wn,
                     "u": st.mesh_position.tolist(), "k": st.k.tolist(), "ste": st.ste.tolist()})
    return {"rows": rows}


# --- errors: Fig. 4, Fig. 5, Tables 3/4 ---------------------------------------------------------------------------
PAPER_TABLES = {CNH: ((6.88e-2, 0.935), (1.87e-2, 1.99), (1.75e-2, 2.52), (1.60e-2, 2.88)),
                CNH_LOW: ((6.73e-2, 0.960), (1.68e-2, 2.01), (1.68e-2, 2.01), (1.38e-2, 2.97))}


def errors_section(s: Settings) -> dict:
    from solver.manufacturing.generate import generate_errors

    case = _case(CNH)
    seed = int(case.seed or 0)
    es = generate_errors(case.pair, case.tolerance, seed)
    out = {"seed": seed, "rms_m": es.rms_m, "hunting_cycles": es.hunting_cycles, "backlash_m": es.backlash_m,
           "harmonics": [list(h) for h in es.harmonics], "mesh_energy_fraction": es.spectrum.mesh_fraction()}
    prof = {}
    for gname, p in zip(("pinion", "gear"), es.profiles):
        fine = np.linspace(p.chart.low_roll_deg, p.chart.high_roll_deg, 300)
        dev = p.deviation_m[0]
        prof[gname] = {"roll_deg": p.roll_deg.tolist(), "deviation_m": dev.tolist(),
                       "fine_roll_deg": fine.tolist(), "expanded_m": p.evaluate(fine)[0].tolist(),
                       "lower_m": p.chart.lower_m(fine).tolist(), "upper_m": p.chart.upper_m(fine).tolist(),
                       "inside": bool(np.all((dev >= p.chart.lower_m(p.roll_deg) - 1e-12)
                                             & (dev <= p.chart.upper_m(p.roll_deg) + 1e-12))),
                       "touch_m": float(np.min(dev - p.chart.lower_m(p.roll_deg))),
                       "all_inside": bool(np.all((p.deviation_m >= p.chart.lower_m(p.roll_deg) - 1e-12)
                                                 & (p.deviation_m <= p.chart.upper_m(p.roll_deg) + 1e-12)))}
    out["profiles"] = prof
    f = es.spectrum.frequency_mesh_orders
    keep = (f > 0) & (f <= es.options.harmonics + 0.5)
    out["spectrum"] = {"order": f[keep].tolist(), "amplitude_m": es.spectrum.amplitude_m[keep].tolist()}
    # Tables 3/4: the paper's realisations vs spurdyn's over ten seeds (the paper's generator is not fully
    # specified, so the spread matters more than one draw)
    sets = [es] + [generate_errors(case.pair, case.tolerance, seed + i) for i in range(1, max(2, s.mc_realizations))]
    h = np.array([x.harmonics for x in sets])
    out["ten_seeds"] = {"seeds": [seed + i for i in range(len(sets))], "E_mean": h[:, :, 0].mean(0).tolist(),
                        "E_std": h[:, :, 0].std(0).tolist(), "gamma": h[:, :, 1].tolist(),
                        "rms_m": [x.rms_m for x in sets]}
    out["paper_table3"] = [list(x) for x in PAPER_TABLES[CNH]]
    out["paper_table4"] = [list(x) for x in PAPER_TABLES[CNH_LOW]]
    return out


# --- sweeps: Fig. 7 (470 N m), Fig. 8 (100 N m), Table 2 -----------------------------------------------------------
def _sweep_pair(model, speeds, options=None):
    from solver.sweep import sweep

    return {d: sweep(model, speeds, d, options=options) for d in ("forward", "backward")}


def _sweep_dict(sw, analysis=None) -> dict:
    """A sweep as JSON. Speeds the model cannot stand behind (unbounded growth, beyond validity:
    solver.analysis.validity) are not data: their max, min and Poincaré points are left out (null, empty), their
    status and regime say what they are, and ``invalid_ranges`` names each range in plain words."""
    from solver.analysis.regimes import classify_sweep
    from solver.analysis.validity import OK, spans

    order = np.argsort(sw.speed)
    status = [str(v) for v in np.asarray(_status(sw))[order]]
    valid = np.array([v in DATA_STATUS for v in status], bool)
    d = {"speed": np.asarray(sw.speed)[order].tolist(),
         "max": _clean(np.where(valid, np.asarray(sw.max, float)[order], np.nan)),
         "min": _clean(np.where(valid, np.asarray(sw.min, float)[order], np.nan)),
         "period": np.asarray(sw.period)[order].astype(int).tolist(),
         "contact_fraction": np.asarray(sw.contact_fraction)[order].tolist(), "status": status}
    regime = classify_sweep(np.asarray(sw.contact_fraction)[order])
    d["regime"] = [regime[i] if valid[i] else _invalid_kind(status[i]) for i in range(len(order))]
    pts = np.asarray(sw.poincare, float)[order]
    d["poincare"] = [[float(v) for v in row if np.isfinite(v)] if ok else [] for row, ok in zip(pts, valid)]
    d["invalid_ranges"] = [sp.to_dict() for sp in spans(d["speed"], [OK if ok else _invalid_kind(st)
                                                                     for ok, st in zip(valid, status)])]
    if analysis is not None:
        for key in ("lyapunov", "lyapunov_error", "zero_one"):
            d[key] = _clean(np.where(valid, np.asarray(getattr(analysis, key), float)[order], np.nan))
        d["chaotic"] = [bool(c) and ok for c, ok in zip(np.asarray(analysis.chaotic)[order], valid)]
    return d


DATA_STATUS = ("periodic", "not_periodic")  # every other status of a sweep speed is not data
NOT_DATA = ("diverged", "unbounded", "beyond_validity")  # a point solve's statuses that are not data


def _status(sw):
    """Per speed status of a SweepResult (from the period for a record without one)."""
    st = getattr(sw, "status", None)
    if st is not None:
        return st
    return np.where(np.asarray(sw.period) > 0, "periodic", "not_periodic")


def _invalid_kind(status: str) -> str:
    from solver.analysis.validity import BEYOND, UNBOUNDED

    return BEYOND if status == BEYOND else UNBOUNDED


def fig7_section(s: Settings, progress) -> dict:
    case = _case(CNH)
    model = case.to_model()
    speeds = _grid(s, s.points_fig7)
    out = {"torque_Nm": case.torque_Nm, "load": model.load, "error": [list(e) for e in model.error],
           "damping_ratio": model.damping_ratio}
    variants = [("with_errors", model), ("without_errors", model.without_errors())]
    es = _generated(case)
    if es is not None:  # spurdyn's own errors (the preset's seed) beside the paper's Table 3 realisation
        variants.append(("generated_errors", model.replace(error=es.harmonics, error_period_mesh_cycles=1)))
        out["generated_error"] = [list(e) for e in es.harmonics]
    for label, m in variants:
        out[label] = {d: _sweep_dict(sw) for d, sw in _sweep_pair(m, speeds).items()}
        progress()
    return out


def _generated(case):
    """The ErrorSet of the case's own seed, or None when the generator is not available."""
    try:
        from solver.manufacturing.generate import generate_errors

        return generate_errors(case.pair, case.tolerance, int(case.seed or 0))
    except ImportError:
        return None


def fig8_section(s: Settings, progress) -> dict:
    """Bifurcation diagrams at 100 N m, with the analysis per speed (λ1, K, regime, period)."""
    case = _case(CNH_LOW)
    model = case.to_model()
    speeds = _grid(s, s.points_fig8)
    out = {"torque_Nm": case.torque_Nm, "load": model.load, "error": [list(e) for e in model.error],
           "iterations": s.lyapunov_periods}
    variants = [("with_errors", model), ("without_errors", model.without_errors())]
    try:  # spurdyn's own generated errors (the preset's seed), beside the paper's Table 4 realisation
        from solver.manufacturing.generate import generate_errors

        es = generate_errors(case.pair, case.tolerance, int(case.seed or 0))
        variants.append(("generated_errors", model.replace(error=es.harmonics, error_period_mesh_cycles=1)))
        out["generated_error"] = [list(e) for e in es.harmonics]
    except Exception as err:  # noqa: BLE001
        out["generated_errors_skipped"] = f"{type(err).__name__}: {err}"
    # eight independent jobs (three error variants × two directions, two cold-start sets): run them on the
    # machine's cores; each job is a pure function of its inputs, so the result does not depend on the split
    jobs = [(label, m, speeds, d, s.lyapunov_periods) for label, m in variants for d in ("forward", "backward")]
    jobs += [(f"cold_{label}", m, speeds, "cold", s.lyapunov_periods) for label, m in variants[:2]]
    # the paper's point about variability, for chaos: forward sweeps with the errors of further seeds
    seeds = []
    if "generated_error" in out:
        base = int(case.seed or 0)
        for i in range(1, s.chaos_realizations):
            es = generate_errors(case.pair, case.tolerance, base + i)
            jobs.append((f"seed_{base + i}", model.replace(error=es.harmonics, error_period_mesh_cycles=1),
                         _grid(s, s.points_chaos_seeds), "forward", s.lyapunov_periods))
            seeds.append(base + i)
    for (label, _, _, d, _), r in zip(jobs, _map(_fig8_job, jobs, s.workers, progress)):
        if label.startswith("seed_"):
            out.setdefault("seeds", {})[label[5:]] = {"chaotic_share": r["chaotic_share"],
                                                      "agreement": r["agreement"],
                                                      "share_6T": float(np.mean(np.array(r["period"]) == 6))}
        else:
            out.setdefault(label, {})["forward" if d == "cold" else d] = r
    if "generated_error" in out:
        out.setdefault("seeds", {})[str(int(case.seed or 0))] = {
            "chaotic_share": out["generated_errors"]["forward"]["chaotic_share"],
            "agreement": out["generated_errors"]["forward"]["agreement"],
            "share_6T": float(np.mean(np.array(out["generated_errors"]["forward"]["period"]) == 6))}
    return out


def _fig8_job(job) -> dict:
    from solver.analysis.sweep_analysis import analyze_sweep

    label, model, speeds, direction, iterations = job
    if direction == "cold":
        # cold starts: every speed from the static equilibrium, not from the previous speed. A sweep follows one
        # branch; attractors that coexist with it (chaotic ones included) show only from other initial states.
        sw = _cold_sweep(model, speeds)
        an = analyze_sweep(model, sw, iterations=iterations, transient=iterations // 2)
    else:
        from solver.sweep import sweep

        sw = sweep(model, speeds, direction)
        an = analyze_sweep(model, sw, iterations=iterations)
    r = _sweep_dict(sw, an)
    r["chaotic_share"] = an.chaotic_share(0.5, 2.0)
    r["agreement"] = an.agreement()
    return r


def _map(fn, jobs, workers, progress):
    """fn over jobs, in order; in `workers` spawned processes when > 1 (spawn: the parent holds threads)."""
    if workers <= 1 or len(jobs) <= 1:
        out = []
        for j in jobs:
            out.append(fn(j))
            progress()
        return out
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(fn, j) for j in jobs]
        out = []
        for f in futures:
            out.append(f.result())
            progress()
        return out


def _cold_sweep(model, speeds):
    """A SweepResult-like record of independent one-speed runs from the static equilibrium."""
    from types import SimpleNamespace

    from solver.sweep import sweep

    runs = [sweep(model, [float(v)]) for v in speeds]
    width = max(r.poincare.shape[1] for r in runs)
    pad = lambda a: np.pad(np.asarray(a, float)[0], (0, width - np.shape(a)[1]), constant_values=np.nan)  # noqa
    return SimpleNamespace(speed=np.asarray(speeds, float), direction="cold", max=np.array([r.max[0] for r in runs]),
                           min=np.array([r.min[0] for r in runs]),
                           poincare=np.array([pad(r.poincare) for r in runs]),
                           poincare_dx=np.array([pad(r.poincare_dx) for r in runs]),
                           period=np.array([r.period[0] for r in runs]),
                           contact_fraction=np.array([r.contact_fraction[0] for r in runs]),
                           final_state=np.array([r.final_state[0] for r in runs]),
                           status=np.array([r.status[0] for r in runs]))


def fig9_section(s: Settings, fig8: dict | None) -> dict:
    """Time history, spectrum, phase plane at Ω = 1.70 and 1.7021 (Table 4 errors, 100 N m), with λ1 and K.

    A third run uses spurdyn's generated errors at the chaotic speed of its forward sweep (Fig. 8) nearest to
    1.70 inside a chaotic band (both neighbours chaotic), when that sweep found chaos: chosen by the
    computation, not by hand.
    """
    case = _case(CNH_LOW)
    model = case.to_model()
    runs = [("table4", model, 1.70), ("table4", model, 1.7021)]
    gen = (fig8 or {}).get("generated_errors", {}).get("forward")
    ch = np.array(gen.get("chaotic", []) if gen else [], bool)
    # inside a band (both neighbours chaotic too): at a band's edge chaos is often only a long transient
    inner = ch & np.roll(ch, 1) & np.roll(ch, -1)
    if inner.size > 2:
        inner[[0, -1]] = False
    if inner.any():
        sp = np.array(gen["speed"])[inner]
        runs.append(("generated", model.replace(error=tuple(map(tuple, fig8["generated_error"])),
                                                error_period_mesh_cycles=1), float(sp[np.argmin(np.abs(sp - 1.70))])))
    return {f"{label}@{speed:.4f}": dict(_time_history(s, m, speed), errors=label) for label, m, speed in runs}


def _time_history(s: Settings, model, speed: float) -> dict:
    from solver.analysis import lyapunov_exponents, zero_one_test
    from solver.analysis.maps import mesh_map, section_x_bar
    from solver.options import SolverOptions
    from solver.simulate import simulate
    from solver.sweep import sweep

    # the state the forward sweep of Fig. 8 reaches at this speed (the paper's figures come from its sweeps)
    # (the same grid, so a speed of that grid gets exactly its state; others are appended at the end)
    lead = _grid(s, s.points_fig8)
    lead = lead[lead <= speed + 1e-12]
    if lead.size == 0 or abs(lead[-1] - speed) > 1e-12:
        lead = np.append(lead, speed)
    x0 = np.asarray(sweep(model, lead, "forward").final_state)[-1]
    r = simulate(model, speed, initial_state=x0, options=SolverOptions(record_periods=s.record_periods_fig9))
    if str(r.status) in NOT_DATA:
        # grows without bound or beyond validity: a status and its words, no numbers to plot or to analyse
        return {"speed": speed, "status": str(r.status), "message": r.message, "period": r.period}
    lya = lyapunov_exponents(mesh_map(model, speed), r.final_state, iterations=s.lyapunov_periods_fig9)
    k = zero_one_test(section_x_bar(model, speed, lya.orbit))
    step = max(1, len(r.tau) // 20000)
    return {"speed": speed, "tau": r.tau[::step].tolist(), "x": r.x[::step].tolist(), "dx": r.dx[::step].tolist(),
            "spectrum_frequency": r.spectrum_frequency.tolist(), "spectrum_amplitude": r.spectrum_amplitude.tolist(),
            "poincare_x": r.poincare_x.tolist(), "poincare_dx": r.poincare_dx.tolist(), "period": r.period,
            "status": r.status, "message": r.message, "contact_fraction": np.asarray(r.contact_fraction).tolist(),
            "lyapunov": lya.largest, "lyapunov_error": lya.standard_error, "lyapunov_history": lya.history.tolist(),
            "lyapunov_halves": [lya.first_half, lya.second_half], "zero_one": k,
            "floor_db": _floor_db(r.spectrum_frequency, r.spectrum_amplitude)}


def _floor_db(freq, amp) -> float:
    """Median spectral amplitude over 0.05…4 ω_m relative to the largest line (dB): the continuous floor.

    A periodic response has lines only: between them the windowed FFT falls to leakage level (very low); a
    chaotic one has a continuous spectrum under its lines, so the median bin sits far higher.
    """
    f, a = np.asarray(freq, float), np.asarray(amp, float)
    sel = (f > 0.05) & (f <= 4.0)
    if not sel.any() or a[sel].max() <= 0:
        return math.nan
    return float(max(-200.0, 20 * np.log10(max(np.median(a[sel]), 1e-300) / a[sel].max())))  # -200: round-off


def montecarlo_section(s: Settings, progress) -> dict:
    from solver.manufacturing.generate import generate_errors
    from solver.manufacturing.montecarlo import monte_carlo

    case = _case(CNH)
    model = case.to_model()
    res = monte_carlo(model, lambda seed: generate_errors(case.pair, case.tolerance, seed),
                      realizations=s.mc_realizations, seed=int(case.seed or 0), speeds=_grid(s, s.mc_points),
                      workers=s.workers, progress=lambda d, t: progress(),
                      full_spectrum=False)  # the paper's Fig. 7 Monte Carlo: its four mesh harmonics per set
    return {"realizations": s.mc_realizations, "seeds": res.seeds.tolist(), "speeds": res.speeds.tolist(),
            "maxima": res.maxima.tolist(), "mean_of_maxima": res.mean_of_maxima, "max_of_maxima": res.max_of_maxima,
            "rms_m": res.rms_m.tolist(), "envelope": {k: np.asarray(v).tolist() for k, v in res.bands(None).items()},
            "paper": {"rms_mean_m": 0.018e-3, "mean_of_maxima": 1.45, "max_of_maxima": 1.71}}


def spectrum_section(s: Settings, progress, reduction_mc: dict | None = None) -> dict:
    """The paper's reduction (the error's mesh harmonics only, N_e = 1) against the whole hunting-cycle spectrum
    (the mesh harmonics and their shaft-order sidebands, N_e = lcm(Z1, Z2)), Table 1 at 470 N m: the same
    generated errors both ways (the preset's seed), the max x̄ over Ω of both sweep directions, and the Monte Carlo
    statistics of the maxima with each excitation on the montecarlo section's seeds and speeds (its result is the
    reduction's, ``reduction_mc``; computed here when it is missing)."""
    from solver.manufacturing.generate import generate_errors
    from solver.manufacturing.montecarlo import monte_carlo

    case = _case(CNH)
    base = case.to_model().without_errors()
    es = _generated(case)
    if es is None:
        return {"skipped": "the error generator is not available"}
    speeds = _grid(s, s.mc_points)
    out = {"seed": int(case.seed or 0), "hunting_cycles": int(es.hunting_cycles),
           "mesh_energy_share": float(es.spectrum.mesh_fraction()), "speeds": speeds.tolist(),
           "paper": {"mean_of_maxima": 1.45, "max_of_maxima": 1.71}}
    for label, full in (("mesh_harmonics", False), ("full_spectrum", True)):
        error, n_e = es.model_error(full_spectrum=full)
        model = base.replace(error=error, error_period_mesh_cycles=n_e)
        row = {"harmonics": len(error), "error_period_mesh_cycles": int(n_e),
               "sweeps": {d: _sweep_dict(sw) for d, sw in _sweep_pair(model, speeds).items()}}
        progress()
        if full or not reduction_mc or "skipped" in reduction_mc:
            mc = monte_carlo(base, lambda seed: generate_errors(case.pair, case.tolerance, seed),
                             realizations=s.mc_realizations, seed=int(case.seed or 0), speeds=speeds,
                             workers=s.workers, full_spectrum=full, progress=lambda d, t: progress())
            row.update(maxima=mc.maxima.tolist(), mean_of_maxima=mc.mean_of_maxima, max_of_maxima=mc.max_of_maxima)
        else:
            row.update({k: reduction_mc[k] for k in ("maxima", "mean_of_maxima", "max_of_maxima")})
        out[label] = row
    return out


def kb_section(s: Settings, progress) -> dict:
    case = _case(KB)
    model = case.to_model()
    speeds = _grid(s, s.kb_points)
    out = {"torque_Nm": case.torque_Nm, "load": model.load, "damping_ratio": model.damping_ratio,
           "stiffness_harmonics": [list(h) for h in model.stiffness]}
    out["sweeps"] = {d: _sweep_dict(sw) for d, sw in _sweep_pair(model, speeds).items()}
    progress()
    return out


def settings_dict(s: Settings) -> dict:
    return asdict(s)


def timed(fn, *args):
    t0 = time.perf_counter()
    try:
        out = fn(*args)
    except Exception as err:  # noqa: BLE001 (the report lists what it could not compute, with the reason)
        out = {"skipped": f"{type(err).__name__}: {err}"}
    out["elapsed_s"] = time.perf_counter() - t0
    return out

