# Set-up and checks of perlin-rl. `make demo` and `make test` are all a fresh machine needs.
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast lint format bench docs clean

# The lock has the exact pins of every extra; the package itself goes in without resolving.
$(STAMP): requirements.lock pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade "pip>=24"
	$(PY) -m pip install --quiet -r requirements.lock
	$(PY) -m pip install --quiet --no-deps $$(sed -n 's/^# no-deps: //p' requirements.lock)
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e ".[all,dev]"
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/perlin-rl demo

# Test files run in parallel, each whole on one worker (its module fixtures compile once).
TEST_WORKERS ?= 2
PYTEST := $(PY) -m pytest --numprocesses $(TEST_WORKERS) --dist loadfile

test: $(STAMP)
	$(PYTEST)

test-fast: $(STAMP)
	$(PYTEST) -m "not slow"

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: $(STAMP)
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .

bench: $(STAMP)
	$(PY) bench/noise.py
	$(PY) bench/training_overhead.py
	$(PY) bench/envs.py
	$(PY) bench/finger_steps.py
	$(PY) bench/imports.py

docs: $(STAMP)
	$(VENV)/bin/mkdocs build --strict

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache build site src/*.egg-info
