//! `gelcrawl compare`: the dynamic simulation side by side with the paper's quasi-static theory
//! (numerical profile and closed form, [`crate::quasistatic`]) and the paper's measurements,
//! for one scenario or a grid of scenarios run in parallel.

pub mod optimum;
pub mod output;

use crate::error::Result;
use crate::grid::{self, Axis, Point, build_points_within, parse_axis_within};
use crate::parallel::{map, with_jobs};
use crate::physics::Physics;
use crate::quasistatic::{
    ClosedForm, QuasiStatic, Reading, Regime, Swelling, closed_form, critical_confinement,
    critical_friction_scale, critical_length, critical_s_over_w_of,
};
use crate::scenario::Scenario;
use crate::scenario::ScenarioSource;
use crate::simulate::{self, RunResult, SimError, StepEvent};
use optimum::{Optimum, StepModel, optimal_confinement_read_until};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// What `compare` evaluates (the CLI's `gelcrawl compare` flags without its output choices).
#[derive(Debug, Clone)]
pub struct CompareOptions {
    /// Scenario TOML file (None: the embedded default).
    pub file: Option<PathBuf>,
    /// Grid axes `KEY=VALUES` ([`grid::parse_axis`]); every combination is run, the last axis
    /// varying fastest. An axis of one of two exclusive keys replaces the other.
    pub axes: Vec<String>,
    /// Overrides `KEY=VALUE` applied at every grid point.
    pub overrides: Vec<String>,
    /// Also find the optimal confinement c* in [0.05, 1] for every ratchet s/w of the grid.
    pub optimum: bool,
    /// Skip the dynamic simulation: quasi-static theory only.
    pub no_dynamic: bool,
    /// Number of worker threads (None: all cores; at most 4 per core).
    pub jobs: Option<usize>,
    /// Refuse a grid of more than this many points (checked before anything is built).
    pub max_points: usize,
    /// The reading of the paper's equations the closed form and the quasi-static profile use
    /// (docs/model.md §9, "Two readings of the theory"); the design rules stay corrected.
    pub reading: Reading,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            file: None,
            axes: Vec::new(),
            overrides: Vec::new(),
            optimum: false,
            no_dynamic: false,
            jobs: None,
            max_points: crate::limits::MAX_GRID_POINTS,
            reading: Reading::Corrected,
        }
    }
}

/// One measured step of the paper \[m\] (section 2.2, fig. 3): 0.32 cm per cycle at c = 0.67
/// (R = 0.3 cm), s/w = 0.5; a zero mean step on symmetric ridges (s/w = 0), reported for the
/// four channels of fig. 3b. Entries are (c, s/w, step \[m\]).
pub const MEASURED: [(f64, f64, f64); 5] = [
    (2.0 / 3.0, 0.5, 0.0032),
    (0.25, 0.0, 0.0),
    (3.0 / 7.0, 0.0, 0.0),
    (2.0 / 3.0, 0.0, 0.0),
    (1.0, 0.0, 0.0),
];

/// The paper's particle (appendix C): dry radius R_d, dry length L_d, free-swollen radius R_0 \[m\].
pub const PAPER_DRY_RADIUS_M: f64 = 0.0028;
pub const PAPER_DRY_LENGTH_M: f64 = 0.008;
pub const PAPER_REFERENCE_RADIUS_M: f64 = 0.005;

/// Reference length L0 = L_d R_0 (1+c)^2 / R_d of the paper's particle at confinement c \[m\].
pub fn paper_reference_length_m(c: f64) -> f64 {
    PAPER_DRY_LENGTH_M * PAPER_REFERENCE_RADIUS_M * (1.0 + c).powi(2) / PAPER_DRY_RADIUS_M
}

/// The paper's measured step \[m\] at confinement `c` and ratchet `s_over_w`, if it measured one
/// there: c within 0.01 (the paper rounds c to two digits) and s/w within 0.005.
pub fn measured_at(c: f64, s_over_w: f64) -> Option<f64> {
    MEASURED
        .iter()
        .find(|(mc, ms, _)| (c - mc).abs() <= 0.01 && (s_over_w - ms).abs() <= 0.005)
        .map(|m| m.2)
}

/// The paper's measured step for this scenario, if it reproduces one of the measured
/// experiments: the paper's particle (R_d = 0.28 cm, L_d = 0.8 cm, R_0 = 0.5 cm) at a measured
/// (c, s/w) ([`measured_at`]).
pub fn measured_step(s: &Scenario) -> Option<f64> {
    let g = &s.geometry;
    let near = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-6;
    if !(near(g.dry_radius, PAPER_DRY_RADIUS_M)
        && near(g.dry_length, PAPER_DRY_LENGTH_M)
        && near(g.reference_radius, PAPER_REFERENCE_RADIUS_M))
    {
        return None;
    }
    let s_over_w = s.friction.law.s_over_w()?;
    measured_at(g.confinement_ratio(), s_over_w)
}

/// (a - b)/|b|, when b is at least a micron (otherwise a relative difference means nothing).
fn relative(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    let (a, b) = (a?, b?);
    (b.abs() >= 1e-6).then(|| (a - b) / b.abs())
}

/// One grid point compared across the models (SI units).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The axis values of this point.
    pub axes: BTreeMap<String, String>,
    pub scenario: String,
    pub confinement: f64,
    pub s_over_w: Option<f64>,
    pub mu_plus: f64,
    pub mu_minus: f64,
    pub reference_length_m: f64,
    pub eps_s: f64,
    /// Dynamic mean step over the steady cycles (2..n) and over all cycles \[m\].
    pub dynamic_step_m: Option<f64>,
    pub dynamic_step_all_cycles_m: Option<f64>,
    pub quasistatic_step_m: Option<f64>,
    pub closed_form_step_m: Option<f64>,
    pub measured_step_m: Option<f64>,
    /// (dynamic - reference)/|reference|.
    pub rel_diff_dynamic_vs_quasistatic: Option<f64>,
    pub rel_diff_dynamic_vs_closed_form: Option<f64>,
    pub rel_diff_dynamic_vs_measured: Option<f64>,
    /// Swelling anchor point alpha = 1 - 2 X_AP/L0: dynamic (last cycle), quasi-static, (3.6).
    pub dynamic_alpha: Option<f64>,
    pub quasistatic_alpha: Option<f64>,
    pub closed_form_alpha: Option<f64>,
    /// Strain at the swelling AP: dynamic (end of the last swelling phase), quasi-static, (3.11).
    pub dynamic_eps_ap: Option<f64>,
    pub quasistatic_eps_ap: Option<f64>,
    pub closed_form_eps_ap: Option<f64>,
    pub dynamic_locked: Option<bool>,
    pub quasistatic_locked: Option<bool>,
    pub quasistatic_regime: Option<Regime>,
    pub quasistatic_l_minus_m: Option<f64>,
    pub quasistatic_l_plus_m: Option<f64>,
    /// L0 - (l- + l+): positive = locked.
    pub locking_margin_m: Option<f64>,
    /// Quasi-static design rule: the longest dry particle that still crawls \[m\], the largest
    /// factor on both friction coefficients, the smallest ratchet s/w and the largest
    /// confinement c (searched up to 1) that still crawl.
    pub critical_dry_length_m: Option<f64>,
    pub critical_friction_scale: Option<f64>,
    pub critical_s_over_w: Option<f64>,
    pub critical_confinement: Option<f64>,
    pub dynamic_error: Option<String>,
    pub quasistatic_error: Option<String>,
    pub warnings: Vec<String>,
}

fn run_dynamic(physics: &Physics, stop: &dyn Fn() -> bool) -> Option<Result<RunResult, String>> {
    let mut obs = |_: &StepEvent| -> crate::Result<()> { Ok(()) };
    match simulate::run_physics(physics, &mut obs, stop) {
        Err(SimError::Interrupted { .. }) => None,
        r => Some(r.map_err(|e| e.to_string())),
    }
}

/// Evaluates the three models (and the measurement) at one grid point, the dynamic simulation
/// polling `stop` between steps: None when it stopped the point (or was raised before the
/// point started).
pub fn compare_point(point: &Point, dynamic: bool, stop: &dyn Fn() -> bool) -> Option<Row> {
    compare_point_read(point, dynamic, Reading::Corrected, stop)
}

/// [`compare_point`] with the closed form and the quasi-static profile under `reading`
/// (the design rules stay corrected: they are the project's model of locking).
pub fn compare_point_read(
    point: &Point,
    dynamic: bool,
    reading: Reading,
    stop: &dyn Fn() -> bool,
) -> Option<Row> {
    if stop() {
        return None;
    }
    let s = &point.scenario;
    // the point's physics, resolved once for every model below
    let physics = Physics::new(s);
    let sw = Swelling::from_physics(&physics);
    let read = sw.read_as(reading);
    let cf: ClosedForm = closed_form(&read);
    let qs = QuasiStatic::solve(&read);
    let dy = match dynamic {
        true => Some(run_dynamic(&physics, stop)?),
        false => None,
    };
    let dyn_ok = dy.as_ref().and_then(|r| r.as_ref().ok());
    let last = dyn_ok.and_then(|r| r.cycles.last());
    let qs_ok = qs.as_ref().ok();
    let measured = measured_step(s);
    let dynamic_step = dyn_ok.and_then(|r| r.mean_step_steady_m);
    let qs_step = qs_ok.and_then(|q| q.step_m);
    let closed_step = cf.step_m.is_finite().then_some(cf.step_m);
    let s_over_w = s.friction.law.s_over_w();
    let wall = &physics.wall;
    Some(Row {
        axes: point.labels.iter().cloned().collect(),
        scenario: s.name.clone(),
        confinement: cf.confinement,
        s_over_w,
        mu_plus: wall.mu_plus,
        mu_minus: wall.mu_minus,
        reference_length_m: cf.reference_length_m,
        eps_s: cf.eps_s,
        dynamic_step_m: dynamic_step,
        dynamic_step_all_cycles_m: dyn_ok.and_then(|r| r.mean_step_m),
        quasistatic_step_m: qs_step,
        closed_form_step_m: closed_step,
        measured_step_m: measured,
        rel_diff_dynamic_vs_quasistatic: relative(dynamic_step, qs_step),
        rel_diff_dynamic_vs_closed_form: relative(dynamic_step, closed_step),
        rel_diff_dynamic_vs_measured: relative(dynamic_step, measured),
        dynamic_alpha: last.and_then(|c| c.alpha_swell),
        quasistatic_alpha: qs_ok.and_then(|q| q.alpha),
        closed_form_alpha: cf.alpha.is_finite().then_some(cf.alpha),
        dynamic_eps_ap: last.and_then(|c| c.eps_ap),
        quasistatic_eps_ap: qs_ok.and_then(|q| q.eps_ap),
        closed_form_eps_ap: cf.eps_ap.is_finite().then_some(cf.eps_ap),
        dynamic_locked: dyn_ok.map(|r| r.locked),
        quasistatic_locked: qs_ok.map(|q| q.regime.is_locked()),
        quasistatic_regime: qs_ok.map(|q| q.regime),
        quasistatic_l_minus_m: qs_ok.and_then(|q| q.l_minus_m),
        quasistatic_l_plus_m: qs_ok.and_then(|q| q.l_plus_m),
        locking_margin_m: qs_ok.and_then(|q| q.locking_margin_m),
        critical_dry_length_m: critical_length(&sw).map(|l| l.dry_length_m),
        critical_friction_scale: critical_friction_scale(&sw),
        critical_s_over_w: critical_s_over_w_of(&sw, &s.friction.law),
        critical_confinement: critical_confinement(s, 1.0),
        dynamic_error: dy.and_then(|r| r.err()),
        quasistatic_error: qs.err().map(|e| e.to_string()),
        warnings: crate::derived::Derived::from_physics(&physics).warnings,
    })
}

/// The optimal confinements of one group of grid points that differ only in confinement.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupOptimum {
    /// The axis values shared by the group (every axis but the confinement).
    pub axes: BTreeMap<String, String>,
    pub s_over_w: Option<f64>,
    pub closed_form: Optimum,
    pub quasistatic: Optimum,
    pub dynamic: Option<Optimum>,
}

fn is_confinement_key(k: &str) -> bool {
    matches!(k, "geometry.confinement" | "geometry.channel_radius")
}

/// One representative point per group of points equal in everything but the confinement.
fn optimum_groups(points: &[Point]) -> Vec<&Point> {
    let mut seen: Vec<Vec<(String, String)>> = Vec::new();
    let mut reps = Vec::new();
    for p in points {
        let key: Vec<_> = p
            .labels
            .iter()
            .filter(|(k, _)| !is_confinement_key(k))
            .cloned()
            .collect();
        if !seen.contains(&key) {
            seen.push(key);
            reps.push(p);
        }
    }
    reps
}

fn group_optimum(
    p: &Point,
    dynamic: bool,
    reading: Reading,
    stop: &(dyn Fn() -> bool + Sync),
) -> GroupOptimum {
    let s = &p.scenario;
    let opt = |model| optimal_confinement_read_until(s, model, reading, stop);
    GroupOptimum {
        axes: p
            .labels
            .iter()
            .filter(|(k, _)| !is_confinement_key(k))
            .cloned()
            .collect(),
        s_over_w: s.friction.law.s_over_w(),
        closed_form: opt(StepModel::ClosedForm),
        quasistatic: opt(StepModel::QuasiStatic),
        dynamic: dynamic.then(|| opt(StepModel::Dynamic)),
    }
}

/// Everything `compare` computes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Name of the base scenario and the common overrides.
    pub scenario: String,
    pub overrides: Vec<String>,
    /// The grid axes in order (key, values).
    pub axes: Vec<(String, Vec<String>)>,
    pub points: Vec<Row>,
    pub optimum: Option<Vec<GroupOptimum>>,
    /// The reading of the theories (`compare --reading`); written only when not the default.
    #[serde(skip_serializing_if = "Reading::is_corrected")]
    pub reading: Reading,
}

/// Reads the scenario and the grid, then evaluates every point (and the optima) in parallel.
pub fn run_comparison(args: &CompareOptions) -> Result<Comparison> {
    run_comparison_until(args, &|| false)
}

/// A comparison stopped by its `stop` poll (Ctrl-C): `finished` holds the grid points that
/// completed, in grid order, and no optima.
#[derive(Debug, thiserror::Error)]
#[error("interrupted: {} of {points} grid points finished", finished.points.len())]
pub struct CompareInterrupted {
    pub finished: Box<Comparison>,
    pub points: usize,
}

/// [`run_comparison`] with `stop` polled between points and between the solver's steps (on
/// every worker thread); once it returns true the comparison ends with [`CompareInterrupted`].
pub fn run_comparison_until(
    args: &CompareOptions,
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Comparison> {
    let axes: Vec<Axis> = args
        .axes
        .iter()
        .map(|a| parse_axis_within(a, args.max_points))
        .collect::<Result<_>>()?;
    let source = ScenarioSource::read(args.file.as_deref())?;
    let points = build_points_within(&source, &args.overrides, &axes, args.max_points)?;
    let dynamic = !args.no_dynamic;
    let work = || {
        let rows: Vec<Option<Row>> = map(&points, |p| {
            compare_point_read(p, dynamic, args.reading, stop)
        });
        let optimum = args.optimum.then(|| {
            map(&optimum_groups(&points), |p| {
                group_optimum(p, dynamic, args.reading, stop)
            })
        });
        (rows, optimum)
    };
    let (rows, optimum) = with_jobs(args.jobs, work)?;
    let interrupted = stop() || rows.iter().any(Option::is_none);
    let cmp = Comparison {
        scenario: points
            .first()
            .map(|p| p.scenario.name.clone())
            .unwrap_or_default(),
        overrides: args.overrides.clone(),
        axes: axes.into_iter().map(|a| (a.key, a.values)).collect(),
        points: rows.into_iter().flatten().collect(),
        optimum,
        reading: args.reading,
    };
    if interrupted {
        return Err(CompareInterrupted {
            finished: Box::new(Comparison {
                optimum: None,
                ..cmp
            }),
            points: points.len(),
        }
        .into());
    }
    Ok(cmp)
}

/// The grid points whose dynamic simulation failed, described by their axis values (every row
/// is still in the comparison, the failures included); None when every point ran.
pub fn points_failed(cmp: &Comparison) -> Option<PointsFailed> {
    let failed: Vec<String> = cmp
        .points
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let e = r.dynamic_error.as_ref()?;
            let axes: Vec<(String, String)> = r.axes.clone().into_iter().collect();
            Some(format!("point {i} ({}): {e}", grid::describe(&axes)))
        })
        .collect();
    (!failed.is_empty()).then(|| PointsFailed::new(&failed, cmp.points.len()))
}

/// Some grid points failed (every row is written, the failures included): exit status 1.
#[derive(Debug, thiserror::Error)]
#[error("{failed} of {points} grid points failed: {list}")]
pub struct PointsFailed {
    pub failed: usize,
    pub points: usize,
    pub list: String,
}

impl PointsFailed {
    /// From one description per failed point (at most ten are listed).
    pub fn new(failed: &[String], points: usize) -> PointsFailed {
        let mut list: Vec<&str> = failed.iter().take(10).map(String::as_str).collect();
        let more = format!("… and {} more", failed.len().saturating_sub(10));
        if failed.len() > 10 {
            list.push(&more);
        }
        PointsFailed {
            failed: failed.len(),
            points,
            list: list.join("; "),
        }
    }
}
