"""Monte Carlo over error realisations: statistics, and bit-identical results with 1 and 2 workers and on Dask."""
import numpy as np
import pytest

from solver.manufacturing.generate import generate_errors
from solver.manufacturing.montecarlo import monte_carlo
from solver.model import Model
from solver.validation import InputError

from test_errors_pair import TOL, table1_pair

# A base model with the size of Table 1's numbers (stiffness variation, ζ = 0.01, backside phase); the Monte Carlo
# replaces its error by each realisation's.
BASE = Model(damping_ratio=0.01, load=0.1, stiffness=((0.1, 0.0), (0.02, 0.3)), backside_phase=1.5942)
SPEEDS = np.linspace(0.6, 1.6, 12)


def make_errors(seed):
    return generate_errors(table1_pair(), TOL, seed)


def run(**kw):
    return monte_carlo(BASE, make_errors, realizations=3, seed=5, speeds=SPEEDS, **kw)


def _same(a, b):
    for name in ("max_x", "min_x", "free_fraction", "backside_fraction", "period", "rms_m", "harmonics", "seeds"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_statistics_are_consistent():
    r = run(workers=1)
    assert r.max_x.shape == (3, 2, 12) and list(r.seeds) == [5, 6, 7]
    assert np.array_equal(r.maxima, r.max_x.max(axis=(1, 2)))
    assert r.mean_of_maxima == pytest.approx(r.maxima.mean()) and r.max_of_maxima == r.maxima.max()
    env = r.bands()
    assert np.all(env["p5"] <= env["p50"]) and np.all(env["p50"] <= env["p95"])
    assert np.all((0 <= env["p_contact_loss"]) & (env["p_contact_loss"] <= 1))
    fwd = r.bands("forward")
    assert np.allclose(fwd["mean"], r.max_x[:, 0].mean(axis=0))
    # realisation i is exactly the error set of seed 5 + i
    assert r.harmonics[1].tolist() == [list(h) for h in make_errors(6).harmonics]
    d = r.to_dict()
    assert {"mean_of_maxima", "max_of_maxima", "maxima", "per_speed"} <= set(d)
    assert set(d["per_speed"]) == {"forward", "backward", "envelope"}
    # errors raise the response above the error-free one somewhere in the range (they add forcing)
    ref = monte_carlo(BASE, lambda s: _zero(make_errors(s)), realizations=1, speeds=SPEEDS, workers=1)
    assert r.maxima.min() > ref.maxima[0]


class _zero:
    def __init__(self, es):
        self.es = es
        self.rms_m, self.options = 0.0, es.options
        self.harmonics = tuple((0.0, 0.0) for _ in es.harmonics)

    def model_error(self, full_spectrum=False):
        return (), 1


def test_same_result_with_one_and_two_workers():
    _same(run(workers=1), run(workers=2, pool_startup_s=0.0))  # 0: use the pool even for this small job
    _same(run(workers=1), run(workers=2))  # small: finished in-process after timing two sweeps


def test_same_result_on_a_local_dask_cluster():
    """A real scheduler and two worker processes on loopback (about 2 s: not marked slow)."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster:
        _same(run(workers=1), run(scheduler=cluster.scheduler_address))


@pytest.mark.parametrize("kw, field", [(dict(realizations=0), "realizations"), (dict(speeds=[]), "speeds"),
                                       (dict(directions=("sideways",)), "direction")])
def test_bad_input(kw, field):
    args = dict(realizations=2, speeds=SPEEDS, workers=1)
    args.update(kw)
    with pytest.raises(InputError, match=f"^{field}"):
        monte_carlo(BASE, make_errors, **args)


def test_full_spectrum_realisations():
    """--full-spectrum: each realisation excites with every line of its hunting cycle (20/20 teeth: 20 cycles)."""
    from solver.manufacturing.generate import generate_errors_on_path
    from solver.manufacturing.montecarlo import realisation_models
    from solver.gears.relief import Relief

    from test_errors_core import standard_path

    path = standard_path(20, 20)

    def make(seed):
        return generate_errors_on_path(path, (Relief(), Relief()), TOL, seed)

    models, sets = realisation_models(BASE, make, [3], full_spectrum=True)
    assert models[0].error_period_mesh_cycles == 20 and len(models[0].error) == 90  # 4.5 mesh orders
    assert models[0].error[19] == pytest.approx(sets[0].harmonics[0])
    r = monte_carlo(BASE, make, realizations=2, speeds=[0.9, 1.1], directions=("forward",), workers=1,
                    full_spectrum=True)
    assert r.max_x.shape == (2, 1, 2) and np.all(np.isfinite(r.max_x)) and r.meta["full_spectrum"]
