# grit: build, run and test.
#
#   make run    build and run the default scene ($(SCENE)) into out/
#   make test   the whole suite: lint, cargo tests (release), Python reader tests,
#               the exchange layer over MPI on 2, 3 and 4 ranks (tests/mpi/run.sh)
#
# Needs the Rust toolchain, Python 3 with pip, and apt (for libnetcdf-dev, which
# `deps` installs when `nc-config` is missing, and OpenMPI with libclang for the
# MPI tests, which `deps-mpi` installs when `mpicc`, `mpirun` or libclang is
# missing).

SHELL := /bin/bash
.SHELLFLAGS := -euo pipefail -c
.NOTPARALLEL:
.DEFAULT_GOAL := help

CARGO   ?= cargo
PYTHON  ?= python3
SCENE   ?= scenarios/sliding_steel.toml
OUT     ?= out
NAME     = $(basename $(notdir $(SCENE)))
VENV    := .venv
REQS    := tests/python/requirements.txt
GRIT    := $(CURDIR)/target/release/grit

# apt-get as root, else through sudo.
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
APT  := $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get

.PHONY: help deps deps-mpi venv build run lint test bench cutting

help:
	@echo "make run   - build and run $(SCENE) -> $(OUT)/$(NAME).nc, $(OUT)/$(NAME).json (and its figures, for a coupled scene)"
	@echo "make test  - lint, cargo test --release, Python reader tests, MPI exchange on 2/3/4 ranks"
	@echo "make bench - grit and LAMMPS on the reference bed of ../shared/bench"
	@echo "make cutting - the four composite cuts, mechanics-only and coupled, and the 0° cut with compressive rupture -> $(OUT)/, figures side by side"
	@echo "make deps | deps-mpi | venv | build | lint"

# System libraries: libnetcdf-dev (brings HDF5) for the netcdf crate, and the
# venv module for the test readers. Quiet and quick when already there.
deps:
	@if ! command -v nc-config >/dev/null 2>&1; then \
	  echo "deps: installing libnetcdf-dev"; \
	  $(APT) update -qq && $(APT) install -y -qq libnetcdf-dev pkg-config >/dev/null; \
	fi
	@if ! $(PYTHON) -c 'import ensurepip, venv' >/dev/null 2>&1; then \
	  echo "deps: installing python3-venv"; \
	  $(APT) update -qq && $(APT) install -y -qq python3-venv >/dev/null; \
	fi

# OpenMPI and libclang (bindgen) for grit-mechanical's `mpi` feature: the MPI
# tests and their lint only (the plain build and `make run` need neither).
deps-mpi:
	@if ! command -v mpicc >/dev/null 2>&1 || ! command -v mpirun >/dev/null 2>&1 \
	    || ! compgen -G '/usr/lib/llvm-*/lib/libclang.so' >/dev/null; then \
	  echo "deps-mpi: installing libopenmpi-dev openmpi-bin libclang-dev"; \
	  $(APT) update -qq && $(APT) install -y -qq libopenmpi-dev openmpi-bin libclang-dev >/dev/null; \
	fi

# Python readers for tests/python (netCDF4, OVITO ~116 MB, pytest, numpy),
# reinstalled only when the requirements change.
venv: $(VENV)/.stamp

$(VENV)/.stamp: $(REQS)
	@echo "venv: installing $(REQS) into $(VENV)/"
	@[ -x $(VENV)/bin/python ] || $(PYTHON) -m venv $(VENV)
	@$(VENV)/bin/python -m pip install -q --disable-pip-version-check -r $(REQS)
	@touch $@

build: deps
	$(CARGO) build --release --workspace

run: deps build
	@mkdir -p $(OUT)
	$(GRIT) run $(SCENE) --out $(OUT)/$(NAME).nc --summary $(OUT)/$(NAME).json
	@if grep -q '^\[thermal\]\|^\[cutting\]' $(SCENE); then $(GRIT) plot $(OUT)/$(NAME).nc; fi

# The mpi feature's clippy in the release profile: its build scripts (bindgen)
# are then the ones tests/mpi/run.sh builds with, compiled once.
lint: deps deps-mpi
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(CARGO) clippy --release -p grit-mechanical --features mpi --all-targets -- -D warnings

test: deps deps-mpi venv lint build
	$(CARGO) test --workspace --release
	GRIT=$(GRIT) $(VENV)/bin/python -m pytest -q -p no:cacheprovider tests/python
	CARGO=$(CARGO) tests/mpi/run.sh

# grit against LAMMPS and LIGGGHTS on the reference bed (installs both through apt if missing).
bench: deps build
	bench/run.sh ../shared/bench/bed32k.data 2000

# The four orthogonal-cutting scenes (docs/results.md), mechanics-only and
# coupled (cutting_heat_*), and the 0° cut with compressive rupture:
# trajectories, summaries and figures in $(OUT)/, the last frames side by side
# in $(OUT)/cutting_side_by_side.png and $(OUT)/cutting_heat_side_by_side.png,
# the coupled cuts' temperature maps in $(OUT)/cutting_heat_side_by_side_temperature.png.
CUTTING := 0 45 90 m45
cutting: deps build
	@mkdir -p $(OUT)
	@for s in $(foreach a,$(CUTTING),cutting_$(a) cutting_heat_$(a)) cutting_0_compression; do \
	  $(GRIT) run scenarios/$$s.toml --out $(OUT)/$$s.nc --summary $(OUT)/$$s.json; \
	  $(GRIT) plot $(OUT)/$$s.nc; \
	done
	$(GRIT) plot $(foreach a,$(CUTTING),$(OUT)/cutting_$(a).nc) --side-by-side $(OUT)/cutting_side_by_side.png
	$(GRIT) plot $(foreach a,$(CUTTING),$(OUT)/cutting_heat_$(a).nc) --side-by-side $(OUT)/cutting_heat_side_by_side.png
