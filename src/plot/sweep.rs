//! Reading the CSV that `gelcrawl sweep` writes (one row per grid point, SI values, an empty
//! cell for a missing value; see docs/plots.md for the columns used here).

use crate::error::{Context, Result, bail};
use std::path::{Path, PathBuf};

/// Columns that stay meaningful in a `failed` row (besides the axis columns): the point's
/// inputs and the quasi-static theory, which does not depend on the simulation that failed.
const TRUSTED_WHEN_FAILED: [&str; 8] = [
    "point",
    "confinement",
    "s_over_w",
    "mu_plus",
    "mu_minus",
    "reference_length_m",
    "closed_form_step_m",
    "quasistatic_step_m",
];

/// Result columns of text, never numbers: a hex id such as grid_id "1e5f..." would read as
/// 1e5 with a unit "f...".
pub const TEXT_COLUMNS: [&str; 4] = ["status", "scenario_hash", "grid_id", "message"];

/// A sweep CSV held as text cells, with its columns located by header name.
#[derive(Debug, Clone)]
pub struct SweepCells {
    pub path: PathBuf,
    pub headers: Vec<String>,
    pub rows: Vec<Vec<String>>,
    status: Option<usize>,
}

impl SweepCells {
    /// Reads and checks the file: readable, a header, at least one row, rows as wide as the
    /// header.
    pub fn read(path: &Path) -> Result<SweepCells> {
        let text = crate::limits::read_results(path)
            .with_context(|| format!("cannot read the sweep file {}", path.display()))?;
        SweepCells::parse(path, &text)
    }

    pub fn parse(path: &Path, data: &[u8]) -> Result<SweepCells> {
        let name = path.display();
        let mut r = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(false)
            .from_reader(data);
        let headers: Vec<String> = r
            .headers()
            .with_context(|| format!("{name}: not a CSV file"))?
            .iter()
            .map(|h| h.trim().to_string())
            .collect();
        if headers.iter().all(String::is_empty) {
            bail!("{name} is empty: no header line (expected the columns of `gelcrawl sweep`)");
        }
        let mut rows = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let rec = rec.with_context(|| format!("{name}: line {}", i + 2))?;
            rows.push(rec.iter().map(|c| c.trim().to_string()).collect());
        }
        if rows.is_empty() {
            bail!("{name} has a header but no data rows");
        }
        let status = headers.iter().position(|h| h == "status");
        Ok(SweepCells {
            path: path.to_path_buf(),
            headers,
            rows,
            status,
        })
    }

    /// Keeps only the rows whose column has the text given, for every `COLUMN=VALUE` of
    /// `filters` (`--where`, to pick one slice of a grid of more axes than a figure shows).
    pub fn select(&mut self, filters: &[String]) -> Result<()> {
        if filters.is_empty() {
            return Ok(());
        }
        let mut by = Vec::new();
        for f in filters {
            let Some((k, v)) = f.split_once('=') else {
                bail!("--where {f:?}: expected COLUMN=VALUE");
            };
            by.push((self.column(k.trim())?, v.trim().to_string()));
        }
        self.rows
            .retain(|row| by.iter().all(|(c, v)| row[*c] == *v));
        if self.rows.is_empty() {
            bail!(
                "{}: no row matches --where {}",
                self.path.display(),
                filters.join(" --where ")
            );
        }
        Ok(())
    }

    /// The sweep's axis columns: those between `point` and `status`.
    pub fn axis_columns(&self) -> std::ops::Range<usize> {
        let first = self
            .headers
            .iter()
            .position(|h| h == "point")
            .map_or(0, |p| p + 1);
        first..self.status.unwrap_or(first).max(first)
    }

    /// The index of a column, or an error naming the file, the column and the columns there.
    pub fn column(&self, name: &str) -> Result<usize> {
        self.headers
            .iter()
            .position(|h| h == name)
            .with_context(|| {
                format!(
                    "{}: no column {name:?} (the columns are: {})",
                    self.path.display(),
                    self.headers.join(", ")
                )
            })
    }

    /// [`Sweep::column`] for a column read as numbers (`what` names the option, e.g. "--y"):
    /// a text column ([`TEXT_COLUMNS`]) is refused, naming it.
    pub fn numeric_column(&self, name: &str, what: &str) -> Result<usize> {
        let c = self.column(name)?;
        if TEXT_COLUMNS.contains(&name) {
            bail!(
                "{}: {what} {name}: the column {name:?} holds text, not numbers; give a numeric \
                 column (an axis, a result such as steady_step_m, or a solver statistic)",
                self.path.display()
            );
        }
        Ok(c)
    }

    /// Whether row `i` is a failed point.
    pub fn failed(&self, i: usize) -> bool {
        self.status.is_some_and(|c| self.rows[i][c] == "failed")
    }

    /// The raw text of a cell.
    pub fn text(&self, i: usize, col: usize) -> &str {
        &self.rows[i][col]
    }

    fn bad(&self, i: usize, col: usize, what: &str) -> crate::Error {
        crate::error::input!(
            "{}: line {} (point {}), column {}: {:?} is not {what}",
            self.path.display(),
            i + 2,
            self.rows[i].first().map(String::as_str).unwrap_or("?"),
            self.headers[col],
            self.rows[i][col]
        )
    }

    /// The number in a cell: None when empty, or when the point failed and the column is a
    /// result of its simulation; `true`/`false` read as 1/0. An unreadable cell is an error
    /// naming line, column and value.
    pub fn number(&self, i: usize, col: usize) -> Result<Option<f64>> {
        let text = self.text(i, col);
        if text.is_empty() {
            return Ok(None);
        }
        // the sweep axes stand between `point` and `status`: inputs, always meaningful
        let axis = self.status.is_some_and(|st| col < st);
        if self.failed(i) && !axis && !TRUSTED_WHEN_FAILED.contains(&self.headers[col].as_str()) {
            return Ok(None);
        }
        match text {
            "true" => return Ok(Some(1.0)),
            "false" => return Ok(Some(0.0)),
            _ => {}
        }
        let (num, _) = split_unit(text);
        match num.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(Some(v)),
            Ok(_) => Ok(None),
            Err(_) => Err(self.bad(i, col, "a number")),
        }
    }

    /// The unit written after the numbers of a column ("2 min" gives "min"), if every
    /// non-empty cell has the same one; an error naming the cells when they differ.
    pub fn unit(&self, col: usize) -> Result<String> {
        let mut unit: Option<(usize, String)> = None;
        for i in 0..self.rows.len() {
            let text = self.text(i, col);
            // true/false read as 1/0 (see `number`): no unit
            if text.is_empty() || text == "true" || text == "false" {
                continue;
            }
            let u = split_unit(text).1.to_string();
            match &unit {
                None => unit = Some((i, u)),
                Some((j, w)) if *w != u => bail!(
                    "{}: column {} mixes units: {:?} on line {} and {:?} on line {}",
                    self.path.display(),
                    self.headers[col],
                    self.rows[*j][col],
                    j + 2,
                    text,
                    i + 2
                ),
                _ => {}
            }
        }
        Ok(unit.map(|u| u.1).unwrap_or_default())
    }
}

/// "2 min" into ("2", "min"); "0.25" into ("0.25", "").
fn split_unit(text: &str) -> (&str, &str) {
    let t = text.trim();
    let end = t
        .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
        .unwrap_or(t.len());
    (t[..end].trim(), t[end..].trim())
}

/// How a column is shown: a label with its unit and the factor from the file's values.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnDisplay {
    pub label: String,
    /// The CSV header of the plotted data: the column name with the unit shown.
    pub header: String,
    pub factor: f64,
}

/// The display of a column: SI results in cm and cm/min, override texts in their own unit.
pub fn quantity(sweep: &SweepCells, col: usize) -> Result<ColumnDisplay> {
    let name = sweep.headers[col].as_str();
    let (label, unit, factor) = match name {
        "speed_m_per_s" => ("speed".to_string(), "cm/min".to_string(), 6000.0),
        "mean_step_m" => ("mean step".into(), "cm/cycle".into(), 100.0),
        "steady_step_m" => ("steady step".into(), "cm/cycle".into(), 100.0),
        "closed_form_step_m" => ("closed-form step".into(), "cm/cycle".into(), 100.0),
        "quasistatic_step_m" => ("quasi-static step".into(), "cm/cycle".into(), 100.0),
        "confinement" => ("confinement c".into(), String::new(), 1.0),
        "s_over_w" => ("ratchet s/w".into(), String::new(), 1.0),
        n if n.ends_with("_m_per_s") => (
            n.trim_end_matches("_m_per_s").replace('_', " "),
            "cm/min".into(),
            6000.0,
        ),
        n if n.ends_with("_m") => (
            n.trim_end_matches("_m").replace('_', " "),
            "cm".into(),
            100.0,
        ),
        n => (n.to_string(), sweep.unit(col)?, 1.0),
    };
    let label = if unit.is_empty() {
        label
    } else {
        format!("{label} [{unit}]")
    };
    let header = if let Some(stem) = name.strip_suffix("_m_per_s") {
        format!("{stem}_cm_per_min")
    } else if let Some(stem) = name.strip_suffix("_m") {
        format!("{stem}_cm")
    } else if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    };
    Ok(ColumnDisplay {
        label,
        header,
        factor,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep(text: &str) -> SweepCells {
        SweepCells::parse(Path::new("s.csv"), text.as_bytes()).unwrap()
    }

    #[test]
    fn cells_read_as_numbers_units_and_missing() {
        let s = sweep(
            "point,schedule.t_cold,status,speed_m_per_s,closed_form_step_m\n0,2 min,ok,1e-5,0.003\n1,3 min,failed,2e-5,0.004\n2,4 min,ok,,\n",
        );
        let t = s.column("schedule.t_cold").unwrap();
        assert_eq!(s.number(1, t).unwrap(), Some(3.0));
        assert_eq!(s.unit(t).unwrap(), "min");
        let v = s.column("speed_m_per_s").unwrap();
        assert_eq!(s.number(0, v).unwrap(), Some(1e-5));
        // a failed point has no dynamic result, but keeps its theory
        assert_eq!(s.number(1, v).unwrap(), None);
        assert_eq!(s.number(1, 4).unwrap(), Some(0.004));
        assert_eq!(s.number(2, v).unwrap(), None);
        let q = quantity(&s, v).unwrap();
        assert_eq!((q.label.as_str(), q.factor), ("speed [cm/min]", 6000.0));
        assert_eq!(quantity(&s, t).unwrap().label, "schedule.t_cold [min]");
    }

    #[test]
    fn errors_name_the_file_column_and_cell() {
        let s = sweep("point,x\n0,1\n1,abc\n");
        let e = s.number(1, 1).unwrap_err().to_string();
        assert!(
            e.contains("s.csv") && e.contains("line 3") && e.contains("\"abc\""),
            "{e}"
        );
        let e = s.column("y").unwrap_err().to_string();
        assert!(e.contains("\"y\"") && e.contains("point, x"), "{e}");
        let e = SweepCells::parse(Path::new("e.csv"), b"")
            .unwrap_err()
            .to_string();
        assert!(e.contains("e.csv is empty"), "{e}");
        let e = SweepCells::parse(Path::new("h.csv"), b"point,x\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no data rows"), "{e}");
        let s = sweep("point,x\n0,1 min\n1,60 s\n");
        assert!(s.unit(1).unwrap_err().to_string().contains("mixes units"));
    }
}
