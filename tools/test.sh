#!/usr/bin/env bash
# Sets up, builds with warnings as errors, and runs every test. Exit status 0 only when all pass.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
"$root/tools/build.sh" -DFIVEBAR_WERROR=ON -DFIVEBAR_BUILD_TESTS=ON -DFIVEBAR_REQUIRE_FASTDDS=ON
export CYCLONEDDS_URI="file://$root/deploy/cyclonedds/loopback.xml"
cd "${FIVEBAR_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j"$(nproc)" --timeout 600
