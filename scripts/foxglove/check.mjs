// Replays a gelcrawl recording in the real Foxglove Studio app (1.48, from @foxglove/studio-base)
// in headless Chromium with the shipped layout, and checks what the app shows against what an
// independent decoder (expected.py, the PyPI `mcap` reader) reads in the file:
//   - the Problems list is empty and the time range is shown (start and end = the file's);
//   - after a few seconds of playback, the State panel, the position plot (its legend and its
//     data) and the strain plot (its data) hold the values of the file at the same log time;
//   - the playback clock reads the log time as time of day from 00:00:00 (docs/foxglove.md);
//   - every message path of the layout and of docs/foxglove.md resolves in the app (a panel
//     per path shows the decoder's value).
// Usage: node check.mjs --mcap FILE --expected FILE.json --layout foxglove/layout.json
//          --docs docs/foxglove.md --modules DIR/node_modules [--screenshot OUT.png]
import { chromium } from "playwright-core";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { serve } from "./serve.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, "")] = process.argv[i + 1];
for (const k of ["mcap", "expected", "layout", "docs", "modules"]) {
  if (!args[k]) throw new Error(`missing --${k}`);
}
const name = path.basename(args.mcap);
const expected = JSON.parse(fs.readFileSync(args.expected, "utf8"));
const failures = [];
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${name}: ${what}`);
  if (!ok) failures.push(what);
};
const nsToSec = (ns) => `${Math.floor(ns / 1e9)}.${String(ns % 1e9).padStart(9, "0")}`;
const statesAt = (ns) => expected.states.filter((s) => s.log_time === ns).map((s) => s.message);
// the last state at or before a log time (the one a panel shows at that playback time)
const stateAtOrBefore = (ns) => {
  let last;
  for (const s of expected.states) if (s.log_time <= ns) last = s;
  return last;
};

// ---- message paths of the layout and the docs, checked through the app below
const layout = JSON.parse(fs.readFileSync(args.layout, "utf8"));
const layoutPaths = [];
(function collect(v) {
  if (typeof v === "string" && v.startsWith("/crawler/")) layoutPaths.push(v);
  else if (v && typeof v === "object") Object.values(v).forEach(collect);
})(layout.configById);
const docsPaths = [...fs.readFileSync(args.docs, "utf8").matchAll(/`(\/crawler\/[a-z]+(?:[.[][^`\s]*)?)`/g)].map((m) => m[1]);
// `.back_m` after `/crawler/state.centre_m` in the docs is shorthand for the same topic
const allPaths = [...new Set([...layoutPaths, ...docsPaths])].filter((p) => /[.[]/.test(p));
check(allPaths.length >= 8, `${allPaths.length} message paths found in the layout and docs`);

function pathsLayout() {
  // one State (RawMessages) panel per path, laid out as a balanced tree of splits
  const configById = {};
  const ids = allPaths.map((p, k) => {
    const id = `RawMessages!path${k}`;
    configById[id] = { topicPath: p, diffTopicPath: "", diffMethod: "custom", diffEnabled: false, showFullMessageForDiff: false, expansion: "all", foxglovePanelTitle: p };
    return id;
  });
  const tree = (xs, dir) => xs.length === 1 ? xs[0] : {
    first: tree(xs.slice(0, xs.length >> 1), dir === "row" ? "column" : "row"),
    second: tree(xs.slice(xs.length >> 1), dir === "row" ? "column" : "row"),
    direction: dir, splitPercentage: 100 * (xs.length >> 1) / xs.length,
  };
  return { configById, globalVariables: {}, userNodes: {}, playbackConfig: { speed: 1 }, layout: tree(ids, "row") };
}

// ---- the page: studio-base's App hosted by boot.js, files served on loopback
const nm = args.modules;
const server = await serve([
  ["/index.html", path.join(here, "index.html")],
  ["/boot.js", path.join(here, "boot.js")],
  ["/vendor/react.production.min.js", path.join(nm, "react/umd/react.production.min.js")],
  ["/vendor/react-dom.production.min.js", path.join(nm, "react-dom/umd/react-dom.production.min.js")],
  ["/studio/", path.join(nm, "@foxglove/studio-base/assets")],
  ["/data/run.mcap", args.mcap],
], { "/layouts.json": () => JSON.stringify({ gelcrawl: layout, paths: pathsLayout() }) });
const origin = `http://127.0.0.1:${server.address().port}`;
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), "gelcrawl-chromium-"));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"],
  viewport: { width: 1600, height: 1000 },
  timezoneId: "UTC",
  locale: "en-US",
  acceptDownloads: true,
});
const problems = [];
try {
  const page = context.pages()[0] ?? (await context.newPage());
  // nothing but loopback: whatever the app tries to reach elsewhere is refused at once
  await page.route((url) => !url.href.startsWith(origin), (route) => route.abort());
  page.on("console", (m) => {
    if (m.type() === "error" && /Player problem|Error in topic|not currently supported/.test(m.text())) problems.push(m.text().slice(0, 300));
  });
  page.on("pageerror", (e) => problems.push(`page error: ${String(e).slice(0, 300)}`));
  const open = async (layoutId) => {
    const url = `${origin}/?ds=remote-file&ds.url=${encodeURIComponent(`${origin}/data/run.mcap`)}&layoutId=${layoutId}`;
    await page.goto(url);
    await page.waitForFunction(() => window.__gelcrawlBooted || window.__gelcrawlBootError, null, { timeout: 60000 });
    const err = await page.evaluate(() => window.__gelcrawlBootError);
    if (err) throw new Error(`the app did not start: ${err}`);
  };
  // a panel by its id in the layout
  const panel = (id) => page.locator(`[data-testid="panel-mouseenter-container ${id}"]`);
  const panelText = async (id) => (await panel(id).innerText()).replace(/\u200b/g, "").replace(/[^\S\n]+\n/g, " \n");
  const STATE = "RawMessages!gelcrawl-state", POSITION = "Plot!gelcrawl-position";
  const STRAIN = "Plot!gelcrawl-strain", LOG = "RosOut!gelcrawl-log";

  await open("gelcrawl");
  // the time range: shown as soon as the file is indexed
  await page.waitForFunction(() => /END TIME\s*\n\s*\d/.test(document.body.innerText), null, { timeout: 60000 });
  const body = await page.evaluate(() => document.body.innerText);
  const field = (label) => (new RegExp(`${label}\\s*\\n\\s*([^\\n]+)`).exec(body) ?? [])[1];
  check(field("START TIME") === nsToSec(expected.start_ns), `start time shown ${field("START TIME")} = file's ${nsToSec(expected.start_ns)}`);
  check(field("END TIME") === nsToSec(expected.end_ns), `end time shown ${field("END TIME")} = file's ${nsToSec(expected.end_ns)}`);

  // let the panels load, then a few seconds of playback at 1x
  await panel(STATE).getByText("centre_m").waitFor({ timeout: 60000 });
  await page.waitForTimeout(2000);
  const clock = async () => {
    const el = page.getByTestId("PlaybackTime-text");
    const v = await el.evaluate((e) => e.querySelector("input")?.value ?? e.textContent);
    return String(v).trim();
  };
  const before = await clock();
  // Space toggles playback (the app's keyboard shortcut)
  await page.mouse.click(5, 995);
  await page.keyboard.press("Space");
  await page.waitForTimeout(5000);
  await page.keyboard.press("Space");
  await page.waitForTimeout(1500);
  check(before !== (await clock()), `playback ran: clock ${before} -> ${await clock()}`);

  // Problems: none
  await page.getByRole("tab", { name: "Problems" }).click();
  const noProblems = await page.getByText("No problems found").isVisible();
  check(noProblems && problems.length === 0, `Problems list empty${problems.length ? `: ${problems.join(" | ")}` : ""}`);
  await page.getByRole("tab", { name: "Topics" }).click();

  // the State panel: the message at the current time, field by field
  const stateText = await panelText(STATE);
  const at = /gelcrawl\.State @ (\d+)\.(\d{9}) sec/.exec(stateText);
  check(at !== null, `State panel shows a gelcrawl.State with its time`);
  const shownNs = at ? Number(at[1]) * 1e9 + Number(at[2]) : NaN;
  // 5 s of wall-clock playback from 0.1 s: headless Chromium renders slower than real time and
  // reaches 2.2-5 s of log time depending on the machine's load (measured 2.2-2.8 s on 2 busy
  // cores), so the check is that it went well past the start, not how far
  check(shownNs >= 1e9, `playback went on: the State panel is at ${nsToSec(shownNs)} s`);
  const candidates = statesAt(shownNs);
  check(candidates.length > 0, `the decoder has a state at ${nsToSec(shownNs)} s`);
  // the panel's tree: "key \nvalue" per field
  const shown = {};
  for (const m of stateText.matchAll(/^([a-z_]+) *\n([^\n]+)$/gm)) if (!(m[1] in shown)) shown[m[1]] = m[2].trim();
  const fields = ["t_s", "t_min", "record", "phase", "cycle", "cycles_finished", "centre_m", "back_m", "front_m", "length_m", "gel_temperature_c", "chi", "mean_phi"];
  const fmt = (v) => (typeof v === "string" ? JSON.stringify(v) : String(v));
  const match = candidates.find((c) => fields.every((f) => fmt(c[f]) === shown[f]));
  check(match !== undefined, `State panel = decoder at ${nsToSec(shownNs)} s: ${fields.map((f) => `${f} ${shown[f]}`).join(", ")}`);
  if (match && match.last_step_m !== undefined) check(fmt(match.last_step_m) === shown.last_step_m, `State panel last_step_m ${shown.last_step_m}`);

  // the playback clock (default time-of-day display): hh:mm:ss since 00:00:00 = log time
  const clockText = await clock();
  const c = /^(\d{1,2}):(\d{2}):(\d{2}\.\d{3}) ([AP]M)/.exec(clockText);
  const clockSec = c ? ((Number(c[1]) % 12) + (c[4] === "PM" ? 12 : 0)) * 3600 + Number(c[2]) * 60 + Number(c[3]) : NaN;
  const interval = (expected.states[1].log_time - expected.states[0].log_time) / 1e9;
  check(clockSec * 1e9 >= shownNs - 1e6 && clockSec * 1e9 < shownNs + interval * 1e9 + 1e6,
    `playback clock ${clockText} reads the log time ${nsToSec(shownNs)} s (simulated ${match ? match.t_min.toFixed(2) : "?"} min)`);

  // the position plot: legend values at the current time and every point of its data
  const legend = await panelText(POSITION);
  const current = stateAtOrBefore(shownNs);
  for (const [label, key] of [["centre", "centre_m"], ["back", "back_m"], ["front", "front_m"]]) {
    const v = (new RegExp(`${label}\\s*\\n?\\s*(-?[0-9.e-]+)`).exec(legend) ?? [])[1];
    const ok = candidates.some((s) => String(s[key]) === v) || (current && String(current.message[key]) === v);
    check(ok, `position plot legend ${label} ${v} = decoder's ${key} at ${nsToSec(shownNs)} s`);
  }
  const csv = async (title) => {
    const [download] = await Promise.all([
      page.waitForEvent("download"),
      panel(title).getByTitle("Download plot data as CSV").click(),
    ]);
    const rows = fs.readFileSync(await download.path(), "utf8").trim().split("\n").slice(1).map((l) => l.split(","));
    return rows;
  };
  const posRows = await csv(POSITION);
  // series label -> field, from the layout
  const keyOf = Object.fromEntries(layout.configById[POSITION].paths.map((p) => [p.label, p.value.replace(/^.*\./, "")]));
  let posOk = 0;
  const posBad = [];
  for (const [, receive, , label, value] of posRows) {
    const [sec, nsec] = receive.split(".");
    const ns = Number(sec) * 1e9 + Number((nsec ?? "0").padEnd(9, "0"));
    const key = keyOf[label];
    if (statesAt(ns).some((s) => String(s[key]) === value)) posOk += 1;
    else posBad.push(`${label}@${receive}=${value}`);
  }
  check(posRows.length >= 3 * 40 && posBad.length === 0,
    `position plot data: ${posOk} of ${posRows.length} points = decoder${posBad.length ? `; differ: ${posBad.slice(0, 3).join(" ")}` : ""}`);

  // the strain plot: the profile at the current time, element by element
  const strainRows = await csv(STRAIN);
  const receive = strainRows.length ? strainRows[0][1] : "";
  const [ssec, snsec] = receive.split(".");
  const strainNs = Number(ssec) * 1e9 + Number((snsec ?? "0").padEnd(9, "0"));
  const want = expected.strains[String(strainNs)] ?? [];
  const same = strainRows.length === want.length && strainRows.every((r, k) => Number(r[0]) === k && r[4] === String(want[k]));
  check(strainNs === shownNs, `strain plot at the State panel's time (${receive} s)`);
  check(same && want.length > 0, `strain plot: ${strainRows.length} elements = decoder's strain at ${receive} s (e.g. element 0: ${strainRows[0]?.[4]} vs ${want[0]})`);

  // the log panel shows the run's log
  const logText = await panelText(LOG);
  check(expected.logs.length > 0 && logText.includes(expected.logs[0].message.slice(0, 40)), `Log panel shows "${expected.logs[0].message.slice(0, 40)}…"`);

  if (args.screenshot) {
    // the 3D panel's first-run hint covers the position plot's legend
    const hint = page.getByText("Open settings to configure topics and layers.");
    if (await hint.isVisible()) await hint.locator("xpath=..").getByRole("button").first().click({ timeout: 5000 }).catch(() => {});
    await page.mouse.move(0, 0);
    await page.screenshot({ path: args.screenshot });
    console.log(`     screenshot ${args.screenshot}`);
  }

  // every message path, through the app: a panel per path shows the decoder's value
  await open("paths");
  await page.waitForFunction(() => /END TIME\s*\n\s*\d/.test(document.body.innerText), null, { timeout: 60000 });
  await page.waitForTimeout(4000);
  for (const p of allPaths) {
    const text = await panelText(`RawMessages!path${allPaths.indexOf(p)}`);
    const [, topic, rest] = /^(\/crawler\/[a-z]+)(.*)$/.exec(p);
    const when = /@ (\d+)\.(\d{9}) sec\n/.exec(text);
    const ns = when ? Number(when[1]) * 1e9 + Number(when[2]) : NaN;
    const messages = topic === "/crawler/state" ? statesAt(ns) : [expected.first_profiles[String(ns)]].filter(Boolean);
    // the decoder's value along the path: fields, then [:] (all) or [k]
    const resolve = (m) => rest.split(/(?=[.[])/).filter(Boolean).reduce((v, part) => {
      if (v === undefined) return undefined;
      if (part === "[:]") return v;
      if (/^\[\d+\]$/.test(part)) return v[Number(part.slice(1, -1))];
      return v[part.slice(1)];
    }, m);
    const values = messages.map(resolve).filter((v) => v !== undefined);
    const shownValue = text.slice(when ? when.index + when[0].length : 0).trim();
    const agrees = values.some((v) => Array.isArray(v)
      ? shownValue.startsWith(`0 \n${v[0]}\n1 \n${v[1]}\n`)
      : shownValue === (typeof v === "string" ? JSON.stringify(v) : String(v)));
    check(when !== null && agrees, `path ${p} resolves in the app: ${shownValue.split("\n").slice(0, 4).join(" ")} at ${when ? nsToSec(ns) : "?"} s = decoder`);
  }
} finally {
  await context.close();
  server.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
if (failures.length) {
  console.log(`${name}: ${failures.length} check(s) failed`);
  process.exit(1);
}
console.log(`${name}: every check passed`);
