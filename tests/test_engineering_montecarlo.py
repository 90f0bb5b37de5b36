"""In-process Monte Carlo per speed (solver/analysis/mc_speed.py): same numbers as the batch one, progress, cancel."""
import numpy as np
import pytest

from solver.analysis.mc_speed import run, statistics
from solver.cancel import Cancelled
from solver.manufacturing.montecarlo import monte_carlo

from test_errors_montecarlo import BASE, make_errors

SPEEDS = np.linspace(0.6, 1.6, 8)


def test_same_numbers_as_the_batch_monte_carlo_and_progress():
    calls = []
    mine = run(BASE, make_errors, realizations=3, seed=5, speeds=SPEEDS, progress=lambda d, t: calls.append((d, t)),
               chunk=3)
    ref = monte_carlo(BASE, make_errors, realizations=3, seed=5, speeds=SPEEDS, workers=1, full_spectrum=False)
    for name in ("max_x", "min_x", "free_fraction", "backside_fraction", "period", "rms_m", "harmonics", "seeds"):
        assert np.array_equal(getattr(mine, name), getattr(ref, name)), name
    # the batch default is the full spectrum; the lane gives the same numbers when asked for it
    full = run(BASE, make_errors, realizations=1, seed=5, speeds=SPEEDS, full_spectrum=True)
    batch = monte_carlo(BASE, make_errors, realizations=1, seed=5, speeds=SPEEDS, workers=1)
    assert batch.meta["full_spectrum"] and np.array_equal(full.max_x, batch.max_x)
    assert not np.array_equal(full.max_x, ref.max_x[:1])
    total = 3 * 2 * SPEEDS.size
    assert calls[-1] == (total, total) and all(t == total for _, t in calls)
    assert all(a[0] <= b[0] for a, b in zip(calls[:-1], calls[1:]))


def test_statistics_are_the_percentiles_of_the_realisations():
    r = run(BASE, make_errors, realizations=4, seed=0, speeds=SPEEDS)
    st = statistics(r, "forward", bins=5)
    mx = r.max_x[:, 0]
    assert np.allclose(st.median, np.median(mx, axis=0))
    assert np.allclose(st.p5, np.percentile(mx, 5, axis=0)) and np.allclose(st.p95, np.percentile(mx, 95, axis=0))
    assert np.allclose(st.p_contact_loss, (r.free_fraction[:, 0] > 0).mean(axis=0))
    assert np.allclose(st.p_backside_impact, (r.backside_fraction[:, 0] > 0).mean(axis=0))
    assert st.histogram_counts.sum() == 4 and np.array_equal(st.maxima, r.max_x.max(axis=(1, 2)))
    env = statistics(r)
    assert env.direction == "envelope" and np.all(env.median >= st.median - 1e-15)


def test_cancel_between_and_inside_sweeps():
    with pytest.raises(Cancelled):
        run(BASE, make_errors, realizations=2, speeds=SPEEDS, should_stop=lambda: True)
    state = {"n": 0}

    def stop_later():  # lets the first chunks through, then stops inside a sweep
        state["n"] += 1
        return state["n"] > 3

    with pytest.raises(Cancelled):
        run(BASE, make_errors, realizations=2, speeds=SPEEDS, should_stop=stop_later, chunk=2)
