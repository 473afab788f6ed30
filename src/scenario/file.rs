//! The scenario file format (TOML with units) and its conversion to the resolved [`Scenario`].
//!
//! Reading a scenario goes through four stages, each with its own error variant:
//! 1. TOML syntax ([`ScenarioError::Syntax`], with 1-based line and column);
//! 2. command-line overrides `section.key=value` applied to the parsed table
//!    ([`ScenarioError::Override`]);
//! 3. the schema: unknown sections or keys, wrong value types, keys that do not belong together
//!    ([`ScenarioError::Schema`]), quantities with bad units ([`ScenarioError::Unit`]);
//! 4. physical range checks in [`super::validate`] ([`ScenarioError::Invalid`]).
//!
//! Every key is optional; the defaults are the paper's experiment (see `scenarios/`). Quantities
//! are either bare numbers in SI units (m, s, Pa, K, m/s, Pa s, m^3) or strings with a unit such
//! as `"0.8 cm"`, `"2 min"`, `"158 kPa"`, `"42 degC"` (see [`crate::units`]).

use std::fmt;
use std::path::Path;

use serde::Deserialize;
use serde::de::{self, Visitor};

pub use super::error::ScenarioError;
use super::error::{fmt_num, schema as schema_error};
pub use super::schema::to_resolved_toml;
use super::schema::{self, Applies, Given, Key, Kind, Value};
use super::{Scenario, validate};
use crate::units::{Dim, parse_quantity};

// ------------------------------------------------------------------------------------------------
// Quantities as written in the file
// ------------------------------------------------------------------------------------------------

/// A value as written in the file: a bare number (SI units) or a string such as `"0.8 cm"`.
/// The raw text is kept so that error messages can quote it.
#[derive(Debug, Clone, PartialEq)]
pub enum Quantity {
    Number(f64),
    Text(String),
}

impl Quantity {
    /// The value as the user wrote it, for error messages.
    pub fn raw(&self) -> String {
        match self {
            Quantity::Number(x) => fmt_num(*x),
            Quantity::Text(s) => s.clone(),
        }
    }

    /// The value in SI units; `field` names the key in errors.
    pub fn to_si(&self, field: &str, dim: Dim) -> Result<f64, ScenarioError> {
        match self {
            Quantity::Number(x) => Ok(*x),
            Quantity::Text(s) => parse_quantity(s, dim).map_err(|e| ScenarioError::Unit {
                field: field.to_string(),
                value: s.clone(),
                message: e.to_string(),
            }),
        }
    }
}

impl<'de> Deserialize<'de> for Quantity {
    fn deserialize<D: de::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct QuantityVisitor;
        impl Visitor<'_> for QuantityVisitor {
            type Value = Quantity;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number (SI units) or a string with a unit, e.g. \"0.8 cm\"")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Quantity, E> {
                Ok(Quantity::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Quantity, E> {
                Ok(Quantity::Number(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Quantity, E> {
                Ok(Quantity::Number(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Quantity, E> {
                Ok(Quantity::Text(v.to_string()))
            }
            fn visit_string<E: de::Error>(self, v: String) -> Result<Quantity, E> {
                Ok(Quantity::Text(v))
            }
        }
        deserializer.deserialize_any(QuantityVisitor)
    }
}

// ------------------------------------------------------------------------------------------------
// Reading a parsed table with the schema (src/scenario/schema.rs)
// ------------------------------------------------------------------------------------------------

/// A choice key's value: one of `names` (serde's messages for a wrong value or type).
struct Choice(&'static [&'static str]);

impl<'de> de::DeserializeSeed<'de> for Choice {
    type Value = String;
    fn deserialize<D: de::Deserializer<'de>>(self, deserializer: D) -> Result<String, D::Error> {
        struct NameVisitor(&'static [&'static str]);
        impl Visitor<'_> for NameVisitor {
            type Value = String;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "one of the strings {}", schema::quoted_list(self.0))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<String, E> {
                if self.0.contains(&v) {
                    Ok(v.to_string())
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(v), &self))
                }
            }
        }
        deserializer.deserialize_str(NameVisitor(self.0))
    }
}

/// A key's value as written (type-checked, units not yet converted).
enum Raw {
    Quantity(Quantity),
    Text(String),
    Rows(Vec<Vec<Quantity>>),
}

/// Reads a TOML value as the kind of `k`; a wrong type names the dotted key (and the position
/// inside an array: `schedule.table[1][0]`).
fn read_raw(k: &Key, value: &toml::Value) -> Result<Raw, ScenarioError> {
    let field = k.dotted();
    let fail = |path: String, message: String| {
        schema_error(if path == "." {
            format!("{field}: {message}")
        } else {
            format!("{field}{path}: {message}")
        })
    };
    let plain = |e: toml::de::Error| fail(".".into(), e.message().to_string());
    Ok(match k.kind {
        Kind::Text | Kind::File { .. } => {
            Raw::Text(String::deserialize(value.clone()).map_err(plain)?)
        }
        Kind::Number(_) | Kind::Count { .. } => {
            Raw::Quantity(Quantity::deserialize(value.clone()).map_err(plain)?)
        }
        Kind::Choice(names) => Raw::Text(
            de::DeserializeSeed::deserialize(Choice(names), value.clone()).map_err(plain)?,
        ),
        Kind::Table(_) | Kind::Repeated(_) => Raw::Rows(
            serde_path_to_error::deserialize(value.clone()).map_err(|e| {
                let path = e.path().to_string();
                fail(path, e.inner().message().to_string())
            })?,
        ),
    })
}

/// The value of a key in SI units, checked against its kind.
fn convert(k: &Key, raw: Raw) -> Result<Value, ScenarioError> {
    match (raw, k.kind) {
        (Raw::Rows(rows), Kind::Table(columns)) => {
            let field = k.dotted();
            let mut out = Vec::with_capacity(rows.len());
            for (i, row) in rows.iter().enumerate() {
                if row.len() != columns.len() {
                    return Err(schema_error(format!(
                        "{field}[{i}]: expected {}, found {} value{}",
                        schema::row_shape(columns),
                        row.len(),
                        if row.len() == 1 { "" } else { "s" }
                    )));
                }
                let mut cells = Vec::with_capacity(row.len());
                for (j, (q, c)) in row.iter().zip(columns).enumerate() {
                    cells.push(q.to_si(&format!("{field}[{i}][{j}]"), c.dim)?);
                }
                out.push(cells);
            }
            Ok(Value::Table(out))
        }
        (Raw::Rows(_), _) => Err(schema_error(format!(
            "{}: an array is not accepted",
            k.dotted()
        ))),
        (Raw::Quantity(q), Kind::Count { min, max }) => {
            let x = q.to_si(&k.dotted(), Dim::Dimensionless)?;
            schema::check_count(&k.dotted(), x, min, max)?;
            Ok(Value::Number(x))
        }
        (Raw::Quantity(q), _) => Ok(Value::Number(q.to_si(&k.dotted(), k.dim())?)),
        (Raw::Text(t), _) => Ok(Value::Text(t)),
    }
}

/// The value as the user wrote it, for conflict messages.
fn raw_text(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => fmt_num(*i as f64),
        toml::Value::Float(x) => fmt_num(*x),
        other => other.to_string(),
    }
}

/// Names of the keys given among `keys` (for conflict messages).
fn given<'a>(section: Option<&toml::Table>, keys: &[&'a str]) -> Vec<&'a str> {
    keys.iter()
        .copied()
        .filter(|k| section.is_some_and(|s| s.contains_key(*k)))
        .collect()
}

/// `singular` for one key, `plural` for several.
fn verb<'a>(keys: &[&str], singular: &'a str, plural: &'a str) -> &'a str {
    if keys.len() == 1 { singular } else { plural }
}

fn join_keys(keys: &[&str]) -> String {
    keys.join(", ")
}

fn section<'a>(table: &'a toml::Table, name: &str) -> Option<&'a toml::Table> {
    table.get(name).and_then(toml::Value::as_table)
}

/// The keys of a section that cannot be combined, with the messages of each case.
fn check_conflicts(table: &toml::Table, name: &str) -> Result<(), ScenarioError> {
    let sec = section(table, name);
    let text = |key: &str| {
        sec.and_then(|s| s.get(key))
            .and_then(toml::Value::as_str)
            .map(str::to_string)
    };
    match name {
        "geometry" => {
            if let Some(s) = sec
                && let (Some(c), Some(r)) = (s.get("confinement"), s.get("channel_radius"))
            {
                return Err(schema_error(format!(
                    "geometry: give either confinement (c = R_0/R - 1) or channel_radius, not \
                     both (found confinement = {} and channel_radius = {:?})",
                    raw_text(c),
                    raw_text(r)
                )));
            }
        }
        "material" => {
            let law = text("chi_law");
            let law_text = match law.as_deref() {
                None => "chi_law is \"two-state\" (the default)",
                Some("afroze") => "chi_law = \"afroze\"",
                Some(_) => "chi_law = \"two-state\"",
            };
            let afroze = given(sec, &["afroze_a0", "afroze_b0", "afroze_a1", "afroze_b1"]);
            let two_state = given(sec, &["chi_cold", "chi_hot"]);
            if law.as_deref() == Some("afroze") {
                if !two_state.is_empty() {
                    return Err(schema_error(format!(
                        "material: {} only {} to chi_law = \"two-state\", but {law_text} \
                         (which uses afroze_a0, afroze_b0, afroze_a1, afroze_b1); remove {}",
                        join_keys(&two_state),
                        verb(&two_state, "applies", "apply"),
                        verb(&two_state, "it", "them"),
                    )));
                }
            } else if !afroze.is_empty() {
                return Err(schema_error(format!(
                    "material: {} only {} to chi_law = \"afroze\", but {law_text}; \
                     set chi_law = \"afroze\" or remove {}",
                    join_keys(&afroze),
                    verb(&afroze, "applies", "apply"),
                    verb(&afroze, "it", "them"),
                )));
            }
        }
        "friction" => {
            let ratchet = given(sec, &RATCHET_KEYS);
            match given(sec, &EXPLICIT_KEYS).as_slice() {
                [_, _] if !ratchet.is_empty() => {
                    return Err(schema_error(format!(
                        "friction: {} {} the ratchet law (eqs. 4.1-4.2) and cannot be combined \
                         with explicit mu_plus/mu_minus; remove one or the other",
                        join_keys(&ratchet),
                        verb(&ratchet, "sets", "set"),
                    )));
                }
                [has] => {
                    let missing = if *has == "mu_plus" {
                        "mu_minus"
                    } else {
                        "mu_plus"
                    };
                    return Err(schema_error(format!(
                        "friction: {has} is given without {missing}; give both (explicit \
                         coefficients) or neither (ratchet law from s_over_w, eqs. 4.1-4.2)"
                    )));
                }
                _ => {}
            }
        }
        "schedule" => {
            let chosen = text("waveform");
            let waveform = chosen.as_deref().unwrap_or("square");
            let uses = |w: &str, key: &str| match schema::key("schedule", key).map(|k| k.applies) {
                Some(Applies::When { values, .. }) => values.contains(&w),
                _ => true,
            };
            let own: Vec<&str> = schema::keys_of("schedule")
                .into_iter()
                .filter(|k| {
                    matches!(
                        schema::key("schedule", k).map(|k| k.applies),
                        Some(Applies::When { .. })
                    ) && uses(waveform, k)
                })
                .collect();
            let foreign: Vec<&str> = schema::keys_of("schedule")
                .into_iter()
                .filter(|k| sec.is_some_and(|s| s.contains_key(*k)) && !uses(waveform, k))
                .collect();
            if !foreign.is_empty() {
                let chosen = if chosen.is_some() {
                    format!("waveform = \"{waveform}\"")
                } else {
                    format!("waveform \"{waveform}\" (the default)")
                };
                let names = match schema::key("schedule", "waveform").map(|k| k.kind) {
                    Some(Kind::Choice(names)) => names,
                    _ => &[],
                };
                let owners = names
                    .iter()
                    .filter(|w| foreign.iter().any(|k| uses(w, k)))
                    .map(|w| format!("\"{w}\""))
                    .collect::<Vec<_>>()
                    .join(" or ");
                return Err(schema_error(format!(
                    "schedule: {keys} {does} not apply to {chosen}, which takes waveform, \
                     cycles, {own}; {keys} {belong} to waveform = {owners}",
                    keys = join_keys(&foreign),
                    does = verb(&foreign, "does", "do"),
                    belong = verb(&foreign, "belongs", "belong"),
                    own = join_keys(&own),
                )));
            }
            if waveform == "table" && !sec.is_some_and(|s| s.contains_key("table")) {
                return Err(schema_error(
                    "schedule.table is required when waveform = \"table\": give one period as \
                     [time, temperature] pairs, e.g. table = [[\"0 min\", \"42 degC\"], \
                     [\"2 min\", \"22 degC\"], [\"8 min\", \"42 degC\"]]",
                ));
            }
        }
        _ => {}
    }
    Ok(())
}

/// Reads the keys of a parsed (and overridden) table: unknown sections and keys are rejected
/// with the list of valid keys, a wrong value type names the dotted key, keys that cannot be
/// combined are named, and quantities are converted to SI. Does not fill in defaults or run
/// the range checks.
pub fn read_table(table: &toml::Table) -> Result<Given, ScenarioError> {
    check_keys(table)?;
    let mut raws = Vec::new();
    for k in schema::KEYS {
        let value = if k.section.is_empty() {
            table.get(k.name)
        } else {
            section(table, k.section).and_then(|s| s.get(k.name))
        };
        if let Some(v) = value {
            raws.push((k, read_raw(k, v)?));
        }
    }
    let mut given = Given::default();
    let mut checked = String::new();
    for (k, raw) in raws {
        if k.section != checked {
            checked = k.section.to_string();
            check_conflicts(table, k.section)?;
        }
        given.insert(k, convert(k, raw)?);
    }
    for s in schema::sections() {
        check_conflicts(table, s)?;
    }
    Ok(given)
}

fn type_name(value: &toml::Value) -> &'static str {
    match value {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a float",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date-time",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// Rejects unknown sections and keys (and sections that are not tables) before reading values.
fn check_keys(table: &toml::Table) -> Result<(), ScenarioError> {
    let top = schema::top_level();
    let sections = schema::sections();
    for (key, value) in table {
        if !top.contains(&key.as_str()) {
            return Err(schema::unknown_key(key));
        }
        if !sections.contains(&key.as_str()) {
            continue; // name, description: type-checked with the values
        }
        let toml::Value::Table(section) = value else {
            return Err(schema_error(format!(
                "`{key}` must be a table (a [{key}] section), found {}",
                type_name(value)
            )));
        };
        let fields = schema::keys_of(key);
        for sub in section.keys() {
            if !fields.contains(&sub.as_str()) {
                return Err(schema::unknown_key(&format!("{key}.{sub}")));
            }
        }
    }
    Ok(())
}

// ------------------------------------------------------------------------------------------------
// Parsing, overrides, loading
// ------------------------------------------------------------------------------------------------

/// 1-based line and column (in characters) of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// Parses TOML text into a table; syntax errors carry `source` and a 1-based line and column.
pub fn parse_toml(text: &str, source: &str) -> Result<toml::Table, ScenarioError> {
    text.parse::<toml::Table>().map_err(|e| {
        let (line, column) = line_column(text, e.span().map_or(0, |s| s.start));
        let mut message = e.message().trim().replace('\n', " ");
        if message.contains("must be quoted") {
            message.push_str(" (a quantity with a unit is a string: write e.g. \"0.8 cm\")");
        }
        ScenarioError::Syntax {
            source_name: source.to_string(),
            line,
            column,
            message,
        }
    })
}

/// Reads an override value: as a TOML value if it is one (`0`, `0.5`, `"x"`, `[1, 2]`, `true`),
/// otherwise as a plain string (`3 min`, `esdirk34`).
fn override_value(text: &str) -> toml::Value {
    if let Ok(mut table) = format!("v = {text}").parse::<toml::Table>()
        && table.len() == 1
        && let Some(value) = table.remove("v")
    {
        return value;
    }
    toml::Value::String(text.to_string())
}

/// The ratchet law's keys (eqs. 4.1-4.2) and the explicit coefficients: a file gives one set or
/// the other, never both.
const RATCHET_KEYS: [&str; 5] = ["mu_inf", "mu_bar", "b", "c0", "s_over_w"];
const EXPLICIT_KEYS: [&str; 2] = ["mu_plus", "mu_minus"];

/// The keys of the same section that `section.key` excludes ([`schema::Key::exclusive`]):
/// confinement and channel_radius exclude each other, as do the ratchet keys and
/// mu_plus/mu_minus.
pub fn exclusive_with(section: &str, key: &str) -> &'static [&'static str] {
    schema::key(section, key).map_or(&[], |k| k.exclusive)
}

/// A key of the scenario text that an override of an exclusive key removed, e.g.
/// `geometry.channel_radius = "0.3 cm"` replaced by `--set geometry.confinement=0.25`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Replaced {
    /// The key the override sets (`geometry.confinement`).
    pub key: String,
    /// The key it removed (`geometry.channel_radius`) and that key's value in the text.
    pub removed: String,
    pub removed_value: String,
    /// The earlier override that had set the removed key (`geometry.channel_radius=0.3 cm`),
    /// or None when the value was the scenario text's.
    pub removed_override: Option<String>,
}

impl fmt::Display for Replaced {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} replaces {} = {}",
            self.key, self.removed, self.removed_value
        )
    }
}

/// Applies command-line overrides to a parsed scenario table.
///
/// Each override is `dotted.key=value`, e.g. `friction.s_over_w=0`, `schedule.t_cold=3 min`,
/// `numerics.solver=esdirk34`, `name=foo`. The value is read as TOML if it parses as a TOML value
/// and as a plain string otherwise. Missing sections are created. An empty value
/// (`friction.s_over_w=`) removes the key, so that its default applies. Unknown keys are not
/// detected here but by the schema check that follows, with the same message as in a file.
///
/// Setting one of two exclusive keys removes the other ([`exclusive_with`]): `--set
/// geometry.confinement=0.25` on a file that gives `channel_radius` uses c = 0.25, and
/// `--set friction.mu_plus=...` drops the ratchet keys. [`apply_overrides_noting`] also returns
/// what was removed.
pub fn apply_overrides(table: &mut toml::Table, overrides: &[String]) -> Result<(), ScenarioError> {
    apply_overrides_noting(table, overrides).map(|_| ())
}

/// [`apply_overrides`], returning the keys of the table that overrides of exclusive keys removed.
pub fn apply_overrides_noting(
    table: &mut toml::Table,
    overrides: &[String],
) -> Result<Vec<Replaced>, ScenarioError> {
    let mut replaced = Vec::new();
    // the dotted key each override set so far, with its text: a key an earlier override set and
    // a later one removes came from the command line, not from the scenario text
    let mut set_by: Vec<(String, &String)> = Vec::new();
    for text in overrides {
        let fail = |message: String| ScenarioError::Override {
            text: text.clone(),
            message,
        };
        let Some((key, value)) = text.split_once('=') else {
            return Err(fail(
                "expected `section.key=value`, e.g. `friction.s_over_w=0.3` or \
                 `schedule.t_cold=3 min`"
                    .to_string(),
            ));
        };
        let path: Vec<&str> = key.split('.').map(str::trim).collect();
        if path.iter().any(|p| p.is_empty()) {
            return Err(fail(format!(
                "the key {:?} has an empty part; expected `section.key=value`",
                key.trim()
            )));
        }
        let value = value.trim();
        let Some((last, parents)) = path.split_last() else {
            return Err(fail("empty key".to_string()));
        };
        let mut current = &mut *table;
        for (depth, part) in parents.iter().enumerate() {
            let entry = current
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            let found = type_name(entry);
            let toml::Value::Table(next) = entry else {
                return Err(fail(format!(
                    "`{}` holds {found}, not a section, so `{}` cannot be set",
                    path[..=depth].join("."),
                    path.join(".")
                )));
            };
            current = next;
        }
        if value.is_empty() {
            current.remove(*last);
        } else {
            if let [section] = parents {
                for other in exclusive_with(section, last) {
                    if let Some(v) = current.remove(*other) {
                        let removed = format!("{section}.{other}");
                        let removed_override = set_by
                            .iter()
                            .rev()
                            .find(|(k, _)| *k == removed)
                            .map(|(_, t)| t.trim().to_string());
                        replaced.push(Replaced {
                            key: path.join("."),
                            removed,
                            removed_value: v.to_string(),
                            removed_override,
                        });
                    }
                }
            }
            let mut parsed = override_value(value);
            // a table through --set would replace a whole section (or a table key) silently,
            // dropping every key it does not repeat: refused, keys are set one by one
            if parsed.is_table() || current.get(*last).is_some_and(toml::Value::is_table) {
                return Err(fail(format!(
                    "`{}` is a section: --set takes one key at a time (e.g. `{}.KEY=VALUE`), \
                     never a table, which would replace the whole section",
                    path.join("."),
                    path.join(".")
                )));
            }
            // `name=2024` means the string "2024".
            if parents.is_empty() && matches!(*last, "name" | "description") && !parsed.is_str() {
                parsed = toml::Value::String(value.to_string());
            }
            current.insert(last.to_string(), parsed);
            set_by.push((path.join("."), text));
        }
    }
    Ok(replaced)
}

/// Parses a scenario from TOML text, applies `overrides` (see [`apply_overrides`]), resolves
/// units and defaults, and validates it. `source` names the text in syntax errors (a path or
/// "embedded default").
pub fn load_scenario(
    text: &str,
    source: &str,
    overrides: &[String],
) -> Result<Scenario, ScenarioError> {
    let mut table = parse_toml(text, source)?;
    apply_overrides(&mut table, overrides)?;
    scenario_from_table(table)
}

/// Schema check, resolution and validation of an already parsed (and overridden) table.
pub fn scenario_from_table(table: toml::Table) -> Result<Scenario, ScenarioError> {
    let given = read_table(&table)?;
    let scenario = schema::resolve(&given)?;
    validate::validate(&scenario)?;
    Ok(scenario)
}

/// Parses and validates a scenario from TOML text (no overrides).
pub fn parse_scenario_str(text: &str, source: &str) -> Result<Scenario, ScenarioError> {
    load_scenario(text, source, &[])
}

/// Reads a scenario file, applies overrides and validates it. Returns the scenario and the file
/// text (to be stored with the results).
pub fn load_scenario_file(
    path: &Path,
    overrides: &[String],
) -> Result<(Scenario, String), ScenarioError> {
    let source = super::ScenarioSource::file(path)?;
    let (scenario, _) = source.scenario(overrides)?;
    Ok((scenario, source.text))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_characters() {
        let text = "a = 1\nb = \"é\" x\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        // byte 14 is the space after the closing quote ("é" is two bytes).
        assert_eq!(line_column(text, 14), (2, 8));
        assert_eq!(line_column(text, 1000), (3, 1));
        // Inside a multi-byte character: rounds down to its start.
        assert_eq!(line_column(text, 12), (2, 6));
    }

    #[test]
    fn override_values() {
        assert_eq!(override_value("0"), toml::Value::Integer(0));
        assert_eq!(override_value("0.5"), toml::Value::Float(0.5));
        assert_eq!(override_value("\"x\""), toml::Value::String("x".into()));
        assert_eq!(override_value("3 min"), toml::Value::String("3 min".into()));
        assert_eq!(
            override_value("esdirk34"),
            toml::Value::String("esdirk34".into())
        );
        assert_eq!(
            override_value("1\nw = 2"),
            toml::Value::String("1\nw = 2".into())
        );
        assert!(matches!(override_value("[1, 2]"), toml::Value::Array(_)));
    }

    #[test]
    fn suggestions() {
        assert_eq!(
            schema::suggestion("mu_pluss", &schema::keys_of("friction")),
            Some("mu_plus".into())
        );
        assert_eq!(
            schema::suggestion("zzzzzz", &schema::keys_of("friction")),
            None
        );
        assert_eq!(
            schema::suggestion("frction", &schema::top_level()),
            Some("friction".into())
        );
    }

    #[test]
    fn toml_floats_round_trip() {
        for x in [
            0.0028,
            3e-29,
            1e-8,
            158000.0,
            315.15,
            -0.0569,
            1e300,
            5e-324,
            0.1 + 0.2,
        ] {
            let text = format!("v = {}", schema::toml_float(x));
            let t: toml::Table = text.parse().unwrap();
            assert_eq!(t["v"].as_float(), Some(x), "{text}");
        }
    }
}
