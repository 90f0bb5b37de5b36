"""The paper's statements, and the sentences saying whether spurdyn agrees and by how much (computed).

Every number in a verdict comes from the results dict of reports/compute.py; nothing here is hand-written
beyond the paper's own words (quoted from Bonori & Pellicano 2007) and the wording of the comparison.
"""
from __future__ import annotations

import math

import numpy as np

STATEMENTS = {
    "stiffness": "Table 1 pair at 470 N m: no modification k_pp = 1.04e8 N/m, STE p-p = 11.65 µm, ω_n = 3.16e4 rad/s; "
                 "with relief k_pp = 3.12e7 N/m, STE p-p = 5.1 µm, ω_n = 2.87e4 rad/s; at 100 N m k_pp = 1.59e8 N/m, "
                 "STE p-p = 13.54 µm, ω_n = 2.52e4 rad/s. Table 2 pair at 340 N m (15 positions a cycle): "
                 "k_pp = 6.24e7 N/m, STE p-p = 5.35 µm, ω_n = 1.98e4 rad/s. (Section 4, Section 5)",
    "fig4": "“Fig. 4 shows an example of randomly generated profile, in the case of a linear tip and root relief” "
            "within the K-chart; “at least one measured point must lie on the lower allowance curve”. (Section 3)",
    "fig5": "“The effect of the profile error is an excitation having the most of energy localized at ω_m and its "
            "multiples; therefore, only such harmonics are considered.” (Section 3, Fig. 5)",
    "tables": "The DFT of the combined profile error is expanded using four harmonics (Table 3 at 470 N m, Table 4 at "
              "100 N m; E_j normalised by 2b). (Section 5.1)",
    "fig7": "“Manufacturing errors do not change the qualitative dynamic behaviour, but induce a considerable vibration "
            "amplitude increase at all frequencies. This behaviour is more evident at low speeds, where contact loss "
            "can also occur.” (Section 5.1, Fig. 7)",
    "fig8": "“A chaotic vibration appears only when manufacturing errors are included in the model; there is only an "
            "extremely narrow region of chaos in absence of manufacturing errors; conversely, wide chaotic regions are "
            "found in presence of manufacturing errors […] Chaotic regions are alternated with 2 and 6 T regions.” "
            "(Section 5.2, Fig. 8, 100 N m)",
    "fig9": "“A time history is computed for ω_m/ω_n = 1.7021. The response, its spectrum (Fig. 9) and the phase plane "
            "plot (Fig. 10) confirm the chaotic behaviour of the system: intermittency is evidenced, as well as a "
            "narrow band continuous spectrum […]; the phase-space representation shows that a region is completely "
            "filled by the phase trajectory.” (Section 5.2)",
    "montecarlo": "“Ten simulations are performed, the average of the composite profile error rms is 0.018 mm […] the "
                  "average of maxima is 1.45 × 2b and the maximum of maxima is 1.71 × 2b.” (Section 5.1)",
    "spectrum": "“The effect of the profile error is an excitation having the most of energy localized at ω_m and "
                "its multiples; therefore, only such harmonics are considered.” (Section 3; Section 5.1 keeps four "
                "harmonics. spurdyn runs the same errors with the whole hunting-cycle spectrum beside it.)",
    "continuation": "“Several experiments on gear systems showed that different nonlinear phenomena appear due to the "
                    "transmission error [6]: multiple coexisting stable motions, sub- and super-harmonic resonances, "
                    "fold bifurcations, long period sub-harmonic and chaotic motions.” (Introduction; the paper shows "
                    "sweeps only. spurdyn continues the periodic orbits through the jumps of its Fig. 7.)",
    "kb": "Kahraman & Blankenship's pair (Table 2), ζ = 0.01, 340 N m, no errors, 6 stiffness harmonics: “Fig. 6 shows "
          "the amplitude/frequency diagram for the present model and experimental results: a good agreement is "
          "found.” (Section 4)",
}


def not_data(runs) -> str:
    """The speed ranges the sweeps flagged (compute._sweep_dict's ``invalid_ranges``), as a sentence that says they
    are left out of the numbers above; '' when there are none. ``runs``: (name, sweep dict) pairs."""
    seen = []
    for name, r in runs:
        for rng in r.get("invalid_ranges", []):
            text = f"{name}: {rng['text']}"
            if text not in seen:
                seen.append(text)
    if not seen:
        return ""
    return " Not data, left out of every number and figure here: " + "; ".join(seen) + "."


def _pct(a, b) -> str:
    return f"{100 * (a / b - 1):+.0f} %"


def stiffness(st: dict) -> str:
    parts = []
    for r in st["rows"]:
        if "skipped" in r:
            parts.append(f"{r['case']}: not computed ({r['skipped']}).")
            continue
        parts.append(f"{r['case']} ({r['torque_Nm']:g} N m): k_pp {r['k_pp']:.3g} N/m vs {r['paper_k_pp']:.3g} "
                     f"({_pct(r['k_pp'], r['paper_k_pp'])}), STE p-p {r['ste_pp'] * 1e6:.2f} µm vs "
                     f"{r['paper_ste_pp'] * 1e6:.2f} ({_pct(r['ste_pp'], r['paper_ste_pp'])}), ω_n {r['omega_n']:.3g} "
                     f"rad/s by Eq. (2) ({_pct(r['omega_n'], r['paper_omega_n'])}) or {r['omega_n_pitch']:.3g} with "
                     f"pitch diameters, the paper's convention ({_pct(r['omega_n_pitch'], r['paper_omega_n'])}).")
    ok = [r for r in st["rows"] if "skipped" not in r]
    if ok:
        w = max(abs(r["omega_n_pitch"] / r["paper_omega_n"] - 1) for r in ok)
        k = max(abs(r["k_pp"] / r["paper_k_pp"] - 1) for r in ok)
        parts.append(f"Summary: ω_n (pitch convention) within {100 * w:.0f} % of the paper in every case; k_pp within "
                     f"{100 * k:.0f} % (the reading notes expect ±40 % for peak-to-peak values without the FEM code).")
    return " ".join(parts)


def fig4(err: dict) -> str:
    p = err["profiles"]
    inside = all(p[g]["all_inside"] for g in ("pinion", "gear"))
    return (f"spurdyn (seed {err['seed']}): every simulated point of every tooth of both gears lies inside its K-chart "
            f"band: {'yes' if inside else 'NO'}; the plotted teeth come within {p['pinion']['touch_m'] * 1e6:.3f} µm "
            f"(pinion) and {p['gear']['touch_m'] * 1e6:.3f} µm (gear) of the lower allowance curve "
            f"({'on it' if max(p[g]['touch_m'] for g in ('pinion', 'gear')) < 1e-9 else 'not on it'}): "
            f"{'agrees' if inside else 'disagrees'} with the paper's rule.")


def fig5(err: dict) -> str:
    f = err["mesh_energy_fraction"]
    verdict = "agrees" if f > 0.5 else "does not agree"
    return (f"In spurdyn's composite error over the hunting cycle ({err['hunting_cycles']} mesh cycles) the mesh "
            f"harmonics carry {100 * f:.0f} % of the AC energy, the rest sits in the shaft-frequency sidebands: "
            f"spurdyn {verdict} that most of the energy is at ω_m and its multiples.")


def tables(err: dict) -> str:
    e_mean = np.asarray(err["ten_seeds"]["E_mean"])
    e_std = np.asarray(err["ten_seeds"]["E_std"])
    paper = np.array([e for e, _ in err["paper_table3"]])
    n = min(paper.size, e_mean.size)
    ratios = ", ".join(f"E_{j + 1} {e_mean[j]:.3g}±{e_std[j]:.2g} ({e_mean[j] / paper[j]:.2f}×)" for j in range(n))
    return (f"Over {len(err['ten_seeds']['seeds'])} seeds spurdyn's harmonics (mean ± std, ratio to Table 3): "
            f"{ratios}. The paper's generator is not fully specified (see docs/errors.md), so a ratio away from 1 "
            f"is a difference of generator rules, not tuned away.")


def _envelope(f7: dict, label: str):
    fw, bw = f7[label]["forward"], f7[label]["backward"]
    mx = np.fmax(np.array(fw["max"], float), np.array(bw["max"], float))
    loss = np.array([a[1] > 0 or b[1] > 0 for a, b in zip(fw["contact_fraction"], bw["contact_fraction"])])
    return np.array(fw["speed"]), mx, loss


def fig7(f7: dict) -> str:
    text = "With the paper's Table 3 errors: " + _fig7_one(f7, "with_errors")
    if "generated_errors" in f7:
        text += " With spurdyn's own generated errors: " + _fig7_one(f7, "generated_errors")
    return text + not_data([(f"{k.replace('_', ' ')}, {d}", f7[k][d]) for k in
                            ("with_errors", "without_errors", "generated_errors") if k in f7 for d in f7[k]])


def _fig7_one(f7: dict, label: str) -> str:
    s, with_e, loss_e = _envelope(f7, label)
    _, without, loss_0 = _envelope(f7, "without_errors")
    ratio = with_e / without
    both = np.isfinite(with_e) & np.isfinite(without)  # flagged speeds (null) are not data: not counted
    higher = float(np.mean(with_e[both] > without[both])) if both.any() else math.nan
    low, high = s < 1.0, s >= 1.0
    pk_e, pk_0 = s[np.nanargmax(with_e)], s[np.nanargmax(without)]
    agrees = higher > 0.9 and abs(pk_e - pk_0) < 0.1
    return (f"The amplitude with errors exceeds the one without at {100 * higher:.0f} % of the speeds (median ratio "
            f"{np.nanmedian(ratio):.2f}, {np.nanmedian(ratio[low]):.2f} below Ω = 1 and {np.nanmedian(ratio[high]):.2f} "
            f"above); contact loss at {100 * np.mean(loss_e[np.isfinite(with_e)]):.0f} % of the speeds with errors vs "
            f"{100 * np.mean(loss_0[np.isfinite(without)]):.0f} % without; the largest response is at Ω = {pk_e:.3f} with errors and "
            f"{pk_0:.3f} without (max {np.nanmax(with_e):.2f} vs {np.nanmax(without):.2f} × 2b). "
            f"{'spurdyn agrees' if agrees else 'spurdyn agrees only in part'}: "
            f"{'larger at (almost) all speeds' if higher > 0.9 else 'not larger at all speeds'}, "
            f"{'more so at low speed' if np.nanmedian(ratio[low]) > np.nanmedian(ratio[high]) else 'not more so at low speed'}.")


def chaotic_table(f8: dict) -> list[dict]:
    rows = []
    for label in ("with_errors", "generated_errors", "without_errors", "cold_with_errors", "cold_without_errors"):
        if label not in f8:
            continue
        for d, r in f8[label].items():
            per = np.array(r["period"])
            rows.append({"variant": label, "direction": d, "chaotic_share": r["chaotic_share"],
                         "zero_one_agreement": r["agreement"], "speeds": len(r["speed"]),
                         "share_2T": float(np.mean(per == 2)), "share_6T": float(np.mean(per == 6)),
                         "not_periodic": float(np.mean(per == 0))})
    return rows


def _verdict8(e, z):
    if e > 0.05 and z < 0.02:
        return "agrees: wide chaos with errors, (almost) none without"
    if e <= 0.01 and z <= 0.01:
        return "does not reproduce it: (almost) no chaos with or without errors"
    if e > z:
        return "agrees in direction (more chaos with errors) but not in size"
    return "does not agree: errors do not increase the chaotic share"


def fig8(f8: dict) -> str:
    rows = {(r["variant"], r["direction"]): r for r in chaotic_table(f8)}

    def share(v):
        vals = [rows[(v, d)]["chaotic_share"] for d in ("forward", "backward") if (v, d) in rows]
        return max(vals) if vals else math.nan

    e, z, g = share("with_errors"), share("without_errors"), share("generated_errors")
    cold_e, cold_z = (rows.get(("cold_with_errors", "forward"), {}).get("chaotic_share", math.nan),
                      rows.get(("cold_without_errors", "forward"), {}).get("chaotic_share", math.nan))
    agree = min(r["zero_one_agreement"] for r in rows.values())
    text = (f"Share of the speeds in [0.5, 2] labelled chaotic (λ1 > 0 beyond its error), larger of the two sweep "
            f"directions: without errors {100 * z:.1f} %; with the paper's Table 4 errors {100 * e:.1f} % "
            f"(spurdyn {_verdict8(e, z)})")
    if np.isfinite(g):
        six = max(rows[("generated_errors", d)]["share_6T"] for d in ("forward", "backward"))
        text += (f"; with spurdyn's own generated errors {100 * g:.1f} % (spurdyn {_verdict8(g, z)}"
                 f"{', with 6T windows beside the chaos' if six > 0 and g > 0 else ''})")
    seeds = f8.get("seeds", {})
    if len(seeds) > 1:
        sh = np.array([v["chaotic_share"] for v in seeds.values()])
        text += (f". Over {len(sh)} generated error sets (seeds {min(map(int, seeds))}-{max(map(int, seeds))}, forward "
                 f"sweeps; all but the first on a grid half as fine) the chaotic share ranges {100 * sh.min():.1f}-{100 * sh.max():.1f} % (mean "
                 f"{100 * sh.mean():.1f} %; {int(np.sum(sh > z + 0.01))} of {len(sh)} above the error-free "
                 f"{100 * z:.1f} %)")
    text += (f". From cold starts at every speed (static equilibrium, Table 4 errors / none): {100 * cold_e:.1f} % / "
             f"{100 * cold_z:.1f} %. In every sweep the 0-1 test agrees with the Lyapunov label at "
             f"{100 * agree:.0f} % of the speeds or more.")
    return text + not_data([(f"{k.replace('_', ' ')}, {d}", r) for k, v in f8.items()
                            if isinstance(v, dict) and k not in ("seeds",) for d, r in v.items() if isinstance(r, dict)])


def fig9(f9: dict) -> str:
    parts = []
    for key, r in f9.items():
        if not isinstance(r, dict):
            continue
        if "lyapunov" not in r:  # compute._time_history: grows without bound or beyond validity
            parts.append(f"Ω = {r['speed']:.4f}: {str(r.get('status', '')).replace('_', ' ')} "
                         f"({r.get('message', '')}): not data, nothing computed from it.")
            continue
        chaotic = r["lyapunov"] > max(5e-3, 3 * r["lyapunov_error"])
        what = "Table 4 errors" if r.get("errors", "table4") == "table4" else "spurdyn's generated errors"
        parts.append(f"Ω = {r['speed']:.4f}, {what} (from the forward sweep's state): λ1 = {r['lyapunov']:.4f} ± "
                     f"{r['lyapunov_error']:.4f} per mesh period (halves {r['lyapunov_halves'][0]:.4f}, "
                     f"{r['lyapunov_halves'][1]:.4f}), 0-1 test K = {r['zero_one']:.2f}, period "
                     f"{r['period'] or 'none'}, continuous spectral floor (median bin vs largest line, 0.05-4 ω_m) "
                     f"{r['floor_db']:.0f} dB: {'chaotic, spurdyn agrees' if chaotic else 'not chaotic, spurdyn disagrees'}.")
    return " ".join(parts)


def montecarlo(mc: dict) -> str:
    p = mc["paper"]
    rms = float(np.mean(mc["rms_m"]))
    return (f"{mc['realizations']} realisations: mean composite rms {rms * 1e3:.4f} mm vs {p['rms_mean_m'] * 1e3:.3f} "
            f"({_pct(rms, p['rms_mean_m'])}); mean of maxima {mc['mean_of_maxima']:.2f} × 2b vs {p['mean_of_maxima']} "
            f"({_pct(mc['mean_of_maxima'], p['mean_of_maxima'])}); maximum of maxima {mc['max_of_maxima']:.2f} × 2b "
            f"vs {p['max_of_maxima']} ({_pct(mc['max_of_maxima'], p['max_of_maxima'])}); spread of the maxima "
            f"{np.min(mc['maxima']):.2f}…{np.max(mc['maxima']):.2f} × 2b: "
            f"{'the realisations differ, as the paper stresses' if np.ptp(mc['maxima']) > 0.05 else 'the realisations barely differ'}.")


def _peak(sweeps: dict) -> tuple[float, float]:
    """(largest max x̄ of both directions, its speed) over the data speeds (flagged ones are null: not counted)."""
    s = np.array(sweeps["forward"]["speed"], float)
    mx = np.fmax(np.array(sweeps["forward"]["max"], float), np.array(sweeps["backward"]["max"], float))
    if not np.isfinite(mx).any():
        return math.nan, math.nan
    i = int(np.nanargmax(mx))
    return float(mx[i]), float(s[i])


def spectrum(sp: dict) -> str:
    mh, fs, p = sp["mesh_harmonics"], sp["full_spectrum"], sp["paper"]
    (a, sa), (b, sb) = _peak(mh["sweeps"]), _peak(fs["sweeps"])
    n = len(mh["maxima"])
    return (f"The mesh harmonics keep {100 * sp['mesh_energy_share']:.0f} % of the AC energy of the generated error "
            f"(seed {sp['seed']}). Largest max x̄ over Ω (both directions): {a:.3f} × 2b at Ω = {sa:.3f} with the mesh "
            f"harmonics only ({mh['harmonics']} harmonics, N_e = 1) vs {b:.3f} × 2b at Ω = {sb:.3f} with the whole "
            f"hunting-cycle spectrum ({fs['harmonics']} lines, N_e = {fs['error_period_mesh_cycles']}): "
            f"{_pct(b, a)}. Monte Carlo of {n} realisations: mean of maxima {mh['mean_of_maxima']:.2f} × 2b with the "
            f"reduction vs {fs['mean_of_maxima']:.2f} with the full spectrum (paper {p['mean_of_maxima']}, its "
            f"reduction), maximum of maxima {mh['max_of_maxima']:.2f} vs {fs['max_of_maxima']:.2f} (paper "
            f"{p['max_of_maxima']}). "
            f"{'The sidebands raise the response: the reduction underestimates it.' if b > a * 1.01 else 'The sidebands do not raise the largest response here.'}"
            + not_data([(f"{k.replace('_', ' ')}, {d}", sp[k]["sweeps"][d]) for k in ("mesh_harmonics", "full_spectrum")
                        for d in ("forward", "backward")]))


def kb(kbr: dict, st: dict) -> str:
    fw, bw = kbr["sweeps"]["forward"], kbr["sweeps"]["backward"]
    s = np.array(fw["speed"])
    mf, mb = np.array(fw["max"], float), np.array(bw["max"], float)
    differ = np.abs(mf - mb) > 1e-3 * np.nanmax(np.abs(mf))
    hyst = f"forward and backward sweeps differ for Ω in [{s[differ].min():.3f}, {s[differ].max():.3f}]" \
        if differ.any() else "no hysteresis between the sweeps"
    row = next((r for r in st.get("rows", []) if r.get("case") == "kahraman-blankenship-50-50" and "k_pp" in r), None)
    stiff = (f"ω_n {row['omega_n_pitch']:.3g} rad/s (pitch convention, {_pct(row['omega_n_pitch'], 1.98e4)}), "
             f"k_pp {_pct(row['k_pp'], 6.24e7)}, STE p-p {_pct(row['ste_pp'], 5.35e-6)} vs the paper; ") if row else ""
    return (f"{stiff}peak response {np.nanmax(np.fmax(mf, mb)):.2f} × 2b at Ω = {s[np.nanargmax(np.fmax(mf, mb))]:.3f}; "
            f"{hyst}. The experimental points of Fig. 6 are not available to spurdyn, so the agreement with the "
            f"experiment is not checked here." + not_data([(d, kbr["sweeps"][d]) for d in ("forward", "backward")]))


def continuation(c: dict, step: float) -> str:
    lo, hi = c["window"]
    if not c.get("start_converged", True):
        return (f"The sweeps disagree for Ω in [{lo:.3f}, {hi:.3f}], but the shooting for the branch's first orbit "
                f"did not converge ({c.get('stop_reason', '')}): no branch is shown and nothing is concluded.")
    folds = sorted(c["folds"])
    if not folds:
        return (f"The sweeps disagree for Ω in [{lo:.3f}, {hi:.3f}] but the continued branch has no fold there "
                f"({c['stop_reason']}): spurdyn does not explain the jump by a saddle-node of this branch.")
    d_lo = min(abs(f - lo) for f in folds)
    d_hi = min(abs(f - hi) for f in folds)
    unstable = 100 * (1 - np.mean(c["stable"]))
    ok = max(d_lo, d_hi) <= 2 * step
    return (f"The forward and backward sweeps of Fig. 7 disagree for Ω in [{lo:.3f}, {hi:.3f}]; the continued 1T "
            f"branch turns at folds Ω = {', '.join(f'{f:.4f}' for f in folds)} (a real Floquet multiplier through "
            f"+1), the nearest {d_lo:.4f} from the lower and {d_hi:.4f} from the upper end of the hysteresis "
            f"(sweep step {step:.4f}); {unstable:.0f} % of the branch points are unstable, which no sweep can show. "
            f"{'The folds account for the jumps.' if ok else 'The folds do not match the jumps within two sweep steps.'}"
            + (f" {100 * np.mean(c['stable_missed']):.0f} % of the branch points are stable orbits that neither sweep "
               f"visits (more than 0.05 × 2b from every swept Poincaré point at that speed): coexisting attractors."
               if np.any(c.get("stable_missed", [])) else "")
            + (f" The largest of them (Ω = {c['coexisting']['speed']:.3f}) reaches max x = "
               f"{c['coexisting']['max']:.2f} × 2b, against {c['coexisting']['swept_max']:.2f} × 2b for the largest "
               f"swept response: a sweep alone can underestimate the worst case." if c.get("coexisting") else ""))
