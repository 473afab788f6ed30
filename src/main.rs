//! The `gelcrawl` command line: a thin layer over the library. Each subcommand is one small
//! function; input errors exit with code 2, solver failures with code 1.

use clap::{Args, Parser, Subcommand};
use gelcrawl::derived::Derived;
use gelcrawl::scenario::{
    self, DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, Scenario, ScenarioError,
};
use gelcrawl::simulate::{self, StepEvent};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "gelcrawl",
    version,
    about = "Simulate temperature-driven hydrogel crawlers in ratcheted channels",
    long_about = "Simulate temperature-driven hydrogel crawlers in ratcheted channels.\n\n\
        A PNIPAAm cylinder squeezed into a channel swells when the bath is cooled below its LCST \
        and shrinks when heated; asymmetric wall friction turns that breathing into forward steps \
        (Vernerey & Shen 2017, J. R. Soc. Interface 14:20170242). gelcrawl integrates the full \
        time-dependent model and reports the step per cycle, speed, anchor points, strains and \
        friction locking.\n\n\
        Without a scenario file, commands use the embedded default: the paper's c = 0.67, \
        s/w = 0.5 experiment (scenarios/paper-c0.67-sw0.5.toml)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scenario and report the motion cycle by cycle.
    Run(RunArgs),
    /// Validate a scenario and print the derived quantities, without simulating.
    Check(ScenarioArgs),
    /// Compare the dynamic step with the paper's quasi-static theory and measurements, for one
    /// scenario or a grid of scenarios.
    Compare(gelcrawl::compare::CompareArgs),
    /// Print a scenario file: the embedded default, or FILE fully resolved (every default filled in, SI units).
    Scenario(ScenarioArgs),
}

#[derive(Args)]
struct ScenarioArgs {
    /// Scenario TOML file (default: the embedded paper experiment c = 0.67, s/w = 0.5).
    file: Option<PathBuf>,
    /// Override a scenario value, e.g. --set friction.s_over_w=0.3 or --set "schedule.t_cold=3 min".
    /// Repeatable; keys are dotted section.key names; values take the same units syntax as files.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Print one JSON document (SI units) on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// No progress indicator on stderr.
    #[arg(long, short)]
    quiet: bool,
}

/// An error with the exit code it deserves.
struct Failure {
    code: u8,
    message: String,
}

impl From<ScenarioError> for Failure {
    fn from(e: ScenarioError) -> Self {
        Failure {
            code: 2,
            message: e.to_string(),
        }
    }
}

/// Write to stdout; a closed pipe (e.g. `gelcrawl run | head`) is not an error.
fn emit(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Failure {
            code: 1,
            message: format!("could not write to stdout: {e}"),
        }),
        _ => Ok(()),
    }
}

fn load(args: &ScenarioArgs) -> Result<(Scenario, String), Failure> {
    Ok(match &args.file {
        Some(path) => scenario::load_scenario_file(path, &args.overrides)?,
        None => (
            scenario::load_scenario(
                DEFAULT_SCENARIO_TOML,
                DEFAULT_SCENARIO_NAME,
                &args.overrides,
            )?,
            DEFAULT_SCENARIO_TOML.to_string(),
        ),
    })
}

fn check(args: &ScenarioArgs) -> Result<(), Failure> {
    let (s, _) = load(args)?;
    emit(&gelcrawl::report::derived_report(&s, &Derived::new(&s)))?;
    emit("ok: scenario is valid\n")
}

fn print_scenario(args: &ScenarioArgs) -> Result<(), Failure> {
    if args.file.is_none() && args.overrides.is_empty() {
        emit(DEFAULT_SCENARIO_TOML)?;
    } else {
        let (s, _) = load(args)?;
        emit(&scenario::to_resolved_toml(&s))?;
    }
    Ok(())
}

fn run(args: &RunArgs) -> Result<(), Failure> {
    let (s, _text) = load(&args.scenario)?;
    let progress = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(1000);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {msg} [{bar:40}] {percent}% ({elapsed})",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar
    });
    let end = s.duration();
    let mut observer = |e: &StepEvent| -> Result<(), String> {
        if let Some(bar) = &progress {
            bar.set_position((1000.0 * e.snapshot.t / end) as u64);
            bar.set_message(format!("cycle {}/{}", e.cycle + 1, s.schedule.cycles));
        }
        Ok(())
    };
    let result = simulate::run(&s, &mut observer, &|| false);
    if let Some(bar) = &progress {
        bar.finish_and_clear();
    }
    let r = result.map_err(|e| Failure {
        code: 1,
        message: e.to_string(),
    })?;
    if args.json {
        let text = serde_json::to_string_pretty(&r).map_err(|e| Failure {
            code: 1,
            message: format!("could not encode the result as JSON: {e}"),
        })?;
        emit(&format!("{text}\n"))
    } else {
        emit(&gelcrawl::report::run_report(&s, &r))
    }
}

fn compare(args: &gelcrawl::compare::CompareArgs) -> Result<(), Failure> {
    gelcrawl::compare::compare_command(args).map_err(|e| {
        // a solver failure at a grid point is exit 1; everything else is bad input
        let solver = e
            .chain()
            .any(|c| c.downcast_ref::<simulate::SimError>().is_some());
        Failure {
            code: if solver { 1 } else { 2 },
            message: format!("{e:#}"),
        }
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match &cli.command {
        Command::Run(a) => run(a),
        Command::Check(a) => check(a),
        Command::Scenario(a) => print_scenario(a),
        Command::Compare(a) => compare(a),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
