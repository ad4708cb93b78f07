# The two commands a user needs: `make demo` (main job) and `make test` (the suite). Each sets up first.
SHELL := /bin/bash
VENV := .venv
ACT := . $(VENV)/bin/activate &&

.PHONY: setup test test-fast demo bench lint reproduce clean

setup:
	@bash scripts/setup_env.sh

test: setup
	@$(ACT) python -m pytest -q tests ros_ws/src/*/test

# the unit tests: no node graphs over DDS, no Ray cluster (about a minute)
test-fast: setup
	@$(ACT) python -m pytest -q -m "not slow" tests ros_ws/src/*/test

# ruff (style and errors), its formatter, and mypy (types; the files are listed in pyproject.toml)
lint: setup
	@$(ACT) ruff check . && ruff format --check . && mypy

bench: setup
	@$(ACT) python -m bench.run --out bench/results

demo: setup
	@$(ACT) python -m scripts.demo

# the paper-comparison page (docs/reproduction/), from the shipped studies on the shipped policies
reproduce: setup
	@$(ACT) a1-bench reproduce --out docs/reproduction --studies-out out/studies

clean:
	rm -rf ros_ws/build ros_ws/install ros_ws/log out
