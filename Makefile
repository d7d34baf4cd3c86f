# The README's two commands: `make demo` and `make test`. Each creates .venv when missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo experiments trials push-trials odometry-trials robustness test bench lint clean

$(STAMP): requirements.txt constraints.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt -c constraints.txt
	# tf2_msgs has no PyPI wheel: generated from its definition (a Jazzy install has it).
	$(PY) -c 'import tf2_msgs.msg' 2>/dev/null || $(PY) interfaces/build_tf2_msgs.py
	touch $(STAMP)

# ROBOT: a params file, or a name in config/robots (default: the OP3-like robot as shipped).
ROBOT ?=
ROBOT_ARG := $(if $(ROBOT),--robot $(ROBOT))

demo: $(STAMP)
	$(PY) -m mpc_walking.sim.demo --out out$(if $(ROBOT),/$(notdir $(basename $(ROBOT)))) $(ROBOT_ARG)

trials: $(STAMP)
	$(PY) -m mpc_walking.sim.trials --held-out $(ROBOT_ARG)

push-trials: $(STAMP)
	$(PY) -m mpc_walking.sim.push_trials --out out

robustness: $(STAMP)
	$(PY) -m mpc_walking.sim.robustness --out out

odometry-trials: $(STAMP)
	$(PY) -m mpc_walking.sim.odometry_trials

experiments: $(STAMP)
	$(PY) -m mpc_walking.tools.experiments --out out/experiments

test: $(STAMP)
	$(PY) -m pytest test

bench: $(STAMP)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements-bench.txt
	OPENBLAS_NUM_THREADS=1 $(PY) -m mpc_walking.tools.mpc_bench
	OPENBLAS_NUM_THREADS=1 $(PY) -m mpc_walking.tools.planner_node_bench
	OPENBLAS_NUM_THREADS=1 $(PY) -m mpc_walking.tools.leg_ik_bench
	OPENBLAS_NUM_THREADS=1 $(PY) -m mpc_walking.tools.cpu_bench

lint: $(STAMP)
	$(VENV)/bin/ruff check mpc_walking test setup.py bags urdf interfaces
	$(VENV)/bin/mypy

clean:
	rm -rf $(VENV) out build install log
