//! `gelcrawl optimize`: the design that maximises the steady step or speed (docs/fit.md).

use super::{Failure, ScenarioArgs, Stopper, TimeLimit, emit_json_or};
use clap::Args;
use gelcrawl::format;
use gelcrawl::optimize::{self, Goal, OptimizeOptions, OptimizeResult, Steady};
use gelcrawl::scenario::ScenarioSource;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Args)]
pub(super) struct OptimizeArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// A design variable and its bounds, e.g. --vary geometry.confinement=0.05:1 or
    /// --vary "schedule.t_cold=1 min:4 min". Repeatable.
    #[arg(long = "vary", value_name = "KEY=MIN:MAX", required = true)]
    vary: Vec<String>,
    /// What to maximise: the steady step per cycle or the steady speed.
    #[arg(long, default_value = "step", value_parser = ["step", "speed"])]
    goal: String,
    /// Which steady state: `lsq`, the least-squares step over cycles 2..n of a run of the
    /// scenario's cycles; `settled`, the step once the settle criterion holds
    /// (schedule.settle_rtol, 1e-3 if unset; the cycles are the cap); `periodic`, the step of
    /// the periodic orbit (as `run --periodic`).
    #[arg(long, default_value = "lsq", value_parser = ["lsq", "settled", "periodic"])]
    steady: String,
    /// Points per variable of the coarse grid.
    #[arg(long, default_value_t = 5)]
    grid: usize,
    /// Tolerance of the local search, as a fraction of each variable's range.
    #[arg(long, default_value_t = 0.005)]
    xtol: f64,
    /// Most runs of the local search.
    #[arg(long, default_value_t = 40)]
    max_local: usize,
    /// Print one JSON document (SI units) on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// Write the optimal scenario (fully resolved) here.
    #[arg(long, short = 'o', value_name = "BEST.toml")]
    output: Option<PathBuf>,
    /// Draw the objective at every evaluated design, the optimum marked (SVG, PNG, CSV), into
    /// this directory.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, short = 'j', value_name = "N")]
    jobs: Option<usize>,
    #[command(flatten)]
    time: TimeLimit,
}

pub(super) fn optimize(args: &OptimizeArgs) -> Result<(), Failure> {
    let loaded = super::load(&args.scenario)?;
    let source: ScenarioSource = loaded.source;
    let overrides = args.scenario.overrides.clone();
    let variables =
        optimize::parse_variables(&source, &overrides, &args.vary).map_err(Failure::from)?;
    if let Some(out) = &args.output
        && let Some(input) = &args.scenario.file
    {
        gelcrawl::atomic::check_outputs(
            &[("the optimal scenario", out)],
            &[("the scenario file", input)],
        )?;
    }
    let goal = Goal::parse(&args.goal).expect("clap checks the goal");
    let steady = Steady::parse(&args.steady).expect("clap checks the steady state");
    let stopper = Stopper::new(args.time);
    let stop = || stopper.stop();
    let opts = OptimizeOptions {
        base: source,
        overrides,
        variables,
        goal,
        steady,
        grid: args.grid,
        xtol: args.xtol,
        max_local: args.max_local,
        stop: &stop,
    };
    let r = gelcrawl::parallel::with_jobs(args.jobs, || optimize::optimize(&opts))
        .map_err(Failure::from)?
        .map_err(|e| stopper.failure_of(e))?;
    if let Some(out) = &args.output {
        let mut ov = opts.overrides.clone();
        for (v, x) in r.variables.iter().zip(&r.optimum) {
            ov.push(format!("{}={}", v.key, format::shortest(*x)));
        }
        let (s, _) = opts
            .base
            .scenario(&ov)
            .map_err(|e| Failure::input(e.to_string()))?;
        let text = format!(
            "# the optimum of `gelcrawl optimize` ({} {:.6e} {})\n{}",
            r.goal.name(),
            r.value,
            if r.goal == Goal::Step { "m" } else { "m/s" },
            gelcrawl::scenario::to_resolved_toml(&s)
        );
        gelcrawl::atomic::write_file(out, text.as_bytes())?;
    }
    if let Some(dir) = &args.plot {
        let figs = gelcrawl::plot::optimize::figures(&r).map_err(super::failure)?;
        let inputs: Vec<&std::path::Path> = args
            .scenario
            .file
            .iter()
            .chain(&args.output)
            .map(|p| p.as_path())
            .collect();
        let written = gelcrawl::plot::write_all(dir, "", &figs, &inputs).map_err(super::failure)?;
        for p in written {
            warn!("wrote {}", p.display());
        }
    }
    emit_json_or(args.json, &r, || report(&r))
}

fn value_text(goal: Goal, v: Option<f64>) -> String {
    match v {
        None => "failed".into(),
        Some(v) => match goal {
            Goal::Step => format!("{:.5} cm", v * 100.0),
            Goal::Speed => format!("{:.6} cm/min", v * 6000.0),
        },
    }
}

fn report(r: &OptimizeResult) -> String {
    let mut o = String::new();
    let keys: Vec<&str> = r.variables.iter().map(|v| v.key.as_str()).collect();
    let _ = writeln!(
        o,
        "optimize {} ({} steady state) over {} ({}, SI units)",
        r.goal.name(),
        r.steady.name(),
        keys.join(", "),
        r.method
    );
    let _ = writeln!(
        o,
        "\n{:<10} {:<40} {:>18} locked",
        "stage",
        "design",
        r.goal.name()
    );
    for e in &r.evaluations {
        let x: Vec<String> = e.x.iter().map(|v| format!("{v:.6}")).collect();
        let _ = writeln!(
            o,
            "{:<10} {:<40} {:>18} {}{}",
            e.stage,
            x.join(", "),
            value_text(r.goal, e.value),
            if e.locked { "yes" } else { "no" },
            e.note
                .as_deref()
                .map(|n| format!("  ({n})"))
                .unwrap_or_default()
        );
    }
    let _ = writeln!(o, "\noptimum:");
    for (v, x) in r.variables.iter().zip(&r.optimum) {
        let _ = writeln!(
            o,
            "  {} = {:.6} {}  (bounds [{}, {}])",
            v.key,
            x,
            v.unit,
            format::shortest(v.lower),
            format::shortest(v.upper)
        );
    }
    let run = &r.run;
    // a quantity the run at the optimum does not have (a 1-cycle run has no steady step) is
    // "none", not "failed": that run did not fail
    let have = |goal: Goal, v: Option<f64>| match v {
        Some(_) => value_text(goal, v),
        None => "none".to_string(),
    };
    let _ = writeln!(
        o,
        "  {} = {}; steady step {} per cycle, speed {}, mean step (all cycles) {}; {}",
        r.goal.name(),
        value_text(r.goal, Some(r.value)),
        have(Goal::Step, run.mean_step_steady_m),
        have(Goal::Speed, run.speed_m_per_s),
        have(Goal::Step, run.mean_step_m),
        if run.locked { "locked" } else { "not locked" }
    );
    if let Some(n) = &run.steady_note {
        let _ = writeln!(o, "  note: {n}");
    }
    if let Some(n) = &r.note {
        let _ = writeln!(o, "  note: {n}");
    }
    let _ = writeln!(
        o,
        "\nfall-off around the optimum (one variable moved, share of its range):"
    );
    for f in &r.fall_off {
        let _ = writeln!(
            o,
            "  {:<28} {:>+6.0} %  {:>12.6}  {:>18}  {}",
            f.key,
            f.fraction * 100.0,
            f.x,
            value_text(r.goal, f.value),
            f.relative
                .map(|x| format!("{:.1} % of the optimum", x * 100.0))
                .unwrap_or_default()
        );
    }
    let _ = writeln!(
        o,
        "\n{} runs to the optimum ({} grid, {} local), {} in all with the fall-off; {:.1} s",
        r.calls_to_optimum,
        r.grid_calls,
        r.local_calls,
        r.evaluations.len() + 1,
        r.wall_time_s
    );
    o
}
