//! `gelcrawl compare`: the dynamic step beside the quasi-static theory and the measurements.

use super::{Failure, Stopper, TimeLimit, emit_json_or};
use clap::Args;
use gelcrawl::compare::{CompareOptions, output, points_failed, run_comparison_until};
use gelcrawl::quasistatic::Reading;
use std::path::PathBuf;

/// Arguments of `gelcrawl compare`.
#[derive(Args, Debug, Clone)]
pub(super) struct CompareArgs {
    /// Scenario TOML file (default: the embedded paper experiment c = 0.67, s/w = 0.5).
    pub file: Option<PathBuf>,
    /// A grid axis KEY=VALUES: any scenario key with a comma list (0,0.2,0.5 or "2 min,40 min")
    /// or a range START:STOP:COUNT, both ends included (0.1:1:10; append :log for equal ratios).
    /// Repeat for a grid:
    /// every combination is run, the last axis varying fastest. geometry.confinement and
    /// geometry.channel_radius replace each other, as do the ratchet keys and mu_plus/mu_minus.
    #[arg(long = "axis", value_name = "KEY=VALUES")]
    pub axes: Vec<String>,
    /// Override a scenario value at every grid point, e.g. --set "schedule.t_cold=40 min".
    /// Repeatable; same syntax as `run --set`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Also write one CSV row per grid point (SI units, same columns as --json) to FILE.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Print one JSON document (SI units in the key names) on stdout instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Also find the optimal confinement c* in [0.05, 1] for every ratchet s/w of the grid,
    /// for the three models (closed form and quasi-static to 1e-4 in c, dynamic to 1e-2; the
    /// dynamic search costs about 20 simulations per s/w).
    #[arg(long)]
    pub optimum: bool,
    /// Skip the dynamic simulation: quasi-static theory only (instant).
    #[arg(long)]
    pub no_dynamic: bool,
    /// Number of worker threads (default: all cores; at most 4 per core).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Refuse a grid of more than N points (checked before anything is built).
    #[arg(long, value_name = "N", default_value_t = gelcrawl::limits::MAX_GRID_POINTS)]
    pub max_points: usize,
    /// The reading of the paper's equations for the closed form and the quasi-static profile:
    /// "corrected" (the project's typo fixes, docs/model.md §12) or "paper-literal" (as printed
    /// where usable: appendix A's L0, the printed (3.5); docs/model.md §9).
    #[arg(long, value_name = "READING", default_value = "corrected", value_parser = parse_reading)]
    pub reading: Reading,
    #[command(flatten)]
    pub time: TimeLimit,
}

fn parse_reading(text: &str) -> Result<Reading, String> {
    Reading::parse(text).map_err(|e| e.to_string())
}

/// Tables on stdout (or JSON with `--json`), CSV with `--csv` (written atomically, never over
/// the scenario file). Every row is written; when a grid point's simulation failed, the failed
/// points are listed and the exit status is 1. Everything else is bad input (2).
pub(super) fn compare(args: &CompareArgs) -> Result<(), Failure> {
    let options = CompareOptions {
        file: args.file.clone(),
        axes: args.axes.clone(),
        overrides: args.overrides.clone(),
        optimum: args.optimum,
        no_dynamic: args.no_dynamic,
        jobs: args.jobs,
        max_points: args.max_points,
        reading: args.reading,
    };
    if let (Some(out), Some(input)) = (&args.csv, &args.file) {
        gelcrawl::atomic::check_outputs(&[("the CSV", out)], &[("the scenario file", input)])?;
    }
    // Ctrl-C (exit 130) or --max-time (exit 1) stop every worker between solver steps; nothing
    // is written or printed for a stopped comparison
    let stopper = Stopper::new(args.time);
    let stop = || stopper.stop();
    let cmp = run_comparison_until(&options, &stop).map_err(|e| stopper.failure_of(e))?;
    if let Some(path) = &args.csv {
        gelcrawl::atomic::write_file(path, output::csv(&cmp).as_bytes())?;
    }
    emit_json_or(args.json, &cmp, || output::tables(&cmp))?;
    match points_failed(&cmp) {
        Some(e) => Err(Failure::solver(e.to_string())),
        None => Ok(()),
    }
}
