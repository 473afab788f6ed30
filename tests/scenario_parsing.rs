//! Scenario files: every shipped scenario parses, units convert, each class of bad input gives a
//! clear error naming the field and the value, overrides work, and the resolved TOML round-trips.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use std::path::{Path, PathBuf};

use gelcrawl::scenario::file::{
    load_scenario, load_scenario_file, parse_scenario_str, to_resolved_toml,
};
use gelcrawl::scenario::{
    ChiLaw, Confinement, DEFAULT_SCENARIO_TOML, FrictionLaw, Scenario, ScenarioError, SolverKind,
    Waveform,
};
use gelcrawl::units::{Dim, parse_quantity};

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

/// The scenario files in scenarios/ (not the sweep files, `*.sweep.toml`, tested in sweep.rs).
fn scenario_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(scenarios_dir())
        .expect("scenarios/ exists")
        .map(|e| e.expect("readable directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        // sweep definitions and calibration files are not scenarios (tests/sweep.rs, tests/fit.rs)
        .filter(|p| {
            let name = p.to_string_lossy();
            !name.ends_with(".sweep.toml") && !name.ends_with(".fit.toml")
        })
        .collect();
    files.sort();
    files
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// Parses `text` and returns the error message, panicking if it parses.
fn error_of(text: &str) -> (ScenarioError, String) {
    match parse_scenario_str(text, "test.toml") {
        Ok(s) => panic!("expected an error for:\n{text}\ngot {s:?}"),
        Err(e) => {
            let msg = e.to_string();
            (e, msg)
        }
    }
}

fn assert_mentions(msg: &str, parts: &[&str]) {
    for part in parts {
        assert!(
            msg.contains(part),
            "message {msg:?} should mention {part:?}"
        );
    }
}

fn override_error(overrides: &[&str]) -> String {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match load_scenario(DEFAULT_SCENARIO_TOML, "default", &overrides) {
        Ok(_) => panic!("expected {overrides:?} to be rejected"),
        Err(e) => e.to_string(),
    }
}

fn with_overrides(overrides: &[&str]) -> Scenario {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    load_scenario(DEFAULT_SCENARIO_TOML, "default", &overrides)
        .unwrap_or_else(|e| panic!("{overrides:?}: {e}"))
}

// ---------------------------------------------------------------------------------------------
// Shipped scenarios
// ---------------------------------------------------------------------------------------------

#[test]
fn every_shipped_scenario_parses() {
    let files = scenario_files();
    assert!(
        files.len() >= 9,
        "expected the paper and example scenarios, found {files:?}"
    );
    for path in &files {
        let (scenario, text) =
            load_scenario_file(path, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!text.is_empty());
        let stem = path.file_stem().unwrap().to_string_lossy();
        assert_eq!(
            scenario.name,
            stem,
            "{}: name should match the file",
            path.display()
        );
        assert!(!scenario.description.is_empty());
    }
}

#[test]
fn embedded_default_is_the_paper_experiment() {
    let s = Scenario::embedded_default();
    assert_eq!(s.name, "paper-c0.67-sw0.5");
    assert!(close(s.geometry.dry_radius, 0.0028));
    assert!(close(s.geometry.dry_length, 0.008));
    assert!(close(s.geometry.reference_radius, 0.005));
    assert_eq!(s.geometry.confinement, Confinement::ChannelRadius(0.003));
    assert!(close(s.material.shear_modulus, 158e3));
    assert_eq!(
        s.material.chi_law,
        ChiLaw::TwoState {
            chi_cold: 0.243,
            chi_hot: 0.55
        }
    );
    assert!(close(s.material.lcst, 305.15));
    assert_eq!(
        s.friction.law,
        FrictionLaw::Ratchet {
            mu_inf: 0.89,
            mu_bar: 1.0,
            b: 1.453,
            c0: 0.1748,
            s_over_w: 0.5
        }
    );
    let Waveform::Square {
        temp_cold,
        temp_hot,
        t_cold,
        t_hot,
        t_ramp,
    } = s.schedule.waveform
    else {
        panic!("square wave expected");
    };
    assert!(close(temp_cold, 295.15) && close(temp_hot, 315.15));
    assert!(close(t_cold, 120.0) && close(t_hot, 360.0) && close(t_ramp, 5.0));
    assert_eq!(s.schedule.cycles, 8);
    assert!(close(s.duration(), 8.0 * 480.0));
    assert_eq!(s.numerics.elements, 100);
    assert_eq!(s.numerics.solver, SolverKind::Bdf);
}

#[test]
fn paper_series_have_the_expected_channels_and_ratchets() {
    let cases = [
        ("paper-c0.25-sw0.5", 0.004, 0.5),
        ("paper-c0.43-sw0.5", 0.0035, 0.5),
        ("paper-c0.67-sw0.5", 0.003, 0.5),
        ("paper-c1-sw0.5", 0.0025, 0.5),
        ("paper-c0.67-sw0", 0.003, 0.0),
        ("paper-c0.67-sw0.2", 0.003, 0.2),
        ("paper-c0.67-sw0.3", 0.003, 0.3),
    ];
    for (name, radius, sw) in cases {
        let path = scenarios_dir().join(format!("{name}.toml"));
        let (s, _) = load_scenario_file(&path, &[]).unwrap_or_else(|e| panic!("{name}: {e}"));
        let Confinement::ChannelRadius(r) = s.geometry.confinement else {
            panic!("{name}: channel radius expected");
        };
        assert!(close(r, radius), "{name}: R = {r}");
        let FrictionLaw::Ratchet { s_over_w, .. } = s.friction.law else {
            panic!("{name}: ratchet law expected");
        };
        assert_eq!(s_over_w, sw, "{name}");
        assert!(matches!(s.schedule.waveform, Waveform::Square { .. }));
        assert_eq!(s.schedule.cycles, 8);
    }
}

#[test]
fn examples_use_the_other_options() {
    let (sine, _) = load_scenario_file(&scenarios_dir().join("example-sine-afroze.toml"), &[])
        .expect("sine example parses");
    assert!(matches!(sine.material.chi_law, ChiLaw::Afroze { .. }));
    assert!(matches!(sine.schedule.waveform, Waveform::Sine { period, .. } if period == 480.0));
    assert_eq!(sine.geometry.confinement, Confinement::Ratio(0.67));

    let (table, _) = load_scenario_file(&scenarios_dir().join("example-table.toml"), &[])
        .expect("table example parses");
    assert_eq!(
        table.friction.law,
        FrictionLaw::Explicit {
            mu_plus: 0.18,
            mu_minus: 1.6
        }
    );
    let Waveform::Table { points } = &table.schedule.waveform else {
        panic!("table waveform expected");
    };
    assert_eq!(points.len(), 5);
    assert_eq!(points[0].0, 0.0);
    assert!(close(points[1].0, 60.0) && close(points[1].1, 295.15));
    assert!(close(table.schedule.period(), 480.0));
}

#[test]
fn empty_file_gives_the_defaults() {
    let s = parse_scenario_str("", "empty").expect("all keys are optional");
    assert_eq!(s.name, "unnamed");
    assert_eq!(s.description, "");
    // the embedded default's channel, R = 0.3 cm (c = 2/3); before the declarative schema an
    // empty file took c = 0.67 (tests/scenario_schema.rs: an empty file = the embedded default)
    assert_eq!(s.geometry.confinement, Confinement::ChannelRadius(0.003));
    assert!(close(s.friction.v_eps, 1e-8));
    assert!(close(s.friction.lubrication_viscosity, 1e-3));
    assert!(close(s.friction.lubrication_gap, 1e-6));
    assert!(close(s.material.solvent_volume, 3e-29));
    assert!(close(s.material.transition_width, 0.5));
    assert!(close(s.kinetics.tau_swell, 40.0) && close(s.kinetics.tau_deswell, 120.0));
    assert_eq!(s.kinetics.thermal_lag, 0.0);
    assert_eq!(s.numerics.max_steps, 200_000);
    assert!(close(s.numerics.rtol, 1e-6) && close(s.numerics.atol, 1e-9));
    assert!(close(s.output.sample_interval, 5.0) && close(s.output.time_scale, 60.0));

    let sine = parse_scenario_str("[schedule]\nwaveform = \"sine\"", "t").unwrap();
    assert!(matches!(sine.schedule.waveform, Waveform::Sine { period, .. } if period == 480.0));
}

// ---------------------------------------------------------------------------------------------
// Units
// ---------------------------------------------------------------------------------------------

#[test]
fn unit_conversions() {
    assert!(close(parse_quantity("0.8 cm", Dim::Length).unwrap(), 0.008));
    assert!(close(parse_quantity("2 min", Dim::Time).unwrap(), 120.0));
    assert!(close(
        parse_quantity("158 kPa", Dim::Pressure).unwrap(),
        158_000.0
    ));
    assert!(close(
        parse_quantity("42 degC", Dim::Temperature).unwrap(),
        315.15
    ));
    assert!(close(
        parse_quantity("315.15 K", Dim::Temperature).unwrap(),
        315.15
    ));
    assert!(close(
        parse_quantity("0.5 K", Dim::TemperatureDifference).unwrap(),
        0.5
    ));
    assert!(close(
        parse_quantity("1e-8 m/s", Dim::Velocity).unwrap(),
        1e-8
    ));
    assert!(close(
        parse_quantity("1 mPa s", Dim::Viscosity).unwrap(),
        1e-3
    ));
    assert!(close(
        parse_quantity("1e-3 Pa s", Dim::Viscosity).unwrap(),
        1e-3
    ));
    assert!(close(parse_quantity("1 um", Dim::Length).unwrap(), 1e-6));
    assert!(close(
        parse_quantity("3e-29 m^3", Dim::Volume).unwrap(),
        3e-29
    ));
    assert!(close(parse_quantity("1.5 h", Dim::Time).unwrap(), 5400.0));
    assert!(close(parse_quantity("5 ms", Dim::Time).unwrap(), 0.005));
}

#[test]
fn units_and_bare_numbers_in_a_file() {
    let s = parse_scenario_str(
        "[geometry]\ndry_radius = 0.0028\ndry_length = \"8 mm\"\nreference_radius = \"5mm\"\n\
         [schedule]\nt_cold = 120\nt_hot = \"0.1 h\"\ntemp_hot = 315.15\n",
        "t",
    )
    .unwrap();
    assert!(close(s.geometry.dry_length, 0.008));
    assert!(close(s.geometry.reference_radius, 0.005));
    let Waveform::Square {
        t_cold,
        t_hot,
        temp_hot,
        ..
    } = s.schedule.waveform
    else {
        panic!()
    };
    assert!(close(t_cold, 120.0) && close(t_hot, 360.0) && close(temp_hot, 315.15));
}

#[test]
fn unknown_unit_lists_the_accepted_ones() {
    let (e, msg) = error_of("[geometry]\ndry_radius = \"0.28 inch\"");
    assert!(matches!(e, ScenarioError::Unit { .. }), "{e:?}");
    assert_mentions(
        &msg,
        &[
            "geometry.dry_radius",
            "0.28 inch",
            "\"inch\"",
            "m, cm, mm, um",
        ],
    );

    let (_, msg) = error_of("[schedule]\nt_cold = \"2 minutes\"");
    assert_mentions(&msg, &["schedule.t_cold", "2 minutes", "s, ms, min, h"]);

    // A unit of the wrong dimension.
    let (_, msg) = error_of("[material]\nshear_modulus = \"158 cm\"");
    assert_mentions(
        &msg,
        &["material.shear_modulus", "pressure unit \"cm\"", "kPa"],
    );

    // A unit on a dimensionless key.
    let (_, msg) = error_of("[friction]\ns_over_w = \"0.5 cm\"");
    assert_mentions(&msg, &["friction.s_over_w", "0.5 cm", "no unit"]);

    // Not a number at all.
    let (_, msg) = error_of("[kinetics]\ntau_swell = \"fast\"");
    assert_mentions(&msg, &["kinetics.tau_swell", "fast", "number"]);
}

// ---------------------------------------------------------------------------------------------
// Schema errors
// ---------------------------------------------------------------------------------------------

#[test]
fn unknown_key_lists_the_valid_keys() {
    let (e, msg) = error_of("[friction]\nmu_pluss = 0.2");
    assert!(matches!(e, ScenarioError::Schema { .. }), "{e:?}");
    assert_mentions(
        &msg,
        &[
            "friction.mu_pluss",
            "did you mean `mu_plus`",
            "mu_inf, mu_bar, b, c0, s_over_w, mu_plus, mu_minus, stick, v_eps",
        ],
    );

    let (_, msg) = error_of("[frction]\ns_over_w = 0.2");
    assert_mentions(
        &msg,
        &["frction", "friction", "geometry, material, kinetics"],
    );

    // A key in the wrong section is pointed to its section.
    let (_, msg) = error_of("[geometry]\nshear_modulus = \"158 kPa\"");
    assert_mentions(
        &msg,
        &["geometry.shear_modulus", "[material]", "dry_radius"],
    );
    let (_, msg) = error_of("dry_radius = \"0.28 cm\"");
    assert_mentions(&msg, &["dry_radius", "[geometry]"]);

    // A section that is not a table.
    let (_, msg) = error_of("geometry = 5");
    assert_mentions(&msg, &["geometry", "must be a table", "integer"]);
}

#[test]
fn syntax_error_reports_line_and_column() {
    let text = "name = \"x\"\n\n[geometry]\ndry_radius = 0.28 cm\n";
    let (e, msg) = error_of(text);
    let ScenarioError::Syntax {
        source_name,
        line,
        column,
        ..
    } = &e
    else {
        panic!("syntax error expected, got {e:?}");
    };
    assert_eq!(source_name, "test.toml");
    assert_eq!(*line, 4);
    // The unquoted value starts at column 14; the message hints at quoting it.
    assert_eq!(*column, 14);
    assert_mentions(&msg, &["test.toml:4:14: TOML syntax error", "\"0.8 cm\""]);

    // Unclosed table header: line 2, column 3 (just after "[x").
    let (e, _) = error_of("a = 1\n[x\n");
    assert!(
        matches!(
            e,
            ScenarioError::Syntax {
                line: 2,
                column: 3,
                ..
            }
        ),
        "{e:?}"
    );

    // Duplicate keys are syntax errors at the second occurrence.
    let (e, msg) = error_of("[numerics]\nelements = 10\nelements = 20\n");
    assert!(
        matches!(
            e,
            ScenarioError::Syntax {
                line: 3,
                column: 1,
                ..
            }
        ),
        "{e:?}"
    );
    assert_mentions(&msg, &["duplicate key"]);

    // Columns count characters, not bytes.
    let (e, _) = error_of("description = \"héllo\nname = \"x\"\n");
    assert!(
        matches!(
            e,
            ScenarioError::Syntax {
                line: 1,
                column: 21,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn wrong_type_names_the_key() {
    let (e, msg) = error_of("[numerics]\nsolver = 3");
    assert!(matches!(e, ScenarioError::Schema { .. }), "{e:?}");
    assert_mentions(&msg, &["numerics.solver", "integer"]);

    let (_, msg) = error_of("[numerics]\nsolver = \"rk4\"");
    assert_mentions(
        &msg,
        &["numerics.solver", "rk4", "bdf", "esdirk34", "tr-bdf2"],
    );

    let (_, msg) = error_of("[geometry]\ndry_radius = true");
    assert_mentions(&msg, &["geometry.dry_radius", "boolean", "number", "unit"]);

    let (_, msg) = error_of("name = 5");
    assert_mentions(&msg, &["name", "integer", "string"]);

    let (_, msg) = error_of("[material]\nchi_law = \"flory\"");
    assert_mentions(&msg, &["material.chi_law", "flory", "two-state", "afroze"]);

    let (_, msg) =
        error_of("[schedule]\nwaveform = \"table\"\ntable = [[\"0 s\", \"42 degC\", 3]]");
    assert_mentions(&msg, &["schedule.table[0]", "pair", "3 values"]);

    let (_, msg) = error_of("[numerics]\nelements = 100.5");
    assert_mentions(&msg, &["numerics.elements", "100.5", "whole number"]);
}

#[test]
fn keys_that_do_not_belong_together() {
    let (e, msg) = error_of("[geometry]\nconfinement = 0.5\nchannel_radius = \"0.3 cm\"");
    assert!(matches!(e, ScenarioError::Schema { .. }), "{e:?}");
    assert_mentions(
        &msg,
        &["confinement", "channel_radius", "not both", "0.5", "0.3 cm"],
    );

    let (_, msg) = error_of("[material]\nchi_law = \"afroze\"\nchi_cold = 0.3");
    assert_mentions(&msg, &["chi_cold", "afroze"]);
    let (_, msg) = error_of("[material]\nafroze_a0 = -12");
    assert_mentions(&msg, &["afroze_a0", "two-state", "default"]);

    let (_, msg) = error_of("[friction]\nmu_plus = 0.2");
    assert_mentions(&msg, &["mu_plus", "mu_minus", "both"]);
    let (_, msg) = error_of("[friction]\nmu_plus = 0.2\nmu_minus = 1.0\ns_over_w = 0.3");
    assert_mentions(&msg, &["s_over_w", "mu_plus", "mu_minus"]);

    let (_, msg) = error_of("[schedule]\nperiod = \"8 min\"");
    assert_mentions(&msg, &["period", "square", "default", "sine"]);
    let (_, msg) =
        error_of("[schedule]\nwaveform = \"sine\"\nt_cold = \"2 min\"\nt_ramp = \"5 s\"");
    assert_mentions(&msg, &["t_cold, t_ramp", "waveform = \"sine\"", "square"]);
    let (_, msg) = error_of("[schedule]\nwaveform = \"table\"");
    assert_mentions(&msg, &["schedule.table", "required"]);
}

// ---------------------------------------------------------------------------------------------
// Range errors
// ---------------------------------------------------------------------------------------------

#[test]
fn negative_length() {
    let (e, msg) = error_of("[geometry]\ndry_length = \"-0.8 cm\"");
    assert_eq!(
        e,
        ScenarioError::Invalid {
            field: "geometry.dry_length".into(),
            value: "-0.008 m".into(),
            range: "must be > 0 m".into()
        }
    );
    assert_eq!(
        msg,
        "geometry.dry_length = -0.008 m is out of range: must be > 0 m"
    );
}

#[test]
fn negative_confinement_is_not_supported() {
    let (_, msg) = error_of("[geometry]\nconfinement = -0.1");
    assert_mentions(
        &msg,
        &["geometry.confinement = -0.1", ">= 0", "out of contact"],
    );

    let (_, msg) = error_of("[geometry]\nchannel_radius = \"0.6 cm\"");
    assert_mentions(
        &msg,
        &[
            "geometry.channel_radius = 0.006 m",
            "reference_radius",
            "c = R_0/R - 1 < 0",
        ],
    );
}

#[test]
fn channel_inside_the_dry_radius_is_accepted() {
    // c = 1 in the paper: R = 0.25 cm < R_d = 0.28 cm (phi_c > 1) is legal (warned elsewhere).
    let s = parse_scenario_str("[geometry]\nchannel_radius = \"0.25 cm\"", "t").unwrap();
    assert_eq!(s.geometry.confinement, Confinement::ChannelRadius(0.0025));
    assert!(parse_scenario_str("[geometry]\nconfinement = 1", "t").is_ok());
}

#[test]
fn dry_radius_must_be_below_reference_radius() {
    let (_, msg) = error_of("[geometry]\ndry_radius = \"0.5 cm\"");
    assert_mentions(
        &msg,
        &[
            "geometry.dry_radius = 0.005 m",
            "reference_radius = 0.005 m",
            "unphysical",
        ],
    );
}

#[test]
fn explicit_mu_plus_must_be_positive() {
    let (_, msg) = error_of("[friction]\nmu_plus = -0.1\nmu_minus = 1.0");
    assert_eq!(
        msg,
        "friction.mu_plus = -0.1 is out of range: must be > 0 and <= 10"
    );
    let (_, msg) = error_of("[friction]\nmu_plus = 0\nmu_minus = 1.0");
    assert_mentions(&msg, &["friction.mu_plus = 0 ", "> 0"]);
}

#[test]
fn too_large_s_over_w_gives_negative_mu_plus() {
    let (e, msg) = error_of("[friction]\ns_over_w = 0.9");
    let ScenarioError::Invalid { field, .. } = &e else {
        panic!("{e:?}")
    };
    assert_eq!(field, "friction.s_over_w");
    // With the defaults at c = R_0/R - 1 = 0.5/0.3 - 1 the limit is
    // (0.89 + e^(-c/c0)/(1 - e^(-c/c0)))/1.453.
    let c = 0.005f64 / 0.003 - 1.0;
    let decay = (-c / 0.1748).exp();
    let s_max = (0.89 + decay / (1.0 - decay)) / 1.453;
    assert_mentions(
        &msg,
        &[
            "friction.s_over_w = 0.9",
            "mu_plus",
            "largest admissible s_over_w",
            "mu_inf",
        ],
    );
    let shown = (s_max * 1e4).floor() / 1e4;
    assert!(
        msg.contains(&format!("about {shown:.4}")),
        "{msg} (s_max = {s_max})"
    );
    // The value shown is admissible; just above the limit is not.
    assert!(parse_scenario_str(&format!("[friction]\ns_over_w = {shown}"), "t").is_ok());
    assert!(parse_scenario_str(&format!("[friction]\ns_over_w = {}", s_max + 1e-9), "t").is_err());
    // s/w >= 1 is out of range in itself.
    let (_, msg) = error_of("[friction]\ns_over_w = 1.0");
    assert_mentions(&msg, &["friction.s_over_w = 1", "< 1"]);
    // No friction at all.
    let (_, msg) = error_of("[friction]\nmu_inf = 0\nmu_bar = 0\ns_over_w = 0");
    assert_mentions(&msg, &["friction.mu_inf = 0", "mu_plus"]);
}

#[test]
fn chi_out_of_range() {
    let (_, msg) = error_of("[material]\nchi_hot = -0.818\nchi_cold = 2");
    assert_eq!(
        msg,
        "material.chi_cold = 2 is out of range: must be in [-1, 1.5]"
    );
    let (_, msg) = error_of("[material]\nchi_hot = 1.6");
    assert_mentions(&msg, &["material.chi_hot = 1.6", "[-1, 1.5]"]);
}

#[test]
fn zero_cycles() {
    let (_, msg) = error_of("[schedule]\ncycles = 0");
    assert_eq!(
        msg,
        "schedule.cycles = 0 is out of range: must be a whole number in [1, 10000]"
    );
    let (_, msg) = error_of("[schedule]\ncycles = -3");
    assert_mentions(&msg, &["schedule.cycles = -3", "[1, 10000]"]);
}

#[test]
fn too_few_elements() {
    let (_, msg) = error_of("[numerics]\nelements = 3");
    assert_eq!(
        msg,
        "numerics.elements = 3 is out of range: must be a whole number in [4, 25000]"
    );
}

#[test]
fn temperatures() {
    let (_, msg) = error_of("[schedule]\ntemp_hot = 42");
    assert_mentions(
        &msg,
        &[
            "schedule.temp_hot = 42 K",
            "[250 K, 400 K]",
            "bare numbers are kelvin",
            "\"42 degC\"",
        ],
    );
    let (_, msg) = error_of("[schedule]\ntemp_cold = \"45 degC\"");
    assert_mentions(
        &msg,
        &["schedule.temp_cold = 318.15 K", "temp_hot = 315.15 K"],
    );
    let (_, msg) = error_of("[material]\nlcst = \"150 degC\"");
    assert_mentions(&msg, &["material.lcst = 423.15 K", "[250 K, 400 K]"]);
}

#[test]
fn other_range_checks() {
    let cases = [
        ("[schedule]\nt_ramp = \"3 min\"", "schedule.t_ramp = 180 s"),
        ("[schedule]\nt_hot = 0", "schedule.t_hot = 0 s"),
        ("[kinetics]\ntau_swell = 0", "kinetics.tau_swell = 0 s"),
        (
            "[kinetics]\nthermal_lag = \"-1 s\"",
            "kinetics.thermal_lag = -1 s",
        ),
        (
            "[material]\nshear_modulus = \"0 kPa\"",
            "material.shear_modulus = 0 Pa",
        ),
        (
            "[material]\nsolvent_volume = 1e-20",
            "material.solvent_volume = 1e-20 m^3",
        ),
        (
            "[material]\ntransition_width = 0",
            "material.transition_width = 0 K",
        ),
        (
            "[friction]\nv_eps = \"1 mm/s\"",
            "friction.v_eps = 0.001 m/s",
        ),
        (
            "[friction]\nlubrication_gap = 0",
            "friction.lubrication_gap = 0 m",
        ),
        ("[friction]\nc0 = 0", "friction.c0 = 0"),
        ("[numerics]\nrtol = 0.5", "numerics.rtol = 0.5"),
        ("[numerics]\natol = 0", "numerics.atol = 0"),
        ("[numerics]\nmax_steps = 0", "numerics.max_steps = 0"),
        (
            "[output]\nsample_interval = \"0 s\"",
            "output.sample_interval = 0 s",
        ),
        ("[output]\ntime_scale = -1", "output.time_scale = -1"),
        ("[geometry]\nconfinement = 6", "geometry.confinement = 6"),
        (
            "[geometry]\ndry_radius = nan",
            "geometry.dry_radius = NaN m",
        ),
        (
            "[geometry]\ndry_length = inf",
            "geometry.dry_length = inf m",
        ),
        (
            "[schedule]\nwaveform = \"table\"\ntable = [[0, 300]]",
            "schedule.table = 1 point",
        ),
        (
            "[schedule]\nwaveform = \"table\"\ntable = [[\"1 min\", 300], [\"2 min\", 300]]",
            "schedule.table[0][0] = 60 s",
        ),
        (
            "[schedule]\nwaveform = \"table\"\ntable = [[0, 300], [\"2 min\", 300], [\"1 min\", 300]]",
            "schedule.table[2][0] = 60 s",
        ),
        (
            "[schedule]\nwaveform = \"table\"\ntable = [[0, 300], [\"2 min\", 22]]",
            "schedule.table[1][1] = 22 K",
        ),
        (
            "[schedule]\nwaveform = \"sine\"\nperiod = 0",
            "schedule.period = 0 s",
        ),
    ];
    for (text, expected) in cases {
        let (e, msg) = error_of(text);
        assert!(matches!(e, ScenarioError::Invalid { .. }), "{text}: {e:?}");
        assert!(
            msg.starts_with(expected),
            "{text}: {msg:?} should start with {expected:?}"
        );
        assert!(msg.contains("is out of range: "), "{msg}");
    }
}

// ---------------------------------------------------------------------------------------------
// Overrides
// ---------------------------------------------------------------------------------------------

#[test]
fn overrides_change_the_scenario() {
    let s = with_overrides(&["friction.s_over_w=0"]);
    assert!(matches!(s.friction.law, FrictionLaw::Ratchet { s_over_w, .. } if s_over_w == 0.0));

    let s = with_overrides(&["numerics.elements=200", "numerics.solver=esdirk34"]);
    assert_eq!(s.numerics.elements, 200);
    assert_eq!(s.numerics.solver, SolverKind::Esdirk34);

    let s = with_overrides(&["schedule.t_cold=3 min", "name=foo", "schedule.cycles = 2"]);
    assert!(matches!(s.schedule.waveform, Waveform::Square { t_cold, .. } if t_cold == 180.0));
    assert_eq!(s.name, "foo");
    assert_eq!(with_overrides(&["name=2024"]).name, "2024");
    assert_eq!(s.schedule.cycles, 2);

    let s = with_overrides(&["geometry.channel_radius=\"0.35 cm\"", "description=a = b"]);
    assert_eq!(s.geometry.confinement, Confinement::ChannelRadius(0.0035));
    assert_eq!(s.description, "a = b");

    // Later overrides win; an empty value restores the default.
    let s = with_overrides(&["numerics.elements=50", "numerics.elements=60"]);
    assert_eq!(s.numerics.elements, 60);
    let s = with_overrides(&["geometry.channel_radius=", "geometry.confinement=0.43"]);
    assert_eq!(s.geometry.confinement, Confinement::Ratio(0.43));

    // Sections missing from the file are created.
    let s = load_scenario("", "empty", &["output.time_scale=1".to_string()]).unwrap();
    assert_eq!(s.output.time_scale, 1.0);

    // The overridden value is validated like a file value.
    let msg = override_error(&["numerics.elements=2"]);
    assert_mentions(&msg, &["numerics.elements = 2", "[4, 25000]"]);
}

#[test]
fn bad_overrides_are_rejected() {
    let msg = override_error(&["friction.mu_pluss=0.2"]);
    assert_mentions(
        &msg,
        &["friction.mu_pluss", "valid keys in [friction]", "mu_plus"],
    );
    // Same message as the same mistake in a file.
    let (_, from_file) = error_of("[friction]\nmu_pluss = 0.2");
    assert_eq!(msg, from_file);

    let msg = override_error(&["frction.s_over_w=0.2"]);
    assert_mentions(&msg, &["frction", "valid top-level keys"]);

    let msg = override_error(&["numerics.elements"]);
    assert_mentions(
        &msg,
        &["invalid override", "numerics.elements", "section.key=value"],
    );

    let msg = override_error(&["numerics..elements=3"]);
    assert_mentions(&msg, &["invalid override", "empty part"]);

    let msg = override_error(&["name.first=3"]);
    assert_mentions(&msg, &["invalid override", "`name` holds a string"]);

    let msg = override_error(&["schedule.t_cold=3 fortnights"]);
    assert_mentions(&msg, &["schedule.t_cold", "3 fortnights", "min"]);
}

// ---------------------------------------------------------------------------------------------
// Files, round trip, robustness
// ---------------------------------------------------------------------------------------------

#[test]
fn missing_file_names_the_path() {
    let path = Path::new("/nonexistent/dir/scenario.toml");
    let err = load_scenario_file(path, &[]).unwrap_err();
    assert!(matches!(err, ScenarioError::Io { .. }), "{err:?}");
    assert_mentions(
        &err.to_string(),
        &["/nonexistent/dir/scenario.toml", "No such file"],
    );
}

#[test]
fn resolved_toml_round_trips() {
    let mut scenarios: Vec<Scenario> = scenario_files()
        .iter()
        .map(|p| load_scenario_file(p, &[]).unwrap().0)
        .collect();
    scenarios.push(parse_scenario_str("", "empty").unwrap());
    scenarios.push(with_overrides(&[
        "name=quote \" and \\ backslash\nnewline",
        "description=ünïcödé",
        "friction.s_over_w=0.123456789012345",
        "schedule.t_ramp=0",
    ]));
    for s in scenarios {
        let text = to_resolved_toml(&s);
        assert_eq!(
            parse_scenario_str(&text, "resolved"),
            Ok(s.clone()),
            "round trip of {}:\n{text}",
            s.name
        );
    }
}

#[test]
fn never_panics_on_mangled_input() {
    // Deterministic pseudo-random edits of the default scenario: every result is Ok or Err.
    let base: Vec<char> = DEFAULT_SCENARIO_TOML.chars().collect();
    let replacements = [
        '=', '"', '[', ']', '\n', '-', '0', 'e', '.', ' ', 'µ', ',', '#', 'x',
    ];
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for _ in 0..300 {
        let mut text = base.clone();
        for _ in 0..(1 + next() % 4) {
            let i = (next() as usize) % text.len();
            match next() % 3 {
                0 => text[i] = replacements[(next() as usize) % replacements.len()],
                1 => {
                    text.remove(i);
                }
                _ => text.insert(i, replacements[(next() as usize) % replacements.len()]),
            }
        }
        let text: String = text.into_iter().collect();
        let _ = parse_scenario_str(&text, "mangled");
    }
    for text in [
        "[",
        "=",
        "\u{0}",
        "a.b.c.d = 1",
        "[[geometry]]",
        "geometry = []",
    ] {
        assert!(parse_scenario_str(text, "odd").is_err(), "{text:?}");
    }
    let overrides = [
        "",
        "=",
        ".=1",
        "a=",
        "geometry=",
        "geometry.dry_radius=[[[]]]",
    ];
    for o in overrides {
        let _ = load_scenario(DEFAULT_SCENARIO_TOML, "d", &[o.to_string()]);
    }
}
