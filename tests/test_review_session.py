"""The design review on a Session without a browser: gear form edits validated by the loader, TOML upload (good,
bad, hostile), the engineer's readout (K_v, ISO method B), units, baseline ghost, key numbers, variants, report.

The point results are real (dashboard.review_jobs.point run in this process), answered through fake lanes.
"""
import html
import re

import numpy as np
import pytest

from dashboard.case_library import CaseLibrary
from dashboard.gear_data import UPLOAD_MAX_BYTES
from dashboard.jobs import PointRequest
from dashboard.review_jobs import point as review_point
from dashboard.session import Lanes, Session
from fake_gui import FakeClient, FakeGears, FakeGui, FakeLane
from solver.case_io import load_case

PRESET = "cnh-28-43"


@pytest.fixture
def session():
    made = []
    gui, gears, lanes = FakeGui(), FakeGears(), {}

    def lanes_factory(on_point, on_sweep):
        lanes["point"], lanes["sweep"] = FakeLane(on_point), FakeLane(on_sweep)
        return Lanes(lanes["point"], lanes["sweep"])

    s = Session(gui=gui, scene=None, atomic=None, library=CaseLibrary(), preset=PRESET, speed=1.0,
                lanes_factory=lanes_factory, gears=gears, mc_lane_factory=lambda on_event: FakeLane(on_event))
    made.append(s)
    assert s.inbox.wait_idle()
    yield s, gui, lanes["point"], gears
    s.close()


def answer_latest(s, lane) -> None:
    gen, fn, req = lane.jobs[-1]
    assert fn == "dashboard.review_jobs:point"
    lane.answer(gen, review_point(req))
    assert s.inbox.wait_idle(30)


def text(h) -> str:
    return html.unescape(re.sub(r"\\(.)", r"\1", h.content))


def field(s, key):
    return s.gear_form.widgets[key]


def test_a_gear_field_edit_solves_the_new_pair_and_the_3d_gears_follow(session):
    s, gui, pl, gears = session
    n = len(pl.jobs)
    field(s, "pinion.relief.tip_magnitude_m").user_sets(5.0, FakeClient())
    assert s.inbox.wait_idle()
    assert len(pl.jobs) == n + 1
    case = pl.jobs[-1][2].spec
    assert case.pair.pinion.relief.tip_magnitude_m == pytest.approx(5e-6)
    assert gears.pairs[-1] != case.pair  # the teeth are drawn without relief: no new meshes for it
    field(s, "pinion.face_width_m").user_sets(18.0, FakeClient())
    assert s.inbox.wait_idle()
    case = pl.jobs[-1][2].spec
    assert case.pair.pinion.face_width_m == pytest.approx(0.018) and gears.pairs[-1] != case.pair
    answer_latest(s, pl)  # the meshes follow the drawn answer (the plots do not wait behind them)
    assert gears.pairs[-1] == case.pair
    assert "ε_α = 1.286" in text(s.gear_form.checks)


def test_a_refused_edit_names_the_field_marks_it_and_changes_nothing(session):
    s, gui, pl, gears = session
    n, pairs = len(pl.jobs), len(gears.pairs)
    field(s, "pinion.teeth").user_sets(40, FakeClient())
    assert s.inbox.wait_idle()
    assert len(pl.jobs) == n and len(gears.pairs) == pairs  # the last accepted pair stays
    assert "pinion.tip_diameter_m must exceed the base diameter" in text(s.gear_form.checks)
    uuid = field(s, "pinion.tip_diameter_m")._impl.uuid
    assert uuid in s.marks.marked and "tip_diameter_m" in s.marks.marked[uuid]
    # the draft is fixed by a second field: then it is solved
    field(s, "pinion.tip_diameter_m").user_sets(130.0, FakeClient())
    field(s, "pinion.root_diameter_m").user_sets(115.0, FakeClient())
    assert s.inbox.wait_idle()


def test_uploaded_toml_replaces_the_pair_and_a_bad_one_changes_nothing(session):
    s, gui, pl, gears = session
    other = load_case("kb-50-50-linear")
    s.gear_form.on_upload("kb.toml", other.to_toml().encode(), FakeClient())
    assert s.inbox.wait_idle()
    assert pl.jobs[-1][2].spec.pair == other.pair and gears.pairs[-1] == other.pair
    assert s.gear_form.widgets["pinion.teeth"].value == 50
    n = len(pl.jobs)
    bad = other.to_toml().replace("module_m = 0.003", "module_m = 3.0")
    hostile = [("bad.toml", bad.encode()), ("x.toml", b"\xff\xfe not utf-8"), ("big.toml", b"#" * (UPLOAD_MAX_BYTES + 1)),
               ("../../etc/passwd.toml", b"[pair\n"), ("deep.toml", b"a = " + b"[" * 5000)]
    for name, content in hostile:
        s.gear_form.on_upload(name, content, FakeClient())
        assert s.inbox.wait_idle()
        assert len(pl.jobs) == n and s.state.base_case.pair == other.pair
    s.gear_form.on_upload("bad.toml", bad.encode(), FakeClient())
    assert s.inbox.wait_idle()
    assert "module_m must be <= 0.1 m" in text(s.gear_form.checks)


def test_point_readout_names_kv_and_iso_method_b_and_units_convert(session):
    s, gui, pl, gears = session
    answer_latest(s, pl)
    lines = text(s.review_panel.readout)
    assert "K_v = " in lines and "ISO 6336-1:2006 method B, grade 5" in lines and "valid for ε_γ > 1" in lines
    assert "n₁ = 9036 rpm" in lines and "f_mesh = 4217 Hz" in lines
    fig = s.review_panel.stiffness.figure
    assert any(tr.get("name") == "STE" for tr in fig.data)
    s.review_panel.units.user_sets(True, FakeClient())
    assert s.inbox.wait_idle()
    assert "µm" in s.plots.time.figure.layout["yaxis"]["title"]["text"]


def test_baseline_ghost_key_numbers_and_report(session):
    s, gui, pl, gears = session
    answer_latest(s, pl)
    s.review_panel.variant_name.user_sets("Table 1 relief <b>", FakeClient())
    s.review_panel.pin.user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    field(s, "pinion.relief.tip_magnitude_m").user_sets(5.0, FakeClient())
    assert s.inbox.wait_idle()
    answer_latest(s, pl)
    names = [tr.get("name") for tr in s.plots.time.figure.data if tr.get("showlegend", True)]
    assert names[:2] == ["baseline: Table 1 relief ‹b›", "now: cnh-28-43, tip relief 5/18 µm, 470 N m (edited in "
                                                             "the browser)"]  # no tag of the user's
    table = text(s.review_panel.key_numbers)
    assert "k_pp (N/µm)" in table and "%" in table and "&lt;b&gt;" not in table  # unescaped once: plain text
    assert "<b>" not in s.review_panel.key_numbers.content.replace("<b>updating", "")
    # a second variant
    s.review_panel.pin.user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    assert len(s.review.variants.names()) == 2
    client = FakeClient()
    s.review_panel.notes.user_sets("<script>alert(1)</script> relief ok", client)
    s.review_panel.report.user_clicks(client)
    assert s.inbox.wait_idle()
    from dashboard.export_gate import GATE

    assert GATE.wait_idle(60) if hasattr(GATE, "wait_idle") else True
    import time

    for _ in range(600):
        if client.downloads:
            break
        time.sleep(0.1)
    name, content = client.downloads[-1]
    page = content.decode()
    assert name.endswith("-review.html") and "<h2>Inputs</h2>" in page and "pinion.relief.tip_magnitude_m" in page
    assert "<script>alert(1)</script>" not in page and "&lt;script&gt;alert(1)&lt;/script&gt;" in page


def test_monte_carlo_runs_on_its_own_lane_with_progress_and_is_drawn(session):
    from dashboard.review_jobs import monte_carlo
    from dashboard.worker import Event

    s, gui, pl, gears = session
    answer_latest(s, pl)
    s.review_panel.mc_n.user_sets(4, FakeClient())
    s.review_panel.mc_points.user_sets(12, FakeClient())
    s.review_panel.mc_run.user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    lane = s.review._mc_lane
    (gen, fn, req), = lane.jobs
    assert fn == "dashboard.review_jobs:monte_carlo" and req.realizations == 4 and req.points == 12
    assert not pl.jobs[-1][1].endswith("monte_carlo")  # the point and sweep lanes are not used for it
    ticks = []

    class Ctx:
        def progress(self, done, total):
            ticks.append((done, total))
            lane.on_event(Event("progress", gen=gen, done=done, total=total))

        def should_stop(self):
            return False

    stats = monte_carlo(req, Ctx())
    assert ticks[-1] == (4 * 2 * 12, 4 * 2 * 12)
    lane.answer(gen, stats, seconds=0.5)
    assert s.inbox.wait_idle()
    assert "Monte Carlo: done" in text(s.review_panel.mc_status)
    fig = s.review_panel.mc.figure
    assert {tr["name"] for tr in fig.data} >= {"median", "5–95 %", "P(contact loss)"}
    hist = s.review_panel.mc_maxima.figure.to_dict()  # the distribution of the maxima: one count per realisation
    bars = hist["data"][0]
    assert bars["type"] == "bar" and float(np.sum(bars["y"])) == np.isfinite(stats.maxima).sum() == 4
    assert "4 of 4 realisations" in hist["layout"]["title"]["text"]
    s.review_panel.mc_cancel.user_clicks(FakeClient())
    assert s.inbox.wait_idle()
    assert lane.cancels == 1 and "cancelled" in text(s.review_panel.mc_status)


def test_monte_carlo_job_stops_when_asked():
    from dashboard.review_jobs import MonteCarloRequest, monte_carlo
    from solver.cancel import Cancelled

    class Ctx:
        n = 0

        def progress(self, done, total):
            pass

        def should_stop(self):
            self.n += 1
            return self.n > 3

    with pytest.raises(Cancelled):
        monte_carlo(MonteCarloRequest(load_case(PRESET), 50, 0, 0.5, 2.5, 40), Ctx())
