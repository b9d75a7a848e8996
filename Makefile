# vigil — the two commands users need are `make demo` and `make test`.
# `make setup` is idempotent: it installs the Debian and PyPI packages vigil needs, then builds
# the Python extension into .venv. A re-run on a set-up machine takes seconds.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help

VENV    := .venv
PY      := $(VENV)/bin/python
PIP     := $(VENV)/bin/pip
STAMPS  := .stamps

APT_PACKAGES := libapriltag-dev libvisp-dev pkg-config visp-images-data \
	libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0 libosmesa6
PY_PACKAGES := mujoco==4.0.1 opencv-python-headless==5.1.0.95 numpy==2.4.6 \
	matplotlib==3.11.2 pytest==9.2.0 maturin==1.16.0 ruff==0.17.7 pin==4.1.0

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
RUST_SOURCES := $(shell find planner wholebody servo vision tools -name '*.rs' -o -name 'Cargo.toml' -o -name '*.cpp' -o -name '*.h' -o -name 'build.rs' 2>/dev/null) Cargo.toml

.PHONY: help setup apt venv py demo test lint rust-test py-test bench bench-deps clean

help:
	@echo "make demo   — set up, check the stack (vigil doctor) and run the demo"
	@echo "make test   — set up, then lint and run every Rust and Python test"
	@echo "make setup  — install Debian/PyPI packages and build the Python extension (idempotent)"
	@echo "make bench  — run the benchmarks (numbers go to bench/README.md)"

setup: apt venv py

# Debian packages: apt-get only runs when one of them is missing.
apt:
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "setup: installing Debian packages:$$missing"; \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get update -qq; \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	fi

# The virtual environment, re-installed only when the pinned list changes.
venv: $(STAMPS)/venv
$(STAMPS)/venv: Makefile
	@mkdir -p $(STAMPS)
	@[ -x $(PY) ] || python3 -m venv $(VENV)
	@$(PIP) install -q --disable-pip-version-check $(PY_PACKAGES)
	@touch $@

# The extension module, rebuilt when Rust or Python sources change. flock keeps concurrent
# builds from installing over each other.
py: $(STAMPS)/py
$(STAMPS)/py: $(STAMPS)/venv $(RUST_SOURCES) tools/pyproject.toml $(shell find tools/python -name '*.py')
	@mkdir -p $(STAMPS)
	@cd tools && flock /tmp/vigil-maturin.lock env VIRTUAL_ENV=$(CURDIR)/$(VENV) PATH=$(CURDIR)/$(VENV)/bin:$$PATH \
	  maturin develop --release -q >/dev/null 2>$(CURDIR)/$(STAMPS)/maturin.log \
	  || { cat $(CURDIR)/$(STAMPS)/maturin.log; exit 1; }
	@touch $@

VISP_DATA := /usr/share/visp-images-data/ViSP-images

demo: setup
	$(VENV)/bin/vigil doctor
	$(VENV)/bin/vigil check-scene datasets/scenes/*.toml
	$(VENV)/bin/vigil synth --start 4,0,180 --goal=-2,3,-60 --landmark 0,0 --fov 30 --q 2.3
	@mkdir -p out/demo
	$(VENV)/bin/vigil synth --start 4,0,180 --goal=-2,3,-60 --landmark 0,0 --fov 30 --q 2.3 --json > out/demo/synth.json
	$(VENV)/bin/vigil walk out/demo/synth.json -o out/demo/walk
	$(VENV)/bin/vigil figure q-effect -o out/demo/q-effect.png
	$(VENV)/bin/vigil figure synthesis-regions --fov 30 --q 2.3 -o out/demo/synthesis-regions.png
	$(VENV)/bin/vigil track $(VISP_DATA)/mbt/cube/image%04d.pgm --camera $(VISP_DATA)/mbt/cube.xml \
	  --model $(VISP_DATA)/mbt/cube.cao --init $(VISP_DATA)/mbt/cube.0.pos \
	  -o out/demo/cube-track.json --video out/demo/cube-track.mp4
	@echo "demo: the path, the whole-body walk (trajectory.npz, zmp.png, replay.mp4), figures,"
	@echo "      the cube's track.json and its overlay video are in out/demo/"

test: setup lint rust-test py-test

lint:
	cargo fmt --all --check
	cargo clippy --workspace --all-targets --quiet -- -D warnings
	$(VENV)/bin/ruff check tools/python tests bench
	$(VENV)/bin/ruff format --check tools/python tests bench

rust-test:
	cargo test --workspace --quiet

py-test:
	$(VENV)/bin/pytest -q tests

bench: setup bench-deps $(STAMPS)/sot-cpp
	cargo bench --workspace
	$(PY) bench/sot_vs_pinocchio.py --rounds 7

# PyPI packages only the benchmarks use: the `bench` extra of tools/pyproject.toml.
bench-deps: $(STAMPS)/bench-deps
$(STAMPS)/bench-deps: $(STAMPS)/venv tools/pyproject.toml
	@$(PIP) install -q --disable-pip-version-check $$($(PY) -c 'import tomllib; \
	  print(" ".join(tomllib.load(open("tools/pyproject.toml", "rb"))["project"]["optional-dependencies"]["bench"]))')
	@touch $@

# The C++ stack-of-tasks baseline (Pinocchio's C++ API + Eigen from the bench extra's wheels).
$(STAMPS)/sot-cpp: $(STAMPS)/bench-deps bench/sot_cpp/sot_pinocchio.cpp bench/sot_cpp/build.sh
	bench/sot_cpp/build.sh $(VENV) target/sot_cpp
	@touch $@

clean:
	rm -rf $(STAMPS) target
