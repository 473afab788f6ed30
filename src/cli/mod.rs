//! The `gelcrawl` command line: a thin layer over the library, one file per subcommand. It owns
//! every clap type, everything written to stdout and stderr (reports, progress bars, notes)
//! and the exit codes (README "Exit status"): 0 success, 1 solver failure or I/O failure
//! (writing an output, an unwritable stdout), 2 bad input (a refused output included),
//! 130 interrupted. The library computes and returns data; nothing in it prints.

/// `eprintln!` that ignores a full or closed stderr (a note or progress line that cannot be
/// written must not turn into a panic or change the exit status).
/// One line on stderr; the text quotes user input (names, paths, values), so its control
/// characters are shown as escapes (`gelcrawl::report::printable_with`), newlines kept.
macro_rules! warn {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let text = gelcrawl::report::printable_with(&format!($($arg)*), true);
        let _ = writeln!(std::io::stderr().lock(), "{text}");
    }};
}

mod check;
mod compare;
mod fit;
mod inspect;
mod merge;
mod optimize;
mod plot;
mod run;
mod scenario;
mod sweep;
mod validate;

use clap::{Args, Parser, Subcommand};
use gelcrawl::ErrorKind;
use gelcrawl::atomic::FileError;
use gelcrawl::scenario::{Loaded, ScenarioError};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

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
    Run(run::RunArgs),
    /// Validate a scenario and print the derived quantities, without simulating.
    Check(ScenarioArgs),
    /// Compare the dynamic step with the paper's quasi-static theory and measurements, for one
    /// scenario or a grid of scenarios.
    Compare(compare::CompareArgs),
    /// Print a scenario file: the embedded default, or FILE fully resolved (every default filled in, SI units).
    Scenario(scenario::PrintArgs),
    /// Summarise an MCAP recording written by `gelcrawl run -o`: topics, counts, duration, the
    /// stored scenario and the per-cycle steps recomputed from the logged states.
    Inspect(inspect::InspectArgs),
    /// Run a design study: every point of a parameter grid (a .sweep.toml file) in parallel,
    /// one CSV row per point, resumable, optionally one shard of the grid for a batch cluster.
    #[command(
        long_about = "Run a design study: every point of a parameter grid in parallel.\n\n\
        The sweep file names a base scenario and axes (lists or linear/log ranges of any \
        scenario key, combined as a cartesian product or zipped); see \
        scenarios/paper-fig8b.sweep.toml. Each finished point is appended to the CSV at once, so \
        an interrupted sweep loses nothing: rerun the same command and it resumes, skipping the \
        points already recorded (checked against their parameters). A point whose solve fails \
        is recorded with status `failed` and its message; the sweep goes on. When complete, the \
        CSV is rewritten in grid order and a JSON summary is written beside it.\n\n\
        Exit status: 0 when every point is recorded, 1 when every point is recorded but some \
        failed (listed on stderr), 2 on bad input, 130 when interrupted."
    )]
    Sweep(sweep::SweepArgs),
    /// Combine the shard CSVs of a sweep (`sweep --shard K/N`) into one, checking that every
    /// grid point is present exactly once.
    Merge(merge::MergeArgs),
    /// Draw figures (SVG and PNG, the plotted data as CSV beside each) of a run, of strain
    /// profiles or of a sweep (see docs/plots.md).
    Plot(plot::PlotArgs),
    /// Fit scenario parameters to measured steps, speeds or trajectories (weighted least
    /// squares with bounds; see docs/fit.md).
    Fit(fit::FitArgs),
    /// Find the design (confinement, s/w, dry length, t_cold, t_hot, ...) within bounds that
    /// maximises the steady step or speed (see docs/fit.md).
    Optimize(optimize::OptimizeArgs),
    /// Run the paper's checkable claims on the model and print, per claim, the paper's value,
    /// the model's under each schedule mode and a verdict by a stated rule (see
    /// docs/validation.md).
    Validate(validate::ValidateArgs),
}

/// The scenario arguments shared by `run`, `check` and `scenario`.
#[derive(Args)]
struct ScenarioArgs {
    /// Scenario TOML file (default: the embedded paper experiment c = 0.67, s/w = 0.5).
    file: Option<PathBuf>,
    /// Override a scenario value, e.g. --set friction.s_over_w=0.3 or --set "schedule.t_cold=3 min".
    /// Repeatable; keys are dotted section.key names; values take the same units syntax as files.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
}

/// An error with the exit code it deserves.
struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    fn input(message: impl Into<String>) -> Failure {
        Failure {
            code: 2,
            message: message.into(),
        }
    }

    /// Some simulations failed (a sweep's or comparison's points, every row still written).
    fn solver(message: impl Into<String>) -> Failure {
        Failure {
            code: 1,
            message: message.into(),
        }
    }
}

/// The exit code of a library error, from its kind: 2 bad input (a refused output included),
/// 1 a failed simulation or I/O (a full disk), 130 interrupted (README "Exit status"). The one
/// place exit codes come from; the message is the error's whole chain.
impl From<gelcrawl::Error> for Failure {
    fn from(e: gelcrawl::Error) -> Self {
        let code = match e.kind() {
            ErrorKind::Input => 2,
            ErrorKind::Simulation | ErrorKind::Io => 1,
            ErrorKind::Interrupted => 130,
        };
        Failure {
            code,
            message: e.to_string(),
        }
    }
}

impl From<ScenarioError> for Failure {
    fn from(e: ScenarioError) -> Self {
        gelcrawl::Error::from(e).into()
    }
}

impl From<FileError> for Failure {
    fn from(e: FileError) -> Self {
        gelcrawl::Error::from(e).into()
    }
}

/// [`Failure`] of a library error, for `map_err`.
fn failure(e: gelcrawl::Error) -> Failure {
    e.into()
}

/// Writes to stdout: the one path every report takes. A closed pipe (e.g. `gelcrawl run |
/// head`) is not an error.
fn emit(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Failure {
            code: 1,
            message: format!("could not write to stdout: {e}"),
        }),
        _ => Ok(()),
    }
}

/// Prints `value` as pretty JSON with `--json`, else the text report.
fn emit_json_or(
    json: bool,
    value: &impl serde::Serialize,
    text: impl FnOnce() -> String,
) -> Result<(), Failure> {
    if !json {
        return emit(&text());
    }
    let doc = serde_json::to_string_pretty(value).map_err(|e| Failure {
        code: 1,
        message: format!("could not encode the output as JSON: {e}"),
    })?;
    emit(&format!("{doc}\n"))
}

/// Loads the scenario of `args` (the file or the embedded default, with `--set`), and notes on
/// stderr which key of the file an override of an exclusive key replaced.
fn load(args: &ScenarioArgs) -> Result<Loaded, Failure> {
    let loaded = gelcrawl::scenario::load(args.file.as_deref(), &args.overrides)?;
    note_replaced(&loaded);
    Ok(loaded)
}

/// `note: --set geometry.confinement replaces geometry.channel_radius = "0.3 cm" of FILE`: the
/// two keys are exclusive, so the override's is used.
fn note_replaced(loaded: &Loaded) {
    let mut keys: Vec<&str> = loaded.replaced.iter().map(|r| r.key.as_str()).collect();
    keys.dedup();
    for key in keys {
        let removed: Vec<String> = loaded
            .replaced
            .iter()
            .filter(|r| r.key == key)
            .map(|r| match &r.removed_override {
                // the value came from the command line, not from the scenario text
                Some(o) => format!("{} = {} (set by --set {o})", r.removed, r.removed_value),
                None => format!(
                    "{} = {} of {}",
                    r.removed,
                    r.removed_value,
                    loaded.source.name()
                ),
            })
            .collect();
        warn!("note: --set {key} replaces {}", removed.join(", "));
    }
}

/// A flag raised by SIGINT/SIGTERM (Ctrl-C), polled by the library between steps and points;
/// the handler also raises the library's [`gelcrawl::atomic::raise_interrupt`], which ends a
/// wait for the other end of a FIFO.
fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let handler = move || {
        f.store(true, Ordering::SeqCst);
        gelcrawl::atomic::raise_interrupt();
    };
    if let Err(e) = ctrlc::set_handler(handler) {
        warn!("warning: cannot install the interrupt handler: {e}");
    }
    flag
}

/// `--max-time DURATION`, the wall-clock limit of the long commands (README "Limits").
#[derive(Args, Clone, Copy, Debug)]
pub(crate) struct TimeLimit {
    /// Stop after DURATION of wall time (e.g. 90, "90 s", "30 min", "2 h") and exit 1 with a
    /// message naming the limit and how far the command got (what is finished is kept as on
    /// Ctrl-C).
    #[arg(long, value_name = "DURATION", value_parser = parse_wall_time)]
    max_time: Option<f64>,
}

/// A positive wall-clock duration in seconds (s, ms, min, h; a bare number is seconds).
fn parse_wall_time(text: &str) -> Result<f64, String> {
    match gelcrawl::units::parse_quantity(text, gelcrawl::units::Dim::Time) {
        Ok(x) if x.is_finite() && x > 0.0 && x <= gelcrawl::limits::MAX_WALL_TIME_S => Ok(x),
        Ok(x) => Err(format!(
            "--max-time {} is out of range: expected more than 0 s and at most {} s (a year)",
            gelcrawl::format::message(x),
            gelcrawl::limits::MAX_WALL_TIME_S
        )),
        Err(e) => Err(e.to_string()),
    }
}

/// What stops a command: the Ctrl-C flag (SIGINT/SIGTERM) or the `--max-time` deadline, polled
/// by the library between steps and points through [`Stopper::stop`].
struct Stopper {
    flag: Arc<AtomicBool>,
    start: std::time::Instant,
    limit: Option<f64>,
    deadline: Option<std::time::Instant>,
    expired: AtomicBool,
}

impl Stopper {
    fn new(limit: TimeLimit) -> Stopper {
        let start = std::time::Instant::now();
        Stopper {
            flag: interrupt_flag(),
            start,
            limit: limit.max_time,
            deadline: limit
                .max_time
                .map(|s| start + std::time::Duration::from_secs_f64(s)),
            expired: AtomicBool::new(false),
        }
    }

    /// True once Ctrl-C was pressed or the deadline passed.
    fn stop(&self) -> bool {
        if self.flag.load(Ordering::SeqCst) {
            return true;
        }
        match self.deadline {
            Some(d) if std::time::Instant::now() >= d => {
                self.expired.store(true, Ordering::SeqCst);
                true
            }
            _ => false,
        }
    }

    /// The failure of a stopped library call: exit 130 when interrupted (or the `--max-time`
    /// failure, [`Stopper::failure`]), else by its kind ([`failure`]).
    fn failure_of(&self, e: gelcrawl::Error) -> Failure {
        self.failure(e.into())
    }

    /// A failure of the stopped command: unchanged (exit 130) after Ctrl-C; after the deadline,
    /// exit 1 with `message` (how far it got) prefixed by the limit.
    fn failure(&self, f: Failure) -> Failure {
        if f.code != 130 || !self.expired.load(Ordering::SeqCst) {
            return f;
        }
        let limit = self.limit.unwrap_or(0.0);
        Failure {
            code: 1,
            message: format!(
                "stopped by --max-time {} s after {} s of wall time: {}",
                gelcrawl::format::message(limit),
                gelcrawl::format::approx(self.start.elapsed().as_secs_f64()),
                f.message.replacen("interrupted", "stopped", 1)
            ),
        }
    }
}

/// Parses the command line, runs the subcommand, prints any error and returns the exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match &cli.command {
        Command::Run(a) => run::run(a),
        Command::Check(a) => check::check(a),
        Command::Scenario(a) => scenario::print_scenario(a),
        Command::Compare(a) => compare::compare(a),
        Command::Inspect(a) => inspect::inspect(a),
        Command::Sweep(a) => sweep::sweep(a),
        Command::Merge(a) => merge::merge(a),
        Command::Plot(a) => plot::plot(a),
        Command::Fit(a) => fit::fit(a),
        Command::Optimize(a) => optimize::optimize(a),
        Command::Validate(a) => validate::validate(a),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            // warn! escapes control characters (the message quotes user input)
            warn!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
