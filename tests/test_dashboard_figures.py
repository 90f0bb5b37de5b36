"""Dashboard figures from real solver output: small payloads, float32, downsampled, the right content."""
import base64
import json

import numpy as np
import pytest

from dashboard import figures as F
from dashboard.jobs import PointRequest, SweepRequest, point, sweep


@pytest.fixture(scope="module")
def case():
    from solver.case_io import load_case

    return load_case("cnh-28-43-low-torque")


@pytest.fixture(scope="module")
def result(case):
    return point(PointRequest(case, 1.3))


@pytest.fixture(scope="module")
def bundle(case):
    return sweep(SweepRequest(case, 0.6, 2.0, 24, "both", True), None)


def _arrays(fig_json: dict):
    """Decoded numeric arrays of every trace (plotly 7 sends numpy arrays as base64 'bdata' with a dtype)."""
    out = []
    for tr in fig_json["data"]:
        for axis in ("x", "y"):
            v = tr.get(axis)
            if isinstance(v, dict) and "bdata" in v:
                out.append((v["dtype"], np.frombuffer(base64.b64decode(v["bdata"]), dtype=v["dtype"])))
    return out


@pytest.mark.parametrize("builder", ["time", "time_all", "phase", "spectrum"])
def test_point_figures_are_small_float32_and_downsampled(result, builder):
    resp = result.response
    fig = {"time": lambda: F.time_history(resp),
           "time_all": lambda: F.time_history(resp, show_error=True, show_contact=True, cycles_shown=1e9),
           "phase": lambda: F.phase_portrait(resp), "spectrum": lambda: F.spectrum(resp)}[builder]()
    js = json.loads(fig.to_json())
    assert "template" not in js["layout"]  # no plotly.py template (its default adds ~6.5 kB to every update)
    arrays = _arrays(js)
    assert arrays, "no binary arrays: data went out as text"
    for dtype, arr in arrays:
        assert dtype == "f4" and len(arr) <= F.MAX_MARKERS
    assert F.payload_bytes(fig) < 40_000  # a 2k-point f8 figure with the default template is ~40 kB


def test_time_history_shows_the_response_and_the_band(result):
    resp = result.response
    fig = F.time_history(resp, show_error=True, show_contact=True)
    names = [t["name"] for t in fig.data]
    assert names[0].startswith("z̄") and any("error" in n for n in names) and any("contact" in n for n in names)
    x = np.asarray(fig.data[0]["y"], float)
    assert len(x) <= F.MAX_LINE_POINTS
    # min/max decimation keeps the extremes of the shown window
    t = F.mesh_cycles(resp)
    shown = np.asarray(resp.z)[t >= t[-1] - 30.0]
    assert x.max() == pytest.approx(shown.max(), rel=1e-6) and x.min() == pytest.approx(shown.min(), rel=1e-6)
    bands = [s for s in fig.layout["shapes"] if s["type"] == "rect"]
    assert bands and bands[0]["y0"] == -0.5 and bands[0]["y1"] == 0.5
    fig.to_plotly()  # valid plotly (every property checked by plotly.py)


def test_phase_portrait_marks_poincare_points_and_period(result):
    resp = result.response
    fig = F.phase_portrait(resp)
    n = len(fig.data[1]["x"])
    assert n == min(np.isfinite(resp.poincare_x).sum(), F.MAX_MARKERS)
    fig.to_plotly()
    assert F.period_text(resp) in fig.layout["title"]["text"]  # in the title, not in a box over the orbit


def test_spectrum_is_log_and_in_mesh_orders(result):
    fig = F.spectrum(result.response)
    assert fig.layout["yaxis"]["type"] == "log"
    fig.to_plotly()
    f = np.asarray(fig.data[0]["x"], float)
    assert f.min() > 0 and f.max() <= 4.0 + 1e-6
    a = np.asarray(fig.data[0]["y"], float)
    p = result.response.period
    assert p, "the low-torque case at Ω = 1.3 is periodic"
    peak = f[np.argmax(a)] * p  # a periodic response has lines at multiples of f_mesh / period
    assert abs(peak - round(peak)) < 0.05
    assert len(f) <= F.MAX_LINE_POINTS


def test_sweep_figures(bundle):
    runs = bundle.runs
    labels = [r[0] for r in runs]
    assert labels == ["forward", "backward", "forward, no errors", "backward, no errors"]
    af = F.amplitude_frequency(runs, current_speed=1.3)
    assert len(af.data) == 8  # max and min for each run
    colours = {tr["line"]["color"] for tr in af.data}
    assert colours == {F.FORWARD, F.BACKWARD}
    assert any(s.get("x0") == pytest.approx(1.3) for s in af.layout["shapes"])  # the speed marker
    bif = F.bifurcation(runs, current_speed=1.3)
    assert sum(len(t["x"]) for t in bif.data) <= F.MAX_MARKERS
    # coloured by regime (Kahraman & Singh), the direction as the marker shape
    from solver.analysis.regimes import classify_sweep

    for trace in bif.data:
        direction, regime_name = trace["name"].split(": ")
        regime = next(k for k, (name, _) in F.REGIME_STYLE.items() if name == regime_name)
        assert trace["marker"]["color"] == F.REGIME_STYLE[regime][1]
        assert trace["marker"]["symbol"] == F.DIRECTION_SYMBOL[direction]
        res = dict((r[0], r[1]) for r in runs)[direction]
        labels = dict(zip(np.asarray(res.speed, np.float32), classify_sweep(res.contact_fraction)))
        assert all(labels[x] == regime for x in np.asarray(trace["x"], np.float32))
    af.to_plotly(), bif.to_plotly()
    assert F.payload_bytes(af) < 40_000 and F.payload_bytes(bif) < 60_000


def test_notable_speeds_come_from_the_sweep(bundle):
    items = F.notable_speeds(bundle.runs)
    res = bundle.runs[0][1]
    assert items[0][1] == pytest.approx(float(res.speed[int(np.nanargmax(res.max))]))
    for label, s in items:
        assert 0.6 - 1e-9 <= s <= 2.0 + 1e-9


def test_minmax_downsample_keeps_peaks():
    x = np.arange(100_000)
    y = np.sin(x / 50.0)
    y[12345] = 9.0
    xs, ys = F.minmax_downsample(x, y, 1000)
    assert len(xs) <= 1000 and ys.max() == 9.0 and np.all(np.diff(xs) > 0)


def test_bifurcation_budget_goes_to_the_speeds_without_a_period():
    from types import SimpleNamespace

    n, m = 50, 64
    poincare = np.full((n, m), np.nan)
    period = np.ones(n, int)
    poincare[:, :1] = 0.6
    period[20:25] = 0  # five chaotic speeds with 64 samples each
    poincare[20:25] = np.random.default_rng(1).uniform(0.0, 1.0, (5, m))
    res = SimpleNamespace(poincare=poincare, period=period, speed=np.linspace(1, 2, n), direction="forward")
    xs, ys, rows = F._bifurcation_points(res, budget=400)
    assert len(xs) == 45 + 5 * 64 and np.all(res.speed[rows] == xs)  # one point per periodic speed, all 64 of each chaotic one
    xs, ys, rows = F._bifurcation_points(res, budget=100)
    assert len(xs) == 45 + 5 * 11  # the rest of the budget shared by the chaotic speeds
