# Two entry points, each self-installing into .venv (only python3 >= 3.11 is needed on the machine).
PY ?= python3
VENV := .venv
STAMP := $(VENV)/.installed

.PHONY: dashboard test test-slow bench clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e '.[test]'
	@# compile the solver's numba kernels into the cache the dashboard and the tests use (a cold compile is ~30 s of
	@# CPU, minutes on a loaded machine; a start then loads them in 1-3 s). solver/jit.py's stale-cache guard keeps it right.
	NUMBA_CACHE_DIR=$(CURDIR)/.numba_cache $(VENV)/bin/python -m solver.precompile
	touch $(STAMP)

dashboard: $(STAMP)  ## start the dashboard on the default preset (http://127.0.0.1:8080)
	$(VENV)/bin/python run_dashboard.py $(ARGS)

test: $(STAMP)  ## the default test suite (< 10 min on 2 cores)
	$(VENV)/bin/python -m pytest -q --durations=15 $(ARGS)

test-slow: $(STAMP)  ## the slow checks (CI runs them after `make test`)
	$(VENV)/bin/python -m pytest -q -m slow $(ARGS)

bench: $(STAMP)
	for f in benchmarks/bench_*.py; do $(VENV)/bin/python $$f || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache
