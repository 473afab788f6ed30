//! Calibration against measurements (`gelcrawl fit`, docs/fit.md): weighted nonlinear least
//! squares of scenario parameters to observed steps, speeds and trajectories.
//!
//! Every observation is a run of the base scenario with its own overrides and the parameters;
//! its residuals are (simulated − observed)/σ. The parameters are fitted by the bounded
//! Levenberg–Marquardt of [`lm`] with a finite-difference Jacobian; all runs of one Jacobian
//! (parameters × observations) go to [`crate::parallel::map`] at once.

pub mod lm;
pub mod spec;
pub mod trajectory;

use crate::error::{Context, Result, input};
use crate::scenario::Scenario;
use crate::simulate::{self};
use lm::{Differences, LmOptions, Residuals, Stop};
use nalgebra::DMatrix;
use serde::Serialize;
pub use spec::{Calibration, Measured, Observable, Observation, Parameter};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// A condition number of the column-scaled Jacobian above which a parameter combination is
/// reported as not identifiable: beyond it the weakest direction is determined less than a
/// millionth as well as the best one, below what finite differences of the simulator resolve.
pub const UNIDENTIFIABLE_CONDITION: f64 = 1e6;
/// Correlations above this in magnitude are reported.
pub const HIGH_CORRELATION: f64 = 0.99;

/// What `fit` needs besides the calibration.
pub struct FitOptions<'a> {
    pub calibration: &'a Calibration,
    /// Polled between solver steps (Ctrl-C).
    pub stop: &'a (dyn Fn() -> bool + Sync),
}

/// One fitted parameter.
#[derive(Debug, Clone, Serialize)]
pub struct Estimate {
    pub key: String,
    /// SI unit of the values ("" for a pure number).
    pub unit: String,
    pub start: f64,
    pub estimate: f64,
    /// None when the parameter is not identifiable (a singular Jacobian).
    pub standard_error: Option<f64>,
    pub lower: f64,
    pub upper: f64,
    pub at_bound: bool,
}

/// The fit of one observation.
#[derive(Debug, Clone, Serialize)]
pub struct ObservationFit {
    pub name: String,
    /// "step", "mean_step", "speed", or "trajectory".
    pub kind: String,
    /// Observed, simulated (SI) and (simulated − observed)/σ of each residual; for a trajectory
    /// one entry per time and series (centre, then front, then back).
    pub observed: Vec<f64>,
    pub sigma: Vec<f64>,
    pub model: Vec<f64>,
    pub normalised_residual: Vec<f64>,
    /// Times \[s\] of a trajectory's entries (empty for a scalar).
    pub times_s: Vec<f64>,
    /// The series of each entry ("centre", "front", "back"; empty for a scalar).
    pub series: Vec<String>,
}

/// The result of a fit.
#[derive(Debug, Clone, Serialize)]
pub struct FitResult {
    pub name: String,
    pub parameters: Vec<Estimate>,
    /// Correlation matrix of the estimates (None when the covariance does not exist).
    pub correlation: Option<Vec<Vec<f64>>>,
    pub observations: Vec<ObservationFit>,
    /// Σ ((simulated − observed)/σ)².
    pub chi_square: f64,
    /// Residuals minus parameters.
    pub degrees_of_freedom: i64,
    /// Condition number of the Jacobian with unit-length columns.
    pub condition_number: f64,
    pub warnings: Vec<String>,
    pub iterations: usize,
    pub stop: Stop,
    pub converged: bool,
    /// Simulator runs in all (one per observation per residual evaluation).
    pub simulator_calls: usize,
    /// Runs per Jacobian: parameters (× 2 with central differences) × observations.
    pub calls_per_jacobian: usize,
    pub differences: Differences,
    pub fd_step: f64,
    pub wall_time_s: f64,
}

/// The residual function of a calibration: one run per observation per point.
pub struct Problem<'a> {
    pub calibration: &'a Calibration,
    pub stop: &'a (dyn Fn() -> bool + Sync),
    calls: AtomicUsize,
}

impl<'a> Problem<'a> {
    pub fn new(calibration: &'a Calibration, stop: &'a (dyn Fn() -> bool + Sync)) -> Problem<'a> {
        Problem {
            calibration,
            stop,
            calls: AtomicUsize::new(0),
        }
    }

    /// Simulator runs so far.
    pub fn calls(&self) -> usize {
        self.calls.load(Ordering::Relaxed)
    }

    /// The scenario of observation `i` at `theta`.
    pub fn scenario(&self, i: usize, theta: &[f64]) -> Result<Scenario> {
        let c = self.calibration;
        let o = c.overrides_of(i);
        let s = c.base.scenario(&o).map_err(crate::Error::from);
        s.and_then(|(s, _)| c.with_parameters(&s, theta))
            .map_err(|e| {
                input!(
                    "observation {} ({}) at {}: invalid scenario: {e}",
                    i + 1,
                    c.observations[i].name,
                    describe(c, theta)
                )
            })
    }

    /// The weighted residuals of observation `i` at `theta`.
    pub fn observation_residuals(&self, i: usize, theta: &[f64]) -> Result<Vec<f64>> {
        let c = self.calibration;
        let obs = &c.observations[i];
        let s = self.scenario(i, theta)?;
        self.calls.fetch_add(1, Ordering::Relaxed);
        let stop = || (self.stop)();
        let context = || {
            format!(
                "observation {} ({}) at {}",
                i + 1,
                obs.name,
                describe(c, theta)
            )
        };
        match &obs.measured {
            Measured::Scalar {
                quantity,
                value,
                sigma,
            } => {
                let run = simulate::run(&s, &mut |_: &simulate::StepEvent| Ok(()), &stop)
                    .with_context(context)?;
                let model = quantity.of(&run).ok_or_else(|| {
                    input!(
                        "{}: the run has no {} (too few cycles: schedule.cycles = {})",
                        context(),
                        quantity.name(),
                        s.schedule.cycles
                    )
                })?;
                let r = (model - value) / sigma;
                if !r.is_finite() {
                    crate::error::bail!(
                        "{}: the residual (model - value) / sigma = ({} - {}) / {} is not finite",
                        context(),
                        crate::format::message(model),
                        crate::format::message(*value),
                        crate::format::message(*sigma)
                    );
                }
                Ok(vec![r])
            }
            Measured::Trajectory(t) => {
                let points: Vec<_> = t.series.iter().map(|s| s.point).collect();
                let (sim, _) = trajectory::simulate_at(&s, &t.times_s, &points, &stop)
                    .with_context(context)?;
                let mut r = Vec::with_capacity(t.len());
                for (k, ser) in t.series.iter().enumerate() {
                    for (j, x) in sim[k].iter().enumerate() {
                        let rj = (x - ser.values_m[j]) / ser.sigma_m[j];
                        if !rj.is_finite() {
                            crate::error::bail!(
                                "{}: the residual of {} at line {} of {} is not finite ({})",
                                context(),
                                ser.point.name(),
                                j + 2,
                                t.file,
                                rj
                            );
                        }
                        r.push(rj);
                    }
                }
                Ok(r)
            }
        }
    }
}

impl Residuals for Problem<'_> {
    fn eval(&self, points: &[Vec<f64>]) -> Result<Vec<Vec<f64>>> {
        let m = self.calibration.observations.len();
        let jobs: Vec<(usize, usize)> = (0..points.len())
            .flat_map(|p| (0..m).map(move |i| (p, i)))
            .collect();
        let parts =
            crate::parallel::map(&jobs, |&(p, i)| self.observation_residuals(i, &points[p]));
        let mut out = vec![Vec::new(); points.len()];
        for ((p, _), r) in jobs.iter().zip(parts) {
            out[*p].extend(r?);
        }
        for (p, r) in out.iter().enumerate() {
            if let Some(x) = r.iter().find(|x| !x.is_finite()) {
                crate::error::bail!(
                    "a residual is not finite ({x}) at {}",
                    describe(self.calibration, &points[p])
                );
            }
        }
        Ok(out)
    }
}

/// "friction.mu_inf = 0.89, kinetics.tau_swell = 40" (SI).
pub fn describe(c: &Calibration, theta: &[f64]) -> String {
    c.parameters
        .iter()
        .zip(theta)
        .map(|(p, x)| format!("{} = {}", p.key, crate::format::shortest(*x)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The typical size of each parameter: its start's magnitude, or a tenth of its range when
/// that is larger or the start is zero (for the finite-difference steps and tolerances).
pub fn scales(c: &Calibration) -> Vec<f64> {
    c.parameters
        .iter()
        .map(|p| {
            let s = p.start.abs().max(p.lower.abs().min(p.upper.abs()));
            if s > 0.0 {
                s
            } else {
                0.1 * (p.upper - p.lower)
            }
        })
        .collect()
}

/// Fits the calibration's parameters to its observations.
pub fn fit(o: &FitOptions) -> Result<FitResult> {
    let c = o.calibration;
    let start = Instant::now();
    let problem = Problem::new(c, o.stop);
    let lower: Vec<f64> = c.parameters.iter().map(|p| p.lower).collect();
    let upper: Vec<f64> = c.parameters.iter().map(|p| p.upper).collect();
    let x0: Vec<f64> = c.parameters.iter().map(|p| p.start).collect();
    let scale = scales(c);
    let r = lm::minimise(&problem, &x0, &lower, &upper, &scale, &c.lm)?;
    let u = lm::uncertainty(&r.jacobian);
    let p = c.parameters.len();
    let se: Vec<Option<f64>> = (0..p)
        .map(|j| u.covariance.as_ref().map(|cv| cv[(j, j)].sqrt()))
        .collect();
    let correlation = u.covariance.as_ref().map(|cv| {
        (0..p)
            .map(|a| {
                (0..p)
                    .map(|b| cv[(a, b)] / (cv[(a, a)] * cv[(b, b)]).sqrt())
                    .collect()
            })
            .collect::<Vec<Vec<f64>>>()
    });
    let parameters: Vec<Estimate> = c
        .parameters
        .iter()
        .enumerate()
        .map(|(j, q)| Estimate {
            key: q.key.clone(),
            unit: q.unit.clone(),
            start: q.start,
            estimate: r.theta[j],
            standard_error: se[j],
            lower: q.lower,
            upper: q.upper,
            at_bound: r.at_bound[j],
        })
        .collect();
    let observations = observation_fits(c, &r.residuals);
    let n = r.residuals.len();
    let chi_square = 2.0 * r.cost;
    let warnings = warnings(c, &r, &u, correlation.as_deref());
    let per = match c.lm.differences {
        Differences::Forward => p,
        Differences::Central => 2 * p,
    } * c.observations.len();
    Ok(FitResult {
        name: c.name.clone(),
        parameters,
        correlation,
        observations,
        chi_square,
        degrees_of_freedom: n as i64 - p as i64,
        condition_number: u.condition,
        warnings,
        iterations: r.iterations,
        stop: r.stop,
        converged: r.stop.converged(),
        simulator_calls: problem.calls(),
        calls_per_jacobian: per,
        differences: c.lm.differences,
        fd_step: c.lm.fd_step,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// Observed, model and residual of every observation, from the weighted residuals.
fn observation_fits(c: &Calibration, residuals: &[f64]) -> Vec<ObservationFit> {
    let mut k = 0;
    c.observations
        .iter()
        .map(|o| {
            let (kind, observed, sigma, times, series) = match &o.measured {
                Measured::Scalar {
                    quantity,
                    value,
                    sigma,
                } => (
                    quantity.name().to_string(),
                    vec![*value],
                    vec![*sigma],
                    vec![],
                    vec![],
                ),
                Measured::Trajectory(t) => {
                    let mut obs = Vec::new();
                    let mut sig = Vec::new();
                    let mut times = Vec::new();
                    let mut names = Vec::new();
                    for s in &t.series {
                        obs.extend(&s.values_m);
                        sig.extend(&s.sigma_m);
                        times.extend(&t.times_s);
                        names.extend(t.times_s.iter().map(|_| s.point.name().to_string()));
                    }
                    ("trajectory".to_string(), obs, sig, times, names)
                }
            };
            let r = residuals[k..k + observed.len()].to_vec();
            k += observed.len();
            let model = observed
                .iter()
                .zip(&sigma)
                .zip(&r)
                .map(|((y, s), r)| y + r * s)
                .collect();
            ObservationFit {
                name: o.name.clone(),
                kind,
                observed,
                sigma,
                model,
                normalised_residual: r,
                times_s: times,
                series,
            }
        })
        .collect()
}

fn warnings(
    c: &Calibration,
    r: &lm::LmResult,
    u: &lm::Uncertainty,
    correlation: Option<&[Vec<f64>]>,
) -> Vec<String> {
    let mut w = Vec::new();
    let p = c.parameters.len();
    let n = r.residuals.len();
    if n < p {
        w.push(format!(
            "{n} residual(s) for {p} parameters: the data cannot determine them all"
        ));
    }
    for j in 0..p {
        if r.jacobian.column(j).norm() == 0.0 {
            w.push(format!(
                "{} does not change any simulated observation: it is not identifiable from \
                 these data",
                c.parameters[j].key
            ));
        }
    }
    if u.condition > UNIDENTIFIABLE_CONDITION {
        let mut dir: Vec<(usize, f64)> = u
            .weakest_direction
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, v)| v.abs() > 0.3)
            .collect();
        dir.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
        let names: Vec<String> = dir
            .iter()
            .map(|(j, v)| format!("{} ({:+.2})", c.parameters[*j].key, v))
            .collect();
        w.push(format!(
            "not identifiable: the condition number of the scaled Jacobian is {:.3e} (> {:.0e}); \
             the data determine only a combination of the parameters, the weakest direction \
             involves {}",
            u.condition,
            UNIDENTIFIABLE_CONDITION,
            names.join(", ")
        ));
    }
    if let Some(cm) = correlation {
        for a in 0..p {
            for b in a + 1..p {
                if cm[a][b].abs() > HIGH_CORRELATION {
                    w.push(format!(
                        "{} and {} are correlated at {:+.4}: the data determine mainly a \
                         combination of them",
                        c.parameters[a].key, c.parameters[b].key, cm[a][b]
                    ));
                }
            }
        }
    }
    for (j, at) in r.at_bound.iter().enumerate() {
        if *at {
            w.push(format!(
                "{} ended at a bound ({}): its standard error assumes it is free",
                c.parameters[j].key,
                crate::format::shortest(r.theta[j])
            ));
        }
    }
    if !r.stop.converged() {
        w.push(format!(
            "{}; the estimates are not converged",
            r.stop.describe()
        ));
    }
    w
}

/// The forward-against-central comparison of a [`GradientCheck`], as reported.
#[derive(Debug, Clone, Serialize)]
pub struct GradientSummary {
    /// Per parameter: max |forward − central| / max |central| over the residuals; None when
    /// the parameter changes no residual (max |central| = 0: no ratio).
    pub relative_difference: Vec<Option<f64>>,
    pub forward_calls: usize,
    pub central_calls: usize,
}

/// The document of `gelcrawl fit --json` (and of Python's `gelcrawl.fit`): the fit, and the
/// gradient check at the estimate when asked for.
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    #[serde(flatten)]
    pub fit: FitResult,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gradient_check: Option<GradientSummary>,
}

/// [`fit`], then with `check_gradient` [`check_gradient`] at the estimate.
pub fn fit_report(
    c: &Calibration,
    check: bool,
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<FitReport> {
    let r = fit(&FitOptions {
        calibration: c,
        stop,
    })?;
    let gradient_check = if check {
        let theta: Vec<f64> = r.parameters.iter().map(|p| p.estimate).collect();
        let g = check_gradient(c, &theta, stop)?;
        Some(GradientSummary {
            relative_difference: g.relative_difference,
            forward_calls: g.forward_calls,
            central_calls: g.central_calls,
        })
    } else {
        None
    };
    Ok(FitReport {
        fit: r,
        gradient_check,
    })
}

/// The Jacobian of the weighted residuals at `theta` by forward and by central differences,
/// and the largest difference between them relative to the largest entry of each column.
pub struct GradientCheck {
    pub forward: DMatrix<f64>,
    pub central: DMatrix<f64>,
    /// Per parameter: max |forward − central| / max |central| over the residuals; None when
    /// the parameter changes no residual (max |central| = 0: no ratio).
    pub relative_difference: Vec<Option<f64>>,
    pub forward_calls: usize,
    pub central_calls: usize,
}

/// Forward against central differences at `theta` (docs/fit.md, "Gradients").
pub fn check_gradient(
    c: &Calibration,
    theta: &[f64],
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<GradientCheck> {
    let problem = Problem::new(c, stop);
    let lower: Vec<f64> = c.parameters.iter().map(|p| p.lower).collect();
    let upper: Vec<f64> = c.parameters.iter().map(|p| p.upper).collect();
    let scale = scales(c);
    let fo = LmOptions {
        differences: Differences::Forward,
        ..c.lm.clone()
    };
    let co = LmOptions {
        differences: Differences::Central,
        ..c.lm.clone()
    };
    let before = problem.calls();
    let (forward, _) =
        lm::finite_difference_jacobian(&problem, theta, &lower, &upper, &scale, &fo)?;
    let forward_calls = problem.calls() - before;
    let before = problem.calls();
    let (central, _) =
        lm::finite_difference_jacobian(&problem, theta, &lower, &upper, &scale, &co)?;
    let central_calls = problem.calls() - before;
    let relative_difference = (0..theta.len())
        .map(|j| {
            let m = central.column(j).amax();
            let d = (forward.column(j) - central.column(j)).amax() / m;
            d.is_finite().then_some(d)
        })
        .collect();
    Ok(GradientCheck {
        forward,
        central,
        relative_difference,
        forward_calls,
        central_calls,
    })
}
