#!/usr/bin/env bash
# Configures and builds fivebar-mesh into build/ (or $FIVEBAR_BUILD_DIR). Arguments go to cmake's
# configure step; $FIVEBAR_TARGETS (space separated) limits the build to those targets.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${FIVEBAR_BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build_dir" "$@" >/dev/null
targets=()
for target in ${FIVEBAR_TARGETS:-}; do targets+=(--target "$target"); done
cmake --build "$build_dir" -j"$(nproc)" "${targets[@]}"
