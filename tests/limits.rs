//! Issue 22, "Data loss and resource exhaustion": no input sizes an allocation or a run beyond
//! its documented limit (docs/limits.md). Each test runs the reproduction as a command
//! in a temporary directory, as tests/reliability.rs does; the ones that could exhaust the
//! machine on a build without the fix run under `prlimit --as` (1 GB), so that they fail
//! there with a signal instead of taking the machine down.

mod common;
use common::*;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// `gelcrawl ARGS` in `dir` under a 1 GB address-space limit, killed after `wait` (a run that
/// would not end is a failure, not a hung test).
fn gelcrawl(dir: &Path, args: &[&str], wait: Duration) -> (Output, Duration) {
    let start = Instant::now();
    let mut child = Command::new("prlimit")
        .arg("--as=1000000000")
        .arg("--")
        .arg(bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("prlimit runs");
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > wait {
            child.kill().unwrap();
            let o = child.wait_with_output().unwrap();
            panic!(
                "gelcrawl {args:?} still running after {wait:?}; stderr: {}",
                stderr(&o)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    (child.wait_with_output().unwrap(), start.elapsed())
}

const MINUTE: Duration = Duration::from_secs(60);

// ---- the periodic solver's warm-up ----------------------------------------------------------

/// `run --periodic` with thermal_lag = 1e8 s built the schedule of 14 ln(10) lag / period =
/// 6.7 million cycles (2.5 GB; 1e10 s: OOM). The periodic state is 6.7 million cycles away,
/// far beyond the 10 000 cycles a run may have: refused, naming the key and its range.
#[test]
fn a_thermal_lag_beyond_any_run_is_refused_by_the_periodic_solver() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for lag in ["1e8", "1e10"] {
        let set = format!("kinetics.thermal_lag={lag}");
        let (o, took) = gelcrawl(d, &["run", "--periodic", "--set", &set], MINUTE);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "lag {lag}: {:?} {err}", o.status);
        assert!(
            err.contains(&format!("kinetics.thermal_lag = {lag} s"))
                && err.contains("expected 0 to 148901 s")
                && err.lines().count() == 1,
            "{err}"
        );
        assert!(took < Duration::from_secs(5), "{took:?}");
        let (o, _) = gelcrawl(
            d,
            &[
                "optimize",
                "--steady",
                "periodic",
                "--vary",
                "geometry.confinement=0.5:0.7",
                "--grid",
                "3",
                "--set",
                &set,
            ],
            MINUTE,
        );
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("kinetics.thermal_lag"),
            "{}",
            stderr(&o)
        );
    }
    // just inside the limit: solved, shooting on the cycle the transient needs
    // (ceil(14 ln 10 x 148000 s / 480 s) = 9940)
    let (o, _) = gelcrawl(
        d,
        &[
            "run",
            "--periodic",
            "--json",
            "--set",
            "kinetics.thermal_lag=148000",
        ],
        MINUTE,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let expected = (14.0 * std::f64::consts::LN_10 * 148000.0 / 480.0f64).ceil();
    assert_eq!(v["shooting_cycle"].as_f64(), Some(expected), "{v}");
}

// ---- unbounded runtime ------------------------------------------------------------------------

/// `--max-time` stops a long command as Ctrl-C does and exits 1, naming the limit and how far
/// it got; a non-positive or absurd duration is refused (exit 2).
#[test]
fn max_time_stops_long_commands_naming_how_far_they_got() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 10 000 default cycles take minutes
    let long = ["--set", "schedule.cycles=10000"];
    let (o, took) = gelcrawl(
        d,
        &[&["run", "-q", "--max-time", "1"][..], &long].concat(),
        MINUTE,
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("stopped by --max-time 1 s") && err.contains("of 10000)"),
        "{err}"
    );
    assert!(took < Duration::from_secs(10), "{took:?}");
    // with a recording: nothing is left
    let (o, _) = gelcrawl(
        d,
        &[
            &[
                "run",
                "-q",
                "--max-time",
                "0.5 s",
                "-o",
                "r.mcap",
                "--max-output",
                "20G",
            ][..],
            &long,
        ]
        .concat(),
        MINUTE,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("--max-time 0.5 s"), "{}", stderr(&o));
    assert!(!d.join("r.mcap").exists());
    // the other long commands
    std::fs::write(
        d.join("s.sweep.toml"),
        "name = \"s\"\n[set]\n\"schedule.cycles\" = 10000\n[[axis]]\n\
         key = \"geometry.confinement\"\nvalues = [0.5, 0.67]\n",
    )
    .unwrap();
    let calibration = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper-calibration.fit.toml"
    );
    let runs: [&[&str]; 5] = [
        &[
            "sweep",
            "-q",
            "s.sweep.toml",
            "-o",
            "s.csv",
            "--max-time",
            "1",
        ],
        &["fit", calibration, "--max-time", "0.3"],
        &[
            "optimize",
            "--vary",
            "geometry.confinement=0.5:0.7",
            "--max-time",
            "1",
            "--set",
            "schedule.cycles=10000",
        ],
        &["run", "--periodic", "--max-time", "0.001 s"],
        &[
            "compare",
            "--axis",
            "geometry.confinement=0.5,0.67",
            "--set",
            "schedule.cycles=10000",
            "--csv",
            "c.csv",
            "--max-time",
            "1",
        ],
    ];
    for args in runs {
        let (o, took) = gelcrawl(d, args, MINUTE);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("stopped by --max-time"),
            "{}",
            stderr(&o)
        );
        assert!(took < Duration::from_secs(10), "{args:?}: {took:?}");
    }
    // a stopped comparison writes nothing
    assert!(!d.join("c.csv").exists());
    for bad in ["0", "-1", "1e9 h", "soon"] {
        let (o, _) = gelcrawl(d, &["run", &format!("--max-time={bad}")], MINUTE);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("--max-time"), "{}", stderr(&o));
    }
}

/// Without a terminal a long run prints one progress line to stderr every 10 s of wall time
/// (cycle k of n, simulated time); a short run prints none.
#[test]
fn a_long_run_reports_progress_on_a_pipe() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (o, _) = gelcrawl(
        d,
        &[
            "run",
            "--max-time",
            "10.5",
            "--set",
            "schedule.cycles=10000",
        ],
        MINUTE,
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(
        lines[0].contains(" of 10000, t = ") && lines[0].contains("min simulated"),
        "{err}"
    );
    let (o, _) = gelcrawl(d, &["run"], MINUTE);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("progress"), "{}", stderr(&o));
}

/// A relaxation time far below the period (tau = 1e-9 s: every cycle spends the whole step
/// budget, 11 s) is warned about, and the run fails in its first cycle when it has spent that
/// cycle's budget, not after cycles x max_steps steps (10 000 cycles: 3 h at this budget).
#[test]
fn a_stiff_run_is_warned_about_and_fails_in_its_first_cycle() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (o, _) = gelcrawl(d, &["check", "--set", "kinetics.tau_swell=1e-12"], MINUTE);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("kinetics.tau_swell = 1e-12 s is 2.1e-15 of the 480 s period"),
        "{}",
        stdout(&o)
    );
    let (o, took) = gelcrawl(
        d,
        &[
            "run",
            "--set",
            "kinetics.tau_swell=1e-9",
            "--set",
            "kinetics.tau_deswell=1e-9",
            "--set",
            "schedule.cycles=10000",
            "--set",
            "numerics.max_steps=20000",
        ],
        MINUTE,
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with("warning: kinetics.tau_swell = 1e-9 s"),
        "{err}"
    );
    assert!(
        err.contains("reached the budget of 20000 time steps by cycle 1"),
        "{err}"
    );
    assert!(took < Duration::from_secs(30), "{took:?}");
    // the default scenario is not warned about
    let (o, _) = gelcrawl(d, &["check"], MINUTE);
    assert!(!stdout(&o).contains("kinetics.tau"), "{}", stdout(&o));
}

// ---- files that size allocations -------------------------------------------------------------

/// `merge` sized a vector by a shard's points_total cell: 10^18 aborted (capacity overflow).
/// Now the shard is refused for its missing points, naming the count, within the memory limit.
#[test]
fn merge_does_not_allocate_a_shards_claimed_grid() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("s.sweep.toml"),
        "name = \"s\"\n[set]\n\"schedule.cycles\" = 2\n\"numerics.elements\" = 8\n[[axis]]\n\
         key = \"geometry.confinement\"\nvalues = [0.5, 0.67]\n",
    )
    .unwrap();
    let (o, _) = gelcrawl(d, &["sweep", "-q", "s.sweep.toml", "-o", "s.csv"], MINUTE);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.join("s.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "points_total").unwrap();
    let mut out = header.join(",") + "\n";
    for l in lines {
        let mut cells: Vec<&str> = l.split(',').collect();
        assert_eq!(cells[col], "2", "{l}");
        cells[col] = "1000000000000000000";
        out += &(cells.join(",") + "\n");
    }
    std::fs::write(d.join("shard.csv"), out).unwrap();
    let (o, _) = gelcrawl(d, &["merge", "m.csv", "shard.csv"], MINUTE);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{:?} {err}", o.status);
    assert!(
        err.contains("999999999999999998 of 1000000000000000000 grid points are missing"),
        "{err}"
    );
    assert!(!d.join("m.csv").exists());
}

/// `plot heatmap` sized its cells by the CSV's distinct x and y values: 1100 rows of distinct
/// values made 1.2 million cells, a 208 MB SVG after 44 s (5000 rows: 25 million). Refused
/// above MAX_GRID_POINTS cells, naming the file and the counts.
#[test]
fn a_heatmap_is_not_sized_beyond_the_grid_limit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut csv = String::from("point,a,b,status,speed_m_per_s,mean_step_m,steady_step_m\n");
    for i in 0..1100 {
        let x = i as f64;
        csv += &format!(
            "{i},{},{},ok,{},{},{}\n",
            x * 1e-3,
            x * 2e-3,
            x * 1e-6,
            x * 1e-5,
            x * 1e-5
        );
    }
    std::fs::write(d.join("h.csv"), csv).unwrap();
    let (o, took) = gelcrawl(
        d,
        &[
            "plot", "heatmap", "h.csv", "--x", "a", "--y", "b", "-o", "figs",
        ],
        MINUTE,
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("h.csv") && err.contains("1100 x 1100 = 1210000 cells"),
        "{err}"
    );
    assert!(took < Duration::from_secs(5), "{took:?}");
    assert!(!d.join("figs").exists());
}
