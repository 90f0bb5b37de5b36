"""The reproduction report shows a result the model cannot stand behind as such, never as data: a diverging sweep's
speeds are null in the JSON, named in plain words in the verdicts and the figures, shaded as a gap; a time
history that grows without bound and an unconverged continuation are said, not plotted."""
import json

import numpy as np
import pytest

from reports import compute, figures, verdicts
from solver.case_io import load_case
from solver.sweep import sweep


@pytest.fixture(scope="module")
def unmodified():
    """The unmodified pair through its parametric instability near Ω = 0.9 (forward: it diverges; backward: not)."""
    m = load_case("cnh-28-43-unmodified").to_model()
    sp = np.linspace(0.5, 1.2, 36)
    return {d: compute._sweep_dict(sweep(m, sp, d)) for d in ("forward", "backward")}


def test_flagged_speeds_are_not_data_in_the_json(unmodified):
    fw = unmodified["forward"]
    bad = [i for i, st in enumerate(fw["status"]) if st not in compute.DATA_STATUS]
    assert bad, fw["status"]
    assert all(fw["max"][i] is None and fw["min"][i] is None and fw["poincare"][i] == [] for i in bad)
    assert all(fw["regime"][i] in ("unbounded", "beyond_validity") for i in bad)
    rng = [r for r in fw["invalid_ranges"] if r["kind"] == "unbounded"]
    assert rng and 0.84 < rng[0]["from"] < 1.1 and "grows without bound" in rng[0]["text"]
    json.dumps(fw, allow_nan=False)  # strict JSON: null, not NaN
    # every number left is bounded (the diverging branch climbed to 26 × 2b before)
    assert max(abs(v) for v in fw["max"] + fw["min"] if v is not None) < 3.0


def test_verdicts_and_figures_name_the_range(unmodified):
    f7 = {"with_errors": unmodified, "without_errors": unmodified}
    text = verdicts.fig7(f7)
    assert "Not data, left out of every number and figure here" in text and "grows without bound" in text
    fig = figures.fig7(f7)
    notes = " ".join(a.text for a in fig.layout.annotations)
    assert "grows without bound (parametric instability of the mesh stiffness)" in notes
    assert any(s.type == "rect" and s.fillcolor == figures.INVALID_COLOUR for s in fig.layout.shapes)
    ys = [v for t in fig.data for v in t.y if v is not None and np.isfinite(v)]
    assert max(abs(v) for v in ys) < 3.0
    kb = verdicts.kb({"sweeps": unmodified}, {})
    assert "Not data" in kb and "grows without bound" in kb
    bif = figures.bifurcation({"with_errors": unmodified}, ["with_errors"], "test")
    assert "grows without bound" in " ".join(a.text for a in bif.layout.annotations)


def test_a_time_history_that_grows_without_bound_is_said_not_plotted():
    r = {"speed": 0.9, "status": "unbounded", "message": "the response grows without bound", "period": None}
    text = verdicts.fig9({"table4@0.9000": r})
    assert "unbounded" in text and "not data" in text
    fig = figures.fig9(r)
    assert not fig.data and "not data" in fig.layout.annotations[0].text


def test_an_unconverged_continuation_is_said_not_drawn():
    c = {"window": [0.8, 0.9], "start_converged": False, "stop_reason": "first point did not converge",
         "sweep_forward": {"speed": [0.8], "poincare": [[0.5]]}, "sweep_backward": {"speed": [0.8], "poincare": [[0.5]]}}
    assert "did not converge" in verdicts.continuation(c, 0.01)
    fig = figures.continuation_figure(c)
    assert all("continued" not in (t.name or "") for t in fig.data)
