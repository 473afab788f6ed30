//! The sweep file (`*.sweep.toml`): a base scenario, common overrides and the axes of the grid.
//!
//! ```toml
//! name = "confinement-vs-ratchet"       # optional; default: the file name without .sweep.toml
//! base = "paper-c0.67-sw0.5.toml"       # relative to this file; omit for the embedded default
//!
//! [set]                                 # overrides applied at every point (optional)
//! numerics.elements = 50
//! schedule.cycles = 4
//!
//! [[axis]]                              # a list of values ...
//! key = "friction.s_over_w"
//! values = [0, 0.2, 0.3, 0.5]
//!
//! [[axis]]                              # ... or a range, both ends included
//! key = "geometry.confinement"
//! start = 0.05
//! stop = 1.0
//! count = 20
//! spacing = "linear"                    # or "log"
//! ```
//!
//! Axes form a cartesian product, the last axis varying fastest. Axes that share a `zip` name
//! advance together instead (they must have the same number of values) and take the place of
//! the first of them in the product.

use crate::error::{Context, Result, bail};
use crate::format;
use crate::grid::{Dimension, Point, Spacing, load_points, range_values};
use crate::scenario::ScenarioSource;
use serde::Deserialize;
use std::path::Path;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: Option<String>,
    base: Option<String>,
    #[serde(default)]
    set: toml::Table,
    #[serde(default)]
    axis: Vec<AxisFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    key: String,
    values: Option<Vec<toml::Value>>,
    start: Option<toml::Value>,
    stop: Option<toml::Value>,
    count: Option<i64>,
    spacing: Option<Spacing>,
    zip: Option<String>,
}

/// One axis of a sweep: a scenario key and its values as override texts.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SweepAxis {
    pub key: String,
    pub values: Vec<String>,
    pub zip: Option<String>,
}

/// A parsed sweep: where the base scenario comes from, the overrides and the axes.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    pub name: String,
    /// The base scenario: a file, or the embedded default.
    pub base: ScenarioSource,
    pub overrides: Vec<String>,
    pub axes: Vec<SweepAxis>,
}

/// A TOML value as the text of a `--set` override (`0.25`, `2 min`, `true`).
pub(crate) fn override_text(v: &toml::Value, what: &str) -> Result<String> {
    Ok(match v {
        toml::Value::Float(x) => format::shortest(*x),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::String(s) => s.clone(),
        toml::Value::Boolean(b) => b.to_string(),
        other => bail!(
            "{what}: {other} is a {}, expected a number, a string with a unit (\"2 min\") or a boolean",
            other.type_str()
        ),
    })
}

/// Flattens `[set]` (nested tables or dotted keys) into `key=value` overrides.
pub(crate) fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<String>) -> Result<()> {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => flatten(&key, t, out)?,
            v => out.push(format!(
                "{key}={}",
                override_text(v, &format!("set.{key}"))?
            )),
        }
    }
    Ok(())
}

/// The values of one `[[axis]]` table.
fn axis_values(a: &AxisFile, what: &str) -> Result<Vec<String>> {
    let range = a.start.is_some() || a.stop.is_some() || a.count.is_some();
    match (&a.values, range) {
        (Some(_), true) => {
            bail!("{what}: give either `values` or `start`/`stop`/`count`, not both")
        }
        (None, false) => {
            bail!("{what}: no values: give `values = [...]` or `start`, `stop`, `count`")
        }
        (Some(list), false) => {
            if list.is_empty() {
                bail!("{what}: `values` is empty; give at least one value");
            }
            list.iter()
                .map(|v| override_text(v, &format!("{what}.values")))
                .collect()
        }
        (None, true) => {
            let (Some(start), Some(stop), Some(count)) = (&a.start, &a.stop, a.count) else {
                bail!("{what}: a range needs all of `start`, `stop` and `count`");
            };
            let max = crate::limits::MAX_AXIS_VALUES;
            if !(1..=max).contains(&count) {
                bail!("{what}.count = {count} is out of range: expected 1 to {max}");
            }
            let start = override_text(start, &format!("{what}.start"))?;
            let stop = override_text(stop, &format!("{what}.stop"))?;
            range_values(&start, &stop, count as usize, a.spacing.unwrap_or_default())
                .with_context(|| what.to_string())
        }
    }
}

impl SweepSpec {
    /// Parses a sweep file; `base` paths are relative to the file's directory.
    pub fn from_file(path: &Path) -> Result<SweepSpec> {
        SweepSpec::from_file_within(path, crate::limits::MAX_GRID_POINTS)
    }

    /// [`Sweep::from_file`] refusing, before any value is made, a grid of more than
    /// `max_points` points.
    pub fn from_file_within(path: &Path, max_points: usize) -> Result<SweepSpec> {
        let text = crate::limits::read_input(path)
            .with_context(|| format!("cannot read sweep file {}", path.display()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        SweepSpec::parse_within(
            &text,
            &path.display().to_string(),
            &default_name(path),
            dir,
            max_points,
        )
    }

    /// Parses sweep text; `source` names it in errors, `name` is used when the file gives none.
    pub fn parse(text: &str, source: &str, name: &str, dir: &Path) -> Result<SweepSpec> {
        SweepSpec::parse_within(text, source, name, dir, crate::limits::MAX_GRID_POINTS)
    }

    /// [`Sweep::parse`] with the grid limit `max_points`.
    pub fn parse_within(
        text: &str,
        source: &str,
        name: &str,
        dir: &Path,
        max_points: usize,
    ) -> Result<SweepSpec> {
        let file: SweepFile =
            toml::from_str(text).with_context(|| format!("in sweep file {source}"))?;
        // the grid size from the declared counts, before any value is made (a zip group is one
        // dimension, sized by its first axis; unequal zips are reported later)
        let mut groups: Vec<&str> = Vec::new();
        let mut sizes: Vec<(String, usize)> = Vec::new();
        for a in &file.axis {
            if let Some(z) = a.zip.as_deref() {
                if groups.contains(&z) {
                    continue;
                }
                groups.push(z);
            }
            let n = match (&a.values, a.count) {
                (Some(v), _) => v.len(),
                (None, Some(c)) => usize::try_from(c).unwrap_or(0),
                _ => 0,
            };
            sizes.push((a.key.trim().to_string(), n));
        }
        if sizes.iter().all(|(_, n)| *n > 0) {
            crate::limits::check_grid_size(&sizes, max_points)
                .map_err(|e| crate::error::input!("in sweep file {source}: {e}"))?;
        }
        let base = match file.base.as_deref() {
            None | Some("default") => ScenarioSource::embedded(),
            Some(b) => {
                let p = dir.join(b);
                let text = crate::limits::read_input(&p).with_context(|| {
                    format!(
                        "in sweep file {source}: cannot read the base scenario {}",
                        p.display()
                    )
                })?;
                ScenarioSource {
                    path: Some(p),
                    text,
                }
            }
        };
        let mut overrides = Vec::new();
        flatten("", &file.set, &mut overrides)
            .with_context(|| format!("in sweep file {source}"))?;
        let axes = file
            .axis
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let what = format!("axis {} ({})", i + 1, a.key);
                if a.key.trim().is_empty() || a.key.split('.').any(|p| p.trim().is_empty()) {
                    bail!("{what}: the key {:?} is not a dotted scenario key", a.key);
                }
                let values = axis_values(a, &what)?;
                // a CSV row is one line: a value with a line break could not be read back
                if let Some(v) = values.iter().find(|v| v.contains(|c: char| c.is_control())) {
                    bail!("{what}: the value {v:?} contains a line break or control character");
                }
                Ok(SweepAxis {
                    key: a.key.trim().to_string(),
                    values,
                    zip: a.zip.clone(),
                })
            })
            .collect::<Result<Vec<_>>>()
            .with_context(|| format!("in sweep file {source}"))?;
        let mut keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
        keys.sort_unstable();
        if let Some(w) = keys.windows(2).find(|w| w[0] == w[1]) {
            bail!(
                "in sweep file {source}: the key {} is swept by two axes",
                w[0]
            );
        }
        let sweep = SweepSpec {
            name: file.name.unwrap_or_else(|| name.to_string()),
            base,
            overrides,
            axes,
        };
        sweep
            .dimensions()
            .with_context(|| format!("in sweep file {source}"))?;
        Ok(sweep)
    }

    /// The name of the base scenario in messages.
    pub fn base_source(&self) -> String {
        self.base.name()
    }

    /// The name of each dimension of [`Sweep::dimensions`]: its first axis key (and "+ zipped").
    fn dimension_names(&self) -> Vec<String> {
        let mut seen: Vec<Option<&str>> = Vec::new();
        let mut names = Vec::new();
        for a in &self.axes {
            match a.zip.as_deref() {
                Some(z) if seen.contains(&Some(z)) => {}
                z => {
                    seen.push(z);
                    names.push(match z {
                        Some(z) => format!("{} (zip {z})", a.key),
                        None => a.key.clone(),
                    });
                }
            }
        }
        names
    }

    /// The dimensions of the product: each is a list of label sets (one key per axis of a zip
    /// group), in the order of the first axis of each group.
    fn dimensions(&self) -> Result<Vec<Dimension>> {
        let mut dims: Vec<(Option<&str>, Vec<&SweepAxis>)> = Vec::new();
        for a in &self.axes {
            match a.zip.as_deref() {
                Some(z) => match dims.iter_mut().find(|(g, _)| *g == Some(z)) {
                    Some((_, group)) => group.push(a),
                    None => dims.push((Some(z), vec![a])),
                },
                None => dims.push((None, vec![a])),
            }
        }
        dims.into_iter()
            .map(|(zip, group)| {
                let n = group[0].values.len();
                if let Some(other) = group.iter().find(|a| a.values.len() != n) {
                    bail!(
                        "zipped axes must have equal lengths: in zip group {:?}, {} has {} values \
                         but {} has {}",
                        zip.unwrap_or_default(),
                        group[0].key,
                        n,
                        other.key,
                        other.values.len()
                    );
                }
                Ok((0..n)
                    .map(|i| {
                        group
                            .iter()
                            .map(|a| (a.key.clone(), a.values[i].clone()))
                            .collect()
                    })
                    .collect())
            })
            .collect()
    }

    /// Every grid point with its scenario, in grid order. All are validated before any runs.
    pub fn points(&self) -> Result<Vec<Point>> {
        self.points_within(crate::limits::MAX_GRID_POINTS)
    }

    /// [`Sweep::points`], refusing a grid of more than `max_points` points before building it
    /// and axes that repeat a key or combine keys excluding each other.
    pub fn points_within(&self, max_points: usize) -> Result<Vec<Point>> {
        let keys: Vec<&str> = self.axes.iter().map(|a| a.key.as_str()).collect();
        crate::grid::check_axis_keys(&keys)?;
        let dims = self.dimensions()?;
        let sizes: Vec<(String, usize)> = dims
            .iter()
            .zip(self.dimension_names())
            .map(|(d, k)| (k, d.len()))
            .collect();
        crate::limits::check_grid_size(&sizes, max_points)?;
        let combos = crate::grid::cartesian(&dims);
        load_points(&self.base, &self.overrides, combos)
    }
}

/// `paper-fig8b.sweep.toml` -> `paper-fig8b`.
pub fn default_name(path: &Path) -> String {
    let file = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep".into());
    let stem = file.strip_suffix(".toml").unwrap_or(&file);
    stem.strip_suffix(".sweep").unwrap_or(stem).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<SweepSpec> {
        SweepSpec::parse(text, "test.sweep.toml", "test", Path::new("."))
    }

    #[test]
    fn product_and_zip() {
        let s = parse(
            r#"
            [set]
            numerics.elements = 20
            "schedule.cycles" = 2
            [[axis]]
            key = "friction.s_over_w"
            values = [0.3, 0.5]
            [[axis]]
            key = "schedule.t_cold"
            values = ["2 min", "3 min", "4 min"]
            zip = "times"
            [[axis]]
            key = "geometry.confinement"
            start = 0.25
            stop = 1
            count = 4
            [[axis]]
            key = "schedule.t_hot"
            values = ["6 min", "5 min", "4 min"]
            zip = "times"
            "#,
        )
        .unwrap();
        assert_eq!(s.overrides, ["numerics.elements=20", "schedule.cycles=2"]);
        let pts = s.points().unwrap();
        assert_eq!(pts.len(), 2 * 3 * 4);
        // last dimension (confinement) fastest; t_cold and t_hot advance together
        let labels: Vec<_> = pts[5]
            .labels
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        assert_eq!(
            labels,
            [
                "friction.s_over_w=0.3",
                "schedule.t_cold=3 min",
                "schedule.t_hot=5 min",
                "geometry.confinement=0.5"
            ]
        );
        assert_eq!(pts[5].scenario.numerics.elements, 20);
        let crate::scenario::Waveform::Square { t_cold, t_hot, .. } =
            pts[5].scenario.schedule.waveform
        else {
            panic!("square schedule expected");
        };
        assert_eq!((t_cold, t_hot), (180.0, 300.0));
    }

    #[test]
    fn errors_name_the_axis() {
        for (text, needle) in [
            ("[[axis]]\nkey = \"a.b\"\n", "axis 1 (a.b): no values"),
            (
                "[[axis]]\nkey = \"a.b\"\nvalues = []\n",
                "`values` is empty",
            ),
            (
                "[[axis]]\nkey = \"a.b\"\nstart = 1\ncount = 3\n",
                "needs all of",
            ),
            (
                "[[axis]]\nkey = \"a.b\"\nstart = 0\nstop = 1\ncount = 0\n",
                "count = 0",
            ),
            (
                "[[axis]]\nkey = \"a.b\"\nstart = 0\nstop = 1\ncount = 3\nspacing = \"log\"\n",
                "positive ends",
            ),
            ("[[axis]]\nkey = \"a.b\"\nvalues = [[1]]\n", "is a array"),
            (
                "[[axis]]\nkey = \"a.b\"\nvalues = [1]\nzip = \"z\"\n[[axis]]\nkey = \"c.d\"\nvalues = [1, 2]\nzip = \"z\"\n",
                "equal lengths",
            ),
            (
                "[[axis]]\nkey = \"a.b\"\nvalues = [1]\n[[axis]]\nkey = \"a.b\"\nvalues = [2]\n",
                "swept by two axes",
            ),
            ("[[axes]]\nkey = \"a.b\"\n", "unknown field `axes`"),
            (
                "base = \"no-such-file.toml\"\n",
                "cannot read the base scenario",
            ),
        ] {
            let e = format!("{:#}", parse(text).unwrap_err());
            assert!(e.contains(needle), "{needle:?} not in {e}");
        }
    }

    #[test]
    fn bad_values_fail_before_running_with_the_point() {
        let s = parse("[[axis]]\nkey = \"geometry.confinement\"\nvalues = [0.5, -1]\n").unwrap();
        let e = format!("{:#}", s.points().unwrap_err());
        assert!(e.contains("geometry.confinement=-1"), "{e}");
    }

    #[test]
    fn names() {
        assert_eq!(
            default_name(Path::new("a/paper-fig8b.sweep.toml")),
            "paper-fig8b"
        );
        assert_eq!(default_name(Path::new("grid.toml")), "grid");
    }
}
