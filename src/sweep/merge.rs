//! `gelcrawl merge OUT.csv SHARD...`: combines the CSVs of the shards of one sweep into the CSV
//! an unsharded run would have written, after checking that every grid point is present exactly
//! once and that all shards come from the same grid.

use super::table::{self, SweepCsv};
use crate::error::{Result, bail};
use std::path::{Path, PathBuf};

/// What a merge combined.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Merged {
    pub points: usize,
    /// The failed points, each "point I (axes): message".
    pub failed: Vec<String>,
    pub shards: usize,
}

/// Lists at most ten grid indices, then how many more.
fn list(points: &[usize]) -> String {
    let mut s: Vec<String> = points.iter().take(10).map(usize::to_string).collect();
    if points.len() > 10 {
        s.push(format!("… ({} more)", points.len() - 10));
    }
    s.join(", ")
}

/// An existing OUT is replaced only if it is a sweep CSV of the same grid (the shards' header,
/// and grid_id if it has rows) or an empty file: `merge my.sweep.toml shard*.csv`, arguments
/// swapped, must not destroy the sweep file, nor a one-line note without a newline.
fn replaceable(out: &Path, header: &[String], grid_id: &str) -> Result<()> {
    if crate::atomic::is_stream(out) || !out.exists() {
        return Ok(());
    }
    let refuse = |why: String| {
        crate::error::input!(
            "{} exists and {why}: refusing to replace it (usage `gelcrawl merge OUT.csv \
             SHARD.csv...`); move it away or choose another OUT",
            out.display()
        )
    };
    let t = match table::read(out, true) {
        Ok(Some(t)) => t,
        Ok(None) => return Ok(()),
        Err(_) => return Err(refuse("is not a gelcrawl sweep CSV".into())),
    };
    if !t.header.is_empty() && t.header != header {
        return Err(refuse(format!(
            "holds another sweep (its columns are `{}`, the shards' are `{}`)",
            t.header.join(","),
            header.join(",")
        )));
    }
    match t.rows.first() {
        Some(r) if r.result.grid_id != grid_id => Err(refuse(format!(
            "holds another sweep (grid_id {}, the shards' is {grid_id})",
            r.result.grid_id
        ))),
        _ => Ok(()),
    }
}

/// Merges `shards` into `out` (written atomically, rows in grid order).
pub fn merge(out: &Path, shards: &[PathBuf]) -> Result<Merged> {
    if shards.is_empty() {
        bail!("no shard CSVs given: usage `gelcrawl merge OUT.csv SHARD.csv...`");
    }
    let outputs = [("the merged CSV", out)];
    let inputs: Vec<(&str, &Path)> = shards.iter().map(|p| ("the shard", p.as_path())).collect();
    crate::atomic::check_outputs(&outputs, &inputs)?;
    let mut header: Option<(Vec<String>, &Path)> = None;
    // (grid id, points total) of the first row, and where it came from
    let mut grid: Option<(String, usize, PathBuf)> = None;
    // the shard and line of each point present: a map, not a vector of points_total entries,
    // since points_total is read from the file (a corrupt one must not size an allocation)
    let mut owner: std::collections::BTreeMap<usize, (PathBuf, usize)> = Default::default();
    let mut points_total = 0;
    let mut rows = Vec::new();
    let mut failed = Vec::new();
    for path in shards {
        let Some(t): Option<SweepCsv> = table::read(path, false)? else {
            bail!("the shard {} does not exist", path.display());
        };
        match &header {
            None => header = Some((t.header.clone(), path)),
            Some((h, first)) if *h != t.header => bail!(
                "{} and {} have different columns: they are not shards of one sweep",
                first.display(),
                path.display()
            ),
            Some(_) => {}
        }
        let axis_keys: Vec<String> = t.header[1..=t.axes()].to_vec();
        for (line, row) in t.rows.into_iter().enumerate() {
            let point = row.point;
            let id = row.result.grid_id.clone();
            let total = row.result.points_total;
            match &grid {
                None => grid = Some((id, total, path.clone())),
                Some((g, n, first)) if *g != id || *n != total => bail!(
                    "{} line {} belongs to another grid (grid_id {id}, {total} points) than \
                     {} (grid_id {g}, {n} points): the sweep file or its base scenario changed \
                     between shards",
                    path.display(),
                    line + 2,
                    first.display()
                ),
                Some(_) => {}
            }
            points_total = total;
            if point >= total {
                bail!(
                    "{} line {}: point {point} is outside the grid of {total} points",
                    path.display(),
                    line + 2
                );
            }
            if let Some((other, other_line)) = owner.get(&point) {
                bail!(
                    "point {point} is present twice: {} line {} and {} line {}",
                    other.display(),
                    other_line,
                    path.display(),
                    line + 2
                );
            }
            owner.insert(point, (path.clone(), line + 2));
            if !row.is_ok() {
                let axes: Vec<(String, String)> = axis_keys
                    .iter()
                    .cloned()
                    .zip(row.axes.iter().cloned())
                    .collect();
                failed.push((
                    point,
                    format!(
                        "point {point} ({}): {}",
                        crate::grid::describe(&axes),
                        row.result.message
                    ),
                ));
            }
            rows.push(row);
        }
    }
    let Some((header, _)) = header else {
        bail!("no shard CSVs given");
    };
    if grid.is_none() {
        bail!("the shards hold no rows: did the sweeps run?");
    }
    let absent = points_total - owner.len();
    if absent > 0 {
        let first: Vec<usize> = (0..points_total)
            .filter(|p| !owner.contains_key(p))
            .take(10)
            .collect();
        let more = if absent > 10 {
            format!(", … ({} more)", absent - 10)
        } else {
            String::new()
        };
        bail!(
            "{absent} of {points_total} grid points are missing from the shards: {}{more}. Did \
             every shard finish? (rerun the missing shards; a sweep resumes where it stopped)",
            list(&first)
        );
    }
    let (grid_id, ..) = grid.as_ref().expect("checked above");
    replaceable(out, &header, grid_id)?;
    table::write_sorted(out, &header, &mut rows)?;
    failed.sort();
    let failed = failed.into_iter().map(|(_, f)| f).collect();
    Ok(Merged {
        points: rows.len(),
        failed,
        shards: shards.len(),
    })
}
