//! The scenario schema, declared once: every key of a scenario file is one [`Key`] of [`KEYS`]
//! (its section, name, kind and unit dimension, default, valid range, doc line, exclusive
//! partners, the schema version that added it, and how it reads and writes the resolved
//! [`Scenario`]).
//!
//! Everything else is driven by this table: the sections and keys a file may hold (and the
//! "did you mean" suggestions, src/scenario/file.rs), the defaults, the simple range checks of
//! src/scenario/validate.rs and their messages, the resolved TOML of `gelcrawl scenario` (which
//! is also the sweep-resume hash's text, src/sweep/row.rs), the key table of docs/scenario.md,
//! the JSON schema of a scenario file (`gelcrawl scenario --json-schema`), and the typed
//! [`Scenario::set`] / [`Scenario::get`]. Adding a key: docs/testing.md, "Adding a scenario key".
//!
//! Import order inside `scenario/` (one direction only): `error` <- `schema` <- `validate` <-
//! `file` <- `source`; the resolved types live in `scenario/mod.rs`.

use std::fmt::Write as _;

use super::error::{ScenarioError, fmt_num, schema, with_unit};
use super::{
    ChiLaw, Conduction, Confinement, FrictionLaw, OnTimeout, Protocol, Scenario, Schedule,
    SolverKind, StickLaw, Waveform,
};
use crate::units::{Dim, parse_quantity};

/// The schema version: keys added later carry their version in [`Key::since`]. The resolved
/// TOML (and so the sweep-resume hash) omits a key with `since` > 1 while it is at its default,
/// so adding a key does not change the hash of scenarios that do not set it.
pub const SCHEMA_VERSION: u32 = 4;

/// A value of a scenario key in SI units (the typed form of a `--set` override).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number in SI units (also a whole number, for counts).
    Number(f64),
    /// A string: a choice (`"sine"`), a name, a file path, or a quantity with a unit
    /// (`"3 min"`, converted to SI by [`Scenario::set`]).
    Text(String),
    /// Rows of numbers in SI units (an array of tuples such as `schedule.table`).
    Table(Vec<Vec<f64>>),
}

impl From<f64> for Value {
    fn from(x: f64) -> Value {
        Value::Number(x)
    }
}

impl From<&str> for Value {
    fn from(s: &str) -> Value {
        Value::Text(s.to_string())
    }
}

impl From<String> for Value {
    fn from(s: String) -> Value {
        Value::Text(s)
    }
}

impl Value {
    /// The number (NaN for a text or a table: the caller checked the kind).
    pub fn number(&self) -> f64 {
        match self {
            Value::Number(x) => *x,
            _ => f64::NAN,
        }
    }

    /// The text (empty for a number or a table).
    pub fn text(&self) -> &str {
        match self {
            Value::Text(s) => s,
            _ => "",
        }
    }
}

impl std::fmt::Display for Value {
    /// A number as in messages, a text quoted, a table by its size.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Number(x) => f.write_str(&fmt_num(*x)),
            Value::Text(t) => write!(f, "{t:?}"),
            Value::Table(rows) => write!(f, "a table of {} rows", rows.len()),
        }
    }
}

/// One column of a [`Kind::Table`] row.
#[derive(Debug, Clone, Copy)]
pub struct Column {
    pub name: &'static str,
    pub dim: Dim,
    /// The SI unit of the column, as written in the resolved TOML's comment.
    pub unit: &'static str,
}

/// What a key holds.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// A free string (`name`, `description`).
    Text,
    /// A number in SI units or a string with a unit of this dimension.
    Number(Dim),
    /// A whole number in `[min, max]`.
    Count { min: u64, max: u64 },
    /// One of a fixed set of strings (a categorical value).
    Choice(&'static [&'static str]),
    /// An array of rows, each a fixed tuple of quantities with units (`schedule.table`).
    Table(&'static [Column]),
    /// A path to a file, relative to the scenario file (e.g. a CSV profile with these
    /// columns). For the inputs of later issues; no key of version 2 uses it.
    File {
        extension: &'static str,
        columns: &'static [Column],
    },
    /// A repeated table (`[[section]]`), each entry with these keys. For the inputs of later
    /// issues; no key of version 2 uses it.
    Repeated(&'static [Key]),
}

/// A default value as file text: a quantity with a unit or a choice, or a bare SI number.
#[derive(Debug, Clone, Copy)]
pub enum Default {
    /// No default: the key is optional (`schedule.settle_rtol`) or the alternative of one that
    /// has one (`geometry.confinement`).
    None,
    Text(&'static str),
    Number(f64),
}

/// How a key's declared range is checked (src/scenario/validate.rs runs the checks in file
/// order).
#[derive(Debug, Clone, Copy)]
pub enum Check {
    /// [`Range::check`]: the declared bounds and their message.
    Declared,
    /// A message of the key's own: `Some(what is accepted)` when the value is refused (e.g. a
    /// temperature that looks like Celsius gets a hint).
    Own(fn(f64) -> Option<String>),
    /// Checked together with other keys by src/scenario/validate.rs (`schedule.t_ramp <
    /// min(t_cold, t_hot)`); the bounds are for the docs, the JSON schema and the property test.
    WithOtherKeys,
}

/// The declared valid range of a numeric key, and how it is checked ([`Check`]). The bounds
/// are also the docs', the JSON schema's and the property test's.
#[derive(Debug, Clone, Copy)]
pub struct Range {
    pub lo: f64,
    pub hi: f64,
    pub lo_open: bool,
    pub hi_open: bool,
    pub check: Check,
}

const fn range(lo: f64, hi: f64, lo_open: bool, hi_open: bool) -> Option<Range> {
    Some(Range {
        lo,
        hi,
        lo_open,
        hi_open,
        check: Check::Declared,
    })
}

/// x > 0, finite.
const POSITIVE: Option<Range> = range(0.0, f64::INFINITY, true, true);
/// x >= 0, finite.
const NON_NEGATIVE: Option<Range> = range(0.0, f64::INFINITY, false, true);
/// any finite x.
const FINITE: Option<Range> = range(f64::NEG_INFINITY, f64::INFINITY, true, true);
/// 0 < x <= hi.
const fn positive_up_to(hi: f64) -> Option<Range> {
    range(0.0, hi, true, false)
}
/// lo <= x <= hi.
const fn closed(lo: f64, hi: f64) -> Option<Range> {
    range(lo, hi, false, false)
}
/// The bounds checked with the key's own message ([`Check::Own`]).
const fn own(
    (lo, hi): (f64, f64),
    (lo_open, hi_open): (bool, bool),
    message: fn(f64) -> Option<String>,
) -> Option<Range> {
    Some(Range {
        lo,
        hi,
        lo_open,
        hi_open,
        check: Check::Own(message),
    })
}

impl Range {
    pub fn contains(&self, x: f64) -> bool {
        x.is_finite()
            && (if self.lo_open {
                x > self.lo
            } else {
                x >= self.lo
            })
            && (if self.hi_open {
                x < self.hi
            } else {
                x <= self.hi
            })
    }

    /// What is accepted, as in the messages: `must be > 0 m`, `must be in [a, b]`, ...
    pub fn describe(&self, unit: &str) -> String {
        let (lo, hi) = (self.lo.is_finite(), self.hi.is_finite());
        let lo_op = if self.lo_open { ">" } else { ">=" };
        let hi_op = if self.hi_open { "<" } else { "<=" };
        match (lo, hi) {
            (false, false) => "must be a finite number".to_string(),
            (true, false) => format!("must be {lo_op} {}", with_unit(self.lo, unit)),
            (false, true) => format!("must be {hi_op} {}", with_unit(self.hi, unit)),
            (true, true) if !self.lo_open && !self.hi_open => format!(
                "must be in [{}, {}]",
                with_unit(self.lo, unit),
                with_unit(self.hi, unit)
            ),
            (true, true) => format!(
                "must be {lo_op} {} and {hi_op} {}",
                with_unit(self.lo, unit),
                with_unit(self.hi, unit)
            ),
        }
    }

    /// The range check of `key` with the declared message.
    pub fn check(&self, field: &str, x: f64, unit: &str) -> Result<(), ScenarioError> {
        if self.contains(x) {
            Ok(())
        } else if !x.is_finite() && self.hi.is_infinite() {
            Err(ScenarioError::Invalid {
                field: field.to_string(),
                value: with_unit(x, unit),
                range: "must be a finite number".to_string(),
            })
        } else {
            Err(ScenarioError::Invalid {
                field: field.to_string(),
                value: with_unit(x, unit),
                range: self.describe(unit),
            })
        }
    }
}

/// When a key takes part in a scenario.
#[derive(Debug, Clone, Copy)]
pub enum Applies {
    Always,
    /// Only when the choice key `key` (of the same section) has one of `values`.
    When {
        key: &'static str,
        values: &'static [&'static str],
    },
    /// One side of an exclusive pair of key sets ([`Key::exclusive`]): active when one of its
    /// side's keys is given, inactive when one of the other side's is, else `by_default`.
    Alternative {
        by_default: bool,
        /// What this side is, for the conflict messages (`"c = R_0/R - 1"`).
        side: &'static str,
    },
}

/// One scenario key, declared once.
#[derive(Debug, Clone, Copy)]
pub struct Key {
    /// The section (`"geometry"`); empty for the top-level `name` and `description`.
    pub section: &'static str,
    pub name: &'static str,
    pub kind: Kind,
    /// The SI unit of the value in messages and docs (empty: dimensionless).
    pub unit: &'static str,
    /// The comment of the resolved TOML's line (empty: the unit).
    pub comment: &'static str,
    pub default: Default,
    pub range: Option<Range>,
    /// One line for docs/scenario.md and the JSON schema.
    pub doc: &'static str,
    /// Keys of the same section that cannot be given together with this one.
    pub exclusive: &'static [&'static str],
    pub applies: Applies,
    /// An example value as file text, for the message when a required key is missing
    /// (`schedule.table`); empty: none.
    pub example: &'static str,
    /// The schema version that added the key.
    pub since: u32,
    /// The key's value in a resolved scenario; None when the scenario does not use it.
    pub get: fn(&Scenario) -> Option<Value>,
    /// Writes the value (already converted to SI and to the key's kind) into a scenario.
    pub set: fn(&mut Scenario, &Value),
}

impl Key {
    /// The dotted name, `section.name` (`name` alone at the top level).
    pub fn dotted(&self) -> String {
        if self.section.is_empty() {
            self.name.to_string()
        } else {
            format!("{}.{}", self.section, self.name)
        }
    }

    /// The unit dimension of a numeric key (Dimensionless for other kinds).
    pub fn dim(&self) -> Dim {
        match self.kind {
            Kind::Number(d) => d,
            _ => Dim::Dimensionless,
        }
    }

    /// The default in SI units (None: no default).
    pub fn default_value(&self) -> Result<Option<Value>, ScenarioError> {
        Ok(match self.default {
            Default::None => None,
            Default::Number(x) => Some(Value::Number(x)),
            Default::Text(t) => Some(self.convert(Value::Text(t.to_string()))?),
        })
    }

    /// A value of the key's kind: a quantity's text in SI units, a choice checked against its
    /// names, a count checked whole and in range.
    pub fn convert(&self, value: Value) -> Result<Value, ScenarioError> {
        let field = self.dotted();
        let wrong = |what: &str| {
            schema(format!(
                "{field}: expected {what}, found {}",
                describe_value(&value)
            ))
        };
        match (self.kind, &value) {
            (Kind::Text | Kind::File { .. }, Value::Text(_)) => Ok(value),
            (Kind::Text | Kind::File { .. }, _) => Err(wrong("a string")),
            (Kind::Number(dim), Value::Text(t)) => parse_quantity(t, dim)
                .map(Value::Number)
                .map_err(|e| ScenarioError::Unit {
                    field,
                    value: t.clone(),
                    message: e.to_string(),
                }),
            (Kind::Number(_), Value::Number(_)) => Ok(value),
            (Kind::Count { min, max }, Value::Number(x)) => {
                check_count(&field, *x, min, max).map(|()| value)
            }
            (Kind::Count { min, max }, Value::Text(t)) => {
                let x = parse_quantity(t, Dim::Dimensionless).map_err(|e| ScenarioError::Unit {
                    field: field.clone(),
                    value: t.clone(),
                    message: e.to_string(),
                })?;
                check_count(&field, x, min, max).map(|()| Value::Number(x))
            }
            (Kind::Choice(names), Value::Text(t)) if names.contains(&t.as_str()) => Ok(value),
            (Kind::Choice(names), _) => Err(wrong(&format!("one of {}", quoted_list(names)))),
            (Kind::Table(columns), Value::Table(rows)) => {
                match rows.iter().position(|r| r.len() != columns.len()) {
                    Some(i) => Err(schema(format!(
                        "{field}[{i}]: expected {}, found {} value{}",
                        row_shape(columns),
                        rows[i].len(),
                        if rows[i].len() == 1 { "" } else { "s" }
                    ))),
                    None => Ok(value),
                }
            }
            (Kind::Number(_) | Kind::Count { .. }, Value::Table(_)) => Err(wrong("a number")),
            (Kind::Table(c), _) => Err(wrong(&format!("an array of {}s", row_shape(c)))),
            (Kind::Repeated(_), _) => Err(wrong("an array of tables")),
        }
    }
}

fn describe_value(v: &Value) -> String {
    match v {
        Value::Number(x) => format!("the number {}", fmt_num(*x)),
        Value::Text(t) => format!("the string {t:?}"),
        Value::Table(rows) => format!("a table of {} rows", rows.len()),
    }
}

/// `[time, temperature] pair` for two columns, `[a, b, c] row` otherwise.
pub(crate) fn row_shape(columns: &[Column]) -> String {
    let names: Vec<&str> = columns.iter().map(|c| c.name).collect();
    let what = if columns.len() == 2 { "pair" } else { "row" };
    format!("a [{}] {what}", names.join(", "))
}

pub(crate) fn quoted_list(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A whole number in `[min, max]` (checked while resolving, before the value is converted to an
/// integer type).
pub fn check_count(field: &str, x: f64, min: u64, max: u64) -> Result<(), ScenarioError> {
    if x.is_finite() && x.fract() == 0.0 && x >= min as f64 && x <= max as f64 {
        Ok(())
    } else {
        Err(ScenarioError::Invalid {
            field: field.to_string(),
            value: fmt_num(x),
            range: format!("must be a whole number in [{min}, {max}]"),
        })
    }
}

// ------------------------------------------------------------------------------------------------
// Accessors of the resolved types' variants (the setters switch the variant, keeping the fields
// the two share; a field the new variant adds is NaN until set: [`resolve`] sets every key
// that applies, from the file or its default, and the typed `Scenario::set` / `with` go
// through the same resolution, src/scenario/file.rs)
// ------------------------------------------------------------------------------------------------

fn num(x: f64) -> Option<Value> {
    Some(Value::Number(x))
}

fn text(s: &str) -> Option<Value> {
    Some(Value::Text(s.to_string()))
}

const NAN: f64 = f64::NAN;

fn ratchet(s: &Scenario) -> Option<[f64; 5]> {
    match s.friction.law {
        FrictionLaw::Ratchet {
            mu_inf,
            mu_bar,
            b,
            c0,
            s_over_w,
        } => Some([mu_inf, mu_bar, b, c0, s_over_w]),
        FrictionLaw::Explicit { .. } => None,
    }
}

fn set_ratchet(s: &mut Scenario, i: usize, x: f64) {
    let mut v = ratchet(s).unwrap_or([NAN; 5]);
    v[i] = x;
    let [mu_inf, mu_bar, b, c0, s_over_w] = v;
    s.friction.law = FrictionLaw::Ratchet {
        mu_inf,
        mu_bar,
        b,
        c0,
        s_over_w,
    };
}

fn explicit(s: &Scenario) -> Option<[f64; 2]> {
    match s.friction.law {
        FrictionLaw::Explicit { mu_plus, mu_minus } => Some([mu_plus, mu_minus]),
        FrictionLaw::Ratchet { .. } => None,
    }
}

fn set_explicit(s: &mut Scenario, i: usize, x: f64) {
    let mut v = explicit(s).unwrap_or([NAN; 2]);
    v[i] = x;
    s.friction.law = FrictionLaw::Explicit {
        mu_plus: v[0],
        mu_minus: v[1],
    };
}

fn two_state(s: &Scenario) -> Option<[f64; 2]> {
    match s.material.chi_law {
        ChiLaw::TwoState { chi_cold, chi_hot } => Some([chi_cold, chi_hot]),
        ChiLaw::Afroze { .. } => None,
    }
}

fn set_two_state(s: &mut Scenario, i: usize, x: f64) {
    let mut v = two_state(s).unwrap_or([NAN; 2]);
    v[i] = x;
    s.material.chi_law = ChiLaw::TwoState {
        chi_cold: v[0],
        chi_hot: v[1],
    };
}

fn afroze(s: &Scenario) -> Option<[f64; 4]> {
    match s.material.chi_law {
        ChiLaw::Afroze { a0, b0, a1, b1 } => Some([a0, b0, a1, b1]),
        ChiLaw::TwoState { .. } => None,
    }
}

fn set_afroze(s: &mut Scenario, i: usize, x: f64) {
    let mut v = afroze(s).unwrap_or([NAN; 4]);
    v[i] = x;
    let [a0, b0, a1, b1] = v;
    s.material.chi_law = ChiLaw::Afroze { a0, b0, a1, b1 };
}

/// The square wave's fields [temp_cold, temp_hot, t_cold, t_hot, t_ramp].
fn square(s: &Scenario) -> Option<[f64; 5]> {
    match s.schedule.waveform {
        Waveform::Square {
            temp_cold,
            temp_hot,
            t_cold,
            t_hot,
            t_ramp,
        } => Some([temp_cold, temp_hot, t_cold, t_hot, t_ramp]),
        _ => None,
    }
}

/// The sine's fields [temp_cold, temp_hot, period].
fn sine(s: &Scenario) -> Option<[f64; 3]> {
    match s.schedule.waveform {
        Waveform::Sine {
            temp_cold,
            temp_hot,
            period,
        } => Some([temp_cold, temp_hot, period]),
        _ => None,
    }
}

/// The bath temperatures of a square or sine wave.
fn temps(s: &Scenario) -> Option<[f64; 2]> {
    square(s)
        .map(|v| [v[0], v[1]])
        .or_else(|| sine(s).map(|v| [v[0], v[1]]))
}

fn make_square(s: &mut Scenario, v: [f64; 5]) {
    let [temp_cold, temp_hot, t_cold, t_hot, t_ramp] = v;
    s.schedule.waveform = Waveform::Square {
        temp_cold,
        temp_hot,
        t_cold,
        t_hot,
        t_ramp,
    };
}

fn make_sine(s: &mut Scenario, v: [f64; 3]) {
    let [temp_cold, temp_hot, period] = v;
    s.schedule.waveform = Waveform::Sine {
        temp_cold,
        temp_hot,
        period,
    };
}

fn set_square(s: &mut Scenario, i: usize, x: f64) {
    let t = temps(s).unwrap_or([NAN; 2]);
    let mut v = square(s).unwrap_or([t[0], t[1], NAN, NAN, NAN]);
    v[i] = x;
    make_square(s, v);
}

fn set_temp(s: &mut Scenario, i: usize, x: f64) {
    if let Some(mut v) = sine(s) {
        v[i] = x;
        make_sine(s, v);
    } else {
        set_square(s, i, x);
    }
}

fn set_waveform(s: &mut Scenario, name: &str) {
    let t = temps(s).unwrap_or([NAN; 2]);
    match name {
        "square" if square(s).is_none() => make_square(s, [t[0], t[1], NAN, NAN, NAN]),
        "sine" if sine(s).is_none() => make_sine(s, [t[0], t[1], NAN]),
        "table" if !matches!(s.schedule.waveform, Waveform::Table { .. }) => {
            s.schedule.waveform = Waveform::Table { points: Vec::new() }
        }
        _ => {}
    }
}

fn waveform_name(s: &Schedule) -> &'static str {
    match s.waveform {
        Waveform::Square { .. } => "square",
        Waveform::Sine { .. } => "sine",
        Waveform::Table { .. } => "table",
    }
}

fn count<T: TryFrom<u64> + Copy>(v: &Value, max: T) -> T {
    // the value passed check_count: whole and within the key's range, so the conversion is exact
    T::try_from(v.number() as u64).unwrap_or(max)
}

// ------------------------------------------------------------------------------------------------
// The keys
// ------------------------------------------------------------------------------------------------

/// Accepted number of temperature cycles.
pub const CYCLES_RANGE: (u64, u64) = (1, 10_000);
/// Accepted number of elements N: up to what was measured to run (the default scenario at
/// N = 25 000: 1570 steps, 24 s; at N = 100 000 the velocity Newton iteration fails at
/// t = 13 min after about 30 s).
pub const ELEMENTS_RANGE: (u64, u64) = (4, 25_000);
/// Accepted step budget (the upper bound only guards against absurd values).
pub const MAX_STEPS_RANGE: (u64, u64) = (1, 1_000_000_000_000);
/// Accepted lubricating film viscosity eta_w [Pa s] (0 also, with the regularised stick law):
/// from below any gas (air: 1.8e-5 Pa s) to a very viscous oil (1e3 Pa s, a thousand times
/// glycerol). Beyond it the drag eta_w/h_lub v, not friction, sets the motion; at 1e300 Pa s the
/// step is exactly 0 and the run reads "locked" for a reason that is not friction.
pub const LUBRICATION_VISCOSITY_RANGE: (f64, f64) = (1e-6, 1e3);
/// Accepted lubricating film thickness h_lub \[m\]: from a film a few molecules thick (1 nm,
/// below which a continuum film is meaningless) to 1 mm, a third of the paper's channel radius.
pub const LUBRICATION_GAP_RANGE: (f64, f64) = (1e-9, 1e-3);
/// Largest accepted absolute tolerance on the stretches (numerics.atol): the stretches are of
/// order 1, so an atol of 0.1 already allows errors of 10 % (as the largest rtol does); above
/// it the error control is off.
pub const MAX_ATOL: f64 = 0.1;
/// Temperatures accepted anywhere (bath, LCST), in kelvin.
pub const TEMPERATURE_RANGE: (f64, f64) = (250.0, 400.0);
/// Largest accepted confinement c.
pub const MAX_CONFINEMENT: f64 = 5.0;
/// Largest accepted friction coefficient.
pub const MAX_FRICTION: f64 = 10.0;

const TEMPERATURE: Option<Range> = own(TEMPERATURE_RANGE, (false, false), temperature_message);

/// What an absolute temperature must be, when `t` is refused: in [`TEMPERATURE_RANGE`], with a
/// hint when it looks like Celsius.
pub fn temperature_message(t: f64) -> Option<String> {
    let (lo, hi) = TEMPERATURE_RANGE;
    if t.is_finite() && lo <= t && t <= hi {
        return None;
    }
    let mut range = format!("must be in [{lo} K, {hi} K]");
    if t.is_finite() && (-50.0..=150.0).contains(&t) {
        let _ = write!(
            range,
            " (bare numbers are kelvin; write \"{} degC\" for Celsius)",
            fmt_num(t)
        );
    }
    Some(range)
}

fn confinement_message(c: f64) -> Option<String> {
    if !c.is_finite() {
        Some("must be a finite number".to_string())
    } else if c < 0.0 {
        Some(
            "must be >= 0 (c < 0 is not supported in v1: the gel would start out of contact \
             with the channel wall)"
                .to_string(),
        )
    } else if c > MAX_CONFINEMENT {
        Some(format!("must be in [0, {MAX_CONFINEMENT}]"))
    } else {
        None
    }
}

/// The channel radius on its own: finite and > 0 (its bounds by R_0 are checked with
/// `geometry.reference_radius`).
fn channel_radius_message(r: f64) -> Option<String> {
    if !r.is_finite() {
        Some("must be a finite number".to_string())
    } else if r <= 0.0 {
        Some("must be > 0 m".to_string())
    } else {
        None
    }
}

fn v_eps_message(v: f64) -> Option<String> {
    (!(v.is_finite() && v > 0.0 && v < 1e-3)).then(|| {
        "must be > 0 m/s and < 1e-3 m/s (it regularises stick and must stay well below the \
         sliding speeds)"
            .to_string()
    })
}

fn lubrication_viscosity_message(eta: f64) -> Option<String> {
    let (lo, hi) = LUBRICATION_VISCOSITY_RANGE;
    (!(eta.is_finite() && (eta == 0.0 || (lo..=hi).contains(&eta)))).then(|| {
        format!(
            "must be in [{}, {}] (from a gas to a very viscous oil; 0 with friction.stick = \
             \"regularised\")",
            with_unit(lo, "Pa s"),
            with_unit(hi, "Pa s")
        )
    })
}

fn lubrication_gap_message(h: f64) -> Option<String> {
    let (lo, hi) = LUBRICATION_GAP_RANGE;
    (!(h.is_finite() && (lo..=hi).contains(&h))).then(|| {
        format!(
            "must be in [{}, {}] (a film from a few molecules thick to a third of the paper's \
             channel radius)",
            with_unit(lo, "m"),
            with_unit(hi, "m")
        )
    })
}

const RATCHET: &[&str] = &["mu_inf", "mu_bar", "b", "c0", "s_over_w"];
const EXPLICIT: &[&str] = &["mu_plus", "mu_minus"];
const RATCHET_SIDE: Applies = Applies::Alternative {
    by_default: true,
    side: "the ratchet law, eqs. 4.1-4.2",
};
const EXPLICIT_SIDE: Applies = Applies::Alternative {
    by_default: false,
    side: "explicit coefficients",
};

/// The template the keys below start from.
const KEY: Key = Key {
    section: "",
    name: "",
    kind: Kind::Number(Dim::Dimensionless),
    unit: "",
    comment: "",
    default: Default::None,
    range: None,
    doc: "",
    exclusive: &[],
    applies: Applies::Always,
    example: "",
    since: 1,
    get: |_| None,
    set: |_, _| {},
};

const SCHEDULE_TABLE: &[Column] = &[
    Column {
        name: "time",
        dim: Dim::Time,
        unit: "s",
    },
    Column {
        name: "temperature",
        dim: Dim::Temperature,
        unit: "K",
    },
];

const DEFAULT_PARAMETERS: crate::model::SolverParameters = crate::model::SolverParameters::DEFAULT;

/// Every key, in file order (the order of the resolved TOML and of docs/scenario.md). The
/// defaults are the paper's experiment (sources in docs/model.md §10); the embedded default
/// scenario, scenarios/paper-c0.67-sw0.5.toml, spells them out.
pub static KEYS: &[Key] = &[
    Key {
        name: "name",
        kind: Kind::Text,
        default: Default::Text("unnamed"),
        doc: "The scenario's name (in results and recordings).",
        get: |s| text(&s.name),
        set: |s, v| s.name = v.text().to_string(),
        ..KEY
    },
    Key {
        name: "description",
        kind: Kind::Text,
        default: Default::Text(""),
        doc: "One line on what the scenario is.",
        get: |s| text(&s.description),
        set: |s, v| s.description = v.text().to_string(),
        ..KEY
    },
    // --- geometry ---
    Key {
        section: "geometry",
        name: "dry_radius",
        kind: Kind::Number(Dim::Length),
        unit: "m",
        default: Default::Text("0.28 cm"),
        range: POSITIVE,
        doc: "R_d, radius of the dry cylinder; must be < reference_radius.",
        get: |s| num(s.geometry.dry_radius),
        set: |s, v| s.geometry.dry_radius = v.number(),
        ..KEY
    },
    Key {
        section: "geometry",
        name: "dry_length",
        kind: Kind::Number(Dim::Length),
        unit: "m",
        default: Default::Text("0.8 cm"),
        range: POSITIVE,
        doc: "L_d, length of the dry cylinder.",
        get: |s| num(s.geometry.dry_length),
        set: |s, v| s.geometry.dry_length = v.number(),
        ..KEY
    },
    Key {
        section: "geometry",
        name: "reference_radius",
        kind: Kind::Number(Dim::Length),
        unit: "m",
        default: Default::Text("0.5 cm"),
        range: POSITIVE,
        doc: "R_0, radius of the freely swollen gel (the reference state).",
        get: |s| num(s.geometry.reference_radius),
        set: |s, v| s.geometry.reference_radius = v.number(),
        ..KEY
    },
    Key {
        section: "geometry",
        name: "confinement",
        range: own((0.0, MAX_CONFINEMENT), (false, false), confinement_message),
        doc: "c = R_0/R - 1 (eq. 2.1); or give channel_radius.",
        exclusive: &["channel_radius"],
        applies: Applies::Alternative {
            by_default: false,
            side: "c = R_0/R - 1",
        },
        get: |s| match s.geometry.confinement {
            Confinement::Ratio(c) => num(c),
            Confinement::ChannelRadius(_) => None,
        },
        set: |s, v| s.geometry.confinement = Confinement::Ratio(v.number()),
        ..KEY
    },
    Key {
        section: "geometry",
        name: "channel_radius",
        kind: Kind::Number(Dim::Length),
        unit: "m",
        // the embedded default's channel (c = 0.5/0.3 - 1 = 0.6667); before, an empty file
        // took c = 0.67 (R = 2.994 mm) while the embedded default gives R = 3 mm
        default: Default::Text("0.3 cm"),
        range: own((0.0, f64::INFINITY), (true, false), channel_radius_message),
        doc: "R, the channel radius, in (R_0/6, R_0]; or give confinement.",
        exclusive: &["confinement"],
        applies: Applies::Alternative {
            by_default: true,
            side: "the channel radius R",
        },
        get: |s| match s.geometry.confinement {
            Confinement::ChannelRadius(r) => num(r),
            Confinement::Ratio(_) => None,
        },
        set: |s, v| s.geometry.confinement = Confinement::ChannelRadius(v.number()),
        ..KEY
    },
    // --- material ---
    Key {
        section: "material",
        name: "shear_modulus",
        kind: Kind::Number(Dim::Pressure),
        unit: "Pa",
        default: Default::Text("158 kPa"),
        range: range(0.0, 1e9, true, true),
        doc: "G, shear modulus of the dry network.",
        get: |s| num(s.material.shear_modulus),
        set: |s, v| s.material.shear_modulus = v.number(),
        ..KEY
    },
    Key {
        section: "material",
        name: "solvent_volume",
        kind: Kind::Number(Dim::Volume),
        unit: "m^3",
        default: Default::Number(3.0e-29),
        range: closed(1e-31, 1e-26),
        doc: "nu, molecular volume of the solvent (kT/nu is the osmotic stress scale).",
        get: |s| num(s.material.solvent_volume),
        set: |s, v| s.material.solvent_volume = v.number(),
        ..KEY
    },
    Key {
        section: "material",
        name: "chi_law",
        kind: Kind::Choice(&["two-state", "afroze"]),
        default: Default::Text("two-state"),
        doc: "Mixing parameter law: chi_cold + (chi_hot - chi_cold) w(T), or Afroze et al. 2000.",
        get: |s| {
            text(match s.material.chi_law {
                ChiLaw::TwoState { .. } => "two-state",
                ChiLaw::Afroze { .. } => "afroze",
            })
        },
        set: |s, v| match v.text() {
            "afroze" if afroze(s).is_none() => set_afroze(s, 0, NAN),
            "two-state" if two_state(s).is_none() => set_two_state(s, 0, NAN),
            _ => {}
        },
        ..KEY
    },
    Key {
        section: "material",
        name: "chi_cold",
        default: Default::Number(0.243),
        range: closed(-1.0, 1.5),
        doc: "chi of the swollen (cold) gel.",
        applies: Applies::When {
            key: "chi_law",
            values: &["two-state"],
        },
        get: |s| two_state(s).and_then(|v| num(v[0])),
        set: |s, v| set_two_state(s, 0, v.number()),
        ..KEY
    },
    Key {
        section: "material",
        name: "chi_hot",
        default: Default::Number(0.55),
        range: closed(-1.0, 1.5),
        doc: "chi of the collapsed (hot) gel.",
        applies: Applies::When {
            key: "chi_law",
            values: &["two-state"],
        },
        get: |s| two_state(s).and_then(|v| num(v[1])),
        set: |s, v| set_two_state(s, 1, v.number()),
        ..KEY
    },
    Key {
        section: "material",
        name: "afroze_a0",
        default: Default::Number(-12.947),
        range: FINITE,
        doc: "a0 of chi = (a0 + b0 T) + (a1 + b1 T) phi.",
        applies: Applies::When {
            key: "chi_law",
            values: &["afroze"],
        },
        get: |s| afroze(s).and_then(|v| num(v[0])),
        set: |s, v| set_afroze(s, 0, v.number()),
        ..KEY
    },
    Key {
        section: "material",
        name: "afroze_b0",
        unit: "1/K",
        default: Default::Number(0.04496),
        range: FINITE,
        doc: "b0 of chi = (a0 + b0 T) + (a1 + b1 T) phi, T in kelvin.",
        applies: Applies::When {
            key: "chi_law",
            values: &["afroze"],
        },
        get: |s| afroze(s).and_then(|v| num(v[1])),
        set: |s, v| set_afroze(s, 1, v.number()),
        ..KEY
    },
    Key {
        section: "material",
        name: "afroze_a1",
        default: Default::Number(17.92),
        range: FINITE,
        doc: "a1 of chi = (a0 + b0 T) + (a1 + b1 T) phi.",
        applies: Applies::When {
            key: "chi_law",
            values: &["afroze"],
        },
        get: |s| afroze(s).and_then(|v| num(v[2])),
        set: |s, v| set_afroze(s, 2, v.number()),
        ..KEY
    },
    Key {
        section: "material",
        name: "afroze_b1",
        unit: "1/K",
        default: Default::Number(-0.0569),
        range: FINITE,
        doc: "b1 of chi = (a0 + b0 T) + (a1 + b1 T) phi, T in kelvin.",
        applies: Applies::When {
            key: "chi_law",
            values: &["afroze"],
        },
        get: |s| afroze(s).and_then(|v| num(v[3])),
        set: |s, v| set_afroze(s, 3, v.number()),
        ..KEY
    },
    Key {
        section: "material",
        name: "lcst",
        kind: Kind::Number(Dim::Temperature),
        unit: "K",
        default: Default::Text("32 degC"),
        range: TEMPERATURE,
        doc: "T_c, centre of the switch w(T) = (1 + tanh((T - T_c)/dT))/2.",
        get: |s| num(s.material.lcst),
        set: |s, v| s.material.lcst = v.number(),
        ..KEY
    },
    Key {
        section: "material",
        name: "transition_width",
        kind: Kind::Number(Dim::TemperatureDifference),
        unit: "K",
        default: Default::Text("0.5 K"),
        range: positive_up_to(20.0),
        doc: "dT, width of the switch w(T).",
        get: |s| num(s.material.transition_width),
        set: |s, v| s.material.transition_width = v.number(),
        ..KEY
    },
    // --- kinetics ---
    Key {
        section: "kinetics",
        name: "tau_swell",
        kind: Kind::Number(Dim::Time),
        unit: "s",
        default: Default::Text("40 s"),
        range: POSITIVE,
        doc: "Relaxation time when cold (swelling).",
        get: |s| num(s.kinetics.tau_swell),
        set: |s, v| s.kinetics.tau_swell = v.number(),
        ..KEY
    },
    Key {
        section: "kinetics",
        name: "tau_deswell",
        kind: Kind::Number(Dim::Time),
        unit: "s",
        default: Default::Text("120 s"),
        range: POSITIVE,
        doc: "Relaxation time when hot (deswelling).",
        get: |s| num(s.kinetics.tau_deswell),
        set: |s, v| s.kinetics.tau_deswell = v.number(),
        ..KEY
    },
    Key {
        section: "kinetics",
        name: "thermal_lag",
        kind: Kind::Number(Dim::Time),
        unit: "s",
        default: Default::Text("0 s"),
        range: NON_NEGATIVE,
        doc: "First-order lag of the gel temperature behind the bath; 0 = none.",
        get: |s| num(s.kinetics.thermal_lag),
        set: |s, v| s.kinetics.thermal_lag = v.number(),
        ..KEY
    },
    Key {
        section: "kinetics",
        name: "heat",
        kind: Kind::Choice(&["lag", "conduction"]),
        default: Default::Text("lag"),
        doc: "lag: the gel temperature lags the bath by thermal_lag; conduction: radial \
              conduction through the gel and the channel wall into the bath (docs/model.md §4).",
        since: 4,
        get: |s| {
            text(if s.kinetics.conduction.is_some() {
                "conduction"
            } else {
                "lag"
            })
        },
        set: |s, v| match v.text() {
            "conduction" if s.kinetics.conduction.is_none() => {
                s.kinetics.conduction = Some(Conduction {
                    wall_thickness: NAN,
                    wall_conductivity: NAN,
                    wall_heat_capacity: NAN,
                    gel_conductivity: NAN,
                    gel_heat_capacity: NAN,
                    bath_h: NAN,
                })
            }
            "lag" => s.kinetics.conduction = None,
            _ => {}
        },
        ..KEY
    },
    Key {
        section: "kinetics",
        name: "wall_thickness",
        kind: Kind::Number(Dim::Length),
        unit: "m",
        default: Default::Text("1.5 mm"),
        range: POSITIVE,
        doc: "Channel wall thickness: the printed wall carries the 0.8 mm ridges (paper §2.2); 1.5 mm is the \
              project's choice (the paper gives none).",
        applies: Applies::When {
            key: "heat",
            values: &["conduction"],
        },
        since: 4,
        get: |s| s.kinetics.conduction.and_then(|c| num(c.wall_thickness)),
        set: |s, v| {
            if let Some(c) = &mut s.kinetics.conduction {
                c.wall_thickness = v.number();
            }
        },
        ..KEY
    },
    Key {
        section: "kinetics",
        name: "wall_conductivity",
        unit: "W/m/K",
        default: Default::Number(0.2),
        range: POSITIVE,
        doc: "Wall thermal conductivity: a printed photopolymer or PLA, 0.13-0.25 W/m/K (manufacturers' \
              data sheets).",
        applies: Applies::When {
            key: "heat",
            values: &["conduction"],
        },
        since: 4,
        get: |s| s.kinetics.conduction.and_then(|c| num(c.wall_conductivity)),
        set: |s, v| {
            if let Some(c) = &mut s.kinetics.conduction {
                c.wall_conductivity = v.number();
            }
        },
        ..KEY
    },
    Key {
        section: "kinetics",
        name: "wall_heat_capacity",
        unit: "J/m^3/K",
        default: Default::Number(2.2e6),
        range: POSITIVE,
        doc: "Wall volumetric heat capacity rho c_p: PLA, 1240 kg/m^3 x 1800 J/kg/K.",
        applies: Applies::When {
            key: "heat",
            values: &["conduction"],
        },
        since: 4,
        get: |s| {
            s.kinetics
                .conduction
                .and_then(|c| num(c.wall_heat_capacity))
        },
        set: |s, v| {
            if let Some(c) = &mut s.kinetics.conduction {
                c.wall_heat_capacity = v.number();
            }
        },
        ..KEY
    },
    Key {
        section: "kinetics",
        name: "gel_conductivity",
        unit: "W/m/K",
        default: Default::Number(0.6),
        range: POSITIVE,
        doc: "Gel thermal conductivity: water at 25 degC, 0.607 W/m/K (Incropera & DeWitt, table A.6).",
        applies: Applies::When {
            key: "heat",
            values: &["conduction"],
        },
        since: 4,
        get: |s| s.kinetics.conduction.and_then(|c| num(c.gel_conductivity)),
        set: |s, v| {
            if let Some(c) = &mut s.kinetics.conduction {
                c.gel_conductivity = v.number();
            }
        },
        ..KEY
    },
    Key {
        section: "kinetics",
        name: "gel_heat_capacity",
        unit: "J/m^3/K",
        default: Default::Number(4.18e6),
        range: POSITIVE,
        doc: "Gel volumetric heat capacity: water, 997 kg/m^3 x 4180 J/kg/K (Incropera & DeWitt, table \
              A.6); with 0.6 W/m/K, alpha = 1.44e-7 m^2/s.",
        applies: Applies::When {
            key: "heat",
            values: &["conduction"],
        },
        since: 4,
        get: |s| s.kinetics.conduction.and_then(|c| num(c.gel_heat_capacity)),
        set: |s, v| {
            if let Some(c) = &mut s.kinetics.conduction {
                c.gel_heat_capacity = v.number();
            }
        },
        ..KEY
    },
    Key {
        section: "kinetics",
        name: "bath_h",
        unit: "W/m^2/K",
        default: Default::Number(500.0),
        range: POSITIVE,
        doc: "Heat transfer coefficient to the bath: liquids 50-1000 free, 100-20000 forced (Incropera & \
              DeWitt, table 1.1); 500 for a gently stirred water bath.",
        applies: Applies::When {
            key: "heat",
            values: &["conduction"],
        },
        since: 4,
        get: |s| s.kinetics.conduction.and_then(|c| num(c.bath_h)),
        set: |s, v| {
            if let Some(c) = &mut s.kinetics.conduction {
                c.bath_h = v.number();
            }
        },
        ..KEY
    },
    // --- friction ---
    Key {
        section: "friction",
        name: "mu_inf",
        default: Default::Number(0.89),
        range: closed(0.0, MAX_FRICTION),
        doc: "Ratchet law (eqs. 4.1-4.2): mu_inf, calibrated to the 0.32 cm step.",
        exclusive: EXPLICIT,
        applies: RATCHET_SIDE,
        get: |s| ratchet(s).and_then(|v| num(v[0])),
        set: |s, v| set_ratchet(s, 0, v.number()),
        ..KEY
    },
    Key {
        section: "friction",
        name: "mu_bar",
        default: Default::Number(1.0),
        range: closed(0.0, MAX_FRICTION),
        doc: "Ratchet law: mu_bar, the coefficient at c = 0.",
        exclusive: EXPLICIT,
        applies: RATCHET_SIDE,
        get: |s| ratchet(s).and_then(|v| num(v[1])),
        set: |s, v| set_ratchet(s, 1, v.number()),
        ..KEY
    },
    Key {
        section: "friction",
        name: "b",
        default: Default::Number(1.453),
        range: NON_NEGATIVE,
        doc: "Ratchet law: b, sensitivity to the ratchet asymmetry.",
        exclusive: EXPLICIT,
        applies: RATCHET_SIDE,
        get: |s| ratchet(s).and_then(|v| num(v[2])),
        set: |s, v| set_ratchet(s, 2, v.number()),
        ..KEY
    },
    Key {
        section: "friction",
        name: "c0",
        default: Default::Number(0.1748),
        range: POSITIVE,
        doc: "Ratchet law: c0, the critical confinement.",
        exclusive: EXPLICIT,
        applies: RATCHET_SIDE,
        get: |s| ratchet(s).and_then(|v| num(v[3])),
        set: |s, v| set_ratchet(s, 3, v.number()),
        ..KEY
    },
    Key {
        section: "friction",
        name: "s_over_w",
        default: Default::Number(0.5),
        range: range(0.0, 1.0, false, true),
        doc: "Ratchet law: the ratchet asymmetry s/w (0: symmetric); mu_plus must stay > 0.",
        exclusive: EXPLICIT,
        applies: RATCHET_SIDE,
        get: |s| ratchet(s).and_then(|v| num(v[4])),
        set: |s, v| set_ratchet(s, 4, v.number()),
        ..KEY
    },
    Key {
        section: "friction",
        name: "mu_plus",
        range: positive_up_to(MAX_FRICTION),
        doc: "Explicit forward friction coefficient (with mu_minus, instead of the ratchet law).",
        exclusive: RATCHET,
        applies: EXPLICIT_SIDE,
        get: |s| explicit(s).and_then(|v| num(v[0])),
        set: |s, v| set_explicit(s, 0, v.number()),
        ..KEY
    },
    Key {
        section: "friction",
        name: "mu_minus",
        range: positive_up_to(MAX_FRICTION),
        doc: "Explicit backward friction coefficient (with mu_plus).",
        exclusive: RATCHET,
        applies: EXPLICIT_SIDE,
        get: |s| explicit(s).and_then(|v| num(v[1])),
        set: |s, v| set_explicit(s, 1, v.number()),
        ..KEY
    },
    Key {
        section: "friction",
        name: "stick",
        kind: Kind::Choice(&["exact", "regularised"]),
        default: Default::Text("exact"),
        doc: "Wall law at rest: exact set-valued Coulomb stick, or regularised (docs/friction.md).",
        get: |s| text(s.friction.stick.name()),
        set: |s, v| {
            s.friction.stick = if v.text() == "regularised" {
                StickLaw::Regularised
            } else {
                StickLaw::Exact
            }
        },
        ..KEY
    },
    Key {
        section: "friction",
        name: "v_eps",
        kind: Kind::Number(Dim::Velocity),
        unit: "m/s",
        default: Default::Text("1e-8 m/s"),
        range: own((0.0, 1e-3), (true, true), v_eps_message),
        doc: "Stick regularisation velocity (regularised law only).",
        get: |s| num(s.friction.v_eps),
        set: |s, v| s.friction.v_eps = v.number(),
        ..KEY
    },
    Key {
        section: "friction",
        name: "lubrication_viscosity",
        kind: Kind::Number(Dim::Viscosity),
        unit: "Pa s",
        default: Default::Text("1e-3 Pa s"),
        range: own(
            LUBRICATION_VISCOSITY_RANGE,
            (false, false),
            lubrication_viscosity_message,
        ),
        doc: "eta_w, viscosity of the lubricating film (0 allowed with the regularised law).",
        get: |s| num(s.friction.lubrication_viscosity),
        set: |s, v| s.friction.lubrication_viscosity = v.number(),
        ..KEY
    },
    Key {
        section: "friction",
        name: "lubrication_gap",
        kind: Kind::Number(Dim::Length),
        unit: "m",
        default: Default::Text("1 um"),
        range: own(
            LUBRICATION_GAP_RANGE,
            (false, false),
            lubrication_gap_message,
        ),
        doc: "h_lub, thickness of the lubricating film.",
        get: |s| num(s.friction.lubrication_gap),
        set: |s, v| s.friction.lubrication_gap = v.number(),
        ..KEY
    },
    // --- schedule ---
    Key {
        section: "schedule",
        name: "waveform",
        kind: Kind::Choice(&["square", "sine", "table"]),
        default: Default::Text("square"),
        doc: "Bath temperature over one period: square (with ramps), sine, or a table.",
        get: |s| text(waveform_name(&s.schedule)),
        set: |s, v| set_waveform(s, v.text()),
        ..KEY
    },
    Key {
        section: "schedule",
        name: "mode",
        kind: Kind::Choice(&["fixed", "protocol"]),
        default: Default::Text("fixed"),
        doc: "fixed: the waveform's own durations; protocol: cold until maximum swelling, hot \
              until the return to L0 (square wave only, docs/model.md §13).",
        since: 3,
        get: |s| {
            text(if s.schedule.protocol.is_some() {
                "protocol"
            } else {
                "fixed"
            })
        },
        set: |s, v| match v.text() {
            "protocol" if s.schedule.protocol.is_none() => {
                s.schedule.protocol = Some(Protocol {
                    swell_fraction: NAN,
                    max_phase: NAN,
                    on_timeout: OnTimeout::Fail,
                })
            }
            "fixed" => s.schedule.protocol = None,
            _ => {}
        },
        ..KEY
    },
    Key {
        section: "schedule",
        name: "swell_fraction",
        default: Default::Number(0.05),
        range: range(0.0, 1.0, true, true),
        doc: "f: the cold phase ends at the first root, after the cold ramp, of dL/dt - f \
              (largest dL/dt so far in this phase).",
        applies: Applies::When {
            key: "mode",
            values: &["protocol"],
        },
        since: 3,
        get: |s| s.schedule.protocol.and_then(|p| num(p.swell_fraction)),
        set: |s, v| {
            if let Some(p) = &mut s.schedule.protocol {
                p.swell_fraction = v.number();
            }
        },
        ..KEY
    },
    Key {
        section: "schedule",
        name: "max_phase",
        kind: Kind::Number(Dim::Time),
        unit: "s",
        default: Default::Text("60 min"),
        range: POSITIVE,
        doc: "Guard: the longest a protocol phase waits for its event (then on_timeout); > t_ramp.",
        applies: Applies::When {
            key: "mode",
            values: &["protocol"],
        },
        since: 3,
        get: |s| s.schedule.protocol.and_then(|p| num(p.max_phase)),
        set: |s, v| {
            if let Some(p) = &mut s.schedule.protocol {
                p.max_phase = v.number();
            }
        },
        ..KEY
    },
    Key {
        section: "schedule",
        name: "on_timeout",
        kind: Kind::Choice(&["fail", "switch"]),
        default: Default::Text("fail"),
        doc: "A protocol phase reaching max_phase without its event: fail the run, or switch \
              the bath there and flag the cycle timed_out (docs/model.md §13).",
        applies: Applies::When {
            key: "mode",
            values: &["protocol"],
        },
        since: 4,
        get: |s| s.schedule.protocol.and_then(|p| text(p.on_timeout.name())),
        set: |s, v| {
            if let Some(p) = &mut s.schedule.protocol {
                p.on_timeout = if v.text() == "switch" {
                    OnTimeout::Switch
                } else {
                    OnTimeout::Fail
                };
            }
        },
        ..KEY
    },
    Key {
        section: "schedule",
        name: "cycles",
        kind: Kind::Count {
            min: CYCLES_RANGE.0,
            max: CYCLES_RANGE.1,
        },
        default: Default::Number(8.0),
        doc: "Number of temperature cycles (the most, with settle_rtol).",
        get: |s| num(f64::from(s.schedule.cycles)),
        set: |s, v| s.schedule.cycles = count(v, u32::MAX),
        ..KEY
    },
    Key {
        section: "schedule",
        name: "settle_rtol",
        range: positive_up_to(0.1),
        doc: "Stop once the cycle-to-cycle change is below this twice (docs/periodic.md).",
        get: |s| s.schedule.settle_rtol.and_then(num),
        set: |s, v| s.schedule.settle_rtol = Some(v.number()),
        ..KEY
    },
    Key {
        section: "schedule",
        name: "temp_cold",
        kind: Kind::Number(Dim::Temperature),
        unit: "K",
        default: Default::Text("22 degC"),
        range: TEMPERATURE,
        doc: "Cold bath temperature; must be < temp_hot.",
        applies: Applies::When {
            key: "waveform",
            values: &["square", "sine"],
        },
        get: |s| temps(s).and_then(|v| num(v[0])),
        set: |s, v| set_temp(s, 0, v.number()),
        ..KEY
    },
    Key {
        section: "schedule",
        name: "temp_hot",
        kind: Kind::Number(Dim::Temperature),
        unit: "K",
        default: Default::Text("42 degC"),
        range: TEMPERATURE,
        doc: "Hot bath temperature.",
        applies: Applies::When {
            key: "waveform",
            values: &["square", "sine"],
        },
        get: |s| temps(s).and_then(|v| num(v[1])),
        set: |s, v| set_temp(s, 1, v.number()),
        ..KEY
    },
    Key {
        section: "schedule",
        name: "t_cold",
        kind: Kind::Number(Dim::Time),
        unit: "s",
        default: Default::Text("2 min"),
        range: POSITIVE,
        doc: "Cold phase (expansion) of the square wave; not used by mode = protocol.",
        applies: Applies::When {
            key: "waveform",
            values: &["square"],
        },
        get: |s| square(s).and_then(|v| num(v[2])),
        set: |s, v| set_square(s, 2, v.number()),
        ..KEY
    },
    Key {
        section: "schedule",
        name: "t_hot",
        kind: Kind::Number(Dim::Time),
        unit: "s",
        default: Default::Text("6 min"),
        range: POSITIVE,
        doc: "Hot phase (retraction) of the square wave; not used by mode = protocol.",
        applies: Applies::When {
            key: "waveform",
            values: &["square"],
        },
        get: |s| square(s).and_then(|v| num(v[3])),
        set: |s, v| set_square(s, 3, v.number()),
        ..KEY
    },
    Key {
        section: "schedule",
        name: "t_ramp",
        kind: Kind::Number(Dim::Time),
        unit: "s",
        default: Default::Text("5 s"),
        range: Some(Range {
            check: Check::WithOtherKeys,
            ..NON_NEGATIVE.unwrap()
        }),
        doc: "Linear ramp at the start of each phase; < min(t_cold, t_hot) (protocol: < max_phase).",
        applies: Applies::When {
            key: "waveform",
            values: &["square"],
        },
        get: |s| square(s).and_then(|v| num(v[4])),
        set: |s, v| set_square(s, 4, v.number()),
        ..KEY
    },
    Key {
        section: "schedule",
        name: "period",
        kind: Kind::Number(Dim::Time),
        unit: "s",
        default: Default::Text("8 min"),
        range: POSITIVE,
        doc: "Period of the sine wave (it starts at the hot peak).",
        applies: Applies::When {
            key: "waveform",
            values: &["sine"],
        },
        get: |s| sine(s).and_then(|v| num(v[2])),
        set: |s, v| {
            let t = temps(s).unwrap_or([NAN; 2]);
            make_sine(s, [t[0], t[1], v.number()]);
        },
        ..KEY
    },
    Key {
        section: "schedule",
        name: "table",
        kind: Kind::Table(SCHEDULE_TABLE),
        doc: "One period as [time, temperature] points from time 0, times increasing.",
        example: "[[\"0 min\", \"42 degC\"], [\"2 min\", \"22 degC\"], [\"8 min\", \"42 degC\"]]",
        applies: Applies::When {
            key: "waveform",
            values: &["table"],
        },
        get: |s| match &s.schedule.waveform {
            Waveform::Table { points } => Some(Value::Table(
                points.iter().map(|&(t, temp)| vec![t, temp]).collect(),
            )),
            _ => None,
        },
        set: |s, v| {
            if let Value::Table(rows) = v {
                let points = rows
                    .iter()
                    .map(|r| (r.first().copied(), r.get(1).copied()))
                    .map(|(t, temp)| (t.unwrap_or(NAN), temp.unwrap_or(NAN)))
                    .collect();
                s.schedule.waveform = Waveform::Table { points };
            }
        },
        ..KEY
    },
    // --- numerics ---
    Key {
        section: "numerics",
        name: "elements",
        kind: Kind::Count {
            min: ELEMENTS_RANGE.0,
            max: ELEMENTS_RANGE.1,
        },
        default: Default::Number(100.0),
        doc: "Number of Lagrangian elements N.",
        get: |s| num(s.numerics.elements as f64),
        set: |s, v| s.numerics.elements = count(v, usize::MAX),
        ..KEY
    },
    Key {
        section: "numerics",
        name: "solver",
        kind: Kind::Choice(&["bdf", "esdirk34", "tr-bdf2"]),
        default: Default::Text("bdf"),
        doc: "Time integrator (diffsol).",
        get: |s| text(s.numerics.solver.name()),
        set: |s, v| {
            s.numerics.solver = match v.text() {
                "esdirk34" => SolverKind::Esdirk34,
                "tr-bdf2" => SolverKind::TrBdf2,
                _ => SolverKind::Bdf,
            }
        },
        ..KEY
    },
    Key {
        section: "numerics",
        name: "rtol",
        default: Default::Number(1e-6),
        range: positive_up_to(0.1),
        doc: "Relative tolerance of the time integrator.",
        get: |s| num(s.numerics.rtol),
        set: |s, v| s.numerics.rtol = v.number(),
        ..KEY
    },
    Key {
        section: "numerics",
        name: "atol",
        default: Default::Number(1e-9),
        range: positive_up_to(MAX_ATOL),
        doc: "Absolute tolerance on the stretches and on x_0 / L0.",
        get: |s| num(s.numerics.atol),
        set: |s, v| s.numerics.atol = v.number(),
        ..KEY
    },
    Key {
        section: "numerics",
        name: "max_steps",
        kind: Kind::Count {
            min: MAX_STEPS_RANGE.0,
            max: MAX_STEPS_RANGE.1,
        },
        default: Default::Number(200000.0),
        doc: "Time-step budget per cycle.",
        get: |s| num(s.numerics.max_steps as f64),
        set: |s, v| s.numerics.max_steps = count(v, usize::MAX),
        ..KEY
    },
    // the velocity solve's knobs (src/model/params.rs), version 2: left out of the resolved
    // TOML at their defaults
    Key {
        section: "numerics",
        name: "velocity_tol",
        default: Default::Number(DEFAULT_PARAMETERS.velocity_tol),
        // above 1e-4 the inner solve is looser than the loosest useful rtol's effect on the
        // velocities; 1e-16 is round-off of the relative step
        range: closed(1e-16, 1e-4),
        doc: "Velocity Newton iteration: stop when the step's largest component is below this \
              (relative to max|v| + v_eps).",
        since: 2,
        get: |s| num(s.numerics.parameters.velocity_tol),
        set: |s, v| s.numerics.parameters.velocity_tol = v.number(),
        ..KEY
    },
    Key {
        section: "numerics",
        name: "velocity_max_iterations",
        // a warm-started solve takes 2-5 iterations; 1e5 only guards against absurd values
        kind: Kind::Count {
            min: 1,
            max: 100_000,
        },
        default: Default::Number(DEFAULT_PARAMETERS.velocity_max_iterations as f64),
        doc: "Most Newton iterations of one velocity solve before the time step is retried \
              smaller.",
        since: 2,
        get: |s| num(s.numerics.parameters.velocity_max_iterations as f64),
        set: |s, v| s.numerics.parameters.velocity_max_iterations = count(v, usize::MAX),
        ..KEY
    },
    Key {
        section: "numerics",
        name: "initial_step",
        kind: Kind::Number(Dim::Time),
        unit: "s",
        default: Default::Number(DEFAULT_PARAMETERS.initial_step),
        // from 1 ns to 1 min: the step controller grows or shrinks it at once; a first step
        // beyond a minute would step over the default schedule's 5 s ramps
        range: closed(1e-9, 60.0),
        doc: "First time step tried by the integrator.",
        since: 2,
        get: |s| num(s.numerics.parameters.initial_step),
        set: |s, v| s.numerics.parameters.initial_step = v.number(),
        ..KEY
    },
    Key {
        section: "numerics",
        name: "cycle_end_tol",
        default: Default::Number(DEFAULT_PARAMETERS.cycle_end_tol),
        // breakpoints are exact to ~1e-15; 1e-3 of a period would merge distinct events
        range: closed(1e-15, 1e-3),
        doc: "Relative tolerance for a stop time to count as a cycle end.",
        since: 2,
        get: |s| num(s.numerics.parameters.cycle_end_tol),
        set: |s, v| s.numerics.parameters.cycle_end_tol = v.number(),
        ..KEY
    },
    Key {
        section: "numerics",
        name: "sample_time_tol",
        default: Default::Number(DEFAULT_PARAMETERS.sample_time_tol),
        // a few ulps (1e-15) to 1e-6 of the time, far below any sample interval's share
        range: closed(1e-15, 1e-6),
        doc: "Relative slack with which a sample time still falls inside the last step.",
        since: 2,
        get: |s| num(s.numerics.parameters.sample_time_tol),
        set: |s, v| s.numerics.parameters.sample_time_tol = v.number(),
        ..KEY
    },
    // --- output ---
    Key {
        section: "output",
        name: "sample_interval",
        kind: Kind::Number(Dim::Time),
        unit: "s",
        default: Default::Text("5 s"),
        range: POSITIVE,
        doc: "Simulated time between logged samples.",
        get: |s| num(s.output.sample_interval),
        set: |s, v| s.output.sample_interval = v.number(),
        ..KEY
    },
    Key {
        section: "output",
        name: "time_scale",
        comment: "simulated seconds per playback second",
        default: Default::Number(60.0),
        range: POSITIVE,
        doc: "Simulated seconds per second of playback.",
        get: |s| num(s.output.time_scale),
        set: |s, v| s.output.time_scale = v.number(),
        ..KEY
    },
];

/// The sections, in file order.
pub fn sections() -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for k in KEYS {
        if !k.section.is_empty() && !out.contains(&k.section) {
            out.push(k.section);
        }
    }
    out
}

/// The keys of a section ("" for the top level), in file order.
pub fn keys_of(section: &str) -> Vec<&'static str> {
    KEYS.iter()
        .filter(|k| k.section == section)
        .map(|k| k.name)
        .collect()
}

/// The top-level keys of a file: `name`, `description` and the sections.
pub fn top_level() -> Vec<&'static str> {
    let mut out = keys_of("");
    out.extend(sections());
    out
}

/// The key `section.name`.
pub fn key(section: &str, name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.section == section && k.name == name)
}

/// The key of a dotted name (`friction.s_over_w`, `name`).
pub fn lookup(dotted: &str) -> Option<&'static Key> {
    match dotted.split_once('.') {
        Some((section, name)) => key(section, name),
        None => key("", dotted),
    }
}

/// The closest of `valid` to `key` (a typo's suggestion), if close enough.
pub fn suggestion(key: &str, valid: &[&str]) -> Option<String> {
    valid
        .iter()
        .map(|v| (strsim::levenshtein(key, v), *v))
        .filter(|(d, v)| *d <= 2.max(v.len() / 4) && *d < v.len())
        .min_by_key(|(d, _)| *d)
        .map(|(_, v)| v.to_string())
}

/// The message for an unknown dotted key, with a suggestion and the valid keys.
pub fn unknown_key(dotted: &str) -> ScenarioError {
    let (section, name) = dotted.split_once('.').unwrap_or(("", dotted));
    let mut msg = String::new();
    if section.is_empty() || !sections().contains(&section) {
        let top = top_level();
        let _ = write!(msg, "unknown top-level key `{section}`");
        if section.is_empty() {
            msg = format!("unknown top-level key `{name}`");
        }
        let probe = if section.is_empty() { name } else { section };
        if let Some(s) = sections().into_iter().find(|s| keys_of(s).contains(&probe)) {
            let _ = write!(msg, " (`{probe}` belongs in the [{s}] section)");
        } else if let Some(s) = suggestion(probe, &top) {
            let _ = write!(msg, " (did you mean `{s}`?)");
        }
        let _ = write!(msg, "; valid top-level keys: {}", top.join(", "));
        return schema(msg);
    }
    let fields = keys_of(section);
    let _ = write!(msg, "unknown key `{section}.{name}`");
    if let Some(other) = sections().into_iter().find(|s| keys_of(s).contains(&name)) {
        let _ = write!(msg, " (`{name}` belongs in the [{other}] section)");
    } else if let Some(s) = suggestion(name, &fields) {
        let _ = write!(msg, " (did you mean `{s}`?)");
    }
    let _ = write!(msg, "; valid keys in [{section}]: {}", fields.join(", "));
    schema(msg)
}

// ------------------------------------------------------------------------------------------------
// Resolution: the given values plus the defaults
// ------------------------------------------------------------------------------------------------

/// The values a file gives, by key (already converted to SI and checked against the kind).
#[derive(Debug, Clone, Default)]
pub struct Given {
    values: Vec<(&'static Key, Value)>,
}

impl Given {
    pub fn insert(&mut self, key: &'static Key, value: Value) {
        self.values.retain(|(k, _)| !std::ptr::eq(*k, key));
        self.values.push((key, value));
    }

    pub fn get(&self, section: &str, name: &str) -> Option<&Value> {
        self.values
            .iter()
            .find(|(k, _)| k.section == section && k.name == name)
            .map(|(_, v)| v)
    }

    pub fn has(&self, section: &str, name: &str) -> bool {
        self.get(section, name).is_some()
    }

    /// Whether a key of this alternative's side is given, the other side's, or neither.
    fn side_given(&self, k: &Key) -> Option<bool> {
        let mine = KEYS
            .iter()
            .filter(|o| o.section == k.section && o.exclusive == k.exclusive);
        if mine.into_iter().any(|o| self.has(o.section, o.name)) {
            return Some(true);
        }
        if k.exclusive.iter().any(|o| self.has(k.section, o)) {
            return Some(false);
        }
        None
    }
}

/// Whether `k` takes part in scenario `s` (being resolved from `given`).
fn applies(k: &Key, s: &Scenario, given: &Given) -> bool {
    match k.applies {
        Applies::Always => true,
        Applies::When { key: sel, values } => key(k.section, sel)
            .and_then(|sel| (sel.get)(s))
            .is_some_and(|v| values.contains(&v.text())),
        Applies::Alternative { by_default, .. } => given.side_given(k).unwrap_or(by_default),
    }
}

/// The resolved scenario of the given values: each key that applies takes its given value or
/// its default, in file order (a choice before the keys that depend on it). The conflicts
/// between keys are src/scenario/file.rs's to report before.
pub fn resolve(given: &Given) -> Result<Scenario, ScenarioError> {
    let mut s = Scenario::blank();
    for k in KEYS {
        if !applies(k, &s, given) {
            continue;
        }
        let value = match given.get(k.section, k.name) {
            Some(v) => Some(v.clone()),
            None => k.default_value()?,
        };
        if let Some(v) = value {
            (k.set)(&mut s, &v);
        }
    }
    Ok(s)
}

/// The default scenario: every key at its default (as an empty file resolves).
pub fn defaults() -> Scenario {
    // every default is a valid value of its key (tested), so this does not fail
    resolve(&Given::default()).unwrap_or_else(|_| Scenario::blank())
}

// ------------------------------------------------------------------------------------------------
// Typed get and set
// ------------------------------------------------------------------------------------------------

impl Scenario {
    /// A scenario with every field zero (the start of [`resolve`]): each section's derived
    /// `Default`, so a new field needs no edit here. (Not `Scenario: Default`, which would read
    /// as the default scenario: that is [`defaults`].)
    fn blank() -> Scenario {
        Scenario {
            name: String::new(),
            description: String::new(),
            geometry: super::Geometry::default(),
            material: super::Material::default(),
            kinetics: super::Kinetics::default(),
            friction: super::Friction::default(),
            schedule: super::Schedule::default(),
            numerics: super::Numerics::default(),
            output: super::Output::default(),
        }
    }

    /// The value of a dotted key (`friction.s_over_w`) in SI units; `Ok(None)` when the
    /// scenario does not use the key (`friction.mu_plus` under the ratchet law). An unknown key
    /// is an error with the same "did you mean" as in a file.
    pub fn get(&self, dotted: &str) -> Result<Option<Value>, ScenarioError> {
        let k = lookup(dotted).ok_or_else(|| unknown_key(dotted))?;
        Ok((k.get)(self))
    }

    /// The keys of schema version > 1 this scenario sets to other than their default (a sweep
    /// CSV written before that version cannot hold its results).
    pub fn newer_keys(&self) -> Vec<(&'static Key, u32)> {
        KEYS.iter()
            .filter(|k| k.since > 1)
            .filter(|k| {
                let v = (k.get)(self);
                v.is_some() && v != k.default_value().ok().flatten()
            })
            .map(|k| (k, k.since))
            .collect()
    }
}

// ------------------------------------------------------------------------------------------------
// The resolved TOML
// ------------------------------------------------------------------------------------------------

/// A float as a TOML literal that reads back to exactly the same value.
pub(crate) fn toml_float(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        // Debug prints the shortest representation that round-trips, always with a '.' or an
        // exponent, which is valid TOML float syntax ("0.0028", "158000.0", "3e-29").
        format!("{x:?}")
    }
}

fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// Writes the resolved scenario as a scenario file in SI units with every key that applies,
/// such that parsing it reads back the same [`Scenario`]. Driven by [`KEYS`]; the text is the
/// sweep-resume hash's (src/sweep/row.rs), so keys of version > 1 are left out at their
/// default.
pub fn to_resolved_toml(s: &Scenario) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "# Resolved scenario: SI units (m, s, Pa, K), every key given."
    );
    let mut section = "";
    for k in KEYS {
        let Some(value) = (k.get)(s) else { continue };
        if k.since > 1 && k.default_value().ok().flatten().as_ref() == Some(&value) {
            continue;
        }
        if k.section != section {
            section = k.section;
            let _ = writeln!(o, "\n[{section}]");
        }
        match (k.kind, &value) {
            (Kind::Text | Kind::File { .. }, v) => {
                let _ = writeln!(o, "{} = {}", k.name, toml_string(v.text()));
            }
            (Kind::Choice(_), v) => {
                let _ = writeln!(o, "{} = \"{}\"", k.name, v.text());
            }
            (Kind::Count { .. }, v) => {
                let _ = writeln!(o, "{} = {}", k.name, v.number() as u64);
            }
            (Kind::Table(columns), Value::Table(rows)) => {
                let heads: Vec<String> = columns
                    .iter()
                    .map(|c| format!("{} ({})", c.name, c.unit))
                    .collect();
                let _ = writeln!(o, "# [{}]", heads.join(", "));
                let _ = writeln!(o, "{} = [", k.name);
                for row in rows {
                    let cells: Vec<String> = row.iter().map(|x| toml_float(*x)).collect();
                    let _ = writeln!(o, "    [{}],", cells.join(", "));
                }
                let _ = writeln!(o, "]");
            }
            (_, v) => {
                let line = format!("{} = {}", k.name, toml_float(v.number()));
                let comment = if k.comment.is_empty() {
                    k.unit
                } else {
                    k.comment
                };
                if comment.is_empty() {
                    let _ = writeln!(o, "{line}");
                } else {
                    let _ = writeln!(o, "{line:<36}# {comment}");
                }
            }
        }
    }
    o
}

// ------------------------------------------------------------------------------------------------
// Generated documents: the key table (docs/scenario.md) and the JSON schema
// ------------------------------------------------------------------------------------------------

fn kind_text(k: &Key) -> String {
    match k.kind {
        Kind::Text => "string".to_string(),
        Kind::Number(Dim::Dimensionless) => "number".to_string(),
        Kind::Number(d) => format!("quantity ({})", dim_name(d)),
        Kind::Count { min, max } => format!("whole number in [{min}, {max}]"),
        Kind::Choice(names) => names
            .iter()
            .map(|n| format!("`\"{n}\"`"))
            .collect::<Vec<_>>()
            .join(", "),
        Kind::Table(c) => format!("array of {}s", row_shape(c).trim_start_matches("a ")),
        Kind::File { extension, .. } => format!("path to a .{extension} file"),
        Kind::Repeated(_) => "array of tables".to_string(),
    }
}

fn dim_name(d: Dim) -> &'static str {
    // Dim::name reads "dimensionless number" in messages; the tables say "dimensionless"
    match d {
        Dim::Dimensionless => "dimensionless",
        d => d.name(),
    }
}

fn default_text(k: &Key) -> String {
    match k.default {
        Default::None => "—".to_string(),
        Default::Number(x) if matches!(k.kind, Kind::Count { .. }) => format!("{}", x as u64),
        Default::Number(x) => format!("`{}`", fmt_num(x)),
        Default::Text(t) if matches!(k.kind, Kind::Number(_)) => format!("`\"{t}\"`"),
        Default::Text("") => "`\"\"`".to_string(),
        Default::Text(t) => format!("`\"{t}\"`"),
    }
}

fn range_text(k: &Key) -> String {
    match k.range {
        Some(r) => r
            .describe(k.unit)
            .trim_start_matches("must be ")
            .to_string(),
        None => String::new(),
    }
}

/// The key table of docs/scenario.md (the whole file), generated from [`KEYS`].
pub fn markdown() -> String {
    let mut o = String::new();
    let _ = writeln!(o, "# Scenario keys");
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "<!-- Generated from src/scenario/schema.rs by `GELCRAWL_BLESS_SCENARIO=1 cargo test --release \
         --test scenario_schema`; do not edit by hand. -->"
    );
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "Every key is optional; the defaults are the paper's experiment, spelled out in \
         scenarios/paper-c0.67-sw0.5.toml (the embedded default). Quantities are bare numbers \
         in SI units (m, s, Pa, K, m/s, Pa s, m^3) or strings with a unit (`\"0.8 cm\"`, \
         `\"2 min\"`, `\"158 kPa\"`, `\"42 degC\"`). Ranges are checked after the units are \
         converted; the checks between keys (e.g. dry_radius < reference_radius) are listed \
         in the doc column. `gelcrawl scenario --json-schema` prints the JSON schema of a \
         file. Schema version {SCHEMA_VERSION}: keys of a later version than 1 are left out of \
         the resolved TOML (`gelcrawl scenario FILE`) while at their default."
    );
    let mut section = None;
    for k in KEYS {
        if section != Some(k.section) {
            section = Some(k.section);
            let title = if k.section.is_empty() {
                "Top level".to_string()
            } else {
                format!("[{}]", k.section)
            };
            let _ = writeln!(o);
            let _ = writeln!(o, "## {title}");
            let _ = writeln!(o);
            let _ = writeln!(o, "| key | type | unit | default | range | description |");
            let _ = writeln!(o, "|---|---|---|---|---|---|");
        }
        let mut doc = k.doc.to_string();
        if !k.exclusive.is_empty() {
            let _ = write!(doc, " Not with: {}.", k.exclusive.join(", "));
        }
        if let Applies::When { key, values } = k.applies {
            let _ = write!(doc, " Only with {key} = {}.", quoted_list(values));
        }
        if k.since > 1 {
            let _ = write!(doc, " (Since version {}.)", k.since);
        }
        let _ = writeln!(
            o,
            "| `{}` | {} | {} | {} | {} | {} |",
            k.name,
            kind_text(k),
            k.unit,
            default_text(k),
            range_text(k),
            doc.replace('|', "\\|")
        );
    }
    o
}

fn json_kind(k: &Key) -> serde_json::Value {
    use serde_json::json;
    let quantity = |dim: Dim, unit: &str| {
        if dim == Dim::Dimensionless {
            json!({"type": "number"})
        } else {
            json!({"anyOf": [
                {"type": "number", "description": format!("SI units ({unit})")},
                {"type": "string", "description": format!("a {} with a unit", dim_name(dim))}
            ]})
        }
    };
    let mut v = match k.kind {
        Kind::Text => json!({"type": "string"}),
        Kind::Number(d) => {
            let mut v = quantity(d, k.unit);
            // the bounds apply to SI numbers; a string's unit is converted first
            if let (Some(r), Dim::Dimensionless) = (k.range, d)
                && let Some(obj) = v.as_object_mut()
            {
                if r.lo.is_finite() {
                    let name = if r.lo_open {
                        "exclusiveMinimum"
                    } else {
                        "minimum"
                    };
                    obj.insert(name.into(), json!(r.lo));
                }
                if r.hi.is_finite() {
                    let name = if r.hi_open {
                        "exclusiveMaximum"
                    } else {
                        "maximum"
                    };
                    obj.insert(name.into(), json!(r.hi));
                }
            }
            v
        }
        Kind::Count { min, max } => json!({"anyOf": [
            {"type": "integer", "minimum": min, "maximum": max},
            {"type": "string"}
        ]}),
        Kind::Choice(names) => json!({"type": "string", "enum": names}),
        Kind::Table(columns) => {
            let items: Vec<serde_json::Value> =
                columns.iter().map(|c| quantity(c.dim, c.unit)).collect();
            json!({"type": "array", "items": {
                "type": "array", "prefixItems": items,
                "minItems": columns.len(), "maxItems": columns.len()
            }})
        }
        Kind::File { extension, .. } => {
            json!({"type": "string", "pattern": format!("\\.{extension}$")})
        }
        Kind::Repeated(keys) => {
            let props: serde_json::Map<String, serde_json::Value> = keys
                .iter()
                .map(|k| (k.name.to_string(), json_kind(k)))
                .collect();
            json!({"type": "array", "items": {
                "type": "object", "properties": props, "additionalProperties": false
            }})
        }
    };
    if let Some(obj) = v.as_object_mut() {
        obj.insert("description".into(), json!(k.doc));
    }
    v
}

/// The JSON schema (draft 2020-12) of a scenario file, as TOML read into JSON: the sections,
/// their keys and each key's type (with the bounds of dimensionless numbers and the choices).
pub fn json_schema() -> serde_json::Value {
    use serde_json::json;
    let mut props = serde_json::Map::new();
    for k in KEYS.iter().filter(|k| k.section.is_empty()) {
        props.insert(k.name.to_string(), json_kind(k));
    }
    for section in sections() {
        let keys: serde_json::Map<String, serde_json::Value> = KEYS
            .iter()
            .filter(|k| k.section == section)
            .map(|k| (k.name.to_string(), json_kind(k)))
            .collect();
        let mut exclusive = Vec::new();
        for k in KEYS.iter().filter(|k| k.section == section) {
            for other in k.exclusive {
                exclusive.push(json!({"not": {"required": [k.name, other]}}));
            }
        }
        let mut s = json!({
            "type": "object",
            "properties": keys,
            "additionalProperties": false
        });
        if !exclusive.is_empty()
            && let Some(obj) = s.as_object_mut()
        {
            obj.insert("allOf".into(), json!(exclusive));
        }
        props.insert(section.to_string(), s);
    }
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "gelcrawl scenario",
        "description": format!("A gelcrawl scenario file (schema version {SCHEMA_VERSION}); \
                                docs/scenario.md"),
        "type": "object",
        "properties": props,
        "additionalProperties": false
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_is_declared_once_and_applies_to_known_choices() {
        for (i, k) in KEYS.iter().enumerate() {
            assert!(
                KEYS[..i]
                    .iter()
                    .all(|o| (o.section, o.name) != (k.section, k.name)),
                "{} twice",
                k.dotted()
            );
            assert!(!k.doc.is_empty(), "{} has no doc line", k.dotted());
            for other in k.exclusive {
                let o = key(k.section, other).expect("exclusive partner is a key");
                assert!(
                    o.exclusive.contains(&k.name),
                    "{other} does not exclude {}",
                    k.name
                );
            }
            if let Applies::When { key: sel, values } = k.applies {
                let Some(Key {
                    kind: Kind::Choice(names),
                    ..
                }) = key(k.section, sel)
                else {
                    panic!("{}: {sel} is not a choice", k.dotted());
                };
                assert!(values.iter().all(|v| names.contains(v)));
            }
        }
    }

    #[test]
    fn defaults_are_valid_values_in_their_range() {
        let s = defaults();
        for k in KEYS {
            let Some(v) = k.default_value().expect("default converts") else {
                continue;
            };
            let v = k.convert(v).expect("default is of the key's kind");
            if let (Some(r), Value::Number(x)) = (k.range, &v) {
                assert!(
                    r.contains(*x),
                    "{} default {x} outside its range",
                    k.dotted()
                );
            }
            if let Some(got) = (k.get)(&s) {
                assert_eq!(got, v, "{}", k.dotted());
            }
        }
        assert_eq!(
            s.numerics.parameters,
            crate::model::SolverParameters::default()
        );
        assert_eq!(
            DEFAULT_PARAMETERS,
            crate::model::SolverParameters::default()
        );
    }

    #[test]
    fn range_messages() {
        let r = POSITIVE.unwrap();
        assert_eq!(r.describe("m"), "must be > 0 m");
        assert_eq!(NON_NEGATIVE.unwrap().describe("s"), "must be >= 0 s");
        assert_eq!(
            closed(-1.0, 1.5).unwrap().describe(""),
            "must be in [-1, 1.5]"
        );
        assert_eq!(
            positive_up_to(0.1).unwrap().describe(""),
            "must be > 0 and <= 0.1"
        );
        assert_eq!(
            range(0.0, 1e9, true, true).unwrap().describe("Pa"),
            "must be > 0 Pa and < 1e9 Pa"
        );
        assert_eq!(FINITE.unwrap().describe("1/K"), "must be a finite number");
        assert!(!r.contains(f64::NAN) && !r.contains(0.0) && r.contains(1e-300));
    }

    /// The kinds later inputs need are carried through the generated documents: a file-valued
    /// key (a CSV profile), a repeated table with a key of each kind, an array with units.
    #[test]
    fn file_and_repeated_kinds_reach_the_json_schema() {
        static INNER: &[Key] = &[
            Key {
                name: "position",
                kind: Kind::Number(Dim::Length),
                unit: "m",
                doc: "where",
                ..KEY
            },
            Key {
                name: "profile",
                kind: Kind::File {
                    extension: "csv",
                    columns: SCHEDULE_TABLE,
                },
                doc: "a CSV profile",
                ..KEY
            },
        ];
        let repeated = Key {
            name: "stimulus",
            kind: Kind::Repeated(INNER),
            doc: "repeated",
            ..KEY
        };
        let j = json_kind(&repeated);
        assert_eq!(j["type"], "array");
        assert_eq!(
            j["items"]["properties"]["profile"]["pattern"],
            serde_json::json!("\\.csv$")
        );
        assert_eq!(kind_text(&INNER[1]), "path to a .csv file");
        let table = key("schedule", "table").unwrap();
        assert!(matches!(table.kind, Kind::Table(c) if c.len() == 2));
        assert_eq!(json_kind(table)["items"]["maxItems"], 2);
    }
}
