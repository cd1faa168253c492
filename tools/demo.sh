#!/usr/bin/env bash
# The main job: sets up, builds, and shows what fivebar-mesh does so far. It grows with every issue
# into the full demo (services on loopback, planning, execution, logging, replay, report).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
FIVEBAR_TARGETS="fivebar fivebar-envd fivebar-plannerd fivebar-execd" "$root/tools/build.sh"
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
echo "== The mesh on loopback: fivebar-envd and fivebar-plannerd, thesis moves 1-3 planned through DDS"
export CYCLONEDDS_URI="file://$root/deploy/cyclonedds/loopback.xml"
domain=${FIVEBAR_DEMO_DOMAIN:-42}
bin="${FIVEBAR_BUILD_DIR:-$root/build}/bin"
pids=()
stop_services() { for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done; }
trap stop_services EXIT
"$bin/fivebar-envd" --domain "$domain" --robot dextar --cache-dir "$out/cache" 2>"$out/envd.log" &
pids+=($!)
"$bin/fivebar-plannerd" --domain "$domain" --robot dextar 2>"$out/plannerd.log" &
pids+=($!)
# Joint starts: the IK of each move's start point in a mode that is free there.
for move in "1 -20,40 280,-70" "2 -150,225 150,225" "3 -308,-55 308,-55"; do
  read -r number from to <<<"$move"
  start=$("$fivebar" ik ${from/,/ } --mm --json | python3 -c '
import json, sys
solutions = [s for s in json.load(sys.stdin)["solutions"] if s["valid"] and s["state"] == "free"]
print("%.12g,%.12g" % tuple(solutions[0]["q"]))')
  echo "move $number: from $from mm (joints $start rad) to $to mm"
  "$fivebar" plan --domain "$domain" --wait 20 --start="$start" --goal "$to" --mm
done
echo "executed on the simulated DexTAR (fivebar-execd): from where the robot is to (50, 300) mm"
"$bin/fivebar-execd" --domain "$domain" --robot dextar 2>"$out/execd.log" &
pids+=($!)
"$fivebar" execute --domain "$domain" --wait 20 --goal 50,300 --mm
"$fivebar" monitor --domain "$domain" --once
"$fivebar" status --domain "$domain"
stop_services
trap - EXIT

echo
echo "== The 150 mm circle of thesis 7.2.6 followed in -+ (offline planner, same code as plannerd)"
"$fivebar" plan --offline --from -155,-70 --circle -230,-70,75 --mm --start-mode -+

echo
echo "main job done: outputs in $out"
