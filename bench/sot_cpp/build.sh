#!/usr/bin/env bash
# Builds the C++ stack-of-tasks baseline (sot_pinocchio.cpp) twice, against the Pinocchio, Boost,
# urdfdom and Eigen headers and libraries the `bench` extra of tools/pyproject.toml installs into
# the virtual environment (PyPI `pin` and its `cmeel-*` wheels, under cmeel.prefix/):
#   OUT/sot_pinocchio_native   -O3 -march=native
#   OUT/sot_pinocchio_generic  -O3 (x86-64 baseline, as vigil's release build, which picks its
#                              AVX2 kernels at run time)
# Pinocchio's algorithms are compiled from its headers in this translation unit (no
# PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION), so both get the flags above; only the MJCF parser
# comes from libpinocchio_parsers, which shares Pinocchio's Model and Data with this program:
# EIGEN_MAX_ALIGN_BYTES=16 keeps Eigen's object layout, and EIGEN_MALLOC_ALREADY_ALIGNED=1 its
# heap allocator (plain malloc), the same as in that library (built for the x86-64 baseline)
# when AVX is enabled; without them the -march=native build frees the library's blocks wrongly.
#
#   bench/sot_cpp/build.sh [VENV] [OUT]        (defaults: .venv, target/sot_cpp)
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
venv=${1:-$repo/.venv}
out=${2:-$repo/target/sot_cpp}
python=$venv/bin/python
[ -x "$python" ] || { echo "build.sh: no Python at $python (run make setup)" >&2; exit 1; }
prefix=$("$python" -c 'import cmeel; print(cmeel.__path__[0] + "/../cmeel.prefix")' 2>/dev/null) \
  || { echo "build.sh: cmeel is not installed in $venv (make bench-deps installs it)" >&2; exit 1; }
prefix=$(cd "$prefix" && pwd)
for need in include/pinocchio/parsers/mjcf.hpp include/eigen3/Eigen/Core \
  include/urdfdom_headers/urdf_model/model.h lib/libpinocchio_parsers.so; do
  [ -e "$prefix/$need" ] || {
    echo "build.sh: $prefix/$need is missing: install the bench extra (make bench-deps)" >&2
    exit 1
  }
done
command -v "${CXX:-g++}" >/dev/null || { echo "build.sh: no C++ compiler (apt-get install g++)" >&2; exit 1; }

mkdir -p "$out"
flags=(-std=c++17 -Wno-deprecated-declarations -DNDEBUG -DEIGEN_MAX_ALIGN_BYTES=16
  -DEIGEN_MALLOC_ALREADY_ALIGNED=1
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
  -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3
  -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0
  -I"$prefix/include" -I"$prefix/include/eigen3" -I"$prefix/include/urdfdom_headers")
libs=(-L"$prefix/lib" -Wl,-rpath,"$prefix/lib" -lpinocchio_parsers -lpinocchio_default)
build() {
  local name=$1
  shift
  local target=$out/sot_pinocchio_$name
  if [ "$target" -nt "$here/sot_pinocchio.cpp" ] && [ "$target" -nt "$0" ]; then return; fi
  echo "build.sh: compiling $target ($*)"
  "${CXX:-g++}" "${flags[@]}" "$@" "$here/sot_pinocchio.cpp" -o "$target.tmp" "${libs[@]}"
  mv "$target.tmp" "$target"
}
build native -O3 -march=native
build generic -O3
