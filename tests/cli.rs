//! The command line: outputs, and one clear message with exit code 2 for every class of bad
//! input; exit code 1 for a solver failure and for a recording that cannot be written mid-run,
//! 130 for an interrupted run (README "Exit status"; tests/exit_codes.rs runs the whole table).

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use std::io::Write;
use std::process::{Command, Output};

fn gelcrawl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gelcrawl"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A scenario file with `text` (the default file with one line replaced or appended).
fn file_with(text: &str) -> tempfile::NamedTempFile {
    let mut f = tempfile::Builder::new().suffix(".toml").tempfile().unwrap();
    f.write_all(text.as_bytes()).unwrap();
    f
}

fn default_with(section: &str, line: &str) -> String {
    // replace the key's line if the default file has it, else add it to the section
    let key = line.split('=').next().unwrap().trim();
    let base = gelcrawl::scenario::DEFAULT_SCENARIO_TOML;
    let mut replaced = false;
    let lines: Vec<String> = base
        .lines()
        .map(|l| {
            if !replaced && l.split('=').next().map(str::trim) == Some(key) {
                replaced = true;
                line.to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    if replaced {
        lines.join("\n")
    } else {
        base.replace(&format!("[{section}]\n"), &format!("[{section}]\n{line}\n"))
    }
}

/// Runs `check` on a bad file and asserts exit code 2 and that the message names every needle.
fn assert_rejected(text: &str, needles: &[&str]) {
    let f = file_with(text);
    let o = gelcrawl(&["check", f.path().to_str().unwrap()]);
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "exit code for {needles:?}: {msg}");
    for n in needles {
        assert!(msg.contains(n), "message {msg:?} should contain {n:?}");
    }
    assert!(
        !msg.contains("panicked") && !msg.to_lowercase().contains("nan"),
        "{msg}"
    );
    assert_eq!(msg.trim().lines().count(), 1, "one clear line: {msg}");
}

#[test]
fn run_json_has_the_documented_keys() {
    let o = gelcrawl(&[
        "run",
        "--json",
        "--set",
        "schedule.cycles=2",
        "--set",
        "numerics.elements=30",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("stdout is one JSON document");
    for k in [
        "mean_step_m",
        "mean_step_steady_m",
        "speed_m_per_s",
        "cycles",
        "derived",
        "solver",
        "locked",
        "locking",
    ] {
        assert!(v.get(k).is_some(), "missing key {k}");
    }
    let c = &v["cycles"][0];
    for k in [
        "index",
        "step_m",
        "centre_m",
        "length_m",
        "alpha_swell",
        "alpha_deswell",
        "eps_max",
        "eps_ap",
    ] {
        assert!(c.get(k).is_some(), "missing cycle key {k}");
    }
    for k in [
        "phi0",
        "phi_c",
        "reference_length_m",
        "channel_radius_m",
        "mu_plus",
        "mu_minus",
        "phi_swollen",
        "eps_swollen",
    ] {
        assert!(v["derived"].get(k).is_some(), "missing derived key {k}");
    }
    for k in ["steps", "rhs_evals", "jacobian_evals", "wall_time_s"] {
        assert!(v["solver"].get(k).is_some(), "missing solver key {k}");
    }
    assert_eq!(v["cycles"].as_array().unwrap().len(), 2);
    // the step printed is the centre displacement the cycles record
    let steps: f64 = v["cycles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["step_m"].as_f64().unwrap())
        .sum();
    let centre = v["cycles"][1]["centre_m"].as_f64().unwrap();
    let l0 = v["derived"]["reference_length_m"].as_f64().unwrap();
    assert!(
        (centre - l0 / 2.0 - steps).abs() < 1e-12,
        "centre {centre} vs start {} + steps {steps}",
        l0 / 2.0
    );
}

#[test]
fn run_table_and_check_print_readable_units() {
    let o = gelcrawl(&[
        "run",
        "--set",
        "schedule.cycles=2",
        "--set",
        "numerics.elements=30",
    ]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("step [cm]") && out.contains("cm/min") && out.contains("friction locking")
    );
    let o = gelcrawl(&["check"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    for k in ["phi0", "phi_c", "L0", "mu+", "phi_S", "eps_S", "zeta"] {
        assert!(out.contains(k), "check output lacks {k}: {out}");
    }
}

#[test]
fn locked_scenario_is_reported() {
    let o = gelcrawl(&[
        "run",
        "--set",
        "friction.s_over_w=0.2",
        "--set",
        "schedule.cycles=3",
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("FRICTION-LOCKED"));
}

#[test]
fn c1_scenario_warns_and_runs_checks() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper-c1-sw0.5.toml");
    let o = gelcrawl(&["check", path]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("phi_c"));
    assert!(String::from_utf8_lossy(&o.stdout).contains("warning"));
}

#[test]
fn missing_file() {
    let o = gelcrawl(&["check", "/nonexistent/crawler.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/crawler.toml"));
}

#[test]
fn toml_syntax_error_gives_line_and_column() {
    assert_rejected("[geometry]\ndry_radius = 0.28 cm\n", &[":2:"]);
}

#[test]
fn wrong_type() {
    assert_rejected(
        &default_with("schedule", "cycles = \"many\""),
        &["cycles", "many"],
    );
}

#[test]
fn unknown_key_lists_valid_keys() {
    assert_rejected(
        &default_with("friction", "mu_pluss = 0.2"),
        &["mu_pluss", "mu_plus", "v_eps"],
    );
}

#[test]
fn unknown_unit() {
    assert_rejected(
        &default_with("kinetics", "thermal_lag = \"3 fortnights\""),
        &["kinetics.thermal_lag", "fortnights", "min"],
    );
}

#[test]
fn negative_length() {
    assert_rejected(
        &gelcrawl::scenario::DEFAULT_SCENARIO_TOML
            .replace("dry_length = \"0.8 cm\"", "dry_length = \"-0.8 cm\""),
        &["geometry.dry_length", "-0.008"],
    );
}

#[test]
fn negative_confinement() {
    let text = gelcrawl::scenario::DEFAULT_SCENARIO_TOML
        .replace("channel_radius = \"0.3 cm\"", "confinement = -0.1");
    assert_rejected(&text, &["geometry.confinement", "-0.1"]);
}

#[test]
fn dry_radius_not_below_reference_radius() {
    let text = gelcrawl::scenario::DEFAULT_SCENARIO_TOML
        .replace("dry_radius = \"0.28 cm\"", "dry_radius = \"0.6 cm\"");
    assert_rejected(&text, &["geometry.dry_radius", "reference_radius"]);
}

#[test]
fn non_positive_forward_friction() {
    assert_rejected(
        &gelcrawl::scenario::DEFAULT_SCENARIO_TOML.replace("s_over_w = 0.5", "s_over_w = 0.9"),
        &["friction.s_over_w", "0.9", "mu_plus"],
    );
}

#[test]
fn chi_out_of_range() {
    assert_rejected(
        &gelcrawl::scenario::DEFAULT_SCENARIO_TOML.replace("chi_cold = 0.243", "chi_cold = 7"),
        &["material.chi_cold", "7"],
    );
}

#[test]
fn zero_cycles_and_too_few_elements() {
    let o = gelcrawl(&["check", "--set", "schedule.cycles=0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("schedule.cycles") && stderr(&o).contains('0'));
    let o = gelcrawl(&["run", "--set", "numerics.elements=3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("numerics.elements") && stderr(&o).contains('3'));
}

#[test]
fn bad_override() {
    let o = gelcrawl(&["run", "--set", "friction.nonsense=1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nonsense"));
    let o = gelcrawl(&["run", "--set", "no-equals-sign"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn solver_failure_says_where_and_exits_1() {
    // the budget is per cycle (50 × 8 steps reach cycle 3): one cycle fails in cycle 1
    let o = gelcrawl(&[
        "run",
        "--set",
        "numerics.max_steps=50",
        "--set",
        "schedule.cycles=1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let msg = stderr(&o);
    for n in ["t = ", "cycle 1", "phase", "numerics.max_steps"] {
        assert!(msg.contains(n), "{msg}");
    }
}

/// Exit 1 for an I/O failure inside the run: the recorder's write failing mid-run comes out
/// of the step loop as the recorder's own I/O error (`SimError::Observer` carries it),
/// naming the recording, and nothing is left behind. The write fails through a file size limit
/// (`ulimit -f`, SIGXFSZ ignored so that write returns EFBIG), which needs no root, unlike a
/// full tmpfs (tests/files.rs): the header, metadata and attachment fit in its 32 kB, the
/// first chunk does not (`-o /dev/full` would not do: a device is written from a temporary
/// file at the end, src/atomic.rs, so its write fails after the run, not in the observer).
#[test]
fn a_recording_write_failure_mid_run_exits_1_naming_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new("sh")
        .arg("-c")
        .arg("trap '' XFSZ; ulimit -f 64; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_gelcrawl"))
        .args(["run", "-q", "-o", "rec.mcap"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    for n in [
        "observer failed at t = ",
        "File too large (os error 27)",
        "the recording rec.mcap was not written",
    ] {
        assert!(msg.contains(n), "{n:?} not in {msg}");
    }
    assert_eq!(msg.trim().lines().count(), 1, "one line: {msg}");
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// Exit 130 for an interrupted run (SIGINT), with how far it got against the whole run
/// (tests/exit_codes.rs sends SIGINT and SIGTERM to every long command; this checks the
/// message).
#[test]
fn an_interrupted_run_exits_130_saying_how_far_it_got() {
    let child = Command::new(env!("CARGO_BIN_EXE_gelcrawl"))
        .args(["run", "-q", "--set", "schedule.cycles=10000"])
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{msg}");
    assert!(
        msg.contains("interrupted at t = ")
            && msg.contains(" min of 80000.000 min (cycle ")
            && msg.contains(" of 10000)"),
        "{msg}"
    );
    assert!(o.stdout.is_empty(), "no report of an interrupted run");
}

#[test]
fn an_override_of_one_of_two_exclusive_keys_replaces_the_other() {
    // the default file gives channel_radius = "0.3 cm"; setting the confinement replaces it
    // (it used to fail with "give either confinement or channel_radius, not both")
    let o = gelcrawl(&["check", "--set", "geometry.confinement=0.25"]);
    let (out, err) = (String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert_eq!(o.status.code(), Some(0), "{err}");
    // R = R_0/(1 + c) = 0.5 cm / 1.25
    assert!(
        out.contains("R = 0.4000 cm, confinement c = R_0/R - 1 = 0.2500"),
        "{out}"
    );
    assert!(
        err.contains(
            "note: --set geometry.confinement replaces geometry.channel_radius = \"0.3 cm\" of \
             embedded default"
        ),
        "the note says which key was used: {err}"
    );

    // run uses it: the derived channel radius of the JSON report is R_0/(1 + c) to rounding
    let o = gelcrawl(&[
        "run",
        "-q",
        "--json",
        "--set",
        "geometry.confinement=0.25",
        "--set",
        "numerics.elements=20",
        "--set",
        "schedule.cycles=1",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = v["derived"]["channel_radius_m"].as_f64().unwrap();
    assert!((r - 0.005 / 1.25).abs() < 1e-15, "R = {r} m");

    // the other way round, and the ratchet keys against explicit coefficients
    let f = file_with(&default_with("geometry", "confinement = 0.43"));
    let o = gelcrawl(&[
        "check",
        f.path().to_str().unwrap(),
        "--set",
        "geometry.channel_radius=0.25 cm",
        "--set",
        "friction.mu_plus=0.2",
        "--set",
        "friction.mu_minus=1.5",
    ]);
    let (out, err) = (String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        out.contains("R = 0.2500 cm, confinement c = R_0/R - 1 = 1.0000"),
        "{out}"
    );
    assert!(
        out.contains("mu+ = 0.2000, mu- = 1.5000, given explicitly"),
        "{out}"
    );
    assert!(
        err.contains("--set geometry.channel_radius replaces geometry.confinement = 0.43"),
        "{err}"
    );
    assert!(
        err.contains("--set friction.mu_plus replaces friction.mu_inf = ")
            && err.contains("friction.s_over_w = 0.5"),
        "{err}"
    );

    // a file that gives both keys is still an error: only an override replaces
    let both = default_with("geometry", "confinement = 0.43");
    assert!(
        both.contains("channel_radius"),
        "the default gives channel_radius"
    );
    assert_rejected(&both, &["confinement", "channel_radius", "not both"]);
}
