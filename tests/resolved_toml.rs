//! The resolved TOML of `gelcrawl scenario` is also the sweep-resume hash's text
//! (src/sweep/row.rs): it must stay byte-identical for every existing scenario. The files in
//! tests/data/resolved/ were written by `gelcrawl scenario` before the declarative schema
//! (src/scenario/schema.rs) replaced the hand-written writer; tests/data/resolved/cases.txt says
//! which scenario file and overrides each of the extra cases comes from.

use std::path::Path;

use gelcrawl::scenario::{Scenario, load_scenario, to_resolved_toml};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn resolved(file: &str, overrides: &[String]) -> String {
    let (text, source) = match file {
        "-" => (
            gelcrawl::scenario::DEFAULT_SCENARIO_TOML.to_string(),
            "embedded".to_string(),
        ),
        "/dev/null" => (String::new(), "empty".to_string()),
        f => (
            std::fs::read_to_string(root().join(f)).expect("scenario file"),
            f.to_string(),
        ),
    };
    let s = load_scenario(&text, &source, overrides).expect("valid scenario");
    to_resolved_toml(&s)
}

fn expected(name: &str) -> String {
    std::fs::read_to_string(root().join("tests/data/resolved").join(name)).expect("test data")
}

#[test]
fn every_shipped_scenario_resolves_to_the_recorded_text() {
    let mut n = 0;
    for entry in std::fs::read_dir(root().join("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if !name.ends_with(".toml") || name.ends_with(".sweep.toml") || name.ends_with(".fit.toml")
        {
            continue;
        }
        let got = resolved(&format!("scenarios/{name}"), &[]);
        assert_eq!(got, expected(&name), "{name}: the resolved TOML changed");
        n += 1;
    }
    assert_eq!(n, 10, "the shipped scenario files");
}

#[test]
fn override_cases_resolve_to_the_recorded_text() {
    let cases = std::fs::read_to_string(root().join("tests/data/resolved/cases.txt")).unwrap();
    let mut n = 0;
    for line in cases
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let parts: Vec<&str> = line.split('|').map(str::trim).collect();
        let [out, file, overrides] = parts[..] else {
            panic!("bad line {line:?}");
        };
        let overrides: Vec<String> = overrides
            .split(';')
            .filter(|o| !o.is_empty())
            .map(str::to_string)
            .collect();
        assert_eq!(resolved(file, &overrides), expected(out), "{out}");
        n += 1;
    }
    assert_eq!(n, 4);
}

/// A key added with a default (schema version 2, e.g. numerics.velocity_tol) is left out of
/// the text, and so of the hash, until a scenario sets it; setting it changes the text and names
/// the key's version.
#[test]
fn newer_keys_are_left_out_at_their_default() {
    let s = Scenario::embedded_default();
    let text = to_resolved_toml(&s);
    assert!(!text.contains("velocity_tol"));
    assert!(s.newer_keys().is_empty());
    let t = s
        .with(&[("numerics.velocity_tol", 1e-11.into())])
        .expect("valid");
    let changed = to_resolved_toml(&t);
    assert_ne!(changed, text);
    assert!(changed.contains("velocity_tol = 1e-11\n"), "{changed}");
    let newer = t.newer_keys();
    assert_eq!(newer.len(), 1);
    assert_eq!(
        (newer[0].0.dotted(), newer[0].1),
        ("numerics.velocity_tol".into(), 2)
    );
    // and it reads back
    let back = gelcrawl::scenario::parse_scenario_str(&changed, "resolved").expect("parses");
    assert_eq!(back, t);
}
