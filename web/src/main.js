// The gelcrawl explorer page: inputs, the run in a Web Worker (web/src/worker.js, the Rust core
// compiled to WebAssembly), the animation of the crawler in its channel, the trajectory and the
// step per cycle, the locking verdict, the paper's closed-form step; download and load
// scenario files. Every number shown comes from the simulator's output (the CLI's --json
// document) and is printed with the CLI report's digits (src/report.rs).

const $ = (id) => document.getElementById(id);
const SVG = "http://www.w3.org/2000/svg";

// ---- the worker
const worker = new Worker("worker.js", { type: "module" });
let nextId = 1;
const pending = new Map();
worker.onmessage = (ev) => {
  const m = ev.data;
  const p = pending.get(m.id);
  if (!p) return;
  if ("progress" in m) { p.progress?.(m.progress); return; }
  pending.delete(m.id);
  if (m.ok) p.resolve(m); else p.reject(new Error(m.error));
};
function call(op, args = {}, progress) {
  const id = nextId++;
  return new Promise((resolve, reject) => {
    pending.set(id, { resolve, reject, progress });
    worker.postMessage({ id, op, ...args });
  });
}

// ---- formatting: the digits of the CLI's text report
const cm = (m) => m * 100;
const fixed = (x, d) => (x === null || x === undefined || !Number.isFinite(x) ? "n/a" : x.toFixed(d));
export const format = {
  step: (m) => fixed(m === null ? null : cm(m), 4), // cm/cycle, as `gelcrawl run`
  speed: (v) => fixed(v === null ? null : cm(v) * 60, 4), // cm/min
  stuck: (m) => fixed(cm(m), 3), // cm
  percent: (f) => fixed(f * 100, 1), // % of L0
  ratio: (x) => fixed(x, 3),
};
// a value in an input: SI converted to the field's unit, without binary noise
const show = (x) => (x === null || x === undefined ? "" : String(+x.toPrecision(12)));

// ---- the scenario: a base text (a preset or a loaded file) and the fields as typed values
// (set by the library's Scenario::with in the worker), shown as the equivalent --set overrides
const state = { file: null, text: null, base: null, fields: null, run: null, frame: 0, playing: false };
const FIELDS = [
  // id, override key, unit appended to a bare number, value of the base scenario's fields
  { id: "f-conf", key: () => $("f-conf-kind").value === "channel_radius" ? "geometry.channel_radius" : "geometry.confinement",
    unit: () => $("f-conf-kind").value === "channel_radius" ? "cm" : "",
    initial: (f) => $("f-conf-kind").value === "channel_radius" ? show(cm(f.channel_radius_m)) : show(f.confinement) },
  { id: "f-sw", key: () => "friction.s_over_w", unit: () => "", initial: (f) => show(f.s_over_w) },
  { id: "f-dry", key: () => "geometry.dry_length", unit: () => "cm", initial: (f) => show(cm(f.dry_length_m)) },
  { id: "f-mode", key: () => "schedule.mode", unit: () => "", initial: (f) => f.schedule_mode },
  { id: "f-tcold", key: () => "schedule.t_cold", unit: () => "min", initial: (f) => show(f.t_cold_s === null ? null : f.t_cold_s / 60) },
  { id: "f-thot", key: () => "schedule.t_hot", unit: () => "min", initial: (f) => show(f.t_hot_s === null ? null : f.t_hot_s / 60) },
  { id: "f-cycles", key: () => "schedule.cycles", unit: () => "", initial: (f) => show(f.cycles) },
];
const NUMBER = /^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/;

// the fields that differ from the base scenario's: [key, the text typed, the field's unit]
function changed() {
  const out = [];
  const kindChanged = $("f-conf-kind").value !== state.base.confinement_key;
  for (const f of FIELDS) {
    const v = $(f.id).value.trim();
    const differs = f.id === "f-conf" ? kindChanged || v !== f.initial(state.base) : v !== f.initial(state.base);
    if (differs) out.push([f.key(), v, f.unit()]);
  }
  return out;
}

// the changed fields as typed values, [key, value] pairs for the library's Scenario::with: a
// bare number in a field without a unit is a number; with a unit, the quantity "v unit" (read by
// the library as in a file, so "0.8 cm" is exactly the CLI's 0.008 m); anything else the text
// as typed (refused by the library with the CLI's message for the same --set)
function values() {
  return changed().map(([key, v, unit]) => {
    if (!NUMBER.test(v)) return [key, v];
    if (unit) return [key, `${v} ${unit}`];
    const x = Number(v);
    return [key, Number.isFinite(x) ? x : v];
  });
}

// the same as the --set overrides of the command line shown (`gelcrawl run FILE --set ...`)
function overrides() {
  return changed().map(([key, v, unit]) => `${key}=${unit && NUMBER.test(v) ? `${v} ${unit}` : v}`);
}

function setFields(f) {
  $("f-conf-kind").value = f.confinement_key;
  for (const x of FIELDS) {
    $(x.id).value = x.initial(f);
  }
  $("f-sw").disabled = f.s_over_w === null;
  timingFields();
  $("description").textContent = f.description;
}

// t_cold and t_hot are not used under the protocol (docs/model.md §13), nor without a square wave
function timingFields() {
  const f = state.fields || state.base;
  const protocol = $("f-mode").value === "protocol";
  $("f-tcold").disabled = f.t_cold_s === null || protocol;
  $("f-thot").disabled = f.t_hot_s === null || protocol;
  $("f-mode").disabled = f.t_cold_s === null && !protocol;
}

// the cycle (1-based) at time t: the first whose end is after t (under the protocol the
// cycles have different lengths, so not t / period)
function cycleAt(r, t) {
  const k = r.cycles.findIndex((c) => t < c.end_s);
  return k < 0 ? r.cycles.length : k + 1;
}

const quote = (a) => (/^[\w.,:/=+-]+$/.test(a) ? a : `'${a.replace(/'/g, "'\\''")}'`);
function showCommand(ov) {
  $("cli").textContent = ["gelcrawl", "run", state.file, ...ov.flatMap((o) => ["--set", o])].map(quote).join(" ");
}

function setError(message) {
  $("error").textContent = message ? `error: ${message}` : "";
  $("run").disabled = !!message;
  $("download").disabled = !!message;
}

// validates the fields through the library's loader (the CLI's messages); returns the fields
async function validate() {
  const ov = overrides();
  showCommand(ov);
  try {
    const { fields } = await call("inspect", { text: state.text, file: state.file, values: values() });
    setError(null);
    state.fields = fields;
    return fields;
  } catch (e) {
    setError(e.message);
    state.fields = null;
    return null;
  }
}

async function loadScenario(file, text) {
  try {
    const { fields } = await call("inspect", { text, file, values: [] });
    state.file = file;
    state.text = text;
    state.base = fields;
    state.fields = fields;
    setFields(fields);
    setError(null);
    showCommand([]);
    $("source").textContent = file;
  } catch (e) {
    setError(e.message);
  }
}

// ---- running
async function run() {
  const fields = await validate();
  if (!fields) return;
  const vals = values();
  $("run").disabled = true;
  $("status").textContent = "running…";
  $("status").dataset.state = "running";
  $("progress").value = 0;
  try {
    const m = await call("run", { text: state.text, file: state.file, values: vals }, (f) => {
      $("progress").value = f;
    });
    $("progress").value = 1;
    state.run = { ...m.summary, frames: m.frames, ms: m.ms, result: JSON.parse(m.summary.run_json) };
    showResults(state.run);
    $("status").textContent = `done in ${m.ms.toFixed(0)} ms in the browser`;
    $("status").dataset.state = "done";
  } catch (e) {
    setError(e.message);
    $("status").textContent = "failed";
    $("status").dataset.state = "failed";
  } finally {
    $("run").disabled = !!$("error").textContent;
  }
}

function showResults(run) {
  const r = run.result;
  const n = r.cycles.length;
  $("mean-step").textContent = format.step(r.mean_step_m);
  $("mean-step-label").textContent = `mean step (least squares, cycles 1–${n})`;
  $("steady-step").textContent = format.step(r.mean_step_steady_m);
  $("steady-step-label").textContent = `steady step (cycles 2–${n})`;
  $("speed").textContent = format.speed(r.speed_m_per_s);
  $("period").textContent = (r.period_s / 60).toFixed(2);
  $("closed-form").textContent = format.step(run.closed_form.step_m);
  $("closed-form-ratio").textContent =
    r.mean_step_steady_m === null ? "n/a" : (r.mean_step_steady_m / run.closed_form.step_m).toFixed(3);
  $("cf-alpha").textContent = run.closed_form.alpha.toFixed(3);
  $("cf-epsbar").textContent = run.closed_form.eps_bar.toFixed(4);
  $("cf-l0").textContent = format.stuck(run.closed_form.reference_length_m);
  const l = r.locking;
  $("verdict").textContent = r.locked ? "FRICTION-LOCKED" : "not locked";
  $("verdict").className = r.locked ? "locked" : "free";
  $("stuck").textContent = format.stuck(l.stuck_length_m);
  $("stuck-fraction").textContent = format.percent(l.stuck_fraction);
  $("sign-changes").textContent = String(l.max_sign_changes);
  $("step-ratio").textContent = format.ratio(l.step_ratio_last_first);
  $("criterion").textContent = l.criterion;
  $("run-time").textContent = `${run.ms.toFixed(0)} ms`;
  $("solver").textContent = `${r.solver.method}: ${r.solver.steps} steps, ${r.elements} elements`;
  const body = $("cycle-steps");
  body.replaceChildren();
  for (const c of r.cycles) {
    const tr = document.createElement("tr");
    for (const [cls, text] of [["cycle", String(c.index)], ["step", format.step(c.step_m)], ["centre", format.step(c.centre_m)],
      ["eps-max", fixed(c.eps_max, 4)], ["stuck", format.stuck(c.stuck_length_m)],
      ["cold", fixed(c.cold_s / 60, 2)], ["hot", fixed(c.hot_s / 60, 2)]]) {
      const td = document.createElement("td");
      td.className = cls;
      td.textContent = text;
      tr.append(td);
    }
    body.append(tr);
  }
  drawTrajectory(run);
  drawSteps(run);
  drawColourBar(run);
  $("export").disabled = false;
  $("frame").max = String(run.scene.frame_count - 1);
  setFrame(0);
  play(true);
}

// ---- plots (SVG by hand)
function axes(svg, w, h, m, x0, x1, y0, y1, xlabel, ylabel) {
  svg.replaceChildren();
  svg.setAttribute("viewBox", `0 0 ${w} ${h}`);
  const el = (tag, attrs, text) => {
    const e = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
    if (text !== undefined) e.textContent = text;
    svg.append(e);
    return e;
  };
  const sx = (x) => m.l + ((x - x0) / (x1 - x0 || 1)) * (w - m.l - m.r);
  const sy = (y) => h - m.b - ((y - y0) / (y1 - y0 || 1)) * (h - m.t - m.b);
  const ticks = (a, b) => {
    const step = 10 ** Math.floor(Math.log10((b - a) / 4 || 1));
    const k = [1, 2, 5, 10].find((f) => (b - a) / (f * step) <= 6) * step;
    const out = [];
    for (let t = Math.ceil(a / k) * k; t <= b + 1e-9 * k; t += k) out.push(+t.toPrecision(10));
    return out;
  };
  for (const t of ticks(x0, x1)) {
    el("line", { x1: sx(t), x2: sx(t), y1: m.t, y2: h - m.b, class: "grid" });
    el("text", { x: sx(t), y: h - m.b + 14, "text-anchor": "middle" }, String(t));
  }
  for (const t of ticks(y0, y1)) {
    el("line", { x1: m.l, x2: w - m.r, y1: sy(t), y2: sy(t), class: "grid" });
    el("text", { x: m.l - 4, y: sy(t) + 4, "text-anchor": "end" }, String(t));
  }
  el("rect", { x: m.l, y: m.t, width: w - m.l - m.r, height: h - m.t - m.b, class: "frame" });
  el("text", { x: (m.l + w - m.r) / 2, y: h - 4, "text-anchor": "middle" }, xlabel);
  el("text", { x: 12, y: (m.t + h - m.b) / 2, "text-anchor": "middle", transform: `rotate(-90 12 ${(m.t + h - m.b) / 2})` }, ylabel);
  return { el, sx, sy };
}

function drawTrajectory(run) {
  const tr = run.trajectory;
  const t1 = tr.t[tr.t.length - 1] / 60;
  const lo = Math.min(...tr.back) * 100;
  const hi = Math.max(...tr.front) * 100;
  const { el, sx, sy } = axes($("trajectory"), 640, 260, { l: 48, r: 12, t: 10, b: 34 }, 0, t1, Math.min(0, lo), hi,
    "time [min]", "position [cm]");
  const every = Math.max(1, Math.floor(tr.t.length / 1500));
  for (const [key, cls] of [["front", "front"], ["centre", "centre"], ["back", "back"]]) {
    let d = "";
    for (let i = 0; i < tr.t.length; i += every) d += `${d ? "L" : "M"}${sx(tr.t[i] / 60).toFixed(1)},${sy(tr[key][i] * 100).toFixed(1)}`;
    el("path", { d, class: `line ${cls}` });
  }
  state.cursor = el("line", { x1: sx(0), x2: sx(0), y1: 10, y2: 226, class: "cursor" });
  state.cursorX = sx;
}

function drawSteps(run) {
  const r = run.result;
  const steps = r.cycles.map((c) => c.step_m * 100);
  const cf = run.closed_form.step_m * 100;
  const top = Math.max(...steps, cf, 0) * 1.1 || 1;
  const bottom = Math.min(0, ...steps);
  const { el, sx, sy } = axes($("steps"), 640, 220, { l: 48, r: 12, t: 10, b: 34 }, 0.5, steps.length + 0.5, bottom, top,
    "cycle", "step [cm]");
  steps.forEach((s, k) => {
    const x = sx(k + 1);
    const bw = (sx(1.4) - sx(0.6));
    el("rect", { x: x - bw / 2, y: Math.min(sy(s), sy(0)), width: bw, height: Math.abs(sy(s) - sy(0)), class: "bar" });
  });
  el("line", { x1: sx(0.5), x2: sx(steps.length + 0.5), y1: sy(cf), y2: sy(cf), class: "closed-form" });
  el("text", { x: sx(steps.length + 0.5) - 4, y: sy(cf) - 4, "text-anchor": "end", class: "closed-form-label" }, "closed form (3.8)");
}

function drawColourBar(run) {
  const bar = $("colour-bar");
  const ctx = bar.getContext("2d");
  const cols = run.scene.colour_bar;
  for (let i = 0; i < bar.width; i++) {
    const c = cols[Math.min(cols.length - 1, Math.floor((i / bar.width) * cols.length))];
    ctx.fillStyle = rgb(c[0], c[1], c[2]);
    ctx.fillRect(i, 0, 1, bar.height);
  }
  $("strain-lo").textContent = run.scene.strain_lo.toFixed(3);
  $("strain-hi").textContent = run.scene.strain_hi.toFixed(3);
}
const rgb = (r, g, b) => `rgb(${Math.round(r * 255)},${Math.round(g * 255)},${Math.round(b * 255)})`;

// ---- the animation: the gel in its channel, coloured by strain, ridges, anchor points
function setFrame(k) {
  const run = state.run;
  if (!run) return;
  state.frame = Math.max(0, Math.min(run.scene.frame_count - 1, k));
  $("frame").value = String(state.frame);
  drawFrame(run, state.frame);
}

function drawFrame(run, k) {
  const canvas = $("scene");
  const ctx = canvas.getContext("2d");
  const { width: W, height: H } = canvas;
  const sc = run.scene;
  const n = sc.elements;
  const f = run.frames.subarray(k * sc.frame_stride, (k + 1) * sc.frame_stride);
  const [t, bathK, phase] = f;
  const x = f.subarray(3, 3 + n + 1);
  const radius = f.subarray(4 + n, 4 + 2 * n);
  const colour = f.subarray(4 + 2 * n, 4 + 5 * n);
  const stuck = f.subarray(4 + 5 * n, 5 + 6 * n);
  const shear = f.subarray(5 + 6 * n, 6 + 7 * n);
  // the view: the whole run's travel, true aspect ratio
  const tr = run.trajectory;
  const x0 = Math.min(...tr.back) - 0.1 * sc.channel_radius_m * 10;
  const x1 = Math.max(...tr.front) + 0.1 * sc.channel_radius_m * 10;
  const s = (W - 40) / (x1 - x0);
  const px = (xm) => 20 + (xm - x0) * s;
  const cy = H / 2 + 10;
  const R = sc.channel_radius_m * s;
  const h = sc.ridge_height_m * s;
  ctx.fillStyle = "#1b1e23";
  ctx.fillRect(0, 0, W, H);
  // channel wall at R + h, ridge tips at R
  ctx.fillStyle = "#4a525c";
  ctx.fillRect(0, cy - R - h - 6, W, 6);
  ctx.fillRect(0, cy + R + h, W, 6);
  const w = sc.ridge_spacing_m;
  ctx.fillStyle = "#8a939e";
  for (let j = Math.floor(x0 / w) - 1; j <= Math.ceil(x1 / w) + 1; j++) {
    const xr = px(j * w);
    // a saw tooth: gentle face towards +x (sliding forward is easy), steep face behind
    for (const sign of [-1, 1]) {
      const base = cy + sign * (R + h);
      ctx.beginPath();
      ctx.moveTo(xr - 0.35 * w * s, base);
      ctx.lineTo(xr, cy + sign * R);
      ctx.lineTo(xr, base);
      ctx.closePath();
      ctx.fill();
    }
  }
  // the gel: one quadrilateral per element, its radius from the element's cross-section
  for (let e = 0; e < n; e++) {
    const xa = px(x[e]);
    const xb = px(x[e + 1]);
    const ra = radius[e] * s;
    ctx.fillStyle = rgb(colour[3 * e], colour[3 * e + 1], colour[3 * e + 2]);
    ctx.fillRect(xa, cy - ra, xb - xa + 0.6, 2 * ra);
  }
  ctx.strokeStyle = "#111";
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(px(x[0]), cy - radius[0] * s);
  ctx.lineTo(px(x[0]), cy + radius[0] * s);
  ctx.moveTo(px(x[n]), cy - radius[n - 1] * s);
  ctx.lineTo(px(x[n]), cy + radius[n - 1] * s);
  ctx.stroke();
  // stuck nodes: a dark band on the gel's top and bottom edge over each run of stuck nodes
  // (0.3 mm wide for a single node), as the Foxglove scene's "stuck" entity
  ctx.fillStyle = "rgb(13,13,20)";
  const mark = 0.3e-3 * s;
  for (let i = 0; i <= n; i++) {
    if (stuck[i] !== 1) continue;
    let j = i;
    while (j < n && stuck[j + 1] === 1) j++;
    const xa = px(x[i]) - mark / 2;
    const xb = px(x[j]) + mark / 2;
    ctx.fillRect(xa, cy - R - 1, xb - xa, 3);
    ctx.fillRect(xa, cy + R - 2, xb - xa, 3);
    i = j;
  }
  // wall shear (the wall's stress on the gel along +x): arrows below the channel, one per group
  // of nodes (their mean), cyan +x (the wall pushes the gel forward), magenta -x; length
  // |shear| x scene.shear_arrow_m_per_pa (1 mm per 100 kPa), as the Foxglove scene's "wall_shear"
  const per = Math.max(1, Math.ceil((n + 1) / 50));
  const ya = cy + R + h + 14;
  for (let i = 0; i <= n; i += per) {
    const j = Math.min(i + per, n + 1);
    let sx = 0, st = 0;
    for (let q = i; q < j; q++) { sx += x[q]; st += shear[q]; }
    const tail = px(sx / (j - i));
    const len = (st / (j - i)) * sc.shear_arrow_m_per_pa * s;
    if (Math.abs(len) < 0.5) continue;
    const dir = Math.sign(len);
    const head = Math.min(0.35 * Math.abs(len), 6) * dir;
    ctx.strokeStyle = ctx.fillStyle = dir > 0 ? "rgb(51,204,230)" : "rgb(217,77,191)";
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(tail, ya);
    ctx.lineTo(tail + len - head, ya);
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(tail + len, ya);
    ctx.lineTo(tail + len - head, ya - 3);
    ctx.lineTo(tail + len - head, ya + 3);
    ctx.closePath();
    ctx.fill();
  }
  // anchor points: a marker above the channel, green extending, orange contracting
  for (const [xa, extending] of run.anchors[k]) {
    const p = px(xa);
    ctx.fillStyle = extending ? "rgb(26,178,51)" : "rgb(242,140,26)";
    ctx.beginPath();
    ctx.moveTo(p, cy - R - h - 8);
    ctx.lineTo(p - 7, cy - R - h - 22);
    ctx.lineTo(p + 7, cy - R - h - 22);
    ctx.closePath();
    ctx.fill();
    ctx.fillRect(p - 1, cy - R, 2, 2 * R);
  }
  // centre mark and label
  ctx.fillStyle = "#f2cc40";
  const xc = px(0.5 * (x[0] + x[n]));
  ctx.fillRect(xc - 1, cy + R + h + 20, 2, 10);
  ctx.font = "14px sans-serif";
  ctx.fillText(
    `t = ${(t / 60).toFixed(2)} min · cycle ${cycleAt(run.result, t)} · ` +
      `${phase === 0 ? "cold: swelling" : "hot: shrinking"} · bath ${(bathK - 273.15).toFixed(1)} °C · ` +
      `centre ${(cm(0.5 * (x[0] + x[n]))).toFixed(3)} cm`,
    12, 20);
  // the scale: 1 cm
  ctx.fillStyle = "#ccc";
  ctx.fillRect(20, H - 14, 0.01 * s, 3);
  ctx.fillText("1 cm", 24 + 0.01 * s, H - 8);
  if (state.cursor) {
    const cx = state.cursorX(t / 60);
    state.cursor.setAttribute("x1", cx);
    state.cursor.setAttribute("x2", cx);
  }
  $("frame-time").textContent = `${(t / 60).toFixed(2)} min`;
}

let lastTick = 0;
function tick(now) {
  if (!state.playing || !state.run) return;
  // about 60 simulated seconds per second of playback at speed 1 (the recordings' time scale)
  const framesPerSecond = Number($("speed-factor").value);
  if (now - lastTick >= 1000 / framesPerSecond) {
    lastTick = now;
    const next = state.frame + 1;
    if (next >= state.run.scene.frame_count) { play(false); return; }
    setFrame(next);
  }
  requestAnimationFrame(tick);
}
function play(on) {
  state.playing = on;
  $("play").textContent = on ? "Pause" : "Play";
  if (on) {
    if (state.run && state.frame >= state.run.scene.frame_count - 1) setFrame(0);
    requestAnimationFrame(tick);
  }
}

// ---- files
function download(name, text, type) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}
const safe = (s) => s.replace(/[^\w.-]+/g, "_");

// ---- wiring
async function start() {
  const { presets } = await call("presets");
  const sel = $("preset");
  for (const p of presets) {
    const o = document.createElement("option");
    o.value = p.file;
    o.textContent = p.file.replace(/\.toml$/, "");
    sel.append(o);
  }
  state.presets = presets;
  sel.value = "paper-c0.67-sw0.5.toml";
  await loadScenario(sel.value, presets.find((p) => p.file === sel.value).text);
  sel.onchange = () => { const p = presets.find((q) => q.file === sel.value); loadScenario(p.file, p.text); };
  $("file-input").onchange = async (ev) => {
    const file = ev.target.files[0];
    if (!file) return;
    sel.value = "";
    await loadScenario(file.name, await file.text());
    ev.target.value = "";
  };
  for (const f of FIELDS) $(f.id).addEventListener("change", validate);
  $("f-mode").addEventListener("change", timingFields);
  $("f-conf-kind").onchange = () => {
    // show the value of the other key of the same channel
    const b = state.fields || state.base;
    $("f-conf").value = $("f-conf-kind").value === "channel_radius" ? show(cm(b.channel_radius_m)) : show(b.confinement);
    validate();
  };
  $("run").onclick = run;
  $("download").onclick = async () => {
    const f = await validate();
    if (f) download(`${safe(f.name)}.toml`, f.resolved_toml, "application/toml");
  };
  $("export").onclick = () => {
    if (state.run) download(`${safe(state.run.result.scenario)}.json`, state.run.run_json, "application/json");
  };
  $("play").onclick = () => play(!state.playing);
  $("frame").oninput = () => { play(false); setFrame(Number($("frame").value)); };
  $("status").textContent = "ready";
  $("status").dataset.state = "ready";
}

// the test harness (scripts/web/check.mjs) reads the state through this
window.gelcrawl = { state, format, setFrame, overrides, values };
start().catch((e) => setError(e.message));
