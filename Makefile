# Two set-up commands (README quick start): `make demo` and `make test`.
# Each creates the virtual environment .venv and installs what it needs.
PYTHON ?= python3
VENV   ?= .venv
PY      = $(VENV)/bin/python
DEMO    = demo_output

.PHONY: demo test benchmark clean

demo: $(VENV)/.installed
	$(VENV)/bin/flotilla run --example tc1 -o $(DEMO)/tc1.nc --plot $(DEMO)/tc1_motions.png

test: $(VENV)/.installed-test
	$(PY) -m pytest -q -n 2   # the two cores of CI (pytest-xdist)

benchmark: $(VENV)/.installed
	$(PY) benchmarks/run_all.py

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip

$(VENV)/.installed: pyproject.toml | $(PY)
	$(PY) -m pip install -q -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(PY)
	$(PY) -m pip install -q -e ".[test]"
	touch $(VENV)/.installed $@

clean:
	rm -rf $(DEMO) .pytest_cache
