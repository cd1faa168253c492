#!/usr/bin/env bash
# Configures and builds fivebar-mesh into build/ (or $FIVEBAR_BUILD_DIR). Arguments go to cmake's
# configure step; $FIVEBAR_TARGETS (space separated) limits the build to those targets.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${FIVEBAR_BUILD_DIR:-$root/build}
launcher=()
# ccache, when installed, makes rebuilds in other checkouts of the tree cheap (paths relative to root).
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$root}
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$root" -B "$build_dir" "${launcher[@]}" "$@" >/dev/null
targets=()
for target in ${FIVEBAR_TARGETS:-}; do targets+=(--target "$target"); done
cmake --build "$build_dir" -j"$(nproc)" "${targets[@]}"
