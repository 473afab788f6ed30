//! Grid axes (`--axis KEY=VALUES`, sweep dimensions, fit and optimize parameters) and the
//! scenario of every grid point: what compare, sweep, fit, optimize and plot share.

use crate::error::{Context, Result, bail};
use crate::scenario::{Scenario, ScenarioSource, Value};

/// One axis of the grid: a scenario key and the values it takes (as override texts).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub key: String,
    pub values: Vec<String>,
}

/// Parses `KEY=VALUES`: VALUES is a comma list (`0,0.2,0.5`, `2 min,40 min`) or a linear range
/// `START:STOP:COUNT` with both ends included (`0.1:1:10`, `1 min:5 min:3`).
pub fn parse_axis(text: &str) -> Result<Axis> {
    parse_axis_within(text, crate::limits::MAX_GRID_POINTS)
}

/// [`parse_axis`] with a range of at most `max_points` values (refused before any is made).
pub fn parse_axis_within(text: &str, max_points: usize) -> Result<Axis> {
    let usage = "expected KEY=VALUES with VALUES a list like 0,0.2,0.5 or a range \
                 START:STOP:COUNT like 0.1:1:10";
    let Some((key, values)) = text.split_once('=') else {
        bail!("--axis {text:?}: no '=' ({usage})");
    };
    let key = key.trim();
    if key.is_empty() || key.split('.').any(|p| p.trim().is_empty()) {
        bail!("--axis {text:?}: the key {key:?} is not a dotted scenario key ({usage})");
    }
    let values = values.trim();
    let values = if values.contains(':') {
        parse_range(values, max_points).with_context(|| format!("--axis {text:?}"))?
    } else {
        let list: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
        if list.iter().any(String::is_empty) {
            bail!("--axis {text:?}: empty value in the list ({usage})");
        }
        list
    };
    Ok(Axis {
        key: key.to_string(),
        values,
    })
}

/// Splits "1.5 min" into (1.5, "min"); a bare number has an empty unit.
pub fn number_and_unit(text: &str) -> Result<(f64, String)> {
    let text = text.trim();
    let (num, unit) = text.split_once(char::is_whitespace).unwrap_or((text, ""));
    let x: f64 = num
        .parse()
        .with_context(|| format!("{num:?} is not a number"))?;
    if !x.is_finite() {
        bail!("{num:?} is not a finite number");
    }
    Ok((x, unit.trim().to_string()))
}

/// How the values of a range are spaced between its two ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    #[default]
    Linear,
    /// Equal ratios between neighbours; both ends must be positive.
    Log,
}

/// `count` values from `start` to `stop` (texts with an optional unit, both ends included), as
/// override texts with the unit of the ends.
pub fn range_values(
    start: &str,
    stop: &str,
    count: usize,
    spacing: Spacing,
) -> Result<Vec<String>> {
    let (a, unit_a) = number_and_unit(start)?;
    let (b, unit_b) = number_and_unit(stop)?;
    if unit_a != unit_b {
        bail!("the range {start:?} to {stop:?} mixes units {unit_a:?} and {unit_b:?}");
    }
    if count == 0 {
        bail!("the range {start:?} to {stop:?} has no values: its count must be >= 1");
    }
    if spacing == Spacing::Log && !(a > 0.0 && b > 0.0) {
        bail!("a log range needs positive ends, got {start:?} to {stop:?}");
    }
    let value = |i: usize| {
        let f = if count == 1 {
            0.0
        } else {
            i as f64 / (count - 1) as f64
        };
        let x = match spacing {
            Spacing::Linear => a + (b - a) * f,
            Spacing::Log => a * (b / a).powf(f),
        };
        // round away the binary noise of the division so labels read 0.3, not 0.30000000000000004
        let x = format!("{:.12e}", x).parse::<f64>().unwrap_or(x);
        if unit_a.is_empty() {
            crate::format::shortest(x)
        } else {
            format!("{} {unit_a}", crate::format::shortest(x))
        }
    };
    Ok((0..count).map(value).collect())
}

/// `START:STOP:COUNT` or `START:STOP:COUNT:log`.
fn parse_range(text: &str, max_points: usize) -> Result<Vec<String>> {
    let parts: Vec<&str> = text.split(':').collect();
    let (start, stop, count, spacing) = match parts[..] {
        [a, b, n] => (a, b, n, Spacing::Linear),
        [a, b, n, s] if s.trim() == "log" => (a, b, n, Spacing::Log),
        [a, b, n, s] if s.trim() == "linear" => (a, b, n, Spacing::Linear),
        _ => {
            bail!("the range {text:?} must have the form START:STOP:COUNT or START:STOP:COUNT:log")
        }
    };
    let n: usize = count
        .trim()
        .parse()
        .ok()
        .filter(|&n| n >= 1)
        .with_context(|| format!("the count {count:?} is not a whole number >= 1"))?;
    if n > max_points {
        bail!(
            "the count {n} is above the limit of {max_points} grid points: use fewer values, or \
             raise the limit with --max-points"
        );
    }
    range_values(start, stop, n, spacing)
}

/// Refuses axes that repeat a key (the later axis would silently replace the earlier one's
/// values) or that combine keys excluding each other (the later would silently win).
pub fn check_axis_keys(keys: &[&str]) -> Result<()> {
    check_varied_keys(keys, "the axes")
}

/// [`check_axis_keys`] for any list of varied keys, `what` naming them in the message ("the
/// axes" of compare and sweep, "--vary" of optimize).
pub fn check_varied_keys(keys: &[&str], what: &str) -> Result<()> {
    let norm = |k: &str| k.split('.').map(str::trim).collect::<Vec<_>>().join(".");
    let excludes = |a: &str, b: &str| match a.split_once('.') {
        Some((section, key)) => crate::scenario::file::exclusive_with(section, key)
            .iter()
            .any(|k| format!("{section}.{k}") == b),
        None => false,
    };
    for (i, a) in keys.iter().enumerate() {
        let a = norm(a);
        for b in &keys[..i] {
            let b = norm(b);
            if a == b {
                bail!("the axis {a} is given twice: give all its values in one axis");
            }
            if excludes(&a, &b) {
                bail!(
                    "{what} {b} and {a} set the same thing and cannot be combined (a point's {a} \
                     would replace its {b}): keep one of them"
                );
            }
        }
    }
    Ok(())
}

/// One grid point: its axis values and its scenario.
#[derive(Debug, Clone)]
pub struct Point {
    pub labels: Vec<(String, String)>,
    pub scenario: Scenario,
}

/// "key=value, key=value" (or "base scenario" for a grid without axes).
pub fn describe(labels: &[(String, String)]) -> String {
    if labels.is_empty() {
        return "base scenario".into();
    }
    labels
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Point {
    pub fn describe(&self) -> String {
        describe(&self.labels)
    }
}

/// The (key, value) labels of a grid point.
pub type Labels = Vec<(String, String)>;

/// One dimension of a grid: its values, each a set of labels (one key, or several zipped keys
/// advancing together).
pub type Dimension = Vec<Labels>;

/// Every combination of the values of the dimensions, the last dimension varying fastest.
pub fn cartesian(dims: &[Dimension]) -> Vec<Labels> {
    let mut combos: Vec<Labels> = vec![Vec::new()];
    for dim in dims {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                dim.iter().map(move |labels| {
                    let mut c = c.clone();
                    c.extend(labels.iter().cloned());
                    c
                })
            })
            .collect();
    }
    combos
}

pub use crate::parallel::with_jobs;

/// Every point of the cartesian product of `axes` (the last axis varies fastest), each loaded
/// from `source` with the common `overrides` and its own axis values. All points are loaded (and
/// validated) before anything runs, so a bad value fails at once. An axis of one of two
/// exclusive keys (confinement or channel_radius, the ratchet keys or mu_plus/mu_minus)
/// replaces the other, as `--set` does ([`crate::scenario::file::exclusive_with`]).
pub fn build_points(
    source: &ScenarioSource,
    overrides: &[String],
    axes: &[Axis],
) -> Result<Vec<Point>> {
    build_points_within(source, overrides, axes, crate::limits::MAX_GRID_POINTS)
}

/// [`build_points`] refusing a grid of more than `max_points` points before building it, and
/// an axis key given twice or together with a key it excludes (e.g. geometry.confinement and
/// geometry.channel_radius, which set the same thing).
pub fn build_points_within(
    source: &ScenarioSource,
    overrides: &[String],
    axes: &[Axis],
    max_points: usize,
) -> Result<Vec<Point>> {
    let keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
    check_axis_keys(&keys)?;
    let sizes: Vec<(String, usize)> = axes
        .iter()
        .map(|a| (a.key.clone(), a.values.len()))
        .collect();
    crate::limits::check_grid_size(&sizes, max_points)?;
    let dims: Vec<Dimension> = axes
        .iter()
        .map(|a| {
            a.values
                .iter()
                .map(|v| vec![(a.key.clone(), v.clone())])
                .collect()
        })
        .collect();
    load_points(source, overrides, cartesian(&dims))
}

/// Loads the scenario of every label set: the base scenario with the common `overrides`,
/// resolved once, then each point's labels set on it as typed values ([`Scenario::with`], the
/// labels as their override texts, e.g. "3 min"): the same scenario, and the same first error,
/// as `--set` overrides of the common overrides and the labels on the file. When the common
/// overrides alone do not make a scenario (`friction.mu_minus` set for an axis over
/// `friction.mu_plus`), each point is read from the file with all its overrides.
pub fn load_points(
    source: &ScenarioSource,
    overrides: &[String],
    combos: Vec<Labels>,
) -> Result<Vec<Point>> {
    let context = |labels: &Labels| {
        if labels.is_empty() {
            "in the scenario".to_string()
        } else {
            format!("at grid point {}", describe(labels))
        }
    };
    let base = source.scenario(overrides).ok().map(|(s, _)| s);
    combos
        .into_iter()
        .map(|labels| {
            let scenario = match &base {
                Some(base) if labels.is_empty() => base.clone(),
                Some(base) => {
                    let values: Vec<(&str, Value)> = labels
                        .iter()
                        .map(|(k, v)| (k.as_str(), Value::Text(v.clone())))
                        .collect();
                    base.with(&values).with_context(|| context(&labels))?
                }
                None => {
                    let mut all = overrides.to_vec();
                    all.extend(labels.iter().map(|(k, v)| format!("{k}={v}")));
                    source.scenario(&all).with_context(|| context(&labels))?.0
                }
            };
            Ok(Point { labels, scenario })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_and_ranges() {
        let a = parse_axis("friction.s_over_w=0,0.2, 0.5").unwrap();
        assert_eq!(a.key, "friction.s_over_w");
        assert_eq!(a.values, ["0", "0.2", "0.5"]);
        let a = parse_axis("geometry.confinement=0.1:1:10").unwrap();
        assert_eq!(a.values.len(), 10);
        assert_eq!(a.values[2], "0.3");
        assert_eq!(a.values[9], "1");
        let a = parse_axis("schedule.t_cold=1 min:5 min:3").unwrap();
        assert_eq!(a.values, ["1 min", "3 min", "5 min"]);
        let a = parse_axis("friction.v_eps=1e-9 m/s:1e-7 m/s:3:log").unwrap();
        assert_eq!(a.values, ["1e-9 m/s", "1e-8 m/s", "1e-7 m/s"]);
    }

    #[test]
    fn numbers_read_back_exactly() {
        for x in [
            0.0,
            0.25,
            1.0 / 3.0,
            120.0,
            1e-9,
            -7.6e-10,
            3.1e-4,
            9.99e-5,
            1e20,
            -2.5,
        ] {
            let t = crate::format::shortest(x);
            assert_eq!(t.parse::<f64>().unwrap(), x, "{t}");
        }
        assert_eq!(crate::format::shortest(1e-9), "1e-9");
        assert_eq!(crate::format::shortest(0.003), "0.003");
    }

    #[test]
    fn bad_axes_name_the_value() {
        for bad in [
            "friction.s_over_w",
            "=0,1",
            "x.y=0,,1",
            "x.y=0:1",
            "x.y=0:1:zero",
            "x.y=a:1:3",
            "x.y=0 s:1 min:3",
            "x.y=0:1:3:log",
            "x.y=1:2:3:cubic",
        ] {
            let e = format!("{:#}", parse_axis(bad).unwrap_err());
            assert!(e.contains(bad), "{e}");
        }
    }

    #[test]
    fn confinement_axis_replaces_channel_radius() {
        let axes = [parse_axis("geometry.confinement=0.25,0.43").unwrap()];
        let pts = build_points(&ScenarioSource::embedded(), &[], &axes).unwrap();
        assert_eq!(pts.len(), 2);
        let c = pts[1].scenario.geometry.confinement_ratio();
        assert!((c - 0.43).abs() < 1e-12);
    }

    #[test]
    fn unknown_key_is_reported_with_the_point() {
        let axes = [parse_axis("friction.s_over_ww=0.2").unwrap()];
        let e = format!(
            "{:#}",
            build_points(&ScenarioSource::embedded(), &[], &axes).unwrap_err()
        );
        assert!(e.contains("friction.s_over_ww=0.2"), "{e}");
    }
}
