//! `gelcrawl fit`: calibrate scenario parameters against measurements (docs/fit.md).

use super::{Failure, Stopper, TimeLimit, emit_json_or};
use clap::Args;
use gelcrawl::fit::{self, Calibration, FitResult};
use gelcrawl::format;
use gelcrawl::report::printable;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Args)]
pub(super) struct FitArgs {
    /// The calibration file: parameters with bounds and start values, a base scenario, and the
    /// observations (see docs/fit.md and scenarios/paper-calibration.fit.toml).
    file: PathBuf,
    /// Override a value of every run after the file's [set], e.g. --set friction.stick=exact.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
    /// Print one JSON document (SI units) on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// Write the fitted scenario (the base with [set] and the estimates, fully resolved) here.
    #[arg(long, short = 'o', value_name = "FITTED.toml")]
    output: Option<PathBuf>,
    /// Draw the observations against the fitted model (SVG, PNG, CSV) into this directory.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Also compare the forward-difference Jacobian with central differences at the estimate.
    #[arg(long)]
    check_gradient: bool,
    /// Worker threads (default: all cores).
    #[arg(long, short = 'j', value_name = "N")]
    jobs: Option<usize>,
    #[command(flatten)]
    time: TimeLimit,
}

pub(super) fn fit(args: &FitArgs) -> Result<(), Failure> {
    let cal = Calibration::from_file(&args.file, &args.overrides).map_err(Failure::from)?;
    // every file read: the calibration, its base scenario and its trajectories
    let mut inputs = vec![("the calibration file", args.file.as_path())];
    if let Some(b) = &cal.base.path {
        inputs.push(("the base scenario", b.as_path()));
    }
    inputs.extend(
        cal.trajectory_files
            .iter()
            .map(|p| ("the trajectory file", p.as_path())),
    );
    if let Some(out) = &args.output {
        gelcrawl::atomic::check_outputs(&[("the fitted scenario", out)], &inputs)?;
    }
    let input_paths: Vec<&std::path::Path> = inputs.iter().map(|(_, p)| *p).collect();
    let stopper = Stopper::new(args.time);
    let stop = || stopper.stop();
    let report_doc = gelcrawl::parallel::with_jobs(args.jobs, || {
        fit::fit_report(&cal, args.check_gradient, &stop)
    })
    .map_err(Failure::from)?
    .map_err(|e| stopper.failure_of(e))?;
    let result = &report_doc.fit;
    let theta: Vec<f64> = result.parameters.iter().map(|p| p.estimate).collect();
    if let Some(out) = &args.output {
        let s = cal.scenario_at(&theta).map_err(Failure::from)?;
        let text = format!(
            "# fitted by `gelcrawl fit {}` ({}): {}\n{}",
            args.file.display(),
            result.stop.describe(),
            fit::describe(&cal, &theta),
            gelcrawl::scenario::to_resolved_toml(&s)
        );
        gelcrawl::atomic::write_file(out, text.as_bytes())?;
    }
    if let Some(dir) = &args.plot {
        let figs = gelcrawl::plot::fit::figures(result).map_err(super::failure)?;
        let mut inputs = input_paths.clone();
        if let Some(out) = &args.output {
            // the fitted scenario just written
            inputs.push(out.as_path());
        }
        let written = gelcrawl::plot::write_all(dir, "", &figs, &inputs).map_err(super::failure)?;
        for p in written {
            warn!("wrote {}", p.display());
        }
    }
    let summary = report_doc.gradient_check.as_ref();
    emit_json_or(args.json, &report_doc, || {
        let mut t = report(result);
        if let Some(c) = summary {
            t += "\ngradient check at the estimate: forward against central differences\n";
            for (j, p) in result.parameters.iter().enumerate() {
                let _ = writeln!(
                    t,
                    "  {:<28} max |forward - central| / max |central| = {}",
                    p.key,
                    c.relative_difference[j].map_or_else(
                        || "- (the parameter changes no residual)".to_string(),
                        |d| format!("{d:.2e}")
                    )
                );
            }
            let _ = writeln!(
                t,
                "  runs: forward {}, central {} (each including the point itself)",
                c.forward_calls, c.central_calls
            );
        }
        t
    })?;
    // the table ends with its WARNING lines; with --json they go to stderr as well, once
    if args.json {
        for w in &result.warnings {
            warn!("warning: {w}");
        }
    }
    Ok(())
}

/// A value in report units: steps in cm, speeds in cm/min.
fn shown(kind: &str, v: f64) -> String {
    match kind {
        "speed" => format!("{:.5} cm/min", v * 6000.0),
        _ => format!("{:.5} cm", v * 100.0),
    }
}

fn report(r: &FitResult) -> String {
    let mut o = String::new();
    let n: usize = r.observations.iter().map(|x| x.observed.len()).sum();
    let _ = writeln!(
        o,
        "fit {}: {} parameter(s), {} observation(s), {} residual(s)",
        printable(&r.name),
        r.parameters.len(),
        r.observations.len(),
        n
    );
    let _ = writeln!(
        o,
        "\n{:<28} {:>12} {:>14} {:>12} {:>24}  unit (SI)",
        "parameter", "start", "estimate", "std error", "bounds"
    );
    for p in &r.parameters {
        let _ = writeln!(
            o,
            "{:<28} {:>12} {:>14.8} {:>12} {:>24}  {}{}",
            p.key,
            format::shortest(p.start),
            p.estimate,
            p.standard_error
                .map(|s| format!("{s:.3e}"))
                .unwrap_or_else(|| "-".into()),
            format!(
                "[{}, {}]",
                format::shortest(p.lower),
                format::shortest(p.upper)
            ),
            if p.unit.is_empty() { "-" } else { &p.unit },
            if p.at_bound { "  (at a bound)" } else { "" }
        );
    }
    if let Some(c) = &r.correlation
        && c.len() > 1
    {
        let _ = writeln!(o, "\ncorrelation matrix");
        for (a, row) in c.iter().enumerate() {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:+.4}")).collect();
            let _ = writeln!(o, "  {:<28} {}", r.parameters[a].key, cells.join("  "));
        }
    }
    let _ = writeln!(
        o,
        "\n{:<36} {:>10} {:>16} {:>16} {:>16} {:>10}",
        "observation", "kind", "observed", "sigma", "model", "(m-o)/σ"
    );
    for ob in &r.observations {
        if ob.kind == "trajectory" {
            let k = ob.normalised_residual.len();
            let rms = (ob.normalised_residual.iter().map(|x| x * x).sum::<f64>() / k as f64).sqrt();
            let worst = ob
                .normalised_residual
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()));
            let _ = writeln!(
                o,
                "{:<36} {:>10} {:>16} {:>16} {:>16} {:>10}",
                printable(&ob.name),
                "trajectory",
                format!("{k} points"),
                "",
                format!("rms {rms:.3}"),
                format!("max {worst:.2}")
            );
        } else {
            let _ = writeln!(
                o,
                "{:<36} {:>10} {:>16} {:>16} {:>16} {:>+10.3}",
                printable(&ob.name),
                ob.kind,
                shown(&ob.kind, ob.observed[0]),
                shown(&ob.kind, ob.sigma[0]),
                shown(&ob.kind, ob.model[0]),
                ob.normalised_residual[0]
            );
        }
    }
    let _ = writeln!(
        o,
        "\nchi-square {:.4} for {} degrees of freedom; condition number {}",
        r.chi_square,
        r.degrees_of_freedom,
        if r.condition_number.is_finite() {
            format!("{:.3e}", r.condition_number)
        } else {
            "infinite".into()
        }
    );
    let _ = writeln!(
        o,
        "{} after {} iteration(s); {} simulator runs ({} per Jacobian, {} differences, step {:e}); {:.1} s",
        r.stop.describe(),
        r.iterations,
        r.simulator_calls,
        r.calls_per_jacobian,
        r.differences.name(),
        r.fd_step,
        r.wall_time_s
    );
    for w in &r.warnings {
        let _ = writeln!(o, "WARNING: {w}");
    }
    o
}
