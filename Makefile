# foamcouple — every target installs what it needs and is idempotent (a second run only checks).
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := .cache/stamps
DEMO_DIR ?= demo/riser
PYTEST_ARGS ?= --durations=20  # the slowest tests in every CI log (CI must stay under 30 min)
# pytest workers (pytest-xdist): one per core; a test file stays on one worker (its module fixtures run once)
TEST_JOBS ?= auto

.PHONY: all system venv library test demo bench bench-peers doctor clean

all: test

# --- Debian packages: OpenFOAM 1912, g++ and dpkg-dev (apt-get source for the headers) ---------------
system:
	@bash .ci/install-system.sh

# --- Python virtual environment, package installed editable with the studies and test extras ----------
venv: $(STAMP)/venv
$(STAMP)/venv: pyproject.toml
	@mkdir -p $(STAMP)
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@$(PY) -m pip install --quiet --upgrade pip 'setuptools>=77'  # >=70.1 builds wheels offline (test_packaging), >=77 reads the SPDX licence
	@$(PY) -m pip install --quiet -e '.[studies,test]'  # studies: sensitivity and --workers, which the tests run
	@touch $@

# --- The compiled fvOption library and particleSimpleFoam (each rebuilt when its source or openfoam changes)
library: system venv
	@$(PY) -m foamcouple.foam.library build

test: system venv library
	$(PY) -m pytest -n $(TEST_JOBS) --dist loadfile $(PYTEST_ARGS)

# post ends with the verdict, the headline figures with their SEs, report.html and how to open ParaView; a run
# that ends NOT converged (exit 3) is posted too: its verdict says so
demo: system venv library
	$(PY) -m foamcouple.cli setup riser -o $(DEMO_DIR) --force
	$(PY) -m foamcouple.cli run $(DEMO_DIR) || test $$? -eq 3
	$(PY) -m foamcouple.cli post $(DEMO_DIR)

# the peers (bench/peers.py) are measured in the same window as ours: SPARTA's in.collide when its source is at hand
# (SPARTA_SRC=/path/to/sparta: a checkout, an extracted tree or a git dir; built once into .cache/peers/), DPMFoam
bench: system venv library
	$(PY) bench/run.py

# the peers section alone, into bench/peers.json
bench-peers: system venv library
	$(PY) bench/run.py --peers-only

doctor: venv
	@$(PY) -m foamcouple.cli doctor

clean:
	rm -rf $(VENV) .cache build *.egg-info demo
