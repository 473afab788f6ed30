//! `gelcrawl scenario`: print the embedded default scenario, or a scenario fully resolved.

use super::{Failure, ScenarioArgs, emit, load};
use gelcrawl::scenario::{self, DEFAULT_SCENARIO_TOML};

#[derive(clap::Args)]
pub(super) struct PrintArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Print the JSON schema of a scenario file (generated from src/scenario/schema.rs;
    /// docs/scenario.md) instead of a scenario.
    #[arg(long, conflicts_with_all = ["file", "overrides"])]
    json_schema: bool,
}

pub(super) fn print_scenario(args: &PrintArgs) -> Result<(), Failure> {
    if args.json_schema {
        let text = serde_json::to_string_pretty(&scenario::schema::json_schema())
            .map_err(|e| Failure::input(e.to_string()))?;
        return emit(&format!("{text}\n"));
    }
    let args = &args.scenario;
    if args.file.is_none() && args.overrides.is_empty() {
        emit(DEFAULT_SCENARIO_TOML)
    } else {
        emit(&scenario::to_resolved_toml(&load(args)?.scenario))
    }
}
