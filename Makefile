# tireopt — two entry points: `make demo` (set up + run the main job) and `make test` (set up + all tests).
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
OUT    ?= out/demo

LOCK   := requirements.lock

.PHONY: demo test lint lock bench bench-sim race convergence docs clean venv

venv: $(STAMP)

## the venv holds exactly the locked, tested set ($(LOCK)), then this package (no deps)
$(STAMP): pyproject.toml $(LOCK)
	@$(PYTHON) -m venv $(VENV) || { echo "python3 -m venv failed: on Debian run 'apt-get install -y python3-venv'"; exit 1; }
	$(BIN)/pip install --quiet --requirement $(LOCK)
	$(BIN)/pip install --quiet --no-deps --no-build-isolation --editable .
	$(BIN)/pip check
	@touch $(STAMP)

## lock: re-resolve pyproject.toml's ranges (with the test extras) in a fresh venv and write
## the exact set to $(LOCK); run `make test` after it, and commit the lock only if it passes
lock:
	rm -rf .lock-venv
	$(PYTHON) -m venv .lock-venv
	.lock-venv/bin/pip install --quiet --upgrade pip setuptools wheel
	.lock-venv/bin/pip install --quiet --editable '.[service,distributed,test]'
	{ echo "# The exact dependency set the tests ran with: \`make lock\` (pip freeze of a fresh venv"; \
	  echo "# with pyproject.toml's ranges and the test extras), Python $$(.lock-venv/bin/python -c 'import platform; print(platform.python_version(), platform.machine())')."; \
	  echo "# make demo / make test / CI install it (--requirement), the Dockerfile as constraints."; \
	  .lock-venv/bin/pip freeze --all --exclude-editable; } > $(LOCK)
	rm -rf .lock-venv

## demo: show a shared tire, then a short optimization reproducing its OMC (embedded default)
demo: $(STAMP)
	$(BIN)/tireopt demo --out $(OUT)
	$(BIN)/tireopt optimize examples/demo_job.json --out $(OUT)/optimize

## test: lint + the whole test suite (2 xdist workers; a test file stays on one worker, so
## its module fixtures -- servers, shared state -- are made once and its tests run in order).
## The two workers are the parallelism: each computes on one numba thread (two OpenMP threads
## per worker would spin-wait for a core the other worker holds). Tests of the deployment's
## thread handling start their processes without the variable (test_cold_start, distributed).
## The pools run at normal priority here: at the default niceness (19) one worker's pool would
## wait for the other worker's in-process computing, and the tests' short leases would expire.
test: $(STAMP)
	bash scripts/ensure_services.sh
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	NUMBA_NUM_THREADS=1 TIREOPT_SIMULATION_NICENESS=0 $(BIN)/pytest -q -n 2 --dist loadfile --durations=25

lint: $(STAMP)
	$(BIN)/ruff check . && $(BIN)/ruff format --check .

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_tire.py
	$(BIN)/python benchmarks/bench_sim.py
	$(BIN)/python benchmarks/bench_ga.py

bench-sim: $(STAMP)
	$(BIN)/python benchmarks/bench_sim.py

race: $(STAMP)
	$(BIN)/python benchmarks/race_optimizers.py

convergence: $(STAMP)
	$(BIN)/python benchmarks/convergence_study.py

docs: $(STAMP)
	$(BIN)/python -m analysis.tire_doc docs
	$(BIN)/python -m analysis.vehicle_doc docs
	$(BIN)/python -m analysis.optimizer_doc docs

clean:
	rm -rf $(VENV) .lock-venv out .pytest_cache .ruff_cache *.egg-info
