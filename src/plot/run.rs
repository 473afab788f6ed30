//! `gelcrawl plot run`: the trajectory (centre, front, back against time; the paper's fig. 3a)
//! and the anchor points (alpha against time) of one run, simulated or read from a recording.

use super::output::CsvTable;
use super::render;
use super::render::{Drawn, Figure, Rendered};
use super::theme::{BAND_ALPHA, COLD_BAND, Dash, INK, Look, Marker, Scale, palette};
use crate::error::{Result, bail};
use crate::format::cell;
use crate::observe::least_squares_slope;
#[cfg(feature = "record")]
use crate::observe::{AnchorPoint, phase_anchor};
use crate::physics::Physics;
use crate::quasistatic::{QuasiStatic, Swelling, closed_form};
// reading a recording (`plot run --mcap`) needs the `record` feature
#[cfg(feature = "record")]
use crate::record::{
    inspect::inspect_recording, messages::RecordKind, read::read_file_visiting,
    schemas::TOPIC_STATE,
};
use crate::scenario::{self, FrictionLaw, Scenario};
use crate::schedule::Phase;
use crate::simulate::{self, RunResult, StepEvent, StepObserver};
use crate::trajectory::{SampleSink, Trajectory as Samples};
use plotters::coord::Shift;
use plotters::prelude::*;
#[cfg(feature = "record")]
use std::path::Path;
use std::path::PathBuf;

/// What `plot run` draws: a recording, or the scenario file (None: the embedded default) with
/// overrides, simulated.
#[derive(Debug, Clone, Default)]
pub struct RunPlotOptions {
    pub file: Option<PathBuf>,
    pub overrides: Vec<String>,
    /// Plot this recording (written by `gelcrawl run -o`) instead of simulating.
    pub mcap: Option<PathBuf>,
}

/// The state at one instant, as plotted.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub t_s: f64,
    pub centre_m: f64,
    pub front_m: f64,
    pub back_m: f64,
    pub phase: Phase,
    /// alpha of the extension anchor point while swelling (None when shrinking, or when no
    /// anchor point exists, e.g. the whole particle sticks).
    pub alpha_swell_ap: Option<f64>,
    /// alpha of the contraction anchor point while shrinking.
    pub alpha_deswell_ap: Option<f64>,
    /// The cycle (1-based) that ends here: then the positions are the exact cycle-end state.
    pub cycle_end: Option<usize>,
}

/// A run as plotted: fixed-interval samples merged with the exact cycle-end states.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSeries {
    pub name: String,
    /// c, s/w and the step, for the subtitle.
    pub description: String,
    pub samples: Vec<Sample>,
    /// Swelling anchor point of the closed form (3.6) and of the numerical quasi-static model.
    pub alpha_closed_form: Option<f64>,
    pub alpha_quasistatic: Option<f64>,
}

impl Sample {
    fn new(t_s: f64, positions: (f64, f64, f64), phase: Phase, ap: Option<f64>) -> Sample {
        Sample {
            t_s,
            centre_m: positions.0,
            front_m: positions.1,
            back_m: positions.2,
            phase,
            alpha_swell_ap: ap.filter(|_| phase == Phase::Swell),
            alpha_deswell_ap: ap.filter(|_| phase == Phase::Deswell),
            cycle_end: None,
        }
    }

    /// Sample k of a trajectory.
    fn of(tr: &Samples, k: usize) -> Sample {
        Sample::new(
            tr.time_s[k],
            (tr.centre_m[k], tr.front_m[k], tr.back_m[k]),
            tr.phase[k],
            tr.phase_anchor[k].map(|a| a.alpha),
        )
    }
}

/// Puts the exact cycle-end states among the samples: a sample at the same instant takes the
/// cycle end's positions (and keeps its anchor points), otherwise the cycle end is inserted.
fn merge(mut samples: Vec<Sample>, ends: Vec<Sample>) -> Vec<Sample> {
    for e in ends {
        let tol = 1e-9 * e.t_s.abs().max(1.0);
        match samples.iter_mut().find(|s| (s.t_s - e.t_s).abs() <= tol) {
            Some(s) => {
                s.centre_m = e.centre_m;
                s.front_m = e.front_m;
                s.back_m = e.back_m;
                s.cycle_end = e.cycle_end;
            }
            None => samples.push(e),
        }
    }
    samples.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    samples
}

/// Collects the samples and the cycle ends (the exact state of the step that ends each) of a
/// simulation, both as trajectories of positions and anchor points.
struct Collector {
    interval: f64,
    samples: Samples,
    ends: Samples,
}

impl StepObserver for Collector {
    fn step(&mut self, e: &StepEvent) -> crate::Result<()> {
        if e.finished_cycle.is_some() {
            self.ends.push(&e.as_sample())?;
        }
        Ok(())
    }
    fn sample_interval(&self) -> Option<f64> {
        Some(self.interval)
    }
    fn sample(&mut self, s: &crate::trajectory::Sample) -> crate::Result<()> {
        // a sample at a cycle end comes labelled as the ending cycle's (crate::trajectory)
        self.samples.push(s)
    }
}

impl Collector {
    /// The plotted samples: the fixed-interval ones merged with the cycle ends.
    fn series(&self) -> Vec<Sample> {
        let samples = (0..self.samples.len())
            .map(|k| Sample::of(&self.samples, k))
            .collect();
        let ends = (0..self.ends.len())
            .map(|k| Sample {
                // the step ending a cycle has that cycle as its last finished one
                cycle_end: Some(self.ends.cycles_finished[k]),
                ..Sample::of(&self.ends, k)
            })
            .collect();
        merge(samples, ends)
    }
}

/// "c = 0.667, s/w = 0.5" of a scenario.
fn design(s: &Scenario) -> String {
    let c = s.geometry.confinement_ratio();
    match s.friction.law {
        FrictionLaw::Ratchet { s_over_w, .. } => format!("c = {c:.3}, s/w = {s_over_w}"),
        FrictionLaw::Explicit {
            mu_plus, mu_minus, ..
        } => format!("c = {c:.3}, μ+ = {mu_plus}, μ− = {mu_minus}"),
    }
}

/// The swelling anchor point predicted by the closed form (3.6) and the quasi-static model.
fn predicted_alpha(physics: &Physics) -> (Option<f64>, Option<f64>) {
    let sw = Swelling::from_physics(physics);
    let cf = closed_form(&sw).alpha;
    let qs = QuasiStatic::solve(&sw).ok().and_then(|q| q.alpha);
    (cf.is_finite().then_some(cf), qs.filter(|a| a.is_finite()))
}

/// The steady step (LSQ of the centre over cycles 2..n, as `gelcrawl run` reports it) and the
/// speed, from the plotted samples.
fn step_summary(samples: &[Sample]) -> String {
    let ends: Vec<&Sample> = samples.iter().filter(|s| s.cycle_end.is_some()).collect();
    let Some(first) = samples.first() else {
        return String::new();
    };
    let centres: Vec<f64> = std::iter::once(first.centre_m)
        .chain(ends.iter().map(|s| s.centre_m))
        .collect();
    let steady = if centres.len() >= 3 {
        least_squares_slope(&centres[1..])
    } else {
        least_squares_slope(&centres)
    };
    match (steady, ends.last()) {
        (Some(step), Some(last)) => {
            let period_min = (last.t_s - first.t_s) / 60.0 / ends.len() as f64;
            format!(
                "steady step {:.4} cm/cycle, speed {:.4} cm/min",
                step * 100.0,
                step * 100.0 / period_min
            )
        }
        _ => "no finished cycle".into(),
    }
}

fn describe(s: Option<&Scenario>, samples: &[Sample]) -> String {
    let summary = step_summary(samples);
    match s {
        Some(s) => format!(
            "{}: {}; {}",
            crate::report::printable(&s.name),
            design(s),
            summary
        ),
        None => summary,
    }
}

/// Simulates `s`, sampling every `output.sample_interval`.
pub fn simulate(s: &Scenario) -> Result<(RunSeries, RunResult)> {
    let mut c = Collector {
        interval: s.output.sample_interval,
        samples: Samples::new(false),
        ends: Samples::new(false),
    };
    // the physics resolved once, for the run and the predicted anchor points
    let physics = Physics::new(s);
    let r = simulate::run_physics(&physics, &mut c, &|| false).map_err(crate::Error::from)?;
    let samples = c.series();
    let (cf, qs) = predicted_alpha(&physics);
    Ok((
        RunSeries {
            name: s.name.clone(),
            description: describe(Some(s), &samples),
            samples,
            alpha_closed_form: cf,
            alpha_quasistatic: qs,
        },
        r,
    ))
}

/// Reads the trajectory of a recording written by `gelcrawl run -o`.
#[cfg(feature = "record")]
pub fn from_mcap(path: &Path) -> Result<RunSeries> {
    // the velocities of the sample at each instant locate the phase's anchor point: only they
    // are kept of each profile, as the file streams by (not the profiles themselves)
    let mut profiles: std::collections::HashMap<u64, (f64, Vec<f64>)> = Default::default();
    let rec = read_file_visiting(path, &mut |p| {
        let m = p.message;
        if let [a, b, ..] = m.X_m.as_slice() {
            profiles.insert(m.t_s.to_bits(), (b - a, m.velocity_m_s));
        }
        Ok(())
    })?;
    let info = inspect_recording(&rec).map_err(|e| e.context(path.display()))?;
    let (mut samples, mut ends) = (Vec::new(), Vec::new());
    for st in rec.states.iter().map(|s| &s.message) {
        let phase: Phase = st.phase.into();
        let aps: Vec<AnchorPoint> = st.anchor_points.iter().map(Into::into).collect();
        let ap = match profiles.get(&st.t_s.to_bits()) {
            Some((dx, v)) if v.len() >= 2 => phase_anchor(&aps, v, *dx, phase),
            _ => aps.iter().find(|a| a.extending == (phase == Phase::Swell)),
        };
        let mut s = Sample::new(
            st.t_s,
            (st.centre_m, st.front_m, st.back_m),
            phase,
            ap.map(|a| a.alpha),
        );
        match st.record {
            RecordKind::Sample => samples.push(s),
            RecordKind::CycleEnd => {
                s.cycle_end = st.finished_cycle.map(|c| c as usize);
                ends.push(s);
            }
        }
    }
    if samples.is_empty() && ends.is_empty() {
        bail!(
            "{}: the recording has no {TOPIC_STATE} messages",
            path.display()
        );
    }
    let samples = merge(samples, ends);
    // the resolved scenario stored in the file gives the predictions
    let s = info.metadata.get("resolved_scenario").and_then(|text| {
        let name = info
            .metadata
            .get("scenario_name")
            .cloned()
            .unwrap_or_default();
        scenario::load_scenario(text, &name, &[]).ok()
    });
    let (cf, qs) = s
        .as_ref()
        .map(|s| predicted_alpha(&Physics::new(s)))
        .unwrap_or((None, None));
    Ok(RunSeries {
        name: s
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_else(|| path.display().to_string()),
        description: describe(s.as_ref(), &samples),
        samples,
        alpha_closed_form: cf,
        alpha_quasistatic: qs,
    })
}

fn cm(x: f64) -> Option<f64> {
    Some(x * 100.0)
}

/// trajectory.csv: t \[min\], centre, front, back \[cm\], phase, the cycle ending there.
pub fn trajectory_table(r: &RunSeries) -> CsvTable {
    let mut t = CsvTable::new([
        "t_min",
        "centre_cm",
        "front_cm",
        "back_cm",
        "phase",
        "cycle_end",
    ]);
    for s in &r.samples {
        t.push(vec![
            cell(Some(s.t_s / 60.0)),
            cell(cm(s.centre_m)),
            cell(cm(s.front_m)),
            cell(cm(s.back_m)),
            s.phase.key().to_string(),
            s.cycle_end.map(|c| c.to_string()).unwrap_or_default(),
        ]);
    }
    t
}

/// anchor-point.csv: t \[min\], phase, the swelling and shrinking anchor points, the predictions.
pub fn anchor_table(r: &RunSeries) -> CsvTable {
    let mut t = CsvTable::new([
        "t_min",
        "phase",
        "alpha_swelling_ap",
        "alpha_deswelling_ap",
        "alpha_closed_form",
        "alpha_quasistatic",
    ]);
    for s in &r.samples {
        t.push(vec![
            cell(Some(s.t_s / 60.0)),
            s.phase.key().to_string(),
            cell(s.alpha_swell_ap),
            cell(s.alpha_deswell_ap),
            cell(r.alpha_closed_form),
            cell(r.alpha_quasistatic),
        ]);
    }
    t
}

/// The cold (swelling) intervals [min] of the samples.
fn cold_bands(samples: &[Sample]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    for s in samples {
        let t = s.t_s / 60.0;
        match (s.phase, start) {
            (Phase::Swell, None) => start = Some(t),
            (Phase::Deswell, Some(a)) => {
                out.push((a, t));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(a), Some(last)) = (start, samples.last()) {
        out.push((a, last.t_s / 60.0));
    }
    out
}

fn time_range(r: &RunSeries) -> std::ops::Range<f64> {
    // a little room after the end, so that the last cycle-end marker is whole
    let end = r.samples.last().map(|s| s.t_s / 60.0).unwrap_or(1.0);
    0.0..end.max(1e-6) * 1.015
}

struct Trajectory<'a>(&'a RunSeries);

impl Figure for Trajectory<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, k: Scale) -> Result<()> {
        let r = self.0;
        let front = Look::line("front x_N", palette(1), Dash::Solid).width(2.0);
        let centre = Look::line("centre (x₀ + x_N)/2", INK, Dash::Solid).width(3.0);
        let back = Look::line("back x₀", palette(0), Dash::Solid).width(2.0);
        let ends = Look::markers("centre at cycle ends", INK, Marker::Circle).marker_size(5.0);
        let cold = Look::patch("cold (swelling) phase", COLD_BAND).alpha(BAND_ALPHA);
        let area = render::frame(
            root,
            k,
            "Crawler trajectory",
            &r.description,
            &[
                front.clone(),
                centre.clone(),
                back.clone(),
                ends.clone(),
                cold,
            ],
        )?;
        let y = render::span(
            r.samples
                .iter()
                .flat_map(|s| [s.back_m * 100.0, s.front_m * 100.0]),
            0.04,
        )
        .unwrap_or(0.0..1.0);
        let mut chart = render::chart(
            &area,
            k,
            time_range(r),
            y,
            "time t [min]",
            "position along the channel [cm]",
        )?;
        render::bands(&mut chart, &cold_bands(&r.samples), COLD_BAND)?;
        let line = |f: fn(&Sample) -> f64| -> Vec<(f64, f64)> {
            r.samples
                .iter()
                .map(|s| (s.t_s / 60.0, f(s) * 100.0))
                .collect()
        };
        render::series(&mut chart, k, &front, &line(|s| s.front_m))?;
        render::series(&mut chart, k, &back, &line(|s| s.back_m))?;
        render::series(&mut chart, k, &centre, &line(|s| s.centre_m))?;
        let end_points: Vec<(f64, f64)> = r
            .samples
            .iter()
            .filter(|s| s.cycle_end.is_some())
            .map(|s| (s.t_s / 60.0, s.centre_m * 100.0))
            .collect();
        render::series(&mut chart, k, &ends, &end_points)?;
        chart.plotting_area().present().drawn()
    }
}

struct Anchor<'a>(&'a RunSeries);

impl Figure for Anchor<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, k: Scale) -> Result<()> {
        let r = self.0;
        let swell = Look::line("extension AP (swelling)", palette(0), Dash::Solid).width(2.0);
        let deswell = Look::line("contraction AP (shrinking)", palette(1), Dash::Solid).width(2.0);
        let cf = Look::line("closed form (3.6), swelling", INK, Dash::Dotted);
        let qs = Look::line("quasi-static, swelling", palette(5), Dash::Dashed);
        let cold = Look::patch("cold (swelling) phase", COLD_BAND).alpha(BAND_ALPHA);
        let mut legend = vec![swell.clone(), deswell.clone()];
        if r.alpha_closed_form.is_some() {
            legend.push(cf.clone());
        }
        if r.alpha_quasistatic.is_some() {
            legend.push(qs.clone());
        }
        legend.push(cold);
        let area = render::frame(
            root,
            k,
            "Anchor point α = 1 − 2 X_AP/L₀ (+1 at the back, −1 at the front)",
            &r.description,
            &legend,
        )?;
        let x = time_range(r);
        let mut chart = render::chart(
            &area,
            k,
            x.clone(),
            -1.05..1.05,
            "time t [min]",
            "anchor point α",
        )?;
        render::bands(&mut chart, &cold_bands(&r.samples), COLD_BAND)?;
        for (look, f) in [
            (
                &swell,
                (|s: &Sample| s.alpha_swell_ap) as fn(&Sample) -> Option<f64>,
            ),
            (&deswell, |s: &Sample| s.alpha_deswell_ap),
        ] {
            for run in render::runs(r.samples.iter().map(|s| (s.t_s / 60.0, f(s)))) {
                render::series(&mut chart, k, look, &run)?;
            }
        }
        for (look, a) in [(&cf, r.alpha_closed_form), (&qs, r.alpha_quasistatic)] {
            if let Some(a) = a {
                render::series(&mut chart, k, look, &[(x.start, a), (x.end, a)])?;
            }
        }
        chart.plotting_area().present().drawn()
    }
}

/// Renders the two figures of a run.
pub fn render(r: &RunSeries) -> Result<Vec<Rendered>> {
    Ok(vec![
        render::render(
            &Trajectory(r),
            "trajectory",
            vec![(String::new(), trajectory_table(r))],
        )?,
        render::render(
            &Anchor(r),
            "anchor-point",
            vec![(String::new(), anchor_table(r))],
        )?,
    ])
}

pub fn figures(a: &RunPlotOptions) -> Result<Vec<Rendered>> {
    let series = match &a.mcap {
        #[cfg(feature = "record")]
        Some(path) => from_mcap(path)?,
        #[cfg(not(feature = "record"))]
        Some(path) => bail!(
            "{}: reading a recording (plot run --mcap) needs gelcrawl's `record` feature",
            path.display()
        ),
        None => {
            let loaded = scenario::load(a.file.as_deref(), &a.overrides)?;
            simulate(&loaded.scenario)?.0
        }
    };
    render(&series)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(t: f64, centre: f64, phase: Phase) -> Sample {
        Sample::new(t, (centre, centre + 1.0, centre - 1.0), phase, Some(0.5))
    }

    #[test]
    fn cycle_ends_replace_the_sample_at_their_instant() {
        let samples = vec![at(0.0, 0.0, Phase::Swell), at(5.0, 1.0, Phase::Deswell)];
        let mut e1 = at(5.0 + 1e-12, 1.5, Phase::Deswell);
        e1.alpha_deswell_ap = None;
        e1.cycle_end = Some(1);
        let mut e2 = at(7.0, 2.0, Phase::Deswell);
        e2.cycle_end = Some(2);
        let m = merge(samples, vec![e1, e2]);
        assert_eq!(m.len(), 3);
        assert_eq!(m[1].centre_m, 1.5);
        assert_eq!(m[1].cycle_end, Some(1));
        // the sample's anchor point is kept
        assert_eq!(m[1].alpha_deswell_ap, Some(0.5));
        assert_eq!(m[2].t_s, 7.0);
    }

    #[test]
    fn cold_bands_follow_the_phase() {
        let s = [
            at(0.0, 0.0, Phase::Swell),
            at(60.0, 0.0, Phase::Swell),
            at(120.0, 0.0, Phase::Deswell),
            at(180.0, 0.0, Phase::Swell),
        ];
        assert_eq!(cold_bands(&s), vec![(0.0, 2.0), (3.0, 3.0)]);
    }
}
