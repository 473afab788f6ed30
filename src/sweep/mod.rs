//! `gelcrawl sweep`: a design study over a grid of scenarios, run in parallel, recorded point by
//! point in a CSV that survives interruption, and sliced into shards for batch clusters.
//!
//! The CSV is the state of the sweep: a row is appended and flushed as each point finishes, so
//! rerunning the same command skips the points already there (checked against each point's
//! resolved scenario, not only counted) and the file, once complete, is rewritten in grid order.
//! That makes the final CSV independent of how the work was split or interrupted: an
//! interrupted-and-resumed sweep and the merge of its shards give the same bytes as one run.

pub mod merge;
pub mod row;
pub mod shard;
pub mod spec;
pub mod table;

use crate::error::{Context, Result, bail};
use crate::grid::{Point, describe};
use row::{SweepRow, grid_id, header, scenario_hash};
use serde::Serialize;
use shard::Shard;
use spec::{SweepAxis, SweepSpec, default_name};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
// std::time::Instant panics on wasm32-unknown-unknown (no clock); web-time's reads the
// browser's performance.now() there (the web/ explorer) and is std's elsewhere
#[cfg(not(all(target_family = "wasm", target_os = "unknown")))]
use std::time::Instant;
#[cfg(all(target_family = "wasm", target_os = "unknown"))]
use web_time::Instant;

/// What a sweep invocation runs (the CLI's `gelcrawl sweep` flags without its output choices).
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// The sweep file: a base scenario and the axes of the grid.
    pub file: PathBuf,
    /// The CSV to write (None: [`default_output`]). If it exists, the sweep resumes.
    pub output: Option<PathBuf>,
    /// Run only this slice of the grid.
    pub shard: Option<Shard>,
    /// Number of points run at once (None: all cores; 1 without the `parallel` feature; at
    /// most 4 per core).
    pub jobs: Option<usize>,
    /// Refuse a grid of more than this many points (checked before anything is built).
    pub max_points: usize,
    /// Rerun the points recorded as failed instead of skipping them.
    pub retry_failed: bool,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            file: PathBuf::new(),
            output: None,
            shard: None,
            jobs: None,
            max_points: crate::limits::MAX_GRID_POINTS,
            retry_failed: false,
        }
    }
}

/// What a running sweep reports as it goes (the CLI draws a progress bar or writes log lines
/// from these events). Called from the worker threads.
pub trait SweepObserver: Sync {
    /// The sweep starts running `points` points (after validating the grid and the CSV).
    fn started(&self, points: usize) {
        let _ = points;
    }
    /// Grid point `point` is recorded; `failed` when its solve failed.
    fn point_done(&self, point: usize, failed: bool) {
        let _ = (point, failed);
    }
    /// Every point ran, or the sweep stopped.
    fn finished(&self) {}
}

/// An observer that ignores every event.
impl SweepObserver for () {}

/// The sweep stopped on Ctrl-C / SIGTERM; the points finished so far are in the CSV.
#[derive(Debug, thiserror::Error)]
#[error(
    "interrupted: {recorded} of {points} points are recorded in {csv}; rerun the same command to \
     resume"
)]
pub struct Interrupted {
    pub recorded: usize,
    pub points: usize,
    pub csv: String,
}

/// A point's headline numbers, for the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointSummary {
    pub point: usize,
    pub axes: Vec<(String, String)>,
    pub steady_step_m: Option<f64>,
    pub speed_m_per_s: Option<f64>,
    pub message: Option<String>,
}

/// What a sweep is: its grid and this invocation's share of it (common to `--check` and the
/// summary).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grid {
    pub sweep: String,
    pub base_scenario: String,
    pub axes: Vec<SweepAxis>,
    pub grid_points: usize,
    pub grid_id: String,
    pub shard: Option<Shard>,
    /// Points of this shard (all points without --shard).
    pub points: usize,
    pub csv: String,
}

/// The JSON summary written beside the CSV.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    #[serde(flatten)]
    pub grid: Grid,
    pub file: String,
    pub overrides: Vec<String>,
    pub ok: usize,
    pub failed: usize,
    /// Points found in the CSV when this run started, and points run now.
    pub resumed: usize,
    pub ran: usize,
    pub wall_time_s: f64,
    /// Points run now per second of wall time.
    pub points_per_second: Option<f64>,
    pub jobs: usize,
    /// The point with the largest steady step.
    pub fastest: Option<PointSummary>,
    pub failures: Vec<PointSummary>,
}

/// The CSV a sweep writes by default.
pub fn default_output(file: &Path, shard: Option<Shard>) -> PathBuf {
    let name = default_name(file);
    PathBuf::from(match shard {
        None => format!("{name}.csv"),
        Some(s) => format!("{name}.shard-{}-of-{}.csv", s.index, s.count),
    })
}

/// `out.csv` -> `out.json`.
pub fn summary_path(csv: &Path) -> PathBuf {
    csv.with_extension("json")
}

/// Refuses outputs that would destroy something: the CSV or its summary being the sweep file,
/// its base scenario or each other, and an existing file at the summary's (derived) name that
/// is not this sweep's summary (README "Output files").
fn check_outputs(args: &SweepOptions, sweep: &SweepSpec, csv: &Path) -> Result<()> {
    if crate::atomic::is_fifo(csv) {
        bail!(
            "the sweep CSV {} is a FIFO: a sweep CSV is read back to resume, so it must be a \
             regular file (or a device such as /dev/null); write the CSV to a file and read it \
             from there",
            csv.display()
        );
    }
    let summary = summary_path(csv);
    if summary == csv || crate::atomic::same_file(&summary, csv) {
        bail!(
            "the sweep CSV {} would also be its JSON summary (the summary is the CSV's name with \
             .json): choose an --output ending in .csv",
            csv.display()
        );
    }
    let mut inputs = vec![("the sweep file", args.file.as_path())];
    if let Some(b) = &sweep.base.path {
        inputs.push(("the base scenario", b.as_path()));
    }
    crate::atomic::check_outputs(
        &[("the sweep CSV", csv), ("the sweep summary", &summary)],
        &inputs,
    )?;
    Ok(())
}

/// An existing file at the summary's name must be this sweep's summary (same grid).
fn check_summary(csv: &Path, grid: &str) -> Result<()> {
    let summary = summary_path(csv);
    if crate::atomic::is_stream(&summary) {
        return Ok(());
    }
    let text = match std::fs::read(&summary) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", summary.display())),
    };
    let found: Option<String> = serde_json::from_slice::<serde_json::Value>(&text)
        .ok()
        .filter(|v| v.get("sweep").is_some() && v.get("ran").is_some())
        .and_then(|v| v.get("grid_id")?.as_str().map(str::to_string));
    match found {
        Some(g) if g == grid => Ok(()),
        Some(g) => bail!(
            "{} is the summary of another sweep (grid_id {g}, this one is {grid}): refusing to \
             replace it; move it away or choose another --output",
            summary.display()
        ),
        None => bail!(
            "{} exists and is not a gelcrawl sweep summary: refusing to replace it with this \
             sweep's summary; move it away or choose another --output",
            summary.display()
        ),
    }
}

/// The lock file of a sweep CSV: `NAME.lock` beside the CSV (beside a symlink's target). The
/// results themselves cannot carry the lock: each rewrite renames a new file over them.
pub fn lock_path(csv: &Path) -> Option<PathBuf> {
    match crate::atomic::resolve(csv).ok()? {
        crate::atomic::Target::Replace { path, .. } => {
            let mut name = path.file_name()?.to_os_string();
            name.push(".lock");
            Some(path.with_file_name(name))
        }
        crate::atomic::Target::Direct { .. } => None,
    }
}

/// Takes the advisory lock (flock) of the sweep CSV `csv`, or says which sweep holds it. The
/// lock file is left in place (removing it would race with a sweep about to lock it).
fn lock(csv: &Path) -> Result<Option<std::fs::File>> {
    let Some(path) = lock_path(csv) else {
        return Ok(None);
    };
    let f = crate::atomic::open_waiting(
        &path,
        std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true),
    )
    .map_err(|e| {
        crate::atomic::FileError::from_io(
            &e,
            format!("cannot create the lock file {}: {e}", path.display()),
        )
    })?;
    match f.try_lock() {
        Ok(()) => Ok(Some(f)),
        Err(std::fs::TryLockError::WouldBlock) => bail!(
            "another gelcrawl sweep is writing {} (it holds {}): wait for it to finish, or choose \
             another --output",
            csv.display(),
            path.display()
        ),
        Err(std::fs::TryLockError::Error(e)) => {
            Err(crate::atomic::FileError::io(format!("cannot lock {}: {e}", path.display())).into())
        }
    }
}

/// Checks that the rows found in an existing CSV are results of this grid, and keeps them.
fn resumable_rows(
    path: &Path,
    table: table::SweepCsv,
    expected_header: &[String],
    points: &[Point],
    hashes: &[String],
    shard: Option<Shard>,
) -> Result<Vec<SweepRow>> {
    let other = |why: String| {
        crate::error::input!(
            "{} holds results of a different sweep ({why}); delete it or choose another --output",
            path.display()
        )
    };
    if table.header.is_empty() {
        return Ok(Vec::new());
    }
    if table.header != expected_header {
        return Err(other(format!(
            "its columns are `{}`, this sweep's are `{}`",
            table.header.join(","),
            expected_header.join(",")
        )));
    }
    // the first row of each point; an identical second row (two sweeps appended the same
    // point) is dropped, a different one means the file is not this sweep's
    let mut seen: Vec<Option<usize>> = vec![None; points.len()];
    let mut keep = Vec::with_capacity(table.rows.len());
    for (line, row) in table.rows.iter().enumerate() {
        let (point, line) = (&row.point, line + 2);
        let Some(p) = points.get(*point) else {
            return Err(other(format!(
                "line {line}: point {point} is outside this grid of {} points",
                points.len()
            )));
        };
        if shard.is_some_and(|s| !s.contains(*point)) {
            return Err(other(format!(
                "line {line}: point {point} is not in shard {}",
                shard.map(|s| s.to_string()).unwrap_or_default()
            )));
        }
        let labels: Vec<&str> = p.labels.iter().map(|(_, v)| v.as_str()).collect();
        if row.axes != labels[..] {
            return Err(other(format!(
                "line {line}: point {point} is {} here but {} in the file",
                p.describe(),
                row.axes.join(", ")
            )));
        }
        if row.result.scenario_hash != hashes[*point] {
            // a key newer than the first schema version, set to other than its default, is
            // in this point's hash text but in no CSV written before that version
            if let Some((key, since)) = p.scenario.newer_keys().first() {
                return Err(other(format!(
                    "line {line}: point {point} ({}) sets {} = {}, a key of scenario schema \
                     version {since}: a CSV written before version {since} does not hold its \
                     results",
                    p.describe(),
                    key.dotted(),
                    p.scenario
                        .get(&key.dotted())
                        .ok()
                        .flatten()
                        .map_or_else(String::new, |v| v.to_string())
                )));
            }
            return Err(other(format!(
                "line {line}: point {point} ({}) was run with other parameters: the base \
                 scenario or the [set] overrides changed",
                p.describe()
            )));
        }
        // gelcrawl writes a number as a finite number or an empty cell, never NaN or inf
        if let Some((name, x)) = row.result.non_finite() {
            return Err(other(format!(
                "line {line}: point {point}'s {name} is {x}, not a number gelcrawl writes"
            )));
        }
        match seen[*point] {
            Some(first) if table.rows[first] == *row => continue,
            Some(first) => {
                return Err(other(format!(
                    "point {point} appears twice with different results, lines {} and {line}",
                    first + 2
                )));
            }
            None => seen[*point] = Some(line - 2),
        }
        keep.push(row.clone());
    }
    Ok(keep)
}

fn summary_of(
    header: &[String],
    rows: &[SweepRow],
    axes: usize,
) -> (usize, Option<PointSummary>, Vec<PointSummary>) {
    let point = |r: &SweepRow| PointSummary {
        point: r.point,
        axes: header[1..=axes]
            .iter()
            .cloned()
            .zip(r.axes.iter().cloned())
            .collect(),
        steady_step_m: r.result.steady_step_m,
        speed_m_per_s: r.result.speed_m_per_s,
        message: Some(r.result.message.clone()).filter(|m| !m.is_empty()),
    };
    let ok: Vec<&SweepRow> = rows.iter().filter(|r| r.is_ok()).collect();
    let fastest = ok
        .iter()
        .filter(|r| r.result.steady_step_m.is_some())
        .max_by(|a, b| {
            let x = |r: &SweepRow| r.result.steady_step_m.unwrap_or(f64::NEG_INFINITY);
            x(a).total_cmp(&x(b))
        })
        .map(|r| point(r));
    let failures = rows.iter().filter(|r| !r.is_ok()).map(point).collect();
    (ok.len(), fastest, failures)
}

/// What a sweep invocation will do: the grid, this shard's points, and the rows already
/// recorded (validated against the grid).
#[derive(Debug)]
pub struct Plan {
    pub sweep: SweepSpec,
    pub points: Vec<Point>,
    pub hashes: Vec<String>,
    pub grid_id: String,
    pub header: Vec<String>,
    pub csv: PathBuf,
    pub shard: Option<Shard>,
    /// The grid indices of this shard (all without --shard).
    pub mine: Vec<usize>,
    /// Rows already in the CSV that are kept (all, or the ok ones with --retry-failed).
    pub kept: Vec<SweepRow>,
    /// This shard's points still to run, in grid order.
    pub pending: Vec<usize>,
}

/// Reads and validates the sweep file, every grid point and any existing CSV; runs nothing
/// and writes nothing.
pub fn plan(args: &SweepOptions) -> Result<Plan> {
    let sweep = SweepSpec::from_file_within(&args.file, args.max_points)?;
    let points = sweep.points_within(args.max_points)?;
    if points.is_empty() {
        bail!("{}: the grid has no points", args.file.display());
    }
    let keys: Vec<String> = points[0].labels.iter().map(|(k, _)| k.clone()).collect();
    let hashes: Vec<String> = points.iter().map(scenario_hash).collect();
    let grid = grid_id(&keys, &hashes);
    let header = header(&keys);
    let csv = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.file, args.shard));
    let mine: Vec<usize> = (0..points.len())
        .filter(|&i| args.shard.is_none_or(|s| s.contains(i)))
        .collect();
    check_outputs(args, &sweep, &csv)?;
    let mut plan = Plan {
        sweep,
        points,
        hashes,
        grid_id: grid,
        header,
        csv,
        shard: args.shard,
        mine,
        kept: Vec::new(),
        pending: Vec::new(),
    };
    plan.read_recorded(args.retry_failed)?;
    Ok(plan)
}

/// The result of `gelcrawl sweep --check`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    #[serde(flatten)]
    pub grid: Grid,
    /// Rows already in the CSV (kept on resuming), and points still to run.
    pub recorded: usize,
    pub pending: usize,
}

impl Plan {
    /// Reads the rows already in the CSV (validated against the grid) and the points still to
    /// run; an existing summary must be this sweep's.
    fn read_recorded(&mut self, retry_failed: bool) -> Result<()> {
        let csv = &self.csv;
        let mut kept = match table::read(csv, true)? {
            Some(t) => {
                resumable_rows(csv, t, &self.header, &self.points, &self.hashes, self.shard)?
            }
            None => Vec::new(),
        };
        check_summary(csv, &self.grid_id)?;
        if retry_failed {
            kept.retain(SweepRow::is_ok);
        }
        let mut done = vec![false; self.points.len()];
        kept.iter().for_each(|r| done[r.point] = true);
        self.pending = self.mine.iter().copied().filter(|&i| !done[i]).collect();
        self.kept = kept;
        Ok(())
    }

    pub fn grid(&self) -> Grid {
        Grid {
            sweep: self.sweep.name.clone(),
            base_scenario: self.sweep.base_source(),
            axes: self.sweep.axes.clone(),
            grid_points: self.points.len(),
            grid_id: self.grid_id.clone(),
            shard: self.shard,
            points: self.mine.len(),
            csv: self.csv.display().to_string(),
        }
    }

    pub fn check(&self) -> Check {
        Check {
            grid: self.grid(),
            recorded: self.kept.len(),
            pending: self.pending.len(),
        }
    }
}

/// Runs (or resumes) a sweep. `stop` is polled between points and between solver steps;
/// `observer` hears of every point recorded.
pub fn run_sweep(
    args: &SweepOptions,
    observer: &dyn SweepObserver,
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Summary> {
    let start = Instant::now();
    let jobs = match args.jobs {
        Some(n) => Some(crate::limits::check_jobs(n)?),
        None => None,
    };
    let jobs = crate::parallel::threads(jobs);
    // every refusal comes before the lock file is created (no NAME.lock is left by a refused
    // command); the CSV is read again once the lock is held, as another sweep may have
    // appended to it in between
    let mut plan = plan(args)?;
    // held until the sweep returns: a second sweep on the same CSV is refused
    let _lock = lock(&plan.csv)?;
    plan.read_recorded(args.retry_failed)?;
    let grid_info = plan.grid();
    let Plan {
        sweep,
        points,
        hashes,
        grid_id: grid,
        header,
        csv,
        mine,
        mut kept,
        pending,
        ..
    } = plan;
    let keys = &header[1..header.len() - row::RESULT_COLUMNS.len()];
    // resume: keep the rows already recorded (rewritten whole, in grid order, which also drops
    // a row cut off by a kill) and run the rest
    let resumed = kept.len();
    table::write_sorted(&csv, &header, &mut kept)?;

    observer.started(pending.len());
    let appender = Mutex::new((table::Appender::open(&csv)?, kept));
    let write_failed = AtomicBool::new(false);
    let first_error: Mutex<Option<crate::Error>> = Mutex::new(None);
    let halt = || stop() || write_failed.load(Ordering::Relaxed);
    let work = |&i: &usize| {
        if halt() {
            return;
        }
        // the point's physics is resolved once, for the run and its row
        // (one record per line, so that a row cut off by a kill is recognisable)
        let Some((run, rec)) = row::evaluate(i, &points[i], &hashes[i], points.len(), &grid, &halt)
        else {
            return;
        };
        let mut guard = appender.lock().unwrap_or_else(|e| e.into_inner());
        match guard.0.append(&rec) {
            Ok(()) => {
                guard.1.push(rec);
                observer.point_done(i, run.is_err());
            }
            Err(e) => {
                write_failed.store(true, Ordering::Relaxed);
                let mut first = first_error.lock().unwrap_or_else(|e| e.into_inner());
                first.get_or_insert(
                    crate::atomic::FileError::io(format!(
                        "cannot append to {}: {e}",
                        csv.display()
                    ))
                    .into(),
                );
            }
        }
    };
    crate::parallel::with_jobs(Some(jobs), || crate::parallel::for_each(&pending, work))?;
    observer.finished();
    if let Some(e) = first_error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    let (_, mut rows) = appender.into_inner().unwrap_or_else(|e| e.into_inner());
    if rows.len() < mine.len() {
        return Err(Interrupted {
            recorded: rows.len(),
            points: mine.len(),
            csv: csv.display().to_string(),
        }
        .into());
    }
    table::write_sorted(&csv, &header, &mut rows)?;
    let (ok, fastest, failures) = summary_of(&header, &rows, keys.len());
    let wall = start.elapsed().as_secs_f64();
    let summary = Summary {
        grid: grid_info,
        file: args.file.display().to_string(),
        overrides: sweep.overrides,
        ok,
        failed: rows.len() - ok,
        resumed,
        ran: pending.len(),
        wall_time_s: wall,
        points_per_second: (!pending.is_empty()).then(|| pending.len() as f64 / wall),
        jobs,
        fastest,
        failures,
    };
    let json = serde_json::to_string_pretty(&summary).map_err(crate::error::foreign)? + "\n";
    crate::atomic::write_file(&summary_path(&csv), json.as_bytes())?;
    Ok(summary)
}

/// The failed points of a complete sweep, as the error that makes its exit status 1.
pub fn points_failed(s: &Summary) -> Option<crate::compare::PointsFailed> {
    if s.failures.is_empty() {
        return None;
    }
    let list: Vec<String> = s
        .failures
        .iter()
        .map(|f| {
            format!(
                "point {} ({}): {}",
                f.point,
                describe(&f.axes),
                f.message.as_deref().unwrap_or("")
            )
        })
        .collect();
    Some(crate::compare::PointsFailed::new(&list, s.grid.points))
}
