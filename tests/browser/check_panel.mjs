// Drives fivebar-bridge's control panel in Debian's chromium (headless, puppeteer-core), one
// scenario per run; prints "ready" once the page shows live joint values, then one JSON summary
// line at the end. Exit status 1 when the scenario could not be played (what failed is printed).
// Usage: node check_panel.mjs --url http://127.0.0.1:PORT --scenario NAME [--seconds S]
//        [--screenshot FILE.png] [--trace FILE.json (bench: chromium's performance trace)]
// Scenarios:
//   load        the page, its console errors, the hooks' values, whether actions are offered
//   watch       every value joint-q1/q3 and exec-state show for S seconds (a CLI moves the robot)
//   plan-execute  a click at the workspace's centre, the plan shown, Execute, its end
//   estop       waits for EXECUTING (a CLI moves the robot), presses E-stop, waits for ESTOP
//   refusal     a click in the workspace's top-left corner (out of reach), the refusal shown
//   jog         drags the tool point 40 mm towards the workspace's centre in 40 mouse moves,
//               releases it and waits for the jog's end (jog-status)
//   jog-limits  the same drag in one mouse move with the plan form's field --absurd NAME=VALUE
//               (refused), then again with --limit NAME=VALUE instead
//   limits      four plans to the workspace's centre: with the robot's limits, with the plan
//               form's field --absurd NAME=VALUE (refused), with --limit NAME=VALUE (names as
//               PlanRequest.limits: max_velocity, max_jerk, ...; SI units), and with it and the
//               quick search
//   bench       the page's figures over S seconds while the robot moves, and its CPU time
import { parseArgs } from "node:util";

import puppeteer from "puppeteer-core";

const { values: args } = parseArgs({
  options: {
    url: { type: "string" },
    scenario: { type: "string", default: "load" },
    seconds: { type: "string", default: "3" },
    screenshot: { type: "string" },
    limit: { type: "string", default: "max_velocity=0.5" },
    absurd: { type: "string", default: "max_jerk=1e9" },
    trace: { type: "string" },
  },
});
const CHROMIUM = process.env.FIVEBAR_CHROMIUM ?? "/usr/bin/chromium";
const TIMEOUT_MS = 60000;

const browser = await puppeteer.launch({
  executablePath: CHROMIUM,
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--window-size=1400,1000"],
  defaultViewport: { width: 1400, height: 1000 },
});
const page = await browser.newPage();
const consoleErrors = [];
page.on("console", (message) => {
  if (message.type() === "error") consoleErrors.push(message.text());
});
page.on("pageerror", (error) => consoleErrors.push(`page error: ${error.message}`));

const text = (testid) => page.$eval(`[data-testid="${testid}"]`, (e) => e.textContent.trim());
const visible = (testid) =>
  page.$eval(`[data-testid="${testid}"]`, (e) => e.checkVisibility());
/// Waits until the hook's text satisfies the predicate (given as the source of a function).
async function waitForText(testid, predicate) {
  await page.waitForFunction(
    (id, source) => {
      const element = document.querySelector(`[data-testid="${id}"]`);
      return element && new Function("t", `return (${source})(t)`)(element.textContent.trim());
    },
    { timeout: TIMEOUT_MS, polling: 20 }, testid, predicate.toString());
  return text(testid);
}
/// Clicks the workspace canvas at a fraction of its width and height.
async function clickWorkspace(fx, fy) {
  const box = await (await page.$('[data-testid="workspace"]')).boundingBox();
  await page.mouse.click(box.x + fx * box.width, box.y + fy * box.height);
}
/// Clicks the workspace's centre and waits for the plan's outcome (plan-status).
async function planAtCentre() {
  await page.$eval('[data-testid="plan-status"]', (e) => { e.textContent = ""; });
  await clickWorkspace(0.5, 0.5);
  return waitForText("plan-status", (t) => /^(ok|refused|[a-z_]+:)/.test(t));
}
/// Sets a field of the plan form's limits (NAME=VALUE, NAME as in PlanRequest.limits), typed.
async function setLimit(assignment) {
  const [name, value] = assignment.split("=");
  const field = `[data-testid="${name.replaceAll("_", "-")}"]`;
  await page.$eval(field, (e) => { e.value = ""; });
  if (value) await page.type(field, value);
  return name;
}
/// Drags the tool point 40 mm (or to the workspace's centre if nearer) towards the workspace's
/// centre in `moves` mouse moves, releases it and waits for the jog's end (jog-status); its last
/// step as the page planned it (data-step: goal, goal_mode, status, duration, start joints).
async function dragTool(moves = 40) {
  const box = await (await page.$('[data-testid="workspace"]')).boundingBox();
  const start = await page.evaluate(() => window.fivebarPanel.tool());
  const [fx, fy] = start.fraction;
  const gap = Math.hypot(0.5 - fx, 0.5 - fy);
  const length = Math.min(0.04 * start.fraction_per_m, gap);
  const [ux, uy] = [(0.5 - fx) / gap, (0.5 - fy) / gap];
  const at = (f) => [box.x + (fx + f * length * ux) * box.width,
                     box.y + (fy + f * length * uy) * box.height];
  await page.$eval('[data-testid="jog-status"]', (e) => { e.textContent = ""; });
  await page.mouse.move(...at(0));
  await page.mouse.down();
  for (let i = 1; i <= moves; ++i) {
    await page.mouse.move(...at(i / moves));
    await new Promise((r) => setTimeout(r, 25));
  }
  await page.mouse.up();
  const jog = await waitForText("jog-status", (t) => /^jog (done|stopped)/.test(t));
  const { target, step } = await page.$eval('[data-testid="jog-status"]', (e) => ({ ...e.dataset }));
  const steps = /([0-9]+) steps/.exec(jog);
  return { jog_status: jog, steps: steps ? Number(steps[1]) : 0, moves,
           start: start.world, target: target ? target.split(",").map(Number) : null,
           last_step: step ? JSON.parse(step) : null, plan_status: await text("plan-status") };
}
/// Records in the page every text the hooks show from now on, in window.seen[testid].
async function recordChanges(testids) {
  await page.evaluate((ids) => {
    window.seen = {};
    for (const id of ids) {
      const element = document.querySelector(`[data-testid="${id}"]`);
      window.seen[id] = [element.textContent];
      new MutationObserver(() => window.seen[id].push(element.textContent))
        .observe(element, { childList: true, characterData: true, subtree: true });
    }
  }, testids);
}
async function hooks() {
  const values = {};
  for (const id of ["joint-q1", "joint-q3", "exec-state", "plan-status", "last-result",
                    "action-reply", "connection", "working-mode", "interference", "distal-angle"]) {
    values[id] = await text(id);
  }
  for (const id of ["execute", "stop", "estop"]) values[`${id}_visible`] = await visible(id);
  // The joint map's cell under the current configuration, by its legend's name ("-+ free").
  values.joint_map_cell = await page.$eval('[data-testid="joint-map"]',
                                           (e) => e.dataset.cellName ?? null);
  // The services table: per row, its cells' texts (name, state, age, message).
  values.services = await page.$$eval('[data-testid="services"] tr', (rows) =>
    rows.map((row) => [...row.cells].map((cell) => cell.textContent.trim())));
  return values;
}

const scenarios = {
  async load() {
    await new Promise((r) => setTimeout(r, Number(args.seconds) * 1000));
    return {};
  },
  async watch() {
    await recordChanges(["joint-q1", "joint-q3", "exec-state"]);
    await new Promise((r) => setTimeout(r, Number(args.seconds) * 1000));
    const seen = await page.evaluate(() => window.seen);
    return { distinct_q1: new Set(seen["joint-q1"]).size, distinct_q3: new Set(seen["joint-q3"]).size,
             states: [...new Set(seen["exec-state"])] };
  },
  async "plan-execute"() {
    await clickWorkspace(0.5, 0.5);
    const plan = await waitForText("plan-status", (t) => /^(ok|refused|[a-z_]+:)/.test(t));
    const goal = await page.$eval('[data-testid="plan-status"]', (e) => e.dataset.goal);
    if (!plan.startsWith("ok")) return { plan_status: plan, goal: goal.split(",").map(Number) };
    await recordChanges(["exec-state"]);  // a short motion is EXECUTING for a few frames
    await page.click('[data-testid="execute"]');
    const ack = await waitForText("action-reply", (t) => t.startsWith("fivebar/execute:"));
    const command = /command ([0-9]+)/.exec(ack);
    if (!command) return { plan_status: plan, execute: ack };
    const result = await waitForText("last-result", new Function(
      "t", `return t.includes("(command ${command[1]})")`));
    // execd holds the last point after a run (HOLDING), as the CLI shows it.
    await waitForText("exec-state", (t) => t !== "EXECUTING");
    return { plan_status: plan, goal: goal.split(",").map(Number), execute: ack, result,
             states_seen: [...new Set(await page.evaluate(() => window.seen["exec-state"]))] };
  },
  async estop() {
    await waitForText("exec-state", (t) => t === "EXECUTING");
    await page.click('[data-testid="estop"]');
    const state = await waitForText("exec-state", (t) => t === "ESTOP");
    return { after_estop: state };
  },
  async refusal() {
    await clickWorkspace(0.02, 0.02);
    const plan = await waitForText("plan-status", (t) => /^(ok|refused|[a-z_]+:)/.test(t));
    const goal = await page.$eval('[data-testid="plan-status"]', (e) => e.dataset.goal);
    return { plan_status: plan, goal: goal.split(",").map(Number),
             plan_refused_class: await page.$eval('[data-testid="plan-status"]',
                                                  (e) => e.classList.contains("refused")) };
  },
  jog: () => dragTool(),
  async "jog-limits"() {
    const absurd = await setLimit(args.absurd);
    const refused = await dragTool(1);
    const refusedClass = await page.$eval('[data-testid="jog-status"]',
                                          (e) => e.classList.contains("refused"));
    await setLimit(`${absurd}=`);
    await setLimit(args.limit);
    const limited = await dragTool(1);  // steps of 15, 15 and 10 mm
    return { refused, refused_class: refusedClass, limited };
  },
  async limits() {
    const plain = await planAtCentre();
    const goal = await page.$eval('[data-testid="plan-status"]', (e) => e.dataset.goal);
    const absurd = await setLimit(args.absurd);
    const refused = await planAtCentre();
    const refusedClass = await page.$eval('[data-testid="plan-status"]',
                                          (e) => e.classList.contains("refused"));
    await setLimit(`${absurd}=`);
    await setLimit(args.limit);
    const limited = await planAtCentre();
    await page.select('[data-testid="search"]', "quick");
    const quick = await planAtCentre();
    return { plain, refused, refused_class: refusedClass, limited, quick,
             goal: goal.split(",").map(Number) };
  },
  async bench() {
    const session = await page.createCDPSession();
    await session.send("Performance.enable");
    // The page's main-thread times [s]: all its tasks, and their script, style and layout parts.
    const DURATIONS = { cpu: "TaskDuration", script: "ScriptDuration", style: "RecalcStyleDuration",
                        layout: "LayoutDuration" };
    const durations = async () => {
      const { metrics } = await session.send("Performance.getMetrics");
      return Object.fromEntries(Object.entries(DURATIONS).map(
        ([key, name]) => [key, metrics.find((m) => m.name === name).value]));
    };
    await page.evaluate(() => window.fivebarPanel.resetStats());
    if (args.trace) await page.tracing.start({ path: args.trace, categories: ["devtools.timeline"] });
    const start = await durations();
    const wallStart = Date.now();
    await new Promise((r) => setTimeout(r, Number(args.seconds) * 1000));
    const end = await durations();
    const wall = (Date.now() - wallStart) / 1000;
    if (args.trace) await page.tracing.stop();
    const figures = await page.evaluate(() => window.fivebarPanel.stats());
    const percent = (key) => (100 * (end[key] - start[key])) / wall;
    return { ...figures, page_cpu_percent: percent("cpu"), script_percent: percent("script"),
             style_percent: percent("style"), layout_percent: percent("layout") };
  },
};

let summary;
try {
  await page.goto(args.url, { waitUntil: "load", timeout: TIMEOUT_MS });
  await waitForText("joint-q1", (t) => /^-?[0-9]/.test(t));
  await waitForText("connection", (t) => t === "live");
  console.log("ready");
  const scenario = scenarios[args.scenario];
  if (!scenario) throw new Error(`no scenario ${args.scenario}`);
  const result = await scenario();
  if (args.screenshot) await page.screenshot({ path: args.screenshot, fullPage: true });
  summary = { scenario: args.scenario, ...result, hooks: await hooks(), console_errors: consoleErrors };
} catch (error) {
  console.error(`check_panel: ${error.stack ?? error}`);
  if (args.screenshot) await page.screenshot({ path: args.screenshot, fullPage: true }).catch(() => {});
  await browser.close();
  process.exit(1);
}
await browser.close();
console.log(JSON.stringify(summary));
