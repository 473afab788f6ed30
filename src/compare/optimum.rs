//! Optimal confinement c*(s/w): the confinement that maximises the step (the green line of the
//! paper's fig. 8b, where d step / dc = 0), for the closed form, the numerical quasi-static
//! model and the dynamic simulation. A driver over both theories, so it lives with the
//! comparison and not in [`crate::quasistatic`] (which does not know the simulation).
//!
//! The step is not unimodal everywhere (it drops to zero where the particle locks), so the
//! maximiser first scans c on [0.05, 1] and then refines the best scan point's bracket by a
//! golden-section search to the model's tolerance in c: 1e-4 for the two quasi-static models
//! (their steps are accurate to ~1e-10, far below what that needs), 1e-2 for the dynamic one
//! (each evaluation is a full simulation of the scenario as given; lower
//! `numerics.elements` or `schedule.cycles` to make it cheaper).

use crate::optim1d::{Rule, maximise};
use crate::quasistatic::design::with_confinement;
use crate::quasistatic::{QuasiStatic, Reading, Swelling, closed_form};
use crate::scenario::Scenario;
use crate::simulate::{self, StepEvent};
use serde::Serialize;

/// Search interval for c*.
pub const SEARCH_INTERVAL: (f64, f64) = (0.05, 1.0);

/// Below this best step \[m\] (0.01 mm) no optimum is reported: the model does not crawl.
pub const MIN_STEP_M: f64 = 1e-5;

/// One of the three models of the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StepModel {
    ClosedForm,
    QuasiStatic,
    Dynamic,
}

impl StepModel {
    pub fn name(self) -> &'static str {
        match self {
            StepModel::ClosedForm => "closed form",
            StepModel::QuasiStatic => "quasi-static",
            StepModel::Dynamic => "dynamic",
        }
    }

    /// Tolerance of the maximiser in c.
    pub fn tolerance(self) -> f64 {
        match self {
            StepModel::Dynamic => 1e-2,
            _ => 1e-4,
        }
    }

    fn scan_points(self) -> usize {
        match self {
            StepModel::Dynamic => 11,
            _ => 39,
        }
    }

    /// Step per cycle \[m\] of a scenario under this model; NaN if it cannot be computed. The
    /// dynamic step is the steady mean (cycles 2..n).
    pub fn step(self, s: &Scenario) -> f64 {
        self.step_until(s, &|| false)
    }

    /// [`StepModel::step`] whose dynamic simulation polls `stop` between steps (NaN once it
    /// returns true).
    pub fn step_until(self, s: &Scenario, stop: &dyn Fn() -> bool) -> f64 {
        self.step_read_until(s, Reading::Corrected, stop)
    }

    /// [`StepModel::step_until`] with the two theories under `reading` (docs/model.md §9, "Two
    /// readings of the theory"); the dynamic model has no reading.
    pub fn step_read_until(self, s: &Scenario, reading: Reading, stop: &dyn Fn() -> bool) -> f64 {
        let sw = || Swelling::new(s).read_as(reading);
        match self {
            StepModel::ClosedForm => closed_form(&sw()).step_m,
            StepModel::QuasiStatic => QuasiStatic::solve(&sw())
                .ok()
                .and_then(|q| q.step_m)
                .unwrap_or(f64::NAN),
            StepModel::Dynamic => {
                let mut obs = |_: &StepEvent| -> crate::Result<()> { Ok(()) };
                simulate::run(s, &mut obs, stop)
                    .ok()
                    .and_then(|r| r.mean_step_steady_m)
                    .unwrap_or(f64::NAN)
            }
        }
    }
}

/// The optimum of one model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Optimum {
    pub model: StepModel,
    /// c* (None when the model does not crawl anywhere on the interval).
    pub confinement: Option<f64>,
    pub step_m: Option<f64>,
    /// Tolerance of c* and the search interval.
    pub tolerance: f64,
    pub interval: (f64, f64),
    pub evaluations: usize,
    pub note: Option<String>,
}

/// c* of `model` for the scenario `s` (everything but the confinement is kept).
pub fn optimal_confinement(s: &Scenario, model: StepModel) -> Optimum {
    optimal_confinement_until(s, model, &|| false)
}

/// [`optimal_confinement`] whose dynamic simulations poll `stop` (the caller discards the
/// optimum once `stop` returned true: the steps after it are NaN).
pub fn optimal_confinement_until(
    s: &Scenario,
    model: StepModel,
    stop: &(dyn Fn() -> bool + Sync),
) -> Optimum {
    optimal_confinement_read_until(s, model, Reading::Corrected, stop)
}

/// [`optimal_confinement_until`] with the theories under `reading` (`compare --reading`).
pub fn optimal_confinement_read_until(
    s: &Scenario,
    model: StepModel,
    reading: Reading,
    stop: &(dyn Fn() -> bool + Sync),
) -> Optimum {
    let (lo, hi) = SEARCH_INTERVAL;
    let n = model.scan_points();
    let grid: Vec<f64> = (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect();
    let step_at = |c: f64| model.step_read_until(&with_confinement(s, c), reading, stop);
    let scan: Vec<f64> = crate::parallel::map(&grid, |&c| step_at(c));
    let best = (0..n)
        .filter(|&i| scan[i].is_finite())
        .max_by(|&a, &b| scan[a].total_cmp(&scan[b]));
    let mut out = Optimum {
        model,
        confinement: None,
        step_m: None,
        tolerance: model.tolerance(),
        interval: SEARCH_INTERVAL,
        evaluations: n,
        note: None,
    };
    let Some(k) = best.filter(|&k| scan[k] > MIN_STEP_M) else {
        out.note = Some(format!(
            "no forward step above {:.3} cm for c in [{lo}, {hi}]",
            MIN_STEP_M * 100.0
        ));
        return out;
    };
    let (a, b) = (grid[k.saturating_sub(1)], grid[(k + 1).min(n - 1)]);
    let m = maximise(
        |c| Ok::<_, std::convert::Infallible>(step_at(c)),
        a,
        b,
        model.tolerance(),
        Rule::Golden,
    )
    .unwrap_or_else(|never| match never {});
    let (c, step, evals) = (m.x, m.value, m.evaluations);
    let (c, step) = if step >= scan[k] {
        (c, step)
    } else {
        (grid[k], scan[k])
    };
    out.confinement = Some(c);
    out.step_m = Some(step);
    out.evaluations += evals;
    if k == 0 || k == n - 1 {
        out.note = Some("the maximum is at the end of the search interval".into());
    }
    out
}
