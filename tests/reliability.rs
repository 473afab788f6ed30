//! Issue 11: never destroy a user's file, the same exit codes in every command, limits checked
//! before anything is allocated. Each test runs the reproduction as a command in a
//! temporary directory (device nodes made there with mknod, never /dev/null itself).

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

mod common;
use common::*;

use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::Path;
use std::process::{Command, Output, Stdio};

/// Whether this process may make device nodes (root in most CI containers).
fn can_mknod(dir: &Path) -> bool {
    let o = sh(dir, "mknod -m 666 probe c 1 3 && rm probe");
    o.status.success()
}

/// A two-point sweep of the default scenario, quick to run.
const SMALL_SWEEP: &str = "name = \"small\"\n[[axis]]\nkey = \"geometry.confinement\"\n\
    values = [0.5, 0.67]\n[[axis]]\nkey = \"friction.s_over_w\"\nvalues = [0.3, 0.5]\n";

// ---- 1. the writer: devices, FIFOs, symlinks, permissions ----------------------------------

#[test]
fn run_output_to_a_device_node_writes_through_it() {
    let dir = tempfile::tempdir().unwrap();
    if !can_mknod(dir.path()) {
        eprintln!("skipped: mknod not permitted here");
        return;
    }
    let o = sh(dir.path(), "mknod -m 666 n c 1 3");
    ok(&o);
    let o = gelcrawl_in(dir.path(), &["run", "-q", "-o", "n"]);
    ok(&o);
    let meta = std::fs::symlink_metadata(dir.path().join("n")).unwrap();
    assert!(
        meta.file_type().is_char_device(),
        "n was replaced: {meta:?}"
    );
    // nothing left beside it
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn run_output_to_a_fifo_feeds_its_reader() {
    let dir = tempfile::tempdir().unwrap();
    let o = sh(
        dir.path(),
        &format!(
            "mkfifo f.mcap && (timeout 30 cat f.mcap > copy.mcap &) && {} run -q -o f.mcap && wait && \
             sleep 0.2 && test -p f.mcap",
            bin()
        ),
    );
    ok(&o);
    // the reader got a whole recording
    let o = gelcrawl_in(dir.path(), &["inspect", "copy.mcap"]);
    ok(&o);
    assert!(stdout(&o).contains("cycle"), "{}", stdout(&o));
}

#[test]
fn run_output_through_a_symlink_replaces_the_target_and_keeps_its_mode() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.mcap");
    std::fs::write(&real, b"old").unwrap();
    std::fs::set_permissions(&real, std::fs::Permissions::from_mode(0o640)).unwrap();
    std::os::unix::fs::symlink("real.mcap", dir.path().join("l.mcap")).unwrap();
    let o = gelcrawl_in(dir.path(), &["run", "-q", "-o", "l.mcap"]);
    ok(&o);
    let link = std::fs::symlink_metadata(dir.path().join("l.mcap")).unwrap();
    assert!(link.file_type().is_symlink(), "the link was replaced");
    let bytes = std::fs::read(&real).unwrap();
    assert!(
        bytes.len() > 1000 && bytes.starts_with(b"\x89MCAP"),
        "target not written"
    );
    let mode = std::fs::metadata(&real).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640, "the target's permissions changed");
    // a plain 640 file keeps its mode too
    let o = gelcrawl_in(dir.path(), &["run", "-q", "-o", "real.mcap"]);
    ok(&o);
    let mode = std::fs::metadata(&real).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
}

#[test]
fn sweep_merge_plot_and_compare_write_through_devices_and_links() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("small.sweep.toml"), SMALL_SWEEP).unwrap();
    let devices = can_mknod(d);
    // sweep -o through a symlink: the target is the CSV, the link stays
    std::fs::write(d.join("real.csv"), b"").unwrap();
    std::os::unix::fs::symlink("real.csv", d.join("l.csv")).unwrap();
    let o = gelcrawl_in(d, &["sweep", "-q", "small.sweep.toml", "-o", "l.csv"]);
    ok(&o);
    assert!(
        std::fs::symlink_metadata(d.join("l.csv"))
            .unwrap()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(d.join("real.csv"))
            .unwrap()
            .starts_with("point,")
    );
    // merge OUT and compare --csv through a link
    std::fs::write(d.join("m-real.csv"), b"").unwrap();
    std::os::unix::fs::symlink("m-real.csv", d.join("m.csv")).unwrap();
    ok(&gelcrawl_in(d, &["merge", "m.csv", "real.csv"]));
    assert!(
        std::fs::symlink_metadata(d.join("m.csv"))
            .unwrap()
            .is_symlink()
    );
    assert_eq!(
        std::fs::read(d.join("m-real.csv")).unwrap(),
        std::fs::read(d.join("real.csv")).unwrap()
    );
    std::os::unix::fs::symlink("c-real.csv", d.join("c.csv")).unwrap();
    ok(&gelcrawl_in(
        d,
        &["compare", "--no-dynamic", "--csv", "c.csv"],
    ));
    assert!(
        std::fs::symlink_metadata(d.join("c.csv"))
            .unwrap()
            .is_symlink()
    );
    assert!(d.join("c-real.csv").is_file());
    // plot files through a link
    std::fs::create_dir(d.join("figs")).unwrap();
    std::fs::write(d.join("target.svg"), b"<svg></svg>").unwrap();
    std::os::unix::fs::symlink("../target.svg", d.join("figs/heatmap.svg")).unwrap();
    ok(&gelcrawl_in(
        d,
        &[
            "plot",
            "heatmap",
            "-q",
            "real.csv",
            "-o",
            "figs",
            "--x",
            "geometry.confinement",
            "--y",
            "friction.s_over_w",
        ],
    ));
    assert!(
        std::fs::symlink_metadata(d.join("figs/heatmap.svg"))
            .unwrap()
            .is_symlink()
    );
    assert!(std::fs::read(d.join("target.svg")).unwrap().len() > 1000);
    if devices {
        ok(&sh(
            d,
            "mknod -m 666 n c 1 3 && mknod -m 666 m c 1 3 && mknod -m 666 cn c 1 3",
        ));
        ok(&gelcrawl_in(d, &["merge", "m", "real.csv"]));
        ok(&gelcrawl_in(d, &["compare", "--no-dynamic", "--csv", "cn"]));
        for n in ["m", "cn"] {
            let t = std::fs::symlink_metadata(d.join(n)).unwrap().file_type();
            assert!(t.is_char_device(), "{n} was replaced");
        }
    }
}

// ---- 2. no output may be an input or another output ---------------------------------------

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap()
}

fn refused(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "not refused: {}", stderr(o));
    assert!(
        stderr(o).contains(needle),
        "{needle:?} not in: {}",
        stderr(o)
    );
}

#[test]
fn plot_steps_over_its_own_sweep_csv_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "steps.sweep.toml",
        &SMALL_SWEEP.replace("small", "steps"),
    );
    ok(&gelcrawl_in(d, &["sweep", "-q", "steps.sweep.toml"]));
    let before = read(d, "steps.csv");
    let o = gelcrawl_in(d, &["plot", "steps", "steps.csv"]);
    refused(&o, "steps.csv");
    assert_eq!(
        read(d, "steps.csv"),
        before,
        "the sweep's results were replaced"
    );
    assert!(
        !d.join("steps.svg").exists(),
        "a partial figure was written"
    );
    // same for the heatmap
    std::fs::copy(d.join("steps.csv"), d.join("heatmap.csv")).unwrap();
    let o = gelcrawl_in(
        d,
        &[
            "plot",
            "heatmap",
            "heatmap.csv",
            "--x",
            "geometry.confinement",
            "--y",
            "friction.s_over_w",
        ],
    );
    refused(&o, "heatmap.csv");
    assert_eq!(read(d, "heatmap.csv"), before);
    // an unrelated file at a figure's data name is not replaced either
    write(d, "other.csv", "a,b\n1,2\n");
    std::fs::create_dir(d.join("figs")).unwrap();
    write(d, "figs/heatmap.csv", "a,b\n1,2\n");
    let o = gelcrawl_in(
        d,
        &[
            "plot",
            "heatmap",
            "steps.csv",
            "-o",
            "figs",
            "--x",
            "geometry.confinement",
            "--y",
            "friction.s_over_w",
        ],
    );
    refused(&o, "figs/heatmap.csv");
    assert_eq!(read(d, "figs/heatmap.csv"), b"a,b\n1,2\n");
    // into a fresh directory it works, and again over its own figure
    for _ in 0..2 {
        ok(&gelcrawl_in(
            d,
            &["plot", "steps", "-q", "steps.csv", "-o", "out"],
        ));
    }
}

#[test]
fn sweep_output_named_like_its_summary_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "small.sweep.toml", SMALL_SWEEP);
    let o = gelcrawl_in(d, &["sweep", "small.sweep.toml", "-o", "out.json"]);
    refused(&o, "out.json");
    assert!(!d.join("out.json").exists());
}

#[test]
fn sweep_does_not_replace_an_unrelated_json_beside_its_csv() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "small.sweep.toml", SMALL_SWEEP);
    write(d, "results.json", "{\"mine\": true}\n");
    let o = gelcrawl_in(d, &["sweep", "small.sweep.toml", "-o", "results.csv"]);
    refused(&o, "results.json");
    assert_eq!(read(d, "results.json"), b"{\"mine\": true}\n");
    // its own summary is replaced on a rerun; another sweep's is not
    std::fs::remove_file(d.join("results.json")).unwrap();
    ok(&gelcrawl_in(
        d,
        &["sweep", "-q", "small.sweep.toml", "-o", "results.csv"],
    ));
    ok(&gelcrawl_in(
        d,
        &["sweep", "-q", "small.sweep.toml", "-o", "results.csv"],
    ));
    write(
        d,
        "other.sweep.toml",
        &SMALL_SWEEP.replace("0.3, 0.5", "0.2, 0.5"),
    );
    std::fs::rename(d.join("results.csv"), d.join("keep.csv")).unwrap();
    let o = gelcrawl_in(d, &["sweep", "other.sweep.toml", "-o", "results.csv"]);
    refused(&o, "another sweep");
    // the CSV may not be the sweep file either
    let o = gelcrawl_in(d, &["sweep", "small.sweep.toml", "-o", "small.sweep.toml"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(read(d, "small.sweep.toml"), SMALL_SWEEP.as_bytes());
}

#[test]
fn merge_with_swapped_arguments_or_over_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "my.sweep.toml", SMALL_SWEEP);
    for k in ["1/2", "2/2"] {
        ok(&gelcrawl_in(
            d,
            &["sweep", "-q", "my.sweep.toml", "--shard", k],
        ));
    }
    let o = sh(d, &format!("{} merge my.sweep.toml my.shard-*.csv", bin()));
    refused(&o, "my.sweep.toml");
    assert_eq!(read(d, "my.sweep.toml"), SMALL_SWEEP.as_bytes());
    let shard = read(d, "my.shard-1-of-2.csv");
    let o = sh(
        d,
        &format!("{} merge my.shard-1-of-2.csv my.shard-*.csv", bin()),
    );
    refused(&o, "my.shard-1-of-2.csv");
    assert_eq!(read(d, "my.shard-1-of-2.csv"), shard);
    // through another spelling of the same path
    let o = sh(
        d,
        &format!("{} merge ./my.shard-2-of-2.csv my.shard-*.csv", bin()),
    );
    refused(&o, "my.shard-2-of-2.csv");
    ok(&sh(d, &format!("{} merge my.csv my.shard-*.csv", bin())));
    ok(&sh(d, &format!("{} merge my.csv my.shard-*.csv", bin())));
}

#[test]
fn run_output_over_its_scenario_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "s.toml", gelcrawl::scenario::DEFAULT_SCENARIO_TOML);
    let o = gelcrawl_in(d, &["run", "-q", "s.toml", "-o", "s.toml"]);
    refused(&o, "s.toml");
    let o = gelcrawl_in(
        d,
        &["compare", "--no-dynamic", "s.toml", "--csv", "./s.toml"],
    );
    refused(&o, "s.toml");
    assert_eq!(
        read(d, "s.toml"),
        gelcrawl::scenario::DEFAULT_SCENARIO_TOML.as_bytes()
    );
}

// ---- 7. one sweep per CSV; resume keeps identical duplicate rows once --------------------------

#[test]
fn a_second_sweep_on_the_same_csv_is_refused_while_the_first_holds_the_lock() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "small.sweep.toml", SMALL_SWEEP);
    // this process plays the running sweep: it holds the lock file's flock
    let lock = std::fs::File::create(d.join("x.csv.lock")).unwrap();
    lock.try_lock().unwrap();
    let o = gelcrawl_in(d, &["sweep", "small.sweep.toml", "-o", "x.csv"]);
    refused(&o, "another gelcrawl sweep");
    assert!(!d.join("x.csv").exists());
    drop(lock);
    ok(&gelcrawl_in(
        d,
        &["sweep", "-q", "small.sweep.toml", "-o", "x.csv"],
    ));
}

#[test]
fn resume_drops_identical_duplicate_rows_of_the_same_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "small.sweep.toml", SMALL_SWEEP);
    ok(&gelcrawl_in(
        d,
        &["sweep", "-q", "small.sweep.toml", "-o", "x.csv"],
    ));
    let complete = read(d, "x.csv");
    // two sweeps appended the same points (both killed before the final rewrite)
    let text = String::from_utf8(complete.clone()).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    let doubled = format!("{text}{}\n{}\n", rows[2], rows[0]);
    write(d, "x.csv", &doubled);
    let o = gelcrawl_in(d, &["sweep", "-q", "small.sweep.toml", "-o", "x.csv"]);
    ok(&o);
    assert_eq!(read(d, "x.csv"), complete);
    // a point twice with different results is still refused
    let changed = format!("{text}{}\n", rows[0].replacen(",ok,", ",failed,", 1));
    write(d, "x.csv", &changed);
    let o = gelcrawl_in(d, &["sweep", "-q", "small.sweep.toml", "-o", "x.csv"]);
    refused(&o, "different results");
}

// ---- 4. limits checked before anything is allocated ------------------------------------------

/// Runs `args` in `dir` and checks it is refused (exit 2) within a second or two, naming
/// `needle`: nothing was allocated or run.
fn refused_fast(dir: &Path, args: &[&str], needle: &str) {
    let t = std::time::Instant::now();
    let o = gelcrawl_in(dir, args);
    let took = t.elapsed().as_secs_f64();
    refused(&o, needle);
    assert!(took < 5.0, "{args:?} took {took:.1} s before refusing");
}

#[test]
fn huge_recordings_grids_and_thread_counts_are_refused_before_starting() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    refused_fast(
        d,
        &[
            "run",
            "--set",
            "output.sample_interval=1e-9 s",
            "--set",
            "schedule.cycles=1",
            "-o",
            "x.mcap",
        ],
        "--max-output",
    );
    assert!(!d.join("x.mcap").exists());
    // the estimate is close: a 1 s interval is about 37 MB here, so 1 MB is refused
    refused_fast(
        d,
        &[
            "run",
            "--set",
            "output.sample_interval=1 s",
            "--max-output",
            "1M",
            "-o",
            "x.mcap",
        ],
        "above the limit of 1.0 MB",
    );
    refused_fast(
        d,
        &[
            "compare",
            "--no-dynamic",
            "--axis",
            "friction.s_over_w=0:0.5:1000000000",
        ],
        "--max-points",
    );
    write(
        d,
        "big.sweep.toml",
        "[[axis]]\nkey = \"friction.s_over_w\"\nstart = 0\nstop = 0.5\ncount = 1000000\n\
         [[axis]]\nkey = \"geometry.confinement\"\nstart = 0.1\nstop = 1\ncount = 1000000\n",
    );
    refused_fast(
        d,
        &["sweep", "--check", "big.sweep.toml"],
        "1000000000000 points",
    );
    write(d, "small.sweep.toml", SMALL_SWEEP);
    refused_fast(
        d,
        &["sweep", "small.sweep.toml", "--jobs", "100000"],
        "--jobs 100000",
    );
    assert!(
        !d.join("small.csv").exists(),
        "a refused sweep writes nothing"
    );
    refused_fast(
        d,
        &["compare", "--no-dynamic", "--jobs", "100000"],
        "--jobs 100000",
    );
    // the flag moves the grid limit both ways
    let grid = [
        "compare",
        "--no-dynamic",
        "--axis",
        "friction.s_over_w=0.2,0.3,0.4,0.5",
    ];
    refused_fast(
        d,
        &[&grid[..], &["--max-points", "3"]].concat(),
        "limit of 3",
    );
    ok(&gelcrawl_in(
        d,
        &[&grid[..], &["--max-points", "4"]].concat(),
    ));
}

// ---- 5. exit codes; closed stdout, full stderr -----------------------------------------------

#[test]
fn compare_with_failed_points_prints_every_row_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &[
            "compare",
            "--json",
            "--axis",
            "numerics.max_steps=5,200000",
            "--csv",
            "c.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("1 of 2 grid points failed: point 0"),
        "{}",
        stderr(&o)
    );
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["points"].as_array().unwrap().len(), 2);
    let csv = String::from_utf8(read(dir.path(), "c.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "header and both rows");
}

#[test]
fn a_closed_stdout_is_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "{} compare --no-dynamic --axis friction.s_over_w=0:0.5:1000 | head -1 >/dev/null; \
             echo \"status ${{PIPESTATUS[0]}}\"",
            bin()
        ))
        .current_dir(dir.path())
        .output()
        .unwrap();
    let out = stdout(&o);
    assert!(out.contains("status 0"), "{out} {}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
}

#[test]
fn a_full_stderr_is_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    if !can_mknod(d) {
        eprintln!("skipped: mknod not permitted here");
        return;
    }
    ok(&sh(d, "mknod -m 666 full c 1 7"));
    write(d, "small.sweep.toml", SMALL_SWEEP);
    for (args, code) in [
        (&["run", "--set", "numerics.max_steps=5"][..], 1),
        (&["compare", "--axis", "numerics.max_steps=5,200000"][..], 1),
        (&["plot", "run", "-o", "figs"][..], 0),
        (&["sweep", "small.sweep.toml"][..], 0),
        (&["run", "-o", "r.mcap"][..], 0),
        (&["check", "--set", "friction.s_over_w=9"][..], 2),
    ] {
        let o = sh(
            d,
            &format!("{} {} 2>full >/dev/null; echo $?", bin(), args.join(" ")),
        );
        assert_eq!(stdout(&o).trim(), code.to_string(), "{args:?}");
    }
}

#[test]
fn slurm_shard_task_with_failed_points_lets_the_merge_run_and_report_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "f.sweep.toml",
        "[[axis]]\nkey = \"numerics.max_steps\"\nvalues = [5, 200000]\n",
    );
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/slurm-sweep.sh");
    let o = Command::new("bash")
        .args([script, "-n", "-b", &bin(), "f.sweep.toml", "2", "."])
        .current_dir(d)
        .output()
        .unwrap();
    ok(&o);
    for k in ["1", "2"] {
        let o = Command::new("bash")
            .arg("slurm/f.shards-of-2.sbatch")
            .env("SLURM_ARRAY_TASK_ID", k)
            .current_dir(d)
            .output()
            .unwrap();
        // shard 1 holds the failing point 0: complete, so the merge may run
        ok(&o);
    }
    let o = Command::new("bash")
        .arg("slurm/f.merge-of-2.sbatch")
        .current_dir(d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("1 of 2 grid points failed: point 0"),
        "{}",
        stderr(&o)
    );
    assert!(d.join("f.csv").is_file());
}

// ---- 6. duplicate and conflicting axes -------------------------------------------------------

#[test]
fn duplicate_and_conflicting_axes_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    refused_fast(
        d,
        &[
            "compare",
            "--axis",
            "friction.s_over_w=0.1,0.3",
            "--axis",
            "friction.s_over_w=0.2,0.5",
        ],
        "given twice",
    );
    refused_fast(
        d,
        &[
            "compare",
            "--no-dynamic",
            "--axis",
            "geometry.confinement=0.3,0.5",
            "--axis",
            "geometry.channel_radius=0.3 cm,0.4 cm",
        ],
        "cannot be combined",
    );
    write(
        d,
        "c.sweep.toml",
        "[[axis]]\nkey = \"geometry.confinement\"\nvalues = [0.3]\n\
         [[axis]]\nkey = \"geometry.channel_radius\"\nvalues = [\"0.3 cm\"]\n",
    );
    refused_fast(
        d,
        &["sweep", "--check", "c.sweep.toml"],
        "cannot be combined",
    );
    write(
        d,
        "d.sweep.toml",
        "[[axis]]\nkey = \"friction.s_over_w\"\nvalues = [0.1]\n\
         [[axis]]\nkey = \"friction.s_over_w\"\nvalues = [0.2]\n",
    );
    refused_fast(d, &["sweep", "--check", "d.sweep.toml"], "two axes");
}

// ---- 8. plot heatmap --value locked ----------------------------------------------------------

#[test]
fn heatmap_of_the_locked_column_reads_true_and_false_as_1_and_0() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // c = 1 at s/w = 0.3 locks, the other three points crawl: both values occur
    write(
        d,
        "l.sweep.toml",
        "[[axis]]\nkey = \"geometry.confinement\"\nvalues = [0.3, 1.0]\n\
         [[axis]]\nkey = \"friction.s_over_w\"\nvalues = [0.3, 0.5]\n",
    );
    ok(&gelcrawl_in(d, &["sweep", "-q", "l.sweep.toml"]));
    let csv = String::from_utf8(read(d, "l.csv")).unwrap();
    assert!(csv.contains(",true,") && csv.contains(",false,"), "{csv}");
    let o = gelcrawl_in(
        d,
        &[
            "plot",
            "heatmap",
            "-q",
            "l.csv",
            "-o",
            "figs",
            "--x",
            "geometry.confinement",
            "--y",
            "friction.s_over_w",
            "--value",
            "locked",
        ],
    );
    ok(&o);
    let data = String::from_utf8(read(d, "figs/heatmap.csv")).unwrap();
    let values: Vec<&str> = data
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap())
        .collect();
    let mut sorted = values.clone();
    sorted.sort();
    assert_eq!(sorted, ["0", "0", "0", "1"], "{data}");
}

// ---- Low ------------------------------------------------------------------------------------

#[test]
fn time_scales_that_saturate_or_collapse_the_log_times_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    refused_fast(
        d,
        &["run", "-q", "--time-scale", "1e-9", "-o", "x.mcap"],
        "too small",
    );
    refused_fast(
        d,
        &["run", "-q", "--time-scale", "1e300", "-o", "x.mcap"],
        "too large",
    );
    assert!(!d.join("x.mcap").exists());
}

#[test]
fn a_shard_that_is_not_a_number_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "small.sweep.toml", SMALL_SWEEP);
    let o = gelcrawl_in(
        d,
        &["sweep", "--check", "small.sweep.toml", "--shard", "a/b"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("whole numbers"), "{}", stderr(&o));
}

#[test]
fn check_of_an_endless_device_is_refused_without_reading_it_all() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    if !can_mknod(d) {
        eprintln!("skipped: mknod not permitted here");
        return;
    }
    ok(&sh(d, "mknod -m 444 zero c 1 5"));
    refused_fast(d, &["check", "zero"], "larger than 16.0 MB");
    write(
        d,
        "z.sweep.toml",
        "base = \"zero\"\n[[axis]]\nkey = \"friction.s_over_w\"\nvalues = [0.3]\n",
    );
    refused_fast(
        d,
        &["sweep", "--check", "z.sweep.toml"],
        "larger than 16.0 MB",
    );
}

/// An MCAP file holding only a metadata record `name` with `pairs`.
fn mcap_with_metadata(path: &Path, name: &str, pairs: &[(&str, &str)]) {
    let f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::Writer::new(f).unwrap();
    w.write_metadata(&mcap::records::Metadata {
        name: name.into(),
        metadata: pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
    })
    .unwrap();
    w.finish().unwrap();
}

#[test]
fn inspect_says_a_foreign_mcap_is_not_a_recording_and_escapes_control_characters() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    mcap_with_metadata(&d.join("foreign.mcap"), "other-tool", &[("version", "1")]);
    let o = gelcrawl_in(d, &["inspect", "foreign.mcap"]);
    refused(&o, "not a gelcrawl recording");
    mcap_with_metadata(
        &d.join("crafted.mcap"),
        "gelcrawl",
        &[
            ("gelcrawl_version", "\u{1b}[2J\u{1b}[31mEVIL"),
            ("resolved_scenario", "[geometry]\n\u{1b}]0;title\u{7}x = 1"),
        ],
    );
    let o = gelcrawl_in(d, &["inspect", "crafted.mcap"]);
    ok(&o);
    let out = stdout(&o);
    assert!(!out.contains('\u{1b}') && !out.contains('\u{7}'), "{out:?}");
    assert!(out.contains("\\u{1b}[31mEVIL"), "{out}");
}

#[test]
fn check_prints_a_huge_time_constant_in_exponent_form() {
    let dir = tempfile::tempdir().unwrap();
    // 1e305 s overflows zeta = tau K_ref: refused, the value in exponent form
    let o = gelcrawl_in(
        dir.path(),
        &["check", "--set", "kinetics.tau_swell=1e305 s"],
    );
    refused(&o, "kinetics.tau_swell = 1e305 s is out of range");
    assert!(stderr(&o).len() < 300, "{}", stderr(&o));
    let o = gelcrawl_in(dir.path(), &["check", "--set", "kinetics.tau_swell=1e10 s"]);
    ok(&o);
    let line = stdout(&o)
        .lines()
        .find(|l| l.starts_with("kinetics"))
        .unwrap()
        .to_string();
    assert!(
        line.contains("tau = 1.000e10 s cold") && line.len() < 200,
        "{line}"
    );
}

#[test]
fn a_nan_cell_does_not_survive_a_resume() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "small.sweep.toml", SMALL_SWEEP);
    ok(&gelcrawl_in(
        d,
        &["sweep", "-q", "small.sweep.toml", "-o", "x.csv"],
    ));
    let text = String::from_utf8(read(d, "x.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "steady_step_m").unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cells: Vec<String> = lines[1].split(',').map(str::to_string).collect();
    cells[col] = "NaN".into();
    lines[1] = cells.join(",");
    write(d, "x.csv", &(lines.join("\n") + "\n"));
    let o = gelcrawl_in(d, &["sweep", "-q", "small.sweep.toml", "-o", "x.csv"]);
    refused(&o, "steady_step_m is NaN");
}

#[test]
fn an_axis_value_with_a_newline_is_refused_before_running() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "n.sweep.toml",
        "[[axis]]\nkey = \"schedule.t_cold\"\nvalues = [\"2 min\", \"3\\nmin\"]\n",
    );
    refused_fast(d, &["sweep", "--check", "n.sweep.toml"], "line break");
}

#[test]
fn a_leftover_temporary_of_a_killed_run_is_mentioned() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, ".x.mcap.Ab12Cd.part", "partial");
    let o = gelcrawl_in(d, &["run", "-q", "-o", "x.mcap"]);
    ok(&o);
    assert!(
        stderr(&o).contains(".x.mcap.Ab12Cd.part is left from an interrupted write"),
        "{}",
        stderr(&o)
    );
}

// ---- follow-up: what the first pass left open -----------------------------------------------

fn json(o: &Output) -> serde_json::Value {
    ok(o);
    serde_json::from_slice(&o.stdout).expect("strict JSON on stdout")
}

/// Recording must not perturb the integration: the samples are interpolated from the solver's
/// dense output and their velocity solves are detached from the integrator's warm start, so
/// `run -o` takes exactly the steps of `run` (before the fix: 5314 against 5319 steps over 30
/// cycles, per-cycle steps up to 2.7e-6 m apart after cycle 12). Bit-identical is the right
/// tolerance: the two paths must execute the same floating-point operations.
#[test]
fn recording_does_not_change_the_answer() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let plain = json(&gelcrawl_in(
        d,
        &["run", "--set", "schedule.cycles=30", "--json"],
    ));
    let recorded = json(&gelcrawl_in(
        d,
        &[
            "run",
            "--set",
            "schedule.cycles=30",
            "-o",
            "x.mcap",
            "--json",
        ],
    ));
    let steps = |v: &serde_json::Value| -> Vec<u64> {
        v["cycles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["step_m"].as_f64().unwrap().to_bits())
            .collect()
    };
    assert_eq!(steps(&plain).len(), 30);
    assert_eq!(steps(&plain), steps(&recorded), "per-cycle steps differ");
    assert_eq!(plain["solver"]["steps"], recorded["solver"]["steps"]);
}

/// A one-cycle run has no steady cycles (cycles 2..n): the steady step and the speed are null
/// with the reason, in JSON and in the text report (before: the transient first cycle's step).
#[test]
fn a_one_cycle_run_has_no_steady_step_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let v = json(&gelcrawl_in(
        d,
        &["run", "-q", "--json", "--set", "schedule.cycles=1"],
    ));
    assert!(v["mean_step_m"].as_f64().unwrap().is_finite());
    assert!(
        v["mean_step_steady_m"].is_null(),
        "{}",
        v["mean_step_steady_m"]
    );
    assert!(v["speed_m_per_s"].is_null());
    assert!(
        v["steady_note"].as_str().unwrap().contains("cycles 2..n"),
        "{}",
        v["steady_note"]
    );
    let o = gelcrawl_in(d, &["run", "-q", "--set", "schedule.cycles=1"]);
    ok(&o);
    assert!(
        stdout(&o).contains("steady step and speed         - (a 1-cycle run has no steady"),
        "{}",
        stdout(&o)
    );
    // two cycles: both present, no note
    let v = json(&gelcrawl_in(
        d,
        &["run", "-q", "--json", "--set", "schedule.cycles=2"],
    ));
    assert!(v["mean_step_steady_m"].as_f64().unwrap().is_finite());
    assert!(v["speed_m_per_s"].as_f64().unwrap().is_finite());
    assert!(v["steady_note"].is_null());
}

/// Peak resident memory of a child in kB, by GNU time; None where it is not installed.
fn peak_rss_kb(dir: &Path, args: &[&str]) -> Option<u64> {
    let time = Path::new("/usr/bin/time");
    if !time.exists() {
        return None;
    }
    let o = Command::new(time)
        .arg("-f")
        .arg("RSS %M")
        .arg(bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .unwrap();
    ok(&o);
    let err = stderr(&o);
    let line = err.lines().rev().find(|l| l.starts_with("RSS "))?;
    line[4..].trim().parse().ok()
}

/// `inspect` and `plot run --mcap` stream the recording: their peak memory grows far less than
/// the file (before: the whole file was read, 373 MB RSS for a 361 MB recording by inspect,
/// 740 MB by plot; after: 19 MB and 83 MB). Here a ~55 MB recording (N = 400, 0.25 s samples)
/// against a 20-times smaller one of the same run: the extra peak memory must stay below a
/// quarter of the extra file size (plot keeps one velocity per node and sample, ~1/8 of it).
#[test]
fn inspect_and_plot_stream_a_large_recording() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let record = |name: &str, interval: &str| {
        ok(&gelcrawl_in(
            d,
            &[
                "run",
                "-q",
                "-o",
                name,
                "--set",
                "numerics.elements=400",
                "--set",
                "schedule.cycles=1",
                "--set",
                &format!("output.sample_interval={interval}"),
            ],
        ));
        std::fs::metadata(d.join(name)).unwrap().len() / 1024
    };
    let big = record("big.mcap", "0.25 s");
    let small = record("small.mcap", "5 s");
    assert!(big > 30_000 && small * 10 < big, "{big} kB, {small} kB");
    let Some(inspect_small) = peak_rss_kb(d, &["inspect", "small.mcap"]) else {
        eprintln!("skipped: /usr/bin/time not installed");
        return;
    };
    let rss = |args: &[&str]| peak_rss_kb(d, args).unwrap();
    let inspect_big = rss(&["inspect", "big.mcap"]);
    let plot_small = rss(&["plot", "run", "--mcap", "small.mcap", "-q", "-o", "s"]);
    let plot_big = rss(&["plot", "run", "--mcap", "big.mcap", "-q", "-o", "b"]);
    for (what, a, b) in [
        ("inspect", inspect_small, inspect_big),
        ("plot run --mcap", plot_small, plot_big),
    ] {
        assert!(
            b.saturating_sub(a) < (big - small) / 4,
            "{what}: peak RSS {a} kB for {small} kB, {b} kB for {big} kB"
        );
    }
}

/// Inputs each in range whose derived quantities overflow are refused by `check` (exit 2, the
/// key named) instead of failing the run at t = 0; an absurd but computable result is a warning.
#[test]
fn derived_quantities_that_overflow_are_refused_and_absurd_ones_warned() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (set, needle) in [
        (
            "geometry.dry_length=1e308",
            "geometry.dry_length = 1e308 m is out of range: it gives the reference length L0 = inf m",
        ),
        (
            "geometry.dry_length=1e10 m",
            "geometry.dry_length = 1e10 m is out of range",
        ),
        (
            "kinetics.tau_swell=1e305 s",
            "kinetics.tau_swell = 1e305 s is out of range: with kinetics.tau_deswell = 120 s",
        ),
    ] {
        refused_fast(d, &["check", "--set", set], needle);
        refused_fast(d, &["run", "-q", "--set", set], needle);
    }
    let o = gelcrawl_in(d, &["check", "--set", "material.shear_modulus=1e-300 Pa"]);
    ok(&o);
    assert!(
        stdout(&o).contains(
            "warning: the free swollen strain eps_S = 1.3169333690965433e7 is beyond any gel"
        ),
        "{}",
        stdout(&o)
    );
    // the default scenario is not warned about
    let o = gelcrawl_in(d, &["check"]);
    ok(&o);
    assert!(!stdout(&o).contains("warning"), "{}", stdout(&o));
}

/// `numerics.max_steps` is a budget per cycle: a 1200-cycle default run (about 222 000 steps,
/// more than the 200 000 of the default) is no longer refused for its length; the budget is
/// still enforced (a budget of 100 steps per cycle fails in the first cycle, naming it, not
/// after spending the 200 steps of both cycles: a stiff run that spends its budget
/// fails in its first cycle, not after cycles × max_steps steps).
#[test]
fn the_step_budget_is_per_cycle() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let v = json(&gelcrawl_in(
        d,
        &["run", "-q", "--json", "--set", "schedule.cycles=1200"],
    ));
    let steps = v["solver"]["steps"].as_u64().unwrap();
    assert!(steps > 200_000, "{steps} steps");
    assert_eq!(v["cycles"].as_array().unwrap().len(), 1200);
    let o = gelcrawl_in(
        d,
        &[
            "run",
            "-q",
            "--set",
            "numerics.max_steps=100",
            "--set",
            "schedule.cycles=2",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "reached the budget of 100 time steps by cycle 1 (numerics.max_steps = 100 per cycle)"
        ),
        "{}",
        stderr(&o)
    );
}

/// N = 100 000 ran ~30 s and then failed; the accepted range now ends at what was measured to
/// run (25 000), so it is refused at once.
#[test]
fn too_many_elements_are_refused_before_running() {
    let dir = tempfile::tempdir().unwrap();
    refused_fast(
        dir.path(),
        &["run", "-q", "--set", "numerics.elements=100000"],
        "numerics.elements = 100000 is out of range: must be a whole number in [4, 25000]",
    );
}

/// A solver failure's hint never suggests the setting in use: for atol = 1e-30 it suggests a
/// larger atol and the other solvers, not the one that failed.
#[test]
fn failure_hints_do_not_suggest_the_current_setting() {
    let dir = tempfile::tempdir().unwrap();
    for (solver, others) in [
        ("bdf", "esdirk34 or tr-bdf2"),
        ("tr-bdf2", "bdf or esdirk34"),
    ] {
        let o = gelcrawl_in(
            dir.path(),
            &[
                "run",
                "-q",
                "--set",
                "numerics.atol=1e-30",
                "--set",
                "schedule.cycles=1",
                "--set",
                &format!("numerics.solver={solver}"),
            ],
        );
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(&format!("the {solver} solver failed")), "{e}");
        assert!(e.contains("a larger numerics.atol (now 1e-30"), "{e}");
        assert!(
            e.contains(&format!("another numerics.solver ({others})")),
            "{e}"
        );
    }
}

/// A time scale printed in an error is in exponent form, not 300 digits.
#[test]
fn a_huge_time_scale_is_printed_in_exponent_form() {
    let dir = tempfile::tempdir().unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &["run", "-q", "--time-scale", "1e300", "-o", "x.mcap"],
    );
    refused(&o, "output.time_scale = 1e300 is too large");
    assert!(stderr(&o).len() < 300, "{}", stderr(&o));
}

/// `plot steps` on a sweep with a third axis refuses to mix its slices (naming the axis) and
/// draws one slice with --where.
#[test]
fn plot_steps_refuses_a_third_axis_and_takes_a_slice() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "three.sweep.toml",
        "name = \"three\"\n[set]\nnumerics.elements = 16\nschedule.cycles = 2\n\
         [[axis]]\nkey = \"geometry.confinement\"\nvalues = [0.5, 0.67]\n\
         [[axis]]\nkey = \"friction.s_over_w\"\nvalues = [0.3, 0.5]\n\
         [[axis]]\nkey = \"schedule.t_cold\"\nvalues = [\"2 min\", \"3 min\"]\n",
    );
    ok(&gelcrawl_in(d, &["sweep", "-q", "three.sweep.toml"]));
    let o = gelcrawl_in(d, &["plot", "steps", "three.csv", "-o", "figs"]);
    refused(&o, "the sweep has another axis (schedule.t_cold)");
    assert!(
        stderr(&o).contains("--where \"schedule.t_cold=2 min\""),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("figs/steps.csv").exists());
    let o = gelcrawl_in(
        d,
        &[
            "plot",
            "steps",
            "three.csv",
            "-o",
            "figs",
            "-q",
            "--where",
            "schedule.t_cold=3 min",
        ],
    );
    ok(&o);
    // one row per (c, s/w) of the slice
    let csv = String::from_utf8(read(d, "figs/steps.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4, "{csv}");
}

/// SIGINT while the recorder samples a single step millions of times (a 1 ns interval, the
/// size limit raised): exit 130 at once, no recording and no temporary file left (before: the
/// signal was ignored until the step's samples were done).
#[test]
fn sigint_inside_the_sampling_loop_stops_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut child = Command::new(bin())
        .args([
            "run",
            "-q",
            "--set",
            "output.sample_interval=1e-9 s",
            "--time-scale",
            "1e-3",
            "--set",
            "schedule.cycles=1",
            "--max-output",
            "100000T",
            "-o",
            "x.mcap",
        ])
        .current_dir(d)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    ok(&sh(d, &format!("kill -INT {}", child.id())));
    let sent = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if sent.elapsed().as_secs() > 10 {
            child.kill().unwrap();
            panic!("SIGINT ignored for 10 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert_eq!(status.code(), Some(130));
    let left: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// A table through --set would replace a whole section silently: refused.
#[test]
fn a_table_through_set_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    refused_fast(
        d,
        &["check", "--set", "geometry={dry_length=\"1 cm\"}"],
        "`geometry` is a section: --set takes one key at a time",
    );
    refused_fast(
        d,
        &["check", "--set", "geometry=1"],
        "`geometry` is a section",
    );
    // a key of the section is still set
    ok(&gelcrawl_in(
        d,
        &["check", "--set", "geometry.dry_length=1 cm"],
    ));
}

/// A point id typed as a float (`0.0` for `0`) in a shard is refused by `merge`, naming it.
#[test]
fn merge_refuses_a_point_id_typed_as_a_float() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "small.sweep.toml", SMALL_SWEEP);
    for k in ["1/2", "2/2"] {
        ok(&gelcrawl_in(
            d,
            &["sweep", "-q", "small.sweep.toml", "--shard", k],
        ));
    }
    let text = String::from_utf8(read(d, "small.shard-1-of-2.csv")).unwrap();
    let edited: Vec<String> = text
        .lines()
        .map(|l| match l.strip_prefix("0,") {
            Some(rest) => format!("0.0,{rest}"),
            None => l.to_string(),
        })
        .collect();
    write(d, "s1.csv", &(edited.join("\n") + "\n"));
    let o = gelcrawl_in(d, &["merge", "out.csv", "s1.csv", "small.shard-2-of-2.csv"]);
    refused(&o, "point \"0.0\" is not a grid index");
    assert!(!d.join("out.csv").exists());
}

/// A device given where a result CSV is read (a shard, a sweep CSV to plot) is read up to a
/// bound, not until memory runs out (before: `merge out.csv /dev/full` was OOM-killed at
/// 23 GB); a full disk on the write-through path reports the OS error.
#[test]
fn devices_as_result_inputs_are_bounded_and_a_full_device_reports_the_os_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    if !can_mknod(d) {
        eprintln!("skipped: mknod not permitted here");
        return;
    }
    ok(&sh(d, "mknod -m 666 full c 1 7 && mknod -m 444 zero c 1 5"));
    write(d, "small.sweep.toml", SMALL_SWEEP);
    ok(&gelcrawl_in(
        d,
        &["sweep", "-q", "small.sweep.toml", "--shard", "1/2"],
    ));
    refused_fast(
        d,
        &["merge", "out.csv", "full", "small.shard-1-of-2.csv"],
        "not a regular file and holds more than 256.0 MB",
    );
    refused_fast(
        d,
        &["plot", "steps", "zero", "-o", "figs"],
        "not a regular file and holds more than 256.0 MB",
    );
    let o = gelcrawl_in(
        d,
        &["run", "-q", "--set", "schedule.cycles=1", "-o", "full"],
    );
    // an I/O failure, not bad input
    io_failure(&o, "No space left on device (os error 28)");
}

/// Exit 1 (an I/O failure) with `needle` in the message.
fn io_failure(o: &Output, needle: &str) {
    assert_eq!(
        o.status.code(),
        Some(1),
        "not an I/O failure: {}",
        stderr(o)
    );
    assert!(
        stderr(o).contains(needle),
        "{needle:?} not in {}",
        stderr(o)
    );
}

/// Unmounts a tmpfs mounted by a test, even when the test fails.
struct Mounted(std::path::PathBuf);

impl Drop for Mounted {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// `plot` on a full disk (a 300 kB tmpfs, mounted where permitted) leaves every old figure file
/// as it was (no new `.svg` beside an old `.png`/`.csv`), no temporary file, and names the OS
/// error.
#[test]
fn plot_on_a_full_disk_leaves_the_old_figures_whole() {
    let dir = tempfile::tempdir().unwrap();
    let small = dir.path().join("small");
    std::fs::create_dir(&small).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=300k", "tmpfs"])
        .arg(&small)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipped: cannot mount a tmpfs here");
        return;
    }
    let _guard = Mounted(small.clone());
    let plot = |cycles: &str| {
        gelcrawl_in(
            &small,
            &[
                "plot",
                "run",
                "-q",
                "--set",
                &format!("schedule.cycles={cycles}"),
                "--set",
                "numerics.elements=16",
            ],
        )
    };
    ok(&plot("1"));
    let snapshot = || -> Vec<(std::ffi::OsString, Vec<u8>)> {
        let mut v: Vec<_> = std::fs::read_dir(&small)
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                (e.file_name(), std::fs::read(e.path()).unwrap())
            })
            .collect();
        v.sort();
        v
    };
    let before = snapshot();
    assert_eq!(before.len(), 6, "two figures of svg, png, csv");
    // two cycles need more room than the 300 kB holds beside the old files
    let o = plot("2");
    io_failure(&o, "No space left on device (os error 28)");
    assert!(snapshot() == before, "the old figure files changed");
}

/// `c = -0` is the valid c = 0 and prints as 0.0000, never -0.0000.
#[test]
fn a_negative_zero_confinement_prints_as_zero() {
    let dir = tempfile::tempdir().unwrap();
    let o = gelcrawl_in(dir.path(), &["check", "--set", "geometry.confinement=-0"]);
    ok(&o);
    let out = stdout(&o);
    assert!(out.contains("c = R_0/R - 1 = 0.0000"), "{out}");
    assert!(!out.contains("-0.0"), "{out}");
}
