"""The reproduction report: one offline HTML + JSON, every section computed; verdicts follow the numbers."""
import json

import pytest

from reports import verdicts
from solver.cli import main


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    assert main(["reproduce", "--out", str(out), "--quick", "--no-progress"]) == 0
    return out


def test_quick_report_is_standalone_and_complete(quick_report):
    html = (quick_report / "report.html").read_text()
    assert "<script src=" not in html  # plotly is inlined: works offline
    assert "Plotly" in html and html.count("js-plotly-plot") + html.count("plotly-graph-div") >= 8
    data = json.loads((quick_report / "report.json").read_text())
    for key in ("stiffness", "errors", "fig7", "fig8", "fig9", "montecarlo", "spectrum", "kb"):
        assert key in data and "skipped" not in data[key], (key, data[key].get("skipped"))
    for label in ("with_errors", "without_errors"):
        for d in ("forward", "backward"):
            r = data["fig8"][label][d]
            assert len(r["lyapunov"]) == len(r["speed"]) == len(r["regime"]) == len(r["period"])
    assert "Not computed" not in html and "Verdict not formed" not in html


def _f8(share_e, share_0):
    def sweep(share):
        n = 10
        k = int(round(share * n))
        return {"speed": list(range(n)), "period": [0] * k + [1] * (n - k), "chaotic_share": share, "agreement": 1.0}

    return {"with_errors": {"forward": sweep(share_e), "backward": sweep(share_e)},
            "without_errors": {"forward": sweep(share_0), "backward": sweep(share_0)}}


def test_fig8_verdict_follows_the_numbers():
    assert "spurdyn agrees" in verdicts.fig8(_f8(0.3, 0.0))
    assert "does not reproduce" in verdicts.fig8(_f8(0.0, 0.0))
    assert "not in size" in verdicts.fig8(_f8(0.03, 0.02))
    assert "30.0 %" in verdicts.fig8(_f8(0.3, 0.0))


def test_montecarlo_verdict_quotes_measured_ratios():
    mc = {"realizations": 3, "rms_m": [0.018e-3] * 3, "mean_of_maxima": 1.45 * 1.1, "max_of_maxima": 1.71,
          "maxima": [1.5, 1.6, 1.7], "paper": {"rms_mean_m": 0.018e-3, "mean_of_maxima": 1.45, "max_of_maxima": 1.71}}
    text = verdicts.montecarlo(mc)
    assert "+10 %" in text and "+0 %" in text


def test_spectrum_section_compares_the_same_errors_both_ways(quick_report):
    """The reduction's Monte Carlo is the montecarlo section's (same seeds, speeds, excitation); the full spectrum
    runs the hunting cycle (N_e = lcm(28, 43) = 1204) with more lines and its own statistics."""
    data = json.loads((quick_report / "report.json").read_text())
    sp, mc = data["spectrum"], data["montecarlo"]
    mh, fs = sp["mesh_harmonics"], sp["full_spectrum"]
    assert (mh["error_period_mesh_cycles"], fs["error_period_mesh_cycles"]) == (1, 1204) == (1, sp["hunting_cycles"])
    assert fs["harmonics"] > 100 * mh["harmonics"]
    assert mh["maxima"] == mc["maxima"] and mh["mean_of_maxima"] == mc["mean_of_maxima"]
    assert len(fs["maxima"]) == len(mh["maxima"]) and fs["maxima"] != mh["maxima"]
    assert 0.0 < sp["mesh_energy_share"] < 1.0
    text = verdicts.spectrum(sp)
    assert f"{mh['mean_of_maxima']:.2f}" in text and f"{fs['mean_of_maxima']:.2f}" in text and "N_e = 1204" in text


def test_spectrum_verdict_names_the_larger_response():
    def sweeps(peak):
        r = {"speed": [1.0, 1.5], "max": [0.5, peak], "invalid_ranges": []}
        return {"forward": r, "backward": r}

    sp = {"seed": 0, "mesh_energy_share": 0.45, "hunting_cycles": 1204, "paper": {"mean_of_maxima": 1.45,
                                                                                "max_of_maxima": 1.71},
          "mesh_harmonics": {"harmonics": 4, "error_period_mesh_cycles": 1, "sweeps": sweeps(0.8),
                             "maxima": [0.8], "mean_of_maxima": 0.8, "max_of_maxima": 0.8},
          "full_spectrum": {"harmonics": 4096, "error_period_mesh_cycles": 1204, "sweeps": sweeps(1.0),
                            "maxima": [1.0], "mean_of_maxima": 1.0, "max_of_maxima": 1.0}}
    text = verdicts.spectrum(sp)
    assert "0.800 × 2b at Ω = 1.500" in text and "1.000 × 2b" in text and "+25 %" in text
    assert "the reduction underestimates it" in text
    sp["full_spectrum"]["sweeps"] = sweeps(0.8)
    assert "do not raise" in verdicts.spectrum(sp)
