# Entry points of the project. `make demo` and `make test` do all the set-up they need.
SHELL := /bin/bash
ENV := source env.sh &&
PYTEST_ARGS ?=

.PHONY: setup test test-unit demo bench clean

setup:
	@bash scripts/setup.sh

test: setup
	@$(ENV) bash scripts/run_tests.sh $(PYTEST_ARGS)

test-unit: setup
	@$(ENV) bash scripts/run_tests.sh -m "not ros" $(PYTEST_ARGS)

demo: setup
	@$(ENV) python scripts/demo.py

bench: setup
	@$(ENV) python scripts/run_bench.py --out bench/results.json

clean:
	rm -rf ros_ws/build ros_ws/install ros_ws/log .venv/.stamps/colcon
