//! The error of reading a scenario, and the number formats of its messages. This module imports
//! nothing else of `scenario/`: schema, file, validate and source all build on it.

use std::path::PathBuf;

/// Everything that can go wrong reading a scenario. Each message is one line naming the field
/// (as a dotted key, e.g. `friction.mu_plus`), the offending value and what is accepted.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The scenario file could not be read.
    #[error("cannot read scenario file {}: {source}", .path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The text is not valid TOML. `line` and `column` are 1-based (column in characters).
    #[error("{source_name}:{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        source_name: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// Unknown section or key, wrong value type, or keys that cannot be combined.
    #[error("{message}")]
    Schema { message: String },
    /// A quantity whose number or unit could not be read.
    #[error("{field} = {value:?}: {message}")]
    Unit {
        field: String,
        value: String,
        message: String,
    },
    /// A value outside its physical range. `range` says what is accepted.
    #[error("{field} = {value} is out of range: {range}")]
    Invalid {
        field: String,
        value: String,
        range: String,
    },
    /// A malformed command-line override.
    #[error("invalid override {text:?}: {message}")]
    Override { text: String, message: String },
}

impl PartialEq for ScenarioError {
    /// Structural equality; I/O errors compare by path and [`std::io::ErrorKind`].
    fn eq(&self, other: &Self) -> bool {
        use ScenarioError::*;
        match (self, other) {
            (
                Io {
                    path: p1,
                    source: s1,
                },
                Io {
                    path: p2,
                    source: s2,
                },
            ) => p1 == p2 && s1.kind() == s2.kind(),
            (
                Syntax {
                    source_name: a1,
                    line: l1,
                    column: c1,
                    message: m1,
                },
                Syntax {
                    source_name: a2,
                    line: l2,
                    column: c2,
                    message: m2,
                },
            ) => a1 == a2 && l1 == l2 && c1 == c2 && m1 == m2,
            (Schema { message: m1 }, Schema { message: m2 }) => m1 == m2,
            (
                Unit {
                    field: f1,
                    value: v1,
                    message: m1,
                },
                Unit {
                    field: f2,
                    value: v2,
                    message: m2,
                },
            ) => f1 == f2 && v1 == v2 && m1 == m2,
            (
                Invalid {
                    field: f1,
                    value: v1,
                    range: r1,
                },
                Invalid {
                    field: f2,
                    value: v2,
                    range: r2,
                },
            ) => f1 == f2 && v1 == v2 && r1 == r2,
            (
                Override {
                    text: t1,
                    message: m1,
                },
                Override {
                    text: t2,
                    message: m2,
                },
            ) => t1 == t2 && m1 == m2,
            _ => false,
        }
    }
}

pub(crate) fn schema(message: impl Into<String>) -> ScenarioError {
    ScenarioError::Schema {
        message: message.into(),
    }
}

/// A number for messages: plain decimals for ordinary magnitudes, scientific otherwise.
pub fn fmt_num(x: f64) -> String {
    crate::format::message(x)
}

/// A derived number for messages, to about four significant digits.
pub fn fmt_approx(x: f64) -> String {
    crate::format::approx(x)
}

/// A number with its unit, for messages (`0.003 m`; a bare number when `unit` is empty).
pub(crate) fn with_unit(x: f64, unit: &str) -> String {
    if unit.is_empty() {
        fmt_num(x)
    } else {
        format!("{} {unit}", fmt_num(x))
    }
}
