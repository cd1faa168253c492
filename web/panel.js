// The control panel: live views of the mesh and its actions, all through fivebar-bridge's
// WebSocket (services/README.md, "fivebar-bridge: channels" and "the control panel").
// Drawing (issue 23's frame budget): what changes seldom (the reachable area, the obstacles, the
// plan, the joint map's picture) is drawn on canvases of its own only when it changes; a frame,
// only when new data came, clears and draws the robot in its box on the canvas above the scene,
// moves the joint map's marker by a transform and scrolls the plots once a pixel has passed.
import { FoxgloveConnection } from "./foxglove.js";

const ROBOT = "fivebar/bridge/robot_2d";
const TRACKING = "fivebar/bridge/tracking_error";
const HEALTH = "fivebar/bridge/service_health";
const EXECUTION = "fivebar/bridge/execution";
const ENVIRONMENT = "fivebar/bridge/environment";
const JOINT_MAP = "fivebar/bridge/joint_map";
const PLOT_SECONDS = 10;         // history shown in the plots [s]
const PLOT_CAPACITY = 8192;      // samples the plots keep: 10 s at up to 800 Hz
const KEPT_LATENCIES = 20000;    // latency samples kept for the figures
const KEPT_FRAMES = 600;         // frame times kept for the frame rate
const RECONNECT_MS = 2000;
const JOG_GRAB_PX = 14;          // a press this close to the tool point drags it [canvas px]
const JOG_STEP_M = 0.015;        // longest jog step [m]
const JOG_REACHED_M = 0.003;     // a step's goal this close to the dragged point is it, and
                                 // the shortest step (the planner finds no path for < 1 mm) [m]
const JOG_MIN_INTERVAL_MS = 100; // at most 10 jog steps a second
const JOG_RUN_TIMEOUT_MS = 5000; // a step's motion that has not ended by then ends the jog

const $ = (id) => document.getElementById(id);
const deg = (rad) => (rad * 180) / Math.PI;

const live = {
  robot: null,          // last robot_2d message
  execution: null,      // last execution message
  environment: null,    // last environment message of the robot drawn
  jointMap: null,       // last joint map of the robot drawn, with its picture: {message, image}
  plan: null,           // last plan answered ok (with plan_id, tool_path)
  goal: null,           // last goal clicked [m]
  arrivals: [],         // source timestamps [ms] of robot_2d messages not drawn yet
  jog: null,            // while the tool point is dragged: {target, dragging, steps, moves, ...}
  clickTaken: false,    // the click that ends a drag of the tool plans nothing
  dirty: true,          // something to draw
};
// The layers drawn again before the next frame: the workspace's scene (reachable area,
// obstacles, plan, goal) and the joint map's (its picture and the plan's joint path).
const stale = { scene: true, map: true };
const stats = { latencies: [], arrivals: [], frames: [], drawing: [], messages: 0 };
let view = null;        // world <-> canvas transform, from the robot's geometry
let connection = null;

// ------------------------------------------------------------------ texts
const elements = new Map();
const shownTexts = new Map();
const element = (id) => {
  if (!elements.has(id)) elements.set(id, $(id));
  return elements.get(id);
};
/// Shows a text in element `id`, writing it only when it changed (a write costs style and layout).
function show(id, text) {
  if (shownTexts.get(id) === text) return;
  shownTexts.set(id, text);
  element(id).textContent = text;
}

// ------------------------------------------------------------------ geometry and drawing
const distance = (a, b) => Math.hypot(a.x - b.x, a.y - b.y);

/// An offscreen canvas of the size of `canvas`: a layer drawn seldom and blitted every frame.
function layerOf(canvas) {
  const layer = document.createElement("canvas");
  layer.width = canvas.width;
  layer.height = canvas.height;
  return layer;
}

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
    scene: $("workspace-scene"),
    drawn: null,  // the robot canvas' box drawn last frame: {x, y, width, height} [px]
  };
  // The points both arms reach (annuli around O1 and O2), drawn once.
  v.background = layerOf(canvas);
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

const DISTAL_COLOURS = { free: "#1f6feb", restricted: "#d29922", blocked: "#d1242f" };

function drawRobot(context, robot) {
  context.lineCap = "round";
  for (let i = 0; i < robot.links.length; ++i) {
    const [a, b] = robot.links[i];
    context.lineWidth = i % 2 === 0 ? 9 : 6;
    context.strokeStyle = i % 2 === 0 ? "#30363d" : DISTAL_COLOURS[robot.interference] ?? "#1f6feb";
    context.beginPath();
    context.moveTo(...view.toCanvas(a));
    context.lineTo(...view.toCanvas(b));
    context.stroke();
  }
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
  drawDistalAngle(context, robot);
  const [x, y] = view.toCanvas(robot.tool);
  context.fillStyle = "#d1242f";
  context.beginPath();
  context.arc(x, y, 5, 0, 2 * Math.PI);
  context.fill();
}

/// The restricted band at the tool point: around C, from the distal link C-A1, the free sector
/// (green), the restricted band on both sides (amber), the rest blocked; the link C-A2 shows
/// where the distal angle is in it.
function drawDistalAngle(context, robot) {
  const limits = robot.distal_limits;
  if (!limits) return;
  const [c, a1] = [robot.tool, robot.elbows[0]];
  const [x, y] = view.toCanvas(c);
  // Canvas angles run clockwise (y down); the distal angle runs from C-A1 to C-A2, anticlockwise.
  const start = -Math.atan2(a1.y - c.y, a1.x - c.x);
  const sector = (from, to, colour) => {
    context.strokeStyle = colour;
    context.lineWidth = 5;
    context.beginPath();
    context.arc(x, y, 24, start - to, start - from);
    context.stroke();
  };
  sector(0, limits.band[0], "rgba(209, 36, 47, 0.6)");
  sector(limits.band[0], limits.free[0], "rgba(210, 153, 34, 0.85)");
  sector(limits.free[0], limits.free[1], "rgba(45, 164, 78, 0.6)");
  sector(limits.free[1], limits.band[1], "rgba(210, 153, 34, 0.85)");
  sector(limits.band[1], Math.PI, "rgba(209, 36, 47, 0.6)");
}

// ------------------------------------------------------------------ joint-space map
const MAP_PERIOD = 2 * Math.PI;
const wrapInto = (q, origin) => origin + ((((q - origin) % MAP_PERIOD) + MAP_PERIOD) % MAP_PERIOD);

/// The map's cells as a picture, one pixel per cell, q3 upwards.
function mapImage(message) {
  const [n1, n3] = message.size;
  const image = document.createElement("canvas");
  image.width = n1;
  image.height = n3;
  const context = image.getContext("2d");
  const pixels = context.createImageData(n1, n3);
  const rgb = {};
  for (const [letter, entry] of Object.entries(message.legend)) {
    const hex = parseInt(entry.colour.slice(1), 16);
    rgb[letter] = [(hex >> 16) & 255, (hex >> 8) & 255, hex & 255, 255];
  }
  for (let i3 = 0; i3 < n3; ++i3) {
    for (let i1 = 0; i1 < n1; ++i1) {
      const colour = rgb[message.cells[i3 * n1 + i1]] ?? [255, 255, 255, 255];
      pixels.data.set(colour, 4 * ((n3 - 1 - i3) * n1 + i1));
    }
  }
  context.putImageData(pixels, 0, 0);
  return image;
}

/// A configuration [rad] on the map canvas [px], and the letter of its cell.
function onMap(q, message, canvas) {
  const [n1, n3] = message.size;
  const q1 = wrapInto(q[0], message.origin[0]), q3 = wrapInto(q[1], message.origin[1]);
  const i1 = Math.min(n1 - 1, Math.floor((q1 - message.origin[0]) / message.resolution));
  const i3 = Math.min(n3 - 1, Math.floor((q3 - message.origin[1]) / message.resolution));
  return { x: ((q1 - message.origin[0]) / MAP_PERIOD) * canvas.width,
           y: canvas.height - ((q3 - message.origin[1]) / MAP_PERIOD) * canvas.height,
           cell: message.cells[i3 * n1 + i1] };
}

/// The joint map's canvas: its picture and the plan's joint path, drawn when either changes.
function drawJointMapPicture(canvas) {
  const context = canvas.getContext("2d");
  const { message, image } = live.jointMap;
  context.imageSmoothingEnabled = false;
  context.drawImage(image, 0, 0, canvas.width, canvas.height);
  if (!live.plan?.joint_path?.length) return;
  context.beginPath();
  let previous = null;
  for (const q of live.plan.joint_path) {
    const p = onMap(q, message, canvas);
    // A jump across the period's edge starts a new piece.
    const jumps = previous && Math.hypot(p.x - previous.x, p.y - previous.y) > canvas.width / 2;
    previous && !jumps ? context.lineTo(p.x, p.y) : context.moveTo(p.x, p.y);
    previous = p;
  }
  // The plan's end: a ring at its goal configuration.
  context.moveTo(previous.x + 5, previous.y);
  context.arc(previous.x, previous.y, 5, 0, 2 * Math.PI);
  // Outlined in white, to be seen on every colour of the map.
  context.strokeStyle = "#fff";
  context.lineWidth = 4;
  context.stroke();
  context.strokeStyle = "#8250df";
  context.lineWidth = 2;
  context.stroke();
}

const MAP_BORDER_PX = 1;  // the joint map canvas' border, inside the marker's box [px]
const MARKER_RADIUS_PX = 5;
let markerTransform = "";  // the marker's transform as last written

/// The joint map: its canvas drawn again only when stale; the robot's configuration on it is an
/// element moved by a transform (a frame repaints no canvas for it).
function drawJointMap() {
  if (!live.jointMap) return;
  const canvas = element("joint-map");
  if (stale.map) drawJointMapPicture(canvas);
  stale.map = false;
  const { message } = live.jointMap;
  const here = onMap(live.robot.motors, message, canvas);
  const marker = element("joint-map-here");
  const offset = MAP_BORDER_PX - MARKER_RADIUS_PX;
  const transform = `translate(${(here.x + offset).toFixed(1)}px, ${(here.y + offset).toFixed(1)}px)`;
  if (markerTransform !== transform) {
    markerTransform = transform;
    marker.style.transform = transform;
    marker.hidden = false;
  }
  if (canvas.dataset.cell !== here.cell) {
    canvas.dataset.cell = here.cell;
    canvas.dataset.cellName = message.legend[here.cell]?.name ?? "";
  }
}

function showJointMapLegend(message) {
  const used = new Set(message.cells);
  $("joint-map-legend").replaceChildren(...Object.entries(message.legend)
    .filter(([letter]) => used.has(letter))
    .map(([, entry]) => {
      const item = document.createElement("span");
      const swatch = document.createElement("i");
      swatch.style.background = entry.colour;
      item.append(swatch, entry.name);
      return item;
    }));
}

/// The workspace's scene: the reachable area, the obstacles, the plan and its goal.
function drawScene() {
  const context = view.scene.getContext("2d");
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
}

/// The box [px] around points [px] and their marks (the distal angle's sectors, 29 px at most).
function boxAround(points) {
  const margin = 32;
  const xs = points.map(([x]) => x), ys = points.map(([, y]) => y);
  const [x, y] = [Math.floor(Math.min(...xs)) - margin, Math.floor(Math.min(...ys)) - margin];
  return { x, y, width: Math.ceil(Math.max(...xs)) + margin - x,
           height: Math.ceil(Math.max(...ys)) + margin - y };
}

/// The workspace: its scene canvas drawn again only when stale; over it the robot's canvas, of
/// which a frame clears only the box the last frame drew.
function drawWorkspace() {
  if (stale.scene) drawScene();
  stale.scene = false;
  const context = view.canvas.getContext("2d");
  if (view.drawn) {
    const { x, y, width, height } = view.drawn;
    context.clearRect(x, y, width, height);
  }
  const robot = live.robot;
  const points = [...robot.base, ...robot.elbows, robot.tool].map((p) => view.toCanvas(p));
  if (robot.desired_tool) points.push(view.toCanvas(robot.desired_tool));
  if (live.jog) {
    const [x, y] = view.toCanvas(live.jog.target);
    points.push([x, y]);
    context.strokeStyle = "#bf8700";
    context.lineWidth = 2;
    context.beginPath();
    context.arc(x, y, JOG_GRAB_PX, 0, 2 * Math.PI);
    context.stroke();
  }
  drawRobot(context, robot);
  view.drawn = boxAround(points);
  drawJointMap();
}

/// The plan or its goal changed: the layers that show them are drawn again.
function planChanged() {
  stale.scene = stale.map = true;
  live.dirty = true;
}

// ------------------------------------------------------------------ plots
const COLOURS = ["#1f6feb", "#d1242f"];
const SERIES = ["t", "q1", "q3", "qd1", "qd3", "tau1", "tau3", "e1", "e3"];

/// The last PLOT_SECONDS of samples, a ring of PLOT_CAPACITY per series (no allocation per sample).
const history = {
  start: 0,  // index of the oldest sample
  count: 0,
  added: 0,  // samples ever added: a plot compares it with what it drew
  values: Object.fromEntries(SERIES.map((key) => [key, new Float64Array(PLOT_CAPACITY)])),
  index(i) { return (this.start + i) % PLOT_CAPACITY; },  // of the i-th oldest sample
};

function remember(robot, error) {
  const v = history.values;
  const t = robot.stamp;
  if (history.count > 0 && t < v.t[history.index(history.count - 1)]) history.count = 0;  // restarted
  if (history.count === PLOT_CAPACITY) {
    history.start = history.index(1);
    --history.count;
  }
  const i = history.index(history.count);
  v.t[i] = t;
  v.q1[i] = deg(robot.motors[0]);
  v.q3[i] = deg(robot.motors[1]);
  v.qd1[i] = deg(robot.velocity[0]);
  v.qd3[i] = deg(robot.velocity[1]);
  v.tau1[i] = robot.effort[0];
  v.tau3[i] = robot.effort[1];
  v.e1[i] = error ? error.joint_error_deg[0] : 0;
  v.e3[i] = error ? error.joint_error_deg[1] : 0;
  ++history.count;
  ++history.added;
  while (history.count > 1 && v.t[history.start] < t - PLOT_SECONDS) {
    history.start = history.index(1);
    --history.count;
  }
}

/// A plot of two series of the history that scrolls: once the time passed makes a pixel, a frame
/// shifts its pixels by it and draws the newest segments; all of it is drawn again only when the
/// values leave its vertical range or fill less than half of it. The range spans at least minSpan (encoder
/// noise stays small); its ends are shown in the labels beside the canvas.
class ScrollingPlot {
  constructor(id, keys, minSpan) {
    this.canvas = $(id);
    this.context = this.canvas.getContext("2d");
    this.id = id;
    this.keys = keys;
    this.minSpan = minSpan;
    this.pxPerSecond = this.canvas.width / PLOT_SECONDS;
    this.low = 0;
    this.high = 0;
    this.endPx = 0;     // the newest sample's time [s] * pxPerSecond, floored, when drawn
    this.drawn = 0;     // history.added when drawn
  }

  x(t) { return t * this.pxPerSecond - this.endPx + this.canvas.width - 2; }
  y(v) {
    const height = this.canvas.height;
    return height - 4 - ((v - this.low) / (this.high - this.low)) * (height - 24);
  }

  draw() {
    const fresh = history.added - this.drawn;
    if (history.count < 2 || fresh === 0) return;
    let low = Infinity, high = -Infinity;
    for (const key of this.keys) {
      const values = history.values[key];
      for (let i = 0; i < history.count; ++i) {
        const v = values[history.index(i)];
        if (v < low) low = v;
        if (v > high) high = v;
      }
    }
    const newest = history.values.t[history.index(history.count - 1)];
    const endPx = Math.floor(newest * this.pxPerSecond);
    const shift = endPx - this.endPx;
    // Values leaving the range get room to grow (a motion's speeding up is not drawn anew
    // every frame).
    const leaving = low < this.low || high > this.high;
    const span = Math.max(high - low, this.minSpan) * (leaving && this.drawn > 0 ? 1.6 : 1.2);
    if (leaving || span < 0.5 * (this.high - this.low) || fresh >= history.count || shift < 0 ||
        shift >= this.canvas.width) {
      const middle = (high + low) / 2;
      this.low = middle - span / 2;
      this.high = middle + span / 2;
      this.endPx = endPx;
      this.redraw();
    } else if (shift === 0) {
      return;  // not a pixel scrolled yet: the new samples are drawn with the next ones
    } else {
      this.scroll(shift, endPx, fresh);
    }
    this.drawn = history.added;
  }

  redraw() {
    const { width, height } = this.canvas;
    this.context.clearRect(0, 0, width, height);
    this.strokeFrom(0);
    show(`${this.id}-high`, this.high.toFixed(1));
    show(`${this.id}-low`, this.low.toFixed(1));
  }

  scroll(shift, endPx, fresh) {
    const { width, height } = this.canvas;
    if (shift > 0) {
      // The pixels moved left: copied over what was there (not drawn over it).
      this.context.globalCompositeOperation = "copy";
      this.context.drawImage(this.canvas, shift, 0, width - shift, height, 0, 0, width - shift,
                             height);
      this.context.globalCompositeOperation = "source-over";
      this.context.clearRect(width - shift, 0, shift, height);
    }
    this.endPx = endPx;
    this.strokeFrom(history.count - 1 - fresh);
  }

  /// Strokes the series from the first-th oldest sample to the newest.
  strokeFrom(first) {
    const t = history.values.t;
    this.context.lineWidth = 1.5;
    this.keys.forEach((key, k) => {
      const values = history.values[key];
      this.context.strokeStyle = COLOURS[k];
      this.context.beginPath();
      for (let i = first; i < history.count; ++i) {
        const j = history.index(i);
        const [x, y] = [this.x(t[j]), this.y(values[j])];
        i === first ? this.context.moveTo(x, y) : this.context.lineTo(x, y);
      }
      this.context.stroke();
    });
  }
}

const plots = [new ScrollingPlot("plot-position", ["q1", "q3"], 10),
               new ScrollingPlot("plot-velocity", ["qd1", "qd3"], 100),
               new ScrollingPlot("plot-effort", ["tau1", "tau3"], 2),
               new ScrollingPlot("plot-error", ["e1", "e3"], 0.2)];

// ------------------------------------------------------------------ live values
function showRobot(robot) {
  show("joint-q1", deg(robot.motors[0]).toFixed(2));
  show("joint-q3", deg(robot.motors[1]).toFixed(2));
  show("working-mode", robot.working_mode);
  show("interference", robot.interference);
  if (robot.distal_limits) {
    const [free, band] = [robot.distal_limits.free.map(deg), robot.distal_limits.band.map(deg)];
    show("distal-angle", deg(robot.distal_angle).toFixed(1));
    const title = `free ${free[0].toFixed(0)}-${free[1].toFixed(0)} deg, restricted ` +
                  `band out to ${band[0].toFixed(0)}-${band[1].toFixed(0)} deg`;
    if (element("distal-angle").title !== title) element("distal-angle").title = title;
  }
  show("tool", `${(robot.tool.x * 1000).toFixed(1)}, ${(robot.tool.y * 1000).toFixed(1)}`);
  show("robot-id", robot.robot_id);
  if (!live.execution) show("exec-state", robot.state);
}

function showExecution(status) {
  show("exec-state", status.state);
  if (element("progress").value !== status.progress) element("progress").value = status.progress;
  const result = status.last_result === "none" ? "–"
      : `${status.last_result} (command ${status.last_command_id})` +
        (status.message ? `: ${status.message}` : "");
  show("last-result", result);
  show("control", status.control || "free");
}

/// The services table, its rows made again only when their number changes.
function showHealth(health) {
  const table = element("services");
  if (table.rows.length !== health.services.length) {
    table.replaceChildren(...health.services.map(() => {
      const row = document.createElement("tr");
      for (let i = 0; i < 4; ++i) row.append(document.createElement("td"));
      return row;
    }));
  }
  health.services.forEach((s, i) => {
    const row = table.rows[i];
    const down = s.alive ? "" : "down";
    if (row.className !== down) row.className = down;
    [s.service_name, s.state, s.alive ? `${s.age.toFixed(1)} s` : "gone", s.message]
      .forEach((text, k) => {
        if (row.cells[k].textContent !== text) row.cells[k].textContent = text;
      });
  });
}

function receive(topic, message, timestampNs) {
  if (topic === ROBOT) {
    ++stats.messages;
    const sent = Number(timestampNs) / 1e6;
    live.arrivals.push(sent);
    keep(stats.arrivals, performance.timeOrigin + performance.now() - sent);
    live.robot = message;
    if (!view || view.robotId !== message.robot_id) {
      view = makeView(message, $("workspace"));
      stale.scene = true;
    }
    live.dirty = true;
  } else if (topic === TRACKING) {
    if (live.robot && live.robot.sequence_number === message.sequence_number) {
      remember(live.robot, message);
      live.dirty = true;
    }
  } else if (topic === EXECUTION) {
    live.execution = message;
    showExecution(message);
  } else if (topic === HEALTH) {
    showHealth(message);
  } else if (topic === JOINT_MAP) {
    const robotId = live.robot?.robot_id;
    if ((!robotId || message.robot_id === robotId) &&
        live.jointMap?.message.environment_version !== message.environment_version) {
      live.jointMap = { message, image: mapImage(message) };
      showJointMapLegend(message);
      const [low1, low3] = message.origin.map(deg);
      $("joint-map").title = `q1 from ${low1.toFixed(0)} deg (left), q3 from ${low3.toFixed(0)} ` +
                             `deg (bottom), ${deg(MAP_PERIOD)} deg across`;
      stale.map = true;
      live.dirty = true;
    }
  } else if (topic === ENVIRONMENT) {
    // Again every second, mostly the same: drawn again only when it changed.
    const seen = live.environment;
    if ((!live.robot || message.robot_id === live.robot.robot_id) &&
        (seen?.robot_id !== message.robot_id ||
         seen?.environment_version !== message.environment_version)) {
      live.environment = message;
      stale.scene = true;
      live.dirty = true;
    }
  }
}

// ------------------------------------------------------------------ frames and figures
/// Appends a figure to its samples, the oldest half dropped when KEPT_LATENCIES are kept.
function keep(samples, value) {
  samples.push(value);
  if (samples.length > KEPT_LATENCIES) samples.splice(0, KEPT_LATENCIES / 2);
}

function frame() {
  const now = performance.timeOrigin + performance.now();
  stats.frames.push(now);
  if (stats.frames.length > 2 * KEPT_FRAMES) stats.frames.splice(0, KEPT_FRAMES);
  if (live.dirty && view && live.robot) {
    showRobot(live.robot);
    drawWorkspace();
    for (const plot of plots) plot.draw();
    for (const sent of live.arrivals) keep(stats.latencies, now - sent);
    keep(stats.drawing, performance.timeOrigin + performance.now() - now);
    live.arrivals.length = 0;
    live.dirty = false;
  }
  requestAnimationFrame(frame);
}

function percentile(sorted, p) {
  return sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))] : null;
}

/// The figures the bench reads: latency from a joint state's DDS source timestamp to the frame
/// that drew it (the frame's start) [ms], and to its arrival in the page (the WebSocket message
/// handled) [ms], the time the frame took to draw [ms], frame rate over the last frames [Hz].
window.fivebarPanel = {
  stats() {
    const sorted = [...stats.latencies].sort((a, b) => a - b);
    const arrivals = [...stats.arrivals].sort((a, b) => a - b);
    const drawing = [...stats.drawing].sort((a, b) => a - b);
    const f = stats.frames.slice(-KEPT_FRAMES);
    const fps = f.length > 1 ? ((f.length - 1) * 1000) / (f[f.length - 1] - f[0]) : 0;
    return { samples: sorted.length, messages: stats.messages, p50_ms: percentile(sorted, 0.5),
             p99_ms: percentile(sorted, 0.99), max_ms: sorted[sorted.length - 1] ?? null, fps,
             arrival_p50_ms: percentile(arrivals, 0.5), arrival_p99_ms: percentile(arrivals, 0.99),
             draw_p50_ms: percentile(drawing, 0.5), draw_p99_ms: percentile(drawing, 0.99) };
  },
  resetStats() {
    for (const key of ["latencies", "arrivals", "frames", "drawing"]) stats[key] = [];
  },
  tool,
};

// ------------------------------------------------------------------ actions
function showReply(element, text, refused) {
  element.textContent = text;
  element.classList.toggle("refused", refused);
}

/// A mouse event's point in canvas pixels (the canvas may be drawn scaled).
function canvasPoint(event) {
  const canvas = event.currentTarget;
  return [(event.offsetX * canvas.width) / canvas.clientWidth,
          (event.offsetY * canvas.height) / canvas.clientHeight];
}

const LIMITS = { max_velocity: "rad/s", max_acceleration: "rad/s^2", max_jerk: "rad/s^3",
                 max_torque: "N m" };

/// The plan form's limits (SI units, the fields' ids those of PlanRequest.limits with dashes),
/// only those given: an empty field is the robot's limit; "V" is one value for both motors,
/// "V1,V3" one per motor (the bridge refuses anything else with its reason).
function formLimits() {
  const limits = {};
  for (const name of Object.keys(LIMITS)) {
    const text = $(name.replaceAll("_", "-")).value.trim();
    if (text === "") continue;
    const values = text.split(",").map((part) => Number(part.trim()));
    limits[name] = values.length === 1 ? values[0] : values;
  }
  return limits;
}

/// Asks the planner for a plan from where the robot is to `goal` [m] under the plan form's
/// limits, its search "thorough" or "quick"; resolves to {reply, under} (under: the limits given,
/// as "max_velocity 0.5 rad/s").
async function askPlan(goal, method, goalMode, search) {
  const limits = formLimits();
  const under = Object.entries(limits).map(([name, value]) => `${name} ${value} ${LIMITS[name]}`);
  const reply = await connection.call("fivebar/plan", {
    robot_id: live.robot.robot_id, goal: [goal.x, goal.y], method, goal_mode: goalMode, search,
    limits });
  return { reply, under };
}

/// A refused plan as the planner gives it: "status: message".
const refusal = (reply) => `${reply.status}: ${reply.message}`;

async function plan(event) {
  if (live.clickTaken) {
    live.clickTaken = false;
    return;
  }
  if (!connection?.canAct || !view) return;
  live.goal = view.toWorld(...canvasPoint(event));
  live.plan = null;
  planChanged();
  const status = $("plan-status");
  status.dataset.goal = `${live.goal.x},${live.goal.y}`;
  $("execute").disabled = true;
  showReply(status, `planning to ${(live.goal.x * 1000).toFixed(0)}, ${(live.goal.y * 1000).toFixed(0)} mm`, false);
  try {
    const { reply, under } = await askPlan(live.goal, $("method").value, $("goal-mode").value,
                                           $("search").value);
    if (reply.status === "ok") {
      live.plan = reply;
      $("execute").disabled = false;
      showReply(status, `ok: ${reply.duration.toFixed(3)} s, ${reply.start_mode} -> ${reply.goal_mode}, ` +
                        `${reply.method}${reply.search === "quick" ? ", quick search" : ""} ` +
                        `(planned in ${reply.planning_time.toFixed(3)} s)` +
                        (under.length ? `, under ${under.join(", ")}` : ""), false);
    } else {
      showReply(status, refusal(reply), true);
    }
  } catch (error) {
    showReply(status, `refused: ${error.message}`, true);
  }
  planChanged();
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

// ------------------------------------------------------------------ jog by dragging the tool
// The thesis's mouse control: while the tool point is dragged, one short planned move after
// another towards the pointer, each from where the robot is, one at a time and at most every
// JOG_MIN_INTERVAL_MS; the release point is the last target.

function showJog(text, refused = false) {
  showReply($("jog-status"), text, refused);
}

/// Resolves once execd's status says command `commandId` has ended, false after the timeout.
function runEnded(commandId) {
  return new Promise((resolve) => {
    const started = performance.now();
    const poll = () => {
      const status = live.execution;
      // As the CLI waits for a run's end: its result is known (none while it runs).
      if (status && status.last_command_id === commandId && status.last_result !== "none") {
        resolve(true);
      } else if (performance.now() - started > JOG_RUN_TIMEOUT_MS) {
        resolve(false);
      } else {
        setTimeout(poll, 10);
      }
    };
    poll();
  });
}

/// One jog step: at most JOG_STEP_M from the tool towards the target, planned (quick search)
/// under the plan form's limits and executed; the reason when it was refused or failed, null when
/// the robot got there. The step's plan is kept in jog.step (and in jog-status' data-step, for
/// tests).
async function jogStep(jog) {
  const tool = live.robot.tool;
  const gap = distance(jog.target, tool);
  const f = Math.min(1, JOG_STEP_M / gap);
  const goal = { x: tool.x + f * (jog.target.x - tool.x), y: tool.y + f * (jog.target.y - tool.y) };
  const mode = ["--", "-+", "+-", "++"].includes(live.robot.working_mode)
      ? live.robot.working_mode : "any";
  // A step is executed as soon as it is planned: the quick search arrives sooner.
  const { reply, under } = await askPlan(goal, "auto", mode, "quick");
  jog.step = { goal: [goal.x, goal.y], goal_mode: mode, status: reply.status,
               duration: reply.duration, search: reply.search,
               start: reply.joint_path?.[0] ?? null };
  jog.under = under;
  $("jog-status").dataset.step = JSON.stringify(jog.step);
  if (reply.status !== "ok") return refusal(reply);
  const ack = await connection.call("fivebar/execute", { plan_id: reply.plan_id });
  if (!ack.accepted) return `execute refused: ${ack.reason}`;
  if (!(await runEnded(ack.command_id))) return "the step did not end in time";
  const result = live.execution.last_result;
  if (result !== "succeeded") return `step ${result}: ${live.execution.message}`;
  jog.reached = goal;
  return null;
}

/// The jog's steps so far, the last one's duration and the limits it was planned under.
function jogProgress(jog) {
  const last = jog.step?.status === "ok" ? `, last ${jog.step.duration.toFixed(3)} s` : "";
  return `${jog.steps} steps${last}` + (jog.under.length ? ` under ${jog.under.join(", ")}` : "");
}

async function jogLoop(jog) {
  let last = -Infinity;
  // Where the last step went (not where the robot stopped: its tracking error is no new step).
  const there = () => distance(jog.target, jog.reached) <= JOG_REACHED_M;
  while (jog.dragging || !there()) {
    if (there()) {
      await new Promise((r) => setTimeout(r, 20));  // still dragged, at the pointer
      continue;
    }
    const wait = last + JOG_MIN_INTERVAL_MS - performance.now();
    if (wait > 0) await new Promise((r) => setTimeout(r, wait));
    last = performance.now();
    let problem;
    try {
      problem = await jogStep(jog);
    } catch (error) {
      problem = error.message;
    }
    ++jog.steps;
    if (problem) {
      showJog(`jog stopped after ${jog.steps} steps: ${problem}`, true);
      live.jog = null;
      live.dirty = true;
      return;
    }
    showJog(`jog: ${jogProgress(jog)}`);
  }
  showJog(`jog done: ${jogProgress(jog)}, ${jog.moves} pointer moves`);
  live.jog = null;
  live.dirty = true;
}

function startJog(event) {
  if (!connection?.canAct || !view || !live.robot || live.jog) return;
  const [px, py] = canvasPoint(event);
  const [tx, ty] = view.toCanvas(live.robot.tool);
  if (Math.hypot(px - tx, py - ty) > JOG_GRAB_PX) return;
  // The tool is grabbed where it is: nothing moves until the pointer does.
  live.jog = { target: { ...live.robot.tool }, reached: { ...live.robot.tool }, dragging: true,
               steps: 0, moves: 0, step: null, under: [] };
  live.dirty = true;
  live.clickTaken = true;  // the click that ends the drag plans nothing
  showJog("jog: dragging the tool");
  jogLoop(live.jog);
}

function dragJog(event) {
  if (!live.jog?.dragging) return;
  live.jog.target = view.toWorld(...canvasPoint(event));
  $("jog-status").dataset.target = `${live.jog.target.x},${live.jog.target.y}`;
  ++live.jog.moves;
  live.dirty = true;
}

function endJog(event) {
  if (!live.jog?.dragging) return;
  dragJog(event);
  live.jog.dragging = false;
  if (event.type !== "mouseup") live.clickTaken = false;  // no click comes after a leave
}

/// The tool point [m] and where it is drawn, in fractions of the workspace canvas (for tests).
function tool() {
  if (!view || !live.robot) return null;
  const [x, y] = view.toCanvas(live.robot.tool);
  return { world: [live.robot.tool.x, live.robot.tool.y],
           fraction: [x / view.canvas.width, y / view.canvas.height],
           fraction_per_m: view.scale / view.canvas.width };
}

function robotRequest() {
  return { robot_id: live.robot ? live.robot.robot_id : "" };
}

// ------------------------------------------------------------------ connection
function connect() {
  const status = $("connection");
  connection = new FoxgloveConnection(`ws://${location.host}/`,
                                      [ROBOT, TRACKING, HEALTH, EXECUTION, ENVIRONMENT, JOINT_MAP], {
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
$("workspace").addEventListener("mousedown", startJog);
$("workspace").addEventListener("mousemove", dragJog);
$("workspace").addEventListener("mouseup", endJog);
$("workspace").addEventListener("mouseleave", endJog);
$("execute").addEventListener("click", execute);
$("stop").addEventListener("click", () => act("fivebar/stop", robotRequest()));
$("hold").addEventListener("click", () => act("fivebar/hold", robotRequest()));
$("reset").addEventListener("click", () => act("fivebar/reset", robotRequest()));
$("estop").addEventListener("click", () => act("fivebar/estop", robotRequest()));
connect();
requestAnimationFrame(frame);
