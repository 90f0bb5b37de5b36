"""The operating map in the dashboard, on a Session without a browser: the grid read from the tab (bad values
refused naming the field), the job run for real in this process (dashboard.map_jobs, as the map lane runs it),
the heat map of each quantity and direction with the hysteresis outline, and the cell picker moving the sliders."""
import html
import json
import re
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dashboard.case_library import CaseLibrary
from dashboard.figures_map import QUANTITIES, map_heatmap
from dashboard.map_jobs import MapRequest, operating_map_job
from dashboard.session import Lanes, Session
from fake_gui import FakeClient, FakeGears, FakeGui, FakeLane
from solver.analysis.operating_map import REGIMES
from solver.case_io import load_case

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import bench_load as bl  # noqa: E402
import viser_client as vc  # noqa: E402


@pytest.fixture
def session():
    gui, lanes = FakeGui(), {}

    def lanes_factory(on_point, on_sweep):
        lanes["point"], lanes["sweep"] = FakeLane(on_point), FakeLane(on_sweep)
        return Lanes(lanes["point"], lanes["sweep"])

    def map_lane(on_event):
        lanes["map"] = FakeLane(on_event)
        return lanes["map"]

    s = Session(gui=gui, scene=None, atomic=None, library=CaseLibrary(), preset="cnh-28-43", speed=1.0,
                lanes_factory=lanes_factory, gears=FakeGears(), mc_lane_factory=lambda on_event: FakeLane(on_event),
                map_lane_factory=map_lane)
    assert s.inbox.wait_idle()
    yield s, lanes
    s.close()


def text(h) -> str:
    return html.unescape(re.sub(r"\\(.)", r"\1", h.content))


def small_grid(s):
    p = s.map_panel
    p.torque_from.value, p.torque_to.value, p.torques.value, p.speeds.value = 200.0, 470.0, 3, 12


def test_the_map_is_computed_drawn_and_a_cell_moves_the_sliders(session):
    s, lanes = session
    small_grid(s)
    s.map_panel.run.user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    gen, fn, req = lanes["map"].jobs[-1]
    assert fn == "dashboard.map_jobs:operating_map_job"
    assert req.torques_Nm == (200.0, 335.0, 470.0) and req.points == 12
    assert (req.start, req.stop) == (s.settings.sweep_start, s.settings.sweep_stop)
    omap = operating_map_job(req)
    lanes["map"].answer(gen, omap, seconds=1.0, cached=False)
    assert s.inbox.wait_idle()
    fig = s.map_panel.plot.figure.to_dict()
    heat = fig["data"][0]
    assert heat["type"] == "heatmap" and len(heat["z"]) == 3 and len(heat["z"][0]) == 12
    assert heat["z"] == [[None if not np.isfinite(v) else pytest.approx(v, rel=1e-6) for v in row]
                         for row in omap.dte_um[:, 0].tolist()]
    assert "done in" in text(s.map_panel.status)
    assert omap.hysteresis.any()  # the jump of this pair: forward and backward differ somewhere on the grid
    outline = [t for t in fig["data"] if t["type"] == "contour"]
    assert outline and outline[0]["z"] == omap.hysteresis.astype(float).tolist()
    assert outline[0]["contours"]["coloring"] == "none"  # one colour: the line colour
    s.map_panel.quantity.user_sets("contact regime", FakeClient())
    s.map_panel.direction.user_sets("backward", FakeClient())
    assert s.inbox.wait_idle()
    heat = s.map_panel.plot.figure.to_dict()["data"][0]
    assert heat["colorbar"]["ticktext"] == [r.replace("_", " ") for r in REGIMES]
    assert heat["z"] == omap.regime[:, 1].astype(float).tolist()
    # a cell: its torque and speed on the sliders, and solved
    n = len(lanes["point"].jobs)
    s.map_panel.cell_torque.value, s.map_panel.cell_speed.value = 335.0, 1.25
    s.map_panel.goto.user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    assert s.controls.value("torque_Nm") == 335.0 and s.controls.value("speed") == pytest.approx(1.25)
    assert len(lanes["point"].jobs) > n
    assert lanes["point"].jobs[-1][2].spec.torque_Nm == 335.0
    # a cell above the torque slider's track (1000 N m): the track widens, the value is kept
    s.map_panel.cell_torque.value = 1500.0
    s.map_panel.goto.user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    assert s.controls.value("torque_Nm") == 1500.0 and s.controls.widgets["torque_Nm"].max >= 1500.0
    assert lanes["point"].jobs[-1][2].spec.torque_Nm == 1500.0


@pytest.mark.parametrize("field,value,says", [("torque_to", 100.0, "Map torque to (N m)"),
                                              ("torques", 1, "Map torques"), ("speeds", 500, "Map speeds")])
def test_a_bad_grid_is_refused_naming_the_field(session, field, value, says):
    s, lanes = session
    small_grid(s)
    setattr(getattr(s.map_panel, field), "value", value)
    s.map_panel.run.user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    assert "map" not in lanes
    assert "refused" in text(s.map_panel.status) and says in text(s.map_panel.status)


def test_every_quantity_draws_and_unbounded_cells_are_not_data():
    case = load_case("cnh-28-43")
    omap = operating_map_job(MapRequest(case, (50.0, 470.0), 0.8, 1.2, 8))
    for quantity in QUANTITIES:
        for direction in ("forward", "backward"):
            fig = map_heatmap(omap, quantity, direction).to_dict()
            json.dumps(fig, allow_nan=False)  # NaN never reaches the page as a number
            assert fig["data"][0]["type"] == "heatmap"
    # an unbounded cell: blank in a numeric view, marked as not data
    omap.regime[0, 0, 0] = REGIMES.index("unbounded")
    omap.max_x[0, 0, 0] = np.nan
    fig = map_heatmap(omap, "max x̄ (× 2b)", "forward").to_dict()
    assert fig["data"][0]["z"][0][0] is None
    marks = [t for t in fig["data"] if t.get("name") == "unbounded (not data)"]
    assert marks and marks[0]["x"] == [0.8] and marks[0]["y"] == [50.0]
    assert "mesh harmonics" in fig["layout"]["title"]["text"]  # the paper table excites with its 4 harmonics


def test_beyond_validity_cells_and_no_period_are_not_numbers():
    """A bounded response beyond the model's validity is blank and marked △ in the numeric views and marked in the
    regime view (keeping its contact regime); a cell without a period is blank in the period view; the title says
    what excited the map; the status line counts the cells that are not data per direction."""
    from dashboard.figures_map import not_data_summary

    case = load_case("cnh-28-43")
    omap = operating_map_job(MapRequest(case, (300.0, 470.0), 0.8, 1.2, 8))
    omap.status[1, 1, 2] = "beyond_validity"
    omap.regime[0, 0, 3] = REGIMES.index("unbounded")
    omap.period[0, 0, 5] = 0
    for quantity in ("DTE peak (µm)", "dynamic factor K_v", "contact regime"):
        fig = map_heatmap(omap, quantity, "backward").to_dict()
        cell = fig["data"][0]["z"][1][2]
        assert (cell is None) == (quantity != "contact regime")
        marks = [t for t in fig["data"] if t.get("name") == "beyond validity (not data)"]
        assert marks and marks[0]["x"] == [float(omap.speeds[2])] and marks[0]["y"] == [470.0]
    kv = map_heatmap(omap, "dynamic factor K_v", "forward").to_dict()["data"][0]
    assert "zmax" not in kv and kv["colorbar"]["title"]["text"] == "K_v"  # no outlier: the full scale
    omap.k_v[0, 0, 1] = 1000.0  # one cell far above the rest (a light torque's tiny static force)
    kv = map_heatmap(omap, "dynamic factor K_v", "forward").to_dict()["data"][0]
    assert kv["zmax"] < 10.0 and "top ≥" in kv["colorbar"]["title"]["text"] and kv["z"][0][1] == 1000.0
    period = map_heatmap(omap, "period (mesh periods)", "forward").to_dict()["data"][0]["z"]
    assert period[0][5] is None and period[0][4] is not None
    assert not_data_summary(omap) == "unbounded cells: forward 1, backward 0; beyond validity cells: forward 0, backward 1"
    full = operating_map_job(MapRequest(case.replace(error_source="generated", seed=0), (470.0,) * 2, 1.0, 1.1, 8))
    assert "(whole error spectrum)" in map_heatmap(full, "max x̄ (× 2b)", "forward").to_dict()["layout"]["title"]["text"]
    off = operating_map_job(MapRequest(case.replace(errors_enabled=False), (470.0,) * 2, 1.0, 1.1, 8))
    assert "(no errors)" in map_heatmap(off, "max x̄ (× 2b)", "forward").to_dict()["layout"]["title"]["text"]


@pytest.mark.slow  # 17 s with a real server: the default suite is near its 10 minutes (9 min 18 s at 53cfbcd)
def test_private_mode_map_over_the_wire():
    """A private sandbox's Compute map runs in the fair queue's heavy lane (a real server, a raw client)."""
    server = bl.Server("--mode", "private", "--no-animation")
    loop = vc.Loop()
    try:
        c = loop.run(vc.RawClient(server.url).connect())
        loop.run(c.replay_done.wait(), timeout=60)
        bl.wait_first_plot(loop, [c])
        loop.run(c.set_value(c.find("Map torques").uuid, 3))
        loop.run(c.set_value(c.find("Map speeds").uuid, 12))
        time.sleep(0.5)  # both values applied before the click
        n = loop.call(lambda: len(c.plot_updates))
        loop.run(c.click(c.find("Compute map").uuid))
        assert loop.wait(lambda: any(t.startswith("Operating map, forward") for _, _, t in c.plot_updates[n:]), 120)
        assert not server.log_errors()
    finally:
        loop.close()
        server.stop()
