//! Grid axes (`--axis KEY=VALUES`) and the scenario of every grid point.

use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, Scenario, load_scenario};
use anyhow::{Context, Result, bail};
use std::path::PathBuf;

/// One axis of the grid: a scenario key and the values it takes (as override texts).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub key: String,
    pub values: Vec<String>,
}

/// Parses `KEY=VALUES`: VALUES is a comma list (`0,0.2,0.5`, `2 min,40 min`) or a linear range
/// `START:STOP:COUNT` with both ends included (`0.1:1:10`, `1 min:5 min:3`).
pub fn parse_axis(text: &str) -> Result<Axis> {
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
        parse_range(values).with_context(|| format!("--axis {text:?}"))?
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
fn number_and_unit(text: &str) -> Result<(f64, String)> {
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

fn parse_range(text: &str) -> Result<Vec<String>> {
    let parts: Vec<&str> = text.split(':').collect();
    let [start, stop, count] = parts[..] else {
        bail!("the range {text:?} must have the form START:STOP:COUNT");
    };
    let (a, unit_a) = number_and_unit(start)?;
    let (b, unit_b) = number_and_unit(stop)?;
    if unit_a != unit_b {
        bail!("the range {text:?} mixes units {unit_a:?} and {unit_b:?}");
    }
    let n: usize = count
        .trim()
        .parse()
        .ok()
        .filter(|&n| n >= 1)
        .with_context(|| format!("the count {count:?} is not a whole number >= 1"))?;
    let value = |i: usize| {
        let x = if n == 1 {
            a
        } else {
            a + (b - a) * i as f64 / (n - 1) as f64
        };
        // round away the binary noise of the division so labels read 0.3, not 0.30000000000000004
        let x = format!("{:.12e}", x).parse::<f64>().unwrap_or(x);
        if unit_a.is_empty() {
            format!("{x}")
        } else {
            format!("{x} {unit_a}")
        }
    };
    Ok((0..n).map(value).collect())
}

/// Keys that cannot be given together: setting the first removes the others first, so that
/// e.g. `--axis geometry.confinement=...` works on a file that gives `channel_radius`.
const RATCHET_KEYS: [&str; 5] = [
    "friction.mu_inf",
    "friction.mu_bar",
    "friction.b",
    "friction.c0",
    "friction.s_over_w",
];
const EXPLICIT_KEYS: [&str; 2] = ["friction.mu_plus", "friction.mu_minus"];

fn exclusive_with(key: &str) -> Vec<&'static str> {
    match key {
        "geometry.confinement" => vec!["geometry.channel_radius"],
        "geometry.channel_radius" => vec!["geometry.confinement"],
        k if EXPLICIT_KEYS.contains(&k) => RATCHET_KEYS.to_vec(),
        k if RATCHET_KEYS.contains(&k) => EXPLICIT_KEYS.to_vec(),
        _ => Vec::new(),
    }
}

/// The override `key=value` preceded by the removal of the keys it excludes.
pub fn expand_override(key: &str, value: &str) -> Vec<String> {
    let key = key.trim();
    let mut out: Vec<String> = exclusive_with(key)
        .into_iter()
        .map(|k| format!("{k}="))
        .collect();
    out.push(format!("{key}={value}"));
    out
}

/// Expands a `--set KEY=VALUE` text (left as is when it has no '=': the loader reports it).
fn expand_set(text: &str) -> Vec<String> {
    match text.split_once('=') {
        Some((k, v)) if !v.trim().is_empty() => expand_override(k, v),
        _ => vec![text.to_string()],
    }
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

/// The text of the scenario file (or of the embedded default) and the name errors give it.
pub fn scenario_text(file: &Option<PathBuf>) -> Result<(String, String)> {
    Ok(match file {
        Some(path) => (
            std::fs::read_to_string(path)
                .with_context(|| format!("cannot read scenario file {}", path.display()))?,
            path.display().to_string(),
        ),
        None => (
            DEFAULT_SCENARIO_TOML.to_string(),
            DEFAULT_SCENARIO_NAME.to_string(),
        ),
    })
}

/// Runs `work` on `jobs` worker threads (None: rayon's global pool, all cores).
pub fn with_jobs<T: Send>(jobs: Option<usize>, work: impl FnOnce() -> T + Send) -> Result<T> {
    Ok(match jobs {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .context("cannot start the worker threads")?
            .install(work),
        None => work(),
    })
}

/// Every point of the cartesian product of `axes` (the last axis varies fastest), each loaded
/// from `text` with the common `overrides` and its own axis values. All points are loaded (and
/// validated) before anything runs, so a bad value fails at once.
pub fn build_points(
    text: &str,
    source: &str,
    overrides: &[String],
    axes: &[Axis],
) -> Result<Vec<Point>> {
    let common: Vec<String> = overrides.iter().flat_map(|o| expand_set(o)).collect();
    let mut combos: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for axis in axes {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                axis.values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((axis.key.clone(), v.clone()));
                    c
                })
            })
            .collect();
    }
    combos
        .into_iter()
        .map(|labels| {
            let mut ovr = common.clone();
            for (k, v) in &labels {
                ovr.extend(expand_override(k, v));
            }
            let scenario = load_scenario(text, source, &ovr).with_context(|| {
                if labels.is_empty() {
                    "in the scenario".to_string()
                } else {
                    format!("at grid point {}", describe(&labels))
                }
            })?;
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
        ] {
            let e = format!("{:#}", parse_axis(bad).unwrap_err());
            assert!(e.contains(bad), "{e}");
        }
    }

    #[test]
    fn confinement_axis_replaces_channel_radius() {
        let text = crate::scenario::DEFAULT_SCENARIO_TOML;
        let axes = [parse_axis("geometry.confinement=0.25,0.43").unwrap()];
        let pts = build_points(text, "default", &[], &axes).unwrap();
        assert_eq!(pts.len(), 2);
        let c = crate::geometry::Confined::new(&pts[1].scenario.geometry).c;
        assert!((c - 0.43).abs() < 1e-12);
    }

    #[test]
    fn unknown_key_is_reported_with_the_point() {
        let text = crate::scenario::DEFAULT_SCENARIO_TOML;
        let axes = [parse_axis("friction.s_over_ww=0.2").unwrap()];
        let e = format!(
            "{:#}",
            build_points(text, "default", &[], &axes).unwrap_err()
        );
        assert!(e.contains("friction.s_over_ww=0.2"), "{e}");
    }
}
