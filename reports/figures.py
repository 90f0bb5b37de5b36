"""Plotly figures of the reproduction report, built from the JSON-ready results of reports/compute.py."""
from __future__ import annotations

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

REGIME_COLOURS = {"no_impact": "#2c7bb6", "single_sided_impact": "#fdae61", "double_sided_impact": "#d7191c",
                  "unknown": "#999999"}  # "unbounded" / "beyond_validity" speeds have no points: they are not data
INVALID_COLOUR = "#b00020"
REGIME_NAMES = {"no_impact": "no impact", "single_sided_impact": "single-sided impact",
                "double_sided_impact": "double-sided impact", "unknown": "unknown"}
LAYOUT = dict(template="plotly_white", height=420, margin=dict(l=60, r=20, t=50, b=50),
              legend=dict(orientation="h", y=-0.2))


def shade_invalid(fig: go.Figure, r: dict, *, row=None, col=None) -> go.Figure:
    """The speed ranges a sweep flagged (compute._sweep_dict's ``invalid_ranges``) shaded red: their numbers are
    left out of the traces, so the figure shows a marked gap, not data."""
    pad = 0.5 * (r["speed"][1] - r["speed"][0]) if len(r["speed"]) > 1 else 0.005
    for rng in r.get("invalid_ranges", []):
        kw = {} if row is None else dict(row=row, col=col)
        fig.add_vrect(x0=rng["from"] - pad, x1=rng["to"] + pad, fillcolor=INVALID_COLOUR, opacity=0.12,
                      line_width=0, **kw)
    return fig


def name_invalid(fig: go.Figure, runs) -> go.Figure:
    """Each flagged range in plain words at the top of the figure ("Ω 0.90–0.93: the response grows without
    bound …: outside the model's validity"), at most four lines."""
    texts = []
    for name, r in runs:
        for rng in r.get("invalid_ranges", []):
            text = f"{name}: {rng['text']}" if name else rng["text"]
            if text not in texts:
                texts.append(text)
    for k, text in enumerate(texts[:4]):
        fig.add_annotation(text=text, x=0.01, y=0.99 - 0.07 * k, xref="paper", yref="paper", xanchor="left",
                           yanchor="top", showarrow=False, font=dict(size=10, color=INVALID_COLOUR),
                           bgcolor="rgba(255,255,255,0.85)")
    return fig


def mark_invalid(fig: go.Figure, runs) -> go.Figure:
    for _, r in runs:
        shade_invalid(fig, r)
    return name_invalid(fig, runs)


def stiffness_figure(st: dict) -> go.Figure:
    fig = make_subplots(rows=1, cols=2, subplot_titles=("mesh stiffness k (N/m)", "static transmission error (µm)"))
    for row in st["rows"]:
        if "skipped" in row:
            continue
        fig.add_trace(go.Scatter(x=row["u"], y=row["k"], name=f"{row['case']} ({row['torque_Nm']:g} N m)",
                                 legendgroup=row["case"]), 1, 1)
        fig.add_trace(go.Scatter(x=row["u"], y=np.asarray(row["ste"]) * 1e6, name=row["case"],
                                 legendgroup=row["case"], showlegend=False), 1, 2)
    fig.update_xaxes(title_text="mesh position (fraction of a mesh cycle)")
    return fig.update_layout(**LAYOUT)


def fig4(err: dict) -> go.Figure:
    fig = make_subplots(rows=1, cols=2, subplot_titles=("pinion, tooth 1", "gear, tooth 1"))
    for c, g in enumerate(("pinion", "gear"), start=1):
        p = err["profiles"][g]
        um = lambda a: np.asarray(a) * 1e6  # noqa: E731
        show = c == 1
        fig.add_trace(go.Scatter(x=p["fine_roll_deg"], y=um(p["lower_m"]), name="lower allowance",
                                 line=dict(color="black", width=1), showlegend=show), 1, c)
        fig.add_trace(go.Scatter(x=p["fine_roll_deg"], y=um(p["upper_m"]), name="upper allowance",
                                 line=dict(color="grey", width=1), showlegend=show), 1, c)
        fig.add_trace(go.Scatter(x=p["roll_deg"], y=um(p["deviation_m"]), name="random data (measured points)",
                                 mode="lines+markers", line=dict(color="#d7191c"), showlegend=show), 1, c)
        fig.add_trace(go.Scatter(x=p["fine_roll_deg"], y=um(p["expanded_m"]), name="analytical expansion",
                                 line=dict(color="#2c7bb6", dash="dot"), showlegend=show), 1, c)
    fig.update_xaxes(title_text="roll angle ξ (deg)")
    fig.update_yaxes(title_text="deviation, + = lack of material (µm)")
    return fig.update_layout(**LAYOUT)


def fig5(err: dict) -> go.Figure:
    sp = err["spectrum"]
    fig = go.Figure(go.Bar(x=sp["order"], y=np.asarray(sp["amplitude_m"]) * 1e6, width=0.004,
                           marker_color="#2c7bb6", name="composite error"))
    fig.update_xaxes(title_text="frequency / mesh frequency")
    fig.update_yaxes(title_text="amplitude (µm)")
    return fig.update_layout(**LAYOUT, title="composite profile error spectrum over the hunting cycle")


def fig7(f7: dict) -> go.Figure:
    fig = go.Figure()
    styles = {"without_errors": dict(width=3.5, color="black"), "with_errors": dict(width=1.2, color="#d7191c"),
              "generated_errors": dict(width=1.2, color="#2c7bb6")}
    names = {"without_errors": "no errors", "with_errors": "Table 3 errors", "generated_errors": "spurdyn errors"}
    for label in [k for k in styles if k in f7]:
        for d, dash in (("forward", "solid"), ("backward", "dot")):
            r = f7[label][d]
            fig.add_trace(go.Scatter(x=r["speed"], y=r["max"], name=f"{names[label]}, {d}",
                                     line=dict(dash=dash, **styles[label])))
    mark_invalid(fig, [(f"{names[k]}, {d}", f7[k][d]) for k in styles if k in f7 for d in ("forward", "backward")])
    fig.update_xaxes(title_text="ω_m/ω_n")
    fig.update_yaxes(title_text="max x/(2b)")
    return fig.update_layout(**LAYOUT, title="amplitude-frequency, Table 1 at 470 N m (thick: no errors, thin: with errors)")


def bifurcation(f8: dict, variants, title: str) -> go.Figure:
    """Rows = variants, columns = forward/backward; Poincaré points by regime, chaotic bands shaded; λ1 below."""
    rows = len(variants)
    fig = make_subplots(rows=2 * rows, cols=2, shared_xaxes=True, vertical_spacing=0.03, row_heights=[3, 1] * rows)
    seen, flagged = set(), []
    for i, v in enumerate(variants):
        for j, d in enumerate(("forward", "backward")):
            r = f8[v][d]
            row, col = 2 * i + 1, j + 1
            xs, ys, cs = [], [], []
            for s, pts, reg in zip(r["speed"], r["poincare"], r["regime"]):
                xs += [s] * len(pts)
                ys += pts
                cs += [reg] * len(pts)
            xs, ys, cs = np.array(xs), np.array(ys), np.array(cs)
            for reg, colour in REGIME_COLOURS.items():
                sel = cs == reg
                if not sel.any():
                    continue
                fig.add_trace(go.Scattergl(x=xs[sel], y=ys[sel], mode="markers", marker=dict(size=3, color=colour),
                                           name=REGIME_NAMES[reg], legendgroup=reg, showlegend=reg not in seen),
                              row, col)
                seen.add(reg)
            shade_invalid(fig, r, row=row, col=col)
            flagged.append((f"{v.replace('_', ' ')}, {d}", r))
            for lo, hi in _bands(r["speed"], r.get("chaotic", [])):
                fig.add_vrect(x0=lo, x1=hi, fillcolor="#7b3294", opacity=0.15, line_width=0, row=row, col=col)
            lam = np.array([np.nan if v_ is None else v_ for v_ in r.get("lyapunov", [])], float)
            if lam.size:
                fig.add_trace(go.Scatter(x=r["speed"], y=lam, mode="lines", line=dict(color="#7b3294", width=1),
                                         name="λ1 per mesh period", legendgroup="lam",
                                         showlegend="lam" not in seen), row + 1, col)
                seen.add("lam")
                fig.add_hline(y=0, line=dict(color="grey", width=0.5), row=row + 1, col=col)
            fig.update_yaxes(title_text=f"x/(2b): {v.replace('_', ' ')}, {d}", row=row, col=col,
                             title_font=dict(size=10))
            fig.update_yaxes(title_text="λ1", row=row + 1, col=col, title_font=dict(size=10))
    fig.update_xaxes(title_text="ω_m/ω_n", row=2 * rows, col=1)
    fig.update_xaxes(title_text="ω_m/ω_n", row=2 * rows, col=2)
    name_invalid(fig, flagged)
    return fig.update_layout(**{**LAYOUT, "height": 330 * rows + 100}, title=title)


def _bands(speed, chaotic):
    from solver.analysis.bifurcation import chaotic_bands

    return chaotic_bands(speed, chaotic) if len(chaotic) else []


def fig9(f9: dict) -> go.Figure:
    if "tau" not in f9:  # grows without bound / beyond validity: said, not plotted (compute._time_history)
        fig = go.Figure()
        fig.add_annotation(text=f"Ω = {f9['speed']:.4f}: {f9.get('status', '').replace('_', ' ')}: "
                                f"{f9.get('message', '')}: not data", x=0.5, y=0.5, xref="paper", yref="paper",
                           showarrow=False, font=dict(color=INVALID_COLOUR))
        return fig.update_layout(**{**LAYOUT, "height": 200}, xaxis=dict(visible=False), yaxis=dict(visible=False))
    fig = make_subplots(rows=2, cols=2, subplot_titles=("time history (last periods)", "spectrum",
                                                        "phase plane and Poincaré points (Fig. 10)",
                                                        "Lyapunov exponent: running estimate"))
    r = f9
    tau = np.asarray(r["tau"])
    T = 2 * np.pi / r["speed"]
    keep = tau >= tau[-1] - 60 * T
    fig.add_trace(go.Scatter(x=tau[keep] / T, y=np.asarray(r["x"])[keep], line=dict(width=1), name="x/(2b)"), 1, 1)
    # numpy arrays: plotly stores them as base64 binary in the HTML (half the size of JSON text)
    fig.add_trace(go.Scatter(x=np.asarray(r["spectrum_frequency"], float), y=np.asarray(r["spectrum_amplitude"],
                             float), line=dict(width=1), name="|X|"), 1, 2)
    fig.add_trace(go.Scattergl(x=np.asarray(r["x"], float), y=np.asarray(r["dx"], float), mode="lines",
                               line=dict(width=0.5), name="trajectory"), 2, 1)
    fig.add_trace(go.Scattergl(x=r["poincare_x"], y=r["poincare_dx"], mode="markers", marker=dict(size=3,
                               color="#d7191c"), name="Poincaré"), 2, 1)
    h = np.asarray(r["lyapunov_history"])
    fig.add_trace(go.Scatter(x=np.arange(1, h.size + 1), y=h, name="λ1 (per mesh period)"), 2, 2)
    fig.update_xaxes(title_text="τ/T (mesh periods)", row=1, col=1)
    fig.update_xaxes(title_text="frequency / mesh frequency", range=[0, 4], row=1, col=2)
    fig.update_yaxes(type="log", row=1, col=2)
    fig.update_xaxes(title_text="x/(2b)", row=2, col=1)
    fig.update_yaxes(title_text="x'", row=2, col=1)
    fig.update_xaxes(title_text="mesh periods", type="log", row=2, col=2)
    return fig.update_layout(**{**LAYOUT, "height": 700}, title=f"Ω = {r['speed']:.4f}, Table 1 at 100 N m, "
                                                        f"{'Table 4 errors' if r.get('errors') != 'generated' else 'spurdyn generated errors'}")


def montecarlo_figure(mc: dict) -> go.Figure:
    env = mc["envelope"]
    s = mc["speeds"]
    fig = go.Figure()
    fig.add_trace(go.Scatter(x=s, y=env["p95"], line=dict(width=0), showlegend=False))
    fig.add_trace(go.Scatter(x=s, y=env["p5"], fill="tonexty", line=dict(width=0), name="5-95 % over realisations",
                             fillcolor="rgba(215,25,28,0.2)"))
    fig.add_trace(go.Scatter(x=s, y=env["mean"], line=dict(color="#d7191c"), name="mean of max x/(2b)"))
    fig.update_xaxes(title_text="ω_m/ω_n")
    fig.update_yaxes(title_text="max x/(2b) (both directions)")
    return fig.update_layout(**LAYOUT, title=f"{mc['realizations']} error realisations, Table 1 at 470 N m")


def spectrum_figure(sp: dict) -> go.Figure:
    fig = go.Figure()
    styles = {"mesh_harmonics": ("mesh harmonics only (N_e = 1)", dict(width=1.5, color="#2c7bb6")),
              "full_spectrum": (f"full spectrum (N_e = {sp['full_spectrum']['error_period_mesh_cycles']})",
                                dict(width=1.5, color="#d7191c"))}
    runs = []
    for key, (name, line) in styles.items():
        for d, dash in (("forward", "solid"), ("backward", "dot")):
            r = sp[key]["sweeps"][d]
            fig.add_trace(go.Scatter(x=r["speed"], y=r["max"], line=dict(line, dash=dash), name=f"{name}, {d}"))
            runs.append((f"{name}, {d}", r))
    mark_invalid(fig, runs)
    fig.update_xaxes(title_text="ω_m/ω_n")
    fig.update_yaxes(title_text="max x/(2b)")
    return fig.update_layout(**LAYOUT, title=f"Table 1 at 470 N m, generated errors (seed {sp['seed']}): "
                                             "mesh harmonics vs the whole spectrum")


def kb_figure(kb: dict) -> go.Figure:
    fig = go.Figure()
    for d, dash in (("forward", "solid"), ("backward", "dot")):
        r = kb["sweeps"][d]
        fig.add_trace(go.Scatter(x=r["speed"], y=r["max"], line=dict(dash=dash), name=f"max, {d}"))
        fig.add_trace(go.Scatter(x=r["speed"], y=r["min"], line=dict(dash=dash), name=f"min, {d}"))
    mark_invalid(fig, [(d, kb["sweeps"][d]) for d in ("forward", "backward")])
    fig.update_xaxes(title_text="ω_m/ω_n")
    fig.update_yaxes(title_text="x/(2b)")
    return fig.update_layout(**LAYOUT, title="Kahraman-Blankenship pair (Table 2), 340 N m, ζ = 0.01, no errors")


def continuation_figure(c: dict) -> go.Figure:
    fig = go.Figure()
    for key, name, colour in (("sweep_forward", "forward sweep", "#2c7bb6"), ("sweep_backward", "backward sweep",
                                                                                "#fdae61")):
        xs, ys = [], []
        for sp, pts in zip(c[key]["speed"], c[key]["poincare"]):
            xs += [sp] * len(pts)
            ys += pts
        # SVG markers (not WebGL): a WebGL layer would be drawn above the branch lines and hide them
        fig.add_trace(go.Scatter(x=xs, y=ys, mode="markers", marker=dict(size=5, color=colour), name=name))
    if not c.get("start_converged", True):  # an unconverged first orbit: no branch to show as data
        fig.add_annotation(text="the branch's first orbit did not converge: no branch shown", x=0.5, y=0.95,
                           xref="paper", yref="paper", showarrow=False, font=dict(color=INVALID_COLOUR))
        return fig.update_layout(**LAYOUT, title="continuation: not converged")
    sp, x, st = np.array(c["speed"]), np.array(c["x"]), np.array(c["stable"], bool)
    fig.add_trace(go.Scatter(x=np.where(st, sp, np.nan), y=np.where(st, x, np.nan), mode="lines",
                             line=dict(color="black", width=2), name="continued 1T orbit, stable"))
    fig.add_trace(go.Scatter(x=np.where(~st, sp, np.nan), y=np.where(~st, x, np.nan), mode="lines",
                             line=dict(color="#d7191c", width=2, dash="dash"), name="unstable"))
    for f in c["folds"]:
        fig.add_vline(x=f, line=dict(color="grey", width=0.7, dash="dot"))
    fig.update_xaxes(title_text="ω_m/ω_n")
    fig.update_yaxes(title_text="Poincaré x/(2b)")
    return fig.update_layout(**LAYOUT, title="pseudo-arclength continuation through the jumps (470 N m, Table 3 errors)")
