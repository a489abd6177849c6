# The two set-up commands: `make run` and `make test`. Both create .venv and install into it.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
TEST_STAMP := $(VENV)/.installed-test
# no .pyc compilation of every dependency at install (Python compiles what it imports, once).
# Editable installs of this layout (the checkout is the package folder) make setuptools emit an
# informational note ("Editable installation ... folders with the same name as your package"), which
# recent pip prints as a BuildBackendWarning; only warnings whose text starts so are ignored (any
# other warning and every error still show).
PIP_ENV := PYTHONWARNINGS="$${PYTHONWARNINGS:+$$PYTHONWARNINGS,}ignore:Editable installation:UserWarning"
PIP := $(PIP_ENV) $(BIN)/pip install --quiet --no-compile --disable-pip-version-check
# The warm-up and the suite write Python's bytecode cache even where PYTHONDONTWRITEBYTECODE is set
# (CI sets it): the suite starts dozens of Python processes (CLI runs, workers, MPI ranks), and with
# no .pyc each re-parses numpy, pandas and numba, about 1.3 s of CPU per start (a minute in all).
BYTECODE := PYTHONDONTWRITEBYTECODE=

.PHONY: run test test-random bench clean install docs-cli cc-costs reproduction sensitivity
# test processes: one per core (pytest-xdist); a file's tests stay on one worker (its fixtures run once),
# dealt out in the order tests/conftest.py gives them (the longest files first)
JOBS ?= auto

# the package and its dependencies: all `make run` needs
$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(PIP) -e .
	touch $(STAMP)

# the test, Dask, MPI and VTK extras (VTK: its reader is tested too), and every numba kernel into the cache (two processes, 30-40 s on 2 cores)
$(TEST_STAMP): $(STAMP)
	$(PIP) -e '.[test,dask,mpi,vtk]'
	$(BYTECODE) $(BIN)/python -m sortfirst.experiments.warm
	touch $(TEST_STAMP)

install: $(TEST_STAMP)

# the quick start: the real grid bluntfin when its files are found, else a synthetic grid (it says
# which); only its numba kernels are compiled first, in two processes, the rest on first use
run: $(STAMP)
	$(BIN)/python -m sortfirst.experiments.quickstart --out results/quickstart
	@echo "quick-start results: results/quickstart/report.md"

test: $(TEST_STAMP)
	$(BYTECODE) $(BIN)/python -m pytest -q -n $(JOBS) --dist loadfile --no-loadscope-reorder --durations=15

# the same suite with random hypothesis examples (run before a release; a failure prints its seed)
test-random: $(TEST_STAMP)
	SORTFIRST_HYPOTHESIS=random $(BYTECODE) $(BIN)/python -m pytest -q -n $(JOBS) --dist loadfile --no-loadscope-reorder --durations=15

bench: $(TEST_STAMP)
	$(BIN)/python benchmarks/run_all.py

# the CC's prices: parsytec-cc.yaml's costs from machine_models/cc_costs.yaml (FIT=1 refits the one
# render scale to bluntfin's 59.6 s first; needs the bluntfin grid)
cc-costs: $(STAMP)
	$(BIN)/python -m sortfirst.experiments.calibration.cc_prices $(if $(FIT),--fit)

# The full reproduction and its pages, one command: every figure of Section 9 (reproduce.yaml) into
# results/reproduce (timed: results/reproduce.time.log), docs/results/reproduction.md from it (BEFORE=DIR: the
# former model's results folder, for the before -> after columns), the claims' sensitivity to the CC
# model's assumptions (benchmarks/results/cc_sensitivity.json), then every generated doc.
reproduction: $(STAMP)
	mkdir -p results
	/usr/bin/time -v -o results/reproduce.time.log $(BIN)/sortfirst run experiments/configs/reproduce.yaml \
		--out results/reproduce --overwrite --quiet
	$(BIN)/python benchmarks/generators/reproduction_report.py --table results/reproduce $(if $(BEFORE),--before $(BEFORE)) \
		--out docs/results/reproduction.md
	$(MAKE) sensitivity

sensitivity: $(STAMP)
	$(BIN)/python benchmarks/studies/cc_sensitivity.py
	$(BIN)/python docs/generate.py

docs-cli: $(STAMP)
	$(BIN)/python -c "from sortfirst.experiments.cli import update_doc; update_doc('docs/cli.md')"

clean:
	rm -rf $(VENV) results .pytest_cache
