# Two commands for a fresh machine that has only python3:
#   make study   set up .venv and run the main job (r2opt study paper)
#   make test    set up .venv, lint (ruff, import layers) and run every test (what CI runs)
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
OUT    ?= results/paper

.PHONY: setup study lint test test-fast mutate clean

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -c constraints.txt -e '.[test,distributed]'
	touch $@

setup: $(VENV)/.installed

study: setup
	$(VENV)/bin/r2opt study paper --out $(OUT)

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/lint-imports

test: setup lint
	$(PY) -m pytest -n 2 -q

test-fast: setup
	$(PY) -m pytest -n 2 -q -m "not slow"

# Mutation run over the formula modules (docs/testing.md): not run by CI or `make test`; tens of minutes.
mutate: setup
	nice -n 19 $(PY) tests/mutation/mutate.py --jobs 2 --out mutation.json

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
