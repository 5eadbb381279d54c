PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test quick lint format bench clean chromium

$(BIN)/python:
	@command -v $(PY) >/dev/null 2>&1 || { echo "need $(PY) on PATH (or run make PY=python3)"; exit 1; }
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install -q -e '.[all,test,dev]'
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/cgplus demo -o cgplus-demo

test: $(STAMP) chromium
	$(BIN)/python -m pytest -q -n 2 -m 'slow or not slow'

# Headless Chromium, for `cgplus view --screenshot` and its tests: a system package, installed with apt-get
# when it is missing and this runs as root; otherwise the screenshot tests skip (say so, never fail here).
chromium:
	@command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 || \
	  { if command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ]; then \
	      (apt-get update -qq && apt-get install -y -qq chromium) >/dev/null 2>&1 || \
	        echo "make chromium: apt-get could not install chromium; the screenshot tests will skip"; \
	    else echo "make chromium: no chromium (apt-get install chromium as root); the screenshot tests will skip"; fi; }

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
