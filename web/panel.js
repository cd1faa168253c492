// The control panel: live views of the mesh and its actions, all through fivebar-bridge's
// WebSocket (services/README.md, "fivebar-bridge: channels" and "the control panel").
import { FoxgloveConnection } from "./foxglove.js";

const ROBOT = "fivebar/bridge/robot_2d";
const TRACKING = "fivebar/bridge/tracking_error";
const HEALTH = "fivebar/bridge/service_health";
const EXECUTION = "fivebar/bridge/execution";
const ENVIRONMENT = "fivebar/bridge/environment";
const PLOT_SECONDS = 10;         // history shown in the plots [s]
const KEPT_LATENCIES = 20000;    // latency samples kept for the figures
const RECONNECT_MS = 2000;

const $ = (id) => document.getElementById(id);
const deg = (rad) => (rad * 180) / Math.PI;

const live = {
  robot: null,          // last robot_2d message
  execution: null,      // last execution message
  environment: null,    // last environment message of the robot drawn
  plan: null,           // last plan answered ok (with plan_id, tool_path)
  goal: null,           // last goal clicked [m]
  arrivals: [],         // source timestamps [ms] of robot_2d messages not drawn yet
  dirty: true,          // something to draw
};
const history = { t: [], q1: [], q3: [], qd1: [], qd3: [], tau1: [], tau3: [], e1: [], e3: [] };
const stats = { latencies: [], frames: [], messages: 0 };
let view = null;        // world <-> canvas transform, from the robot's geometry
let connection = null;

// ------------------------------------------------------------------ geometry and drawing
const distance = (a, b) => Math.hypot(a.x - b.x, a.y - b.y);

/// The view of a robot: centred above its bases so that the centre is inside the workspace.
function makeView(robot, canvas) {
  const [o1, o2] = robot.base;
  const [p1, d1, p2, d2] = robot.links.map(([a, b]) => distance(a, b));
  const reach = Math.max(p1 + d1, p2 + d2);
  const centre = { x: (o1.x + o2.x) / 2, y: (o1.y + o2.y) / 2 + 0.48 * reach };
  const scale = canvas.width / (2 * 1.15 * reach);  // px per m
  const arms = [{ o: o1, min: Math.abs(p1 - d1), max: p1 + d1 },
                { o: o2, min: Math.abs(p2 - d2), max: p2 + d2 }];
  const v = {
    robotId: robot.robot_id, centre, scale, canvas,
    toCanvas: (p) => [(p.x - centre.x) * scale + canvas.width / 2,
                      canvas.height / 2 - (p.y - centre.y) * scale],
    toWorld: (px, py) => ({ x: (px - canvas.width / 2) / scale + centre.x,
                            y: (canvas.height / 2 - py) / scale + centre.y }),
  };
  // The points both arms reach (annuli around O1 and O2), drawn once.
  v.background = document.createElement("canvas");
  v.background.width = canvas.width;
  v.background.height = canvas.height;
  const context = v.background.getContext("2d");
  const image = context.createImageData(canvas.width, canvas.height);
  for (let py = 0; py < canvas.height; ++py) {
    for (let px = 0; px < canvas.width; ++px) {
      const p = v.toWorld(px, py);
      const reached = arms.every((arm) => {
        const r = distance(p, arm.o);
        return r >= arm.min && r <= arm.max;
      });
      const i = 4 * (py * canvas.width + px);
      image.data.set(reached ? [225, 238, 252, 255] : [250, 250, 250, 255], i);
    }
  }
  context.putImageData(image, 0, 0);
  return v;
}

function line(context, points) {
  context.beginPath();
  points.forEach(([x, y], i) => (i === 0 ? context.moveTo(x, y) : context.lineTo(x, y)));
  context.stroke();
}

function drawObstacles(context) {
  if (!live.environment) return;
  context.fillStyle = "rgba(90, 90, 100, 0.55)";
  for (const obstacle of live.environment.obstacles) {
    context.beginPath();
    if (obstacle.shape === "circle") {
      const [x, y] = view.toCanvas(obstacle.center);
      context.arc(x, y, obstacle.radius * view.scale, 0, 2 * Math.PI);
    } else if (obstacle.shape === "box") {
      const [hx, hy] = obstacle.half_extent;
      const c = Math.cos(obstacle.angle), s = Math.sin(obstacle.angle);
      [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]].forEach(([u, w], i) => {
        const [x, y] = view.toCanvas({ x: obstacle.center.x + c * u - s * w,
                                       y: obstacle.center.y + s * u + c * w });
        i === 0 ? context.moveTo(x, y) : context.lineTo(x, y);
      });
    } else {
      obstacle.vertices.forEach((p, i) => {
        const [x, y] = view.toCanvas(p);
        i === 0 ? context.moveTo(x, y) : context.lineTo(x, y);
      });
    }
    context.closePath();
    context.fill();
  }
}

function drawRobot(context, robot) {
  const distalColour = { free: "#1f6feb", restricted: "#d29922", blocked: "#d1242f" };
  context.lineCap = "round";
  robot.links.forEach(([a, b], i) => {
    context.lineWidth = i % 2 === 0 ? 9 : 6;
    context.strokeStyle = i % 2 === 0 ? "#30363d" : distalColour[robot.interference] ?? "#1f6feb";
    line(context, [view.toCanvas(a), view.toCanvas(b)]);
  });
  context.fillStyle = "#30363d";
  for (const motor of robot.base) {
    const [x, y] = view.toCanvas(motor);
    context.fillRect(x - 10, y - 10, 20, 20);
  }
  context.fillStyle = "#fff";
  for (const elbow of robot.elbows) {
    const [x, y] = view.toCanvas(elbow);
    context.beginPath();
    context.arc(x, y, 4, 0, 2 * Math.PI);
    context.fill();
  }
  if (robot.desired_tool) {
    const [x, y] = view.toCanvas(robot.desired_tool);
    context.strokeStyle = "#2da44e";
    context.lineWidth = 2;
    context.beginPath();
    context.arc(x, y, 8, 0, 2 * Math.PI);
    context.stroke();
  }
  const [x, y] = view.toCanvas(robot.tool);
  context.fillStyle = "#d1242f";
  context.beginPath();
  context.arc(x, y, 5, 0, 2 * Math.PI);
  context.fill();
}

function drawWorkspace() {
  const canvas = $("workspace");
  const context = canvas.getContext("2d");
  context.drawImage(view.background, 0, 0);
  drawObstacles(context);
  if (live.plan) {
    context.strokeStyle = "#8250df";
    context.lineWidth = 2;
    context.setLineDash([6, 4]);
    line(context, live.plan.tool_path.map(([px, py]) => view.toCanvas({ x: px, y: py })));
    context.setLineDash([]);
  }
  if (live.goal) {
    const [x, y] = view.toCanvas(live.goal);
    context.strokeStyle = "#8250df";
    context.lineWidth = 2;
    line(context, [[x - 8, y - 8], [x + 8, y + 8]]);
    line(context, [[x - 8, y + 8], [x + 8, y - 8]]);
  }
  drawRobot(context, live.robot);
}

// ------------------------------------------------------------------ plots
const COLOURS = ["#1f6feb", "#d1242f"];

/// A plot of the history; its vertical range spans at least minSpan (encoder noise stays small).
function drawPlot(canvas, title, minSpan, series) {
  const context = canvas.getContext("2d");
  const { width, height } = canvas;
  context.clearRect(0, 0, width, height);
  context.fillStyle = "#222";
  context.font = "12px system-ui";
  context.fillText(title, 6, 14);
  const t = history.t;
  if (t.length < 2) return;
  const tEnd = t[t.length - 1];
  let low = Infinity, high = -Infinity;
  for (const values of series) {
    for (const v of values) {
      if (v < low) low = v;
      if (v > high) high = v;
    }
  }
  if (high - low < minSpan) {
    const middle = (high + low) / 2;
    low = middle - minSpan / 2;
    high = middle + minSpan / 2;
  }
  const margin = 0.1 * (high - low);
  low -= margin; high += margin;
  const x = (time) => ((time - (tEnd - PLOT_SECONDS)) / PLOT_SECONDS) * width;
  const y = (v) => height - 4 - ((v - low) / (high - low)) * (height - 24);
  context.fillText(`${high.toFixed(1)}`, width - 50, 14);
  context.fillText(`${low.toFixed(1)}`, width - 50, height - 6);
  series.forEach((values, k) => {
    context.strokeStyle = COLOURS[k];
    context.lineWidth = 1.5;
    context.beginPath();
    for (let i = 0; i < values.length; ++i) {
      i === 0 ? context.moveTo(x(t[i]), y(values[i])) : context.lineTo(x(t[i]), y(values[i]));
    }
    context.stroke();
  });
}

function drawPlots() {
  drawPlot($("plot-position"), "position q1 (blue), q3 (red) [deg]", 10, [history.q1, history.q3]);
  drawPlot($("plot-velocity"), "velocity [deg/s]", 100, [history.qd1, history.qd3]);
  drawPlot($("plot-effort"), "torque [N m]", 2, [history.tau1, history.tau3]);
  drawPlot($("plot-error"), "tracking error [deg]", 0.2, [history.e1, history.e3]);
}

function remember(robot, error) {
  const entries = { t: robot.stamp, q1: deg(robot.motors[0]), q3: deg(robot.motors[1]),
                    qd1: deg(robot.velocity[0]), qd3: deg(robot.velocity[1]),
                    tau1: robot.effort[0], tau3: robot.effort[1],
                    e1: error ? error.joint_error_deg[0] : 0, e3: error ? error.joint_error_deg[1] : 0 };
  for (const [key, value] of Object.entries(entries)) history[key].push(value);
  const tooOld = history.t.findIndex((time) => time >= robot.stamp - PLOT_SECONDS);
  if (tooOld > 0) for (const values of Object.values(history)) values.splice(0, tooOld);
}

// ------------------------------------------------------------------ live values
function showRobot(robot) {
  $("joint-q1").textContent = deg(robot.motors[0]).toFixed(2);
  $("joint-q3").textContent = deg(robot.motors[1]).toFixed(2);
  $("working-mode").textContent = robot.working_mode;
  $("interference").textContent = robot.interference;
  $("tool").textContent = `${(robot.tool.x * 1000).toFixed(1)}, ${(robot.tool.y * 1000).toFixed(1)}`;
  $("robot-id").textContent = robot.robot_id;
  if (!live.execution) $("exec-state").textContent = robot.state;
}

function showExecution(status) {
  $("exec-state").textContent = status.state;
  $("progress").value = status.progress;
  const result = status.last_result === "none" ? "–"
      : `${status.last_result} (command ${status.last_command_id})` +
        (status.message ? `: ${status.message}` : "");
  $("last-result").textContent = result;
  $("control").textContent = status.control || "free";
}

function showHealth(health) {
  const table = $("services");
  table.replaceChildren(...health.services.map((s) => {
    const row = document.createElement("tr");
    row.className = s.alive ? "" : "down";
    for (const text of [s.service_name, s.state, s.alive ? `${s.age.toFixed(1)} s` : "gone",
                        s.message]) {
      const cell = document.createElement("td");
      cell.textContent = text;
      row.append(cell);
    }
    return row;
  }));
}

function receive(topic, message, timestampNs) {
  if (topic === ROBOT) {
    ++stats.messages;
    live.arrivals.push(Number(timestampNs) / 1e6);
    live.robot = message;
    if (!view || view.robotId !== message.robot_id) view = makeView(message, $("workspace"));
    showRobot(message);
    live.dirty = true;
  } else if (topic === TRACKING) {
    if (live.robot && live.robot.sequence_number === message.sequence_number) {
      remember(live.robot, message);
    }
  } else if (topic === EXECUTION) {
    live.execution = message;
    showExecution(message);
  } else if (topic === HEALTH) {
    showHealth(message);
  } else if (topic === ENVIRONMENT) {
    if (!live.robot || message.robot_id === live.robot.robot_id) live.environment = message;
    live.dirty = true;
  }
}

// ------------------------------------------------------------------ frames and figures
function frame() {
  const now = performance.timeOrigin + performance.now();
  stats.frames.push(now);
  if (stats.frames.length > 600) stats.frames.shift();
  if (live.dirty && view && live.robot) {
    drawWorkspace();
    drawPlots();
    for (const sent of live.arrivals) stats.latencies.push(now - sent);
    if (stats.latencies.length > KEPT_LATENCIES) stats.latencies.splice(0, KEPT_LATENCIES / 2);
    live.arrivals = [];
    live.dirty = false;
  }
  requestAnimationFrame(frame);
}

function percentile(sorted, p) {
  return sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))] : null;
}

/// The figures the bench reads: latency from a joint state's DDS source timestamp to the frame
/// that drew it [ms], frame rate over the last frames [Hz].
window.fivebarPanel = {
  stats() {
    const sorted = [...stats.latencies].sort((a, b) => a - b);
    const f = stats.frames;
    const fps = f.length > 1 ? ((f.length - 1) * 1000) / (f[f.length - 1] - f[0]) : 0;
    return { samples: sorted.length, messages: stats.messages, p50_ms: percentile(sorted, 0.5),
             p99_ms: percentile(sorted, 0.99), max_ms: sorted[sorted.length - 1] ?? null, fps };
  },
  resetStats() { stats.latencies = []; stats.frames = []; },
};

// ------------------------------------------------------------------ actions
function showReply(element, text, refused) {
  element.textContent = text;
  element.classList.toggle("refused", refused);
}

async function plan(event) {
  if (!connection?.canAct || !view) return;
  const canvas = event.currentTarget;
  const px = (event.offsetX * canvas.width) / canvas.clientWidth;
  const py = (event.offsetY * canvas.height) / canvas.clientHeight;
  live.goal = view.toWorld(px, py);
  live.plan = null;
  live.dirty = true;
  const status = $("plan-status");
  status.dataset.goal = `${live.goal.x},${live.goal.y}`;
  $("execute").disabled = true;
  showReply(status, `planning to ${(live.goal.x * 1000).toFixed(0)}, ${(live.goal.y * 1000).toFixed(0)} mm`, false);
  try {
    const reply = await connection.call("fivebar/plan", {
      robot_id: live.robot.robot_id, goal: [live.goal.x, live.goal.y],
      method: $("method").value, goal_mode: $("goal-mode").value });
    if (reply.status === "ok") {
      live.plan = reply;
      $("execute").disabled = false;
      showReply(status, `ok: ${reply.duration.toFixed(3)} s, ${reply.start_mode} -> ${reply.goal_mode}, ` +
                        `${reply.method} (planned in ${reply.planning_time.toFixed(3)} s)`, false);
    } else {
      showReply(status, `${reply.status}: ${reply.message}`, true);
    }
  } catch (error) {
    showReply(status, `refused: ${error.message}`, true);
  }
  live.dirty = true;
}

async function act(service, request) {
  const reply = $("action-reply");
  try {
    const ack = await connection.call(service, request);
    showReply(reply, ack.accepted ? `${service}: accepted (command ${ack.command_id})`
                                  : `${service}: refused: ${ack.reason}`, !ack.accepted);
    return ack.accepted;
  } catch (error) {
    showReply(reply, `${service}: ${error.message}`, true);
    return false;
  }
}

async function execute() {
  if (!live.plan) return;
  $("execute").disabled = true;  // the plan starts where the robot was: once
  await act("fivebar/execute", { plan_id: live.plan.plan_id });
}

function robotRequest() {
  return { robot_id: live.robot ? live.robot.robot_id : "" };
}

// ------------------------------------------------------------------ connection
function connect() {
  const status = $("connection");
  connection = new FoxgloveConnection(`ws://${location.host}/`,
                                      [ROBOT, TRACKING, HEALTH, EXECUTION, ENVIRONMENT], {
    open() {
      status.textContent = "live";
      status.className = "live";
      for (const id of ["actions", "estop"]) $(id).hidden = !connection.canAct;
    },
    close() {
      status.textContent = "connection lost: reconnecting";
      status.className = "lost";
      setTimeout(connect, RECONNECT_MS);
    },
    status(message) { $("action-reply").textContent = message; },
    message: receive,
  });
}

$("workspace").addEventListener("click", plan);
$("execute").addEventListener("click", execute);
$("stop").addEventListener("click", () => act("fivebar/stop", robotRequest()));
$("hold").addEventListener("click", () => act("fivebar/hold", robotRequest()));
$("reset").addEventListener("click", () => act("fivebar/reset", robotRequest()));
$("estop").addEventListener("click", () => act("fivebar/estop", robotRequest()));
connect();
requestAnimationFrame(frame);
