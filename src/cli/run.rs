//! `gelcrawl run`: simulate a scenario and report the motion cycle by cycle, optionally
//! recording it as MCAP; a progress bar on a terminal.

use super::{Failure, ScenarioArgs, Stopper, TimeLimit, emit_json_or, load};
use clap::Args;
use gelcrawl::record::{self, RecordConfig, RecordError};
use gelcrawl::simulate::{self, SimError, StepEvent};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Wall time between two progress lines on a stderr that is not a terminal: a run shorter
/// than this prints none.
const PROGRESS_LINE_EVERY: Duration = Duration::from_secs(10);

#[derive(Args)]
pub(super) struct RunArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Print one JSON document (SI units) on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// No progress indicator on stderr.
    #[arg(long, short)]
    quiet: bool,
    /// Record the run as an MCAP file that replays in Foxglove (see docs/foxglove.md). Written
    /// to a temporary file and renamed when complete (a device or FIFO is written through, a
    /// symlink's target replaced; see the README's "Output files").
    #[arg(long, short = 'o', value_name = "FILE.mcap")]
    output: Option<PathBuf>,
    /// Simulated seconds per second of playback in the recording (overrides output.time_scale).
    #[arg(long, value_name = "X")]
    time_scale: Option<f64>,
    /// Refuse a recording, or a --vtk series, estimated above SIZE bytes (k, M, G, T
    /// suffixes; default 4G), checked before the run starts.
    #[arg(long, value_name = "SIZE", value_parser = gelcrawl::limits::parse_size)]
    max_output: Option<u64>,
    /// Solve the periodic steady state directly (Anderson-accelerated shooting on the period
    /// map, Newton-Krylov if it stalls, docs/periodic.md) instead of running schedule.cycles cycles: the orbit's step, speed,
    /// cycle residual, Floquet multipliers and the period integrations it cost.
    #[arg(long, conflicts_with_all = ["output", "time_scale", "max_output", "vtk"])]
    periodic: bool,
    /// Write a ParaView time series to DIR: run.pvd and one .vtu file of the gel's 3-D shape
    /// per sample (every output.sample_interval), and the channel wall (see docs/paraview.md).
    /// DIR is written beside and renamed into place when complete; an existing DIR is replaced
    /// only if it holds nothing but a previous series.
    #[arg(long, value_name = "DIR")]
    vtk: Option<PathBuf>,
    /// Also estimate the discretisation error of the steady step, the settled step and the
    /// last cycle's eps_max: re-runs at N/2 elements and at a 10x looser rtol and atol and
    /// reports a Richardson estimate, space and time parts (docs/model.md §11 "Error
    /// estimate"); JSON: an `error_estimate` object.
    #[arg(long, conflicts_with_all = ["periodic"])]
    error_estimate: bool,
    #[command(flatten)]
    time: TimeLimit,
}

/// The JSON of `run --error-estimate`: the run's document with an `error_estimate` object.
#[derive(serde::Serialize)]
struct WithEstimate<'a> {
    #[serde(flatten)]
    run: &'a gelcrawl::simulate::RunResult,
    error_estimate: &'a gelcrawl::estimate::ErrorEstimate,
}

/// The command line, quoted where needed, as stored in a recording.
fn command_line() -> String {
    std::env::args()
        .map(|a| {
            if a.is_empty() || a.contains(|c: char| c.is_whitespace() || "'\"\\$".contains(c)) {
                format!("'{}'", a.replace('\'', "'\\''"))
            } else {
                a
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Notes each `.NAME.XXXX.part` temporary file or directory left beside `path` by a killed
/// write (README "Output files").
fn note_leftovers(path: &std::path::Path) {
    for p in gelcrawl::atomic::leftover_temporaries(path) {
        warn!(
            "note: {} is left from an interrupted write of {} (or another gelcrawl is writing \
             it); delete it if no gelcrawl is running",
            p.display(),
            path.display()
        );
    }
}

/// The run's progress bar (simulated time), on a terminal only and not with --quiet.
fn progress_bar(quiet: bool) -> Option<indicatif::ProgressBar> {
    (!quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(1000);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {msg} [{bar:40}] {percent}% ({elapsed})",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar
    })
}

/// Names an output's estimated size when it is above `limits::NOTE_OUTPUT_BYTES`.
fn note_size(what: &str, path: &std::path::Path, estimate: f64, quiet: bool) {
    if !quiet && estimate > gelcrawl::limits::NOTE_OUTPUT_BYTES as f64 {
        warn!(
            "note: {what} {} will be about {}",
            path.display(),
            gelcrawl::limits::human_bytes(estimate)
        );
    }
}

pub(super) fn run(args: &RunArgs) -> Result<(), Failure> {
    // before anything is read: Ctrl-C must end a wait for a FIFO scenario file's writer
    let stopper = Stopper::new(args.time);
    let stop = || stopper.stop();
    let loaded = load(&args.scenario)?;
    let mut s = loaded.scenario;
    if let Some(x) = args.time_scale {
        if !(x.is_finite() && x > 0.0) {
            return Err(Failure::input(format!(
                "--time-scale must be a positive number of simulated seconds per second, got {}",
                gelcrawl::format::message(x)
            )));
        }
        s.output.time_scale = x;
    }
    if args.periodic {
        gelcrawl::limits::check_periodic(&s)?;
        let opts = gelcrawl::periodic::PeriodicOptions::default();
        let r = gelcrawl::periodic::solve(&s, &opts, &stop)
            .map_err(|e| stopper.failure(gelcrawl::Error::from(e).into()))?;
        return emit_json_or(args.json, &r, || gelcrawl::report::periodic_report(&s, &r));
    }
    if args.error_estimate {
        // bad input before the run: a mesh or tolerance that cannot be coarsened
        gelcrawl::estimate::variants(&s)?;
    }
    if !args.quiet {
        // at the start too: the report that lists it comes only when the run ends
        let k = &s.kinetics;
        for w in
            gelcrawl::limits::stiff_time_constants(k.tau_swell, k.tau_deswell, s.schedule.period())
        {
            warn!("warning: {w}");
        }
    }
    let progress = progress_bar(args.quiet);
    let end = s.duration();
    // without a terminal, one line every PROGRESS_LINE_EVERY of wall time instead of the bar
    let lines = !args.quiet && progress.is_none();
    let started = Instant::now();
    let mut last_line = started;
    let mut observer = |e: &StepEvent| -> gelcrawl::Result<()> {
        if let Some(bar) = &progress {
            bar.set_position((1000.0 * e.snapshot.t / end) as u64);
            bar.set_message(format!("cycle {}/{}", e.cycle + 1, s.schedule.cycles));
        } else if lines && last_line.elapsed() >= PROGRESS_LINE_EVERY {
            last_line = Instant::now();
            warn!(
                "progress: cycle {} of {}, t = {:.3} min of {:.3} min simulated, {:.0} s elapsed",
                e.cycle + 1,
                s.schedule.cycles,
                e.snapshot.t / 60.0,
                end / 60.0,
                started.elapsed().as_secs_f64()
            );
        }
        Ok(())
    };
    let interrupted = |e: &SimError| matches!(e, SimError::Interrupted { .. });
    let max = args
        .max_output
        .unwrap_or(gelcrawl::limits::MAX_OUTPUT_BYTES);
    if let Some(dir) = &args.vtk {
        // the directory is replaced whole: no input or other output may be inside it
        let mut files = Vec::new();
        if let Some(p) = &args.output {
            files.push(("the recording", p.as_path()));
        }
        if let Some(p) = &args.scenario.file {
            files.push(("the scenario file", p.as_path()));
        }
        gelcrawl::atomic::check_output_dir(("the --vtk directory", dir), &files)?;
        let estimate = gelcrawl::limits::check_vtk(&s, max)?;
        note_size("the --vtk series", dir, estimate, args.quiet);
        note_leftovers(dir);
    }
    // how far an interrupted run got, against the whole run
    let how_far = |e: &SimError| match e {
        SimError::Interrupted { t_min, cycle } => format!(
            "interrupted at t = {t_min:.3} min of {:.3} min (cycle {cycle} of {})",
            end / 60.0,
            s.schedule.cycles
        ),
        other => other.to_string(),
    };
    let mut series = None;
    let observer: &mut dyn simulate::StepObserver = match &args.vtk {
        Some(dir) => series.insert(gelcrawl::vtk::VtkSeries::create(&s, dir, &mut observer)?),
        None => &mut observer,
    };
    let result = match &args.output {
        None => simulate::run(&s, observer, &stop).map_err(|e| {
            let message = how_far(&e);
            stopper.failure(Failure {
                message,
                ..gelcrawl::Error::from(e).into()
            })
        }),
        Some(path) => {
            if let Some(input) = &args.scenario.file {
                gelcrawl::atomic::check_outputs(
                    &[("the recording", path)],
                    &[("the scenario file", input)],
                )?;
            }
            let estimate = gelcrawl::limits::check_recording(&s, max)?;
            gelcrawl::limits::check_time_scale(&s)?;
            note_size("the recording", path, estimate, args.quiet);
            note_leftovers(path);
            let existed = path.is_file();
            let cfg = RecordConfig {
                command_line: command_line(),
                scenario_file_name: loaded.source.file_name(),
            };
            match record::record_run(&s, &cfg, path, observer, &stop) {
                Ok((r, stats)) => {
                    if !args.quiet {
                        let counts: Vec<String> = stats
                            .messages
                            .iter()
                            .map(|(t, n)| format!("{n} {t}"))
                            .collect();
                        warn!(
                            "wrote {} ({:.1} kB): {}",
                            path.display(),
                            stats.bytes as f64 / 1e3,
                            counts.join(", ")
                        );
                    }
                    Ok(r)
                }
                Err(e) => {
                    let mut message = match &e {
                        RecordError::Run { source, .. } if interrupted(source) => {
                            e.to_string().replace(&source.to_string(), &how_far(source))
                        }
                        _ => e.to_string(),
                    };
                    let code = Failure::from(gelcrawl::Error::from(e)).code;
                    if existed {
                        message
                            .push_str(&format!(" (the existing {} is unchanged)", path.display()));
                    }
                    Err(stopper.failure(Failure { code, message }))
                }
            }
        }
    };
    if let Some(bar) = &progress {
        bar.finish_and_clear();
    }
    let r = result?;
    if let Some(v) = series {
        let stats = v.complete()?;
        if !args.quiet {
            warn!(
                "wrote {} ({:.1} MB): {} samples, open {} in ParaView",
                stats.dir.display(),
                stats.bytes as f64 / 1e6,
                stats.samples,
                stats.dir.join(gelcrawl::vtk::PVD_NAME).display()
            );
        }
    }
    if args.error_estimate {
        // the two extra runs cost about 1.5x the run
        let e = gelcrawl::estimate::error_estimate(&s, &r, &stop)
            .map_err(|e| stopper.failure(e.into()))?;
        let doc = WithEstimate {
            run: &r,
            error_estimate: &e,
        };
        return emit_json_or(args.json, &doc, || {
            let mut text = gelcrawl::report::run_report(&s, &r);
            text.push_str(&gelcrawl::report::error_estimate_report(&e));
            text
        });
    }
    emit_json_or(args.json, &r, || gelcrawl::report::run_report(&s, &r))
}
