#!/usr/bin/env bash
# Configures and builds fivebar-mesh into build/ (or $FIVEBAR_BUILD_DIR). Extra args go to cmake.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${FIVEBAR_BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build_dir" "$@" >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
