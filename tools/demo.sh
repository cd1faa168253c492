#!/usr/bin/env bash
# The main job: sets up, builds, and shows what fivebar-mesh does so far. It grows with every issue
# into the full demo (services on loopback, planning, execution, logging, replay, report).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
"$root/tools/build.sh" -DFIVEBAR_BUILD_TESTS=OFF
fivebar="${FIVEBAR_BUILD_DIR:-$root/build}/bin/fivebar"
"$fivebar" --version

echo
echo "== The four working modes of DexTAR at the start and goal points of the thesis moves (mm, deg)"
for point in "0 330" "-20 40" "280 -70" "-150 225" "150 225" "-308 -55" "308 -55" "-180 300" "180 300"; do
  # shellcheck disable=SC2086
  "$fivebar" ik $point --mm --deg
done

echo
echo "== Direct kinematics of the DESIGN.md reference configurations (deg -> mm)"
"$fivebar" dk 106.378 73.622 --deg --mm
"$fivebar" dk 28.383 151.617 --deg --mm
