# vigil — the two commands users need are `make demo` and `make test`.
# `make setup` is idempotent: it installs the Debian and PyPI packages vigil needs, then builds
# the Python extension into .venv. A re-run on a set-up machine takes seconds.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help

VENV    := .venv
PY      := $(VENV)/bin/python
PIP     := $(VENV)/bin/pip
# Stamps live inside the venv: deleting .venv forgets them and re-creates everything.
STAMP_PKGS := $(VENV)/.vigil-packages
STAMP_EXT  := $(VENV)/.vigil-extension

# Debian packages for the build, the tests and the demo (a bare Debian 12 needs every one of them):
# the Python that makes the venv, a C/C++ compiler for the libapriltag layout probe, the ViSP
# shim and the planner's Voronoi diagram, libpython for the pyo3 test binaries, libapriltag, ViSP
# and Boost.Polygon's headers, and Mesa's EGL/OSMesa for headless MuJoCo rendering.
APT_PACKAGES := python3 python3-venv python3-dev libpython3.11-dev build-essential pkg-config git \
	ca-certificates libapriltag-dev libvisp-dev visp-images-data libboost-dev \
	libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri libopengl0 libosmesa6
# The pinned PyPI packages are listed once, in tools/pyproject.toml: [project] dependencies (what
# vigil needs at run time) and the `dev` extra (what `make test` needs). The `bench` extra is
# installed by `make bench` only.
PYPROJECT := tools/pyproject.toml
pins = $(shell python3 tools/pins.py $(PYPROJECT) $(1))

# Tests and tools read UTF-8 files whatever the machine's locale (a bare Debian has none set).
export PYTHONUTF8 := 1

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
# Everything the extension module is built from: a change of any of these rebuilds it; a change of
# Python sources alone does not (the package's Python files are used in place from tools/python).
RUST_SOURCES := $(shell find geom planner wholebody servo vision tools -type f \( -name '*.rs' -o -name 'Cargo.toml' \
	-o -name '*.c' -o -name '*.cpp' -o -name '*.h' \) -not -path '*/target/*' 2>/dev/null) Cargo.toml Cargo.lock

.PHONY: help setup toolchain apt venv py demo test lint rust-test py-test bench bench-deps figures clean

help:
	@echo "make demo   — set up, check the stack (vigil doctor) and run the demo"
	@echo "make test   — set up, then lint and run every Rust and Python test"
	@echo "make setup  — install Debian/PyPI packages and build the Python extension (idempotent)"
	@echo "make bench  — run the benchmarks (numbers go to bench/README.md)"
	@echo "make figures — walk the paper's scenes and redraw docs/img/paper/ (vigil figure paper)"

setup: toolchain apt venv py

# The Rust toolchain cannot come from Debian 12 (too old): check it first, before anything long.
toolchain:
	@tools/check-toolchain.sh

# Debian packages: apt-get only runs when one of them is missing.
apt: toolchain
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ -n "$(SUDO)" ] && ! command -v sudo >/dev/null; then \
	    echo "setup: missing Debian packages:$$missing" >&2; \
	    echo "setup: run as root (or install sudo): apt-get install$$missing" >&2; exit 1; \
	  fi; \
	  echo "setup: installing Debian packages:$$missing"; \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get update -qq; \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing >/dev/null; \
	fi

# The virtual environment and its pinned packages, re-installed when the pinned list changes.
venv: $(STAMP_PKGS)
$(STAMP_PKGS): $(PYPROJECT) tools/pins.py | apt
	@[ -x $(PY) ] || python3 -m venv $(VENV)
	@$(PIP) install -q --disable-pip-version-check $(call pins,run dev)
	@touch $@

# The extension module, rebuilt when a Rust, C or C++ source, a build script, a manifest or
# Cargo.lock changes. flock keeps concurrent builds into the same venv from installing over each other.
py: $(STAMP_EXT)
$(STAMP_EXT): $(STAMP_PKGS) $(RUST_SOURCES) $(PYPROJECT)
	@cd tools && flock $(CURDIR)/$(VENV)/.maturin.lock env VIRTUAL_ENV=$(CURDIR)/$(VENV) PATH=$(CURDIR)/$(VENV)/bin:$$PATH \
	  maturin develop --release -q >/dev/null 2>$(CURDIR)/$(VENV)/maturin.log \
	  || { cat $(CURDIR)/$(VENV)/maturin.log; exit 1; }
	@touch $@

VISP_DATA := /usr/share/visp-images-data/ViSP-images

demo: setup
	$(VENV)/bin/vigil doctor
	$(VENV)/bin/vigil check-scene datasets/scenes/*.toml
	$(VENV)/bin/vigil synth --start 4,0,180 --goal -2,3,-60 --landmark 0,0 --fov 30 --q 2.3
	@mkdir -p out/demo
	$(VENV)/bin/vigil synth --start 4,0,180 --goal -2,3,-60 --landmark 0,0 --fov 30 --q 2.3 --json > out/demo/synth.json
	$(VENV)/bin/vigil walk out/demo/synth.json -o out/demo/walk
	$(VENV)/bin/vigil figure q-effect -o out/demo/q-effect.png
	$(VENV)/bin/vigil figure synthesis-regions --fov 30 --q 2.3 -o out/demo/synthesis-regions.png
	$(VENV)/bin/vigil track $(VISP_DATA)/mbt/cube/image%04d.pgm --camera $(VISP_DATA)/mbt/cube.xml \
	  --model $(VISP_DATA)/mbt/cube.cao --init $(VISP_DATA)/mbt/cube.0.pos \
	  -o out/demo/cube-track.json --video out/demo/cube-track.mp4
	$(VENV)/bin/vigil plan datasets/scenes/two_landmarks.toml -o out/demo/plan.json --png out/demo/plan.png
	rm -rf out/demo/simulate
	$(VENV)/bin/vigil simulate datasets/scenes/two_landmarks.toml -o out/demo/simulate
	@echo "demo: the path, the whole-body walk (trajectory.npz, zmp.png, replay.mp4), figures,"
	@echo "      the cube's track.json and its overlay video are in out/demo/;"
	@echo "      the two-landmark closed loop (plan, walk, render, detect, servo) is in out/demo/simulate/:"
	@echo "      out/demo/simulate/camera.mp4 (head camera) and out/demo/simulate/outside.mp4"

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

STAMP_BENCH := $(VENV)/.vigil-bench-packages
STAMP_CPP   := target/sot_cpp/.built

bench: setup bench-deps $(STAMP_CPP)
	cargo bench --workspace
	$(PY) bench/sot_vs_pinocchio.py --rounds 7

# PyPI packages only the benchmarks use: the `bench` extra of tools/pyproject.toml.
bench-deps: $(STAMP_BENCH)
$(STAMP_BENCH): $(STAMP_PKGS) $(PYPROJECT)
	@$(PIP) install -q --disable-pip-version-check $(call pins,bench)
	@touch $@

# The C++ stack-of-tasks baseline (Pinocchio's C++ API + Eigen from the bench extra's wheels).
$(STAMP_CPP): $(STAMP_BENCH) bench/sot_cpp/sot_pinocchio.cpp bench/sot_cpp/build.sh
	bench/sot_cpp/build.sh $(VENV) target/sot_cpp
	@touch $@

# The paper-style figures of docs/img/paper/: each scene walked (vigil simulate), then drawn.
PAPER_SCENES := paper_fig7_hard two_landmarks four_landmarks paper_fig6_three_landmarks \
  fig9_columns fig10_wide_fov paper_fig11_closet_wall paper_fig12_closet_screen

figures: setup
	@for s in $(PAPER_SCENES); do \
	  rm -rf out/figures/$$s; \
	  $(VENV)/bin/vigil simulate datasets/scenes/$$s.toml -o out/figures/$$s --no-video --no-rerun --quiet; \
	  $(VENV)/bin/vigil figure paper datasets/scenes/$$s.toml out/figures/$$s -o docs/img/paper/$$s; \
	done

clean:
	rm -rf $(STAMP_PKGS) $(STAMP_EXT) target
