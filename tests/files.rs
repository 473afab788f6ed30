//! Issue 22, "Data loss and resource exhaustion": no command overwrites one of its inputs or a
//! file it did not write, `--vtk` is bounded like `-o`, a FIFO never blocks the signal path,
//! and a full disk is an I/O failure (exit 1) with the OS error everywhere. Each test runs the
//! issue's reproduction as a command in a temporary directory (as tests/reliability.rs does).

mod common;
use common::*;

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Exit 2 with `needle` in the one-line message.
fn refused(o: &Output, needle: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "not refused: {e}");
    assert!(e.contains(needle), "{needle:?} not in: {e}");
}

/// Exit 1 with the OS error of a full disk.
fn disk_full(o: &Output, what: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{what}: {e}");
    assert!(
        e.contains("No space left on device (os error 28)"),
        "{what}: {e}"
    );
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A two-point sweep of a small, quick scenario.
const SMALL_SWEEP: &str = "name = \"small\"\n[set]\n\"numerics.elements\" = 16\n\
    \"schedule.cycles\" = 2\n[[axis]]\nkey = \"friction.s_over_w\"\nvalues = [0.3, 0.5]\n";

/// A calibration of mu_inf against a trajectory (`track.csv`) from a base scenario (`base.toml`),
/// one iteration of few elements, quick to run.
const CALIBRATION: &str = "base = \"base.toml\"\n[set]\n\"numerics.elements\" = 16\n\
    \"schedule.cycles\" = 2\n[[parameter]]\nkey = \"friction.mu_inf\"\nstart = 0.9\nmin = 0.8\n\
    max = 1.2\n[fit]\nmax_iterations = 1\n[[observation]]\nname = \"track\"\n\
    trajectory = \"track.csv\"\n";
const TRACK: &str = "t_min,centre_cm,sigma_centre_cm\n1,0.01,0.01\n2,0.02,0.01\n";
const BASE: &str = "name = \"base\"\n";

// ---- every input of every command is refused as an output --------------------------------

/// `fit -o` over its trajectory CSV or its base scenario was written and exited 0 (only the
/// calibration file was protected); `--plot` over them too. Now exit 2, the input unchanged.
#[test]
fn fit_refuses_to_write_over_its_trajectory_and_base_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "c.fit.toml", CALIBRATION);
    write(d, "track.csv", TRACK);
    write(d, "base.toml", BASE);
    for input in ["track.csv", "base.toml", "./c.fit.toml"] {
        let o = gelcrawl_in(d, &["fit", "c.fit.toml", "-o", input]);
        refused(&o, "refusing to write over an input");
    }
    assert_eq!(std::fs::read_to_string(d.join("track.csv")).unwrap(), TRACK);
    assert_eq!(std::fs::read_to_string(d.join("base.toml")).unwrap(), BASE);
    assert_eq!(
        std::fs::read_to_string(d.join("c.fit.toml")).unwrap(),
        CALIBRATION
    );
    // through a symlink to the trajectory
    std::os::unix::fs::symlink("track.csv", d.join("l.toml")).unwrap();
    let o = gelcrawl_in(d, &["fit", "c.fit.toml", "-o", "l.toml"]);
    refused(&o, "the trajectory file");
    assert_eq!(std::fs::read_to_string(d.join("track.csv")).unwrap(), TRACK);
}

// ---- a foreign file at a sweep's or merge's output is never taken for a cut-off row ---------

/// `printf 'my notes, no newline' > out.csv; gelcrawl sweep s.sweep.toml -o out.csv` exited 0
/// and the notes were gone (the line was dropped as "a row cut off mid-write"); merge the same.
#[test]
fn a_newline_less_foreign_file_is_not_a_sweep_csv() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "s.sweep.toml", SMALL_SWEEP);
    let notes = "my notes, no newline";
    write(d, "out.csv", notes);
    let o = gelcrawl_in(d, &["sweep", "-q", "s.sweep.toml", "-o", "out.csv"]);
    refused(&o, "not a gelcrawl sweep CSV");
    let o = gelcrawl_in(d, &["sweep", "--check", "s.sweep.toml", "-o", "out.csv"]);
    refused(&o, "not a gelcrawl sweep CSV");
    // minified JSON, one line
    write(d, "m.json.csv", "{\"a\":1}");
    let o = gelcrawl_in(d, &["sweep", "-q", "s.sweep.toml", "-o", "m.json.csv"]);
    refused(&o, "not a gelcrawl sweep CSV");
    assert_eq!(
        std::fs::read_to_string(d.join("m.json.csv")).unwrap(),
        "{\"a\":1}"
    );
    // a real shard to merge, then merge over the notes
    ok(&gelcrawl_in(
        d,
        &["sweep", "-q", "s.sweep.toml", "-o", "all.csv"],
    ));
    let o = gelcrawl_in(d, &["merge", "out.csv", "all.csv"]);
    refused(&o, "not a gelcrawl sweep CSV");
    assert_eq!(std::fs::read_to_string(d.join("out.csv")).unwrap(), notes);
    // a sweep CSV whose last row was cut off by a kill is still repaired and resumed
    let full = std::fs::read_to_string(d.join("all.csv")).unwrap();
    let cut = &full[..full.len() - 10];
    write(d, "all.csv", cut);
    let o = gelcrawl_in(d, &["sweep", "-q", "s.sweep.toml", "-o", "all.csv"]);
    ok(&o);
    assert_eq!(std::fs::read_to_string(d.join("all.csv")).unwrap(), full);
}

/// `sweep -o x.json` is refused (its summary would be x.json too) and left `x.json.lock`
/// behind; a refused sweep now leaves no lock file.
#[test]
fn a_refused_sweep_leaves_no_lock_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "s.sweep.toml", SMALL_SWEEP);
    let o = gelcrawl_in(d, &["sweep", "-q", "s.sweep.toml", "-o", "x.json"]);
    refused(&o, "would also be its JSON summary");
    write(d, "notes.csv", "a,b\n1,2\n");
    let o = gelcrawl_in(d, &["sweep", "-q", "s.sweep.toml", "-o", "notes.csv"]);
    refused(&o, "not a gelcrawl sweep CSV");
    assert_eq!(names(d), ["notes.csv", "s.sweep.toml"]);
}

// ---- --vtk: never deletes a file it did not write, bounded like -o --------------------------

/// `run --vtk DIR -o DIR/run.mcap` deleted its own recording (the old DIR, into which the
/// recording had been renamed, was removed whole). Now refused before running; a scenario
/// file inside DIR too.
#[test]
fn run_refuses_an_output_or_input_inside_the_vtk_directory() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let small = ["--set", "numerics.elements=8", "--set", "schedule.cycles=1"];
    let mut args = vec!["run", "-q", "--vtk", "series"];
    args.extend(small);
    ok(&gelcrawl_in(d, &args));
    let before = names(&d.join("series"));
    for o in ["series/run.mcap", "./series/../series/run.mcap"] {
        let mut a = args.clone();
        a.extend(["-o", o]);
        refused(&gelcrawl_in(d, &a), "is inside the --vtk directory");
    }
    // a directory not yet there
    let mut a = vec!["run", "-q", "--vtk", "new", "-o", "new/run.mcap"];
    a.extend(small);
    refused(&gelcrawl_in(d, &a), "is inside the --vtk directory");
    assert_eq!(names(&d.join("series")), before);
    assert!(!d.join("new").exists());
}

/// `--vtk` had no size estimate or limit: `output.sample_interval = 1e-6 s` wrote until the
/// disk filled. Now refused before running, as `-o` is, and `--max-output` raises the limit.
#[test]
fn a_huge_vtk_series_is_refused_before_running() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // (killed after 10 s: before the limit this ran until the disk filled)
    let mut child = Command::new(bin())
        .args([
            "run",
            "-q",
            "--vtk",
            "series",
            "--set",
            "output.sample_interval=1e-6 s",
        ])
        .current_dir(d)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(10) {
            child.kill().unwrap();
            let _ = child.wait();
            panic!("not refused: still writing the series after 10 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    refused(&o, "the --vtk series would be about");
    assert!(stderr(&o).contains("--max-output"), "{}", stderr(&o));
    assert!(names(d).is_empty(), "{:?}", names(d));
    // a limit below one short series refuses it too
    let o = gelcrawl_in(
        d,
        &[
            "run",
            "-q",
            "--vtk",
            "series",
            "--set",
            "schedule.cycles=1",
            "--max-output",
            "10k",
        ],
    );
    refused(&o, "above the limit of 10.0 kB");
}

/// A SIGKILLed `--vtk` run leaves its `.DIR.XXXX.part` directory; the next run names it (as
/// `run -o` names a stale `.NAME.XXXX.part`), and leaves it alone.
#[test]
fn a_leftover_vtk_directory_of_a_killed_run_is_mentioned() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join(".series.AbC123.part")).unwrap();
    write(d, ".series.AbC123.part/gel_000000.vtu", "x");
    let o = gelcrawl_in(
        d,
        &[
            "run",
            "-q",
            "--vtk",
            "series",
            "--set",
            "numerics.elements=8",
            "--set",
            "schedule.cycles=1",
        ],
    );
    ok(&o);
    let e = stderr(&o);
    assert!(
        e.contains(".series.AbC123.part is left from an interrupted write of series"),
        "{e}"
    );
    assert!(d.join(".series.AbC123.part/gel_000000.vtu").exists());
}

// ---- FIFOs never block the signal path ------------------------------------------------------

/// Sends `signal` to `child` and returns its exit code, panicking if it is still running 2 s
/// later (then it is killed, so a regression cannot hang the tests).
fn exit_code_after(child: &mut Child, signal: &str) -> Option<i32> {
    let o = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .output()
        .unwrap();
    assert!(o.status.success());
    let sent = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s.code();
        }
        if sent.elapsed() > Duration::from_secs(2) {
            child.kill().unwrap();
            let _ = child.wait();
            panic!("SIG{signal} did not end the process within 2 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn spawn_in(dir: &Path, args: &[&str]) -> Child {
    Command::new(bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Waits until `child` has run for `t` and checks it is still running (blocked on the FIFO).
fn still_running_after(child: &mut Child, t: Duration) {
    std::thread::sleep(t);
    if let Some(s) = child.try_wait().unwrap() {
        panic!("exited before the signal: {s}");
    }
}

/// `sweep -o FIFO` blocked forever opening it, SIGINT and SIGTERM ignored. A sweep CSV must be
/// resumable: a FIFO is refused at once. A FIFO sweep file without a writer and `run -o FIFO`
/// without a reader wait, but SIGINT and SIGTERM end them with exit 130 within 2 s.
#[test]
fn fifos_never_block_the_signal_path() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(&sh(d, "mkfifo out.csv in.sweep.toml rec.mcap"));
    write(d, "s.sweep.toml", SMALL_SWEEP);
    let mut child = spawn_in(d, &["sweep", "-q", "s.sweep.toml", "-o", "out.csv"]);
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(10) {
            child.kill().unwrap();
            let _ = child.wait();
            panic!("sweep -o FIFO blocked");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(status.code(), Some(2));
    let o = gelcrawl_in(d, &["sweep", "-q", "s.sweep.toml", "-o", "out.csv"]);
    refused(&o, "is a FIFO");
    for signal in ["INT", "TERM"] {
        let mut child = spawn_in(d, &["sweep", "-q", "in.sweep.toml", "-o", "x.csv"]);
        still_running_after(&mut child, Duration::from_millis(700));
        assert_eq!(exit_code_after(&mut child, signal), Some(130), "sweep FIFO");
        let mut child = spawn_in(
            d,
            &[
                "run",
                "-q",
                "--set",
                "numerics.elements=8",
                "--set",
                "schedule.cycles=1",
                "-o",
                "rec.mcap",
            ],
        );
        // the run itself takes well under a second; then it waits for a reader
        still_running_after(&mut child, Duration::from_millis(2500));
        assert_eq!(
            exit_code_after(&mut child, signal),
            Some(130),
            "run -o FIFO"
        );
    }
    // nothing left beside the FIFOs
    assert_eq!(
        names(d),
        ["in.sweep.toml", "out.csv", "rec.mcap", "s.sweep.toml"]
    );
}

// ---- a full disk is an I/O failure: exit 1 with the OS error --------------------------------

/// Whether this process may make device nodes (root in most CI containers).
fn can_mknod(dir: &Path) -> bool {
    sh(dir, "mknod -m 666 probe c 1 7 && rm probe")
        .status
        .success()
}

/// A full disk exited 2 on some paths (run -o, compare --csv, merge, plot) and 1 on others.
/// Through the write-through path of a device: /dev/full (made with mknod in the temporary
/// directory) for every output kind, and a full stdout.
#[test]
fn a_full_device_is_an_io_failure_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    if !can_mknod(d) {
        eprintln!("skipped: mknod not permitted here");
        return;
    }
    ok(&sh(
        d,
        "mknod -m 666 full c 1 7 && mkdir figs && mknod -m 666 figs/trajectory.svg c 1 7",
    ));
    write(d, "s.sweep.toml", SMALL_SWEEP);
    write(d, "c.fit.toml", CALIBRATION);
    write(d, "track.csv", TRACK);
    write(d, "base.toml", BASE);
    ok(&gelcrawl_in(
        d,
        &["sweep", "-q", "s.sweep.toml", "-o", "all.csv"],
    ));
    let small = "numerics.elements=8";
    let cases: Vec<(&str, Vec<&str>)> = vec![
        (
            "run -o",
            vec![
                "run",
                "-q",
                "--set",
                small,
                "--set",
                "schedule.cycles=1",
                "-o",
                "full",
            ],
        ),
        (
            "compare --csv",
            vec!["compare", "--no-dynamic", "--csv", "full"],
        ),
        // (a sweep CSV on a device is read back to resume: /dev/full reads as endless zeros and
        // is refused as input; the tmpfs test below covers the sweep)
        ("merge", vec!["merge", "full", "all.csv"]),
        (
            "plot",
            vec![
                "plot",
                "run",
                "-q",
                "--set",
                small,
                "--set",
                "schedule.cycles=1",
                "-o",
                "figs",
            ],
        ),
        ("fit -o", vec!["fit", "c.fit.toml", "-o", "full"]),
    ];
    for (what, args) in cases {
        disk_full(&gelcrawl_in(d, &args), what);
    }
    for args in [&["scenario"][..], &["check"][..]] {
        let o = sh(d, &format!("{} {} > full", bin(), args.join(" ")));
        disk_full(&o, args[0]);
    }
}

/// Unmounts a tmpfs mounted by a test, even when the test fails.
struct Mounted(std::path::PathBuf);

impl Drop for Mounted {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// The regular-file paths on a full disk (a 64 kB tmpfs, filled first; mounted where
/// permitted): every command exits 1 with the OS error and leaves no temporary file.
#[test]
fn a_full_disk_is_an_io_failure_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let small = d.join("small");
    std::fs::create_dir(&small).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&small)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipped: cannot mount a tmpfs here (needs root)");
        return;
    }
    let _guard = Mounted(small.clone());
    write(d, "s.sweep.toml", SMALL_SWEEP);
    write(d, "c.fit.toml", CALIBRATION);
    write(d, "track.csv", TRACK);
    write(d, "base.toml", BASE);
    ok(&gelcrawl_in(
        d,
        &["sweep", "-q", "s.sweep.toml", "-o", "all.csv"],
    ));
    // fill the disk (dd stops at the full disk)
    let _ = sh(
        &small,
        "dd if=/dev/zero of=fill bs=1k count=128 2>/dev/null",
    );
    let s = "numerics.elements=8";
    let one = "schedule.cycles=1";
    let cases: Vec<(&str, Vec<&str>)> = vec![
        (
            "run -o",
            vec!["run", "-q", "--set", s, "--set", one, "-o", "small/r.mcap"],
        ),
        (
            "run --vtk",
            vec![
                "run",
                "-q",
                "--set",
                s,
                "--set",
                one,
                "--vtk",
                "small/series",
            ],
        ),
        (
            "sweep",
            vec!["sweep", "-q", "s.sweep.toml", "-o", "small/s.csv"],
        ),
        ("merge", vec!["merge", "small/m.csv", "all.csv"]),
        (
            "plot",
            vec!["plot", "run", "-q", "--set", s, "--set", one, "-o", "small"],
        ),
        (
            "compare --csv",
            vec!["compare", "--no-dynamic", "--csv", "small/c.csv"],
        ),
        ("fit -o", vec!["fit", "c.fit.toml", "-o", "small/f.toml"]),
    ];
    for (what, args) in cases {
        disk_full(&gelcrawl_in(d, &args), what);
        // nothing left but the filler (a sweep's lock file is documented to stay)
        let left: Vec<String> = names(&small)
            .into_iter()
            .filter(|n| n != "fill" && n != "s.csv.lock")
            .collect();
        assert!(left.is_empty(), "{what} left {left:?}");
    }
}
