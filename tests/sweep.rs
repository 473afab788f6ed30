//! `gelcrawl sweep` and `gelcrawl merge` end to end: rows equal single runs, an interrupted sweep
//! resumes to the same CSV, shards merge to the unsharded CSV, and bad merges are refused.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn gelcrawl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gelcrawl"))
}

fn ok(out: Output) -> Output {
    assert!(
        out.status.success(),
        "status {:?}\nstdout: {}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A complete sweep (or merge) in which `failed` of `points` points failed: every row is
/// written, the failures are listed on stderr, exit status 1.
fn with_failures(out: Output, failed: usize, points: usize) -> Output {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "stderr: {err}");
    let n = format!("{failed} of {points} grid points failed: point ");
    assert!(err.contains(&n), "{n:?} not in: {err}");
    out
}

fn fails_with(out: Output, code: i32, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "stderr: {err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} not in: {err}");
    }
}

/// A small, fast grid (coarse mesh, few cycles) written into `dir`.
fn sweep_file(dir: &Path, name: &str, cycles: u32, axes: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(
        &p,
        format!("[set]\nnumerics.elements = 16\nschedule.cycles = {cycles}\n{axes}",),
    )
    .unwrap();
    p
}

const GRID_2X2: &str = r#"
[[axis]]
key = "friction.s_over_w"
values = [0.3, 0.5]
[[axis]]
key = "geometry.confinement"
values = [0.43, 0.67]
"#;

/// Twelve points, one of which fails (too few time steps allowed).
const GRID_12: &str = r#"
[[axis]]
key = "numerics.max_steps"
values = [5, 200000]
[[axis]]
key = "friction.s_over_w"
values = [0.2, 0.5]
[[axis]]
key = "geometry.confinement"
start = 0.3
stop = 0.7
count = 3
"#;

fn sweep(file: &Path, out: &Path, extra: &[&str]) -> Output {
    gelcrawl()
        .arg("sweep")
        .arg(file)
        .arg("-o")
        .arg(out)
        .args(["-q", "--jobs", "2"])
        .args(extra)
        .output()
        .unwrap()
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|r| r.unwrap().iter().map(str::to_string).collect())
        .collect();
    (header, rows)
}

#[test]
fn rows_equal_single_runs_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let file = sweep_file(dir.path(), "g.sweep.toml", 3, GRID_2X2);
    let out = dir.path().join("g.csv");
    ok(sweep(&file, &out, &[]));
    let (header, rows) = read_csv(&out);
    assert_eq!(rows.len(), 4);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[col("point")], i.to_string(), "rows in grid order");
        assert_eq!(row[col("status")], "ok");
        let run = ok(gelcrawl()
            .args(["run", "--json", "-q"])
            .args([
                "--set",
                "numerics.elements=16",
                "--set",
                "schedule.cycles=3",
            ])
            .args(["--set", "geometry.channel_radius="])
            .arg("--set")
            .arg(format!(
                "friction.s_over_w={}",
                row[col("friction.s_over_w")]
            ))
            .arg("--set")
            .arg(format!(
                "geometry.confinement={}",
                row[col("geometry.confinement")]
            ))
            .output()
            .unwrap());
        let j: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        let last = j["cycles"].as_array().unwrap().last().unwrap();
        let eps_max = j["cycles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["eps_max"].as_f64().unwrap())
            .fold(f64::NEG_INFINITY, f64::max);
        let cell = |name: &str| row[col(name)].parse::<f64>().unwrap();
        let pairs = [
            ("mean_step_m", j["mean_step_m"].as_f64()),
            ("steady_step_m", j["mean_step_steady_m"].as_f64()),
            ("speed_m_per_s", j["speed_m_per_s"].as_f64()),
            ("alpha_swell", last["alpha_swell"].as_f64()),
            ("alpha_deswell", last["alpha_deswell"].as_f64()),
            ("eps_ap", last["eps_ap"].as_f64()),
            ("eps_max", Some(eps_max)),
            ("stuck_fraction", j["locking"]["stuck_fraction"].as_f64()),
            ("steps", j["solver"]["steps"].as_f64()),
            ("rhs_evals", j["solver"]["rhs_evals"].as_f64()),
            (
                "newton_iterations",
                j["solver"]["newton_iterations"].as_f64(),
            ),
            (
                "velocity_iterations",
                j["solver"]["velocity_iterations"].as_f64(),
            ),
            (
                "max_force_residual",
                j["solver"]["max_force_residual"].as_f64(),
            ),
        ];
        for (name, value) in pairs {
            // exact: the same deterministic computation, printed and parsed without rounding
            assert_eq!(cell(name), value.unwrap(), "point {i} column {name}");
        }
        assert_eq!(row[col("locked")], j["locked"].to_string());
    }
}

/// Waits until the CSV at `path` has at least `rows` data rows (or the process ends).
fn wait_for_rows(path: &Path, rows: usize, child: &mut std::process::Child) {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let n = std::fs::read_to_string(path)
            .map(|t| t.lines().count().saturating_sub(1))
            .unwrap_or(0);
        if n >= rows || child.try_wait().unwrap().is_some() {
            return;
        }
        assert!(Instant::now() < deadline, "sweep made no progress");
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn killed_sweep_resumes_to_the_uninterrupted_csv() {
    let dir = tempfile::tempdir().unwrap();
    let file = sweep_file(dir.path(), "g.sweep.toml", 30, GRID_12);
    let whole = dir.path().join("whole.csv");
    with_failures(sweep(&file, &whole, &[]), 6, 12);
    let (header, rows) = read_csv(&whole);
    assert_eq!(rows.len(), 12);
    let status = header.iter().position(|h| h == "status").unwrap();
    assert_eq!(rows.iter().filter(|r| r[status] == "failed").count(), 6);

    let part = dir.path().join("part.csv");
    let check = |path: &Path| -> serde_json::Value {
        let out = ok(sweep(&file, path, &["--check", "--json"]));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let c = check(&part);
    assert_eq!(
        (c["grid_points"].as_u64(), c["pending"].as_u64()),
        (Some(12), Some(12))
    );
    assert!(!part.exists(), "--check writes nothing");
    let mut child = gelcrawl()
        .arg("sweep")
        .arg(&file)
        .arg("-o")
        .arg(&part)
        .args(["-q", "--jobs", "1"])
        .spawn()
        .unwrap();
    wait_for_rows(&part, 4, &mut child);
    child.kill().unwrap(); // SIGKILL: no chance to clean up
    child.wait().unwrap();
    let recorded = std::fs::read_to_string(&part).unwrap().lines().count() - 1;
    assert!(
        (1..12).contains(&recorded),
        "killed after {recorded} rows: the test needs a sweep cut mid-way"
    );
    let c = check(&part);
    assert_eq!(c["recorded"].as_u64().unwrap() as usize, recorded);
    assert_eq!(c["pending"].as_u64().unwrap() as usize, 12 - recorded);
    // simulate a row cut off by the kill as well
    let mut text = std::fs::read(&part).unwrap();
    text.extend_from_slice(b"7,200000,0.5,0.5,ok,0.5");
    std::fs::write(&part, text).unwrap();

    let resumed = with_failures(
        gelcrawl()
            .arg("sweep")
            .arg(&file)
            .arg("-o")
            .arg(&part)
            .args(["--jobs", "2", "--json", "-q"])
            .output()
            .unwrap(),
        6,
        12,
    );
    let summary: serde_json::Value = serde_json::from_slice(&resumed.stdout).unwrap();
    assert_eq!(summary["resumed"].as_u64().unwrap() as usize, recorded);
    assert_eq!(summary["ran"].as_u64().unwrap() as usize, 12 - recorded);
    assert_eq!(summary["failed"], 6);
    assert_eq!(
        std::fs::read(&part).unwrap(),
        std::fs::read(&whole).unwrap()
    );

    // rerunning a complete sweep runs nothing and changes nothing
    let again = with_failures(sweep(&file, &part, &["--json"]), 6, 12);
    let summary: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(summary["ran"], 0);
    assert_eq!(
        std::fs::read(&part).unwrap(),
        std::fs::read(&whole).unwrap()
    );

    // --retry-failed reruns exactly the failed points, to the same rows
    let retry = with_failures(sweep(&file, &part, &["--json", "--retry-failed"]), 6, 12);
    let summary: serde_json::Value = serde_json::from_slice(&retry.stdout).unwrap();
    assert_eq!(summary["ran"], 6);
    assert_eq!(
        std::fs::read(&part).unwrap(),
        std::fs::read(&whole).unwrap()
    );
}

#[test]
fn resume_refuses_results_of_other_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("g.csv");
    let file = sweep_file(dir.path(), "g.sweep.toml", 2, GRID_2X2);
    ok(sweep(&file, &out, &[]));
    let before = std::fs::read(&out).unwrap();
    // same axes, but every point's scenario differs (3 cycles instead of 2)
    let changed = sweep_file(dir.path(), "g.sweep.toml", 3, GRID_2X2);
    fails_with(
        sweep(&changed, &out, &[]),
        2,
        &["holds results of a different sweep", "other parameters"],
    );
    // other axes
    let other = sweep_file(
        dir.path(),
        "h.sweep.toml",
        2,
        "[[axis]]\nkey = \"friction.s_over_w\"\nvalues = [0.3]\n",
    );
    fails_with(sweep(&other, &out, &[]), 2, &["its columns are"]);
    assert_eq!(std::fs::read(&out).unwrap(), before, "left unchanged");
    // a key of a later schema version (left out of the hash text at its default) set to
    // another value: refused, naming the key and the version (src/scenario/schema.rs)
    let newer = dir.path().join("n.sweep.toml");
    std::fs::write(
        &newer,
        format!(
            "[set]\nnumerics.elements = 16\nschedule.cycles = 2\nnumerics.velocity_tol = 1e-11\n{GRID_2X2}"
        ),
    )
    .unwrap();
    fails_with(
        sweep(&newer, &out, &[]),
        2,
        &["numerics.velocity_tol = 1e-11", "scenario schema version 2"],
    );
    assert_eq!(std::fs::read(&out).unwrap(), before, "left unchanged");
}

#[test]
fn three_shards_merge_to_the_unsharded_csv() {
    let dir = tempfile::tempdir().unwrap();
    let file = sweep_file(dir.path(), "g.sweep.toml", 3, GRID_12);
    let whole = dir.path().join("whole.csv");
    with_failures(sweep(&file, &whole, &[]), 6, 12);
    let shards: Vec<PathBuf> = (1..=3)
        .map(|k| {
            let p = dir.path().join(format!("s{k}.csv"));
            with_failures(sweep(&file, &p, &["--shard", &format!("{k}/3")]), 2, 4);
            let (_, rows) = read_csv(&p);
            assert_eq!(rows.len(), 4, "shard {k} holds every third point");
            p
        })
        .collect();
    let merged = dir.path().join("merged.csv");
    let out = with_failures(
        gelcrawl()
            .arg("merge")
            .arg(&merged)
            .args(&shards)
            .output()
            .unwrap(),
        6,
        12,
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("12 points (6 failed)"));
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&whole).unwrap()
    );

    let bad = dir.path().join("bad.csv");
    let merge = |inputs: &[&PathBuf]| {
        gelcrawl()
            .arg("merge")
            .arg(&bad)
            .args(inputs)
            .output()
            .unwrap()
    };
    fails_with(
        merge(&[&shards[0], &shards[2]]),
        2,
        &["4 of 12 grid points are missing", "1, 4, 7, 10"],
    );
    fails_with(
        merge(&[&shards[0], &shards[1], &shards[2], &shards[1]]),
        2,
        &["point 1 is present twice", "s2.csv line 2"],
    );
    // a shard of another grid (2 cycles instead of 3)
    let other_file = sweep_file(dir.path(), "o.sweep.toml", 2, GRID_12);
    let other = dir.path().join("o3.csv");
    with_failures(sweep(&other_file, &other, &["--shard", "3/3"]), 2, 4);
    fails_with(
        merge(&[&shards[0], &shards[1], &other]),
        2,
        &["belongs to another grid"],
    );
    assert!(!bad.exists(), "a refused merge writes nothing");
}

#[test]
fn bad_sweep_input_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = sweep_file(
        dir.path(),
        "g.sweep.toml",
        2,
        "[[axis]]\nkey = \"geometry.confinement\"\nvalues = [0.5, 9]\n",
    );
    let out = dir.path().join("g.csv");
    fails_with(
        sweep(&file, &out, &[]),
        2,
        &["geometry.confinement=9", "confinement"],
    );
    assert!(!out.exists(), "nothing is written before the grid is valid");
    fails_with(
        sweep(&file, &out, &["--check"]),
        2,
        &["geometry.confinement=9"],
    );
    fails_with(
        sweep(&file, &out, &["--shard", "4/3"]),
        2,
        &["--shard \"4/3\" is out of range"],
    );
}

#[test]
fn progress_is_plain_lines_off_a_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let file = sweep_file(dir.path(), "g.sweep.toml", 2, GRID_2X2);
    let out = ok(gelcrawl()
        .arg("sweep")
        .arg(&file)
        .current_dir(dir.path())
        .output()
        .unwrap());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("sweep: 4/4 points (0 failed)"), "{err}");
    assert!(
        !err.contains('\r'),
        "no terminal control characters in a log: {err:?}"
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("4 points, 4 ok, 0 failed"), "{text}");
    // default output names: g.sweep.toml -> g.csv and g.json in the working directory
    assert!(dir.path().join("g.csv").is_file() && dir.path().join("g.json").is_file());
}

#[test]
fn shipped_sweep_files_load_every_point() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut n = 0;
    let mut fig8b = false;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if !path.to_string_lossy().ends_with(".sweep.toml") {
            continue;
        }
        let sweep = gelcrawl::sweep::spec::SweepSpec::from_file(&path)
            .unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
        let points = sweep
            .points()
            .unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
        // the grid is the product of its dimensions, a zip group counting once
        let mut zips = std::collections::HashSet::new();
        let product: usize = sweep
            .axes
            .iter()
            .filter(|a| a.zip.as_ref().is_none_or(|z| zips.insert(z.clone())))
            .map(|a| a.values.len())
            .product();
        assert_eq!(points.len(), product, "{}", path.display());
        if path
            .file_name()
            .is_some_and(|f| f == "paper-fig8b.sweep.toml")
        {
            // pinned, not recomputed by the rule above: fig. 8b is 20 confinements x 4 ratchet
            // patterns (s/w = 0, 0.2, 0.3, 0.5)
            assert_eq!(points.len(), 20 * 4, "fig. 8b grid");
            assert_eq!(points.len(), 80);
            fig8b = true;
        }
        n += 1;
    }
    assert!(
        n >= 1 && fig8b,
        "scenarios/paper-fig8b.sweep.toml is shipped"
    );
}

/// A sweep point resolves its physics exactly once: the run, the closed form, the quasi-static
/// profile, the friction coefficients and the derived report of one row all come from one
/// `Physics` bundle (and one `Confined`), counted on this thread by the library's build counters.
/// `row::evaluate` is what `gelcrawl sweep` calls for every point, on the worker thread.
#[test]
fn a_sweep_point_resolves_its_physics_once() {
    use gelcrawl::grid::Point;
    use gelcrawl::scenario::{DEFAULT_SCENARIO_TOML, load_scenario};
    for (sw, cycles) in [("0.5", "2"), ("0.3", "1")] {
        let overrides: Vec<String> = [
            format!("friction.s_over_w={sw}"),
            format!("schedule.cycles={cycles}"),
            "numerics.elements=16".to_string(),
        ]
        .into();
        let point = Point {
            labels: vec![("friction.s_over_w".into(), sw.into())],
            scenario: load_scenario(DEFAULT_SCENARIO_TOML, "t", &overrides).unwrap(),
        };
        let (bundles, confined) = (
            gelcrawl::physics::builds_on_this_thread(),
            gelcrawl::geometry::builds_on_this_thread(),
        );
        let (run, row) =
            gelcrawl::sweep::row::evaluate(0, &point, "hash", 2, "grid", &|| false).unwrap();
        assert!(run.is_ok());
        assert_eq!(
            gelcrawl::physics::builds_on_this_thread() - bundles,
            1,
            "Physics bundles built for one sweep point"
        );
        assert_eq!(
            gelcrawl::geometry::builds_on_this_thread() - confined,
            1,
            "Confined::new calls for one sweep point"
        );
        assert!(row.is_ok() && row.point == 0 && row.axes == [sw]);
        // the row's coefficients are those of the run (one bundle for both)
        let d = &run.as_ref().unwrap().derived;
        assert_eq!(
            (row.result.mu_plus, row.result.mu_minus),
            (d.mu_plus, d.mu_minus)
        );
    }
}
