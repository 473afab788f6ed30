//! The declarative scenario schema (src/scenario/schema.rs) and what is generated from it:
//! docs/scenario.md is current, the JSON schema accepts every shipped scenario and rejects bad
//! ones, the defaults are one set (an empty file = the embedded default), the typed
//! `Scenario::set` equals a `--set` override to the bit, and the resolved TOML reads back to
//! the same scenario for random valid scenarios (proptest).
//!
//! Re-bless docs/scenario.md after changing a key: `GELCRAWL_BLESS_SCENARIO=1 cargo test --release
//! --test scenario_schema` (or scripts/bless-scenario-docs.sh).

use std::path::Path;

use gelcrawl::scenario::schema::{self, KEYS, Kind, Value};
use gelcrawl::scenario::{
    Confinement, FrictionLaw, Scenario, load_scenario, parse_scenario_str, to_resolved_toml,
};
use proptest::prelude::*;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn docs_scenario_md_is_generated_from_the_schema() {
    let path = root().join("docs/scenario.md");
    let generated = schema::markdown();
    if std::env::var_os("GELCRAWL_BLESS_SCENARIO").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "docs/scenario.md is not the table generated from src/scenario/schema.rs; rewrite it \
         with GELCRAWL_BLESS_SCENARIO=1 cargo test --release --test scenario_schema"
    );
    // every key is in the table, once
    for k in KEYS {
        let row = format!("| `{}` |", k.name);
        assert!(committed.contains(&row), "{} missing", k.dotted());
    }
}

fn scenario_json(text: &str) -> serde_json::Value {
    let table: toml::Table = text.parse().unwrap();
    serde_json::to_value(table).unwrap()
}

#[test]
fn the_json_schema_accepts_the_shipped_scenarios_and_rejects_bad_ones() {
    let v = jsonschema::validator_for(&schema::json_schema()).expect("a valid JSON schema");
    let mut n = 0;
    for entry in std::fs::read_dir(root().join("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.to_string_lossy().to_string();
        if !name.ends_with(".toml") || name.ends_with(".sweep.toml") || name.ends_with(".fit.toml")
        {
            continue;
        }
        let json = scenario_json(&std::fs::read_to_string(&path).unwrap());
        let errors: Vec<String> = v.iter_errors(&json).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{name}: {errors:?}");
        n += 1;
    }
    assert_eq!(n, 10);
    // and the resolved TOML of each kind of scenario
    for text in [
        to_resolved_toml(&Scenario::embedded_default()),
        std::fs::read_to_string(root().join("tests/data/resolved/table-settle.toml")).unwrap(),
    ] {
        assert!(v.is_valid(&scenario_json(&text)), "{text}");
    }
    for bad in [
        "[geometry]\nradius = 1",                                   // unknown key
        "[geometry]\nconfinement = 0.5\nchannel_radius = \"3 mm\"", // exclusive pair
        "[friction]\nmu_inf = 0.8\nmu_plus = 0.3",                  // exclusive sets
        "[numerics]\nsolver = \"rk4\"",                             // not a choice
        "[numerics]\nrtol = 0.5",                                   // above its range
        "[schedule]\ntable = [[0, 300, 1]]",                        // a row of three
        "[schedule]\ncycles = 0",                                   // below its range
        "colour = 1",                                               // unknown top-level key
    ] {
        assert!(!v.is_valid(&scenario_json(bad)), "accepted {bad:?}");
    }
}

/// One default for every key: an empty file, the schema's defaults and the embedded default
/// scenario (scenarios/paper-c0.67-sw0.5.toml) agree on every key but the name and description.
#[test]
fn an_empty_file_and_the_embedded_default_agree() {
    let empty = parse_scenario_str("", "empty").unwrap();
    assert_eq!(empty, schema::defaults());
    let mut embedded = Scenario::embedded_default();
    embedded.name = empty.name.clone();
    embedded.description = empty.description.clone();
    assert_eq!(embedded, empty);
    assert_eq!(
        empty.geometry.confinement,
        Confinement::ChannelRadius(0.003)
    );
}

/// `Scenario::set` with a number equals a `--set` of its shortest round-trip text, and a text
/// with a unit equals the same text in a `--set`, bit for bit.
#[test]
fn typed_set_equals_the_string_override() {
    let base = Scenario::embedded_default();
    let text = gelcrawl::scenario::DEFAULT_SCENARIO_TOML;
    let cases: [(&str, Value, &str); 6] = [
        ("friction.s_over_w", 0.3.into(), "0.3"),
        (
            "geometry.confinement",
            0.1234567891234.into(),
            "0.1234567891234",
        ),
        ("schedule.t_cold", "3 min".into(), "3 min"),
        ("material.lcst", "31.5 degC".into(), "31.5 degC"),
        ("numerics.elements", 37.0.into(), "37"),
        ("numerics.solver", "esdirk34".into(), "esdirk34"),
    ];
    for (key, value, override_text) in cases {
        let typed = base.with(&[(key, value)]).unwrap();
        let parsed = load_scenario(text, "embedded", &[format!("{key}={override_text}")]).unwrap();
        assert_eq!(typed, parsed, "{key}");
        assert_eq!(typed.get(key).unwrap(), parsed.get(key).unwrap());
    }
    // errors name the key and the range
    let e = base
        .clone()
        .set("friction.s_over_w", 1.5)
        .unwrap_err()
        .to_string();
    assert!(e.contains("friction.s_over_w") && e.contains("< 1"), "{e}");
    let e = base
        .clone()
        .set("schedule.period", 60.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("period only applies to waveform = \"sine\""),
        "{e}"
    );
    let e = base
        .clone()
        .set("friction.mu_pluss", 0.3)
        .unwrap_err()
        .to_string();
    assert!(e.contains("did you mean `mu_plus`"), "{e}");
    // the explicit pair switches the law
    let explicit = base
        .with(&[
            ("friction.mu_plus", 0.2.into()),
            ("friction.mu_minus", 1.1.into()),
        ])
        .unwrap();
    assert_eq!(
        explicit.friction.law,
        FrictionLaw::Explicit {
            mu_plus: 0.2,
            mu_minus: 1.1
        }
    );
    // one of the pair alone is refused, naming the other, as in a file
    let e = base
        .with(&[("friction.mu_plus", 0.2.into())])
        .unwrap_err()
        .to_string();
    assert!(e.contains("mu_plus is given without mu_minus"), "{e}");
    // a choice that switches the variant: the keys it adds take their defaults, the keys of
    // the other variants go (as a --set of the file does)
    let sine = base.with(&[("schedule.waveform", "sine".into())]).unwrap();
    assert_eq!(
        sine.get("schedule.period").unwrap(),
        Some(Value::Number(480.0))
    );
    assert_eq!(sine.get("schedule.t_cold").unwrap(), None);
    let afroze = base.with(&[("material.chi_law", "afroze".into())]).unwrap();
    assert_eq!(
        afroze.get("material.afroze_b1").unwrap(),
        Some(Value::Number(-0.0569))
    );
    let mut set = base.clone();
    set.set("schedule.waveform", "sine").unwrap();
    assert_eq!(set, sine);
}

/// The velocity-solve knobs of schema version 2 (src/model/params.rs) parse with units,
/// validate against their ranges and round-trip.
#[test]
fn the_solver_parameter_keys_parse_validate_and_round_trip() {
    let s = parse_scenario_str(
        "[numerics]\nvelocity_tol = 1e-12\nvelocity_max_iterations = 50\n\
         initial_step = \"2 ms\"\ncycle_end_tol = 1e-10\nsample_time_tol = 1e-13\n",
        "test",
    )
    .unwrap();
    let p = &s.numerics.parameters;
    assert_eq!(p.velocity_tol, 1e-12);
    assert_eq!(p.velocity_max_iterations, 50);
    assert_eq!(p.initial_step, 0.002);
    assert_eq!(p.cycle_end_tol, 1e-10);
    assert_eq!(p.sample_time_tol, 1e-13);
    assert_eq!(
        parse_scenario_str(&to_resolved_toml(&s), "resolved").unwrap(),
        s
    );
    for bad in [
        "velocity_tol = 0.1",
        "velocity_max_iterations = 0",
        "velocity_max_iterations = 2.5",
        "initial_step = \"2 h\"",
        "cycle_end_tol = 0",
        "sample_time_tol = -1",
    ] {
        let e = parse_scenario_str(&format!("[numerics]\n{bad}\n"), "test")
            .unwrap_err()
            .to_string();
        let key = bad.split(' ').next().unwrap();
        assert!(e.contains(&format!("numerics.{key}")), "{bad}: {e}");
    }
}

// ------------------------------------------------------------------------------------------------
// proptest: parse(resolved TOML) == scenario over random valid scenarios
// ------------------------------------------------------------------------------------------------

/// A random value inside a key's declared range: uniform when the range is bounded and spans
/// less than two decades, log-uniform when it spans more, and within a factor e of the
/// default when unbounded above.
fn value_in_range(k: &schema::Key, u: f64) -> Option<f64> {
    let r = k.range?;
    let default = k.default_value().ok().flatten().map(|v| v.number());
    let (lo, hi) = match (r.lo.is_finite(), r.hi.is_finite()) {
        (true, true) => (r.lo, r.hi),
        _ => {
            let d = default.filter(|d| *d > 0.0)?;
            (d / std::f64::consts::E, d * std::f64::consts::E)
        }
    };
    let x = if lo > 0.0 && hi / lo > 100.0 {
        (lo.ln() + u * (hi.ln() - lo.ln())).exp()
    } else {
        lo + u * (hi - lo)
    };
    Some(x).filter(|x| r.contains(*x))
}

#[derive(Debug, Clone)]
struct Choices {
    channel: bool,
    explicit: bool,
    afroze: bool,
    waveform: usize,
    regularised: bool,
    solver: usize,
    settle: bool,
    /// one draw in [0, 1) per key (the values), and the table's points
    draws: Vec<f64>,
    table: Vec<(f64, f64)>,
}

fn choices() -> impl Strategy<Value = Choices> {
    (
        (any::<bool>(), any::<bool>(), any::<bool>(), 0..3usize),
        (any::<bool>(), 0..3usize, any::<bool>()),
        prop::collection::vec(0.0..1.0f64, KEYS.len()),
        prop::collection::vec((1.0..200.0f64, 260.0..390.0f64), 2..6),
    )
        .prop_map(
            |(
                (channel, explicit, afroze, waveform),
                (regularised, solver, settle),
                draws,
                table,
            )| {
                Choices {
                    channel,
                    explicit,
                    afroze,
                    waveform,
                    regularised,
                    solver,
                    settle,
                    draws,
                    table,
                }
            },
        )
}

/// A scenario from the choices: the alternatives picked, then every numeric key that applies
/// set to a random value in its declared range (values the checks between keys refuse, e.g.
/// a dry radius above the reference radius, are left at the default).
fn scenario_of(c: &Choices) -> Scenario {
    let mut s = schema::defaults();
    let pick = |s: &mut Scenario, key: &str, v: Value| s.set(key, v).unwrap();
    if !c.channel {
        pick(&mut s, "geometry.confinement", 0.67.into());
    }
    if c.explicit {
        s = s
            .with(&[
                ("friction.mu_plus", 0.3.into()),
                ("friction.mu_minus", 1.2.into()),
            ])
            .unwrap();
    }
    if c.afroze {
        pick(&mut s, "material.chi_law", "afroze".into());
        for (k, v) in [
            ("a0", -12.947),
            ("b0", 0.04496),
            ("a1", 17.92),
            ("b1", -0.0569),
        ] {
            pick(&mut s, &format!("material.afroze_{k}"), v.into());
        }
    }
    let waveform = ["square", "sine", "table"][c.waveform];
    if waveform != "table" {
        pick(&mut s, "schedule.waveform", waveform.into());
    }
    if waveform == "sine" {
        pick(&mut s, "schedule.period", 480.0.into());
    }
    if waveform == "table" {
        let mut t = 0.0;
        let mut rows = vec![vec![0.0, c.table[0].1]];
        for &(dt, temp) in &c.table[1..] {
            t += dt;
            rows.push(vec![t, temp]);
        }
        s = s
            .with(&[
                ("schedule.waveform", "table".into()),
                ("schedule.table", Value::Table(rows)),
            ])
            .unwrap();
    }
    if c.regularised {
        pick(&mut s, "friction.stick", "regularised".into());
    }
    pick(
        &mut s,
        "numerics.solver",
        ["bdf", "esdirk34", "tr-bdf2"][c.solver].into(),
    );
    if c.settle {
        pick(&mut s, "schedule.settle_rtol", 1e-3.into());
    }
    for (k, u) in KEYS.iter().zip(&c.draws) {
        if !matches!(k.kind, Kind::Number(_)) || (k.get)(&s).is_none() {
            continue;
        }
        if k.name == "afroze_a0" || k.name.starts_with("afroze") {
            continue; // any finite value: the law's equilibrium needs the four together
        }
        let Some(x) = value_in_range(k, *u) else {
            continue;
        };
        let mut t = s.clone();
        if t.set(&k.dotted(), x).is_ok() && gelcrawl::scenario::validate::validate(&t).is_ok() {
            s = t;
        }
    }
    for (key, n) in [
        ("schedule.cycles", 1.0 + (c.draws[0] * 20.0).floor()),
        ("numerics.elements", 4.0 + (c.draws[1] * 400.0).floor()),
    ] {
        pick(&mut s, key, n.into());
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]
    #[test]
    fn the_resolved_toml_reads_back_to_the_same_scenario(c in choices()) {
        let s = scenario_of(&c);
        prop_assert!(gelcrawl::scenario::validate::validate(&s).is_ok(), "{s:?}");
        let text = to_resolved_toml(&s);
        let back = parse_scenario_str(&text, "resolved");
        prop_assert!(back.is_ok(), "{text}\n{back:?}");
        prop_assert_eq!(back.unwrap(), s);
    }
}

// ------------------------------------------------------------------------------------------------
// proptest: Scenario::with == --set on the file, for random sequences of overrides
// ------------------------------------------------------------------------------------------------

/// The scenario files the overrides are applied to: the embedded default (every key of its
/// variants given), an empty file (none), and the sine/Afroze and table examples.
fn files() -> Vec<String> {
    let mut out = vec![
        gelcrawl::scenario::DEFAULT_SCENARIO_TOML.to_string(),
        String::new(),
    ];
    for name in ["example-sine-afroze.toml", "example-table.toml"] {
        out.push(std::fs::read_to_string(root().join("scenarios").join(name)).unwrap());
    }
    out
}

/// A unit of the key's dimension for a text value (and a wrong one).
fn unit_of(k: &schema::Key, pick: usize) -> &'static str {
    use gelcrawl::units::Dim;
    let units: &[&str] = match k.dim() {
        Dim::Length => &["cm", "mm", "um", "m"],
        Dim::Time => &["min", "s", "ms", "h"],
        Dim::Temperature => &["degC", "K"],
        Dim::TemperatureDifference => &["K", "mK"],
        Dim::Pressure => &["kPa", "Pa", "MPa"],
        Dim::Velocity => &["m/s", "um/s"],
        Dim::Viscosity => &["Pa s", "mPa s"],
        _ => &[""],
    };
    // one text in five with a unit of no dimension
    if pick.is_multiple_of(5) {
        "furlongs"
    } else {
        units[pick % units.len()]
    }
}

/// One override: a key of the schema and a value: a number in or out of its range, a number
/// with a unit, a choice (or a name that is none), a table, or empty (removes the key).
fn override_of(key: usize, form: usize, u: f64) -> (&'static str, Value) {
    let k = &KEYS[key % KEYS.len()];
    let name: &'static str = Box::leak(k.dotted().into_boxed_str());
    let inside = value_in_range(k, u).unwrap_or(u);
    let value = match (k.kind, form % 7) {
        (_, 0) => Value::Text(String::new()),
        (Kind::Choice(names), f) if f < 5 => {
            Value::Text(names[(u * 10.0) as usize % names.len()].into())
        }
        (Kind::Choice(_), _) => Value::Text("bogus".into()),
        (Kind::Text, _) => Value::Text(format!("run {}", (u * 100.0) as u32)),
        (Kind::Table(_), f) if f < 4 => Value::Table(vec![
            vec![0.0, 300.0],
            vec![60.0 + 600.0 * u, 320.0],
            vec![700.0, 300.0],
        ]),
        (Kind::Table(_), _) => Value::Table(vec![vec![0.0, 300.0, 1.0]]),
        (Kind::Count { max, .. }, 1) => Value::Number((max as f64 + 1.0) * u.max(0.5) * 2.0),
        (Kind::Count { min, max }, _) => {
            Value::Number((min as f64 + u * (max.min(50) - min) as f64).floor())
        }
        (_, 1 | 2) => Value::Number(inside),
        (_, 3) => Value::Number(-1e3 * u - 1.0),
        (_, 4) => Value::Number(match k.range {
            Some(r) if r.hi.is_finite() => r.hi * (1.5 + u),
            _ => 1e300,
        }),
        (_, 5) => Value::Text(format!(
            "{} {}",
            gelcrawl::format::shortest(inside),
            unit_of(k, (u * 97.0) as usize)
        )),
        _ => Value::Number(f64::NAN),
    };
    (name, value)
}

/// The text of a `--set` of `value`.
fn override_text(key: &str, value: &Value) -> String {
    let text = match value {
        Value::Number(x) => gelcrawl::format::shortest(*x),
        Value::Text(t) => t.clone(),
        Value::Table(rows) => toml::Value::Array(
            rows.iter()
                .map(|r| toml::Value::Array(r.iter().map(|x| toml::Value::Float(*x)).collect()))
                .collect(),
        )
        .to_string(),
    };
    format!("{key}={text}")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]
    #[test]
    fn typed_overrides_equal_the_file_overrides(
        file in 0..4usize,
        draws in prop::collection::vec((0..10_000usize, 0..7usize, 0.0..1.0f64), 1..6),
    ) {
        let text = &files()[file];
        let source = gelcrawl::scenario::ScenarioSource { path: None, text: text.clone() };
        let base = source.scenario(&[]).unwrap().0;
        let values: Vec<(&str, Value)> =
            draws.iter().map(|&(k, f, u)| override_of(k, f, u)).collect();
        let texts: Vec<String> = values.iter().map(|(k, v)| override_text(k, v)).collect();
        let typed = base.with(&values);
        let parsed = source.scenario(&texts).map(|(s, _)| s);
        match (typed, parsed) {
            (Ok(a), Ok(b)) => {
                prop_assert_eq!(to_resolved_toml(&a), to_resolved_toml(&b));
                prop_assert_eq!(a, b);
            }
            (Err(a), Err(b)) => prop_assert_eq!(a.to_string(), b.to_string(), "{:?}", texts),
            (a, b) => prop_assert!(false, "{texts:?}: typed {a:?}, --set {b:?}"),
        }
    }
}

/// The property above is not vacuous: over a deterministic sample of its draws, both outcomes
/// occur often (a valid scenario, and each kind of error).
#[test]
fn the_override_sample_mixes_valid_scenarios_and_errors() {
    let base = Scenario::embedded_default();
    let (mut ok, mut err) = (0, 0);
    for i in 0..400usize {
        let u = ((i * 7919) % 1000) as f64 / 1000.0;
        let v = override_of(i * 31, i % 7, u);
        match base.with(&[v]) {
            Ok(_) => ok += 1,
            Err(_) => err += 1,
        }
    }
    assert!(ok > 100 && err > 100, "{ok} valid, {err} errors");
}
