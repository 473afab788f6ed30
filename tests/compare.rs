//! `compare`: grid handling, the paper's measurements, machine-readable output and errors.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use gelcrawl::compare::output::{csv, tables};
use gelcrawl::compare::{CompareOptions, measured_step, run_comparison};
use gelcrawl::scenario::{DEFAULT_SCENARIO_TOML, load_scenario};

fn args(axes: &[&str], sets: &[&str], dynamic: bool) -> CompareOptions {
    CompareOptions {
        axes: axes.iter().map(|s| s.to_string()).collect(),
        overrides: sets.iter().map(|s| s.to_string()).collect(),
        no_dynamic: !dynamic,
        ..Default::default()
    }
}

#[test]
fn measured_steps_are_matched_by_confinement_and_ratchet() {
    let at = |o: &[&str]| {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        measured_step(&load_scenario(DEFAULT_SCENARIO_TOML, "t", &o).unwrap())
    };
    // the default is the measured experiment: R = 0.3 cm (c = 0.667), s/w = 0.5
    assert_eq!(at(&[]), Some(0.0032));
    // c = 0.67 rounds the paper's 0.6667; symmetric ridges measured zero at every channel
    assert_eq!(
        at(&["geometry.channel_radius=", "geometry.confinement=0.67"]),
        Some(0.0032)
    );
    assert_eq!(
        at(&["geometry.channel_radius=0.35 cm", "friction.s_over_w=0"]),
        Some(0.0)
    );
    // not measured: another ratchet, or another particle
    assert_eq!(at(&["friction.s_over_w=0.3"]), None);
    assert_eq!(at(&["geometry.dry_length=1 cm"]), None);
}

#[test]
fn quasi_static_grid_gives_every_point_and_machine_output() {
    let cmp = run_comparison(&args(
        &[
            "geometry.confinement=0.25,0.43",
            "friction.s_over_w=0:0.5:3",
        ],
        &[],
        false,
    ))
    .unwrap();
    assert_eq!(cmp.points.len(), 6);
    // the last axis varies fastest
    assert_eq!(cmp.points[1].axes["friction.s_over_w"], "0.25");
    assert!((cmp.points[3].confinement - 0.43).abs() < 1e-12);
    for r in &cmp.points {
        assert!(r.quasistatic_step_m.is_some() && r.closed_form_step_m.is_some());
        assert_eq!(r.dynamic_step_m, None);
        assert_eq!(r.rel_diff_dynamic_vs_quasistatic, None);
    }
    // symmetric ridges: no step in either theory, and the paper measured none
    assert_eq!(cmp.points[0].closed_form_step_m, Some(0.0));
    assert_eq!(cmp.points[0].measured_step_m, Some(0.0));
    let json = serde_json::to_value(&cmp).unwrap();
    let row = &json["points"][2];
    for key in [
        "dynamic_step_m",
        "quasistatic_step_m",
        "closed_form_step_m",
        "measured_step_m",
        "locking_margin_m",
    ] {
        assert!(row.get(key).is_some(), "missing {key}");
    }
    let text = csv(&cmp);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(lines[0].starts_with("geometry.confinement,friction.s_over_w,scenario,"));
    let table = tables(&cmp);
    assert!(!table.to_lowercase().contains("nan"), "{table}");
}

#[test]
fn calibration_regression_guard_default_point_reproduces_the_measured_step() {
    // Regression guard of the calibration, not a validation: the defaults (mu_inf, mu_bar) are
    // calibrated on this very point, c = 0.67, s/w = 0.5, measured 0.32 cm per cycle
    // (docs/model.md §10); the steady dynamic step is 0.319 cm (N = 100, rtol 1e-6), so 3 % is
    // a loose bound.
    let cmp = run_comparison(&args(&[], &[], true)).unwrap();
    let r = &cmp.points[0];
    let rel = r.rel_diff_dynamic_vs_measured.unwrap();
    assert!(rel.abs() < 0.03, "dynamic vs measured {rel}");
    assert_eq!(r.dynamic_locked, Some(false));
}

#[test]
fn explicit_friction_axes_replace_the_ratchet_law() {
    let cmp = run_comparison(&args(
        &["friction.mu_plus=0.2,0.4"],
        &["friction.mu_minus=1.5"],
        false,
    ))
    .unwrap();
    assert_eq!(cmp.points[1].mu_plus, 0.4);
    assert_eq!(cmp.points[1].mu_minus, 1.5);
    assert_eq!(cmp.points[1].s_over_w, None);
}

#[test]
fn bad_grids_are_reported_with_the_offending_text() {
    let err = |axes: &[&str], sets: &[&str]| {
        format!(
            "{:#}",
            run_comparison(&args(axes, sets, false)).unwrap_err()
        )
    };
    let e = err(&["friction.s_over_w=0:1"], &[]);
    assert!(e.contains("friction.s_over_w=0:1"), "{e}");
    let e = err(&["friction.s_over_ww=0.2"], &[]);
    assert!(e.contains("s_over_ww"), "{e}");
    let e = err(&["friction.s_over_w=0.2,abc"], &[]);
    assert!(e.contains("friction.s_over_w=abc"), "{e}");
    let e = err(&[], &["geometry.confinement=-0.5"]);
    assert!(e.contains("confinement"), "{e}");
}

#[test]
fn a_stopped_comparison_returns_the_points_that_finished() {
    use gelcrawl::compare::run_comparison_until;
    use gelcrawl::error::Interruption;
    use std::sync::atomic::{AtomicUsize, Ordering};
    // one thread, so the points run in grid order: the 2-cycle point (~400 solver steps, each
    // polling `stop` once) finishes before the 20 000th poll, the 1000-cycle one does not
    let sets = ["numerics.elements=20"];
    let mut opts = args(&["schedule.cycles=2,1000"], &sets, true);
    opts.jobs = Some(1);
    let polls = AtomicUsize::new(0);
    let stop = || polls.fetch_add(1, Ordering::Relaxed) >= 20_000;
    let err = run_comparison_until(&opts, &stop).unwrap_err();
    let Some(Interruption::Compare(stopped)) = err.interruption() else {
        panic!("not a comparison's interruption: {err}")
    };
    assert_eq!(stopped.points, 2);
    assert_eq!(err.to_string(), "interrupted: 1 of 2 grid points finished");
    // the finished row is the one an uninterrupted comparison computes, to the bit
    let full = run_comparison(&args(&["schedule.cycles=2"], &sets, true)).unwrap();
    assert_eq!(stopped.finished.points, full.points);
    assert!(stopped.finished.points[0].dynamic_step_m.is_some());
    // a stop raised from the start finishes nothing
    let none = run_comparison_until(&opts, &|| true).unwrap_err();
    let Some(Interruption::Compare(none)) = none.interruption() else {
        panic!("not a comparison's interruption: {none}")
    };
    assert!(none.finished.points.is_empty());
}
