//! The validation report (`gelcrawl validate`, docs/validation.md): the paper's checkable
//! claims (Vernerey & Shen 2017, §2.2, §3, §4 and the conclusion), each run on the model and
//! given a verdict by a stated rule (a tolerance or a trend test) on the model's numbers.
//!
//! One typed record in ([`ValidateOptions`]), one out ([`Report`]); the text format is
//! [`text`], the JSON is the record serialised. The dynamic model's value of each claim is
//! computed once per schedule mode of [`MODES`] (a name and a scenario transform); the
//! quasi-static theory, which has no schedule, is computed once. Nothing is tuned per claim:
//! every run is the scenario as given with only the claim's own design variables (confinement,
//! s/w, dry length) changed.

mod claims;
pub mod text;

use crate::compare::optimum::{Optimum, StepModel, optimal_confinement_read_until};
use crate::error::{Interruption, bail};
use crate::quasistatic::{ClosedForm, QuasiStatic, Reading, Swelling, closed_form};
use crate::scenario::{Scenario, Value};
use crate::simulate::{self, RunResult, StepEvent};
use serde::Serialize;
use std::path::PathBuf;

/// What `gelcrawl validate` runs.
#[derive(Debug, Clone, Default)]
pub struct ValidateOptions {
    /// Scenario file (None: the embedded default, the paper's c = 0.67, s/w = 0.5 experiment).
    pub file: Option<PathBuf>,
    /// `--set KEY=VALUE` overrides, applied before every claim's own design variables.
    pub overrides: Vec<String>,
    /// Worker threads (None: all cores).
    pub jobs: Option<usize>,
}

/// A schedule mode of the report: its name and how it turns the scenario as given into the
/// scenario the dynamic model runs under it.
pub struct Mode {
    pub name: &'static str,
    pub transform: fn(&Scenario) -> crate::Result<Scenario>,
    /// The cold and hot phase durations of each cycle \[s\] measured in a run, when the mode
    /// chooses them (None: they are the scenario's inputs, and the "~2 min / ~6 min" claim is
    /// not testable).
    pub durations: fn(&RunResult) -> Option<PhaseDurations>,
}

/// The (cold, hot) phase durations \[s\] of each cycle of a run.
pub type PhaseDurations = Vec<(f64, f64)>;

/// The schedule modes every claim's dynamic value is computed under, in the report's order
/// (the first is the claim's headline verdict). A new mode is one more entry: its name, the
/// transform (e.g. `|s| Ok(s.with(&[("schedule.mode", "protocol".into())])?)`) and, when it
/// chooses the phase durations, how to read them from a run (None: they are inputs).
pub const MODES: &[Mode] = &[
    Mode {
        name: "fixed",
        transform: |s| Ok(s.clone()),
        durations: |_| None,
    },
    Mode {
        name: "protocol",
        transform: |s| Ok(s.with(&[("schedule.mode", Value::Text("protocol".into()))])?),
        durations: |r| {
            r.cycles
                .iter()
                .map(|c| Some((c.cold_s?, c.hot_s?)))
                .collect()
        },
    },
];

/// Channel radii of the paper's experiments \[m\]: c = R_0/R - 1 = 0.25, 0.43, 0.67, 1 for
/// R_0 = 0.5 cm (§2.1, eq. 2.1).
pub const CHANNEL_RADII_M: [f64; 4] = [0.004, 0.0035, 0.003, 0.0025];
/// The paper's ratchet asymmetries s/w (§2.1, fig. 3b).
pub const S_OVER_W: [f64; 4] = [0.0, 0.2, 0.3, 0.5];
/// Dry lengths L_d \[m\] for the length-scaling claim (the paper's 0.8 cm, half, 1.5x, 3x).
pub const DRY_LENGTHS_M: [f64; 4] = [0.004, 0.008, 0.012, 0.024];
/// The s/w of fig. 8b's optimum line that the paper measured with a crawling particle.
pub const CSTAR_S_OVER_W: [f64; 3] = [0.2, 0.3, 0.5];
/// Index of the paper's reference point (R = 0.3 cm, c = 0.67; s/w = 0.5; L_d = 0.8 cm).
const REF_C: usize = 2;
const REF_SW: usize = 3;
const REF_L: usize = 1;

/// A claim's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Agrees,
    Disagrees,
    NotTestable,
}

impl Verdict {
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Disagrees => "disagrees",
            Verdict::NotTestable => "not testable with the model",
        }
    }

    fn of(ok: bool) -> Verdict {
        if ok {
            Verdict::Agrees
        } else {
            Verdict::Disagrees
        }
    }
}

/// A number behind a model value, at full precision (SI units, or as named).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quantity {
    pub name: String,
    pub value: Option<f64>,
    pub unit: &'static str,
}

/// One model's (or one schedule mode's) value of a claim.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelValue {
    /// The schedule mode of the dynamic model ("fixed", ...), or "quasi-static" /
    /// "closed form" for the paper's theory as the project implements it.
    pub mode: String,
    /// The value as printed (only the digits its error supports).
    pub value: String,
    pub quantities: Vec<Quantity>,
    pub verdict: Verdict,
    /// The rule applied and its outcome.
    pub rule: String,
}

/// One claim of the paper and the model's answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Claim {
    pub id: &'static str,
    pub claim: &'static str,
    /// Section, figure or equation of the paper.
    pub source: &'static str,
    /// The paper's value or statement.
    pub paper: String,
    /// Per schedule mode of the dynamic model, then the quasi-static theory where it applies.
    pub model: Vec<ModelValue>,
    /// The first model value's verdict (the dynamic model under the first mode, or the
    /// quasi-static theory for a claim about it).
    pub verdict: Verdict,
    /// One line of explanation.
    pub note: String,
}

/// The report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The scenario's name.
    pub scenario: String,
    pub elements: usize,
    pub modes: Vec<&'static str>,
    pub claims: Vec<Claim>,
}

/// One run of a mode, or why the mode could not run it: a schedule that cannot complete a
/// cycle there (the protocol at a locked point, or where the gel does not swell, docs/model.md
/// §13). A claim that needs a failed point is "not testable" under that mode, with the reason.
pub(crate) type Point = Result<RunResult, String>;

/// Everything the dynamic model gave under one mode.
pub(crate) struct ModeRuns {
    pub name: &'static str,
    /// `grid[i][j]`: channel radius `CHANNEL_RADII_M[i]`, s/w `S_OVER_W[j]`.
    pub grid: Vec<Vec<Point>>,
    /// One run per `DRY_LENGTHS_M` (s/w = 0.5, c = 0.67).
    pub lengths: Vec<Point>,
    /// Dynamic c* per `CSTAR_S_OVER_W`.
    pub cstar: Vec<Optimum>,
    pub durations: Option<PhaseDurations>,
}

impl ModeRuns {
    /// The run at channel radius `CHANNEL_RADII_M[i]` and s/w `S_OVER_W[j]`, or why there is
    /// none (naming the point).
    pub fn at(&self, i: usize, j: usize) -> Result<&RunResult, String> {
        self.grid[i][j].as_ref().map_err(|e| {
            format!(
                "c = {:.2}, s/w = {}: {e}",
                0.005 / CHANNEL_RADII_M[i] - 1.0,
                S_OVER_W[j]
            )
        })
    }

    /// The run of dry length `DRY_LENGTHS_M[k]`, or why there is none.
    pub fn length(&self, k: usize) -> Result<&RunResult, String> {
        self.lengths[k]
            .as_ref()
            .map_err(|e| format!("L_d = {} cm: {e}", DRY_LENGTHS_M[k] * 100.0))
    }

    pub fn reference(&self) -> Result<&RunResult, String> {
        self.at(REF_C, REF_SW)
    }
}

/// The quasi-static theory (no schedule: computed once).
pub(crate) struct Theory {
    /// Per `CHANNEL_RADII_M` at s/w = 0.5: the closed form and the numerical quasi-static
    /// profile (None when it has no solution).
    pub points: Vec<(ClosedForm, Option<QuasiStatic>)>,
    pub cstar_qs: Vec<Optimum>,
    pub cstar_cf: Vec<Optimum>,
    /// The same under the paper-literal reading of (3.5)-(3.11) (docs/model.md §9, "Two
    /// readings of the theory").
    pub cstar_qs_literal: Vec<Optimum>,
    pub cstar_cf_literal: Vec<Optimum>,
    /// eps_AP / eps_S of the paper-literal profile per `CHANNEL_RADII_M` at s/w = 0.5 (NaN
    /// where it has no value: eps_S <= 0 or a failed profile).
    pub eps_ap_literal: Vec<f64>,
}

fn num(x: f64) -> Value {
    Value::Number(x)
}

/// The scenario at channel radius `r` and ratchet `sw` (everything else as given).
fn at(s: &Scenario, r: f64, sw: f64) -> crate::Result<Scenario> {
    Ok(s.with(&[
        ("geometry.channel_radius", num(r)),
        ("friction.s_over_w", num(sw)),
    ])?)
}

/// The report of the scenario of `options`; [`run_until`] without a stop.
pub fn run(options: &ValidateOptions) -> crate::Result<Report> {
    run_until(options, &|| false)
}

/// The report, polling `stop` between solver steps of every simulation (an interrupted
/// report is [`crate::Error::Interrupted`]; nothing of it is kept).
pub fn run_until(
    options: &ValidateOptions,
    stop: &(dyn Fn() -> bool + Sync),
) -> crate::Result<Report> {
    let s = crate::scenario::load(options.file.as_deref(), &options.overrides)?.scenario;
    if s.schedule.cycles < 2 {
        bail!(
            "schedule.cycles = {} is too few for validate: the steady step needs at least 2 cycles",
            s.schedule.cycles
        );
    }
    crate::parallel::with_jobs(options.jobs, || report(&s, stop))?
}

fn report(s: &Scenario, stop: &(dyn Fn() -> bool + Sync)) -> crate::Result<Report> {
    let mut modes = Vec::new();
    for mode in MODES {
        let base = (mode.transform)(s)?;
        modes.push(mode_runs(mode, &base, stop)?);
    }
    let theory = theory(s, stop)?;
    Ok(Report {
        scenario: s.name.clone(),
        elements: s.numerics.elements,
        modes: MODES.iter().map(|m| m.name).collect(),
        claims: claims::all(s, &modes, &theory),
    })
}

fn interrupted() -> crate::Error {
    crate::Error::Interrupted(Interruption::Stopped(
        "validate interrupted: no report".into(),
    ))
}

fn mode_runs(
    mode: &Mode,
    base: &Scenario,
    stop: &(dyn Fn() -> bool + Sync),
) -> crate::Result<ModeRuns> {
    // every point one independent simulation: the grid, then the dry lengths
    let mut points: Vec<(String, Scenario)> = Vec::new();
    for &r in &CHANNEL_RADII_M {
        for &sw in &S_OVER_W {
            let label = format!("channel_radius = {r} m, s_over_w = {sw}");
            points.push((label, at(base, r, sw)?));
        }
    }
    let reference = at(base, CHANNEL_RADII_M[REF_C], S_OVER_W[REF_SW])?;
    for &l in &DRY_LENGTHS_M {
        let p = reference.with(&[("geometry.dry_length", num(l))])?;
        points.push((format!("dry_length = {l} m"), p));
    }
    let runs = crate::parallel::map(&points, |(_, p)| {
        let mut obs = |_: &StepEvent| -> crate::Result<()> { Ok(()) };
        simulate::run(p, &mut obs, stop)
    });
    if stop() {
        return Err(interrupted());
    }
    let mut done: Vec<Point> = Vec::with_capacity(runs.len());
    for ((label, _), r) in points.iter().zip(runs) {
        done.push(match r {
            Ok(r) => Ok(r),
            // the schedule could not complete a cycle at this point: a finding of the mode,
            // reported by the claims that need the point
            Err(e @ simulate::SimError::Protocol { .. }) => Err(e.to_string()),
            Err(e) => {
                return Err(crate::Error::Context {
                    context: format!("validate ({} mode, {label})", mode.name),
                    source: Box::new(e.into()),
                });
            }
        });
    }
    let lengths = done.split_off(CHANNEL_RADII_M.len() * S_OVER_W.len());
    let mut grid: Vec<Vec<Point>> = Vec::new();
    let mut rest = done.into_iter();
    for _ in CHANNEL_RADII_M {
        grid.push(rest.by_ref().take(S_OVER_W.len()).collect());
    }
    let cstar = cstar(&reference, StepModel::Dynamic, Reading::Corrected, stop)?;
    let durations = grid[REF_C][REF_SW].as_ref().ok().and_then(mode.durations);
    Ok(ModeRuns {
        name: mode.name,
        grid,
        lengths,
        cstar,
        durations,
    })
}

/// c* of `model` (the quasi-static ones under `reading`) per `CSTAR_S_OVER_W`, in parallel.
fn cstar(
    s: &Scenario,
    model: StepModel,
    reading: Reading,
    stop: &(dyn Fn() -> bool + Sync),
) -> crate::Result<Vec<Optimum>> {
    let scenarios: Vec<Scenario> = CSTAR_S_OVER_W
        .iter()
        .map(|&sw| Ok(s.with(&[("friction.s_over_w", num(sw))])?))
        .collect::<crate::Result<_>>()?;
    let out = crate::parallel::map(&scenarios, |p| {
        optimal_confinement_read_until(p, model, reading, stop)
    });
    if stop() {
        return Err(interrupted());
    }
    Ok(out)
}

fn theory(s: &Scenario, stop: &(dyn Fn() -> bool + Sync)) -> crate::Result<Theory> {
    let mut points = Vec::new();
    let mut eps_ap_literal = Vec::new();
    for &r in &CHANNEL_RADII_M {
        let p = at(s, r, S_OVER_W[REF_SW])?;
        let sw = Swelling::new(&p);
        points.push((closed_form(&sw), QuasiStatic::solve(&sw).ok()));
        let c = p.geometry.confinement_ratio();
        eps_ap_literal.push(
            crate::quasistatic::eps_ap(Reading::PaperLiteral, &p, c)
                .map_or(f64::NAN, |e| e.normalised),
        );
    }
    let reference = at(s, CHANNEL_RADII_M[REF_C], S_OVER_W[REF_SW])?;
    let of = |model, reading| cstar(&reference, model, reading, stop);
    Ok(Theory {
        points,
        cstar_qs: of(StepModel::QuasiStatic, Reading::Corrected)?,
        cstar_cf: of(StepModel::ClosedForm, Reading::Corrected)?,
        cstar_qs_literal: of(StepModel::QuasiStatic, Reading::PaperLiteral)?,
        cstar_cf_literal: of(StepModel::ClosedForm, Reading::PaperLiteral)?,
        eps_ap_literal,
    })
}
