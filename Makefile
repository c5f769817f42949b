# squeal_ros - two commands do all set-up on a fresh machine:
#   make run    the closed-loop demo on the shipped default config (config/wheel.yaml)
#   make test   the test suite (test/unit, test/ros, test/system)
#   make test-fast  the unit and ros tiers, on two workers
#   make docs   the documentation site (docs/_build/html), offline, warnings as errors
#   make lint   ruff (ruff.toml) over the code, tests, benchmarks and docs extensions
# All create .venv with the pinned requirements first.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

# DDS stays on this machine, always.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= 37
export RCUTILS_LOGGING_BUFFERED_STREAM := 1
# Topics over UDP loopback, not shared memory (README, QoS: a SIGKILLed reader must not
# cost the others blocks); the node entry points set the same (nodes/dds_profile.py).
export FASTRTPS_DEFAULT_PROFILES_FILE ?= $(CURDIR)/squeal_ros/nodes/fastdds_loopback.xml

.PHONY: run test test-fast lint docs figures bench simulate layout clean architecture

$(STAMP): requirements.txt constraints.txt setup.py setup.cfg package.xml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --disable-pip-version-check -q -r requirements.txt -c constraints.txt
	$(PY) -m pip install --disable-pip-version-check -q --no-deps --no-build-isolation -e .
	touch $@

run: $(STAMP)
	$(VENV)/bin/squeal demo --ros-args --params-file config/wheel.yaml

simulate: $(STAMP)
	$(VENV)/bin/squeal simulate --params-file config/wheel.yaml --duration 0.3

test: $(STAMP)
	$(PY) -m pytest -q test

# the unit and ros tiers (no process of their own) on two workers; test/system is the rest
test-fast: $(STAMP)
	$(PY) -m pytest -q -n 2 test/unit test/ros

# ruff with ruff.toml (pycodestyle, pyflakes, bugbear, pyupgrade, mccabe); silent when clean.
LINT_PATHS := squeal_ros test benchmarks setup.py launch docs/conf.py docs/_ext
lint: $(STAMP)
	$(VENV)/bin/ruff check -q $(LINT_PATHS)

# Sphinx, offline (no intersphinx), -W: a broken reference or a missing page fails it.
docs: $(STAMP)
	$(PY) -m sphinx -E -W --keep-going -q -b html -d docs/_build/doctrees docs docs/_build/html

# The subpackage diagram of docs/architecture.md, from the import graph of the code.
architecture:
	python3 test/import_graph.py

# Every PNG in docs/, regenerated from the shipped configs (the study tables anew, not resumed).
figures: $(STAMP)
	mkdir -p docs/_build && rm -f docs/_build/sweep_gamma_eta.csv docs/_build/sweep_trackside_dba.csv
	$(VENV)/bin/squeal simulate --params-file config/fig8b.yaml --duration 0.3 --plot docs/fig8b.png --force
	$(VENV)/bin/squeal sweep config/sweep_gamma_eta.yaml --out docs/_build/sweep_gamma_eta.csv --plot docs/sweep_gamma_eta.png --force
	$(VENV)/bin/squeal sweep config/sweep_trackside_dba.yaml --out docs/_build/sweep_trackside_dba.csv --plot docs/sweep_trackside_dba.png --force --plot-value sound_level_dba
	$(VENV)/bin/squeal wheel-modes config/wheels/freight_920.yaml --plot docs/wheel_modes_freight_920.png --force > /dev/null
	$(VENV)/bin/squeal wheel-modes config/wheels/tram_680.yaml --plot docs/wheel_modes_tram_680.png --force > /dev/null

bench: $(STAMP)
	$(PY) benchmarks/bench_core.py
	$(PY) benchmarks/bench_wheel.py
	$(PY) benchmarks/bench_spectrum.py
	$(PY) benchmarks/bench_active_latency.py
	$(PY) benchmarks/bench_view.py
	$(PY) benchmarks/bench_accuracy.py
	$(PY) benchmarks/bench_simulate.py
	$(PY) benchmarks/bench_analyze.py
	$(PY) benchmarks/bench_sweep.py
	$(PY) benchmarks/bench_sound.py


layout: $(STAMP)
	$(PY) -m squeal_ros.io.foxglove_layout config/foxglove_layout.json

clean:
	rm -rf $(VENV) build install log *.egg-info docs/_build docs/_generated
