//! Design optimisation (`gelcrawl optimize`, docs/fit.md "Optimisation"): the design variables
//! (confinement or channel radius, s/w, dry length, t_cold, t_hot, any numeric key) that
//! maximise the steady step or speed within bounds, the rest of the scenario fixed.
//!
//! The objective can be flat where the crawler locks and is only piecewise smooth, so the search
//! is global-then-local: a coarse grid over the box (all points in parallel) finds the basin;
//! from its best point a local method refines: Brent's parabolic/golden-section search in one
//! variable ([`crate::optim1d`], on the bracket of the best grid point's neighbours), Nelder–Mead in several (the
//! simplex projected into the box). The optimum's run and the fall-off of the objective around
//! it (each variable moved by ±5 % and ±10 % of its range) are reported.
//!
//! The objective of a scenario is [`objective`]: the steady step (or speed) that [`Steady`]
//! names — the least-squares step of an ordinary run (docs/model.md §8), the settled step of a
//! run stopped by the settle criterion, or the step of the periodic orbit (docs/periodic.md).

use crate::error::{Result, bail, input};
use crate::format;
use crate::optim1d::{Rule, maximise};
use crate::scenario::{Scenario, ScenarioSource};
use crate::simulate::{self, RunResult};
use serde::Serialize;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// What is maximised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Goal {
    /// The steady step per cycle \[m\].
    Step,
    /// The steady step over the period \[m/s\] (differs from the step when the schedule varies).
    Speed,
}

impl Goal {
    pub fn parse(text: &str) -> Option<Goal> {
        match text {
            "step" => Some(Goal::Step),
            "speed" => Some(Goal::Speed),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Goal::Step => "step",
            Goal::Speed => "speed",
        }
    }
}

/// Which steady state the objective takes (docs/fit.md "Optimisation").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Steady {
    /// The least-squares steady step over cycles 2..n of an ordinary run of the scenario's
    /// `cycles` (`RunResult::mean_step_steady_m`).
    Lsq,
    /// The settled step of an ordinary run stopped by the settle criterion
    /// (`schedule.settle_rtol`; [`SETTLE_RTOL`] when the scenario sets none, its `cycles` the
    /// cap). A design that does not settle within the cap takes its least-squares step, and its
    /// evaluation says so.
    Settled,
    /// The step of the periodic orbit (`periodic::solve`, default options). A design whose
    /// orbit is not resolved takes the fallback integration's step, and its evaluation says so.
    Periodic,
}

/// The settle tolerance of [`Steady::Settled`] when the scenario sets none: the relative
/// cycle-to-cycle change at which, at the default rtol 1e-6, the step is settled to well below
/// the cycle-to-cycle noise of the integrator (about 1e-4, docs/periodic.md).
pub const SETTLE_RTOL: f64 = 1e-3;

impl Steady {
    pub fn parse(text: &str) -> Option<Steady> {
        match text {
            "lsq" => Some(Steady::Lsq),
            "settled" => Some(Steady::Settled),
            "periodic" => Some(Steady::Periodic),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Steady::Lsq => "lsq",
            Steady::Settled => "settled",
            Steady::Periodic => "periodic",
        }
    }
}

/// The fewest cycles of a design with the least-squares or settled steady state: the steady
/// step is a least-squares slope over cycles 2..n (docs/model.md §8), which needs a second cycle.
pub const MIN_CYCLES: u32 = 2;

/// The objective of one design.
#[derive(Debug, Clone)]
pub struct Objective {
    pub value: f64,
    /// The run's locking verdict; for [`Steady::Periodic`], a creeping or neutral orbit.
    pub locked: bool,
    /// Why the value is not the steady state asked for (not settled, orbit not resolved).
    pub note: Option<String>,
    /// The ordinary run that gave the value (None for [`Steady::Periodic`]).
    pub run: Option<RunResult>,
}

/// The objective of scenario `s`: the one place where the steady state is computed.
pub fn objective(
    s: &Scenario,
    goal: Goal,
    steady: Steady,
    stop: &dyn Fn() -> bool,
) -> Result<Objective, simulate::SimError> {
    let of_step = |step: f64, period: f64| match goal {
        Goal::Step => step,
        Goal::Speed => step / period,
    };
    let run_of = |s: &Scenario| simulate::run(s, &mut |_: &simulate::StepEvent| Ok(()), stop);
    match steady {
        Steady::Lsq => {
            let run = run_of(s)?;
            let value = of_step(run.mean_step_steady_m.unwrap_or(0.0), run.period_s);
            Ok(Objective {
                value,
                locked: run.locked,
                note: run.steady_note.clone(),
                run: Some(run),
            })
        }
        Steady::Settled => {
            let mut s = s.clone();
            s.schedule.settle_rtol = s.schedule.settle_rtol.or(Some(SETTLE_RTOL));
            let run = run_of(&s)?;
            let (step, note) = match run.settled_step_m {
                Some(x) => (x, None),
                None => (
                    run.mean_step_steady_m.unwrap_or(0.0),
                    Some(format!(
                        "not settled within {} cycles: the least-squares step",
                        run.cycles.len()
                    )),
                ),
            };
            Ok(Objective {
                value: of_step(step, run.period_s),
                locked: run.locked,
                note,
                run: Some(run),
            })
        }
        Steady::Periodic => {
            let p = crate::periodic::solve(s, &crate::periodic::PeriodicOptions::default(), stop)?;
            use crate::periodic::Reading;
            Ok(Objective {
                value: of_step(p.step_m, p.period_s),
                locked: matches!(p.reading, Reading::Creeping | Reading::NeutralFamily),
                note: (!p.converged).then(|| {
                    format!(
                        "orbit not resolved: {}",
                        p.fallback_reason.as_deref().unwrap_or(&p.reading_detail)
                    )
                }),
                run: None,
            })
        }
    }
}

/// Every run of the coarse grid failed: a solver failure (the CLI's exit status 1), with the
/// first run's message (where it failed and what to try).
#[derive(Debug, thiserror::Error)]
#[error("every grid point failed; the first: {first}")]
pub struct GridFailed {
    pub first: String,
}

/// A design variable: a scenario key and its bounds (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Variable {
    pub key: String,
    pub lower: f64,
    pub upper: f64,
    pub unit: String,
}

/// The design variables of `--vary KEY=MIN:MAX` texts (bounds as numbers in SI or with a
/// unit, e.g. "schedule.t_cold=1 min:4 min"), each bound checked as a value of its key in the
/// base scenario with `overrides`; a key may appear once.
pub fn parse_variables(
    base: &ScenarioSource,
    overrides: &[String],
    texts: &[String],
) -> Result<Vec<Variable>> {
    let mut variables: Vec<Variable> = Vec::new();
    for v in texts {
        let (key, range) = v.split_once('=').ok_or_else(|| {
            input!("--vary {v:?}: expected KEY=MIN:MAX, e.g. geometry.confinement=0.05:1")
        })?;
        let key = key.trim();
        let (lo, hi) = range
            .split_once(':')
            .ok_or_else(|| input!("--vary {v:?}: expected MIN:MAX after the ="))?;
        let value = |t: &str| {
            crate::fit::spec::resolve_value(base, overrides, key, t.trim())
                .map_err(|e| input!("--vary {v:?}: {e:#}"))
        };
        let (lower, unit) = value(lo)?;
        let (upper, _) = value(hi)?;
        if lower >= upper {
            bail!(
                "--vary {v:?}: MIN = {} must be below MAX = {}",
                format::shortest(lower),
                format::shortest(upper)
            );
        }
        if variables.iter().any(|x| x.key == key) {
            bail!("--vary {key} is given twice");
        }
        variables.push(Variable {
            key: key.to_string(),
            lower,
            upper,
            unit,
        });
    }
    // two keys that set the same thing (geometry.confinement and geometry.channel_radius): the
    // later would replace the earlier at every design, as compare and sweep refuse for axes
    let keys: Vec<&str> = variables.iter().map(|v| v.key.as_str()).collect();
    crate::grid::check_varied_keys(&keys, "--vary")?;
    Ok(variables)
}

pub struct OptimizeOptions<'a> {
    pub base: ScenarioSource,
    pub overrides: Vec<String>,
    pub variables: Vec<Variable>,
    pub goal: Goal,
    /// Which steady state the objective takes.
    pub steady: Steady,
    /// Grid points per variable (≥ 3).
    pub grid: usize,
    /// Local search tolerance, relative to each variable's range.
    pub xtol: f64,
    /// Most evaluations of the local search.
    pub max_local: usize,
    pub stop: &'a (dyn Fn() -> bool + Sync),
}

/// One evaluated design.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    pub x: Vec<f64>,
    /// The objective (None when the run failed).
    pub value: Option<f64>,
    pub locked: bool,
    pub error: Option<String>,
    /// Why the value is not the steady state asked for (see [`Objective::note`]).
    pub note: Option<String>,
    /// "grid", "local" or "fall-off".
    pub stage: &'static str,
}

/// The objective with one variable moved from the optimum.
#[derive(Debug, Clone, Serialize)]
pub struct FallOff {
    pub key: String,
    /// The move, as a fraction of the variable's range.
    pub fraction: f64,
    pub x: f64,
    pub value: Option<f64>,
    /// value / optimum.
    pub relative: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct OptimizeResult {
    pub goal: Goal,
    pub steady: Steady,
    pub variables: Vec<Variable>,
    pub optimum: Vec<f64>,
    pub value: f64,
    /// The ordinary run at the optimum (of the scenario's cycles; with the settle criterion
    /// for [`Steady::Settled`]).
    pub run: RunResult,
    /// Why the optimum's value is not the steady state asked for.
    pub note: Option<String>,
    pub fall_off: Vec<FallOff>,
    pub evaluations: Vec<Evaluation>,
    /// Runs of the grid and of the local search (the fall-off not included).
    pub calls_to_optimum: usize,
    pub grid_calls: usize,
    pub local_calls: usize,
    pub method: String,
    pub wall_time_s: f64,
}

struct Evaluator<'a> {
    o: &'a OptimizeOptions<'a>,
    calls: AtomicUsize,
}

impl Evaluator<'_> {
    fn scenario(&self, x: &[f64]) -> Result<Scenario> {
        // the design's values set on the base scenario as typed values (Scenario::with): the
        // same scenario, to the bit, as `--set KEY=x` overrides of their shortest texts
        let values: Vec<(&str, crate::scenario::Value)> = self
            .o
            .variables
            .iter()
            .zip(x)
            .map(|(v, xi)| (v.key.as_str(), (*xi).into()))
            .collect();
        self.o
            .base
            .scenario(&self.o.overrides)
            .and_then(|(s, _)| s.with(&values))
            .map_err(|e| input!("the design {}: invalid scenario: {e}", self.describe(x)))
            .and_then(|s| {
                if self.o.steady == Steady::Periodic {
                    crate::limits::check_periodic(&s)
                        .map_err(|e| input!("the design {}: {e}", self.describe(x)))?;
                }
                Ok(s)
            })
    }

    fn describe(&self, x: &[f64]) -> String {
        self.o
            .variables
            .iter()
            .zip(x)
            .map(|(v, xi)| format!("{} = {}", v.key, format::shortest(*xi)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The objective at x; an interruption is an error, a solver failure an evaluation
    /// without value.
    fn eval(&self, x: &[f64], stage: &'static str) -> Result<(Evaluation, Option<RunResult>)> {
        let s = self.scenario(x)?;
        self.calls.fetch_add(1, Ordering::Relaxed);
        let stop = || (self.o.stop)();
        match objective(&s, self.o.goal, self.o.steady, &stop) {
            Ok(obj) => Ok((
                Evaluation {
                    x: x.to_vec(),
                    value: Some(obj.value),
                    locked: obj.locked,
                    error: None,
                    note: obj.note,
                    stage,
                },
                obj.run,
            )),
            Err(e @ simulate::SimError::Interrupted { .. }) => Err(e.into()),
            Err(e) => Ok((
                Evaluation {
                    x: x.to_vec(),
                    value: None,
                    locked: false,
                    error: Some(format!("{}: {e}", self.describe(x))),
                    note: None,
                    stage,
                },
                None,
            )),
        }
    }

    fn eval_many(&self, xs: &[Vec<f64>], stage: &'static str) -> Result<Vec<Evaluation>> {
        crate::parallel::map(xs, |x| self.eval(x, stage).map(|(e, _)| e))
            .into_iter()
            .collect()
    }
}

/// The values of a grid of `n` points over [lo, hi], both ends included.
fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// Maximises the objective over the design variables.
pub fn optimize(o: &OptimizeOptions) -> Result<OptimizeResult> {
    let start = Instant::now();
    let d = o.variables.len();
    if d == 0 {
        bail!("no design variable: give at least one --vary KEY=MIN:MAX");
    }
    if !(o.xtol > 0.0 && o.xtol < 1.0) {
        bail!(
            "--xtol {} is out of range: expected 0 < xtol < 1",
            crate::format::message(o.xtol)
        );
    }
    let max_local = crate::limits::MAX_LOCAL_RUNS;
    if !(1..=max_local).contains(&o.max_local) {
        bail!(
            "--max-local {} is out of range: expected 1 to {max_local} runs of the local search",
            o.max_local
        );
    }
    if o.grid < 3 {
        bail!(
            "--grid {} is too coarse: expected at least 3 points per variable",
            o.grid
        );
    }
    let npoints = (o.grid as f64).powi(d as i32);
    if npoints > crate::limits::MAX_GRID_POINTS as f64 {
        bail!(
            "a grid of {} points per variable over {d} variables is {npoints} points, above the \
             limit of {}",
            o.grid,
            crate::limits::MAX_GRID_POINTS
        );
    }
    let ev = Evaluator {
        o,
        calls: AtomicUsize::new(0),
    };
    // the grid, validated before anything runs
    let axes: Vec<Vec<f64>> = o
        .variables
        .iter()
        .map(|v| linspace(v.lower, v.upper, o.grid))
        .collect();
    let mut xs: Vec<Vec<f64>> = vec![Vec::new()];
    for a in &axes {
        xs = xs
            .into_iter()
            .flat_map(|x| {
                a.iter().map(move |v| {
                    let mut x = x.clone();
                    x.push(*v);
                    x
                })
            })
            .collect();
    }
    for x in &xs {
        let s = ev.scenario(x)?;
        // the least-squares and settled steps use cycles 2..n: a 1-cycle run has none, and its
        // objective would be a made-up 0 (as `run` reports a null steady step)
        if o.steady != Steady::Periodic && s.schedule.cycles < MIN_CYCLES {
            bail!(
                "the design {} runs schedule.cycles = {}: the {} steady state needs at least \
                 {MIN_CYCLES} cycles (the steady step uses cycles 2..n; the first starts from \
                 the non-periodic reference state); raise schedule.cycles or use --steady periodic",
                ev.describe(x),
                s.schedule.cycles,
                o.steady.name()
            );
        }
        if o.steady == Steady::Periodic {
            crate::limits::check_periodic(&s)
                .map_err(|e| input!("the design {}: {e}", ev.describe(x)))?;
        }
    }
    let mut evaluations = ev.eval_many(&xs, "grid")?;
    let grid_calls = ev.calls.load(Ordering::Relaxed);
    let best = evaluations
        .iter()
        .enumerate()
        .filter_map(|(i, e)| e.value.map(|v| (i, v)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
        .ok_or_else(|| GridFailed {
            first: evaluations[0].error.clone().unwrap_or_default(),
        })?;
    let x_grid = evaluations[best].x.clone();
    let ranges: Vec<f64> = o.variables.iter().map(|v| v.upper - v.lower).collect();
    let spacing: Vec<f64> = ranges.iter().map(|r| r / (o.grid - 1) as f64).collect();
    let f = |x: &[f64], log: &mut Vec<Evaluation>| -> Result<f64> {
        let (e, _) = ev.eval(x, "local")?;
        let v = e.value.unwrap_or(f64::NEG_INFINITY);
        log.push(e);
        Ok(v)
    };
    let mut local = Vec::new();
    let method;
    let (x_best, _) = if d == 1 {
        method = "grid + Brent".to_string();
        let v = &o.variables[0];
        let a = (x_grid[0] - spacing[0]).max(v.lower);
        let b = (x_grid[0] + spacing[0]).min(v.upper);
        let fx = evaluations[best].value.unwrap_or(f64::NEG_INFINITY);
        let m = maximise(
            |x| f(&[x], &mut local),
            a,
            b,
            o.xtol * ranges[0],
            Rule::Brent {
                x0: x_grid[0],
                f0: fx,
                max_evals: o.max_local,
            },
        )?;
        (vec![m.x], m.value)
    } else {
        method = "grid + Nelder-Mead".to_string();
        let fx = evaluations[best].value.unwrap_or(f64::NEG_INFINITY);
        nelder_mead_max(
            |x| f(x, &mut local),
            &x_grid,
            fx,
            &spacing,
            &o.variables,
            o.xtol,
            o.max_local,
        )?
    };
    let local_calls = ev.calls.load(Ordering::Relaxed) - grid_calls;
    evaluations.extend(local);
    // the best of everything evaluated (the local search never returns worse than its start)
    let (bx, _) = evaluations
        .iter()
        .filter_map(|e| e.value.map(|v| (e.x.clone(), v)))
        .fold((x_best.clone(), f64::NEG_INFINITY), |acc, (x, v)| {
            if v > acc.1 { (x, v) } else { acc }
        });
    let s = ev.scenario(&bx)?;
    let stop = || (o.stop)();
    let best = objective(&s, o.goal, o.steady, &stop)?;
    let (value, note) = (best.value, best.note);
    // the run at the optimum: the objective's own, or an ordinary run beside the orbit
    let run = match best.run {
        Some(run) => run,
        None => simulate::run(&s, &mut |_: &simulate::StepEvent| Ok(()), &stop)?,
    };
    // the fall-off around it
    let mut moves = Vec::new();
    for (j, v) in o.variables.iter().enumerate() {
        for frac in [-0.1, -0.05, 0.05, 0.1] {
            let xj = bx[j] + frac * ranges[j];
            if xj < v.lower || xj > v.upper {
                continue;
            }
            let mut x = bx.clone();
            x[j] = xj;
            moves.push((j, frac, x));
        }
    }
    let xs: Vec<Vec<f64>> = moves.iter().map(|m| m.2.clone()).collect();
    let falls = ev.eval_many(&xs, "fall-off")?;
    let fall_off = moves
        .iter()
        .zip(&falls)
        .map(|((j, frac, x), e)| FallOff {
            key: o.variables[*j].key.clone(),
            fraction: *frac,
            x: x[*j],
            value: e.value,
            // a share of a zero optimum (every design locked) is no number: null
            relative: e
                .value
                .map(|v| v / value)
                .filter(|r| value != 0.0 && r.is_finite()),
        })
        .collect();
    evaluations.extend(falls);
    Ok(OptimizeResult {
        goal: o.goal,
        steady: o.steady,
        variables: o.variables.clone(),
        optimum: bx,
        value,
        run,
        note,
        fall_off,
        evaluations,
        calls_to_optimum: grid_calls + local_calls,
        grid_calls,
        local_calls,
        method,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// Nelder–Mead for the maximum of `f`, from `x0` (value `f0`) with an initial simplex of one
/// `step` along each axis, every vertex projected into the box; stops when the simplex spans
/// less than `xtol` of each range or after `max_evals` evaluations.
///
/// Projection can flatten the simplex onto a face of the box, where it no longer spans every
/// direction; so the search is restarted from its result with a fresh simplex of half the size
/// until a restart no longer improves it.
pub fn nelder_mead_max(
    mut f: impl FnMut(&[f64]) -> Result<f64>,
    x0: &[f64],
    f0: f64,
    step: &[f64],
    vars: &[Variable],
    xtol: f64,
    max_evals: usize,
) -> Result<(Vec<f64>, f64)> {
    let (mut x, mut fx) = (x0.to_vec(), f0);
    let mut step = step.to_vec();
    let mut used = 0;
    while used < max_evals {
        let (xn, fxn, evals) =
            nelder_mead_once(&mut f, &x, fx, &step, vars, xtol, max_evals - used)?;
        used += evals;
        let improved = fxn > fx;
        if improved {
            (x, fx) = (xn, fxn);
        }
        let min_step = step
            .iter()
            .zip(vars)
            .all(|(s, v)| *s <= xtol * (v.upper - v.lower));
        if !improved || min_step {
            break;
        }
        for s in step.iter_mut() {
            *s *= 0.5;
        }
    }
    Ok((x, fx))
}

fn nelder_mead_once(
    f: &mut impl FnMut(&[f64]) -> Result<f64>,
    x0: &[f64],
    f0: f64,
    step: &[f64],
    vars: &[Variable],
    xtol: f64,
    max_evals: usize,
) -> Result<(Vec<f64>, f64, usize)> {
    let n = x0.len();
    let project = |x: &mut Vec<f64>| {
        for (xi, v) in x.iter_mut().zip(vars) {
            *xi = xi.clamp(v.lower, v.upper);
        }
    };
    let mut evals = 0;
    let mut simplex: Vec<(Vec<f64>, f64)> = vec![(x0.to_vec(), -f0)];
    for j in 0..n {
        let mut x = x0.to_vec();
        // step inwards from a bound
        x[j] += if x[j] + step[j] <= vars[j].upper {
            step[j]
        } else {
            -step[j]
        };
        project(&mut x);
        let g = -f(&x)?;
        evals += 1;
        simplex.push((x, g));
    }
    while evals < max_evals {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let spread_ok = (0..n).all(|j| {
            let (lo, hi) = simplex
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |m, s| {
                    (m.0.min(s.0[j]), m.1.max(s.0[j]))
                });
            hi - lo <= xtol * (vars[j].upper - vars[j].lower)
        });
        if spread_ok {
            break;
        }
        let centroid: Vec<f64> = (0..n)
            .map(|j| simplex[..n].iter().map(|s| s.0[j]).sum::<f64>() / n as f64)
            .collect();
        let worst = simplex[n].clone();
        let along = |t: f64| -> Vec<f64> {
            let mut x: Vec<f64> = (0..n)
                .map(|j| centroid[j] + t * (worst.0[j] - centroid[j]))
                .collect();
            project(&mut x);
            x
        };
        let xr = along(-1.0);
        let fr = -f(&xr)?;
        evals += 1;
        if fr < simplex[0].1 {
            let xe = along(-2.0);
            let fe = -f(&xe)?;
            evals += 1;
            simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (xr, fr);
        } else {
            let xc = if fr < worst.1 {
                along(-0.5)
            } else {
                along(0.5)
            };
            let fc = -f(&xc)?;
            evals += 1;
            if fc < worst.1.min(fr) {
                simplex[n] = (xc, fc);
            } else {
                // shrink towards the best
                let best = simplex[0].0.clone();
                for s in simplex.iter_mut().skip(1) {
                    let mut x: Vec<f64> =
                        (0..n).map(|j| best[j] + 0.5 * (s.0[j] - best[j])).collect();
                    project(&mut x);
                    s.1 = -f(&x)?;
                    s.0 = x;
                    evals += 1;
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (x, g) = simplex.swap_remove(0);
    Ok((x, -g, evals))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nelder_mead_finds_a_bounded_maximum() {
        let vars = [
            Variable {
                key: "a".into(),
                lower: 0.0,
                upper: 1.0,
                unit: String::new(),
            },
            Variable {
                key: "b".into(),
                lower: 0.0,
                upper: 1.0,
                unit: String::new(),
            },
        ];
        // maximum at (0.3, 1.2), outside the box in b: the bounded maximum is (0.3, 1.0)
        let f = |x: &[f64]| Ok(-(x[0] - 0.3).powi(2) - 2.0 * (x[1] - 1.2).powi(2));
        let x0 = [0.5, 0.5];
        let (x, _) =
            nelder_mead_max(f, &x0, f(&x0).unwrap(), &[0.25, 0.25], &vars, 1e-6, 500).unwrap();
        assert!(
            (x[0] - 0.3).abs() < 1e-4 && (x[1] - 1.0).abs() < 1e-4,
            "{x:?}"
        );
    }
}
