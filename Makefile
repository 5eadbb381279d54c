PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test quick lint format bench clean

$(BIN)/python:
	@command -v $(PY) >/dev/null 2>&1 || { echo "need $(PY) on PATH (or run make PY=python3)"; exit 1; }
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install -q -e '.[all,test,dev]'
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/cgplus demo -o cgplus-demo

test: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 -m 'slow or not slow'

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks
	$(BIN)/lint-imports --no-cache

format: $(STAMP)
	$(BIN)/ruff check --fix src tests benchmarks
	$(BIN)/ruff format src tests benchmarks

quick: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/cgplus bench stacking --sizes 2,4,6,8,10 --repeats 10 --seed 0 --csv benchmarks/stacking.csv --plot benchmarks/stacking.png

clean:
	rm -rf $(VENV) build *.egg-info src/*.egg-info
