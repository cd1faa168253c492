#!/usr/bin/env bash
# The main job: sets up, builds, and shows what fivebar-mesh does so far. It grows with every issue
# into the full demo (services on loopback, planning, execution, logging, replay, report).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
FIVEBAR_TARGETS="fivebar" "$root/tools/build.sh"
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

echo
echo "== Dynamics at (0, 330) mm in -+ moving motor 1 at 90 deg/s, accelerating at 1000 deg/s^2"
"$fivebar" dynamics --q 106.378,73.622 --qd 90,0 --qdd 1000,0 --deg

out="$root/out"
mkdir -p "$out"
echo
echo "== Workspace areas (1 mm grid over the 1 deg joint-space map), DexTAR then RP-5AH"
"$fivebar" workspace --area
"$fivebar" workspace --area --robot rp5ah
"$fivebar" workspace --export-map "$out/dextar_map.json"
"$fivebar" workspace --png "$out/workspace_dextar.png"
"$fivebar" workspace --png "$out/workspace_dextar_move4.png" --obstacles "$root/deploy/obstacles/move4.yaml"
"$fivebar" workspace --png "$out/workspace_rp5ah.png" --robot rp5ah

echo
echo "== A* paths of thesis move 4 among the obstacles of deploy/obstacles/move4.yaml"
"$fivebar" path --from -180,300 --to 180,300 --mm --deg --obstacles "$root/deploy/obstacles/move4.yaml"

echo
echo "== Thesis moves 1-4 planned with our methods, beside the thesis's figures"
"$fivebar" bench thesis --out "$out/thesis"

echo
echo "main job done: outputs in $out"
