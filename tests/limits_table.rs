//! The documented limits (docs/limits.md, linked from the README) are the constants of
//! src/limits.rs: every `pub const` there has a row with its value, and every row names a
//! constant with that value, so the table cannot drift from the code.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use gelcrawl::limits;
use std::collections::BTreeMap;

/// The value of each constant, read from the library itself.
fn constants() -> BTreeMap<&'static str, f64> {
    BTreeMap::from([
        ("MAX_GRID_POINTS", limits::MAX_GRID_POINTS as f64),
        ("MAX_AXIS_VALUES", limits::MAX_AXIS_VALUES as f64),
        ("MAX_OUTPUT_BYTES", limits::MAX_OUTPUT_BYTES as f64),
        ("NOTE_OUTPUT_BYTES", limits::NOTE_OUTPUT_BYTES as f64),
        ("JOBS_PER_CORE", limits::JOBS_PER_CORE as f64),
        ("MAX_INPUT_BYTES", limits::MAX_INPUT_BYTES as f64),
        (
            "MAX_STREAM_INPUT_BYTES",
            limits::MAX_STREAM_INPUT_BYTES as f64,
        ),
        ("MAX_CYCLES", limits::MAX_CYCLES as f64),
        ("MAX_ELEMENTS", limits::MAX_ELEMENTS as f64),
        ("MAX_STEPS", limits::MAX_STEPS as f64),
        ("MAX_SHOOTING_CYCLE", f64::from(limits::MAX_SHOOTING_CYCLE)),
        ("MAX_FIT_ITERATIONS", limits::MAX_FIT_ITERATIONS as f64),
        ("MAX_LOCAL_RUNS", limits::MAX_LOCAL_RUNS as f64),
        ("MAX_WALL_TIME_S", limits::MAX_WALL_TIME_S),
        ("MAX_RECORD_BYTES", limits::MAX_RECORD_BYTES as f64),
        ("MAX_CHUNK_RATIO", limits::MAX_CHUNK_RATIO as f64),
        ("STIFF_TAU_FRACTION", limits::STIFF_TAU_FRACTION),
    ])
}

/// (constant, value) of each row of the table whose first column is a `CONSTANT`.
fn documented() -> Vec<(String, String)> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/limits.md"))
        .expect("docs/limits.md");
    text.lines()
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            // | `NAME` | value | ... |
            let name = cells.get(1)?.strip_prefix('`')?.strip_suffix('`')?;
            name.chars()
                .all(|c| c.is_ascii_uppercase() || c == '_')
                .then(|| (name.to_string(), cells.get(2).unwrap_or(&"").to_string()))
        })
        .collect()
}

#[test]
fn every_documented_limit_is_the_constant() {
    let consts = constants();
    let rows = documented();
    assert!(rows.len() >= consts.len(), "only {} rows", rows.len());
    for (name, value) in &rows {
        let doc: f64 = value
            .parse()
            .unwrap_or_else(|_| panic!("docs/limits.md: {name}'s value {value:?} is no number"));
        let code = consts
            .get(name.as_str())
            .unwrap_or_else(|| panic!("docs/limits.md names {name}, not a constant"));
        assert_eq!(
            doc, *code,
            "docs/limits.md: {name} = {value}, src/limits.rs: {code}"
        );
    }
    for name in consts.keys() {
        assert!(
            rows.iter().filter(|(n, _)| n == name).count() == 1,
            "{name} is not documented exactly once in docs/limits.md"
        );
    }
}

#[test]
fn every_constant_of_the_limits_module_is_in_the_table() {
    // the source, so that a constant added without a row fails here
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/src/limits.rs"))
        .expect("src/limits.rs");
    let declared: Vec<&str> = src
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub const "))
        .filter_map(|l| l.split(':').next())
        .collect();
    assert!(declared.len() >= 10, "{declared:?}");
    let consts = constants();
    for name in &declared {
        assert!(
            consts.contains_key(name),
            "src/limits.rs declares {name}: add it to docs/limits.md and to this test"
        );
    }
    assert_eq!(declared.len(), consts.len(), "{declared:?}");
}

#[test]
fn the_readme_links_the_table() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    assert!(
        readme.contains("(docs/limits.md)"),
        "README.md does not link docs/limits.md"
    );
}
