//! Issue 22, "messages": what the reports and errors say is true. Refusals that name the key,
//! value and range instead of a meaningless result (optimize on one cycle, fit's fd_step and
//! sigma, absurd lubrication and tolerance values, --periodic at a loose rtol), errors that
//! blame the key that caused them, names escaped in every report, no empty cell for a finite
//! number, and CSV inputs checked for what would be misread. Each test runs the issue's
//! reproduction as a command in a temporary directory, as tests/reliability.rs does.

mod common;
use common::*;

use std::path::Path;
use std::process::Output;

/// The command was refused as bad input (exit 2) with one `error:` line containing every one
/// of `words`; returns that line.
fn refused(o: &Output, words: &[&str]) -> String {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "expected exit 2 (bad input), got {:?}; stdout: {}; stderr: {err}",
        o.status.code(),
        stdout(o)
    );
    let line = err
        .lines()
        .find(|l| l.starts_with("error: "))
        .unwrap_or_else(|| panic!("no error line in: {err}"))
        .to_string();
    for w in words {
        assert!(line.contains(w), "{w:?} not in the message: {line}");
    }
    line
}

/// The first `error:` line of a refused scenario check.
fn check_error(dir: &Path, sets: &[&str]) -> String {
    let mut args = vec!["check"];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    refused(&gelcrawl_in(dir, &args), &[])
}

// ---- optimize ----------------------------------------------------------------------------

#[test]
fn optimize_refuses_a_one_cycle_scenario_before_running() {
    // a 1-cycle run has no steady step: the objective was a made-up 0 and the fall-off
    // "NaN % of the optimum", exit 0
    let dir = tempfile::tempdir().unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &[
            "optimize",
            "--set",
            "schedule.cycles=1",
            "--set",
            "numerics.elements=20",
            "--vary",
            "geometry.confinement=0.5:0.67",
            "--grid",
            "3",
            "--max-local",
            "2",
        ],
    );
    let line = refused(&o, &["schedule.cycles = 1", "at least 2 cycles"]);
    assert!(!stdout(&o).contains("NaN"), "{}", stdout(&o));
    assert!(!line.contains("NaN"), "{line}");
    // nothing ran: no table on stdout
    assert!(stdout(&o).is_empty(), "{}", stdout(&o));
}

#[test]
fn optimize_periodic_on_one_cycle_says_the_run_has_no_steady_step_not_that_it_failed() {
    // the periodic objective needs no cycles; the ordinary run at the optimum has no steady
    // step, which the report called "failed"
    let dir = tempfile::tempdir().unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &[
            "optimize",
            "--steady",
            "periodic",
            "--set",
            "schedule.cycles=1",
            "--set",
            "numerics.elements=20",
            "--vary",
            "geometry.confinement=0.5:0.67",
            "--grid",
            "3",
            "--max-local",
            "2",
        ],
    );
    ok(&o);
    let text = stdout(&o);
    let line = text
        .lines()
        .find(|l| l.contains("steady step") && l.contains("per cycle"))
        .unwrap_or_else(|| panic!("no optimum line in: {text}"));
    assert!(
        line.contains("steady step none per cycle, speed none"),
        "{line}"
    );
    assert!(!text.contains("failed"), "{text}");
    assert!(!text.contains("NaN"), "{text}");
    assert!(
        text.contains("note: a 1-cycle run has no steady cycles"),
        "{text}"
    );
}

#[test]
fn an_error_line_never_carries_raw_control_characters() {
    // the message quotes a path as given: one with ESC in its name reached the terminal
    let dir = tempfile::tempdir().unwrap();
    let o = gelcrawl_in(dir.path(), &["check", "no\u{1b}[2Jfile.toml"]);
    assert!(!o.status.success(), "{}", stderr(&o));
    assert!(!o.stderr.contains(&0x1b), "{:?}", stderr(&o));
    assert!(
        stderr(&o).contains("cannot read scenario file no\\u{1b}[2Jfile.toml"),
        "{}",
        stderr(&o)
    );
    // a note on stderr quotes the file's path too
    let name = "f\u{1b}[2J.toml";
    std::fs::write(
        dir.path().join(name),
        "[geometry]\nchannel_radius = \"0.3 cm\"\n",
    )
    .unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &["check", name, "--set", "geometry.confinement=0.5"],
    );
    ok(&o);
    assert!(!o.stderr.contains(&0x1b), "{:?}", stderr(&o));
    assert!(stderr(&o).contains("of f\\u{1b}[2J.toml"), "{}", stderr(&o));
}

#[test]
fn optimize_refuses_two_variables_that_set_the_same_thing() {
    // confinement and channel_radius set c: the later replaced the earlier at every design, so
    // the first "variable" had no effect; compare and sweep refuse the same pair as axes
    let dir = tempfile::tempdir().unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &[
            "optimize",
            "--set",
            "numerics.elements=20",
            "--vary",
            "geometry.confinement=0.5:0.67",
            "--vary",
            "geometry.channel_radius=0.3 cm:0.32 cm",
            "--grid",
            "3",
            "--max-local",
            "2",
        ],
    );
    refused(
        &o,
        &[
            "--vary geometry.confinement and geometry.channel_radius",
            "set the same thing",
        ],
    );
    // the same pair through compare: the shared check, the same words
    let o = gelcrawl_in(
        dir.path(),
        &[
            "compare",
            "--axis",
            "geometry.confinement=0.5,0.67",
            "--axis",
            "geometry.channel_radius=0.3 cm,0.32 cm",
        ],
    );
    refused(&o, &["set the same thing"]);
}

#[test]
fn optimize_prints_out_of_range_numbers_in_bounded_form() {
    let dir = tempfile::tempdir().unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &[
            "optimize",
            "--vary",
            "geometry.confinement=0.5:0.67",
            "--xtol",
            "1e300",
        ],
    );
    // was "--xtol 1000000...000" (301 digits)
    let line = refused(&o, &["--xtol 1e300 is out of range"]);
    assert!(line.len() < 120, "{} characters: {line}", line.len());
}

// ---- fit ----------------------------------------------------------------------------------

/// A calibration of friction.mu_inf to one step of the default scenario, with `fit` and
/// `sigma` lines as given.
fn calibration(dir: &Path, fit: &str, sigma: &str) -> String {
    let text = format!(
        "name = \"cal\"\n[set]\nnumerics.elements = 20\nschedule.cycles = 3\n[fit]\n{fit}\n\
         [[parameter]]\nkey = \"friction.mu_inf\"\nstart = 0.85\nmin = 0.75\nmax = 1.0\n\
         [[observation]]\nname = \"paper step\"\nvalue = \"0.32 cm\"\nsigma = {sigma}\n"
    );
    std::fs::write(dir.join("c.fit.toml"), text).unwrap();
    "c.fit.toml".into()
}

#[test]
fn fit_refuses_a_finite_difference_step_below_the_solver_tolerance() {
    // fd_step = 1e-300 gave a zero Jacobian: the start was returned as "converged"
    let dir = tempfile::tempdir().unwrap();
    let cal = calibration(dir.path(), "fd_step = 1e-300", "\"0.02 cm\"");
    let o = gelcrawl_in(dir.path(), &["fit", &cal]);
    let line = refused(
        &o,
        &[
            "fit.fd_step = 1e-300 is out of range",
            "0.0001",
            "numerics.rtol",
        ],
    );
    assert!(line.len() < 400, "{line}");
    // the floor follows the observations' rtol: 1e-3 is refused at rtol 1e-4 (floor 1e-2)
    let text = std::fs::read_to_string(dir.path().join(&cal))
        .unwrap()
        .replace("fd_step = 1e-300", "fd_step = 1e-3")
        .replace("[set]\n", "[set]\nnumerics.rtol = 1e-4\n");
    std::fs::write(dir.path().join(&cal), text).unwrap();
    let o = gelcrawl_in(dir.path(), &["fit", &cal]);
    refused(&o, &["fit.fd_step = 0.001 is out of range", "[0.01, 0.1]"]);
}

#[test]
fn fit_refuses_an_uncertainty_beyond_the_scale_of_the_observation() {
    let dir = tempfile::tempdir().unwrap();
    // sigma = 1e300 m: every model within one sigma, the start returned as "converged"
    let cal = calibration(dir.path(), "", "\"1e300 m\"");
    let o = gelcrawl_in(dir.path(), &["fit", &cal]);
    refused(
        &o,
        &[
            "observation 1 (paper step)",
            "sigma = 1e300 m is out of range",
            "reference length L0",
        ],
    );
    // sigma = 1e-300 m: chi^2 overflowed, and the error named no observation
    let cal = calibration(dir.path(), "", "\"1e-300 m\"");
    let o = gelcrawl_in(dir.path(), &["fit", &cal]);
    refused(
        &o,
        &[
            "observation 1 (paper step)",
            "sigma = 1e-300 m is out of range",
        ],
    );
    // a speed is judged against L0 per period, in m/s
    let text = std::fs::read_to_string(dir.path().join(&cal))
        .unwrap()
        .replace(
            "value = \"0.32 cm\"",
            "quantity = \"speed\"\nvalue = \"6.7e-6 m/s\"",
        )
        .replace("sigma = \"1e-300 m\"", "sigma = \"1 m/s\"");
    std::fs::write(dir.path().join(&cal), text).unwrap();
    let o = gelcrawl_in(dir.path(), &["fit", &cal]);
    refused(
        &o,
        &[
            "observation 1 (paper step)",
            "sigma = 1 m/s",
            "L0 per period",
        ],
    );
}

#[test]
fn fit_refuses_a_trajectory_with_a_duplicated_column_or_an_absurd_uncertainty() {
    let dir = tempfile::tempdir().unwrap();
    let cal = "name = \"cal\"\n[set]\nnumerics.elements = 20\nschedule.cycles = 2\n\
               [[parameter]]\nkey = \"friction.mu_inf\"\nstart = 0.85\nmin = 0.75\nmax = 1.0\n\
               [[observation]]\nname = \"video\"\ntrajectory = \"track.csv\"\n";
    std::fs::write(dir.path().join("c.fit.toml"), cal).unwrap();
    // the second centre_cm column was silently ignored
    std::fs::write(
        dir.path().join("track.csv"),
        "t_min,centre_cm,sigma_centre_cm,centre_cm\n1,0.1,0.02,0.5\n2,0.2,0.02,0.6\n",
    )
    .unwrap();
    let o = gelcrawl_in(dir.path(), &["fit", "c.fit.toml"]);
    refused(
        &o,
        &[
            "track.csv",
            "line 1",
            "column \"centre_cm\" appears twice",
            "columns 2 and 4",
        ],
    );
    // an uncertainty column is checked as a scalar sigma is, naming file, line and column
    std::fs::write(
        dir.path().join("track.csv"),
        "t_min,centre_cm,sigma_centre_cm\n1,0.1,0.02\n2,0.2,1e-298\n",
    )
    .unwrap();
    let o = gelcrawl_in(dir.path(), &["fit", "c.fit.toml"]);
    refused(
        &o,
        &[
            "observation 1 (video)",
            "track.csv: line 3: sigma_centre_cm = 1e-298 is out of range",
        ],
    );
}

// ---- messages that blame the key that caused them ----------------------------------------

#[test]
fn a_derived_quantity_out_of_range_blames_the_input_that_put_it_there() {
    let dir = tempfile::tempdir().unwrap();
    // L0 = L_d R_0 (1+c)^3 / R_d: a 1 nm dry radius blamed dry_length (0.8 cm, its default)
    let line = check_error(dir.path(), &["geometry.dry_radius=1 nm"]);
    assert!(
        line.starts_with(
            "error: geometry.dry_radius = 1e-9 m is out of range: it gives the \
                          reference length L0"
        ),
        "{line}"
    );
    let line = check_error(
        dir.path(),
        &[
            "geometry.confinement=0.67",
            "geometry.reference_radius=1000 m",
        ],
    );
    assert!(
        line.starts_with("error: geometry.reference_radius = 1000 m is out of range: it gives"),
        "{line}"
    );
    // and an extreme dry length still blames dry_length
    let line = check_error(dir.path(), &["geometry.dry_length=1e300"]);
    assert!(
        line.starts_with("error: geometry.dry_length = 1e300 m"),
        "{line}"
    );
    // the derived value is printed rounded, not to 17 digits ("111111.11111111114 m")
    let line = check_error(dir.path(), &["geometry.dry_radius=1 nm"]);
    assert!(line.contains("L0 = 111111 m"), "{line}");
    // the swollen equilibrium: an extreme chi coefficient blamed shear_modulus (158 kPa)
    let afroze = [
        "material.chi_law=afroze",
        "material.chi_cold=",
        "material.chi_hot=",
        "material.afroze_a0=1e300",
    ];
    let line = check_error(dir.path(), &afroze);
    assert!(
        line.starts_with("error: material.afroze_a0 = 1e300 is out of range"),
        "{line}"
    );
}

#[test]
fn a_value_replaced_by_a_later_set_is_said_to_come_from_set() {
    let dir = tempfile::tempdir().unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &[
            "check",
            "--set",
            "geometry.channel_radius=0.3 cm",
            "--set",
            "geometry.confinement=0.5",
        ],
    );
    ok(&o);
    let err = stderr(&o);
    let note = err
        .lines()
        .find(|l| l.starts_with("note: --set geometry.confinement replaces"))
        .unwrap_or_else(|| panic!("no note in: {err}"));
    // it was called "... of embedded default (paper-c0.67-sw0.5.toml)"
    assert!(
        note.contains("(set by --set geometry.channel_radius=0.3 cm)"),
        "{note}"
    );
    assert!(!note.contains("embedded default"), "{note}");
    // a key of the text is still said to be the text's
    std::fs::write(
        dir.path().join("f.toml"),
        "[geometry]\nchannel_radius = \"0.3 cm\"\n",
    )
    .unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &["check", "f.toml", "--set", "geometry.confinement=0.5"],
    );
    ok(&o);
    assert!(
        stderr(&o).contains(
            "note: --set geometry.confinement replaces geometry.channel_radius = \"0.3 cm\" of \
             f.toml"
        ),
        "{}",
        stderr(&o)
    );
}

// ---- absurd values: a range each ---------------------------------------------------------

#[test]
fn absurd_lubrication_and_tolerance_values_are_refused_with_their_range() {
    let dir = tempfile::tempdir().unwrap();
    // each ran: a step of exactly 0 read as "locked", or no error control at all
    let line = check_error(dir.path(), &["friction.lubrication_viscosity=1e300 Pa s"]);
    assert!(
        line.starts_with(
            "error: friction.lubrication_viscosity = 1e300 Pa s is out of range: must be in \
             [1e-6 Pa s, 1000 Pa s]"
        ),
        "{line}"
    );
    let line = check_error(dir.path(), &["friction.lubrication_gap=1e-300 m"]);
    assert!(
        line.starts_with(
            "error: friction.lubrication_gap = 1e-300 m is out of range: must be in [1e-9 m, \
             0.001 m]"
        ),
        "{line}"
    );
    let line = check_error(dir.path(), &["numerics.atol=1e300"]);
    assert!(
        line.starts_with("error: numerics.atol = 1e300 is out of range: must be > 0 and <= 0.1"),
        "{line}"
    );
    // the ends of the ranges are accepted (and run: the drag-dominated end in 0.1 s)
    for sets in [
        [
            "friction.lubrication_viscosity=1e3",
            "friction.lubrication_gap=1e-9",
        ],
        [
            "friction.lubrication_viscosity=1e-6",
            "friction.lubrication_gap=1e-3",
        ],
    ] {
        let o = gelcrawl_in(
            dir.path(),
            &[
                "run",
                "-q",
                "--set",
                sets[0],
                "--set",
                sets[1],
                "--set",
                "numerics.atol=0.1",
                "--set",
                "numerics.elements=20",
                "--set",
                "schedule.cycles=2",
            ],
        );
        ok(&o);
    }
    // the regularised law still takes no drag at all
    let o = gelcrawl_in(
        dir.path(),
        &[
            "check",
            "--set",
            "friction.stick=regularised",
            "--set",
            "friction.lubrication_viscosity=0",
        ],
    );
    ok(&o);
}

#[test]
fn periodic_refuses_a_tolerance_that_converges_at_the_reference_state() {
    // rtol 0.1: tolerance 100 rtol = 10 on a residual of 0.25, "converged" at the start
    let dir = tempfile::tempdir().unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &["run", "-q", "--periodic", "--set", "numerics.rtol=0.1"],
    );
    refused(
        &o,
        &[
            "numerics.rtol = 0.1 is out of range",
            "numerics.rtol <= 0.0001",
        ],
    );
    assert!(!stdout(&o).contains("converged"), "{}", stdout(&o));
    // the same through optimize's periodic steady state
    let o = gelcrawl_in(
        dir.path(),
        &[
            "optimize",
            "--steady",
            "periodic",
            "--set",
            "numerics.rtol=1e-3",
            "--vary",
            "geometry.confinement=0.5:0.67",
        ],
    );
    refused(&o, &["numerics.rtol = 0.001 is out of range"]);
    // and 1e-4 runs
    let o = gelcrawl_in(
        dir.path(),
        &[
            "run",
            "-q",
            "--periodic",
            "--set",
            "numerics.rtol=1e-4",
            "--set",
            "numerics.elements=20",
        ],
    );
    ok(&o);
}

// ---- names escaped in every report -------------------------------------------------------

/// The report shows the name's ESC and NUL as escapes and never as raw bytes.
fn assert_escaped(report: &[u8], what: &str) {
    let text = String::from_utf8_lossy(report);
    assert!(
        !report.contains(&0x1b) && !report.contains(&0),
        "{what}: raw ESC or NUL in: {text:?}"
    );
    assert!(
        text.contains("evil\\u{1b}[31mred\\u{0}end"),
        "{what}: the escaped name is not in: {text}"
    );
}

#[test]
fn every_report_escapes_a_crafted_name() {
    let dir = tempfile::tempdir().unwrap();
    let name = "name = \"evil\\u001b[31mred\\u0000end\"\n";
    std::fs::write(
        dir.path().join("s.toml"),
        format!("{name}[numerics]\nelements = 20\n[schedule]\ncycles = 2\n"),
    )
    .unwrap();
    let o = gelcrawl_in(dir.path(), &["run", "-q", "s.toml"]);
    ok(&o);
    assert_escaped(&o.stdout, "run");
    let o = gelcrawl_in(dir.path(), &["check", "s.toml"]);
    ok(&o);
    assert_escaped(&o.stdout, "check");
    let o = gelcrawl_in(dir.path(), &["run", "-q", "--periodic", "s.toml"]);
    ok(&o);
    assert_escaped(&o.stdout, "run --periodic");
    // sweep: the sweep file's name, in the check and in the summary
    std::fs::write(
        dir.path().join("e.sweep.toml"),
        format!("{name}base = \"s.toml\"\n[[axis]]\nkey = \"friction.s_over_w\"\nvalues = [0.5]\n"),
    )
    .unwrap();
    let o = gelcrawl_in(
        dir.path(),
        &["sweep", "e.sweep.toml", "--check", "-o", "e.csv"],
    );
    ok(&o);
    assert_escaped(&o.stdout, "sweep --check");
    let o = gelcrawl_in(dir.path(), &["sweep", "e.sweep.toml", "-o", "e.csv"]);
    ok(&o);
    assert_escaped(&o.stdout, "sweep");
    // fit: the calibration's and the observation's names
    let cal = format!(
        "{name}base = \"s.toml\"\n[fit]\nmax_iterations = 1\n[[parameter]]\n\
         key = \"friction.mu_inf\"\nstart = 0.85\nmin = 0.75\nmax = 1.0\n[[observation]]\n\
         name = \"evil\\u001b[31mred\\u0000end\"\nvalue = \"0.32 cm\"\nsigma = \"0.02 cm\"\n"
    );
    std::fs::write(dir.path().join("c.fit.toml"), cal).unwrap();
    let o = gelcrawl_in(dir.path(), &["fit", "c.fit.toml"]);
    ok(&o);
    assert_escaped(&o.stdout, "fit");
    let text = stdout(&o);
    assert_eq!(
        text.matches("evil\\u{1b}[31mred\\u{0}end").count(),
        2,
        "the calibration's and the observation's name: {text}"
    );
}

// ---- plots ---------------------------------------------------------------------------------

/// A two-point sweep of the default scenario, run: its CSV's header and rows.
fn small_sweep(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    std::fs::write(
        dir.join("s.sweep.toml"),
        "name = \"small\"\n[set]\nnumerics.elements = 20\nschedule.cycles = 3\n[[axis]]\n\
         key = \"geometry.confinement\"\nvalues = [0.5, 0.67]\n",
    )
    .unwrap();
    let o = gelcrawl_in(dir, &["sweep", "s.sweep.toml", "-o", "out.csv"]);
    ok(&o);
    let text = std::fs::read_to_string(dir.join("out.csv")).unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let rows: Vec<Vec<String>> = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 2);
    (header, rows)
}

fn write_csv(path: &Path, header: &[String], rows: &[Vec<String>]) {
    let mut w = csv::Writer::from_path(path).unwrap();
    w.write_record(header).unwrap();
    for r in rows {
        w.write_record(r).unwrap();
    }
    w.flush().unwrap();
}

#[test]
fn plot_steps_writes_a_huge_finite_step_and_heatmap_refuses_a_text_axis() {
    let dir = tempfile::tempdir().unwrap();
    let (header, mut rows) = small_sweep(dir.path());
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    // 1e308 m is finite, 1e310 cm is not an f64: the cell was empty
    rows[1][col("steady_step_m")] = "1e308".into();
    write_csv(&dir.path().join("huge.csv"), &header, &rows);
    let o = gelcrawl_in(dir.path(), &["plot", "steps", "huge.csv", "-o", "p"]);
    ok(&o);
    let steps = std::fs::read_to_string(dir.path().join("p/steps.csv")).unwrap();
    let mut r = csv::Reader::from_reader(steps.as_bytes());
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let dynamic = h.iter().position(|x| x == "dynamic_step_cm").unwrap();
    let cells: Vec<String> = r
        .records()
        .map(|x| x.unwrap()[dynamic].to_string())
        .collect();
    assert!(cells.contains(&"1e310".to_string()), "{steps}");
    // the other point's step is an ordinary number, read back from its sweep cell
    let first: f64 = rows[0][col("steady_step_m")].parse().unwrap();
    let shown: f64 = cells
        .iter()
        .find(|c| *c != "1e310")
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (shown / (first * 100.0) - 1.0).abs() < 1e-15,
        "{shown} cm against {first} m"
    );

    // grid_id is a hex text: "1e5..." read as 1e5 with a unit
    let o = gelcrawl_in(
        dir.path(),
        &[
            "plot",
            "heatmap",
            "out.csv",
            "--x",
            "geometry.confinement",
            "--y",
            "grid_id",
            "-o",
            "h",
        ],
    );
    refused(&o, &["--y grid_id", "holds text, not numbers"]);
    assert!(!dir.path().join("h").exists(), "a figure was written");
}
