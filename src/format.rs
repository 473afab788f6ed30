//! Every number gelcrawl turns into text, in one place: the shortest round-trip text of override
//! values, numbers in messages, fixed-decimal report columns, CSV cells and tick labels. Each
//! keeps its exact form (the golden outputs, tests/golden, and the sweep-resume hash depend on
//! it).

/// `x` in Rust's shortest round-trip form, positional for magnitudes in [1e-4, `upper`) (and
/// for 0, infinities and NaN), scientific (`1e-9`, `7.6e-10`) otherwise.
fn shortest_below(x: f64, upper: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..upper).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The shortest text that reads back as exactly `x`: positional between 1e-4 and 1e15
/// (`0.25`, `120`), scientific outside (`1e-9`, `7.6e-10`). Override values (`--set`, grid axes,
/// fit and optimize parameters) and the sweep CSV's numbers.
pub fn shortest(x: f64) -> String {
    shortest_below(x, 1e15)
}

/// A number for messages: plain decimals for ordinary magnitudes (1e-4 to 1e7), scientific
/// otherwise.
pub fn message(x: f64) -> String {
    shortest_below(x, 1e7)
}

/// A derived number for messages, to about four significant digits.
pub fn approx(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || !(1e-4..1e7).contains(&x.abs()) {
        return message(x);
    }
    let decimals = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// `x` with `prec` decimals, "-" when missing or not finite (report columns).
pub fn fixed(x: Option<f64>, prec: usize) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v:.prec$}"),
        _ => "-".into(),
    }
}

/// [`fixed`], with a tiny negative value that rounds to "-0.000" shown as zero (comparison
/// tables).
pub fn fixed_unsigned_zero(x: Option<f64>, prec: usize) -> String {
    let text = fixed(x, prec);
    match text.strip_prefix('-') {
        Some(rest) if !rest.is_empty() && rest.chars().all(|c| c == '0' || c == '.') => {
            rest.to_string()
        }
        _ => text,
    }
}

/// A ratio as a signed percentage with one decimal (`+1.2%`, never `-0.0%`), "-" when missing
/// or not finite.
pub fn percent(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{:+.1}%", v * 100.0).replace("-0.0%", "+0.0%"),
        _ => "-".into(),
    }
}

/// `x` rounded to a whole number below 10^6, else in exponent form (a huge but valid value
/// must not print hundreds of digits).
pub fn whole_or_exp(x: f64) -> String {
    if x.abs() < 1e6 {
        format!("{x:.0}")
    } else {
        format!("{x:.3e}")
    }
}

/// A number cell: Rust's shortest round-trip form (in exponent form from 1e16 on, where the
/// plain form would print up to 309 digits), empty when missing or not finite.
pub fn cell(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() && v.abs() >= 1e16 => format!("{v:e}"),
        Some(v) if v.is_finite() => format!("{v}"),
        _ => String::new(),
    }
}

/// The cell of `x` times 10^`exp10` (a unit conversion, e.g. 2 for m to cm): [`cell`] of the
/// product, or, when the product overflows f64 (a 1e308 m step is 1e310 cm), the shortest form
/// of `x` with its exponent shifted, so that a finite value never becomes an empty cell.
pub fn cell_scaled(x: Option<f64>, exp10: i32) -> String {
    let Some(v) = x.filter(|v| v.is_finite()) else {
        return String::new();
    };
    let scaled = v * 10f64.powi(exp10);
    if scaled.is_finite() && (scaled == 0.0) == (v == 0.0) {
        return cell(Some(scaled));
    }
    let text = format!("{v:e}");
    match text.split_once('e') {
        Some((mantissa, exp)) => match exp.parse::<i32>() {
            Ok(e) => format!("{mantissa}e{}", e + exp10),
            Err(_) => text,
        },
        None => text,
    }
}

/// A number for a tick label on an axis spanning `span`: as many decimals as the tick spacing
/// needs, no trailing zeros, round-off next to zero shown as 0, no "-0".
pub fn tick_in(v: f64, span: f64) -> String {
    let span = if span.is_finite() && span > 0.0 {
        span
    } else {
        v.abs().max(1.0)
    };
    if v.abs() < 1e-9 * span {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) && span < 1e-2 || a >= 1e5 {
        return format!("{v:.1e}");
    }
    // ticks are about span/10 apart: one more digit than that spacing's
    let decimals = (-(span / 10.0).log10()).ceil().max(0.0) as usize + 1;
    let t = format!("{v:.decimals$}");
    let t = if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    };
    if t == "-0" { "0".into() } else { t }
}

/// [`tick_in`] for a value on its own (the span taken from the value).
pub fn tick(v: f64) -> String {
    tick_in(v, v.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_read_cleanly() {
        assert_eq!(tick_in(0.30000000000000004, 1.0), "0.3");
        assert_eq!(tick_in(-1.4e-17, 0.35), "0");
        assert_eq!(tick_in(-0.0, 1.0), "0");
        assert_eq!(tick_in(0.15, 0.35), "0.15");
        assert_eq!(tick_in(60.0, 64.0), "60");
        assert_eq!(tick_in(-0.00001, 0.00005), "-1.0e-5");
        assert_eq!(tick(12.0), "12");
        assert_eq!(tick(0.125), "0.125");
    }

    #[test]
    fn shortest_round_trips_and_switches_to_exponents() {
        for x in [
            0.25,
            120.0,
            1e-9,
            7.6e-10,
            0.003,
            1e15,
            123456789.0,
            -2.5e-7,
        ] {
            let t = shortest(x);
            assert_eq!(t.parse::<f64>().unwrap(), x, "{t}");
        }
        assert_eq!(shortest(1e-9), "1e-9");
        assert_eq!(shortest(0.003), "0.003");
        assert_eq!(shortest(1e14), "100000000000000");
        assert_eq!(shortest(1e15), "1e15");
        assert_eq!(message(1e7), "1e7");
        assert_eq!(message(9999999.0), "9999999");
    }

    #[test]
    fn fixed_columns() {
        assert_eq!(fixed(Some(0.123456), 3), "0.123");
        assert_eq!(fixed(None, 3), "-");
        assert_eq!(fixed(Some(f64::NAN), 3), "-");
        assert_eq!(fixed_unsigned_zero(Some(-1e-9), 4), "0.0000");
        assert_eq!(fixed_unsigned_zero(Some(-0.5), 1), "-0.5");
        assert_eq!(fixed_unsigned_zero(None, 4), "-");
        assert_eq!(percent(Some(-1e-6)), "+0.0%");
        assert_eq!(percent(Some(0.0123)), "+1.2%");
        assert_eq!(approx(4.56789), "4.568");
        assert_eq!(approx(1234.56), "1235");
        assert_eq!(whole_or_exp(2.5e6), "2.500e6");
    }

    #[test]
    fn cells_never_lose_a_finite_value() {
        assert_eq!(cell(Some(0.5)), "0.5");
        assert_eq!(cell(Some(1e16)), "1e16");
        assert_eq!(cell(None), "");
        assert_eq!(cell_scaled(Some(0.5), 2), "50");
        assert_eq!(cell_scaled(Some(1e308), 2), "1e310");
    }
}
