# Two entry points do all the set-up on a fresh machine: `make main` and `make test`.
VENV ?= .venv
PYTHON ?= python3
STAMP := $(VENV)/.installed

.PHONY: main test lint bench

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	# pinned: the CPU build on this machine's disk; an unpinned torch pulls a multi-GB CUDA build
	$(VENV)/bin/pip install -q torch==2.13.0
	# the ray extra too, so the test suite exercises the Ray backend against a local instance
	$(VENV)/bin/pip install -q -e '.[dev,ray]'
	touch $(STAMP)

main: $(STAMP)
	$(VENV)/bin/touchline tournament --default

test: $(STAMP)
	$(VENV)/bin/python -m pytest

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

bench: $(STAMP)
	$(VENV)/bin/python bench/sim_speed.py
