"""The reproduction report of Bonori & Pellicano (2007): compute, then write one offline HTML file and its JSON.

    from reports.paper import build_report
    build_report("out/")            # out/report.html (plotly inlined, works offline) and out/report.json

Each section shows spurdyn's figure beside the paper's statement (reports/verdicts.STATEMENTS) and a computed
sentence saying whether spurdyn agrees and by how much. Sections whose inputs are missing say so.
"""
from __future__ import annotations

import datetime as _dt
import html
import json
import subprocess
import sys
import time
from pathlib import Path

from . import branches, compute, verdicts

# progress ticks per section (roughly proportional to their cost)
FIG8_WEIGHT = 8  # a Fig. 8 job (sweep + Lyapunov and 0-1 per speed) costs ~8 ticks of the others


def _ticks(s: compute.Settings) -> int:
    return (1 + 1 + 3 + (8 + max(0, s.chaos_realizations - 1)) * FIG8_WEIGHT + 1 + 1 + 2 * s.mc_realizations + 1
            + 2 + 2 * s.mc_realizations)  # the spectrum section: two sweep pairs, the full spectrum's Monte Carlo


def run_all(settings: compute.Settings, progress=None) -> dict:
    """Every section's results (JSON-ready)."""
    tick = progress or (lambda label=None, n=1: None)
    res = {"settings": compute.settings_dict(settings)}
    res["stiffness"] = compute.timed(compute.stiffness_section, settings)
    tick("stiffness")
    res["errors"] = compute.timed(compute.errors_section, settings)
    tick("errors")
    res["fig7"] = compute.timed(compute.fig7_section, settings, lambda: tick("Fig. 7"))
    res["fig8"] = compute.timed(compute.fig8_section, settings, lambda: tick("Fig. 8", FIG8_WEIGHT))
    res["fig9"] = compute.timed(compute.fig9_section, settings, res.get("fig8"))
    tick("Figs. 9-10")
    res["continuation"] = compute.timed(branches.continuation_section, settings, res["fig7"]) \
        if "skipped" not in res["fig7"] else {"skipped": "Fig. 7 was not computed"}
    tick("continuation")
    res["montecarlo"] = compute.timed(compute.montecarlo_section, settings, lambda: tick("Monte Carlo"))
    res["spectrum"] = compute.timed(compute.spectrum_section, settings, lambda: tick("full spectrum"),
                                    res["montecarlo"])
    res["kb"] = compute.timed(compute.kb_section, settings, lambda: tick("Table 2"))
    return res


def _verdict(fn, *parts):
    for p in parts:
        if isinstance(p, dict) and "skipped" in p:
            return f"Not computed: {p['skipped']}"
    try:
        return fn(*parts)
    except Exception as err:  # noqa: BLE001 (a verdict that cannot be formed is reported, not hidden)
        return f"Verdict not formed: {type(err).__name__}: {err}"


def sections(res: dict) -> list[dict]:
    """(id, title, statement, verdict, figure builders) for the HTML, in the paper's order."""
    from . import figures as F

    f9 = res["fig9"]
    f9_keys = [k for k, v in f9.items() if isinstance(v, dict)] if "skipped" not in f9 else []
    out = [
        dict(id="stiffness", title="Mesh stiffness and ω_n (Sections 4-5)", statement=verdicts.STATEMENTS["stiffness"],
             verdict=_verdict(verdicts.stiffness, res["stiffness"]), figs=[lambda: F.stiffness_figure(res["stiffness"])],
             table=_stiffness_table(res["stiffness"])),
        dict(id="fig4", title="Fig. 4: a random profile in its K-chart", statement=verdicts.STATEMENTS["fig4"],
             verdict=_verdict(verdicts.fig4, res["errors"]), figs=[lambda: F.fig4(res["errors"])]),
        dict(id="fig5", title="Fig. 5: composite error spectrum", statement=verdicts.STATEMENTS["fig5"],
             verdict=_verdict(verdicts.fig5, res["errors"]), figs=[lambda: F.fig5(res["errors"])]),
        dict(id="tables", title="Tables 3 and 4: error harmonics", statement=verdicts.STATEMENTS["tables"],
             verdict=_verdict(verdicts.tables, res["errors"]), figs=[], table=_harmonics_table(res["errors"])),
        dict(id="fig7", title="Fig. 7: amplitude-frequency with and without errors (470 N m)",
             statement=verdicts.STATEMENTS["fig7"], verdict=_verdict(verdicts.fig7, res["fig7"]),
             figs=[lambda: F.fig7(res["fig7"])]),
        dict(id="fig8", title="Fig. 8: bifurcation diagrams at 100 N m, chaotic share",
             statement=verdicts.STATEMENTS["fig8"], verdict=_verdict(verdicts.fig8, res["fig8"]),
             figs=[lambda: F.bifurcation(res["fig8"], ["without_errors", "with_errors"],
                                         "Fig. 8: Poincaré points by regime (shaded: chaotic, λ1 > 0)"),
                   lambda: F.bifurcation(res["fig8"], [v for v in ("generated_errors",) if v in res["fig8"]],
                                         "the same with spurdyn's own generated errors")],
             table=_chaos_table(res["fig8"])),
        dict(id="fig9", title="Figs. 9-10: time history, spectrum and phase plane at Ω = 1.70",
             statement=verdicts.STATEMENTS["fig9"], verdict=_verdict(verdicts.fig9, f9),
             figs=[(lambda k=k: F.fig9(f9[k])) for k in f9_keys]),
        dict(id="continuation", title="Continuation through the jumps: folds and unstable branches",
             statement=verdicts.STATEMENTS["continuation"],
             verdict=_verdict(verdicts.continuation, res["continuation"],
                              (res["settings"]["speed_to"] - res["settings"]["speed_from"])
                              / (res["settings"]["points_fig7"] - 1)),
             figs=[lambda: F.continuation_figure(res["continuation"])]),
        dict(id="montecarlo", title="Ten error realisations (Section 5.1)", statement=verdicts.STATEMENTS["montecarlo"],
             verdict=_verdict(verdicts.montecarlo, res["montecarlo"]), figs=[lambda: F.montecarlo_figure(res["montecarlo"])]),
        dict(id="spectrum", title="The paper's reduction vs the whole error spectrum (Sections 3 and 5.1)",
             statement=verdicts.STATEMENTS["spectrum"], verdict=_verdict(verdicts.spectrum, res["spectrum"]),
             figs=[lambda: F.spectrum_figure(res["spectrum"])]),
        dict(id="kb", title="Kahraman-Blankenship pair (Table 2, Fig. 6)", statement=verdicts.STATEMENTS["kb"],
             verdict=_verdict(verdicts.kb, res["kb"], res["stiffness"]), figs=[lambda: F.kb_figure(res["kb"])]),
    ]
    for sec in out:
        key = {"fig4": "errors", "fig5": "errors", "tables": "errors"}.get(sec["id"], sec["id"])
        if isinstance(res.get(key), dict) and "skipped" in res[key]:
            sec["figs"] = []
    return out


def _table(head, rows) -> str:
    h = "".join(f"<th>{html.escape(str(c))}</th>" for c in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{body}</table>"


def _stiffness_table(st):
    if "skipped" in st:
        return ""
    rows = [[r["case"], f"{r.get('torque_Nm', '')}", f"{r['k_pp']:.3g} / {r['paper_k_pp']:.3g}",
             f"{r['ste_pp'] * 1e6:.2f} / {r['paper_ste_pp'] * 1e6:.2f}",
             f"{r['omega_n']:.3g} ; {r['omega_n_pitch']:.3g} / {r['paper_omega_n']:.3g}", f"{r['contact_ratio']:.3f}"]
            for r in st["rows"] if "skipped" not in r]
    return _table(["case", "torque (N m)", "k_pp spurdyn / paper (N/m)", "STE p-p spurdyn / paper (µm)",
                   "ω_n Eq. 2 ; pitch / paper (rad/s)", "contact ratio"], rows)


def _harmonics_table(err):
    if "skipped" in err:
        return ""
    rows = []
    for j in range(4):
        rows.append([f"{j + 1}", f"{err['paper_table3'][j][0]:.3g} / {err['paper_table3'][j][1]:.3g}",
                     f"{err['paper_table4'][j][0]:.3g} / {err['paper_table4'][j][1]:.3g}",
                     f"{err['harmonics'][j][0]:.3g} / {err['harmonics'][j][1]:.3g}",
                     f"{err['ten_seeds']['E_mean'][j]:.3g} ± {err['ten_seeds']['E_std'][j]:.2g}"])
    return _table(["j", "Table 3: E_j / γ_j", "Table 4: E_j / γ_j", f"spurdyn seed {err['seed']}: E_j / γ_j",
                   f"spurdyn E_j over {len(err['ten_seeds']['seeds'])} seeds"], rows)


def _chaos_table(f8):
    if "skipped" in f8:
        return ""
    rows = [[r["variant"].replace("_", " "), r["direction"], f"{100 * r['chaotic_share']:.1f} %",
             f"{100 * r['share_2T']:.0f} %", f"{100 * r['share_6T']:.0f} %", f"{100 * r['not_periodic']:.0f} %",
             f"{100 * r['zero_one_agreement']:.0f} %"] for r in verdicts.chaotic_table(f8)]
    table = _table(["errors", "sweep", "chaotic (λ1 > 0), Ω ∈ [0.5, 2]", "2T", "6T", "not periodic",
                    "0-1 test agrees"], rows)
    seeds = f8.get("seeds", {})
    if seeds:
        table += _table(["error seed (spurdyn generator)", "chaotic share, forward sweep", "6T", "0-1 test agrees"],
                        [[k, f"{100 * v['chaotic_share']:.1f} %", f"{100 * v['share_6T']:.0f} %",
                          f"{100 * v['agreement']:.0f} %"] for k, v in sorted(seeds.items(), key=lambda kv: int(kv[0]))])
    return table


CSS = """body{font-family:system-ui,sans-serif;max-width:1200px;margin:auto;padding:1em;color:#222}
blockquote{border-left:4px solid #888;margin:0;padding:.3em 1em;background:#f6f6f6}
.verdict{border-left:4px solid #2c7bb6;padding:.3em 1em;background:#eef5fb;margin:.6em 0}
table{border-collapse:collapse;margin:.6em 0;font-size:90%}td,th{border:1px solid #ccc;padding:3px 8px}
h2{margin-top:2em;border-bottom:1px solid #ddd}"""


def render_html(res: dict, elapsed_s: float) -> str:
    import plotly.offline

    parts = []
    for sec in sections(res):
        figs = []
        for build in sec["figs"]:
            try:
                figs.append(build().to_html(full_html=False, include_plotlyjs=False))
            except Exception as err:  # noqa: BLE001
                figs.append(f"<p>figure not drawn: {html.escape(f'{type(err).__name__}: {err}')}</p>")
        parts.append(f"<h2 id='{sec['id']}'>{html.escape(sec['title'])}</h2>"
                     f"<p><b>The paper:</b></p><blockquote>{html.escape(sec['statement'])}</blockquote>"
                     f"<div class='verdict'><b>spurdyn:</b> {html.escape(sec['verdict'])}</div>"
                     + sec.get("table", "") + "".join(figs))
    toc = "".join(f"<li><a href='#{s['id']}'>{html.escape(s['title'])}</a></li>" for s in sections(res))
    meta = (f"generated {_dt.datetime.now(_dt.timezone.utc):%Y-%m-%d %H:%M UTC}, commit {_commit()}, "
            f"{elapsed_s:.0f} s; settings {html.escape(json.dumps(res['settings']))}")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>spurdyn: Bonori & Pellicano (2007) "
            f"reproduced</title><style>{CSS}</style><script>{plotly.offline.get_plotlyjs()}</script></head><body>"
            f"<h1>Bonori &amp; Pellicano (2007), reproduced by spurdyn</h1><p>{meta}</p><p>Every number below is "
            f"computed by this run with spurdyn's own mesh stiffness (solver.gears) and error generator "
            f"(solver.manufacturing) unless it says “paper”. Regimes after Kahraman &amp; Singh; chaos = largest Lyapunov "
            f"exponent of the mesh-period map > 0 (docs/analysis.md).</p><ul>{toc}</ul>{_summary(res)}"
            f"{''.join(parts)}"
            f"</body></html>")


def _summary(res: dict) -> str:
    """The headline measurement up front (the question the report exists to answer): chaotic share at 100 N m with and without errors."""
    f8 = res.get("fig8", {})
    if "skipped" in f8:
        return ""
    rows = {(r["variant"], r["direction"]): r["chaotic_share"] for r in verdicts.chaotic_table(f8)}
    cells = []
    for v, name in (("without_errors", "no errors"), ("with_errors", "Table 4 errors (paper)"),
                    ("generated_errors", "spurdyn's generated errors")):
        if (v, "forward") in rows:
            cells.append([name, f"{100 * rows[(v, 'forward')]:.1f} %", f"{100 * rows.get((v, 'backward'), 0):.1f} %"])
    return ("<h2 id='summary'>Headline: share of speeds in [0.5, 2] labelled chaotic, Table 1 at 100 N m</h2>"
            + _table(["excitation", "forward sweep", "backward sweep"], cells)
            + "<p>Details, cold starts and ten error seeds: <a href='#fig8'>Fig. 8</a>.</p>")


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=Path(__file__).parent, timeout=5).stdout.strip() or "unknown"
    except Exception:  # noqa: BLE001
        return "unknown"


def build_report(out_dir, *, settings: compute.Settings | None = None, progress: bool = True) -> dict:
    """Compute everything, write out_dir/report.html and out_dir/report.json; returns {html, json, elapsed_s}."""
    from solver.fileio import json_safe, write_atomic, write_json

    settings = settings or compute.Settings()
    out = Path(out_dir)
    t0 = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=_ticks(settings), file=sys.stderr, unit="step", desc="reproduce")

    def tick(label=None, n=1):
        if bar is not None:
            bar.set_postfix_str(label or "")
            bar.update(n)

    res = run_all(settings, tick)
    elapsed = time.perf_counter() - t0
    res["elapsed_s"] = elapsed
    text = render_html(res, elapsed)
    if bar is not None:
        bar.close()
    write_json(out / "report.json", json_safe(res, digits=8))  # 8 digits: far below every error bar, half the file
    write_atomic(out / "report.html", text)
    return {"html": str(out / "report.html"), "json": str(out / "report.json"), "elapsed_s": elapsed,
            "results": res}
