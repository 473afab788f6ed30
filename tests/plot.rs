//! `gelcrawl plot`: every figure is a valid SVG and PNG with its data as CSV beside it, the
//! data are the inputs' (run, recording, sweep CSV), and bad input fails with exit code 2 and a
//! message naming it.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;
mod common;
use common::zip_eq;

use gelcrawl::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, load_scenario};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn gelcrawl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gelcrawl"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `gelcrawl plot ARGS -q -o OUT`, which must succeed.
fn plot_into(out: &Path, args: &[&str]) {
    let mut a = vec!["plot"];
    a.extend(args);
    a.extend(["-q", "-o", out.to_str().unwrap()]);
    let o = gelcrawl(&a);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    assert!(o.stderr.is_empty(), "-q writes nothing: {}", stderr(&o));
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Small, fast runs: 20 elements, 3 cycles.
const FAST: [&str; 4] = [
    "--set",
    "numerics.elements=20",
    "--set",
    "schedule.cycles=3",
];

/// A CSV file as header -> column of cells.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let mut r = csv::Reader::from_path(path).unwrap();
        let header = r.headers().unwrap().iter().map(String::from).collect();
        let rows = r
            .records()
            .map(|r| r.unwrap().iter().map(String::from).collect())
            .collect();
        Csv { header, rows }
    }
    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }
    fn numbers(&self, name: &str) -> Vec<Option<f64>> {
        let c = self.col(name);
        self.rows
            .iter()
            .map(|r| (!r[c].is_empty()).then(|| r[c].parse().unwrap()))
            .collect()
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

/// Checks a written figure: the PNG decodes to the documented size, the SVG is XML with an
/// <svg> root that contains every text in `texts`.
fn assert_figure(dir: &Path, stem: &str, texts: &[&str]) {
    let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "PNG signature");
    let decoder = png::Decoder::new(std::io::Cursor::new(&png));
    let mut reader = decoder.read_info().expect("a decodable PNG");
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1800, 1200));
    // not blank: some dark pixels (text, axes)
    assert!(buf.chunks(3).filter(|p| p.iter().all(|&c| c < 60)).count() > 1000);
    let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("the SVG is XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let text: String = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .map(|t| format!("{}\n", t.trim()))
        .collect();
    for t in texts {
        assert!(text.contains(t), "{stem}.svg has no text {t:?}:\n{text}");
    }
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn run_figures_show_the_simulated_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs"); // created by the command
    let mut args = vec!["plot", "run", "-o", out.to_str().unwrap()];
    args.extend(FAST);
    let o = gelcrawl(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let names = [
        "anchor-point.csv",
        "anchor-point.png",
        "anchor-point.svg",
        "trajectory.csv",
        "trajectory.png",
        "trajectory.svg",
    ];
    assert_eq!(
        files_in(&out),
        names,
        "exactly the figures, no temporary files"
    );
    for n in names {
        assert!(stderr(&o).contains(&format!("wrote {}", out.join(n).display())));
    }
    assert_figure(
        &out,
        "trajectory",
        &[
            "Crawler trajectory",
            "time t [min]",
            "position along the channel [cm]",
            "centre (x₀ + x_N)/2",
            "front x_N",
            "back x₀",
        ],
    );
    assert_figure(
        &out,
        "anchor-point",
        &["time t [min]", "anchor point α", "extension AP (swelling)"],
    );

    // the same run through the library: the centre at each cycle end is the run's
    let overrides: Vec<String> = ["numerics.elements=20", "schedule.cycles=3"]
        .map(String::from)
        .to_vec();
    let s = load_scenario(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME, &overrides).unwrap();
    let mut obs = |_: &gelcrawl::simulate::StepEvent| -> gelcrawl::Result<()> { Ok(()) };
    let r = gelcrawl::simulate::run(&s, &mut obs, &|| false).unwrap();
    let t = Csv::read(&out.join("trajectory.csv"));
    assert_eq!(
        t.header,
        [
            "t_min",
            "centre_cm",
            "front_cm",
            "back_cm",
            "phase",
            "cycle_end"
        ]
    );
    let ends: Vec<(usize, f64, f64)> = t
        .rows
        .iter()
        .filter(|row| !row[5].is_empty())
        .map(|row| {
            (
                row[5].parse().unwrap(),
                row[0].parse().unwrap(),
                row[1].parse().unwrap(),
            )
        })
        .collect();
    assert_eq!(ends.len(), r.cycles.len());
    for ((index, t_min, centre_cm), c) in ends.iter().zip(&r.cycles) {
        assert_eq!(*index, c.index);
        assert!(close(*t_min, 8.0 * c.index as f64, 1e-12), "{t_min}");
        assert!(
            close(*centre_cm, c.centre_m * 100.0, 1e-12),
            "cycle {index}: {centre_cm} cm vs {} m",
            c.centre_m
        );
    }
    // samples every 5 s over 24 min, front ahead of the back
    assert_eq!(t.rows.len(), 24 * 12 + 1);
    let (front, back) = (t.numbers("front_cm"), t.numbers("back_cm"));
    assert!(zip_eq(&front, &back).all(|(f, b)| f.unwrap() > b.unwrap()));

    // anchor points: within [-1, 1], the swelling AP only while swelling, the predictions
    let a = Csv::read(&out.join("anchor-point.csv"));
    let phase = a.col("phase");
    let swell = a.numbers("alpha_swelling_ap");
    let deswell = a.numbers("alpha_deswelling_ap");
    for (i, row) in a.rows.iter().enumerate() {
        if row[phase] == "swell" {
            assert_eq!(deswell[i], None);
        } else {
            assert_eq!(swell[i], None);
        }
    }
    assert!(swell.iter().flatten().count() > 10);
    assert!(
        swell
            .iter()
            .chain(&deswell)
            .flatten()
            .all(|x| x.abs() <= 1.0)
    );
    // the steady swelling AP of the last cycle sits near the closed form's (3.6)
    let cf = a.numbers("alpha_closed_form")[0].unwrap();
    let last = r.cycles.last().unwrap().alpha_swell.unwrap();
    assert!((last - cf).abs() < 0.1, "{last} vs {cf}");
}

#[test]
fn a_recording_plots_the_same_trajectory_as_its_simulation() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("run.mcap");
    let mut args = vec!["run", "-q", "-o", mcap.to_str().unwrap()];
    args.extend(FAST);
    let o = gelcrawl(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let (from_mcap, from_sim) = (dir.path().join("m"), dir.path().join("s"));
    plot_into(&from_mcap, &["run", "--mcap", mcap.to_str().unwrap()]);
    let mut args = vec!["run"];
    args.extend(FAST);
    plot_into(&from_sim, &args);
    for stem in ["trajectory", "anchor-point"] {
        let (m, s) = (
            Csv::read(&from_mcap.join(format!("{stem}.csv"))),
            Csv::read(&from_sim.join(format!("{stem}.csv"))),
        );
        assert_eq!(m.header, s.header);
        assert_eq!(m.rows.len(), s.rows.len());
        for (rm, rs) in m.rows.iter().zip(&s.rows) {
            for (a, b) in zip_eq(rm, rs) {
                match (a.parse::<f64>(), b.parse::<f64>()) {
                    (Ok(x), Ok(y)) => assert!(close(x, y, 1e-12), "{stem}: {x} vs {y}"),
                    _ => assert_eq!(a, b, "{stem}"),
                }
            }
        }
    }
    assert_figure(&from_mcap, "trajectory", &["paper-c0.67-sw0.5"]);
}

#[test]
fn profiles_draw_one_curve_per_grid_point() {
    let dir = tempfile::tempdir().unwrap();
    plot_into(
        dir.path(),
        &[
            "profiles",
            "--axis",
            "friction.s_over_w=0,0.5",
            "--set",
            "numerics.elements=20",
            "--set",
            "schedule.cycles=2",
        ],
    );
    assert_figure(
        dir.path(),
        "profiles",
        &[
            "s/w = 0",
            "s/w = 0.5",
            "axial strain ε = λ − 1",
            "reference position X/L₀ (0 = back, 1 = front)",
        ],
    );
    let t = Csv::read(&dir.path().join("profiles.csv"));
    assert_eq!(
        t.header,
        [
            "X_over_L0",
            "eps (friction.s_over_w=0)",
            "eps (friction.s_over_w=0.5)"
        ]
    );
    assert_eq!(t.rows.len(), 20);
    let x = t.numbers("X_over_L0");
    assert!(close(x[0].unwrap(), 0.025, 1e-12) && close(x[19].unwrap(), 0.975, 1e-12));
    // the curve is the library's profile of that point
    let axes = [gelcrawl::grid::parse_axis("friction.s_over_w=0.5").unwrap()];
    let sets = ["numerics.elements=20", "schedule.cycles=2"].map(String::from);
    let source = gelcrawl::scenario::ScenarioSource::embedded();
    let pts = gelcrawl::grid::build_points(&source, &sets, &axes).unwrap();
    let p = gelcrawl::plot::profiles::profile(&pts[0]).unwrap();
    assert!(
        close(p.t_s, 60.0 * (8.0 + 2.0), 1e-9),
        "end of the cold phase"
    );
    for (a, b) in zip_eq(&t.numbers("eps (friction.s_over_w=0.5)"), &p.eps) {
        assert!(close(a.unwrap(), *b, 1e-12));
    }
    // the ends swell, the middle of a ratcheted particle is compressed
    assert!(p.eps[0] > 0.1 && p.eps[19] > 0.1);
    let a = Csv::read(&dir.path().join("profiles-anchor.csv"));
    let xap = a.numbers("X_ap_over_L0");
    assert!(
        xap.iter()
            .all(|x| x.is_some_and(|x| (0.0..=1.0).contains(&x)))
    );
}

/// The columns `gelcrawl sweep` writes for the axes (confinement, s/w), in order.
static SWEEP_HEADER: std::sync::LazyLock<Vec<String>> = std::sync::LazyLock::new(|| {
    gelcrawl::sweep::row::header(&["geometry.confinement".into(), "friction.s_over_w".into()])
});

fn sweep_columns() -> Vec<&'static str> {
    SWEEP_HEADER.iter().map(String::as_str).collect()
}

/// A sweep CSV over c = 0.2..0.8 and s/w = 0.3, 0.5 of the paper's particle, with known
/// steps: dynamic 0.003 - (c - 0.55)^2 / 100 + s/w / 1000 [m], the theories scaled from it;
/// point 3 (c = 0.45, s/w = 0.3) failed (its stale dynamic cells must be ignored) and point 6
/// has no quasi-static step.
fn sweep_csv(dir: &Path) -> (PathBuf, Vec<HashMap<&'static str, String>>) {
    let cs = [0.2, 0.3, 0.45, 0.6, 2.0 / 3.0, 0.8];
    let mut rows = Vec::new();
    let mut point = 0;
    for sw in [0.3, 0.5] {
        for c in cs {
            let mut r: HashMap<&'static str, String> = sweep_columns()
                .iter()
                .map(|&k| (k, String::new()))
                .collect();
            let step: f64 = 0.003 - (c - 0.55f64).powi(2) / 100.0 + sw / 1000.0;
            let failed = point == 2;
            r.insert("point", point.to_string());
            r.insert("geometry.confinement", format!("{c}"));
            r.insert("friction.s_over_w", format!("{sw}"));
            r.insert("status", if failed { "failed" } else { "ok" }.into());
            r.insert("confinement", format!("{c}"));
            r.insert("s_over_w", format!("{sw}"));
            r.insert(
                "reference_length_m",
                format!("{}", gelcrawl::compare::paper_reference_length_m(c)),
            );
            r.insert("steady_step_m", format!("{step}"));
            r.insert("mean_step_m", format!("{step}"));
            r.insert("speed_m_per_s", format!("{}", step / 480.0));
            r.insert("locked", "false".into());
            r.insert("closed_form_step_m", format!("{}", 2.0 * step));
            if point != 6 {
                r.insert("quasistatic_step_m", format!("{}", 1.5 * step));
            }
            r.insert("points_total", "12".into());
            if failed {
                r.insert("message", "the bdf solver failed".into());
            }
            rows.push(r);
            point += 1;
        }
    }
    let path = dir.join("sweep.csv");
    let mut w = csv::Writer::from_path(&path).unwrap();
    w.write_record(sweep_columns()).unwrap();
    for r in &rows {
        w.write_record(sweep_columns().iter().map(|k| r[k].as_str()))
            .unwrap();
    }
    w.flush().unwrap();
    (path, rows)
}

#[test]
fn steps_plot_the_sweep_values_and_the_optimum() {
    let dir = tempfile::tempdir().unwrap();
    let (sweep, rows) = sweep_csv(dir.path());
    let out = dir.path().join("out");
    plot_into(&out, &["steps", sweep.to_str().unwrap()]);
    assert_figure(
        &out,
        "steps",
        &[
            "s/w = 0.3",
            "s/w = 0.5",
            "quasi-static",
            "closed form",
            "measured (paper), s/w = 0.5",
            "optimum c*: dynamic",
            "step per cycle [cm]",
            "confinement c = R₀/R − 1",
        ],
    );
    let t = Csv::read(&out.join("steps.csv"));
    assert_eq!(t.rows.len(), 12, "every point has a theory step");
    let (point, dynamic, qs, cf) = (
        t.col("point"),
        t.numbers("dynamic_step_cm"),
        t.numbers("quasistatic_step_cm"),
        t.numbers("closed_form_step_cm"),
    );
    for (i, row) in t.rows.iter().enumerate() {
        let p: usize = row[point].parse().unwrap();
        let src = &rows[p];
        let m = |k: &str| src[k].parse::<f64>().ok().map(|v| v * 100.0);
        let eq = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => close(a, b, 1e-12),
            (a, b) => a == b,
        };
        // a failed point has no dynamic step, whatever its cells hold
        let want_dyn = if p == 2 { None } else { m("steady_step_m") };
        assert!(eq(dynamic[i], want_dyn), "point {p}: {:?}", dynamic[i]);
        assert!(eq(qs[i], m("quasistatic_step_m")), "point {p}");
        assert!(eq(cf[i], m("closed_form_step_m")), "point {p}");
    }
    assert_eq!(qs.iter().filter(|v| v.is_none()).count(), 1);

    // the optimum of each model and s/w: the grid argmax, refined between its neighbours
    let opt = Csv::read(&out.join("steps-optimum.csv"));
    assert_eq!(opt.rows.len(), 6);
    let (model, sw, method) = (opt.col("model"), opt.col("s_over_w"), opt.col("method"));
    let c_opt = opt.numbers("confinement");
    let step_opt = opt.numbers("step_cm");
    let grid_c = opt.numbers("grid_confinement");
    for (i, row) in opt.rows.iter().enumerate() {
        let column = match row[model].as_str() {
            "dynamic" => "dynamic_step_cm",
            "quasi-static" => "quasistatic_step_cm",
            "closed form" => "closed_form_step_cm",
            m => panic!("model {m}"),
        };
        let sw_i = t.col("s_over_w");
        let pts: Vec<(f64, f64)> = zip_eq(&t.rows, t.numbers(column))
            .filter(|(r, _)| r[sw_i] == row[sw])
            .filter_map(|(r, v)| Some((r[t.col("confinement")].parse().unwrap(), v?)))
            .collect();
        let best = pts
            .iter()
            .cloned()
            .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        assert_eq!(grid_c[i], Some(best.0), "{row:?}");
        assert_eq!(row[method], "parabolic");
        let k = pts.iter().position(|p| p.0 == best.0).unwrap();
        let c = c_opt[i].unwrap();
        assert!(
            pts[k - 1].0 < c && c < pts[k + 1].0,
            "{c} between the neighbours"
        );
        assert!(step_opt[i].unwrap() >= best.1 - 1e-15);
        // the steps are parabolas in c with their top at 0.55: any three points give it,
        // also across the gap the failed point leaves
        assert!(close(c, 0.55, 1e-9), "{row:?}: {c}");
    }
    // the paper's measurement at c = 0.67, s/w = 0.5 (the paper's particle)
    let meas = Csv::read(&out.join("steps-measured.csv"));
    assert_eq!(meas.rows.len(), 1);
    assert_eq!(meas.rows[0][0], "0.5");
    assert!(close(meas.numbers("step_cm")[0].unwrap(), 0.32, 1e-12));
}

#[test]
fn heatmap_marks_the_largest_cell() {
    // --mark-max: the legend names the largest value and its cell, which is the largest of
    // the CSV it writes
    let dir = tempfile::tempdir().unwrap();
    let (sweep, _) = sweep_csv(dir.path());
    let out = dir.path().join("out");
    let s = sweep.to_str().unwrap();
    plot_into(
        &out,
        &[
            "heatmap",
            s,
            "--x",
            "geometry.confinement",
            "--y",
            "friction.s_over_w",
            "--mark-max",
        ],
    );
    let t = Csv::read(&out.join("heatmap.csv"));
    let v: Vec<f64> = t
        .numbers("speed_cm_per_min")
        .into_iter()
        .flatten()
        .collect();
    let best = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!(best.is_finite());
    let k = v.iter().position(|x| *x == best).unwrap();
    let x: f64 = t.rows[k][0].parse().unwrap();
    let y: f64 = t.rows[k][1].parse().unwrap();
    assert_figure(
        &out,
        "heatmap",
        &[&format!(
            "largest: {best:.4} (speed_cm_per_min) at geometry.confinement = {x:.4}, \
             friction.s_over_w = {y:.4}"
        )],
    );
}

#[test]
fn heatmap_colours_the_chosen_column() {
    let dir = tempfile::tempdir().unwrap();
    let (sweep, rows) = sweep_csv(dir.path());
    let out = dir.path().join("out");
    let s = sweep.to_str().unwrap();
    plot_into(
        &out,
        &[
            "heatmap",
            s,
            "--x",
            "geometry.confinement",
            "--y",
            "friction.s_over_w",
        ],
    );
    assert_figure(
        &out,
        "heatmap",
        &[
            "Speed [cm/min] over geometry.confinement and friction.s_over_w",
            "speed [cm/min]",
            "geometry.confinement",
            "friction.s_over_w",
            "no value (missing or failed point)",
        ],
    );
    let t = Csv::read(&out.join("heatmap.csv"));
    assert_eq!(
        t.header,
        [
            "geometry.confinement",
            "friction.s_over_w",
            "speed_cm_per_min"
        ]
    );
    assert_eq!(t.rows.len(), 11, "the failed point is left out");
    let v = t.numbers("speed_cm_per_min");
    for (row, v) in zip_eq(&t.rows, v) {
        let src = rows
            .iter()
            .find(|r| r["geometry.confinement"] == row[0] && r["friction.s_over_w"] == row[1])
            .unwrap();
        assert_ne!(src["status"], "failed");
        let want = src["speed_m_per_s"].parse::<f64>().unwrap() * 6000.0;
        assert!(close(v.unwrap(), want, 1e-12));
    }
    // another column, with --where picking a slice
    plot_into(
        &out,
        &[
            "heatmap",
            s,
            "--x",
            "confinement",
            "--y",
            "s_over_w",
            "--value",
            "quasistatic_step_m",
            "--where",
            "friction.s_over_w=0.5",
            "--prefix",
            "qs-",
        ],
    );
    let t = Csv::read(&out.join("qs-heatmap.csv"));
    assert_eq!(t.header[2], "quasistatic_step_cm");
    assert_eq!(t.rows.len(), 5, "s/w = 0.5 only, point 6 has no value");
}

/// Runs a plot command that must fail with exit 2, naming every needle, writing nothing.
fn assert_bad(args: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut a: Vec<&str> = args.to_vec();
    a.extend(["-o", out.to_str().unwrap()]);
    let o = gelcrawl(&a);
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {msg}");
    for n in needles {
        assert!(msg.contains(n), "{msg:?} should name {n:?}");
    }
    assert!(!msg.contains("panicked"), "{msg}");
    assert!(
        files_in(&out).is_empty(),
        "no figure written: {:?}",
        files_in(&out)
    );
}

#[test]
fn bad_input_is_named_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let (sweep, _) = sweep_csv(dir.path());
    let s = sweep.to_str().unwrap();
    assert_bad(
        &[
            "plot",
            "heatmap",
            s,
            "--x",
            "geometry.confinment",
            "--y",
            "s_over_w",
        ],
        &[
            "sweep.csv",
            "no column \"geometry.confinment\"",
            "geometry.confinement",
        ],
    );
    assert_bad(
        &[
            "plot",
            "heatmap",
            s,
            "--x",
            "confinement",
            "--y",
            "s_over_w",
            "--value",
            "nope",
        ],
        &["no column \"nope\""],
    );
    assert_bad(
        &[
            "plot",
            "heatmap",
            s,
            "--x",
            "confinement",
            "--y",
            "s_over_w",
            "--value",
            "message",
        ],
        // a text column is refused as such, before its cells are read (docs/plots.md)
        &["--value message", "the column \"message\" holds text"],
    );
    let missing = dir.path().join("missing.csv");
    assert_bad(
        &["plot", "steps", missing.to_str().unwrap()],
        &["cannot read the sweep file", "missing.csv"],
    );
    let empty = dir.path().join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    assert_bad(
        &["plot", "steps", empty.to_str().unwrap()],
        &["empty.csv is empty"],
    );
    let header_only = dir.path().join("header.csv");
    std::fs::write(&header_only, sweep_columns().join(",") + "\n").unwrap();
    assert_bad(
        &["plot", "steps", header_only.to_str().unwrap()],
        &["header.csv has a header but no data rows"],
    );
    // a bad cell: file, line, column and value
    let text = std::fs::read_to_string(&sweep).unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        text.replacen(",0.2,0.3,ok,0.2,", ",0.2,0.3,ok,zero,", 1),
    )
    .unwrap();
    assert_bad(
        &["plot", "steps", bad.to_str().unwrap()],
        &["bad.csv", "line 2", "column confinement", "\"zero\""],
    );
    // a grid with a third axis needs --where
    assert_bad(
        &["plot", "heatmap", s, "--x", "confinement", "--y", "locked"],
        &["pick one slice with --where"],
    );
    // scenario errors as in `run`
    assert_bad(
        &["plot", "run", "--set", "friction.s_over_w=-1"],
        &["friction.s_over_w"],
    );
    assert_bad(
        &["plot", "profiles", "--axis", "friction.s_over_ww=0.2"],
        &["friction.s_over_ww=0.2"],
    );
    assert_bad(
        &["plot", "run", "--mcap", missing.to_str().unwrap()],
        &["missing.csv"],
    );
}

/// A real sweep (2 ratchets x 3 confinements, coarse and short) plotted: the figure's data are
/// the sweep's cells.
#[test]
fn steps_plot_a_real_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("g.sweep.toml");
    std::fs::write(
        &file,
        "[set]\nnumerics.elements = 16\nschedule.cycles = 3\n\
         [[axis]]\nkey = \"friction.s_over_w\"\nvalues = [0.3, 0.5]\n\
         [[axis]]\nkey = \"geometry.confinement\"\nvalues = [0.3, 0.45, 0.6]\n",
    )
    .unwrap();
    let csv_path = dir.path().join("g.csv");
    let out = gelcrawl(&[
        "sweep",
        file.to_str().unwrap(),
        "-o",
        csv_path.to_str().unwrap(),
        "-q",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let fig = dir.path().join("fig");
    plot_into(&fig, &["steps", csv_path.to_str().unwrap()]);
    assert_figure(&fig, "steps", &["s/w = 0.3", "s/w = 0.5"]);
    let sweep = Csv::read(&csv_path);
    let plotted = Csv::read(&fig.join("steps.csv"));
    assert_eq!(plotted.rows.len(), 6);
    let (sp, pp) = (sweep.col("point"), plotted.col("point"));
    let want = sweep.numbers("steady_step_m");
    let got = plotted.numbers("dynamic_step_cm");
    for (i, row) in plotted.rows.iter().enumerate() {
        let j = sweep.rows.iter().position(|r| r[sp] == row[pp]).unwrap();
        assert!(
            close(got[i].unwrap(), want[j].unwrap() * 100.0, 1e-12),
            "point {}",
            row[pp]
        );
    }
}

/// `optimize --plot`: one variable gives `optimize.svg/png` (the objective against the
/// variable, the optimum marked) with every evaluation with a value in `optimize.csv`, equal
/// to the `--json` document's evaluations; two variables give the map of the same name.
#[test]
fn optimize_figures_show_every_evaluation_and_the_optimum() {
    for vary in [
        vec!["geometry.confinement=0.2:0.8"],
        vec!["geometry.confinement=0.2:0.8", "friction.s_over_w=0.4:0.6"],
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("fig");
        let mut a = vec!["optimize", "--json", "--grid", "3", "--max-local", "6"];
        a.extend(FAST);
        for v in &vary {
            a.extend(["--vary", v]);
        }
        a.extend(["--plot", out.to_str().unwrap()]);
        let o = gelcrawl(&a);
        assert!(o.status.success(), "{vary:?}: {}", stderr(&o));
        let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(
            files_in(&out),
            ["optimize.csv", "optimize.png", "optimize.svg"]
        );
        assert_figure(
            &out,
            "optimize",
            &["coarse grid", "optimum:", "geometry.confinement"],
        );
        let csv = Csv::read(&out.join("optimize.csv"));
        let evals = doc["evaluations"].as_array().unwrap();
        let with_value: Vec<_> = evals.iter().filter(|e| e["value"].is_f64()).collect();
        assert!(with_value.len() >= 9, "{} evaluations", with_value.len());
        assert_eq!(csv.rows.len(), with_value.len());
        let step = csv.numbers("step_cm");
        let c = csv.numbers("geometry.confinement");
        for ((e, s), c) in zip_eq(zip_eq(&with_value, &step), &c) {
            let v = e["value"].as_f64().unwrap() * 100.0;
            assert!(close(s.unwrap(), v, 1e-12), "{s:?} vs {v}");
            assert!(close(c.unwrap(), e["x"][0].as_f64().unwrap(), 1e-12));
        }
        // the optimum is one of the points drawn
        let opt = doc["value"].as_f64().unwrap() * 100.0;
        assert!(opt.is_finite() && opt > 0.0, "optimum {opt}");
        assert!(
            step.iter().any(|s| close(s.unwrap(), opt, 1e-12)),
            "{opt} not drawn"
        );
    }
}
