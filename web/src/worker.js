// The simulator's Web Worker: the gelcrawl core compiled to WebAssembly (web/crate), so a run
// never blocks the page. Messages in: {id, op: "presets" | "inspect" | "run", text, file,
// overrides (--set strings, optional), values ([key, value] pairs: numbers in SI units, strings,
// set by the library's Scenario::with)}; out: {id, ok, ...} with progress messages
// {id, progress} during a run.
import init, { presets, inspect, run } from "../pkg/gelcrawl_web.js";

const ready = init({ module_or_path: new URL("gelcrawl_web_bg.wasm", self.location.href).href });

self.onmessage = async (ev) => {
  const { id, op, text, file } = ev.data;
  const overrides = ev.data.overrides ?? [];
  const values = JSON.stringify(ev.data.values ?? []);
  await ready;
  try {
    if (op === "presets") {
      self.postMessage({ id, ok: true, presets: JSON.parse(presets()) });
    } else if (op === "inspect") {
      self.postMessage({ id, ok: true, fields: JSON.parse(inspect(text, file, overrides, values)) });
    } else if (op === "run") {
      const start = performance.now();
      const r = run(text, file, overrides, values, (f) => self.postMessage({ id, progress: f }));
      const ms = performance.now() - start;
      const summary = JSON.parse(r.summary);
      const frames = r.frames;
      r.free();
      self.postMessage({ id, ok: true, summary, frames, ms }, [frames.buffer]);
    } else {
      throw new Error(`unknown operation ${op}`);
    }
  } catch (e) {
    self.postMessage({ id, ok: false, error: e instanceof Error ? e.message : String(e) });
  }
};
