#!/usr/bin/env bash
# The main job: sets up, builds, and shows what fivebar-mesh does so far. It grows with every issue
# into the full demo (services on loopback, planning, execution, logging, replay, report).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
FIVEBAR_TARGETS="fivebar fivebar-envd fivebar-plannerd fivebar-execd fivebar-logd fivebar-bridge" "$root/tools/build.sh"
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
echo "== The mesh on loopback: envd, plannerd, execd (a simulated DexTAR), logd recording the run and"
echo "   the Foxglove bridge (watch live: Foxglove, Open connection, ws://127.0.0.1:${FIVEBAR_DEMO_BRIDGE_PORT:-8765})"
export CYCLONEDDS_URI="file://$root/deploy/cyclonedds/loopback.xml"
domain=${FIVEBAR_DEMO_DOMAIN:-42}
bin="${FIVEBAR_BUILD_DIR:-$root/build}/bin"
report="$out/report"
rm -rf "$report" "$out/runs"
mkdir -p "$report" "$out/runs"
pids=()
stop_services() { for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done; pids=(); }
trap stop_services EXIT
"$bin/fivebar-logd" --domain "$domain" --dir "$out/runs" 2>"$out/logd.log" &
pids+=($!)
# The demo's obstacle sets and versions stay in out/ (a lab's envd keeps them in /var/lib/fivebar).
rm -rf "$out/envd-state"
"$bin/fivebar-envd" --domain "$domain" --robot dextar --state-dir "$out/envd-state" --cache-dir "$out/cache" \
  2>"$out/envd.log" &
pids+=($!)
"$bin/fivebar-plannerd" --domain "$domain" --robot dextar 2>"$out/plannerd.log" &
pids+=($!)
# A plant unlike the controller's model, as a real robot is: 10 % heavier links, friction the
# controller underestimates, 2^17-count encoders with noise.
"$bin/fivebar-execd" --domain "$domain" --robot dextar --mass-scale 1.1 --inertia-scale 1.1 \
  --viscous-friction 0.05 --coulomb-friction 0.3 --viscous-compensation 0.04 --encoder-counts 131072 \
  --encoder-noise 0.5 --seed 7 2>"$out/execd.log" &
pids+=($!)
bridge_port=${FIVEBAR_DEMO_BRIDGE_PORT:-8765}
"$bin/fivebar-bridge" --domain "$domain" --port "$bridge_port" 2>"$out/bridge.log" &
pids+=($!)
mesh=(--domain "$domain" --wait 20)
# Each move: the robot is brought to the move's start (in the mode given), then the move is planned
# by plannerd from where the robot is and executed; the JSON of both go into the report.
run_move() {
  local name=$1 start=$2 start_mode=$3; shift 3
  "$fivebar" execute "${mesh[@]}" --goal "$start" --mm --goal-mode "$start_mode" --json >"$report/$name.position.json"
  "$fivebar" plan "${mesh[@]}" --from-current --mm "$@" --json >"$report/$name.plan.json"
  "$fivebar" execute "${mesh[@]}" --trajectory "$report/$name.plan.json" --json >"$report/$name.execute.json"
  python3 - "$report/$name" "$name" <<'PY'
import json, sys
plan, run = (json.load(open(sys.argv[1] + suffix)) for suffix in (".plan.json", ".execute.json"))
print("%s: %s %.3f s (%s to %s), executed: %s, max tracking error %.3f / %.3f deg" % (
    sys.argv[2], plan["method"], plan["duration"], plan["start_mode"], plan["goal_mode"], run["result"],
    *(e * 57.29577951308232 for e in run["max_tracking_error"])))
PY
}
run_move move1 -20,40 any --goal 280,-70
run_move move2 -150,225 -- --goal 150,225
run_move move2_quick -150,225 -- --goal 150,225 --search quick
run_move move3 -308,-55 -- --goal 308,-55
run_move circle -155,-70 -+ --circle -230,-70,75

echo
echo "== The control panel (http://127.0.0.1:$bridge_port/) in headless chromium: screenshots in out/panel"
panel_shot() {  # scenario, screenshot name
  node "$out/panel_js/check_panel.mjs" --url "http://127.0.0.1:$bridge_port/" --scenario "$1" \
    --screenshot "$out/panel/$2.png" | tail -n 1
}
mkdir -p "$out/panel_js" "$out/panel"
cp "$root"/tests/browser/{package.json,package-lock.json,check_panel.mjs} "$out/panel_js/"
if [ -x /usr/bin/chromium ] && (cd "$out/panel_js" && npm ci --no-audit --no-fund --loglevel=error); then
  panel_shot load 1_live || true
  panel_shot refusal 2_refused || true
  panel_shot plan-execute 3_planned_and_executed || true
  "$fivebar" execute "${mesh[@]}" --goal 20,330 --mm >/dev/null
  # Slowly: the e-stop turns the drives off and the simulated arms coast on from their speed.
  "$fivebar" execute "${mesh[@]}" --circle 0,330,20 --mm --repeat --max-velocity 0.5 >/dev/null 2>&1 &
  circle=$!
  panel_shot estop 4_estop || true
  kill "$circle" 2>/dev/null || true
  wait "$circle" 2>/dev/null || true
  "$fivebar" reset "${mesh[@]}"
  # The plan form's limits (the plan under 0.5 rad/s drawn on the workspace and the joint map,
  # after an absurd jerk limit refused), a jog, then the tool in the restricted band.
  panel_shot limits 5_limits_and_plan_on_the_joint_map || true
  panel_shot jog 6_jog || true
  "$fivebar" execute "${mesh[@]}" --goal 0,255 --mm --goal-mode -+ >/dev/null
  panel_shot load 7_restricted_band || true
else
  echo "panel screenshots skipped: no /usr/bin/chromium or npm ci of tests/browser failed"
fi
"$fivebar" monitor --domain "$domain" --once
"$fivebar" status --domain "$domain"
stop_services
trap - EXIT

echo
echo "== The run log: what logd recorded, the run's plots, and a replay into the 'replay' partition"
shopt -s nullglob
run_logs=("$out"/runs/*.mcap "$out"/runs/*.db3)
shopt -u nullglob
run_log=$(ls -t "${run_logs[@]}" | head -n 1)
"$fivebar" log info "$run_log"
"$fivebar" log info "$run_log" --json >"$report/run_log.json"
"$fivebar" log plot "$run_log" --png "$report/run.png" --deg
"$fivebar" replay "$run_log" --domain "$domain" --rate max --json | tee "$report/replay.json"

bridge_served=$(grep -o "serving ws://[^ ]*" "$out/bridge.log" | head -n 1 || true)
python3 - "$report" "$run_log" "$out" "${bridge_served:-not started (see out/bridge.log)}" <<'PY'
import json, os, sys
report, run_log, out, bridge = sys.argv[1:]
deg = 57.29577951308232
rows = []
for name, what in (("move1", "thesis move 1: (-20, 40) to (280, -70) mm"),
                   ("move2", "thesis move 2: (-150, 225) to (150, 225) mm"),
                   ("move2_quick", "thesis move 2, `--search quick`"),
                   ("move3", "thesis move 3: (-308, -55) to (308, -55) mm"),
                   ("circle", "150 mm circle at (-230, -70) mm")):
    plan = json.load(open(os.path.join(report, name + ".plan.json")))
    run = json.load(open(os.path.join(report, name + ".execute.json")))
    errors = " / ".join("%.3f" % (e * deg) for e in run["max_tracking_error"])
    rows.append("| %s | %s | %.3f | %s to %s | %.4f | %s | %.3f | %s |" % (
        what, plan["method"], plan["duration"], plan["start_mode"], plan["goal_mode"],
        plan["planning_time"], run["result"], run["duration"], errors))
log = json.load(open(os.path.join(report, "run_log.json")))
replay = json.load(open(os.path.join(report, "replay.json")))
topics = "\n".join("| %s | %s | %d |" % (t["name"], t["type"], t["count"]) for t in log["topics"])
text = f"""# fivebar-mesh demo run

Four services on loopback (domain {os.environ.get("FIVEBAR_DEMO_DOMAIN", "42")}): fivebar-envd, fivebar-plannerd, fivebar-execd
(simulated DexTAR with 10 % mass and inertia mismatch, friction and 2^17-count encoders; computed-torque
control at 1 kHz) and fivebar-logd. Each move was planned by plannerd from where the robot was, then executed.

| move | method | planned duration (s) | modes | planning time (s) | result | executed (s) | max tracking error q1 / q3 (deg) |
| --- | --- | --- | --- | --- | --- | --- | --- |
{chr(10).join(rows)}

Thesis reference (DESIGN.md §4): tracking error of the real robot 0.7 deg at most.

## Run log

`{os.path.relpath(run_log, out)}`: {log["duration"]:.1f} s, {log["lost"]} lost samples.

| topic | type | messages |
| --- | --- | --- |
{topics}

Replayed at maximum speed into the `replay` partition: {json.dumps(replay)}

![run](run.png)

## Open it in Foxglove (or Lichtblick)

- The run: File, Open local file, `{os.path.abspath(run_log)}` (MCAP: the topics' IDL schemas inside,
  messages in CDR); a Plot panel of `fivebar/joint_state.position[0]` and `.position[1]`.
- Live: this demo's fivebar-bridge was {bridge}. Run the mesh again (this script, or the services by
  hand with `fivebar-bridge --domain N`) and in Foxglove: Open connection, Foxglove WebSocket,
  `ws://127.0.0.1:8765`; Raw Messages of `fivebar/bridge/robot_2d`, a Plot of `fivebar/bridge/tracking_error`.

## Pictures

- The run, per motor: position, velocity, torque and tracking error (`run.png`, above).
- Thesis moves 1-4 planned by every method: `../thesis/thesis.md` and `../thesis/move1.png` ... `move4.png`.
- Workspaces: `../workspace_dextar.png`, `../workspace_rp5ah.png`, `../workspace_dextar_move4.png`.
"""
open(os.path.join(report, "report.md"), "w").write(text)
PY

echo
echo "main job done: outputs in $out, the run's report in $report/report.md"
