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

use std::cell::Cell;
use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde::de::{self, DeserializeOwned, Visitor};

use super::validate::{self, fmt_num};
use super::{
    ChiLaw, Confinement, Friction, FrictionLaw, Geometry, Kinetics, Material, Numerics, Output,
    Scenario, Schedule, SolverKind, StickLaw, Waveform,
};
use crate::units::{Dim, parse_quantity};

// ------------------------------------------------------------------------------------------------
// Errors
// ------------------------------------------------------------------------------------------------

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

fn schema(message: impl Into<String>) -> ScenarioError {
    ScenarioError::Schema {
        message: message.into(),
    }
}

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
// Schema
// ------------------------------------------------------------------------------------------------

/// The whole file as written (every key optional).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: Option<String>,
    pub description: Option<String>,
    pub geometry: Option<GeometryFile>,
    pub material: Option<MaterialFile>,
    pub kinetics: Option<KineticsFile>,
    pub friction: Option<FrictionFile>,
    pub schedule: Option<ScheduleFile>,
    pub numerics: Option<NumericsFile>,
    pub output: Option<OutputFile>,
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryFile {
    pub dry_radius: Option<Quantity>,
    pub dry_length: Option<Quantity>,
    pub reference_radius: Option<Quantity>,
    pub confinement: Option<Quantity>,
    pub channel_radius: Option<Quantity>,
}

/// Declares a fieldless enum read from one of a fixed set of strings (serde's derived enums give
/// confusing messages for values of the wrong type, e.g. `solver = 3`).
macro_rules! string_enum {
    ($(#[$meta:meta])* $name:ident { $($variant:ident => $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum $name {
            $($variant),+
        }

        impl $name {
            /// The accepted spellings.
            pub const NAMES: &'static [&'static str] = &[$($text),+];

            /// The spelling used in scenario files.
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: de::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                struct NameVisitor;
                impl Visitor<'_> for NameVisitor {
                    type Value = $name;
                    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                        write!(f, "one of the strings {}", quoted_list($name::NAMES))
                    }
                    fn visit_str<E: de::Error>(self, v: &str) -> Result<$name, E> {
                        match v {
                            $($text => Ok($name::$variant),)+
                            _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
                        }
                    }
                }
                deserializer.deserialize_str(NameVisitor)
            }
        }
    };
}

fn quoted_list(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

string_enum! {
    /// `material.chi_law`.
    ChiLawName { TwoState => "two-state", Afroze => "afroze" }
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    pub shear_modulus: Option<Quantity>,
    pub solvent_volume: Option<Quantity>,
    pub chi_law: Option<ChiLawName>,
    pub chi_cold: Option<Quantity>,
    pub chi_hot: Option<Quantity>,
    pub lcst: Option<Quantity>,
    pub transition_width: Option<Quantity>,
    pub afroze_a0: Option<Quantity>,
    pub afroze_b0: Option<Quantity>,
    pub afroze_a1: Option<Quantity>,
    pub afroze_b1: Option<Quantity>,
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KineticsFile {
    pub tau_swell: Option<Quantity>,
    pub tau_deswell: Option<Quantity>,
    pub thermal_lag: Option<Quantity>,
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionFile {
    pub mu_inf: Option<Quantity>,
    pub mu_bar: Option<Quantity>,
    pub b: Option<Quantity>,
    pub c0: Option<Quantity>,
    pub s_over_w: Option<Quantity>,
    pub mu_plus: Option<Quantity>,
    pub mu_minus: Option<Quantity>,
    pub stick: Option<StickName>,
    pub v_eps: Option<Quantity>,
    pub lubrication_viscosity: Option<Quantity>,
    pub lubrication_gap: Option<Quantity>,
}

string_enum! {
    /// `schedule.waveform`.
    WaveformName { Square => "square", Sine => "sine", Table => "table" }
}

impl WaveformName {
    /// The waveform-specific keys of `[schedule]` this waveform uses.
    fn keys(self) -> &'static [&'static str] {
        match self {
            WaveformName::Square => &["temp_cold", "temp_hot", "t_cold", "t_hot", "t_ramp"],
            WaveformName::Sine => &["temp_cold", "temp_hot", "period"],
            WaveformName::Table => &["table"],
        }
    }
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleFile {
    pub waveform: Option<WaveformName>,
    pub cycles: Option<Quantity>,
    pub settle_rtol: Option<Quantity>,
    pub temp_cold: Option<Quantity>,
    pub temp_hot: Option<Quantity>,
    pub t_cold: Option<Quantity>,
    pub t_hot: Option<Quantity>,
    pub t_ramp: Option<Quantity>,
    pub period: Option<Quantity>,
    pub table: Option<Vec<Vec<Quantity>>>,
}

string_enum! {
    /// `friction.stick`.
    StickName { Exact => "exact", Regularised => "regularised" }
}

string_enum! {
    /// `numerics.solver`.
    SolverName { Bdf => "bdf", Esdirk34 => "esdirk34", TrBdf2 => "tr-bdf2" }
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsFile {
    pub elements: Option<Quantity>,
    pub solver: Option<SolverName>,
    pub rtol: Option<Quantity>,
    pub atol: Option<Quantity>,
    pub max_steps: Option<Quantity>,
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputFile {
    pub sample_interval: Option<Quantity>,
    pub time_scale: Option<Quantity>,
}

/// Default values (the paper's experiment; table and sources in docs/model.md §10), as file text.
mod defaults {
    pub const DRY_RADIUS: &str = "0.28 cm";
    pub const DRY_LENGTH: &str = "0.8 cm";
    pub const REFERENCE_RADIUS: &str = "0.5 cm";
    pub const CONFINEMENT: f64 = 0.67;
    pub const SHEAR_MODULUS: &str = "158 kPa";
    pub const SOLVENT_VOLUME: f64 = 3.0e-29;
    pub const CHI_COLD: f64 = 0.243;
    pub const CHI_HOT: f64 = 0.55;
    pub const LCST: &str = "32 degC";
    pub const TRANSITION_WIDTH: &str = "0.5 K";
    pub const AFROZE_A0: f64 = -12.947;
    pub const AFROZE_B0: f64 = 0.04496;
    pub const AFROZE_A1: f64 = 17.92;
    pub const AFROZE_B1: f64 = -0.0569;
    pub const TAU_SWELL: &str = "40 s";
    pub const TAU_DESWELL: &str = "120 s";
    pub const THERMAL_LAG: &str = "0 s";
    pub const MU_INF: f64 = 0.89;
    pub const MU_BAR: f64 = 1.0;
    pub const B: f64 = 1.453;
    pub const C0: f64 = 0.1748;
    pub const S_OVER_W: f64 = 0.5;
    pub const V_EPS: &str = "1e-8 m/s";
    pub const LUBRICATION_VISCOSITY: &str = "1e-3 Pa s";
    pub const LUBRICATION_GAP: &str = "1 um";
    pub const CYCLES: f64 = 8.0;
    pub const TEMP_COLD: &str = "22 degC";
    pub const TEMP_HOT: &str = "42 degC";
    pub const T_COLD: &str = "2 min";
    pub const T_HOT: &str = "6 min";
    pub const T_RAMP: &str = "5 s";
    pub const PERIOD: &str = "8 min";
    pub const ELEMENTS: f64 = 100.0;
    pub const RTOL: f64 = 1e-6;
    pub const ATOL: f64 = 1e-9;
    pub const MAX_STEPS: f64 = 200000.0;
    pub const SAMPLE_INTERVAL: &str = "5 s";
    pub const TIME_SCALE: f64 = 60.0;
}

/// A default value: text with units, or a bare number.
enum Fallback {
    Text(&'static str),
    Number(f64),
}

impl From<&'static str> for Fallback {
    fn from(s: &'static str) -> Self {
        Fallback::Text(s)
    }
}

impl From<f64> for Fallback {
    fn from(x: f64) -> Self {
        Fallback::Number(x)
    }
}

/// Resolves an optional quantity to SI, falling back to `default`.
fn get(
    value: &Option<Quantity>,
    field: &str,
    dim: Dim,
    default: impl Into<Fallback>,
) -> Result<f64, ScenarioError> {
    match value {
        Some(q) => q.to_si(field, dim),
        None => match default.into() {
            Fallback::Number(x) => Ok(x),
            Fallback::Text(s) => Quantity::Text(s.to_string()).to_si(field, dim),
        },
    }
}

/// Resolves an optional whole number, checking `[min, max]` (the same ranges validate uses).
fn get_count(
    value: &Option<Quantity>,
    field: &str,
    default: f64,
    (min, max): (u64, u64),
) -> Result<u64, ScenarioError> {
    let x = get(value, field, Dim::Dimensionless, default)?;
    validate::check_count(field, x, min, max)?;
    // In range and whole, so the conversion is exact.
    Ok(x as u64)
}

/// Names of the keys given among `keys` (for conflict messages).
fn given<'a>(keys: &[(&'a str, bool)]) -> Vec<&'a str> {
    keys.iter().filter(|(_, g)| *g).map(|(k, _)| *k).collect()
}

/// `singular` for one key, `plural` for several.
fn verb<'a>(keys: &[&str], singular: &'a str, plural: &'a str) -> &'a str {
    if keys.len() == 1 { singular } else { plural }
}

fn join_keys(keys: &[&str]) -> String {
    keys.join(", ")
}

impl ScenarioFile {
    /// Reads the schema from a parsed TOML table. Unknown sections and keys are rejected with the
    /// list of valid keys; a wrong value type names the dotted key.
    pub fn from_table(table: toml::Table) -> Result<ScenarioFile, ScenarioError> {
        check_keys(&table)?;
        // a wrong value type names the key it is found at (`geometry.dry_radius: invalid
        // type: ...`)
        serde_path_to_error::deserialize(table).map_err(|e| {
            let path = e.path().to_string();
            let message = e.inner().message().to_string();
            schema(if path == "." {
                message
            } else {
                format!("{path}: {message}")
            })
        })
    }

    /// Converts to the resolved scenario (SI units, defaults filled in). Does not run the range
    /// checks of [`validate::validate`].
    pub fn resolve(&self) -> Result<Scenario, ScenarioError> {
        Ok(Scenario {
            name: self.name.clone().unwrap_or_else(|| "unnamed".to_string()),
            description: self.description.clone().unwrap_or_default(),
            geometry: resolve_geometry(&self.geometry.clone().unwrap_or_default())?,
            material: resolve_material(&self.material.clone().unwrap_or_default())?,
            kinetics: resolve_kinetics(&self.kinetics.clone().unwrap_or_default())?,
            friction: resolve_friction(&self.friction.clone().unwrap_or_default())?,
            schedule: resolve_schedule(&self.schedule.clone().unwrap_or_default())?,
            numerics: resolve_numerics(&self.numerics.clone().unwrap_or_default())?,
            output: resolve_output(&self.output.clone().unwrap_or_default())?,
        })
    }
}

fn resolve_geometry(g: &GeometryFile) -> Result<Geometry, ScenarioError> {
    use defaults as d;
    let confinement = match (&g.confinement, &g.channel_radius) {
        (Some(c), Some(r)) => {
            return Err(schema(format!(
                "geometry: give either confinement (c = R_0/R - 1) or channel_radius, not both \
                 (found confinement = {} and channel_radius = {:?})",
                c.raw(),
                r.raw()
            )));
        }
        (Some(c), None) => Confinement::Ratio(c.to_si("geometry.confinement", Dim::Dimensionless)?),
        (None, Some(r)) => {
            Confinement::ChannelRadius(r.to_si("geometry.channel_radius", Dim::Length)?)
        }
        (None, None) => Confinement::Ratio(d::CONFINEMENT),
    };
    Ok(Geometry {
        dry_radius: get(
            &g.dry_radius,
            "geometry.dry_radius",
            Dim::Length,
            d::DRY_RADIUS,
        )?,
        dry_length: get(
            &g.dry_length,
            "geometry.dry_length",
            Dim::Length,
            d::DRY_LENGTH,
        )?,
        reference_radius: get(
            &g.reference_radius,
            "geometry.reference_radius",
            Dim::Length,
            d::REFERENCE_RADIUS,
        )?,
        confinement,
    })
}

fn resolve_material(m: &MaterialFile) -> Result<Material, ScenarioError> {
    use defaults as d;
    let law = m.chi_law.unwrap_or(ChiLawName::TwoState);
    let law_text = match (m.chi_law, law) {
        (None, _) => "chi_law is \"two-state\" (the default)",
        (Some(_), ChiLawName::TwoState) => "chi_law = \"two-state\"",
        (Some(_), ChiLawName::Afroze) => "chi_law = \"afroze\"",
    };
    let afroze_keys = given(&[
        ("afroze_a0", m.afroze_a0.is_some()),
        ("afroze_b0", m.afroze_b0.is_some()),
        ("afroze_a1", m.afroze_a1.is_some()),
        ("afroze_b1", m.afroze_b1.is_some()),
    ]);
    let two_state_keys = given(&[
        ("chi_cold", m.chi_cold.is_some()),
        ("chi_hot", m.chi_hot.is_some()),
    ]);
    let dl = Dim::Dimensionless;
    let chi_law = match law {
        ChiLawName::TwoState => {
            if !afroze_keys.is_empty() {
                return Err(schema(format!(
                    "material: {} only {} to chi_law = \"afroze\", but {law_text}; \
                     set chi_law = \"afroze\" or remove {}",
                    join_keys(&afroze_keys),
                    verb(&afroze_keys, "applies", "apply"),
                    verb(&afroze_keys, "it", "them"),
                )));
            }
            ChiLaw::TwoState {
                chi_cold: get(&m.chi_cold, "material.chi_cold", dl, d::CHI_COLD)?,
                chi_hot: get(&m.chi_hot, "material.chi_hot", dl, d::CHI_HOT)?,
            }
        }
        ChiLawName::Afroze => {
            if !two_state_keys.is_empty() {
                return Err(schema(format!(
                    "material: {} only {} to chi_law = \"two-state\", but {law_text} \
                     (which uses afroze_a0, afroze_b0, afroze_a1, afroze_b1); remove {}",
                    join_keys(&two_state_keys),
                    verb(&two_state_keys, "applies", "apply"),
                    verb(&two_state_keys, "it", "them"),
                )));
            }
            ChiLaw::Afroze {
                a0: get(&m.afroze_a0, "material.afroze_a0", dl, d::AFROZE_A0)?,
                b0: get(&m.afroze_b0, "material.afroze_b0", dl, d::AFROZE_B0)?,
                a1: get(&m.afroze_a1, "material.afroze_a1", dl, d::AFROZE_A1)?,
                b1: get(&m.afroze_b1, "material.afroze_b1", dl, d::AFROZE_B1)?,
            }
        }
    };
    Ok(Material {
        shear_modulus: get(
            &m.shear_modulus,
            "material.shear_modulus",
            Dim::Pressure,
            d::SHEAR_MODULUS,
        )?,
        solvent_volume: get(
            &m.solvent_volume,
            "material.solvent_volume",
            Dim::Volume,
            d::SOLVENT_VOLUME,
        )?,
        lcst: get(&m.lcst, "material.lcst", Dim::Temperature, d::LCST)?,
        transition_width: get(
            &m.transition_width,
            "material.transition_width",
            Dim::TemperatureDifference,
            d::TRANSITION_WIDTH,
        )?,
        chi_law,
    })
}

fn resolve_kinetics(k: &KineticsFile) -> Result<Kinetics, ScenarioError> {
    use defaults as d;
    Ok(Kinetics {
        tau_swell: get(&k.tau_swell, "kinetics.tau_swell", Dim::Time, d::TAU_SWELL)?,
        tau_deswell: get(
            &k.tau_deswell,
            "kinetics.tau_deswell",
            Dim::Time,
            d::TAU_DESWELL,
        )?,
        thermal_lag: get(
            &k.thermal_lag,
            "kinetics.thermal_lag",
            Dim::Time,
            d::THERMAL_LAG,
        )?,
    })
}

fn resolve_friction(f: &FrictionFile) -> Result<Friction, ScenarioError> {
    use defaults as d;
    let dl = Dim::Dimensionless;
    let ratchet_keys = given(&[
        ("mu_inf", f.mu_inf.is_some()),
        ("mu_bar", f.mu_bar.is_some()),
        ("b", f.b.is_some()),
        ("c0", f.c0.is_some()),
        ("s_over_w", f.s_over_w.is_some()),
    ]);
    let law = match (&f.mu_plus, &f.mu_minus) {
        (Some(plus), Some(minus)) => {
            if !ratchet_keys.is_empty() {
                return Err(schema(format!(
                    "friction: {} {} the ratchet law (eqs. 4.1-4.2) and cannot be combined with \
                     explicit mu_plus/mu_minus; remove one or the other",
                    join_keys(&ratchet_keys),
                    verb(&ratchet_keys, "sets", "set"),
                )));
            }
            FrictionLaw::Explicit {
                mu_plus: plus.to_si("friction.mu_plus", dl)?,
                mu_minus: minus.to_si("friction.mu_minus", dl)?,
            }
        }
        (Some(_), None) | (None, Some(_)) => {
            let (has, missing) = if f.mu_plus.is_some() {
                ("mu_plus", "mu_minus")
            } else {
                ("mu_minus", "mu_plus")
            };
            return Err(schema(format!(
                "friction: {has} is given without {missing}; give both (explicit coefficients) \
                 or neither (ratchet law from s_over_w, eqs. 4.1-4.2)"
            )));
        }
        (None, None) => FrictionLaw::Ratchet {
            mu_inf: get(&f.mu_inf, "friction.mu_inf", dl, d::MU_INF)?,
            mu_bar: get(&f.mu_bar, "friction.mu_bar", dl, d::MU_BAR)?,
            b: get(&f.b, "friction.b", dl, d::B)?,
            c0: get(&f.c0, "friction.c0", dl, d::C0)?,
            s_over_w: get(&f.s_over_w, "friction.s_over_w", dl, d::S_OVER_W)?,
        },
    };
    Ok(Friction {
        law,
        stick: match f.stick.unwrap_or(StickName::Exact) {
            StickName::Exact => StickLaw::Exact,
            StickName::Regularised => StickLaw::Regularised,
        },
        v_eps: get(&f.v_eps, "friction.v_eps", Dim::Velocity, d::V_EPS)?,
        lubrication_viscosity: get(
            &f.lubrication_viscosity,
            "friction.lubrication_viscosity",
            Dim::Viscosity,
            d::LUBRICATION_VISCOSITY,
        )?,
        lubrication_gap: get(
            &f.lubrication_gap,
            "friction.lubrication_gap",
            Dim::Length,
            d::LUBRICATION_GAP,
        )?,
    })
}

fn resolve_schedule(s: &ScheduleFile) -> Result<Schedule, ScenarioError> {
    use defaults as d;
    let waveform = s.waveform.unwrap_or(WaveformName::Square);
    let present = [
        ("temp_cold", s.temp_cold.is_some()),
        ("temp_hot", s.temp_hot.is_some()),
        ("t_cold", s.t_cold.is_some()),
        ("t_hot", s.t_hot.is_some()),
        ("t_ramp", s.t_ramp.is_some()),
        ("period", s.period.is_some()),
        ("table", s.table.is_some()),
    ];
    let foreign: Vec<&str> = present
        .iter()
        .filter(|(k, g)| *g && !waveform.keys().contains(k))
        .map(|(k, _)| *k)
        .collect();
    if !foreign.is_empty() {
        let chosen = if s.waveform.is_some() {
            format!("waveform = \"{}\"", waveform.name())
        } else {
            format!("waveform \"{}\" (the default)", waveform.name())
        };
        let owners: Vec<&str> = [
            WaveformName::Square,
            WaveformName::Sine,
            WaveformName::Table,
        ]
        .into_iter()
        .filter(|w| foreign.iter().any(|k| w.keys().contains(k)))
        .map(WaveformName::name)
        .collect();
        let does = verb(&foreign, "does", "do");
        let belong = verb(&foreign, "belongs", "belong");
        let owners = owners
            .iter()
            .map(|w| format!("\"{w}\""))
            .collect::<Vec<_>>()
            .join(" or ");
        return Err(schema(format!(
            "schedule: {keys} {does} not apply to {chosen}, which takes waveform, cycles, {own}; \
             {keys} {belong} to waveform = {owners}",
            keys = join_keys(&foreign),
            own = join_keys(waveform.keys()),
        )));
    }
    let temp = Dim::Temperature;
    let waveform = match waveform {
        WaveformName::Square => Waveform::Square {
            temp_cold: get(&s.temp_cold, "schedule.temp_cold", temp, d::TEMP_COLD)?,
            temp_hot: get(&s.temp_hot, "schedule.temp_hot", temp, d::TEMP_HOT)?,
            t_cold: get(&s.t_cold, "schedule.t_cold", Dim::Time, d::T_COLD)?,
            t_hot: get(&s.t_hot, "schedule.t_hot", Dim::Time, d::T_HOT)?,
            t_ramp: get(&s.t_ramp, "schedule.t_ramp", Dim::Time, d::T_RAMP)?,
        },
        WaveformName::Sine => Waveform::Sine {
            temp_cold: get(&s.temp_cold, "schedule.temp_cold", temp, d::TEMP_COLD)?,
            temp_hot: get(&s.temp_hot, "schedule.temp_hot", temp, d::TEMP_HOT)?,
            period: get(&s.period, "schedule.period", Dim::Time, d::PERIOD)?,
        },
        WaveformName::Table => {
            let Some(rows) = &s.table else {
                return Err(schema(
                    "schedule.table is required when waveform = \"table\": give one period as \
                     [time, temperature] pairs, e.g. table = [[\"0 min\", \"42 degC\"], \
                     [\"2 min\", \"22 degC\"], [\"8 min\", \"42 degC\"]]",
                ));
            };
            let mut points = Vec::with_capacity(rows.len());
            for (i, row) in rows.iter().enumerate() {
                let [time, temperature] = row.as_slice() else {
                    return Err(schema(format!(
                        "schedule.table[{i}]: expected a [time, temperature] pair, found {} \
                         value{}",
                        row.len(),
                        if row.len() == 1 { "" } else { "s" }
                    )));
                };
                points.push((
                    time.to_si(&format!("schedule.table[{i}][0]"), Dim::Time)?,
                    temperature.to_si(&format!("schedule.table[{i}][1]"), temp)?,
                ));
            }
            Waveform::Table { points }
        }
    };
    let cycles = get_count(
        &s.cycles,
        "schedule.cycles",
        d::CYCLES,
        validate::CYCLES_RANGE,
    )?;
    let settle_rtol = match &s.settle_rtol {
        Some(q) => Some(q.to_si("schedule.settle_rtol", Dim::Dimensionless)?),
        None => None,
    };
    Ok(Schedule {
        waveform,
        // Within CYCLES_RANGE, hence within u32.
        cycles: u32::try_from(cycles).unwrap_or(u32::MAX),
        settle_rtol,
    })
}

fn resolve_numerics(n: &NumericsFile) -> Result<Numerics, ScenarioError> {
    use defaults as d;
    let dl = Dim::Dimensionless;
    let elements = get_count(
        &n.elements,
        "numerics.elements",
        d::ELEMENTS,
        validate::ELEMENTS_RANGE,
    )?;
    let max_steps = get_count(
        &n.max_steps,
        "numerics.max_steps",
        d::MAX_STEPS,
        validate::MAX_STEPS_RANGE,
    )?;
    Ok(Numerics {
        elements: usize::try_from(elements).unwrap_or(usize::MAX),
        solver: match n.solver.unwrap_or(SolverName::Bdf) {
            SolverName::Bdf => SolverKind::Bdf,
            SolverName::Esdirk34 => SolverKind::Esdirk34,
            SolverName::TrBdf2 => SolverKind::TrBdf2,
        },
        rtol: get(&n.rtol, "numerics.rtol", dl, d::RTOL)?,
        atol: get(&n.atol, "numerics.atol", dl, d::ATOL)?,
        max_steps: usize::try_from(max_steps).unwrap_or(usize::MAX),
    })
}

fn resolve_output(o: &OutputFile) -> Result<Output, ScenarioError> {
    use defaults as d;
    Ok(Output {
        sample_interval: get(
            &o.sample_interval,
            "output.sample_interval",
            Dim::Time,
            d::SAMPLE_INTERVAL,
        )?,
        time_scale: get(
            &o.time_scale,
            "output.time_scale",
            Dim::Dimensionless,
            d::TIME_SCALE,
        )?,
    })
}

// ------------------------------------------------------------------------------------------------
// Unknown keys and type errors, with dotted key paths
// ------------------------------------------------------------------------------------------------

/// The field names a derived `Deserialize` struct asks for (captured with a probe deserializer),
/// so the lists of valid keys in error messages always match the schema types.
fn fields_of<T: DeserializeOwned>() -> &'static [&'static str] {
    #[derive(Debug)]
    struct Probed;
    impl fmt::Display for Probed {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("probe")
        }
    }
    impl std::error::Error for Probed {}
    impl de::Error for Probed {
        fn custom<M: fmt::Display>(_: M) -> Self {
            Probed
        }
    }
    struct Probe<'a>(&'a Cell<&'static [&'static str]>);
    impl<'de> de::Deserializer<'de> for Probe<'_> {
        type Error = Probed;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Probed> {
            Err(Probed)
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _name: &'static str,
            fields: &'static [&'static str],
            _visitor: V,
        ) -> Result<V::Value, Probed> {
            self.0.set(fields);
            Err(Probed)
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
            option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
            ignored_any
        }
    }
    let cell = Cell::new(&[][..]);
    let _ = T::deserialize(Probe(&cell));
    cell.get()
}

/// The sections of the file and the keys each accepts.
fn sections() -> [(&'static str, &'static [&'static str]); 7] {
    [
        ("geometry", fields_of::<GeometryFile>()),
        ("material", fields_of::<MaterialFile>()),
        ("kinetics", fields_of::<KineticsFile>()),
        ("friction", fields_of::<FrictionFile>()),
        ("schedule", fields_of::<ScheduleFile>()),
        ("numerics", fields_of::<NumericsFile>()),
        ("output", fields_of::<OutputFile>()),
    ]
}

fn suggestion(key: &str, valid: &[&str]) -> Option<String> {
    valid
        .iter()
        .map(|v| (strsim::levenshtein(key, v), *v))
        .filter(|(d, v)| *d <= 2.max(v.len() / 4) && *d < v.len())
        .min_by_key(|(d, _)| *d)
        .map(|(_, v)| v.to_string())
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

/// Rejects unknown sections and keys (and sections that are not tables) before deserializing.
fn check_keys(table: &toml::Table) -> Result<(), ScenarioError> {
    let top = fields_of::<ScenarioFile>();
    let sections = sections();
    for (key, value) in table {
        if !top.contains(&key.as_str()) {
            let mut msg = format!("unknown top-level key `{key}`");
            if let Some((section, _)) = sections.iter().find(|(_, f)| f.contains(&key.as_str())) {
                let _ = write!(msg, " (`{key}` belongs in the [{section}] section)");
            } else if let Some(s) = suggestion(key, top) {
                let _ = write!(msg, " (did you mean `{s}`?)");
            }
            let _ = write!(msg, "; valid top-level keys: {}", join_keys(top));
            return Err(schema(msg));
        }
        let Some((_, fields)) = sections.iter().find(|(s, _)| *s == key) else {
            continue; // name, description: type-checked by serde
        };
        let toml::Value::Table(section) = value else {
            return Err(schema(format!(
                "`{key}` must be a table (a [{key}] section), found {}",
                type_name(value)
            )));
        };
        for sub in section.keys() {
            if fields.contains(&sub.as_str()) {
                continue;
            }
            let mut msg = format!("unknown key `{key}.{sub}`");
            if let Some((other, _)) = sections.iter().find(|(_, f)| f.contains(&sub.as_str())) {
                let _ = write!(msg, " (`{sub}` belongs in the [{other}] section)");
            } else if let Some(s) = suggestion(sub, fields) {
                let _ = write!(msg, " (did you mean `{s}`?)");
            }
            let _ = write!(msg, "; valid keys in [{key}]: {}", join_keys(fields));
            return Err(schema(msg));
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

/// The keys of the same section that `section.key` excludes: confinement and channel_radius
/// exclude each other, as do the ratchet keys and mu_plus/mu_minus.
pub fn exclusive_with(section: &str, key: &str) -> &'static [&'static str] {
    match (section, key) {
        ("geometry", "confinement") => &["channel_radius"],
        ("geometry", "channel_radius") => &["confinement"],
        ("friction", k) if EXPLICIT_KEYS.contains(&k) => &RATCHET_KEYS,
        ("friction", k) if RATCHET_KEYS.contains(&k) => &EXPLICIT_KEYS,
        _ => &[],
    }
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
    let scenario = ScenarioFile::from_table(table)?.resolve()?;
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

// ------------------------------------------------------------------------------------------------
// Writing the resolved scenario back
// ------------------------------------------------------------------------------------------------

/// A float as a TOML literal that reads back to exactly the same value.
/// The `settle_rtol` line of a resolved `[schedule]`, only when it is set (a scenario without it
/// resolves to the same text, and so the same scenario hash, as before the key existed).
fn settle_line(o: &mut String, settle_rtol: Option<f64>) {
    if let Some(x) = settle_rtol {
        let _ = writeln!(o, "settle_rtol = {}", toml_float(x));
    }
}

fn toml_float(x: f64) -> String {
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

/// Writes the resolved scenario as a scenario file in SI units with every key filled in, such
/// that [`parse_scenario_str`] reads back the same [`Scenario`].
pub fn to_resolved_toml(s: &Scenario) -> String {
    let mut out = String::new();
    let o = &mut out;
    let num = |o: &mut String, key: &str, x: f64, unit: &str| {
        let line = format!("{key} = {}", toml_float(x));
        if unit.is_empty() {
            let _ = writeln!(o, "{line}");
        } else {
            let _ = writeln!(o, "{line:<36}# {unit}");
        }
    };
    let _ = writeln!(
        o,
        "# Resolved scenario: SI units (m, s, Pa, K), every key given."
    );
    let _ = writeln!(o, "name = {}", toml_string(&s.name));
    let _ = writeln!(o, "description = {}", toml_string(&s.description));

    let g = &s.geometry;
    let _ = writeln!(o, "\n[geometry]");
    num(o, "dry_radius", g.dry_radius, "m");
    num(o, "dry_length", g.dry_length, "m");
    num(o, "reference_radius", g.reference_radius, "m");
    match g.confinement {
        Confinement::Ratio(c) => num(o, "confinement", c, ""),
        Confinement::ChannelRadius(r) => num(o, "channel_radius", r, "m"),
    }

    let m = &s.material;
    let _ = writeln!(o, "\n[material]");
    num(o, "shear_modulus", m.shear_modulus, "Pa");
    num(o, "solvent_volume", m.solvent_volume, "m^3");
    match m.chi_law {
        ChiLaw::TwoState { chi_cold, chi_hot } => {
            let _ = writeln!(o, "chi_law = \"two-state\"");
            num(o, "chi_cold", chi_cold, "");
            num(o, "chi_hot", chi_hot, "");
        }
        ChiLaw::Afroze { a0, b0, a1, b1 } => {
            let _ = writeln!(o, "chi_law = \"afroze\"");
            num(o, "afroze_a0", a0, "");
            num(o, "afroze_b0", b0, "1/K");
            num(o, "afroze_a1", a1, "");
            num(o, "afroze_b1", b1, "1/K");
        }
    }
    num(o, "lcst", m.lcst, "K");
    num(o, "transition_width", m.transition_width, "K");

    let k = &s.kinetics;
    let _ = writeln!(o, "\n[kinetics]");
    num(o, "tau_swell", k.tau_swell, "s");
    num(o, "tau_deswell", k.tau_deswell, "s");
    num(o, "thermal_lag", k.thermal_lag, "s");

    let f = &s.friction;
    let _ = writeln!(o, "\n[friction]");
    match f.law {
        FrictionLaw::Ratchet {
            mu_inf,
            mu_bar,
            b,
            c0,
            s_over_w,
        } => {
            num(o, "mu_inf", mu_inf, "");
            num(o, "mu_bar", mu_bar, "");
            num(o, "b", b, "");
            num(o, "c0", c0, "");
            num(o, "s_over_w", s_over_w, "");
        }
        FrictionLaw::Explicit { mu_plus, mu_minus } => {
            num(o, "mu_plus", mu_plus, "");
            num(o, "mu_minus", mu_minus, "");
        }
    }
    let _ = writeln!(o, "stick = \"{}\"", f.stick.name());
    num(o, "v_eps", f.v_eps, "m/s");
    num(o, "lubrication_viscosity", f.lubrication_viscosity, "Pa s");
    num(o, "lubrication_gap", f.lubrication_gap, "m");

    let sc = &s.schedule;
    let _ = writeln!(o, "\n[schedule]");
    match &sc.waveform {
        Waveform::Square {
            temp_cold,
            temp_hot,
            t_cold,
            t_hot,
            t_ramp,
        } => {
            let _ = writeln!(o, "waveform = \"square\"");
            let _ = writeln!(o, "cycles = {}", sc.cycles);
            settle_line(o, sc.settle_rtol);
            num(o, "temp_cold", *temp_cold, "K");
            num(o, "temp_hot", *temp_hot, "K");
            num(o, "t_cold", *t_cold, "s");
            num(o, "t_hot", *t_hot, "s");
            num(o, "t_ramp", *t_ramp, "s");
        }
        Waveform::Sine {
            temp_cold,
            temp_hot,
            period,
        } => {
            let _ = writeln!(o, "waveform = \"sine\"");
            let _ = writeln!(o, "cycles = {}", sc.cycles);
            settle_line(o, sc.settle_rtol);
            num(o, "temp_cold", *temp_cold, "K");
            num(o, "temp_hot", *temp_hot, "K");
            num(o, "period", *period, "s");
        }
        Waveform::Table { points } => {
            let _ = writeln!(o, "waveform = \"table\"");
            let _ = writeln!(o, "cycles = {}", sc.cycles);
            settle_line(o, sc.settle_rtol);
            let _ = writeln!(o, "# [time (s), temperature (K)]");
            let _ = writeln!(o, "table = [");
            for (t, temp) in points {
                let _ = writeln!(o, "    [{}, {}],", toml_float(*t), toml_float(*temp));
            }
            let _ = writeln!(o, "]");
        }
    }

    let n = &s.numerics;
    let _ = writeln!(o, "\n[numerics]");
    let _ = writeln!(o, "elements = {}", n.elements);
    let _ = writeln!(o, "solver = \"{}\"", n.solver.name());
    num(o, "rtol", n.rtol, "");
    num(o, "atol", n.atol, "");
    let _ = writeln!(o, "max_steps = {}", n.max_steps);

    let out_ = &s.output;
    let _ = writeln!(o, "\n[output]");
    num(o, "sample_interval", out_.sample_interval, "s");
    num(
        o,
        "time_scale",
        out_.time_scale,
        "simulated seconds per playback second",
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_lists_come_from_the_schema() {
        assert_eq!(
            fields_of::<ScenarioFile>(),
            &[
                "name",
                "description",
                "geometry",
                "material",
                "kinetics",
                "friction",
                "schedule",
                "numerics",
                "output"
            ]
        );
        assert!(fields_of::<FrictionFile>().contains(&"mu_plus"));
        assert_eq!(
            fields_of::<OutputFile>(),
            &["sample_interval", "time_scale"]
        );
    }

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
            suggestion("mu_pluss", fields_of::<FrictionFile>()),
            Some("mu_plus".into())
        );
        assert_eq!(suggestion("zzzzzz", fields_of::<FrictionFile>()), None);
        assert_eq!(
            suggestion("frction", fields_of::<ScenarioFile>()),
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
            let text = format!("v = {}", toml_float(x));
            let t: toml::Table = text.parse().unwrap();
            assert_eq!(t["v"].as_float(), Some(x), "{text}");
        }
    }
}
