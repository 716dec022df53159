# Targets CI and developers call directly. Use inside an activated venv (see README).
PY ?= python

.PHONY: install test test-slow lint format evaluate reproduce bench

install:
	pip install torch==2.13.0
	pip install -e ".[all]"

test:
	$(PY) -m pytest -m "not slow" -q -n auto --dist loadfile

test-slow:
	$(PY) -m pytest -m slow -q

lint:
	ruff check . && ruff format --check .

format:
	ruff format . && ruff check --fix .

evaluate:
	$(PY) -m agents.evaluate

reproduce:
	$(PY) -m baselines.reproduce

bench:
	$(PY) benchmarks/bench_step.py
	$(PY) benchmarks/bench_vector.py
