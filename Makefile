# Entry points of the project. `make demo` and `make test` do all the set-up they need.
SHELL := /bin/bash
ENV := source env.sh &&
PYTEST_ARGS ?=

.PHONY: setup setup-ray test test-unit fuzz demo bench soak models model-card eval precision ablations outlines seeds results hardware clean

setup:
	@bash scripts/setup.sh

# The optional Ray backend of datagen and evaluate (requirements-ray.txt).
setup-ray: setup
	@.venv/bin/pip install -q --disable-pip-version-check -r requirements-ray.txt 2> >(grep -v "is ignored: it is neither" >&2)

test: setup
	@$(ENV) bash scripts/run_tests.sh $(PYTEST_ARGS)

fuzz: setup     # the fuzz tests alone, 2000 messages per topic (make test: 400)
	@$(ENV) PUSH_FUZZ_MESSAGES=2000 bash scripts/run_tests.sh tests/fuzz -n 0 $(PYTEST_ARGS)

test-unit: setup
	@$(ENV) bash scripts/run_tests.sh -m "not ros" $(PYTEST_ARGS)

# VIEW=1: the live view beside the demo's graph (Foxglove app: ws://127.0.0.1:8765), saved to out/demo_view.mcap
demo: setup
	@$(ENV) $(if $(VIEW),mkdir -p out && { ros2 run push_planner view --save out/demo_view.mcap --overwrite & \
	  view=$$!; trap 'kill -INT $$view; wait $$view' EXIT; } &&) ros2 run push_planner demo --quiet

models: setup
	@$(ENV) bash scripts/train_all.sh && python scripts/model_card.py

model-card: setup
	@$(ENV) python scripts/model_card.py

eval: setup
	@$(ENV) bash scripts/eval_all.sh

# docs/RESULTS.md's precision and tip-over section alone (6-9 min on 2 cores; no full eval needed)
precision: setup
	@$(ENV) bash scripts/precision.sh

ablations: setup
	@$(ENV) bash scripts/ablations.sh

outlines: setup
	@$(ENV) python scripts/outline_check.py

seeds: setup
	@$(ENV) python scripts/seed_check.py

results: setup
	@$(ENV) python scripts/results_doc.py

# The real-robot stack (push_ur, rgbd_mask, calibrate) on the sim playing the UR arm and the camera.
hardware: setup
	@$(ENV) bash scripts/hardware.sh

bench: setup-ray
	@$(ENV) python scripts/run_bench.py --out bench/results.json

soak: setup
	@$(ENV) python -m push_planner.bench.soak --episodes 100 --out bench/soak.json

clean:
	rm -rf ros_ws/build ros_ws/install ros_ws/log .venv/.stamps/colcon
