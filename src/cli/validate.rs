//! `gelcrawl validate`: the paper's checkable claims run on the model (docs/validation.md).

use super::{Failure, Stopper, TimeLimit, emit_json_or};
use clap::Args;
use gelcrawl::validate::{ValidateOptions, run_until, text};
use std::path::PathBuf;

/// Arguments of `gelcrawl validate`.
#[derive(Args, Debug, Clone)]
pub(super) struct ValidateArgs {
    /// Scenario TOML file (default: the embedded paper experiment c = 0.67, s/w = 0.5); each
    /// claim changes only its own design variables (confinement, s/w, dry length).
    pub file: Option<PathBuf>,
    /// Override a scenario value before the claims' own changes, e.g. --set numerics.elements=50.
    /// Repeatable; same syntax as `run --set`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Print one JSON document (claims[] with id, claim, source, paper, model, verdict, note).
    #[arg(long)]
    pub json: bool,
    /// Number of worker threads (default: all cores; at most 4 per core).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub time: TimeLimit,
}

/// The report on stdout (text, or JSON with `--json`). Exit 1 when a simulation fails, 2 on
/// bad input, 130 when interrupted (nothing printed).
pub(super) fn validate(args: &ValidateArgs) -> Result<(), Failure> {
    let options = ValidateOptions {
        file: args.file.clone(),
        overrides: args.overrides.clone(),
        jobs: args.jobs,
    };
    let stopper = Stopper::new(args.time);
    let stop = || stopper.stop();
    let report = run_until(&options, &stop).map_err(|e| stopper.failure_of(e))?;
    emit_json_or(args.json, &report, || text::render(&report))
}
