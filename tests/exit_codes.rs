//! The exit-code table of the README ("Exit status"), each code through a real command in a
//! temporary directory: 0 success, 1 a simulation failure (a run's and a comparison's points:
//! `gelcrawl::Error::Simulation`) and an I/O failure (a full stdout and a full disk:
//! `Error::Io`), 2 bad input (a scenario, a sweep file: `Error::Input`) and a refused output,
//! 130 interrupted (SIGINT and SIGTERM: `Error::Interrupted`), and a closed stdout.

mod common;
use common::*;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The exit code and stderr of `args`.
fn code(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let o = gelcrawl_in(dir, args);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn every_exit_code_of_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 0: success
    assert_eq!(code(d, &["check"]).0, Some(0));
    // 1: a simulation failed (the step budget of a cycle)
    let (c, e) = code(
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
    assert_eq!(c, Some(1), "{e}");
    assert!(e.contains("reached the budget"), "{e}");
    // 1: a library driver's simulations failed (Error::Simulation: the comparison's point)
    let (c, e) = code(
        d,
        &[
            "compare",
            "--axis",
            "geometry.confinement=0.67",
            "--set",
            "numerics.max_steps=100",
            "--set",
            "schedule.cycles=2",
        ],
    );
    assert_eq!(c, Some(1), "{e}");
    assert!(e.contains("1 of 1 grid points failed"), "{e}");
    // 1: an I/O failure writing an output (a full stdout)
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!("{} scenario > /dev/full", bin()))
        .current_dir(d)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("No space left on device (os error 28)"), "{e}");
    // 1: an output file on a full disk (written through the device; once exit 2, CHANGELOG.md)
    let (c, e) = code(d, &["compare", "--no-dynamic", "--csv", "/dev/full"]);
    assert_eq!(c, Some(1), "{e}");
    assert!(e.contains("No space left on device (os error 28)"), "{e}");
    // 2: bad input, one line naming the key
    let (c, e) = code(d, &["check", "--set", "friction.s_over_w=2"]);
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("friction.s_over_w"), "{e}");
    // 2: bad input to a library driver (Error::Input): a sweep file that does not exist, one
    // that is not TOML
    let (c, e) = code(d, &["sweep", "none.toml"]);
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("cannot read sweep file none.toml"), "{e}");
    std::fs::write(d.join("bad.sweep.toml"), "[[axis]\n").unwrap();
    let (c, e) = code(d, &["sweep", "bad.sweep.toml"]);
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("in sweep file bad.sweep.toml"), "{e}");
    // 2: a refused output (the scenario file itself)
    std::fs::write(d.join("s.toml"), "name = \"s\"\n").unwrap();
    let (c, e) = code(d, &["run", "-q", "s.toml", "-o", "s.toml"]);
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("refusing to write over an input"), "{e}");
    // 2: a limit
    let (c, e) = code(d, &["run", "-q", "-o", "r.mcap", "--max-output", "1k"]);
    assert_eq!(c, Some(2), "{e}");
    assert!(e.contains("above the limit"), "{e}");
    // 130: interrupted, by SIGINT and by SIGTERM, within 2 s, for every long command
    let calibration = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper-calibration.fit.toml"
    );
    let long: [&[&str]; 4] = [
        &["run", "-q", "--set", "schedule.cycles=10000"],
        &[
            "compare",
            "--axis",
            "geometry.confinement=0.5,0.67",
            "--set",
            "schedule.cycles=10000",
        ],
        &[
            "optimize",
            "--vary",
            "geometry.confinement=0.5:0.7",
            "--set",
            "schedule.cycles=10000",
        ],
        &["fit", calibration, "--set", "schedule.cycles=10000"],
    ];
    for (signal, args) in ["INT", "TERM"]
        .into_iter()
        .flat_map(|s| long.iter().map(move |a| (s, *a)))
    {
        let mut child = Command::new(bin())
            .args(args)
            .current_dir(d)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(500));
        let kill = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let sent = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if sent.elapsed() > Duration::from_secs(2) {
                child.kill().unwrap();
                let _ = child.wait();
                panic!("SIG{signal} did not stop {args:?} within 2 s");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        assert_eq!(status.code(), Some(130), "SIG{signal} {args:?}");
    }
    // a closed stdout (`| head`) is not an error: the status is the command's own
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "{} compare --no-dynamic --axis friction.s_over_w=0:0.5:1000 | head -1 >/dev/null; \
             echo \"status ${{PIPESTATUS[0]}}\"",
            bin()
        ))
        .current_dir(d)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("status 0"), "{out}");
}
