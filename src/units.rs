//! Physical quantities written with units ("0.8 cm", "2 min", "42 degC"), converted to SI.
//!
//! Scenario files may give any dimensional quantity either as a bare number, which is taken to be
//! in SI units (m, s, Pa, K, m/s, Pa s, m^3), or as a string holding a number followed by a unit.
//! Whitespace between the number and the unit is optional. Units are case-sensitive (`mPa` is
//! not `MPa`).

use std::fmt;

/// The physical dimension a quantity is expected to have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dim {
    Length,
    Time,
    Pressure,
    /// An absolute temperature: `degC` adds 273.15.
    Temperature,
    /// A temperature difference: `K` and `degC` are the same size.
    TemperatureDifference,
    Velocity,
    Viscosity,
    Volume,
    /// A pure number (no unit allowed).
    Dimensionless,
}

impl Dim {
    /// Every dimension that takes a unit (all but `Dimensionless`).
    pub const WITH_UNITS: [Dim; 8] = [
        Dim::Length,
        Dim::Time,
        Dim::Pressure,
        Dim::Temperature,
        Dim::TemperatureDifference,
        Dim::Velocity,
        Dim::Viscosity,
        Dim::Volume,
    ];

    /// Human-readable name used in error messages.
    pub fn name(self) -> &'static str {
        match self {
            Dim::Length => "length",
            Dim::Time => "time",
            Dim::Pressure => "pressure",
            Dim::Temperature => "temperature",
            Dim::TemperatureDifference => "temperature difference",
            Dim::Velocity => "velocity",
            Dim::Viscosity => "viscosity",
            Dim::Volume => "volume",
            Dim::Dimensionless => "dimensionless number",
        }
    }

    /// The SI unit a bare number is taken to be in ("" for dimensionless).
    pub fn si_unit(self) -> &'static str {
        match self {
            Dim::Length => "m",
            Dim::Time => "s",
            Dim::Pressure => "Pa",
            Dim::Temperature | Dim::TemperatureDifference => "K",
            Dim::Velocity => "m/s",
            Dim::Viscosity => "Pa s",
            Dim::Volume => "m^3",
            Dim::Dimensionless => "",
        }
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a quantity could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnitError {
    #[error("empty value: expected a {dim} such as {example:?}")]
    Empty { dim: Dim, example: &'static str },
    #[error("{text:?} does not start with a number: expected a {dim} such as {example:?}")]
    NotANumber {
        text: String,
        dim: Dim,
        example: &'static str,
    },
    #[error("unknown {dim} unit {unit:?}; accepted units: {}", .accepted.join(", "))]
    UnknownUnit {
        unit: String,
        dim: Dim,
        accepted: &'static [&'static str],
    },
    #[error("a dimensionless number takes no unit, found {unit:?}")]
    UnexpectedUnit { unit: String },
}

const LENGTH_UNITS: &[&str] = &["m", "cm", "mm", "um", "µm", "nm"];
const TIME_UNITS: &[&str] = &["s", "ms", "min", "h"];
const PRESSURE_UNITS: &[&str] = &["Pa", "kPa", "MPa"];
const TEMPERATURE_UNITS: &[&str] = &["K", "degC", "°C", "C"];
const VELOCITY_UNITS: &[&str] = &["m/s", "cm/s", "mm/s", "um/s", "µm/s", "nm/s"];
const VISCOSITY_UNITS: &[&str] = &["Pa s", "mPa s", "Pa*s", "mPa*s", "Pa·s", "mPa·s"];
const VOLUME_UNITS: &[&str] = &["m^3", "cm^3", "nm^3"];
const DIMENSIONLESS_UNITS: &[&str] = &[];

/// The units accepted for a dimension (spelling variants included).
pub fn accepted_units(dim: Dim) -> &'static [&'static str] {
    match dim {
        Dim::Length => LENGTH_UNITS,
        Dim::Time => TIME_UNITS,
        Dim::Pressure => PRESSURE_UNITS,
        Dim::Temperature | Dim::TemperatureDifference => TEMPERATURE_UNITS,
        Dim::Velocity => VELOCITY_UNITS,
        Dim::Viscosity => VISCOSITY_UNITS,
        Dim::Volume => VOLUME_UNITS,
        Dim::Dimensionless => DIMENSIONLESS_UNITS,
    }
}

fn example(dim: Dim) -> &'static str {
    match dim {
        Dim::Length => "0.8 cm",
        Dim::Time => "2 min",
        Dim::Pressure => "158 kPa",
        Dim::Temperature => "42 degC",
        Dim::TemperatureDifference => "0.5 K",
        Dim::Velocity => "1e-8 m/s",
        Dim::Viscosity => "1 mPa s",
        Dim::Volume => "3e-29 m^3",
        Dim::Dimensionless => "0.5",
    }
}

/// Offset from degrees Celsius to kelvin.
pub const CELSIUS_OFFSET: f64 = 273.15;

/// A decimal number as written: mantissa text and decimal exponent.
struct Decimal<'a> {
    mantissa: &'a str,
    exponent: i64,
}

impl Decimal<'_> {
    /// The value times 10^shift, rounded once (so "0.35" with shift -2 gives exactly the f64
    /// nearest to 0.0035, which multiplying by 0.01 would not).
    fn scaled(&self, shift: i64) -> f64 {
        let exponent = self.exponent.saturating_add(shift);
        format!("{}e{exponent}", self.mantissa)
            .parse::<f64>()
            .unwrap_or(f64::NAN)
    }
}

/// Splits `text` into the longest leading decimal number and the rest.
/// Grammar: `[+-] digits [. digits] [(e|E) [+-] digits]` with at least one digit in the mantissa.
fn split_number(text: &str) -> Option<(Decimal<'_>, &str)> {
    let bytes = text.as_bytes();
    let mut i = 0;
    if i < bytes.len() && (bytes[i] == b'+' || bytes[i] == b'-') {
        i += 1;
    }
    let mut mantissa_digits = 0;
    while i < bytes.len() && bytes[i].is_ascii_digit() {
        i += 1;
        mantissa_digits += 1;
    }
    if i < bytes.len() && bytes[i] == b'.' {
        i += 1;
        while i < bytes.len() && bytes[i].is_ascii_digit() {
            i += 1;
            mantissa_digits += 1;
        }
    }
    if mantissa_digits == 0 {
        return None;
    }
    // Every byte consumed is ASCII, so these indices are char boundaries.
    let mantissa = &text[..i];
    let mut exponent = 0;
    // An exponent only counts if digits follow it ("5e" followed by a unit is not an exponent).
    if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
        let mut j = i + 1;
        if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
            j += 1;
        }
        let digits_start = j;
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        if j > digits_start {
            // Absurdly long exponents saturate (the value becomes 0 or infinite).
            let negative = bytes[i + 1] == b'-';
            exponent = text[digits_start..j].parse::<i64>().unwrap_or(i64::MAX / 2);
            if negative {
                exponent = -exponent;
            }
            i = j;
        }
    }
    Some((Decimal { mantissa, exponent }, &text[i..]))
}

/// Canonical spelling of a unit: multiplication signs become one space, runs of whitespace one
/// space, the Greek mu becomes the micro sign.
fn normalise_unit(unit: &str) -> String {
    let replaced: String = unit
        .chars()
        .map(|c| match c {
            '*' | '·' | '⋅' => ' ',
            'μ' => 'µ',
            c => c,
        })
        .collect();
    replaced.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// How a unit converts to SI: value x 10^shift x factor + offset.
struct Conversion {
    shift: i64,
    factor: f64,
    offset: f64,
}

const fn pow10(shift: i64) -> Conversion {
    Conversion {
        shift,
        factor: 1.0,
        offset: 0.0,
    }
}

const fn times(factor: f64) -> Conversion {
    Conversion {
        shift: 0,
        factor,
        offset: 0.0,
    }
}

/// The conversion of `unit` to SI, or `None` if the unit is not known for `dim`.
fn conversion(unit: &str, dim: Dim) -> Option<Conversion> {
    Some(match (dim, unit) {
        (Dim::Length, "m") => pow10(0),
        (Dim::Length, "cm") => pow10(-2),
        (Dim::Length, "mm") => pow10(-3),
        (Dim::Length, "um" | "µm") => pow10(-6),
        (Dim::Length, "nm") => pow10(-9),

        (Dim::Time, "s") => pow10(0),
        (Dim::Time, "ms") => pow10(-3),
        (Dim::Time, "min") => times(60.0),
        (Dim::Time, "h") => times(3600.0),

        (Dim::Pressure, "Pa") => pow10(0),
        (Dim::Pressure, "kPa") => pow10(3),
        (Dim::Pressure, "MPa") => pow10(6),

        (Dim::Temperature, "K") => pow10(0),
        (Dim::Temperature, "degC" | "°C" | "C" | "℃") => Conversion {
            shift: 0,
            factor: 1.0,
            offset: CELSIUS_OFFSET,
        },
        (Dim::TemperatureDifference, "K" | "degC" | "°C" | "C" | "℃") => pow10(0),

        (Dim::Velocity, "m/s") => pow10(0),
        (Dim::Velocity, "cm/s") => pow10(-2),
        (Dim::Velocity, "mm/s") => pow10(-3),
        (Dim::Velocity, "um/s" | "µm/s") => pow10(-6),
        (Dim::Velocity, "nm/s") => pow10(-9),

        (Dim::Viscosity, "Pa s") => pow10(0),
        (Dim::Viscosity, "mPa s") => pow10(-3),

        (Dim::Volume, "m^3" | "m³") => pow10(0),
        (Dim::Volume, "cm^3" | "cm³") => pow10(-6),
        (Dim::Volume, "nm^3" | "nm³") => pow10(-27),

        _ => return None,
    })
}

/// Parses a quantity such as `"0.8 cm"` or `"42 degC"` and returns its value in SI units.
///
/// A number without a unit is taken to be in SI units already (as bare TOML numbers are).
/// For [`Dim::Dimensionless`] no unit is allowed.
pub fn parse_quantity(text: &str, dim: Dim) -> Result<f64, UnitError> {
    let trimmed = text.trim();
    if trimmed.is_empty() {
        return Err(UnitError::Empty {
            dim,
            example: example(dim),
        });
    }
    let Some((number, rest)) = split_number(trimmed) else {
        return Err(UnitError::NotANumber {
            text: trimmed.to_string(),
            dim,
            example: example(dim),
        });
    };
    let unit = normalise_unit(rest);
    if unit.is_empty() {
        return Ok(number.scaled(0));
    }
    if dim == Dim::Dimensionless {
        return Err(UnitError::UnexpectedUnit { unit });
    }
    let Some(c) = conversion(&unit, dim) else {
        return Err(UnitError::UnknownUnit {
            unit,
            dim,
            accepted: accepted_units(dim),
        });
    };
    Ok(number.scaled(c.shift) * c.factor + c.offset)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
    }

    fn ok(text: &str, dim: Dim, expected: f64) {
        let got = parse_quantity(text, dim).unwrap_or_else(|e| panic!("{text:?}: {e}"));
        assert!(
            close(got, expected),
            "{text:?}: got {got}, expected {expected}"
        );
    }

    #[test]
    fn lengths() {
        ok("0.8 cm", Dim::Length, 0.008);
        ok("0.8cm", Dim::Length, 0.008);
        ok("  2.8 mm ", Dim::Length, 0.0028);
        ok("1 um", Dim::Length, 1e-6);
        ok("1 µm", Dim::Length, 1e-6);
        ok("1 μm", Dim::Length, 1e-6); // Greek mu
        ok("3 nm", Dim::Length, 3e-9);
        ok("0.003 m", Dim::Length, 0.003);
        ok("0.003", Dim::Length, 0.003);
    }

    #[test]
    fn times() {
        ok("2 min", Dim::Time, 120.0);
        ok("40 s", Dim::Time, 40.0);
        ok("1.5 h", Dim::Time, 5400.0);
        ok("5 ms", Dim::Time, 0.005);
        ok("5ms", Dim::Time, 0.005);
    }

    #[test]
    fn pressures_and_viscosities() {
        ok("158 kPa", Dim::Pressure, 158e3);
        ok("1.2 MPa", Dim::Pressure, 1.2e6);
        ok("10 Pa", Dim::Pressure, 10.0);
        ok("1 mPa s", Dim::Viscosity, 1e-3);
        ok("1e-3 Pa s", Dim::Viscosity, 1e-3);
        ok("1e-3 Pa*s", Dim::Viscosity, 1e-3);
        ok("1e-3 Pa·s", Dim::Viscosity, 1e-3);
        ok("1e-3   Pa   s", Dim::Viscosity, 1e-3);
        ok("2 mPa*s", Dim::Viscosity, 2e-3);
    }

    #[test]
    fn temperatures() {
        ok("42 degC", Dim::Temperature, 315.15);
        ok("42degC", Dim::Temperature, 315.15);
        ok("22 °C", Dim::Temperature, 295.15);
        ok("22 C", Dim::Temperature, 295.15);
        ok("315.15 K", Dim::Temperature, 315.15);
        ok("-10 degC", Dim::Temperature, 263.15);
        ok("0.5 K", Dim::TemperatureDifference, 0.5);
        ok("0.5 degC", Dim::TemperatureDifference, 0.5);
    }

    #[test]
    fn velocities_and_volumes() {
        ok("1e-8 m/s", Dim::Velocity, 1e-8);
        ok("10 um/s", Dim::Velocity, 1e-5);
        ok("2 mm/s", Dim::Velocity, 2e-3);
        ok("5 nm/s", Dim::Velocity, 5e-9);
        ok("3e-29 m^3", Dim::Volume, 3e-29);
        ok("30 nm^3", Dim::Volume, 3e-26);
        ok("1 cm^3", Dim::Volume, 1e-6);
        ok("3E-29m^3", Dim::Volume, 3e-29);
    }

    #[test]
    fn numbers() {
        ok("0.5", Dim::Dimensionless, 0.5);
        ok("-12.947", Dim::Dimensionless, -12.947);
        ok("+.5", Dim::Dimensionless, 0.5);
        ok("5.", Dim::Dimensionless, 5.0);
        ok("1e3", Dim::Dimensionless, 1000.0);
    }

    #[test]
    fn errors() {
        let e = parse_quantity("0.28 inch", Dim::Length).unwrap_err();
        assert!(matches!(e, UnitError::UnknownUnit { .. }));
        let msg = e.to_string();
        assert!(
            msg.contains("\"inch\"") && msg.contains("m, cm, mm, um"),
            "{msg}"
        );

        // Case matters: "mpa" is not a pressure unit.
        assert!(parse_quantity("1 mpa", Dim::Pressure).is_err());
        // Right unit, wrong dimension.
        let msg = parse_quantity("2 min", Dim::Length)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("length unit \"min\""), "{msg}");
        assert!(parse_quantity("", Dim::Time).is_err());
        assert!(parse_quantity("cm", Dim::Length).is_err());
        assert!(parse_quantity("inf", Dim::Length).is_err());
        assert!(parse_quantity("nan K", Dim::Temperature).is_err());
        assert!(parse_quantity(".", Dim::Length).is_err());
        assert!(parse_quantity("-", Dim::Length).is_err());
        assert!(parse_quantity("1.2.3 m", Dim::Length).is_err());
        let msg = parse_quantity("0.5 cm", Dim::Dimensionless)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("no unit"), "{msg}");
    }

    #[test]
    fn decimal_prefixes_round_once() {
        // 0.35 * 0.01 would give 0.0034999999999999996.
        assert_eq!(parse_quantity("0.35 cm", Dim::Length), Ok(0.0035));
        assert_eq!(parse_quantity("0.28 cm", Dim::Length), Ok(0.0028));
        assert_eq!(parse_quantity("3e-29 m^3", Dim::Volume), Ok(3e-29));
        assert_eq!(parse_quantity("30 nm^3", Dim::Volume), Ok(3e-26));
        assert_eq!(parse_quantity("1e-5 mm/s", Dim::Velocity), Ok(1e-8));
        assert_eq!(parse_quantity("158 kPa", Dim::Pressure), Ok(158e3));
        assert_eq!(
            parse_quantity("1e99999999999999999999 m", Dim::Length),
            Ok(f64::INFINITY)
        );
        assert_eq!(parse_quantity("1e-99999999999 m", Dim::Length), Ok(0.0));
    }

    #[test]
    fn exponent_needs_digits() {
        // "5e" is not an exponent: the unit would be "em", unknown.
        assert!(parse_quantity("5em", Dim::Length).is_err());
        ok("5e0 m", Dim::Length, 5.0);
    }

    #[test]
    fn never_panics_on_odd_input() {
        for text in [
            "µ", "1µ", "°", "1 °", "é1", "1e", "1e+", "1e+m", "--1", "\u{0}", "1 m/s/s",
        ] {
            for dim in [
                Dim::Length,
                Dim::Velocity,
                Dim::Temperature,
                Dim::Dimensionless,
            ] {
                let _ = parse_quantity(text, dim);
            }
        }
    }

    #[test]
    fn every_listed_unit_parses() {
        for dim in Dim::WITH_UNITS {
            for unit in accepted_units(dim) {
                let text = format!("1 {unit}");
                assert!(parse_quantity(&text, dim).is_ok(), "{text} as {dim}");
            }
        }
    }
}
