# The two commands of the README, and the setup they both start with.
#
#   make run    set everything up, then run the main job on the default scene
#   make test   set everything up, then run every test (pytest and ctest)
#
# Setup is idempotent: Debian packages are installed only when missing, the Python
# environment only when pyproject.toml changed, and the solver is rebuilt only where its
# sources changed. A second `make setup` does no work.

SHELL := /bin/bash
.DEFAULT_GOAL := help

VENV      := .venv
PY        := $(VENV)/bin/python
BUILD_DIR := build/solver
STAMPS    := build/stamps
JOBS      ?= $(shell nproc)

# What a fresh Debian 12 machine lacks: the solver's toolchain (deal.II with its Trilinos,
# PETSc, MUMPS, UMFPACK; OpenBLAS as the system BLAS), Python's venv, the X/GL libraries
# the gmsh and VTK wheels load even when they draw nothing on screen, and UDUNITS for the
# CF compliance checker.
DEBIAN_PACKAGES := libdeal.ii-dev libopenblas0-pthread cmake ninja-build g++ \
                   python3 python3-venv libglu1-mesa libgl1 libxrender1 libxcursor1 \
                   libxft2 libxinerama1 libudunits2-0
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: stress stress-physiological help setup run test test-slurm bench physiological solver \
        solver-all docs list clean

help:
	@echo "make run    set up, then run the main job on the default scene (results/)"
	@echo "make test   set up, then run all tests"
	@echo "make setup  only set up (Debian packages, .venv, the solver's programs)"
	@echo "make list   the cases, sweeps and workflow targets, one line each"
	@echo "make docs   the manual, in docs/_build/html/ (warnings are errors)"
	@echo "make bench  the solver's verification benchmarks (results/benchmarks/, long)"
	@echo "make physiological  the physiological scene: pulsatile inflow, Windkessel outlets"
	@echo "make stress  the paper's case's stability map (results/stress/, long)"
	@echo "make stress-physiological  the physiological scene's stability map (long)"
	@echo "make test-slurm  the SLURM profile against a one-node cluster on localhost (root)"

setup: $(STAMPS)/debian $(VENV)/.installed solver

# Install the Debian packages of $(1) that are missing, and nothing else.
define install_missing
	@missing=$$(for p in $(1); do \
	    dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed' || echo $$p; \
	  done); \
	if [ -n "$$missing" ]; then \
	  echo "setup: installing Debian packages:" $$missing; \
	  $(SUDO) apt-get update -qq && \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi
endef

$(STAMPS)/debian: Makefile
	$(call install_missing,$(DEBIAN_PACKAGES))
	@mkdir -p $(STAMPS) && touch $@

$(VENV)/.installed: pyproject.toml $(STAMPS)/debian
	@echo "setup: Python environment in $(VENV)"
	@test -x $(PY) || python3 -m venv $(VENV)
	@$(PY) -m pip install -q --upgrade pip
	@$(PY) -m pip install -q -e .
	@touch $@

# Configured once; afterwards ninja re-runs CMake itself when a CMakeLists.txt changes.
$(BUILD_DIR)/build.ninja: | $(STAMPS)/debian
	cmake -S solver -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release

# What a run needs: the solver and the mesh reader. The test programs (solver/tests/) and
# the benchmark program are built by the targets that use them (solver-all).
SOLVER_PROGRAMS := aortic_solver mesh_info
solver: $(BUILD_DIR)/build.ninja
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target $(SOLVER_PROGRAMS)

solver-all: $(BUILD_DIR)/build.ninja
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# The main job on the default scene (config/config.yaml's default_case), through the
# workflow: mesh, solve, time series, figures; then how the run went.
DEFAULT_CASE = $(shell sed -n 's/^default_case: *//p' config/config.yaml)
WITH_VENV := PATH="$(CURDIR)/$(VENV)/bin:$$PATH"
run: setup
	$(WITH_VENV) snakemake
	@cat results/$(DEFAULT_CASE)/summary.txt
	@ls results/$(DEFAULT_CASE)/timeseries.nc results/$(DEFAULT_CASE)/figures/*.png

# pytest on every core (pytest-xdist): a worker that runs out of tests takes some of the
# other's (worksteal), so that the long solver runs spread over both.
test: setup solver-all docs
	$(WITH_VENV) pytest -n $(JOBS) --dist worksteal
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# The manual (docs/, Sphinx with myst-parser): its reference pages are generated from the
# code as it builds. Warnings are errors (-W), and every internal link must resolve
# (conf.py's nitpicky), so a broken link or a page left out of the tree fails it.
docs: setup
	$(WITH_VENV) sphinx-build -W --keep-going -q -b html docs docs/_build/html
	@echo "docs: docs/_build/html/index.html"

# Every case, sweep and workflow target, one line each.
list: $(VENV)/.installed
	@$(PY) workflow/scripts/list_targets.py

# The physiological scene (config/config.yaml's physiological_case): three cardiac cycles
# with Windkessel outlets, its time series, figures and cycle-by-cycle table.
PHYSIOLOGICAL_CASE = $(shell sed -n 's/^physiological_case: *//p' config/config.yaml)
physiological: setup
	$(WITH_VENV) snakemake physiological
	@cat results/$(PHYSIOLOGICAL_CASE)/logs/cycles.log
	@ls results/$(PHYSIOLOGICAL_CASE)/timeseries.nc results/$(PHYSIOLOGICAL_CASE)/figures/*.png

# The solver's verification benchmarks (config/config.yaml's benchmarks), as workflow jobs:
# results/benchmarks/turek_hron.csv, the manufactured-solution tables, the work-precision
# figure. Long (the transient Turek-Hron cases), so not part of `make test`.
bench: setup solver-all
	$(WITH_VENV) snakemake benchmarks

# The stability map (config/config.yaml's stress): stressed variants of the paper's case,
# each with a wall-time limit, classified by how they ended, in results/stress/. Long
# (about 33 runs), so not part of `make test`.
stress: setup
	$(WITH_VENV) snakemake stress

# The physiological scene's stability map (config/config.yaml's stress_physiological): wall
# stiffness x tear x heart rate x peripheral resistance, 72 runs through the second
# systole, two at a time of one thread each, in results/stress_physiological/; fails when
# a point that must finish (E >= 0.3 MPa, heart rate <= 100 per minute) does not. About 75
# minutes on 2 cores, so not part of `make test`.
stress-physiological: setup
	$(WITH_VENV) snakemake --set-threads solve=1 -- stress_physiological

# The workflow's SLURM profile, tested for real: a one-node cluster on localhost (Debian's
# slurm-wlm and munge, started by the test and stopped after) runs jobs submitted through
# profiles/slurm, and their results must equal a local run's. It installs and starts
# system daemons, so it runs as root on a test machine, and is not part of `make test`.
SLURM_PACKAGES := slurm-wlm munge
test-slurm: setup
	$(call install_missing,$(SLURM_PACKAGES))
	$(WITH_VENV) pytest -m slurm tests/test_slurm.py

clean:
	rm -rf build results .pytest_cache docs/_build docs/_generated docs/reference/generated
