//! `gelcrawl sweep`: a design study over a parameter grid, with its progress on stderr (an
//! indicatif bar on a terminal, plain periodic lines in batch logs, nothing with --quiet).

use super::{Failure, Stopper, TimeLimit, emit_json_or, failure};
use clap::Args;
use gelcrawl::grid::describe;
use gelcrawl::report::printable;
use gelcrawl::sweep::shard::Shard;
use gelcrawl::sweep::{self, Check, Summary, SweepObserver, SweepOptions, summary_path};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Arguments of `gelcrawl sweep`.
#[derive(Args, Debug, Clone)]
pub(super) struct SweepArgs {
    /// The sweep file: a base scenario and the axes of the grid (see scenarios/*.sweep.toml).
    pub file: PathBuf,
    /// The CSV to write, one row per grid point (default: NAME.csv in the current directory,
    /// NAME.shard-K-of-N.csv with --shard, NAME being the sweep file's name without
    /// .sweep.toml). If it exists, the sweep resumes: points already in it are skipped. The
    /// JSON summary goes beside it (same name, .json).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Run only the K-th of N deterministic slices of the grid (point i belongs to shard
    /// i mod N + 1); combine the shard CSVs with `gelcrawl merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Number of points run at once (default: all cores; at most 4 per core).
    #[arg(short, long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Refuse a grid of more than N points (checked before anything is built).
    #[arg(long, value_name = "N", default_value_t = gelcrawl::limits::MAX_GRID_POINTS)]
    pub max_points: usize,
    /// Rerun the points recorded as failed instead of skipping them.
    #[arg(long)]
    pub retry_failed: bool,
    /// No progress on stderr.
    #[arg(short, long)]
    pub quiet: bool,
    /// Print the JSON summary on stdout instead of the text summary.
    #[arg(long)]
    pub json: bool,
    /// Only check: read the sweep file, validate every grid point and any existing CSV, and
    /// print the grid size and what would run. Runs and writes nothing.
    #[arg(long)]
    pub check: bool,
    #[command(flatten)]
    pub time: TimeLimit,
}

/// How often a plain progress line is written when stderr is not a terminal.
const LINE_INTERVAL: Duration = Duration::from_secs(10);

/// The sweep's progress on stderr, from the library's [`SweepObserver`] events.
enum Progress {
    Quiet,
    /// Chooses a bar or lines when the sweep starts (it knows the number of points then).
    Pending,
    Bar(indicatif::ProgressBar),
    Lines {
        total: usize,
        start: Instant,
        /// (time of the last line, points done, points failed)
        state: Mutex<(Instant, usize, usize)>,
    },
}

/// [`Progress`] behind a lock, set up by the `started` event.
struct Reporter(Mutex<Progress>);

impl Reporter {
    fn new(quiet: bool) -> Reporter {
        Reporter(Mutex::new(if quiet {
            Progress::Quiet
        } else {
            Progress::Pending
        }))
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Progress> {
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl SweepObserver for Reporter {
    fn started(&self, total: usize) {
        let mut p = self.lock();
        if !matches!(*p, Progress::Pending) {
            return;
        }
        *p = if total == 0 {
            Progress::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(total as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{bar:40}] {pos}/{len} points, {per_sec}, ETA {eta} {msg}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            Progress::Bar(bar)
        } else {
            let now = Instant::now();
            Progress::Lines {
                total,
                start: now,
                state: Mutex::new((now, 0, 0)),
            }
        };
    }

    fn point_done(&self, _point: usize, failed: bool) {
        match &*self.lock() {
            Progress::Quiet | Progress::Pending => {}
            Progress::Bar(bar) => {
                bar.inc(1);
                if failed {
                    bar.set_message("(some points failed)");
                }
            }
            Progress::Lines {
                total,
                start,
                state,
            } => {
                let mut s = state.lock().unwrap_or_else(|e| e.into_inner());
                s.1 += 1;
                s.2 += usize::from(failed);
                let now = Instant::now();
                if now - s.0 >= LINE_INTERVAL || s.1 == *total {
                    s.0 = now;
                    let elapsed = (now - *start).as_secs_f64();
                    let rate = s.1 as f64 / elapsed.max(1e-9);
                    let eta = (*total - s.1) as f64 / rate.max(1e-9);
                    warn!(
                        "sweep: {}/{} points ({} failed), {:.2} points/s, ETA {:.0} s",
                        s.1, total, s.2, rate, eta
                    );
                }
            }
        }
    }

    fn finished(&self) {
        if let Progress::Bar(bar) = &*self.lock() {
            bar.finish_and_clear();
        }
    }
}

pub(super) fn sweep(args: &SweepArgs) -> Result<(), Failure> {
    let options = SweepOptions {
        file: args.file.clone(),
        output: args.output.clone(),
        shard: args.shard,
        jobs: args.jobs,
        max_points: args.max_points,
        retry_failed: args.retry_failed,
    };
    if args.check {
        let check = sweep::plan(&options).map_err(failure)?.check();
        return emit_json_or(args.json, &check, || check_report(&check));
    }
    let stopper = Stopper::new(args.time);
    let stop = || stopper.stop();
    let progress = Reporter::new(args.quiet);
    let summary =
        sweep::run_sweep(&options, &progress, &stop).map_err(|e| stopper.failure_of(e))?;
    emit_json_or(args.json, &summary, || report(&summary))?;
    // every row is written; failed points make the exit status 1
    match sweep::points_failed(&summary) {
        Some(e) => Err(Failure::solver(format!(
            "{e} (recorded as failed in {}; rerun with --retry-failed)",
            summary.grid.csv
        ))),
        None => Ok(()),
    }
}

/// The text of `gelcrawl sweep --check`.
fn check_report(c: &Check) -> String {
    let g = &c.grid;
    let shard = g.shard.map(|k| format!(" (shard {k})")).unwrap_or_default();
    let axes: Vec<String> = g
        .axes
        .iter()
        .map(|a| {
            let zip = a
                .zip
                .as_ref()
                .map(|z| format!(", zip {z}"))
                .unwrap_or_default();
            format!("  {}: {} values{zip}", a.key, a.values.len())
        })
        .collect();
    format!(
        "sweep {}: base {}, {} grid points, grid_id {}\n{}\n{} points{shard}: {} recorded in {}, {} to run\n",
        printable(&g.sweep),
        printable(&g.base_scenario),
        g.grid_points,
        g.grid_id,
        axes.join("\n"),
        g.points,
        c.recorded,
        g.csv,
        c.pending
    )
}

/// The text summary of a sweep (cm, min).
fn report(s: &Summary) -> String {
    let g = &s.grid;
    use std::fmt::Write;
    let mut o = String::new();
    let shard = g.shard.map(|k| format!(", shard {k}")).unwrap_or_default();
    let _ = writeln!(
        o,
        "sweep {} ({} grid points{shard}): {} points, {} ok, {} failed",
        printable(&g.sweep),
        g.grid_points,
        g.points,
        s.ok,
        s.failed
    );
    let rate = s
        .points_per_second
        .map(|r| format!(", {r:.2} points/s on {} threads", s.jobs))
        .unwrap_or_default();
    let _ = writeln!(
        o,
        "  ran {} now ({} already recorded) in {:.1} s{rate}",
        s.ran, s.resumed, s.wall_time_s
    );
    let _ = writeln!(
        o,
        "  results: {} (summary: {})",
        g.csv,
        summary_path(Path::new(&g.csv)).display()
    );
    if let Some(f) = &s.fastest {
        let _ = writeln!(
            o,
            "  largest steady step: point {} ({}): {} cm per cycle, {} cm/min",
            f.point,
            describe(&f.axes),
            f.steady_step_m
                .map_or("-".into(), |x| format!("{:.4}", x * 100.0)),
            f.speed_m_per_s
                .map_or("-".into(), |x| format!("{:.5}", x * 6000.0)),
        );
    }
    for f in s.failures.iter().take(5) {
        let _ = writeln!(
            o,
            "  failed: point {} ({}): {}",
            f.point,
            describe(&f.axes),
            f.message.as_deref().unwrap_or("")
        );
    }
    if s.failures.len() > 5 {
        let _ = writeln!(o, "  … {} more failures in the CSV", s.failures.len() - 5);
    }
    o
}
