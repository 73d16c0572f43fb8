# tireopt — two entry points: `make demo` (set up + run the main job) and `make test` (set up + all tests).
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
OUT    ?= out/demo

.PHONY: demo test lint bench bench-sim race convergence docs clean venv

venv: $(STAMP)

$(STAMP): pyproject.toml
	@$(PYTHON) -m venv $(VENV) || { echo "python3 -m venv failed: on Debian run 'apt-get install -y python3-venv'"; exit 1; }
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	@touch $(STAMP)

## demo: show a shared tire, then a short optimization reproducing its OMC (embedded default)
demo: $(STAMP)
	$(BIN)/tireopt demo --out $(OUT)
	$(BIN)/tireopt optimize examples/demo_job.json --out $(OUT)/optimize

## test: lint + the whole test suite (2 xdist workers; a test file stays on one worker, so
## its module fixtures -- servers, shared state -- are made once and its tests run in order)
test: $(STAMP)
	bash scripts/ensure_services.sh
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/pytest -q -n 2 --dist loadfile --durations=25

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

clean:
	rm -rf $(VENV) out .pytest_cache .ruff_cache *.egg-info
