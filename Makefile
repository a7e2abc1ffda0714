# `make demo` and `make test` are the README's quick start: each creates .venv
# on first use and installs the project (and its test extras) into it.
# `make test` checks the import contracts (pyproject.toml [tool.importlinter]), ruff and mypy first.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test bench clean

$(STAMP): pyproject.toml setup.py $(wildcard companion/core/*.c sim/physics/*.c)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(PY) -m companion demo

test: $(STAMP)
	$(VENV)/bin/lint-imports --no-cache
	$(VENV)/bin/ruff check companion sim tests tools
	$(VENV)/bin/mypy
	$(PY) -m pytest -q -n 2

bench: $(STAMP)
	$(PY) -m pip install --quiet -e '.[test,bench]'
	$(PY) tools/bench_search.py

clean:
	rm -rf $(VENV) build *.egg-info companion/core/*.so sim/physics/*.so
