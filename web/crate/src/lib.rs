//! The gelcrawl simulator in the browser: the library's own scenario loader, simulation and
//! quasi-static closed form behind a small wasm-bindgen interface for the explorer page
//! (web/index.html, run in a Web Worker by web/src/worker.js).
//!
//! A scenario reaches the page as its TOML text and file name, `--set`-style overrides
//! (`friction.s_over_w=0.3`, read by [`gelcrawl::scenario::ScenarioSource`] exactly as `gelcrawl
//! run FILE --set ...` reads them) and the typed values of the page's fields (`[["friction.s_over_w",
//! 0.3], ["schedule.t_cold", "3 min"]]`, set by the library's `Scenario::with`: the scenario, and
//! the first error, of the same `--set` strings), so a bad value is refused with the CLI's
//! message and a run gives the CLI's numbers. Everything here returns data; the page draws it.

// the libm crate's maths natively, as the wasm32 build has them (docs/model.md §11)
use gelcrawl_portable_math as _;

use gelcrawl::display::{RIDGE_HEIGHT_M, RIDGE_SPACING_M, SHEAR_ARROW_M_PER_PA, StrainScale};
use gelcrawl::physics::Physics;
use gelcrawl::quasistatic::{self, Swelling};
use gelcrawl::scenario::{Confinement, Scenario, ScenarioSource, Value, Waveform};
use gelcrawl::simulate::{self, StepEvent, StepObserver};
use gelcrawl::trajectory::{SampleSink, Trajectory};
use serde::Serialize;
use std::path::PathBuf;
use wasm_bindgen::prelude::*;

include!(concat!(env!("OUT_DIR"), "/presets.rs"));

/// At most this many animation frames are kept (the sample interval is widened beyond it).
pub const MAX_FRAMES: usize = 4000;

/// Colours in the page's colour bar.
const COLOUR_BAR_SAMPLES: usize = 65;

/// At most this many progress reports per run.
const PROGRESS_REPORTS: f64 = 200.0;

/// The paper's scenarios as `[{file, text}]` JSON: the page's presets.
#[wasm_bindgen]
pub fn presets() -> String {
    #[derive(Serialize)]
    struct Preset<'a> {
        file: &'a str,
        text: &'a str,
    }
    let list: Vec<Preset> = PRESETS
        .iter()
        .map(|&(file, text)| Preset { file, text })
        .collect();
    serde_json::to_string(&list).expect("strings encode as JSON")
}

/// Loads scenario text named `file` with `overrides`, as `gelcrawl run FILE --set ...` does,
/// then sets the typed `values` in order (`Scenario::with`); the error is the CLI's message
/// (without its `error: ` prefix).
pub fn load(
    text: &str,
    file: &str,
    overrides: &[String],
    values: &[(String, Value)],
) -> Result<Scenario, String> {
    let source = ScenarioSource {
        path: Some(PathBuf::from(file)),
        text: text.to_string(),
    };
    let (s, _) = source.scenario(overrides).map_err(|e| e.to_string())?;
    if values.is_empty() {
        return Ok(s);
    }
    let values: Vec<(&str, Value)> = values
        .iter()
        .map(|(k, v)| (k.as_str(), v.clone()))
        .collect();
    s.with(&values).map_err(|e| e.to_string())
}

/// The typed values of the page's fields from their JSON, an array of `[key, value]` pairs in
/// the order they are set: a number is a number in SI units, a string a choice, a name or a
/// quantity with its unit (`"3 min"`, converted by the library as in a file), an array of
/// arrays of numbers a table (rows in SI units).
pub fn parse_values(json: &str) -> Result<Vec<(String, Value)>, String> {
    use serde_json::Value as J;
    let pairs: Vec<(String, J)> = serde_json::from_str(json)
        .map_err(|e| format!("the page's values are not [key, value] pairs: {e}"))?;
    pairs
        .into_iter()
        .map(|(key, v)| {
            let value = match &v {
                J::Number(n) => n.as_f64().map(Value::Number),
                J::String(t) => Some(Value::Text(t.clone())),
                J::Array(rows) => rows
                    .iter()
                    .map(|r| {
                        r.as_array()?
                            .iter()
                            .map(J::as_f64)
                            .collect::<Option<Vec<f64>>>()
                    })
                    .collect::<Option<Vec<Vec<f64>>>>()
                    .map(Value::Table),
                _ => None,
            };
            value.map(|x| (key.clone(), x)).ok_or_else(|| {
                format!(
                    "{key}: expected a number (SI units), a string or rows of numbers, found {v}"
                )
            })
        })
        .collect()
}

/// The inputs of the page, read from a resolved scenario (SI units; the page shows cm and min).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fields {
    pub name: String,
    pub description: String,
    /// "channel_radius" or "confinement": which of the two the scenario gives.
    pub confinement_key: &'static str,
    pub confinement: f64,
    pub channel_radius_m: f64,
    /// None when the friction coefficients are given directly.
    pub s_over_w: Option<f64>,
    pub dry_length_m: f64,
    /// "fixed" or "protocol" (`schedule.mode`, docs/model.md §13).
    pub schedule_mode: &'static str,
    /// None unless the schedule is a square wave.
    pub t_cold_s: Option<f64>,
    pub t_hot_s: Option<f64>,
    pub cycles: u32,
    /// The scenario fully resolved (`gelcrawl scenario FILE --set ...`): the page's "Download
    /// scenario".
    pub resolved_toml: String,
}

impl Fields {
    pub fn of(s: &Scenario) -> Fields {
        let (c, r) = s.geometry.confinement_and_radius();
        let (t_cold_s, t_hot_s) = match s.schedule.waveform {
            Waveform::Square { t_cold, t_hot, .. } => (Some(t_cold), Some(t_hot)),
            _ => (None, None),
        };
        Fields {
            name: s.name.clone(),
            description: s.description.clone(),
            confinement_key: match s.geometry.confinement {
                Confinement::Ratio(_) => "confinement",
                Confinement::ChannelRadius(_) => "channel_radius",
            },
            confinement: c,
            channel_radius_m: r,
            s_over_w: s.friction.law.s_over_w(),
            dry_length_m: s.geometry.dry_length,
            schedule_mode: if s.schedule.protocol.is_some() {
                "protocol"
            } else {
                "fixed"
            },
            t_cold_s,
            t_hot_s,
            cycles: s.schedule.cycles,
            resolved_toml: gelcrawl::scenario::to_resolved_toml(s),
        }
    }
}

/// The page's inputs of a scenario (text named `file`, with `overrides`, then the typed
/// `values`, [`parse_values`]) as JSON ([`Fields`]), or the CLI's message.
#[wasm_bindgen]
pub fn inspect(
    text: &str,
    file: &str,
    overrides: Vec<String>,
    values: &str,
) -> Result<String, JsError> {
    let values = parse_values(values).map_err(|e| JsError::new(&e))?;
    let s = load(text, file, &overrides, &values).map_err(|e| JsError::new(&e))?;
    Ok(serde_json::to_string(&Fields::of(&s)).expect("fields encode as JSON"))
}

/// What the animation needs besides the frames.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scene {
    pub channel_radius_m: f64,
    pub ridge_spacing_m: f64,
    pub ridge_height_m: f64,
    /// The strain colour scale (blue at lo, white at 0, red at hi; [`StrainScale`]).
    pub strain_lo: f64,
    pub strain_hi: f64,
    /// COLOUR_BAR_SAMPLES colours (r, g, b in 0..1) of strains evenly from lo to hi: the
    /// page's colour bar.
    pub colour_bar: Vec<[f64; 3]>,
    /// Length of a wall-shear arrow per unit wall shear stress \[m/Pa\] (the Foxglove
    /// scene's scale, [`SHEAR_ARROW_M_PER_PA`]).
    pub shear_arrow_m_per_pa: f64,
    pub elements: usize,
    /// Numbers per frame in [`Run::frames`]: t, bath temperature, phase (0 swell, 1 deswell),
    /// the N + 1 node positions, the N element radii, the N element colours (r, g, b in 0..1),
    /// the N + 1 stuck flags (1 stuck, 0 sliding: `Snapshot::stuck`, the profile's `stuck`),
    /// the N + 1 wall shear stresses \[Pa\] (`Crawler::wall_shear`, the profile's
    /// `wall_shear_pa`: the wall's stress on the gel along +x).
    pub frame_stride: usize,
    pub frame_count: usize,
}

/// Everything of a run but the frames, as the page receives it.
#[derive(Serialize)]
struct Summary<'a> {
    /// `gelcrawl run --json` of the same scenario, as its text (the page's exported JSON).
    run_json: &'a str,
    closed_form: quasistatic::ClosedForm,
    scene: Scene,
    /// Every accepted step: time \[s\] and back, centre and front positions \[m\].
    trajectory: Path<'a>,
    /// Per frame: the anchor points as (current position \[m\], extending).
    anchors: &'a [Vec<(f64, bool)>],
    fields: Fields,
}

/// The path of the particle, from the trajectory of every accepted step.
#[derive(Serialize)]
struct Path<'a> {
    t: &'a [f64],
    back: &'a [f64],
    centre: &'a [f64],
    front: &'a [f64],
}

impl<'a> Path<'a> {
    fn of(tr: &'a Trajectory) -> Path<'a> {
        Path {
            t: &tr.time_s,
            back: &tr.back_m,
            centre: &tr.centre_m,
            front: &tr.front_m,
        }
    }
}

/// A finished run: its summary JSON and the animation frames.
#[wasm_bindgen]
pub struct Run {
    summary: String,
    frames: Vec<f64>,
}

#[wasm_bindgen]
impl Run {
    /// The run's summary as JSON (the CLI's `--json` text in `run_json`, the closed form, the
    /// scene, the trajectory, the anchor points per frame, the inputs).
    #[wasm_bindgen(getter)]
    pub fn summary(&self) -> String {
        self.summary.clone()
    }

    /// The frames, `scene.frame_stride` numbers each.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> Vec<f64> {
        self.frames.clone()
    }
}

/// Collects the trajectory of every accepted step (positions only) and, with its profiles, that
/// of the first accepted step past each multiple of the frame interval; reports progress.
struct Collector<'a> {
    end: f64,
    frame_dt: f64,
    next_frame: f64,
    /// The frames' states.
    frames: Trajectory,
    path: Trajectory,
    progress: &'a mut dyn FnMut(f64),
    next_progress: f64,
}

impl StepObserver for Collector<'_> {
    fn step(&mut self, e: &StepEvent) -> gelcrawl::Result<()> {
        let t = e.snapshot.t;
        let sample = e.as_sample();
        self.path.push(&sample)?;
        if t >= self.next_frame || t >= self.end * (1.0 - 1e-12) {
            self.next_frame = ((t / self.frame_dt).floor() + 1.0) * self.frame_dt;
            self.frames.push(&sample)?;
        }
        let f = t / self.end;
        if f >= self.next_progress {
            (self.progress)(f.min(1.0));
            self.next_progress = ((f * PROGRESS_REPORTS).floor() + 1.0) / PROGRESS_REPORTS;
        }
        Ok(())
    }
}

/// The frames, [`frame_stride`] numbers each (see [`Scene::frame_stride`]), of the frames'
/// trajectory `tr`.
fn frame_numbers(tr: &Trajectory, scale: &StrainScale) -> Vec<f64> {
    let mut frames = Vec::with_capacity(frame_stride(tr.elements) * tr.len());
    for k in 0..tr.len() {
        let phase = match tr.phase[k] {
            gelcrawl::schedule::Phase::Swell => 0.0,
            gelcrawl::schedule::Phase::Deswell => 1.0,
        };
        frames.extend_from_slice(&[tr.time_s[k], tr.bath_temperature_k[k], phase]);
        frames.extend_from_slice(tr.nodes_of(&tr.x_m, k));
        frames.extend(
            tr.elements_of(&tr.area_m2, k)
                .iter()
                .map(|a| (a / std::f64::consts::PI).sqrt()),
        );
        for &strain in tr.elements_of(&tr.strain, k) {
            let [r, g, b, _] = scale.colour(strain);
            frames.extend_from_slice(&[r, g, b]);
        }
        frames.extend(
            tr.nodes_of(&tr.stuck, k)
                .iter()
                .map(|&s| if s { 1.0 } else { 0.0 }),
        );
        frames.extend_from_slice(tr.nodes_of(&tr.wall_shear_pa, k));
    }
    frames
}

/// Numbers per frame with `n` elements ([`Scene::frame_stride`]).
pub fn frame_stride(n: usize) -> usize {
    3 + (n + 1) + n + 3 * n + 2 * (n + 1)
}

/// Runs a scenario (text named `file`, with `overrides`, then the typed `values`), calling
/// `progress(fraction)` as the simulated time advances. The error is the CLI's message: the
/// scenario's, or the solver's.
pub fn run_scenario(
    text: &str,
    file: &str,
    overrides: &[String],
    values: &[(String, Value)],
    progress: &mut dyn FnMut(f64),
) -> Result<(String, Vec<f64>), String> {
    let s = load(text, file, overrides, values)?;
    let physics = Physics::new(&s);
    let derived = gelcrawl::derived::Derived::from_physics(&physics);
    let scale = StrainScale::new(derived.eps_collapsed, derived.eps_swollen);
    let n = s.numerics.elements;
    let end = s.duration();
    let frame_dt = s
        .output
        .sample_interval
        .max(end / MAX_FRAMES as f64)
        .max(f64::MIN_POSITIVE);
    let stride = frame_stride(n);
    let mut c = Collector {
        end,
        frame_dt,
        next_frame: 0.0,
        frames: Trajectory::new(true),
        path: Trajectory::new(false),
        progress,
        next_progress: 0.0,
    };
    let r = simulate::run_physics(&physics, &mut c, &|| false).map_err(|e| e.to_string())?;
    let run_json = serde_json::to_string_pretty(&r)
        .map_err(|e| format!("could not encode the output as JSON: {e}"))?;
    let scene = Scene {
        channel_radius_m: derived.channel_radius_m,
        ridge_spacing_m: RIDGE_SPACING_M,
        ridge_height_m: RIDGE_HEIGHT_M,
        strain_lo: scale.lo,
        strain_hi: scale.hi,
        colour_bar: (0..COLOUR_BAR_SAMPLES)
            .map(|k| {
                let f = k as f64 / (COLOUR_BAR_SAMPLES - 1) as f64;
                let [r, g, b, _] = scale.colour(scale.lo + f * (scale.hi - scale.lo));
                [r, g, b]
            })
            .collect(),
        shear_arrow_m_per_pa: SHEAR_ARROW_M_PER_PA,
        elements: n,
        frame_stride: stride,
        frame_count: c.frames.len(),
    };
    let anchors: Vec<Vec<(f64, bool)>> = (0..c.frames.len())
        .map(|k| {
            c.frames
                .anchor_points_of(k)
                .iter()
                .map(|a| (a.position_m, a.extending))
                .collect()
        })
        .collect();
    let summary = Summary {
        run_json: &run_json,
        closed_form: quasistatic::closed_form(&Swelling::from_physics(&physics)),
        scene,
        trajectory: Path::of(&c.path),
        anchors: &anchors,
        fields: Fields::of(&s),
    };
    let summary = serde_json::to_string(&summary)
        .map_err(|e| format!("could not encode the output as JSON: {e}"))?;
    Ok((summary, frame_numbers(&c.frames, &scale)))
}

/// [`run_scenario`] for JavaScript: `values` is the JSON of [`parse_values`]; `progress` is
/// called with the fraction of simulated time done.
#[wasm_bindgen]
pub fn run(
    text: &str,
    file: &str,
    overrides: Vec<String>,
    values: &str,
    progress: &js_sys::Function,
) -> Result<Run, JsError> {
    let mut report = |f: f64| {
        let _ = progress.call1(&JsValue::NULL, &JsValue::from_f64(f));
    };
    let values = parse_values(values).map_err(|e| JsError::new(&e))?;
    let (summary, frames) =
        run_scenario(text, file, &overrides, &values, &mut report).map_err(|e| JsError::new(&e))?;
    Ok(Run { summary, frames })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn preset(file: &str) -> &'static str {
        PRESETS.iter().find(|p| p.0 == file).expect("a preset").1
    }

    #[test]
    fn presets_are_the_paper_scenarios_and_load() {
        assert!(PRESETS.len() >= 5, "{}", PRESETS.len());
        for (file, text) in PRESETS {
            assert!(file.starts_with("paper-"), "{file}");
            load(text, file, &[], &[]).unwrap_or_else(|e| panic!("{file}: {e}"));
        }
    }

    #[test]
    fn a_bad_override_gives_the_loaders_message() {
        let text = preset("paper-c0.67-sw0.5.toml");
        let bad = ["friction.s_over_w=-1".to_string()];
        let e = load(text, "paper-c0.67-sw0.5.toml", &bad, &[]).unwrap_err();
        let direct = ScenarioSource {
            path: Some("paper-c0.67-sw0.5.toml".into()),
            text: text.into(),
        }
        .scenario(&bad)
        .unwrap_err()
        .to_string();
        assert_eq!(e, direct);
        assert!(e.contains("friction.s_over_w"), "{e}");
    }

    #[test]
    fn a_short_run_has_frames_of_the_stated_stride_and_the_libraries_numbers() {
        let text = preset("paper-c0.67-sw0.5.toml");
        let ov = ["numerics.elements=20", "schedule.cycles=2"].map(String::from);
        let mut last = 0.0;
        let mut report = |f: f64| {
            assert!(f >= last && f <= 1.0, "{f} after {last}");
            last = f;
        };
        let (summary, frames) =
            run_scenario(text, "paper-c0.67-sw0.5.toml", &ov, &[], &mut report).unwrap();
        let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
        let scene = &v["scene"];
        let stride = scene["frame_stride"].as_u64().unwrap() as usize;
        let count = scene["frame_count"].as_u64().unwrap() as usize;
        assert_eq!(stride, 3 + 21 + 20 + 60 + 2 * 21);
        assert_eq!(frames.len(), stride * count);
        // at most one frame per 5 s sample interval (the first accepted step in it) over two
        // 8 min cycles, the last one at the end; accepted steps are shorter than 5 s at least
        // through the two 2 min cold phases
        assert!((48..=194).contains(&count), "{count}");
        let times: Vec<f64> = (0..count).map(|k| frames[k * stride]).collect();
        for w in times.windows(2) {
            assert!((w[1] / 5.0).floor() > (w[0] / 5.0).floor(), "{w:?}");
        }
        assert_eq!(*times.last().unwrap(), 2.0 * 480.0);
        assert!(frames.iter().all(|x| x.is_finite()));
        // the run is the library's: same steps as simulate::run on the same scenario
        let s = load(text, "paper-c0.67-sw0.5.toml", &ov, &[]).unwrap();
        let mut obs = |_: &StepEvent| -> gelcrawl::Result<()> { Ok(()) };
        let direct = simulate::run(&s, &mut obs, &|| false).unwrap();
        let j: serde_json::Value = serde_json::from_str(v["run_json"].as_str().unwrap()).unwrap();
        let cycles = j["cycles"].as_array().unwrap();
        assert_eq!(cycles.len(), direct.cycles.len());
        for (c, d) in cycles.iter().zip(&direct.cycles) {
            assert_eq!(c["step_m"].as_f64().unwrap(), d.step_m);
        }
        assert_eq!(j["locked"].as_bool().unwrap(), direct.locked);
        assert!(last > 0.99, "{last}");
    }

    /// In the friction-locked case, each frame's stuck flags and wall shears are the library's
    /// (`Snapshot::stuck`, `Crawler::wall_shear`: what the recorded profile's `stuck` and
    /// `wall_shear_pa` hold) at that frame's step: stuck exactly where v = 0 under the exact
    /// stick law, and some nodes stuck.
    #[test]
    fn locked_frames_carry_the_profiles_stuck_flags_and_wall_shear() {
        let text = preset("paper-c0.67-sw0.5.toml");
        let file = "paper-c0.67-sw0.5.toml";
        let ov = ["numerics.elements=20", "friction.s_over_w=0.3"].map(String::from);
        let (summary, frames) = run_scenario(text, file, &ov, &[], &mut |_| {}).unwrap();
        let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
        let j: serde_json::Value = serde_json::from_str(v["run_json"].as_str().unwrap()).unwrap();
        assert!(j["locked"].as_bool().unwrap());
        let scene = &v["scene"];
        assert_eq!(
            scene["shear_arrow_m_per_pa"].as_f64().unwrap(),
            SHEAR_ARROW_M_PER_PA
        );
        let n = 20;
        let stride = frame_stride(n);
        assert_eq!(scene["frame_stride"].as_u64().unwrap() as usize, stride);
        let count = scene["frame_count"].as_u64().unwrap() as usize;
        // the library's values at every accepted step, by time
        let s = load(text, file, &ov, &[]).unwrap();
        // (t, stuck flags, wall shears, velocities) of each accepted step
        type Step = (f64, Vec<f64>, Vec<f64>, Vec<f64>);
        let mut by_time: Vec<Step> = Vec::new();
        let mut obs = |e: &StepEvent| -> gelcrawl::Result<()> {
            let sn = &e.snapshot;
            by_time.push((
                sn.t,
                (0..=n).map(|i| f64::from(u8::from(sn.stuck(i)))).collect(),
                (0..=n)
                    .map(|i| e.crawler.wall_shear(e.coefficients, sn.v, i))
                    .collect(),
                sn.v.to_vec(),
            ));
            Ok(())
        };
        simulate::run(&s, &mut obs, &|| false).unwrap();
        let mut stuck_total = 0.0;
        for k in 0..count {
            let f = &frames[k * stride..(k + 1) * stride];
            let flags = &f[4 + 5 * n..5 + 6 * n];
            let shear = &f[5 + 6 * n..6 + 7 * n];
            let (_, st, tau, vel) = by_time
                .iter()
                .find(|r| r.0 == f[0])
                .expect("a frame is an accepted step");
            assert_eq!(flags, &st[..], "t = {}", f[0]);
            assert_eq!(shear, &tau[..], "t = {}", f[0]);
            for i in 0..=n {
                assert_eq!(flags[i] == 1.0, vel[i] == 0.0, "exact law: stuck iff v = 0");
            }
            stuck_total += flags.iter().sum::<f64>();
        }
        assert!(stuck_total > 0.0);
    }

    /// The page's fields as typed values: the same scenario as the `--set` strings the page
    /// shows (`gelcrawl run FILE --set ...`), for every kind of field (a bare number, a number
    /// with the field's unit, a count, the confinement switched to the channel radius).
    #[test]
    fn typed_values_give_the_scenario_of_the_equivalent_set_strings() {
        let file = "paper-c0.67-sw0.5.toml";
        let text = preset(file);
        let cases: &[(&str, &[&str])] = &[
            (
                r#"[["friction.s_over_w", 0.3], ["geometry.dry_length", "0.8 cm"]]"#,
                &["friction.s_over_w=0.3", "geometry.dry_length=0.8 cm"],
            ),
            (
                r#"[["schedule.t_cold", "3 min"], ["schedule.t_hot", "5.5 min"], ["schedule.cycles", 4]]"#,
                &[
                    "schedule.t_cold=3 min",
                    "schedule.t_hot=5.5 min",
                    "schedule.cycles=4",
                ],
            ),
            (
                r#"[["geometry.channel_radius", "0.28 cm"]]"#,
                &["geometry.channel_radius=0.28 cm"],
            ),
            (
                r#"[["geometry.confinement", 0.43], ["friction.s_over_w", 0.1]]"#,
                &["geometry.confinement=0.43", "friction.s_over_w=0.1"],
            ),
        ];
        let base = load(text, file, &[], &[]).unwrap();
        for (json, strings) in cases {
            let values = parse_values(json).unwrap();
            let strings: Vec<String> = strings.iter().map(|s| s.to_string()).collect();
            let typed = load(text, file, &[], &values).unwrap();
            let set = load(text, file, &strings, &[]).unwrap();
            assert_eq!(typed, set, "{json}");
            assert_eq!(
                Fields::of(&typed),
                Fields::of(&set),
                "{json}: the page's fields"
            );
            // the case is not vacuous: the values change the scenario
            assert_ne!(typed, base, "{json}");
        }
        let p = load(
            text,
            file,
            &[],
            &parse_values(r#"[["geometry.channel_radius", "0.28 cm"]]"#).unwrap(),
        )
        .unwrap();
        assert_eq!(Fields::of(&p).confinement_key, "channel_radius");
    }

    /// A typed run is the run of the `--set` strings, to the bit (the exported JSON).
    #[test]
    fn a_typed_run_equals_the_run_of_the_set_strings() {
        let file = "paper-c0.67-sw0.5.toml";
        let text = preset(file);
        let strings = [
            "numerics.elements=20",
            "schedule.cycles=2",
            "friction.s_over_w=0.3",
        ]
        .map(String::from);
        let values = parse_values(
            r#"[["numerics.elements", 20], ["schedule.cycles", 2], ["friction.s_over_w", 0.3]]"#,
        )
        .unwrap();
        let (typed, typed_frames) = run_scenario(text, file, &[], &values, &mut |_| {}).unwrap();
        let (set, set_frames) = run_scenario(text, file, &strings, &[], &mut |_| {}).unwrap();
        let run_json = |s: &str| {
            let v: serde_json::Value = serde_json::from_str(s).unwrap();
            let mut j: serde_json::Value =
                serde_json::from_str(v["run_json"].as_str().unwrap()).unwrap();
            j["solver"]["wall_time_s"] = serde_json::Value::Null;
            j
        };
        assert_eq!(run_json(&typed), run_json(&set));
        assert_eq!(typed_frames, set_frames);
    }

    /// Bad input in a field: the typed value is refused with the message of the same `--set`
    /// (the cases of web/test/check.mjs, which compares the page's message with the CLI's).
    #[test]
    fn a_bad_typed_value_gives_the_message_of_the_same_set_string() {
        let file = "paper-c0.67-sw0.5.toml";
        let text = preset(file);
        for (json, set) in [
            (r#"[["friction.s_over_w", -1]]"#, "friction.s_over_w=-1"),
            (
                r#"[["geometry.dry_length", "0.8 furlong"]]"#,
                "geometry.dry_length=0.8 furlong",
            ),
            (r#"[["schedule.cycles", 2.5]]"#, "schedule.cycles=2.5"),
            (
                r#"[["schedule.t_cold", "-2 min"]]"#,
                "schedule.t_cold=-2 min",
            ),
            (r#"[["friction.s_over_ww", 0.3]]"#, "friction.s_over_ww=0.3"),
        ] {
            let typed = load(text, file, &[], &parse_values(json).unwrap()).unwrap_err();
            let strings = load(text, file, &[set.to_string()], &[]).unwrap_err();
            assert_eq!(typed, strings, "{json}");
        }
    }

    #[test]
    fn values_of_another_type_name_the_key() {
        assert_eq!(
            parse_values(r#"[["schedule.table", [[0, 315.15], [120, 295.15]]]]"#).unwrap(),
            vec![(
                "schedule.table".to_string(),
                Value::Table(vec![vec![0.0, 315.15], vec![120.0, 295.15]])
            )]
        );
        for (json, key) in [
            (r#"[["friction.s_over_w", true]]"#, "friction.s_over_w"),
            (r#"[["friction.s_over_w", null]]"#, "friction.s_over_w"),
            (
                r#"[["schedule.table", [[0, "42 degC"]]]]"#,
                "schedule.table",
            ),
        ] {
            let e = parse_values(json).unwrap_err();
            assert!(e.starts_with(&format!("{key}: expected a number")), "{e}");
        }
        assert!(parse_values(r#"{"friction.s_over_w": 0.3}"#).is_err());
    }
}
