# Two commands do all the set-up on a fresh clone:
#   make demo   creates .venv, installs the project, and untangles the built-in default scene in simulation
#   make test   creates .venv, installs the project with its test tools, and runs ruff and the tests
# PyTorch, when a later package needs it, is pinned here to the CPU build (torch==2.13.0) while the
# package itself asks for a range.

PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-all

.PHONY: demo knot-demo test bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[all]'
	touch $(STAMP)

demo: $(STAMP)
	$(PY) -m robot untangle --oracle --out out/untangle

knot-demo: $(STAMP)
	$(PY) -m knotcore demo --out out/demo

test: $(STAMP)
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(PY) -m pytest

bench: $(STAMP)
	$(PY) bench/bench_curve.py
	$(PY) bench/bench_moves.py
	$(PY) bench/bench_invariants.py
	$(PY) bench/bench_planners.py
	$(PY) bench/bench_iiwa.py
	$(PY) bench/bench_sim.py
	$(PY) bench/bench_primitives.py
	$(PY) bench/bench_perception.py

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis
