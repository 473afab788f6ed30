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

/// `singular` for one key, `plural` for several.
fn verb<'a>(n: usize, singular: &'a str, plural: &'a str) -> &'a str {
    if n == 1 { singular } else { plural }
}

fn join_names(keys: &[&Key]) -> String {
    keys.iter().map(|k| k.name).collect::<Vec<_>>().join(", ")
}

fn section<'a>(table: &'a toml::Table, name: &str) -> Option<&'a toml::Table> {
    table.get(name).and_then(toml::Value::as_table)
}

/// The value of a choice key as given, or its default; and whether that is the default.
fn chosen(sec: Option<&toml::Table>, k: &Key) -> (String, bool) {
    let default = match k.default {
        schema::Default::Text(t) => t,
        _ => "",
    };
    let value = sec
        .and_then(|s| s.get(k.name))
        .and_then(toml::Value::as_str)
        .unwrap_or(default);
    (value.to_string(), value == default)
}

/// The keys of a section that cannot be combined, with their messages, all from the schema:
/// the two sides of an exclusive pair ([`Key::exclusive`], [`Applies::Alternative`]) given
/// together or a side without a default given in part, keys given that do not apply to the
/// section's choice ([`Applies::When`]), and a key without a default that the choice needs.
fn check_conflicts(table: &toml::Table, name: &str) -> Result<(), ScenarioError> {
    let sec = section(table, name);
    let keys: Vec<&'static Key> = schema::KEYS.iter().filter(|k| k.section == name).collect();
    let given = |k: &Key| sec.is_some_and(|s| s.contains_key(k.name));
    let found = |ks: &[&Key]| {
        ks.iter()
            .filter_map(|k| Some((k.name, sec?.get(k.name)?)))
            .map(|(n, v)| match v {
                toml::Value::String(t) => format!("{n} = {t:?}"),
                v => format!("{n} = {}", raw_text(v)),
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    // exclusive pairs: each side is the keys excluding the same partners
    for (i, k) in keys.iter().enumerate() {
        let Applies::Alternative { side, .. } = k.applies else {
            continue;
        };
        if keys[..i].iter().any(|o| o.exclusive == k.exclusive) {
            continue; // the side is handled at its first key
        }
        let mine: Vec<&Key> = keys
            .iter()
            .copied()
            .filter(|o| o.exclusive == k.exclusive)
            .collect();
        let theirs: Vec<&Key> = keys
            .iter()
            .copied()
            .filter(|o| k.exclusive.contains(&o.name))
            .collect();
        let Some(Applies::Alternative {
            side: other_side, ..
        }) = theirs.first().map(|o| o.applies)
        else {
            continue;
        };
        // a side whose keys have no default needs all of them once one is given
        for (ks, what, other) in [(&mine, side, other_side), (&theirs, other_side, side)] {
            let has: Vec<&Key> = ks.iter().copied().filter(|o| given(o)).collect();
            let missing: Vec<&Key> = ks.iter().copied().filter(|o| !given(o)).collect();
            if ks
                .iter()
                .all(|o| matches!(o.default, schema::Default::None))
                && !has.is_empty()
                && !missing.is_empty()
            {
                return Err(schema_error(format!(
                    "{name}: {} {} given without {}; give {} ({what}) or neither ({other})",
                    join_names(&has),
                    verb(has.len(), "is", "are"),
                    join_names(&missing),
                    if ks.len() == 2 { "both" } else { "all" },
                )));
            }
        }
        let has_mine: Vec<&Key> = mine.iter().copied().filter(|o| given(o)).collect();
        let has_theirs: Vec<&Key> = theirs.iter().copied().filter(|o| given(o)).collect();
        if i < keys
            .iter()
            .position(|o| o.name == theirs[0].name)
            .unwrap_or(0)
            && !has_mine.is_empty()
            && !has_theirs.is_empty()
        {
            return Err(schema_error(format!(
                "{name}: give either {} ({side}) or {} ({other_side}), not both (found {} and \
                 {}); remove one or the other",
                join_names(&mine),
                join_names(&theirs),
                found(&has_mine),
                found(&has_theirs),
            )));
        }
    }
    // keys that apply to one value of a choice
    for sel in &keys {
        let Kind::Choice(names) = sel.kind else {
            continue;
        };
        let dependent: Vec<(&Key, &[&str])> = keys
            .iter()
            .filter_map(|k| match k.applies {
                Applies::When { key, values } if key == sel.name => Some((*k, values)),
                _ => None,
            })
            .collect();
        if dependent.is_empty() {
            continue;
        }
        let (value, is_default) = chosen(sec, sel);
        let default = if is_default { " (the default)" } else { "" };
        let foreign: Vec<&Key> = dependent
            .iter()
            .filter(|(k, values)| given(k) && !values.contains(&value.as_str()))
            .map(|(k, _)| *k)
            .collect();
        let own: Vec<&Key> = dependent
            .iter()
            .filter(|(_, values)| values.contains(&value.as_str()))
            .map(|(k, _)| *k)
            .collect();
        if !foreign.is_empty() {
            let owners = names
                .iter()
                .filter(|w| {
                    dependent.iter().any(|(k, values)| {
                        foreign.iter().any(|f| std::ptr::eq(*f, *k)) && values.contains(w)
                    })
                })
                .map(|w| format!("\"{w}\""))
                .collect::<Vec<_>>()
                .join(" or ");
            let uses = if own.is_empty() {
                String::new()
            } else {
                format!(", which uses {}", join_names(&own))
            };
            return Err(schema_error(format!(
                "{name}: {} only {} to {sel} = {owners}, but {sel} = \"{value}\"{default}{uses}; \
                 set {sel} = {owners} or remove {}",
                join_names(&foreign),
                verb(foreign.len(), "applies", "apply"),
                verb(foreign.len(), "it", "them"),
                sel = sel.name,
            )));
        }
        if let Some(k) = own
            .iter()
            .find(|k| matches!(k.default, schema::Default::None) && !given(k))
        {
            let doc = k.doc.trim_end_matches('.');
            let mut doc = doc.to_string();
            if let Some(first) = doc.get(..1) {
                doc.replace_range(..1, &first.to_lowercase());
            }
            let example = if k.example.is_empty() {
                String::new()
            } else {
                format!(", e.g. {} = {}", k.name, k.example)
            };
            return Err(schema_error(format!(
                "{} is required when {} = \"{value}\": give {doc}{example}",
                k.dotted(),
                sel.name
            )));
        }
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
/// `--set friction.mu_plus=...` drops the ratchet keys. Setting (or removing) a choice removes
/// the keys that only apply to its other values ([`Applies::When`]): `--set
/// schedule.waveform=sine` drops t_cold, t_hot and t_ramp, and the sine's period takes its
/// default. [`apply_overrides_noting`] also returns what was removed.
pub fn apply_overrides(table: &mut toml::Table, overrides: &[String]) -> Result<(), ScenarioError> {
    apply_overrides_noting(table, overrides).map(|_| ())
}

/// [`apply_overrides`], returning the keys of the table that overrides of exclusive keys (and of
/// choices) removed.
pub fn apply_overrides_noting(
    table: &mut toml::Table,
    overrides: &[String],
) -> Result<Vec<Replaced>, ScenarioError> {
    let mut noted = Noted::default();
    for text in overrides {
        let Some((key, value)) = text.split_once('=') else {
            return Err(ScenarioError::Override {
                text: text.clone(),
                message: "expected `section.key=value`, e.g. `friction.s_over_w=0.3` or \
                          `schedule.t_cold=3 min`"
                    .to_string(),
            });
        };
        let value = value.trim();
        let parsed = (!value.is_empty()).then(|| (override_value(value), value));
        set_in_table(table, key, parsed, text, &mut noted)?;
    }
    Ok(noted.replaced)
}

/// What overrides removed so far, and the dotted key each override set with its text: a key an
/// earlier override set and a later one removes came from the command line, not from the
/// scenario text.
#[derive(Default)]
struct Noted {
    replaced: Vec<Replaced>,
    set_by: Vec<(String, String)>,
}

impl Noted {
    fn removed(&mut self, key: &str, removed: String, value: &toml::Value) {
        let removed_override = self
            .set_by
            .iter()
            .rev()
            .find(|(k, _)| *k == removed)
            .map(|(_, t)| t.trim().to_string());
        self.replaced.push(Replaced {
            key: key.to_string(),
            removed,
            removed_value: value.to_string(),
            removed_override,
        });
    }
}

/// Sets (`Some((value, its text))`) or removes (`None`) the dotted `key` of `table`, as one
/// `--set` does; `text` is the override as written, for errors. Setting one of two exclusive
/// keys removes the other side's keys ([`exclusive_with`]); setting or removing a choice removes
/// the keys that only apply to its other values ([`Applies::When`]).
fn set_in_table(
    table: &mut toml::Table,
    key: &str,
    value: Option<(toml::Value, &str)>,
    text: &str,
    noted: &mut Noted,
) -> Result<(), ScenarioError> {
    let fail = |message: String| ScenarioError::Override {
        text: text.to_string(),
        message,
    };
    let path: Vec<&str> = key.split('.').map(str::trim).collect();
    if path.iter().any(|p| p.is_empty()) {
        return Err(fail(format!(
            "the key {:?} has an empty part; expected `section.key=value`",
            key.trim()
        )));
    }
    let Some((last, parents)) = path.split_last() else {
        return Err(fail("empty key".to_string()));
    };
    let dotted = path.join(".");
    let mut current = &mut *table;
    for (depth, part) in parents.iter().enumerate() {
        let entry = current
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let found = type_name(entry);
        let toml::Value::Table(next) = entry else {
            return Err(fail(format!(
                "`{}` holds {found}, not a section, so `{dotted}` cannot be set",
                path[..=depth].join(".")
            )));
        };
        current = next;
    }
    let declared = match parents {
        [section] => schema::key(section, last),
        _ => None,
    };
    // a choice set or removed: the keys of its other values go (the chosen value's stay)
    if let Some(
        k @ Key {
            kind: Kind::Choice(_),
            ..
        },
    ) = declared
    {
        let new = match &value {
            Some((v, _)) => v.as_str().map(str::to_string),
            None => Some(chosen(None, k).0),
        };
        if let Some(new) = new {
            for dep in schema::KEYS.iter().filter(|d| d.section == k.section) {
                if let Applies::When { key: sel, values } = dep.applies
                    && sel == k.name
                    && !values.contains(&new.as_str())
                    && let Some(v) = current.remove(dep.name)
                {
                    noted.removed(&dotted, dep.dotted(), &v);
                }
            }
        }
    }
    let Some((mut parsed, raw)) = value else {
        current.remove(*last);
        return Ok(());
    };
    if let [section] = parents {
        for other in exclusive_with(section, last) {
            if let Some(v) = current.remove(*other) {
                noted.removed(&dotted, format!("{section}.{other}"), &v);
            }
        }
    }
    // a table through --set would replace a whole section (or a table key) silently,
    // dropping every key it does not repeat: refused, keys are set one by one
    if parsed.is_table() || current.get(*last).is_some_and(toml::Value::is_table) {
        return Err(fail(format!(
            "`{dotted}` is a section: --set takes one key at a time (e.g. `{dotted}.KEY=VALUE`), \
             never a table, which would replace the whole section"
        )));
    }
    // `name=2024` means the string "2024".
    if parents.is_empty() && matches!(*last, "name" | "description") && !parsed.is_str() {
        parsed = toml::Value::String(raw.to_string());
    }
    current.insert(last.to_string(), parsed);
    noted.set_by.push((dotted, text.to_string()));
    Ok(())
}

// ------------------------------------------------------------------------------------------------
// The typed set: the same resolution as a file's `--set`
// ------------------------------------------------------------------------------------------------

/// A typed value as the TOML value a `--set` of its text reads: a text as the override text it
/// is (`"3 min"`, `"0.25"`, `"sine"`), a whole number as an integer, any other number as a float,
/// a table as an array of rows. `None`: an empty text, which removes the key.
fn toml_of(value: &Value) -> Option<(toml::Value, String)> {
    Some(match value {
        Value::Text(t) => {
            let t = t.trim();
            if t.is_empty() {
                return None;
            }
            (override_value(t), t.to_string())
        }
        // NaN's text is no TOML number: read as a --set of "NaN" reads it (a unit error)
        Value::Number(x) if x.is_nan() => {
            let t = crate::format::shortest(*x);
            (override_value(&t), t)
        }
        Value::Number(x) => (number(*x), crate::format::shortest(*x)),
        Value::Table(rows) => {
            let rows = rows
                .iter()
                .map(|r| toml::Value::Array(r.iter().map(|x| toml::Value::Float(*x)).collect()))
                .collect();
            let v = toml::Value::Array(rows);
            let text = v.to_string();
            (v, text)
        }
    })
}

impl Value {
    /// The text of a `--set KEY=TEXT` that reads back as exactly this value (what
    /// [`Scenario::with`] reads it as): a text trimmed as given (empty: `KEY=`, which removes
    /// the key), a number in its shortest exact form, a table as a TOML array of rows.
    pub fn set_text(&self) -> String {
        toml_of(self).map(|(_, text)| text).unwrap_or_default()
    }
}

/// A number as TOML reads its shortest text ([`crate::format::shortest`]): whole numbers below
/// 1e15 are integers (`-0` too, which reads as 0).
fn number(x: f64) -> toml::Value {
    if x.fract() == 0.0 && x.abs() < 1e15 {
        toml::Value::Integer(x as i64)
    } else {
        toml::Value::Float(x)
    }
}

/// The table of a resolved scenario: every key it uses, with its value in SI units (what the
/// resolved TOML writes, as values rather than text).
fn table_of(s: &Scenario) -> toml::Table {
    let mut table = toml::Table::new();
    for k in schema::KEYS {
        let Some(v) = (k.get)(s) else { continue };
        let v = match (k.kind, v) {
            (_, Value::Text(t)) => toml::Value::String(t),
            (Kind::Count { .. }, Value::Number(x)) => number(x),
            (_, Value::Number(x)) => toml::Value::Float(x),
            (_, v @ Value::Table(_)) => match toml_of(&v) {
                Some((v, _)) => v,
                None => continue,
            },
        };
        if k.section.is_empty() {
            table.insert(k.name.to_string(), v);
        } else if let toml::Value::Table(sec) = table
            .entry(k.section.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        {
            sec.insert(k.name.to_string(), v);
        }
    }
    table
}

impl Scenario {
    /// The table of this scenario with `values` set, in order, as `--set` overrides.
    fn table_with(&self, values: &[(&str, Value)]) -> Result<toml::Table, ScenarioError> {
        let mut table = table_of(self);
        let mut noted = Noted::default();
        for (key, value) in values {
            let parsed = toml_of(value);
            let text = format!("{key}={}", parsed.as_ref().map_or("", |(_, t)| t.as_str()));
            set_in_table(
                &mut table,
                key,
                parsed.as_ref().map(|(v, t)| (v.clone(), t.as_str())),
                &text,
                &mut noted,
            )?;
        }
        Ok(table)
    }

    /// This scenario with `values` set, in order, and validated: the same scenario, and the
    /// same first error, as `--set` overrides of the values' texts on the file this scenario
    /// came from (tests/scenario_schema.rs). A number is in SI units; a text is read as the
    /// text of a `--set` (`"3 min"`, `"0.25"`, `"sine"`; empty removes the key, so its default
    /// applies). Setting one of two exclusive keys switches to it (`geometry.confinement`
    /// replaces `channel_radius`; `friction.mu_plus` switches to explicit coefficients, so set
    /// `friction.mu_minus` too); a choice switches the variant and the keys it adds take their
    /// defaults (`schedule.waveform = "sine"`: the period of 8 min), exactly as in a file.
    pub fn with(&self, values: &[(&str, Value)]) -> Result<Scenario, ScenarioError> {
        scenario_from_table(self.table_with(values)?)
    }

    /// Sets one dotted key as [`Scenario::with`] does, checking the key's declared range and
    /// the file's rules for which keys go together (a key of a pair needs its partner:
    /// `friction.mu_plus` alone on a ratchet scenario is refused, so set the pair with `with`),
    /// but not the range checks between keys (those are [`validate::validate`]'s: call it, or
    /// use `with`, when every key is set). Errors name the key: unknown (with the same "did you
    /// mean" as in a file), not applying to the scenario's choice, or out of its range.
    pub fn set(&mut self, dotted: &str, value: impl Into<Value>) -> Result<(), ScenarioError> {
        let table = self.table_with(&[(dotted, value.into())])?;
        let s = schema::resolve(&read_table(&table)?)?;
        if let Some(k) = schema::lookup(dotted) {
            validate::check_declared(&s, k)?;
        }
        *self = s;
        Ok(())
    }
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

    /// `Value::set_text` is the `--set` text that gives the scenario `with` gives, for each
    /// kind of value: a number, a unit string, an empty text (the key's default), a table.
    #[test]
    fn set_text_reads_back_as_with() {
        let base = Scenario::embedded_default();
        let cases: [&[(&str, Value)]; 4] = [
            &[("friction.s_over_w", Value::Number(0.3))],
            &[("schedule.t_cold", "3 min".into())],
            &[
                ("friction.stick", "regularised".into()),
                ("friction.v_eps", "".into()),
            ],
            &[
                ("schedule.waveform", "table".into()),
                (
                    "schedule.table",
                    Value::Table(vec![
                        vec![0.0, 295.15],
                        vec![240.0, 315.15],
                        vec![480.0, 295.15],
                    ]),
                ),
            ],
        ];
        for values in cases {
            let typed = base.with(values).unwrap();
            let texts: Vec<String> = values
                .iter()
                .map(|(k, v)| format!("{k}={}", v.set_text()))
                .collect();
            let set =
                load_scenario(super::super::DEFAULT_SCENARIO_TOML, "default", &texts).unwrap();
            assert_eq!(typed, set, "{texts:?}");
            assert_ne!(typed, base, "{texts:?} changed nothing");
        }
        assert_eq!(Value::Text(" ".into()).set_text(), "");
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
