//! The recording through the CLI: `run -o` then `inspect` gives back the steps `run` printed,
//! bad paths are clear errors, and SIGINT/SIGTERM mid-run leave no file under the requested
//! name and keep an existing one.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_gelcrawl");

fn gelcrawl(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("gelcrawl runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The step column of the first table whose header starts with "cycle".
fn steps(report: &str) -> Vec<String> {
    report
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("cycle "))
        .skip(1)
        .take_while(|l| !l.trim().is_empty() && !l.starts_with("mean"))
        .map(|l| l.split_whitespace().nth(1).unwrap().to_string())
        .collect()
}

#[test]
fn run_then_inspect_gives_the_printed_steps() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let p = path.to_str().unwrap();
    let run = gelcrawl(&["run", "-o", p, "--time-scale", "120"]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let stderr = text(&run.stderr);
    assert!(
        stderr.contains("wrote") && stderr.contains("777 /crawler/state"),
        "{stderr}"
    );
    let inspect = gelcrawl(&["inspect", p]);
    assert!(inspect.status.success(), "{}", text(&inspect.stderr));
    let out = text(&inspect.stdout);
    let printed = steps(&text(&run.stdout));
    assert_eq!(printed.len(), 8, "{}", text(&run.stdout));
    assert_eq!(steps(&out), printed, "{out}");
    for part in [
        "/crawler/state",
        "/crawler/profile",
        "/crawler/scene",
        "/crawler/log",
        "32.00 s of playback",
        "time scale 120",
        "--time-scale 120",
        "paper-c0.67-sw0.5.toml",
        "[output]",
    ] {
        assert!(out.contains(part), "inspect output lacks {part:?}:\n{out}");
    }
}

/// The attachment is the scenario as run: with `--set` overrides and `--time-scale` applied, it
/// runs again to the same result, and the recording's chunks all have message indexes.
#[test]
fn the_attachment_is_the_scenario_as_run() {
    use gelcrawl::record::read::{ReadOptions, read_file};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("locked.mcap");
    let p = path.to_str().unwrap();
    let args = [
        "--set",
        "friction.s_over_w=0.3",
        "--set",
        "schedule.cycles=2",
    ];
    let run = gelcrawl(&[&["run", "-q", "-o", p, "--time-scale", "30"][..], &args].concat());
    assert!(run.status.success(), "{}", text(&run.stderr));
    let rec = read_file(&path, ReadOptions::default()).unwrap();
    assert_eq!(rec.attachments.len(), 1);
    let a = &rec.attachments[0];
    assert_eq!(a.name, "paper-c0.67-sw0.5.toml");
    let stored = String::from_utf8(a.data.clone()).unwrap();
    assert_eq!(Some(&stored), rec.metadata.get("resolved_scenario"));
    use gelcrawl::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML};
    let overrides: Vec<String> = args
        .iter()
        .skip(1)
        .step_by(2)
        .map(|a| a.to_string())
        .collect();
    let mut want =
        gelcrawl::scenario::load_scenario(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME, &overrides)
            .unwrap();
    want.output.time_scale = 30.0;
    let s = gelcrawl::scenario::parse_scenario_str(&stored, "attachment").unwrap();
    assert_eq!(
        s, want,
        "the attachment is the scenario with the overrides applied"
    );
    assert_ne!(stored, DEFAULT_SCENARIO_TOML);
    // the attachment run again gives the same steps
    let file = dir.path().join("as-run.toml");
    std::fs::write(&file, &stored).unwrap();
    let again = gelcrawl(&["run", file.to_str().unwrap()]);
    assert!(again.status.success(), "{}", text(&again.stderr));
    assert_eq!(steps(&text(&again.stdout)), steps(&text(&run.stdout)));
    assert!(rec.chunks.iter().all(|c| c.indexed_messages > 0));
}

#[test]
fn bad_paths_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("no-such-dir").join("run.mcap");
    let out = gelcrawl(&["run", "-q", "-o", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains(&bad.display().to_string()), "{err}");
    let out = gelcrawl(&["inspect", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("run.mcap"));
    let out = gelcrawl(&["run", "-q", "-o", "x.mcap", "--time-scale", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--time-scale"));
}

fn has_part_file(dir: &Path) -> bool {
    std::fs::read_dir(dir)
        .unwrap()
        .any(|e| e.unwrap().file_name().to_string_lossy().ends_with(".part"))
}

/// Starts a long recording, waits until it is writing, sends `signal`, and returns its output.
fn interrupted(signal: &str, dir: &Path, path: &Path) -> Output {
    let child = Command::new(BIN)
        .args([
            "run",
            "-q",
            "--set",
            "schedule.cycles=400",
            "-o",
            path.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !has_part_file(dir) {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the run never started writing"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    let status = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    child.wait_with_output().unwrap()
}

#[test]
fn sigint_and_sigterm_leave_no_file_and_keep_an_existing_one() {
    for signal in ["-INT", "-TERM"] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.mcap");
        let out = interrupted(signal, dir.path(), &path);
        assert!(!out.status.success(), "{signal}");
        assert_eq!(
            out.status.code(),
            Some(130),
            "{signal}: {}",
            text(&out.stderr)
        );
        let err = text(&out.stderr);
        assert!(
            err.contains("interrupted") && err.contains("not written"),
            "{err}"
        );
        assert!(!path.exists(), "{signal}: a file was left under the name");
        assert!(
            !has_part_file(dir.path()),
            "{signal}: the temporary was left"
        );

        std::fs::write(&path, b"earlier recording").unwrap();
        let out = interrupted(signal, dir.path(), &path);
        assert_eq!(out.status.code(), Some(130));
        assert!(
            text(&out.stderr).contains("unchanged"),
            "{}",
            text(&out.stderr)
        );
        assert_eq!(std::fs::read(&path).unwrap(), b"earlier recording");
        assert!(!has_part_file(dir.path()));
    }
}
