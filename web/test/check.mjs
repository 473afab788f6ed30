// The browser explorer (web/dist/, scripts/build-web.sh) in headless Chromium, checked against
// the gelcrawl CLI on the same scenario files:
//   - the default scenario and a friction-locked one (s/w = 0.3): the steps, speed, closed-form
//     step and locking verdict shown equal `gelcrawl run --json` (and `compare --json`) to the
//     digits shown; the JSON the page exports equals the CLI's `--json` text byte for byte (the
//     wall time masked), every number bit-equal; "Download scenario" gives a file `gelcrawl run` runs to those numbers;
//   - a downloaded scenario loaded back into the page gives its inputs and the same run;
//   - the animation draws: two screenshots of the playing canvas differ in their gel pixels;
//   - bad input in a field is refused with the CLI's message for the same --set;
//   - the default run's time in the browser (WebAssembly, in the worker) against the native one.
// Usage: node web/test/check.mjs --dist web/dist --bin target/release/gelcrawl --scenarios scenarios
//          [--screenshot OUT.png] [--max-ms 1000] [--timing OUT.json]
import { chromium } from "playwright-core";
import { execFileSync, spawnSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { serve } from "../../scripts/foxglove/serve.mjs";

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, "")] = process.argv[i + 1];
for (const k of ["dist", "bin", "scenarios"]) if (!args[k]) throw new Error(`missing --${k}`);
const maxMs = Number(args["max-ms"] || 1000);
const failures = [];
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
};
const work = fs.mkdtempSync(path.join(os.tmpdir(), "gelcrawl-web-"));

// ---- the CLI: the reference numbers
function cli(cwd, ...argv) {
  const r = spawnSync(path.resolve(args.bin), argv, { cwd, encoding: "utf8" });
  return { status: r.status, stdout: r.stdout, stderr: r.stderr };
}
function cliText(cwd, ...argv) {
  const r = cli(cwd, ...argv);
  if (r.status !== 0) throw new Error(`gelcrawl ${argv.join(" ")}: exit ${r.status}: ${r.stderr}`);
  return r.stdout;
}
const cliJson = (cwd, ...argv) => JSON.parse(cliText(cwd, ...argv));
// the digits of `gelcrawl run`'s report (src/report.rs), written here independently of the page
const fixed = (x, d) => (x === null || x === undefined ? "n/a" : x.toFixed(d));
const digits = {
  step: (m) => fixed(m === null ? null : m * 100, 4),
  speed: (v) => fixed(v === null ? null : v * 100 * 60, 4),
  stuck: (m) => fixed(m * 100, 3),
  percent: (f) => fixed(f * 100, 1),
  ratio: (x) => fixed(x, 3),
};
// every difference between two JSON documents, the wall time excepted: [path, a, b]
function differences(a, b, at = "", out = []) {
  if (at === ".solver.wall_time_s") return out;
  if (a && b && typeof a === "object" && typeof b === "object" && Array.isArray(a) === Array.isArray(b)) {
    for (const k of new Set([...Object.keys(a), ...Object.keys(b)])) differences(a[k], b[k], `${at}.${k}`, out);
  } else if (!Object.is(a, b)) {
    out.push([at, a, b]);
  }
  return out;
}
const difference = (a, b) => {
  const d = differences(a, b);
  return d.length ? `${d.length} differ, first ${d[0][0]}: ${JSON.stringify(d[0][1])} vs ${JSON.stringify(d[0][2])}` : null;
};
// The exported JSON against the CLI's --json text, to the last digit: both are serde_json's
// pretty-printed text of the same document, so they must be byte-equal once the wall time (the
// one value that is measured, not computed) is masked. That holds because native builds take
// exp/ln/powf/tanh/sin/... from the libm crate, the library the wasm32 standard library uses
// (the `portable-math` feature, src/portable_math.rs); with glibc's the adaptive time stepping
// turned last-bit differences into ~77 differing numbers per run (docs/web.md).
const maskWall = (t) => t.replace(/("wall_time_s": )[^,\n}]+/g, "$1<masked>").trimEnd();
function exactDifferences(exportedText, refText) {
  const a = JSON.parse(exportedText), b = JSON.parse(refText);
  // every leaf, numbers compared as f64 (Object.is: bit-equal, +0 and -0 distinct)
  const leaves = differences(a, b);
  let maxRel = 0, at = "";
  for (const [p, x, y] of leaves) {
    if (typeof x === "number" && typeof y === "number") {
      const rel = Math.abs(x - y) / Math.max(Math.abs(x), Math.abs(y));
      if (rel > maxRel) { maxRel = rel; at = p; }
    }
  }
  return { textEqual: maskWall(exportedText) === maskWall(refText), leaves, maxRel, at };
}

// ---- the page
const server = await serve([["/", path.resolve(args.dist)]]);
const origin = `http://127.0.0.1:${server.address().port}`;
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync"],
});
const context = await browser.newContext({ acceptDownloads: true, viewport: { width: 1500, height: 1000 } });
const page = await context.newPage();
const consoleErrors = [];
page.on("pageerror", (e) => consoleErrors.push(String(e)));
page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
await page.goto(origin);
await page.waitForFunction(() => document.getElementById("status").dataset.state === "ready", null, { timeout: 60000 });
check(true, "the page loads and its worker instantiates the WebAssembly module");
const text = (id) => page.locator(`#${id}`).textContent();

async function setField(id, value) {
  await page.fill(`#${id}`, value);
  await page.evaluate(async (id) => {
    document.getElementById(id).dispatchEvent(new Event("change"));
    await new Promise((r) => setTimeout(r, 0));
  }, id);
  // the validation is a round trip to the worker
  await page.waitForFunction((cmd) => document.getElementById("cli").textContent !== cmd, await text("cli"), { timeout: 2000 }).catch(() => {});
  await page.waitForTimeout(150);
}

async function download(button, name) {
  const [dl] = await Promise.all([page.waitForEvent("download"), page.click(`#${button}`)]);
  const file = path.join(work, name, dl.suggestedFilename());
  fs.mkdirSync(path.dirname(file), { recursive: true });
  await dl.saveAs(file);
  return file;
}

async function runPage(label) {
  await page.evaluate(() => { document.getElementById("status").dataset.state = "clicked"; });
  await page.click("#run");
  await page.waitForFunction(() => ["done", "failed"].includes(document.getElementById("status").dataset.state), null, { timeout: 120000 });
  const state = await page.evaluate(() => document.getElementById("status").dataset.state);
  check(state === "done", `${label}: the run finishes (${await text("status")}${state === "failed" ? `: ${await text("error")}` : ""})`);
  return {
    meanStep: await text("mean-step"),
    steadyStep: await text("steady-step"),
    speed: await text("speed"),
    closedForm: await text("closed-form"),
    verdict: await text("verdict"),
    stuck: await text("stuck"),
    stuckFraction: await text("stuck-fraction"),
    signChanges: await text("sign-changes"),
    stepRatio: await text("step-ratio"),
    cycleSteps: await page.locator("#cycle-steps td.step").allTextContents(),
    cycleCold: await page.locator("#cycle-steps td.cold").allTextContents(),
    cycleHot: await page.locator("#cycle-steps td.hot").allTextContents(),
    command: await text("cli"),
    ms: await page.evaluate(() => window.gelcrawl.state.run.ms),
    progress: await page.evaluate(() => document.getElementById("progress").value),
  };
}

// the shown numbers against the CLI's on `file` (and the exported JSON, the command line)
function compare(label, shown, exportedText, ref, refText, closedForm) {
  const eq = (a, b, what) => check(a === b, `${label}: ${what} shown ${a}, CLI ${b}`);
  eq(shown.meanStep, digits.step(ref.mean_step_m), "mean step [cm/cycle]");
  eq(shown.steadyStep, digits.step(ref.mean_step_steady_m), "steady step [cm/cycle]");
  eq(shown.speed, digits.speed(ref.speed_m_per_s), "speed [cm/min]");
  eq(shown.closedForm, digits.step(closedForm), "closed-form step [cm/cycle] (compare --json)");
  eq(shown.verdict, ref.locked ? "FRICTION-LOCKED" : "not locked", "locking verdict");
  eq(shown.stuck, digits.stuck(ref.locking.stuck_length_m), "stuck core [cm]");
  eq(shown.stuckFraction, digits.percent(ref.locking.stuck_fraction), "stuck core [% of L0]");
  eq(shown.signChanges, String(ref.locking.max_sign_changes), "velocity sign changes");
  eq(shown.stepRatio, digits.ratio(ref.locking.step_ratio_last_first), "last/first step");
  eq(shown.cycleSteps.join(" "), ref.cycles.map((c) => digits.step(c.step_m)).join(" "), "steps per cycle [cm]");
  eq(shown.cycleCold.join(" "), ref.cycles.map((c) => (c.cold_s / 60).toFixed(2)).join(" "), "cold phase per cycle [min]");
  eq(shown.cycleHot.join(" "), ref.cycles.map((c) => (c.hot_s / 60).toFixed(2)).join(" "), "hot phase per cycle [min]");
  const n = exactDifferences(exportedText, refText);
  const first = n.leaves.slice(0, 3).map(([p, x, y]) => `${p}: ${JSON.stringify(x)} vs ${JSON.stringify(y)}`).join("; ");
  check(n.leaves.length === 0, `${label}: every value of the exported JSON is bit-equal to gelcrawl run --json's ` +
    `(${n.leaves.length} differ${n.leaves.length ? `, largest relative difference ${n.maxRel.toExponential(2)} at ${n.at}; ${first}` : ""})`);
  check(n.textEqual, `${label}: the exported JSON is byte-equal to gelcrawl run --json's text (the wall time masked)`);
}

async function scenarioCase(label, setup, expectLocked) {
  await setup();
  const shown = await runPage(label);
  check(shown.progress === 1, `${label}: the progress bar reached the end`);
  const exportedFile = await download("export", `${label}-export`);
  const exportedText = fs.readFileSync(exportedFile, "utf8");
  const tomlFile = await download("download", `${label}-scenario`);
  // the command line the page shows, run from the scenarios directory (a preset's file name)
  const argv = JSON.parse(await page.evaluate(() => JSON.stringify(["run", document.getElementById("cli").textContent])));
  const overrides = await page.evaluate(() => window.gelcrawl.overrides());
  const file = await page.evaluate(() => window.gelcrawl.state.file);
  const viaSet = cliJson(args.scenarios, "run", "--json", "--quiet", file, ...overrides.flatMap((o) => ["--set", o]));
  const viaFileText = cliText(path.dirname(tomlFile), "run", "--json", "--quiet", path.basename(tomlFile));
  const viaFile = JSON.parse(viaFileText);
  check(viaSet.locked === expectLocked, `${label}: the CLI finds locked = ${viaSet.locked} (${argv[1]})`);
  const d = difference(viaFile, viaSet);
  check(d === null, `${label}: the downloaded scenario runs in gelcrawl run to the same numbers as ${argv[1]}${d ? `: ${d}` : ""}`);
  const cf = cliJson(path.dirname(tomlFile), "compare", "--json", path.basename(tomlFile)).points[0].closed_form_step_m;
  compare(label, shown, exportedText, viaFile, viaFileText, cf);
  return { shown, tomlFile, ref: viaFile };
}

// 1. the default scenario (the preset selected at load)
const def = await scenarioCase("default", async () => {}, false);
const nativeWall = [];
for (let k = 0; k < 3; k++) {
  const t0 = process.hrtime.bigint();
  const r = cliJson(args.scenarios, "run", "--json", "--quiet", "paper-c0.67-sw0.5.toml");
  nativeWall.push({ process_s: Number(process.hrtime.bigint() - t0) / 1e9, solver_s: r.solver.wall_time_s });
}

// 2. the animation draws: two screenshots of the playing canvas
await page.evaluate(() => { window.gelcrawl.setFrame(0); });
await page.click("#play").catch(() => {});
if (!(await page.evaluate(() => window.gelcrawl.state.playing))) await page.click("#play");
await page.waitForTimeout(300);
const frameA = await page.evaluate(() => window.gelcrawl.state.frame);
const shotA = await page.locator("#scene").screenshot();
await page.waitForTimeout(700);
const frameB = await page.evaluate(() => window.gelcrawl.state.frame);
const shotB = await page.locator("#scene").screenshot();
const pixels = await page.evaluate(async ([a, b]) => {
  const decode = async (b64) => {
    const bmp = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
    const c = new OffscreenCanvas(bmp.width, bmp.height);
    const ctx = c.getContext("2d");
    ctx.drawImage(bmp, 0, 0);
    return ctx.getImageData(0, 0, bmp.width, bmp.height).data;
  };
  const [pa, pb] = [await decode(a), await decode(b)];
  // a gel pixel is on the strain scale: white to red (r = 255) or white to blue (b = 255);
  // the background, walls, ridges, labels and anchor markers are not
  const gel = (p, i) => p[i] >= 250 || p[i + 2] >= 250;
  let gelA = 0, gelB = 0, changed = 0;
  for (let i = 0; i < pa.length; i += 4) {
    const ga = gel(pa, i), gb = gel(pb, i);
    gelA += ga; gelB += gb;
    if ((ga || gb) && (ga !== gb || Math.abs(pa[i] - pb[i]) + Math.abs(pa[i + 1] - pb[i + 1]) + Math.abs(pa[i + 2] - pb[i + 2]) > 24)) changed++;
  }
  return { gelA, gelB, changed, total: pa.length / 4 };
}, [shotA.toString("base64"), shotB.toString("base64")]);
check(frameB > frameA, `animation: the playing animation advanced from frame ${frameA} to ${frameB}`);
check(pixels.gelA > 2000 && pixels.gelB > 2000, `animation: both screenshots show the gel (${pixels.gelA} and ${pixels.gelB} gel pixels of ${pixels.total})`);
check(pixels.changed > 300, `animation: ${pixels.changed} gel pixels changed between the two screenshots`);
if (args.screenshot) {
  await page.evaluate(() => { window.gelcrawl.state.playing = false; });
  await page.waitForTimeout(100);
  // a frame in the swelling phase of the third cycle
  await page.evaluate(() => {
    const r = window.gelcrawl.state.run;
    const stride = r.scene.frame_stride;
    let k = 0;
    while (k < r.scene.frame_count - 1 && r.frames[k * stride] < 2 * r.result.period_s + 90) k++;
    window.gelcrawl.setFrame(k);
    document.getElementById("play").textContent = "Play";
  });
  await page.screenshot({ path: args.screenshot, fullPage: true });
  console.log(`wrote ${args.screenshot}`);
}

// 3. the friction-locked design: s/w = 0.3 in its field
const locked = await scenarioCase("locked (s/w = 0.3)", () => setField("f-sw", "0.3"), true);

// 4. the downloaded locked scenario loaded back into the page
await page.setInputFiles("#file-input", locked.tomlFile);
await page.waitForFunction((name) => document.getElementById("source").textContent === name, path.basename(locked.tomlFile), { timeout: 5000 }).catch(() => {});
check(await text("source") === path.basename(locked.tomlFile), `load: the page reads ${path.basename(locked.tomlFile)}`);
check(await page.inputValue("#f-sw") === "0.3", `load: its s/w field reads ${await page.inputValue("#f-sw")}`);
const reloaded = await runPage("loaded file");
check(reloaded.cycleSteps.join(" ") === locked.shown.cycleSteps.join(" ") && reloaded.verdict === locked.shown.verdict,
  `load: the loaded file runs to the same steps (${reloaded.cycleSteps.join(" ")}) and verdict (${reloaded.verdict})`);

// 5. the protocol schedule chosen in its select (docs/model.md §13): phases end at events, so
// the per-cycle durations are outputs; t_cold and t_hot are not used and are disabled
await page.selectOption("#preset", "paper-c0.67-sw0.5.toml");
await page.waitForFunction(() => document.getElementById("source").textContent === "paper-c0.67-sw0.5.toml", null, { timeout: 5000 }).catch(() => {});
const protocol = await scenarioCase("protocol", async () => {
  const before = await text("cli");
  await page.selectOption("#f-mode", "protocol");
  await page.waitForFunction((cmd) => document.getElementById("cli").textContent !== cmd, before, { timeout: 2000 }).catch(() => {});
  await page.waitForTimeout(150);
  check(await page.isDisabled("#f-tcold") && await page.isDisabled("#f-thot"), "protocol: the t_cold and t_hot fields are disabled");
  check((await text("cli")).includes("schedule.mode=protocol"), `protocol: the command line says so (${await text("cli")})`);
}, false);
const durations = new Set(protocol.ref.cycles.map((c) => c.hot_s.toFixed(3)));
check(durations.size > 1, `protocol: the hot phases differ between cycles (${protocol.shown.cycleHot.join(" ")} min)`);
await page.selectOption("#f-mode", "fixed");

// 6. bad input: the CLI's message for the same --set on the same file
await page.selectOption("#preset", "paper-c0.67-sw0.5.toml");
await page.waitForFunction(() => document.getElementById("source").textContent === "paper-c0.67-sw0.5.toml");
for (const [id, value, set] of [
  ["f-sw", "-1", "friction.s_over_w=-1"],
  ["f-dry", "0.8 furlong", "geometry.dry_length=0.8 furlong"],
  ["f-cycles", "2.5", "schedule.cycles=2.5"],
  ["f-tcold", "-2", "schedule.t_cold=-2 min"],
]) {
  await page.selectOption("#preset", "paper-c0.67-sw0.5.toml");
  await page.waitForTimeout(200);
  await setField(id, value);
  const shown = (await text("error")).trim();
  const r = cli(args.scenarios, "run", "paper-c0.67-sw0.5.toml", "--set", set);
  check(r.status === 2, `bad input ${set}: the CLI exits 2 (${r.status})`);
  check(shown !== "" && shown === r.stderr.trim(), `bad input ${id} = "${value}": the page shows the CLI's message: ${shown}`);
  check(await page.isDisabled("#run"), `bad input ${id} = "${value}": Run is disabled`);
}

check(consoleErrors.length === 0, `no errors in the page's console${consoleErrors.length ? `: ${consoleErrors.join("; ")}` : ""}`);

// ---- the time of the default run
const native = Math.min(...nativeWall.map((w) => w.solver_s));
const nativeProcess = Math.min(...nativeWall.map((w) => w.process_s));
console.log(`timing: default 8-cycle run ${def.shown.ms.toFixed(0)} ms in the browser (WebAssembly, worker), ` +
  `native ${(native * 1000).toFixed(0)} ms (solver wall time; ${(nativeProcess * 1000).toFixed(0)} ms for the process)`);
check(def.shown.ms < maxMs, `timing: the default run takes ${def.shown.ms.toFixed(0)} ms in the browser (< ${maxMs} ms)`);
if (args.timing) {
  fs.writeFileSync(args.timing, JSON.stringify({ browser_ms: def.shown.ms, native_solver_ms: native * 1000, native_process_ms: nativeProcess * 1000 }, null, 2));
}

await browser.close();
server.close();
fs.rmSync(work, { recursive: true, force: true });
if (failures.length) {
  console.log(`${failures.length} check(s) failed`);
  process.exit(1);
}
console.log("web check passed");
