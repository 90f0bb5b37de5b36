"""The install step's precompile (solver.precompile.warm_kernels) covers what a dashboard start runs: after it, the
first point solve and the first sweep of the default preset (with its validity check and chaos classes) compile
no new kernel signature. One it missed (the period map called from Python) cost the first start after the
install ~5 s: a solver process compiled it while the page waited for its first plot."""
from dashboard.case_library import CaseLibrary
from dashboard.jobs import PointRequest, SweepRequest, point, sweep
from dashboard.settings import case_from_settings, settings_from_case
from solver.precompile import _dispatchers, warm_kernels


def _signatures() -> dict:
    return {f"{d.py_func.__module__}.{d.__name__}": len(d.signatures) for d in _dispatchers()}


def test_a_dashboard_start_compiles_nothing_after_the_precompile():
    warm_kernels()
    before = _signatures()
    base = CaseLibrary().load("cnh-28-43")
    s = settings_from_case(base, "cnh-28-43", 1.0)
    case = case_from_settings(base, s)
    point(PointRequest(case, s.speed))
    sweep(SweepRequest(case, s.sweep_start, s.sweep_stop, s.sweep_points, s.sweep_direction, s.sweep_reference), None)
    grown = {k: (before.get(k, 0), n) for k, n in _signatures().items() if n > before.get(k, 0)}
    assert not grown, grown
