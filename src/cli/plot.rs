//! `gelcrawl plot`: figures of a run, of strain profiles or of a sweep. The library renders
//! them ([`gelcrawl::plot`]); this writes them and lists the files on stderr.

use super::{Failure, failure};
use clap::{Args, Subcommand};
use gelcrawl::plot::{self, HeatmapOptions, ProfilesOptions, RunPlotOptions};
use std::path::{Path, PathBuf};

/// Arguments of `gelcrawl plot`.
#[derive(Args, Debug, Clone)]
pub(super) struct PlotArgs {
    #[command(subcommand)]
    pub kind: PlotKind,
}

/// The figure kinds.
#[derive(Subcommand, Debug, Clone)]
pub(super) enum PlotKind {
    /// Trajectory and anchor points of one run (simulated, or read from a recording).
    ///
    /// Simulates the scenario (or reads a recording with --mcap) and draws its trajectory
    /// (centre, front and back [cm] against time [min], cf. the paper's fig. 3a) and its anchor
    /// points (alpha = 1 - 2 X_AP/L0 against time, with the quasi-static predictions). Writes
    /// trajectory.{svg,png,csv} and anchor-point.{svg,png,csv}.
    Run(RunPlotArgs),
    /// Strain along the particle at the end of the last swelling phase, one curve per grid point.
    ///
    /// eps(X) against X/L0 for every point of the --axis grid (cf. the paper's fig. 5a), the
    /// points simulated in parallel. Writes profiles.{svg,png,csv} and profiles-anchor.csv.
    Profiles(ProfilesArgs),
    /// Step per cycle against confinement from a sweep CSV, with the optimal confinement.
    ///
    /// One colour per ratchet s/w: dynamic (line and markers), quasi-static (dashed), closed
    /// form (dotted), the paper's measurements (black symbols) and, in green, the optimal
    /// confinement of each s/w per model (cf. the paper's fig. 8b). Writes
    /// steps.{svg,png,csv}, steps-optimum.csv and steps-measured.csv.
    Steps(StepsArgs),
    /// A colour map of a sweep column (default: speed [cm/min]) over two others.
    ///
    /// Cells without a value (empty, failed point) are grey. Writes heatmap.{svg,png,csv}.
    Heatmap(HeatmapArgs),
}

/// Where and how the figures are written (every kind takes these).
#[derive(Args, Debug, Clone)]
pub(super) struct OutputArgs {
    /// Directory for the figures and their CSV data (created if needed).
    #[arg(long, short = 'o', value_name = "DIR", default_value = ".")]
    pub output: PathBuf,
    /// Put PREFIX before every file name (e.g. --prefix sw0.3- writes sw0.3-trajectory.svg).
    #[arg(long, value_name = "PREFIX")]
    pub prefix: Option<String>,
    /// Do not list the files written on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Arguments of `gelcrawl plot run`.
#[derive(Args, Debug, Clone)]
pub(super) struct RunPlotArgs {
    /// Scenario TOML file (default: the embedded paper experiment c = 0.67, s/w = 0.5). The
    /// state is sampled every output.sample_interval (5 s by default; e.g.
    /// --set output.sample_interval=1s for a finer curve).
    #[arg(conflicts_with = "mcap")]
    pub file: Option<PathBuf>,
    /// Override a scenario value, e.g. --set friction.s_over_w=0.3. Repeatable; same syntax as
    /// `run --set`.
    #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "mcap")]
    pub overrides: Vec<String>,
    /// Plot a recording written by `gelcrawl run -o FILE.mcap` instead of simulating.
    #[arg(long, value_name = "FILE.mcap")]
    pub mcap: Option<PathBuf>,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// Arguments of `gelcrawl plot profiles`.
#[derive(Args, Debug, Clone)]
pub(super) struct ProfilesArgs {
    /// Scenario TOML file (default: the embedded paper experiment c = 0.67, s/w = 0.5).
    pub file: Option<PathBuf>,
    /// One curve per value: KEY=VALUES with a comma list (friction.s_over_w=0,0.3,0.5) or a
    /// range START:STOP:COUNT, as `compare --axis`. Repeat for every combination.
    #[arg(long = "axis", value_name = "KEY=VALUES")]
    pub axes: Vec<String>,
    /// Override a scenario value for every curve, e.g. --set numerics.elements=50.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Plot eps/eps_S (eps_S: strain of the confined particle without friction), as the
    /// paper's fig. 5a does, instead of eps.
    #[arg(long)]
    pub normalized: bool,
    /// Number of worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// Arguments of `gelcrawl plot steps`.
#[derive(Args, Debug, Clone)]
pub(super) struct StepsArgs {
    /// The CSV written by `gelcrawl sweep` (needs the columns confinement, s_over_w,
    /// steady_step_m, quasistatic_step_m, closed_form_step_m; failed points and empty cells are
    /// left out).
    pub file: PathBuf,
    /// Keep only the rows whose COLUMN has this text (e.g. --where "schedule.t_cold=2 min"):
    /// a sweep with an axis besides confinement and s/w is refused without it. Repeatable.
    #[arg(long = "where", value_name = "COLUMN=VALUE")]
    pub filters: Vec<String>,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// Arguments of `gelcrawl plot heatmap`.
#[derive(Args, Debug, Clone)]
pub(super) struct HeatmapArgs {
    /// The CSV written by `gelcrawl sweep`.
    pub file: PathBuf,
    /// Column along x: a sweep axis (its scenario key, e.g. geometry.confinement) or any
    /// numeric column (e.g. confinement).
    #[arg(long, value_name = "COLUMN")]
    pub x: String,
    /// Column along y (e.g. friction.s_over_w).
    #[arg(long, value_name = "COLUMN")]
    pub y: String,
    /// Column coloured (SI lengths shown in cm, speeds in cm/min; true/false as 1/0).
    #[arg(long, value_name = "COLUMN", default_value = "speed_m_per_s")]
    pub value: String,
    /// Keep only the rows whose COLUMN has this text (e.g. --where "schedule.t_cold=2 min"),
    /// to pick one slice of a grid of more than two axes. Repeatable.
    #[arg(long = "where", value_name = "COLUMN=VALUE")]
    pub filters: Vec<String>,
    /// Mark the cell of the largest value (with its value and place in the legend).
    #[arg(long)]
    pub mark_max: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

/// Renders every figure of the kind, then writes them all into the output directory (listed
/// on stderr unless --quiet); warnings of left-out grid points come first.
pub(super) fn plot(args: &PlotArgs) -> Result<(), Failure> {
    // what the figures are read from: no file written may be one of them
    let mut inputs: Vec<PathBuf> = Vec::new();
    let (out, figures) = match &args.kind {
        PlotKind::Run(a) => {
            inputs.extend(a.file.iter().chain(&a.mcap).cloned());
            let options = RunPlotOptions {
                file: a.file.clone(),
                overrides: a.overrides.clone(),
                mcap: a.mcap.clone(),
            };
            (&a.out, plot::run::figures(&options).map_err(failure)?)
        }
        PlotKind::Profiles(a) => {
            inputs.extend(a.file.iter().cloned());
            let options = ProfilesOptions {
                file: a.file.clone(),
                axes: a.axes.clone(),
                overrides: a.overrides.clone(),
                normalized: a.normalized,
                jobs: a.jobs,
            };
            let (figures, warnings) = plot::profiles::figures(&options).map_err(failure)?;
            for w in warnings {
                warn!("warning: {w}");
            }
            (&a.out, figures)
        }
        PlotKind::Steps(a) => {
            inputs.push(a.file.clone());
            (
                &a.out,
                plot::steps::figures(&a.file, &a.filters).map_err(failure)?,
            )
        }
        PlotKind::Heatmap(a) => {
            inputs.push(a.file.clone());
            let options = HeatmapOptions {
                file: a.file.clone(),
                x: a.x.clone(),
                y: a.y.clone(),
                value: a.value.clone(),
                filters: a.filters.clone(),
                mark_max: a.mark_max,
            };
            (&a.out, plot::heatmap::figures(&options).map_err(failure)?)
        }
    };
    let prefix = out.prefix.as_deref().unwrap_or("");
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let written = plot::write_all(&out.output, prefix, &figures, &inputs).map_err(failure)?;
    if !out.quiet {
        for p in &written {
            warn!("wrote {}", p.display());
        }
    }
    Ok(())
}
