//! Time stepping: integrate the reduced ODE with one of diffsol's implicit solvers, stopping
//! exactly at every schedule breakpoint (and restarting the method there, since the forcing has
//! a kink), observing every accepted step.

use crate::counters::Counters;
use crate::derived::Derived;
use crate::linsolve::{ReducedJacobian, ReducedLu};
use crate::model::equations::CrawlerEquations;
use crate::model::{Crawler, SolverParameters, VelocityError};
use crate::observe::{
    AnchorPoint, CycleRecord, CycleTracker, DEFAULT_SETTLE_RTOL, LOCKED_CORE_FRACTION,
    SettleEvidence, Snapshot, least_squares_slope, least_squares_slope_xy,
};
use crate::physics::{Physics, Stick};
use crate::scenario::{Scenario, SolverKind};
use crate::schedule::Phase;
pub use crate::trajectory::Sample;
use diffsol::{OdeBuilder, OdeSolverMethod, OdeSolverStopReason, Vector, VectorCommon};
use serde::Serialize;
// std::time::Instant panics on wasm32-unknown-unknown (no clock); web-time's reads the
// browser's performance.now() there (the web/ explorer) and is std's elsewhere
#[cfg(not(all(target_family = "wasm", target_os = "unknown")))]
use std::time::Instant;
#[cfg(all(target_family = "wasm", target_os = "unknown"))]
use web_time::Instant;

/// What an observer sees after every accepted step.
pub struct StepEvent<'a> {
    pub snapshot: Snapshot<'a>,
    pub phase: Phase,
    /// 0-based cycle of the step.
    pub cycle: usize,
    pub bath_temperature: f64,
    pub gel_temperature: f64,
    pub anchor_points: &'a [AnchorPoint],
    /// Coefficients of the velocity problem at this state (phi, p_n, forces...).
    pub coefficients: &'a crate::model::Coefficients,
    pub crawler: &'a Crawler,
    /// The cycle just finished at this instant, if the step ends one.
    pub finished_cycle: Option<&'a CycleRecord>,
    /// The last finished cycle so far (its step is the "last step" of a replay).
    pub last_cycle: Option<&'a CycleRecord>,
}

/// Receives every accepted step (e.g. a progress bar) and, if it asks for them, samples at a
/// fixed simulated interval interpolated from the solver's dense output (e.g. the MCAP recorder,
/// which streams them, or a [`crate::trajectory::Trajectory`], which collects them).
pub trait StepObserver {
    fn step(&mut self, event: &StepEvent) -> crate::Result<()>;
    /// Interval between samples \[s\]; None for no samples.
    fn sample_interval(&self) -> Option<f64> {
        None
    }
    /// A sample at t = k * interval (k = 0, 1, ...), interpolated between accepted steps; one
    /// exactly at a cycle end comes just before that step's [`StepObserver::step`], labelled as
    /// the ending cycle's ([`crate::trajectory`]).
    fn sample(&mut self, _sample: &Sample) -> crate::Result<()> {
        Ok(())
    }
}

impl StepEvent<'_> {
    /// The step's state as a [`Sample`] view (e.g. for a sink fed at every accepted step).
    pub fn as_sample(&self) -> Sample<'_> {
        Sample {
            snapshot: self.snapshot.clone(),
            phase: self.phase,
            cycle: self.cycle,
            bath_temperature: self.bath_temperature,
            gel_temperature: self.gel_temperature,
            anchor_points: self.anchor_points,
            coefficients: self.coefficients,
            crawler: self.crawler,
            last_cycle: self.last_cycle,
        }
    }
}

impl<F: FnMut(&StepEvent) -> crate::Result<()>> StepObserver for F {
    fn step(&mut self, event: &StepEvent) -> crate::Result<()> {
        self(event)
    }
}

/// Evidence for the friction-locking verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LockingEvidence {
    /// Longest core stuck through the whole swelling phase of the last cycle \[m\].
    pub stuck_length_m: f64,
    /// The same as a fraction of L0.
    pub stuck_fraction: f64,
    /// Most velocity sign changes seen at one instant in the last cycle.
    pub max_sign_changes: usize,
    /// Step of the last cycle over the step of the first (steps decaying to creep when locked).
    pub step_ratio_last_first: Option<f64>,
    pub criterion: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResult {
    pub scenario: String,
    pub mean_step_m: Option<f64>,
    /// The mean step over cycles 2..n (docs/model.md §8); None for a one-cycle run, whose only
    /// cycle starts from the non-periodic reference state (the reason in `steady_note`).
    pub mean_step_steady_m: Option<f64>,
    /// `mean_step_steady_m` over the period; None with it.
    pub speed_m_per_s: Option<f64>,
    /// The step of the settled orbit: the last cycle's step when the settle criterion was met
    /// (docs/periodic.md), else None. Unlike `mean_step_steady_m` (a least-squares slope over
    /// cycles 2..n) it contains no transient.
    pub settled_step_m: Option<f64>,
    /// `settled_step_m` over the period.
    pub settled_speed_m_per_s: Option<f64>,
    /// The settle criterion's evidence: tolerance, cycle-to-cycle changes, the cycle it was met.
    pub settle: SettleEvidence,
    /// Why `mean_step_steady_m` and `speed_m_per_s` are null, if they are.
    pub steady_note: Option<String>,
    pub period_s: f64,
    pub cycles: Vec<CycleRecord>,
    pub derived: Derived,
    pub solver: Counters,
    pub locked: bool,
    pub locking: LockingEvidence,
    pub elements: usize,
    /// The stick law that ran (docs/friction.md), serialised as "exact" or "regularised".
    pub stick: Stick,
}

/// Why a run failed: the solver (where, why, what to try), its observer, or its `stop` poll.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(
        "the {method} solver failed at t = {t_min:.3} min (cycle {cycle}, {phase} phase): {reason}. {hint}"
    )]
    Solver {
        method: String,
        t_min: f64,
        cycle: usize,
        phase: String,
        reason: String,
        hint: String,
    },
    /// The observer returned `source` (a recorder's full disk is [`crate::Error::Io`] with its
    /// path): the run's error is of the observer's kind (docs/layout.md "Errors").
    #[error("observer failed at t = {t_min:.3} min: {source}")]
    Observer {
        t_min: f64,
        source: Box<crate::Error>,
    },
    /// The protocol schedule could not go on (docs/model.md §13): a phase reached
    /// `schedule.max_phase` without its event, or the gel cannot reach its targets at all.
    #[error(
        "the protocol schedule stopped at t = {t_min:.3} min (cycle {cycle}, {phase} phase): {reason}"
    )]
    Protocol {
        t_min: f64,
        cycle: usize,
        phase: String,
        reason: String,
    },
    #[error("interrupted at t = {t_min:.3} min (cycle {cycle})")]
    Interrupted { t_min: f64, cycle: usize },
}

/// Build the diffsol problem of a scenario, with the default [`SolverParameters`].
pub fn problem(s: &Scenario) -> crate::Result<diffsol::OdeSolverProblem<CrawlerEquations>> {
    problem_of(&Physics::new(s), s.numerics.parameters)
}

/// Build the diffsol problem of resolved physics (its scenario's numerics) with the velocity
/// solve's and integrator's knobs `params`.
pub fn problem_of(
    physics: &Physics,
    params: SolverParameters,
) -> crate::Result<diffsol::OdeSolverProblem<CrawlerEquations>> {
    let s = physics.scenario();
    let crawler = Crawler::from_physics(physics, params);
    let n = crawler.nstates();
    let l0 = crawler.geom().reference_length;
    // lambda is dimensionless; x_0 gets the same tolerance relative to L0
    let mut atol = vec![s.numerics.atol; n];
    atol[n - 1] = s.numerics.atol * l0;
    let mut p = OdeBuilder::<ReducedJacobian>::new()
        .rtol(s.numerics.rtol)
        .atol(atol)
        .h0(crawler.params.initial_step)
        .build_from_eqn(CrawlerEquations::new(crawler))
        .map_err(crate::error::SimulationError::from)?;
    p.ode_options.max_number_timesteps = step_budget(s);
    Ok(p)
}

/// The run's time-step budget: `numerics.max_steps` per cycle, so that a long run is not
/// refused for its length (a 1200-cycle default run takes about 222 000 steps).
pub fn step_budget(s: &Scenario) -> usize {
    s.numerics
        .max_steps
        .saturating_mul(s.schedule.cycles.max(1) as usize)
}

/// What to try after a solver failure: never the setting already in use.
fn failure_hint(s: &Scenario, reason: &str) -> String {
    let n = &s.numerics;
    let mut tries = Vec::new();
    // a step size collapsing under a tiny absolute tolerance: x_0 starts at 0, so its
    // tolerance is atol L0 alone (docs/model.md §11)
    if reason.contains("Step size is too small") && n.atol < 1e-12 {
        tries.push(format!(
            "a larger numerics.atol (now {:e}; the default is 1e-9)",
            n.atol
        ));
    }
    tries.push("a tighter numerics.rtol".to_string());
    let others: Vec<&str> = [SolverKind::Bdf, SolverKind::Esdirk34, SolverKind::TrBdf2]
        .into_iter()
        .filter(|k| *k != n.solver)
        .map(SolverKind::name)
        .collect();
    tries.push(format!("another numerics.solver ({})", others.join(" or ")));
    if !s.friction.stick.eq(&crate::scenario::StickLaw::Exact) {
        tries.push("a larger friction.v_eps".to_string());
    }
    let last = tries.pop().expect("at least two");
    format!("try {}, or {last}", tries.join(", "))
}

/// A solver failure at time `t`, located by cycle and phase of `schedule`.
pub(crate) fn solver_failure(
    method: &str,
    schedule: &crate::schedule::TemperatureSchedule,
    t: f64,
    reason: String,
    hint: &str,
) -> SimError {
    SimError::Solver {
        method: method.to_string(),
        t_min: t / 60.0,
        cycle: schedule.cycle_of(t) + 1,
        phase: schedule.phase(t).name().into(),
        reason,
        hint: hint.into(),
    }
}

/// Work to be done with the diffsol solver that `numerics.solver` names. diffsol's solvers are
/// distinct types, so the work is generic over [`OdeSolverMethod`] and [`with_solver`] makes
/// the one dispatch over [`SolverKind`] (the ordinary run and the period map use it).
pub(crate) trait SolverTask<'a> {
    type Output;
    fn run<S: OdeSolverMethod<'a, CrawlerEquations>>(
        self,
        solver: S,
    ) -> Result<Self::Output, SimError>;
}

/// Build the solver of kind `kind` on `problem` (`setup` maps its failure) and run `task` with it.
pub(crate) fn with_solver<'a, T: SolverTask<'a>>(
    kind: SolverKind,
    problem: &'a diffsol::OdeSolverProblem<CrawlerEquations>,
    setup: impl Fn(diffsol::DiffsolError) -> SimError,
    task: T,
) -> Result<T::Output, SimError> {
    match kind {
        SolverKind::Bdf => task.run(problem.bdf::<ReducedLu>().map_err(setup)?),
        SolverKind::Esdirk34 => task.run(problem.esdirk34::<ReducedLu>().map_err(setup)?),
        SolverKind::TrBdf2 => task.run(problem.tr_bdf2::<ReducedLu>().map_err(setup)?),
    }
}

/// What [`step_loop`] shows its observer after every accepted step, in this order.
pub(crate) enum LoopEvent<'e, S> {
    /// A step was accepted at `t`; the velocities there are not solved yet, and the solver's
    /// dense output covers (t_prev, t] (for samples, docs/model.md §11).
    Stepped {
        solver: &'e S,
        t: f64,
        /// The stop time being stepped to, and whether the step reached it.
        t_stop: f64,
        ended: bool,
    },
    /// The velocities at the accepted state `y`, time `t`, are solved and recorded
    /// (`eqn.inner()`); `ended` when `t` is the stop time `t_stop`.
    Accepted {
        y: &'e [f64],
        t: f64,
        t_prev: f64,
        t_stop: f64,
        ended: bool,
    },
}

/// The observer's answer to [`LoopEvent::Accepted`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Flow {
    Continue,
    /// End the integration here (e.g. the settle criterion holds).
    Finish,
}

/// How [`step_loop`] names its failures.
pub(crate) struct LoopSetup<'l> {
    pub method: &'l str,
    pub schedule: &'l crate::schedule::TemperatureSchedule,
    /// Steps after which a failing step is reported as the budget being spent, with the
    /// (reason, hint) this gives for the cycles begun.
    pub budget: usize,
    pub budget_failure: &'l dyn Fn(usize) -> (String, String),
    /// Steps per cycle: the run fails with the budget's message once its steps exceed this
    /// times the cycles begun, so that a stiff run stops in its first cycle instead of after
    /// spending the whole run's budget (docs/limits.md, "Long runs").
    pub per_cycle: Option<usize>,
    /// The hint for any other step failure, given its reason.
    pub failure_hint: &'l dyn Fn(&str) -> String,
    /// Polled before every step (Ctrl-C).
    pub stop: &'l dyn Fn() -> bool,
}

/// Step `solver` from time `t_start` through every stop time of `stops` in turn, stopping
/// exactly at each (and restarting the method there, since the forcing has a kink), solving
/// and recording the velocities at every accepted step into `y` / `eqn`, and showing each
/// step to `observe` (see [`LoopEvent`]). A failing step is mapped to the budget, an inner
/// velocity failure, or diffsol's own reason. Allocation-free per step.
pub(crate) fn step_loop<'a, S, O>(
    solver: &mut S,
    eqn: &CrawlerEquations,
    stops: &[f64],
    t_start: f64,
    y: &mut [f64],
    setup: &LoopSetup,
    observe: O,
) -> Result<(), SimError>
where
    S: OdeSolverMethod<'a, CrawlerEquations>,
    O: FnMut(LoopEvent<'_, S>) -> Result<Flow, SimError>,
{
    let mut no_events = |_: &S, _: f64, _: f64, _: &mut [f64]| Ok(None);
    step_loop_events(
        solver,
        eqn,
        stops,
        t_start,
        y,
        setup,
        &mut no_events,
        observe,
    )
    .map(|_| ())
}

/// The event detector of [`step_loop_events`]: (solver, t_prev, t, state at t) to the event
/// time, if any, the state at the event written into the slice.
pub(crate) type EventDetector<'d, S> =
    dyn FnMut(&S, f64, f64, &mut [f64]) -> Result<Option<f64>, SimError> + 'd;

/// How [`step_loop_events`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LoopEnd {
    /// Every stop time was reached.
    Stops,
    /// The observer answered [`Flow::Finish`].
    Finished,
    /// The event detector found an event at this time; the solver was reset to it.
    Event(f64),
}

/// [`step_loop`] with an event detector: after every accepted step in (t_prev, t] (state `y`
/// at t), `detect(solver, t_prev, t, y)` may return an event time te in [t_prev, t], having
/// written the state at te (from the dense output) into `y`. The step is then cut at te: the
/// observer sees it as a step ending at te (`ended`, its samples up to te), the solver's state
/// is reset to (te, y, dy) and the loop returns [`LoopEnd::Event`] (docs/model.md §13).
#[allow(clippy::too_many_arguments)]
pub(crate) fn step_loop_events<'a, S, O>(
    solver: &mut S,
    eqn: &CrawlerEquations,
    stops: &[f64],
    t_start: f64,
    y: &mut [f64],
    setup: &LoopSetup,
    detect: &mut EventDetector<'_, S>,
    mut observe: O,
) -> Result<LoopEnd, SimError>
where
    S: OdeSolverMethod<'a, CrawlerEquations>,
    O: FnMut(LoopEvent<'_, S>) -> Result<Flow, SimError>,
{
    let schedule = setup.schedule;
    let fail = |t: f64, reason: String, hint: &str| {
        solver_failure(setup.method, schedule, t, reason, hint)
    };
    let mut t_prev = t_start;
    for &t_stop in stops {
        solver
            .set_stop_time(t_stop)
            .map_err(|e| fail(t_prev, e.to_string(), "could not set the stop time"))?;
        loop {
            if (setup.stop)() {
                return Err(SimError::Interrupted {
                    t_min: t_prev / 60.0,
                    cycle: schedule.cycle_of(t_prev) + 1,
                });
            }
            let reason = solver.step().map_err(|e| {
                let steps = solver.get_statistics().number_of_steps;
                let inner_failure = eqn.take_failure();
                if steps >= setup.budget {
                    let (why, hint) = (setup.budget_failure)(schedule.cycle_of(t_prev) + 1);
                    fail(t_prev, why, &hint)
                } else {
                    let why = match inner_failure {
                        Some((t, VelocityError::Inadmissible)) => format!(
                            "{e}; the gel was driven to an inadmissible state (phi >= 1) at t = {:.3} min",
                            t / 60.0
                        ),
                        Some((t, ve)) => format!("{e}; velocity solve at t = {:.3} min: {ve}", t / 60.0),
                        None => e.to_string(),
                    };
                    let hint = (setup.failure_hint)(&why);
                    fail(t_prev, why, &hint)
                }
            })?;
            let (t, ended) = {
                let st = solver.state();
                y.copy_from_slice(st.y.inner().as_slice());
                (st.t, matches!(reason, OdeSolverStopReason::TstopReached))
            };
            eqn.take_failure(); // failures inside rejected attempts are not errors
            let event = detect(solver, t_prev, t, y)?;
            let (t, ended) = match event {
                Some(te) => (te, true),
                None => (t, ended),
            };
            observe(LoopEvent::Stepped {
                solver,
                t,
                t_stop,
                ended,
            })?;
            eqn.solve_at(y, t).map_err(|e| {
                fail(
                    t,
                    e.to_string(),
                    "the velocity solve at an accepted step failed",
                )
            })?;
            eqn.record_accepted(t);
            if event.is_some() {
                // restart the integration at the event's state (as the period map does)
                let st = solver.state_mut();
                st.y.inner_mut().as_mut_slice().copy_from_slice(y);
                eqn.crawler
                    .rates(&eqn.inner().v, st.dy.inner_mut().as_mut_slice());
                *st.t = t;
            }
            if let Some(n) = setup.per_cycle {
                let steps = solver.get_statistics().number_of_steps;
                let begun = schedule.cycle_of(t) + 1;
                if steps > n.saturating_mul(begun) {
                    let (why, hint) = (setup.budget_failure)(begun);
                    return Err(fail(t, why, &hint));
                }
            }
            let flow = observe(LoopEvent::Accepted {
                y,
                t,
                t_prev,
                t_stop,
                ended,
            })?;
            t_prev = t;
            if flow == Flow::Finish {
                return Ok(LoopEnd::Finished);
            }
            if let Some(te) = event {
                return Ok(LoopEnd::Event(te));
            }
            if ended {
                break;
            }
        }
        // the forcing has a kink here: restart the method at order one
        let _ = solver.state_mut();
    }
    Ok(LoopEnd::Stops)
}

/// Run a scenario to the end. `stop` is polled between steps (for Ctrl-C).
pub fn run(
    s: &Scenario,
    observer: &mut dyn StepObserver,
    stop: &dyn Fn() -> bool,
) -> Result<RunResult, SimError> {
    run_physics(&Physics::new(s), observer, stop)
}

/// [`run`] of a scenario whose physics is already resolved (the bundle carries its scenario),
/// so that a caller that also needs the bundle (a sweep row, a comparison) resolves it once.
/// The solver's knobs are the scenario's (`[numerics]`, [`crate::scenario::Numerics::parameters`]).
pub fn run_physics(
    physics: &Physics,
    observer: &mut dyn StepObserver,
    stop: &dyn Fn() -> bool,
) -> Result<RunResult, SimError> {
    let params = physics.scenario().numerics.parameters;
    run_with_parameters(physics, params, observer, stop)
}

/// [`run_physics`] with the velocity solve's and the integrator's knobs `params` instead of
/// the scenario's (docs/model.md §11).
pub fn run_with_parameters(
    physics: &Physics,
    params: SolverParameters,
    observer: &mut dyn StepObserver,
    stop: &dyn Fn() -> bool,
) -> Result<RunResult, SimError> {
    let s = physics.scenario();
    let problem = problem_of(physics, params).map_err(|e| SimError::Solver {
        method: s.numerics.solver.name().into(),
        t_min: 0.0,
        cycle: 1,
        phase: Phase::Swell.name().into(),
        reason: e.to_string(),
        hint: "could not set up the problem".into(),
    })?;
    let start = Instant::now();
    let setup_error = |e: diffsol::DiffsolError| SimError::Solver {
        method: s.numerics.solver.name().into(),
        t_min: 0.0,
        cycle: 1,
        phase: Phase::Swell.name().into(),
        reason: e.to_string(),
        hint: "the initial state could not be set up".into(),
    };
    with_solver(
        s.numerics.solver,
        &problem,
        setup_error,
        Integrate {
            s,
            physics,
            problem: &problem,
            observer,
            stop,
            start,
        },
    )
}

/// [`integrate`] as a [`SolverTask`].
struct Integrate<'a, 'r> {
    s: &'r Scenario,
    physics: &'r Physics,
    problem: &'a diffsol::OdeSolverProblem<CrawlerEquations>,
    observer: &'r mut dyn StepObserver,
    stop: &'r dyn Fn() -> bool,
    start: Instant,
}

impl<'a> SolverTask<'a> for Integrate<'a, '_> {
    type Output = RunResult;
    fn run<S: OdeSolverMethod<'a, CrawlerEquations>>(
        self,
        solver: S,
    ) -> Result<RunResult, SimError> {
        integrate(
            self.s,
            self.physics,
            self.problem,
            solver,
            self.observer,
            self.stop,
            self.start,
        )
    }
}

/// Whether the accepted step ending at the stop time `t_stop` (`ended`) ends a cycle: a cycle
/// ends exactly at a breakpoint that is a multiple of the period, after `cycles_done` cycles.
fn ends_cycle(ended: bool, t_stop: f64, period: f64, cycles_done: usize, tol: f64) -> bool {
    ended
        && (t_stop / period).round() as usize > cycles_done
        && ((t_stop / period) - (t_stop / period).round()).abs() < tol
}

/// What the sampler and the step observers of [`integrate`] share: the equations, the
/// schedule, and how failures are named.
struct Stepping<'c> {
    eqn: &'c CrawlerEquations,
    crawler: &'c Crawler,
    schedule: &'c crate::schedule::TemperatureSchedule,
    method: &'c str,
    /// The stick threshold's velocity scale ([`stick_scale`]).
    v_eps: f64,
    end: f64,
}

impl Stepping<'_> {
    fn fail(&self, t: f64, reason: String, hint: &str) -> SimError {
        solver_failure(self.method, self.schedule, t, reason, hint)
    }
    fn snapshot<'s>(&self, t: f64, y: &'s [f64], v: &'s [f64]) -> Snapshot<'s> {
        let n = self.crawler.n();
        Snapshot {
            t,
            lambda: &y[..n],
            x0: y[n],
            v,
            dx: self.crawler.mesh.dx,
            v_eps: self.v_eps,
        }
    }
}

/// Fixed-interval sampling: a sample at t = k * dt (k = 0, 1, ...) in each accepted step's
/// (t_prev, t], interpolated from the solver's dense output, its velocities solved detached from
/// the integrator's (`SampleSolve`), so sampling cannot change the steps taken (docs/model.md
/// §11, Sampling). Allocation-free per sample.
///
/// The cycle-end relabelling lives here, once: the samples at the end time of a step that ends
/// a cycle are held until that cycle's record exists ([`Sampler::release`]), and shown as
/// belonging to the cycle that ends (its phase, its cycle, its step as the last step).
struct Sampler {
    dt: f64,
    next: f64,
    done: usize,
    /// The state and velocities of the last sample solved.
    t: f64,
    y: Vec<f64>,
    buf: diffsol::NalgebraVec<f64>,
    aps: Vec<AnchorPoint>,
    solve: crate::model::equations::SampleSolve,
    /// How many samples (all at the same instant, the step's end) are held for the cycle end.
    held: usize,
}

impl Sampler {
    fn new(dt: f64, y0: &[f64], n: usize) -> Sampler {
        Sampler {
            dt,
            next: f64::INFINITY,
            done: 0,
            t: 0.0,
            y: y0.to_vec(),
            buf: diffsol::NalgebraVec::from_vec(y0.to_vec(), diffsol::NalgebraContext::default()),
            aps: Vec::new(),
            solve: crate::model::equations::SampleSolve::new(n),
            held: 0,
        }
    }

    /// Shows the last sample solved to `observer`, in `phase` and `cycle` (0-based).
    fn emit(
        &mut self,
        ctx: &Stepping,
        observer: &mut dyn StepObserver,
        phase: Phase,
        cycle: usize,
        last_cycle: Option<&CycleRecord>,
    ) -> Result<(), SimError> {
        let ts = self.t;
        let snap = ctx.snapshot(ts, &self.y, &self.solve.v);
        snap.anchor_points(&mut self.aps);
        let sample = Sample {
            snapshot: snap,
            phase,
            cycle,
            bath_temperature: ctx.schedule.bath(ts),
            gel_temperature: ctx.schedule.gel(ts),
            anchor_points: &self.aps,
            coefficients: &self.solve.ws.coef,
            crawler: ctx.crawler,
            last_cycle,
        };
        observer.sample(&sample).map_err(|e| SimError::Observer {
            t_min: ts / 60.0,
            source: Box::new(e),
        })
    }

    /// Shows the last sample solved in the phase and cycle the schedule gives its instant.
    fn emit_scheduled(
        &mut self,
        ctx: &Stepping,
        observer: &mut dyn StepObserver,
        last_cycle: Option<&CycleRecord>,
    ) -> Result<(), SimError> {
        let mid = self.t.max(1e-9);
        let (phase, cycle) = (ctx.schedule.phase(mid), ctx.schedule.cycle_of(mid));
        self.emit(ctx, observer, phase, cycle, last_cycle)
    }

    /// The sample at t = 0, of the initial state `y`.
    fn start(
        &mut self,
        ctx: &Stepping,
        y: &[f64],
        observer: &mut dyn StepObserver,
    ) -> Result<(), SimError> {
        ctx.eqn
            .solve_sample(y, 0.0, &mut self.solve)
            .map_err(|e| ctx.fail(0.0, e.to_string(), "the velocity solve at a sample failed"))?;
        self.t = 0.0;
        self.emit_scheduled(ctx, observer, None)?;
        self.done = 1;
        self.next = self.dt;
        Ok(())
    }

    /// The samples in (t_prev, t] of the step just accepted at `t` (the solver's interpolant
    /// covers it; the integrator's velocities at `t` are not solved yet). When the step ends a
    /// cycle (`ends_cycle`), those at `t` itself are held for [`Sampler::release`].
    #[allow(clippy::too_many_arguments)]
    fn step<'a, S: OdeSolverMethod<'a, CrawlerEquations>>(
        &mut self,
        ctx: &Stepping,
        solver: &S,
        t: f64,
        ends_cycle: bool,
        tol: f64,
        last_cycle: Option<&CycleRecord>,
        observer: &mut dyn StepObserver,
        stop: &dyn Fn() -> bool,
    ) -> Result<(), SimError> {
        while self.next <= t * (1.0 + tol) && self.next <= ctx.end * (1.0 + tol) {
            // one step may hold millions of samples at a tiny interval
            if stop() {
                return Err(SimError::Interrupted {
                    t_min: self.next / 60.0,
                    cycle: ctx.schedule.cycle_of(self.next) + 1,
                });
            }
            let ts = self.next.min(t);
            // every sample at `t` of one step is the same state with the same warm start,
            // hence the same numbers: the first is solved, the others counted
            if !(self.held > 0 && ts == t) {
                solver.interpolate_inplace(ts, &mut self.buf).map_err(|e| {
                    ctx.fail(ts, e.to_string(), "interpolation for sampling failed")
                })?;
                self.y.copy_from_slice(self.buf.inner().as_slice());
                ctx.eqn
                    .solve_sample(&self.y, ts, &mut self.solve)
                    .map_err(|e| {
                        ctx.fail(ts, e.to_string(), "the velocity solve at a sample failed")
                    })?;
                self.t = ts;
            }
            if ends_cycle && ts == t {
                self.held += 1;
            } else {
                self.emit_scheduled(ctx, observer, last_cycle)?;
            }
            self.done += 1;
            self.next = self.done as f64 * self.dt;
        }
        Ok(())
    }

    /// Shows the samples held at the end of a cycle as the ending cycle's: in its `phase` and
    /// `cycle`, with its record `finished` as the last cycle.
    fn release(
        &mut self,
        ctx: &Stepping,
        phase: Phase,
        cycle: usize,
        finished: Option<&CycleRecord>,
        observer: &mut dyn StepObserver,
    ) -> Result<(), SimError> {
        for _ in 0..std::mem::take(&mut self.held) {
            self.emit(ctx, observer, phase, cycle, finished)?;
        }
        Ok(())
    }
}

/// The observers of the accepted steps in [`integrate`]: the force-residual check, the cycle
/// tracker (steps, anchor points, locking evidence) and the settle criterion.
struct Cycles {
    tracker: CycleTracker,
    settle: SettleEvidence,
    /// The velocities of the accepted step.
    v: Vec<f64>,
    residual: Vec<f64>,
    max_residual: f64,
    done: usize,
    period: f64,
    l0: f64,
}

impl Cycles {
    /// Observes the accepted step at `t` (after `t_prev`; the velocities in `eqn.inner()`);
    /// `ends_cycle` closes a cycle there. Returns whether the settle criterion stops the run.
    fn accept(
        &mut self,
        ctx: &Stepping,
        y: &[f64],
        t: f64,
        phase: Phase,
        ends_cycle: bool,
    ) -> bool {
        let crawler = ctx.crawler;
        let inner = ctx.eqn.inner();
        self.v.copy_from_slice(&inner.v);
        crawler.force_residual(&inner.ws.coef, &self.v, &mut self.residual);
        let scale = Crawler::force_scale(&inner.ws.coef).max(f64::MIN_POSITIVE);
        let r = self.residual.iter().fold(0.0f64, |m, g| m.max(g.abs())) / scale;
        self.max_residual = self.max_residual.max(r);
        let snap = ctx.snapshot(t, y, &self.v);
        self.tracker.observe(&snap, phase);
        if !ends_cycle {
            return false;
        }
        self.tracker.end_cycle(&snap);
        if let Some(rec) = self.tracker.cycles.last_mut() {
            let waveform = &crawler.physics.scenario().schedule.waveform;
            (rec.cold_s, rec.hot_s) = ctx.schedule.phase_durations(self.done, waveform);
            rec.timed_out = ctx.schedule.cycle_timed_out(self.done);
            if !matches!(waveform, crate::scenario::Waveform::Square { .. }) {
                // a sine's or a table's phases follow the bath, not a schedule's cold and hot
                // phases from a cycle's start: not timed (docs/model.md §8)
                (rec.swell_time_s, rec.deswell_time_s) = (None, None);
            }
        }
        self.done += 1;
        // the settle criterion as a stop condition (schedule.settle_rtol)
        self.settle.end_cycle(&self.tracker.cycles, self.l0) && self.settle.stop_when_settled
    }
}

/// The protocol schedule's event search (docs/model.md §13) over one phase: after the ramp,
/// the cold phase ends at the first root of g = dL/dt - f max(dL/dt so far in the phase)
/// (with a positive maximum), the hot phase at the first downward crossing of L = L0. Roots
/// are bracketed by two accepted steps and located on the solver's dense output by the
/// Illinois method to `tol` in time. dL/dt = v_N - v_0 needs the velocity solve at the
/// interpolated state (detached from the integrator's, as a sample's); L = dX sum(lambda)
/// only the state. Allocation-free per step.
struct EventSearch<'c> {
    eqn: &'c CrawlerEquations,
    f: f64,
    tol: f64,
    t_ramp: f64,
    l0: f64,
    phase: Phase,
    ramp_end: f64,
    /// The largest dL/dt at the accepted steps of the cold phase so far.
    max_rate: f64,
    /// g at the last accepted step.
    g_prev: f64,
    solve: crate::model::equations::SampleSolve,
    buf: diffsol::NalgebraVec<f64>,
    yb: Vec<f64>,
}

impl<'c> EventSearch<'c> {
    fn new(
        eqn: &'c CrawlerEquations,
        clock: &crate::schedule::ProtocolClock,
        tol: f64,
    ) -> EventSearch<'c> {
        let crawler = &eqn.crawler;
        let n = crawler.n();
        let t_ramp = match crawler.physics.scenario().schedule.waveform {
            crate::scenario::Waveform::Square { t_ramp, .. } => t_ramp,
            _ => 0.0,
        };
        EventSearch {
            eqn,
            f: clock.swell_fraction,
            tol,
            t_ramp,
            l0: crawler.geom().reference_length,
            phase: Phase::Swell,
            ramp_end: 0.0,
            max_rate: f64::NEG_INFINITY,
            g_prev: f64::NAN,
            solve: crate::model::equations::SampleSolve::new(n),
            buf: diffsol::NalgebraVec::from_vec(
                vec![0.0; n + 1],
                diffsol::NalgebraContext::default(),
            ),
            yb: vec![0.0; n + 1],
        }
    }

    fn fail(&self, t: f64, reason: String) -> SimError {
        let schedule = self.eqn.crawler.schedule();
        SimError::Protocol {
            t_min: t / 60.0,
            cycle: schedule.cycle_of(t) + 1,
            phase: schedule.phase(t).name().into(),
            reason,
        }
    }

    fn length(&self, y: &[f64]) -> f64 {
        let n = self.eqn.crawler.n();
        self.eqn.crawler.mesh.dx * y[..n].iter().sum::<f64>()
    }

    /// dL/dt = v_N - v_0 at (y, t).
    fn rate(&mut self, y: &[f64], t: f64) -> Result<f64, SimError> {
        self.eqn.solve_sample(y, t, &mut self.solve).map_err(|e| {
            self.fail(
                t,
                format!("the velocity solve of the event search failed: {e}"),
            )
        })?;
        let n = self.eqn.crawler.n();
        Ok(self.solve.v[n] - self.solve.v[0])
    }

    /// The event function at (y, t) with the running maximum `max_rate` (cold phase).
    fn g(&mut self, y: &[f64], t: f64, max_rate: f64) -> Result<f64, SimError> {
        Ok(match self.phase {
            Phase::Swell => {
                let r = self.rate(y, t)?;
                r - self.f * max_rate.max(r)
            }
            Phase::Deswell => self.length(y) - self.l0,
        })
    }

    /// Starts the search of a phase beginning at `t0` in state `y0`.
    fn begin(&mut self, phase: Phase, t0: f64, y0: &[f64]) -> Result<(), SimError> {
        self.phase = phase;
        self.ramp_end = t0 + self.t_ramp;
        self.max_rate = f64::NEG_INFINITY;
        if phase == Phase::Swell {
            self.max_rate = self.rate(y0, t0)?;
        }
        self.g_prev = self.g(y0, t0, self.max_rate)?;
        Ok(())
    }

    /// Whether g marks the event: at or below zero, and in the cold phase after some swelling.
    fn fires(&self, g: f64, max_rate: f64) -> bool {
        g <= 0.0 && (self.phase == Phase::Deswell || max_rate > 0.0)
    }

    /// The event in the accepted step (t_prev, t] (state `y` at t), if any; then `y` holds the
    /// state at the event.
    fn detect<'a, S: OdeSolverMethod<'a, CrawlerEquations>>(
        &mut self,
        solver: &S,
        t_prev: f64,
        t: f64,
        y: &mut [f64],
    ) -> Result<Option<f64>, SimError> {
        if t < self.ramp_end {
            if self.phase == Phase::Swell {
                let r = self.rate(y, t)?;
                self.max_rate = self.max_rate.max(r);
            }
            return Ok(None);
        }
        let m_prev = self.max_rate;
        let g = self.g(y, t, m_prev)?;
        if self.phase == Phase::Swell {
            let n = self.eqn.crawler.n();
            self.max_rate = self.max_rate.max(self.solve.v[n] - self.solve.v[0]);
        }
        let g_prev = std::mem::replace(&mut self.g_prev, g);
        if !self.fires(g, self.max_rate) {
            return Ok(None);
        }
        // at the ramp's end (the step stopped there) or with no sign change to bracket: the
        // event is this step's end
        if t_prev < self.ramp_end || g_prev.is_nan() || g_prev <= 0.0 {
            return Ok(Some(t));
        }
        // Illinois on [a, b] with g(a) > 0 >= g(b); the state at b is kept
        let (mut a, mut fa, mut b, mut fb) = (t_prev, g_prev, t, g);
        let mut side = 0i8;
        let mut iterations = 0;
        while b - a > self.tol && iterations < 200 {
            iterations += 1;
            let mut c = b - fb * (b - a) / (fb - fa);
            if !(c > a && c < b) || iterations % 8 == 0 {
                c = 0.5 * (a + b); // a safeguard against a stalled secant
            }
            solver.interpolate_inplace(c, &mut self.buf).map_err(|e| {
                self.fail(c, format!("interpolation for the event search failed: {e}"))
            })?;
            self.yb.copy_from_slice(self.buf.inner().as_slice());
            let yb = std::mem::take(&mut self.yb);
            let fc = self.g(&yb, c, m_prev);
            self.yb = yb;
            let fc = fc?;
            if fc <= 0.0 {
                b = c;
                fb = fc;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                a = c;
                fa = fc;
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
        }
        if b < t {
            solver.interpolate_inplace(b, &mut self.buf).map_err(|e| {
                self.fail(b, format!("interpolation for the event search failed: {e}"))
            })?;
            y.copy_from_slice(self.buf.inner().as_slice());
        }
        Ok(Some(b))
    }

    /// The guard's error: the phase of 0-based `cycle` reached `schedule.max_phase` (at
    /// `guard`, state `y`) without its event.
    fn not_reached(&mut self, cycle: usize, phase: Phase, guard: f64, y: &[f64]) -> SimError {
        let s = self.eqn.crawler.physics.scenario();
        let max_phase = s.schedule.protocol.map_or(f64::NAN, |p| p.max_phase);
        let what = match phase {
            Phase::Swell => {
                let rate = self.rate(y, guard).unwrap_or(f64::NAN);
                format!(
                    "the maximum swelling was not reached (dL/dt = {:.3e} m/s, the largest so far \
                     {:.3e} m/s: the event needs dL/dt <= {} of it)",
                    rate, self.max_rate, self.f
                )
            }
            Phase::Deswell => format!(
                "the length did not come back down to L0 = {:.4} cm (L = {:.4} cm)",
                self.l0 * 100.0,
                self.length(y) * 100.0
            ),
        };
        SimError::Protocol {
            t_min: guard / 60.0,
            cycle: cycle + 1,
            phase: phase.name().into(),
            reason: format!(
                "the {} phase of cycle {} lasted schedule.max_phase = {:.4} min and {what}; a \
                 locked or over-confined crawler, or a gel too slow for the guard (raise \
                 schedule.max_phase)",
                match phase {
                    Phase::Swell => "cold",
                    Phase::Deswell => "hot",
                },
                cycle + 1,
                max_phase / 60.0,
            ),
        }
    }
}

fn integrate<'a, S: OdeSolverMethod<'a, CrawlerEquations>>(
    s: &Scenario,
    physics: &Physics,
    problem: &'a diffsol::OdeSolverProblem<CrawlerEquations>,
    mut solver: S,
    observer: &mut dyn StepObserver,
    stop: &dyn Fn() -> bool,
    start: Instant,
) -> Result<RunResult, SimError> {
    let eqn = &problem.eqn;
    let crawler = &eqn.crawler;
    let schedule = crawler.schedule();
    let n = crawler.n();
    let method = s.numerics.solver.name().to_string();
    let mut y = crawler.initial_state();
    let params = crawler.params;
    let ctx = Stepping {
        eqn,
        crawler,
        schedule,
        method: &method,
        // the observers' stick threshold STICK_FACTOR v_eps, v_eps capped by the characteristic
        // sliding speed (crate::observe::STICK_FACTOR); the exact law's stuck nodes are exactly
        // at rest (v = 0, from the active set of model::coulomb)
        v_eps: stick_scale(physics),
        end: schedule.end(),
    };

    if schedule.protocol().is_some() {
        schedule.reset_protocol();
        protocol_feasible(physics)?;
    }
    // consistent initial velocities from the convex solve at t = 0
    eqn.solve_at(&y, 0.0)
        .map_err(|e| ctx.fail(0.0, e.to_string(), "the initial velocity solve failed"))?;
    eqn.record_accepted(0.0);
    let v = eqn.inner().v.clone();
    let mut cycles = Cycles {
        tracker: CycleTracker::new(&ctx.snapshot(0.0, &y, &v)),
        settle: SettleEvidence::new(
            s.schedule.settle_rtol.unwrap_or(DEFAULT_SETTLE_RTOL),
            s.schedule.settle_rtol.is_some(),
        ),
        v,
        residual: vec![0.0; n + 1],
        max_residual: 0.0,
        done: 0,
        period: schedule.period(),
        l0: crawler.geom().reference_length,
    };
    let mut sampler = match observer.sample_interval().filter(|d| *d > 0.0) {
        Some(dt) => {
            let mut sampler = Sampler::new(dt, &y, n);
            sampler.start(&ctx, &y, observer)?;
            Some(sampler)
        }
        None => None,
    };

    let budget_failure = |begun: usize| {
        (
            format!(
                "reached the budget of {} time steps by cycle {begun} (numerics.max_steps = {} \
                 per cycle)",
                s.numerics.max_steps.saturating_mul(begun),
                s.numerics.max_steps
            ),
            "raise numerics.max_steps (e.g. --set numerics.max_steps=1000000) or loosen numerics.rtol"
                .to_string(),
        )
    };
    let failure_hint = |why: &str| failure_hint(s, why);
    let setup = LoopSetup {
        method: &method,
        schedule,
        budget: step_budget(s),
        budget_failure: &budget_failure,
        per_cycle: Some(s.numerics.max_steps),
        failure_hint: &failure_hint,
        stop,
    };
    // under the protocol, the phase the last event switched to (read by the cycle ends)
    let fired: std::cell::Cell<Option<Phase>> = std::cell::Cell::new(None);
    let protocol = schedule.protocol();
    let mut observe = |event: LoopEvent<'_, S>| match event {
        LoopEvent::Stepped {
            solver,
            t,
            t_stop,
            ended,
        } => {
            if let Some(sampler) = &mut sampler {
                let ends = match protocol {
                    Some(_) => fired.get() == Some(Phase::Swell),
                    None => ends_cycle(
                        ended,
                        t_stop,
                        cycles.period,
                        cycles.done,
                        params.cycle_end_tol,
                    ),
                };
                sampler.step(
                    &ctx,
                    solver,
                    t,
                    ends,
                    params.sample_time_tol,
                    cycles.tracker.cycles.last(),
                    observer,
                    stop,
                )?;
            }
            Ok(Flow::Continue)
        }
        LoopEvent::Accepted {
            y,
            t,
            t_prev,
            t_stop,
            ended,
        } => {
            let mid = 0.5 * (t_prev + t);
            let phase = schedule.phase(mid);
            let cycle = schedule.cycle_of(mid);
            let ends = match protocol {
                Some(_) => fired.take() == Some(Phase::Swell),
                None => ends_cycle(
                    ended,
                    t_stop,
                    cycles.period,
                    cycles.done,
                    params.cycle_end_tol,
                ),
            };
            let settled_stop = cycles.accept(&ctx, y, t, phase, ends);
            let last_cycle = cycles.tracker.cycles.last();
            if let Some(sampler) = &mut sampler {
                sampler.release(&ctx, phase, cycle, last_cycle, observer)?;
            }
            let inner = eqn.inner();
            let event = StepEvent {
                snapshot: ctx.snapshot(t, y, &cycles.v),
                phase,
                cycle,
                bath_temperature: schedule.bath(t),
                gel_temperature: schedule.gel(t),
                anchor_points: cycles.tracker.last_anchor_points(),
                coefficients: &inner.ws.coef,
                crawler,
                finished_cycle: if ends { last_cycle } else { None },
                last_cycle,
            };
            observer.step(&event).map_err(|e| SimError::Observer {
                t_min: t / 60.0,
                source: Box::new(e),
            })?;
            Ok(if settled_stop {
                Flow::Finish
            } else {
                Flow::Continue
            })
        }
    };
    match protocol {
        None => {
            step_loop(
                &mut solver,
                eqn,
                schedule.breakpoints(),
                0.0,
                &mut y,
                &setup,
                &mut observe,
            )?;
        }
        Some(clock) => {
            protocol_loop(
                &mut solver,
                eqn,
                clock,
                params.event_time_tol,
                schedule.cycles() as usize,
                &mut y,
                &setup,
                &fired,
                &mut observe,
            )?;
        }
    }

    let stats = solver.get_statistics();
    let inner = eqn.inner();
    let solver_stats = Counters {
        method: method.clone(),
        steps: stats.number_of_steps,
        linear_solver_setups: stats.number_of_linear_solver_setups,
        newton_iterations: stats.number_of_nonlinear_solver_iterations,
        error_test_failures: stats.number_of_error_test_failures,
        newton_failures: stats.number_of_nonlinear_solver_fails,
        max_force_residual: cycles.max_residual,
        wall_time_s: start.elapsed().as_secs_f64(),
        ..inner.counters.clone()
    };
    drop(inner);
    Ok(summarise(
        s,
        physics,
        cycles.tracker,
        cycles.settle,
        solver_stats,
    ))
}

/// The protocol schedule's cycles (docs/model.md §13), from the cycle start at t = 0 in state
/// `y` (the bath hot, ramping to cold): each phase is stepped through its ramp's end and its
/// guard (`schedule.max_phase`) by [`step_loop_events`] with the [`EventSearch`] of the phase,
/// and its event switches the bath (`switch_protocol`, `fired` set to the phase switched to).
/// The one event loop of the ordinary run and of the periodic solver's period map
/// (docs/periodic.md). Returns the end time of the last of `cycles` cycles (its return to L0),
/// or None when the observer finished the run early; a phase that reaches its guard without
/// its event is the guard's error, or under `schedule.on_timeout = "switch"` ends there (the
/// switch flagged timed out).
#[allow(clippy::too_many_arguments)]
pub(crate) fn protocol_loop<'a, S, O>(
    solver: &mut S,
    eqn: &CrawlerEquations,
    clock: &crate::schedule::ProtocolClock,
    event_time_tol: f64,
    cycles: usize,
    y: &mut [f64],
    setup: &LoopSetup,
    fired: &std::cell::Cell<Option<Phase>>,
    mut observe: O,
) -> Result<Option<f64>, SimError>
where
    S: OdeSolverMethod<'a, CrawlerEquations>,
    O: FnMut(LoopEvent<'_, S>) -> Result<Flow, SimError>,
{
    let schedule = setup.schedule;
    let mut search = EventSearch::new(eqn, clock, event_time_tol);
    let switch = clock.on_timeout == crate::scenario::OnTimeout::Switch;
    let mut t0 = 0.0;
    for cycle in 0..cycles {
        for phase in [Phase::Swell, Phase::Deswell] {
            search.begin(phase, t0, y)?;
            let ramp_end = t0 + search.t_ramp;
            let guard = t0 + clock.max_phase;
            let two = [ramp_end, guard];
            let stops: &[f64] = if ramp_end > t0 { &two } else { &two[1..] };
            let mut detect = |solver: &S, t_prev: f64, t: f64, y: &mut [f64]| {
                // the event, or under schedule.on_timeout = "switch" the guard itself (the
                // integrator stops exactly there): the phase ends at max_phase, flagged
                let te = match search.detect(solver, t_prev, t, y)? {
                    Some(te) => Some((te, false)),
                    None if switch && t >= guard => Some((t, true)),
                    None => None,
                };
                if let Some((te, timed_out)) = te {
                    let next = match phase {
                        Phase::Swell => Phase::Deswell,
                        Phase::Deswell => Phase::Swell,
                    };
                    schedule.switch_protocol(te, next, timed_out);
                    fired.set(Some(next));
                }
                Ok(te.map(|(te, _)| te))
            };
            match step_loop_events(solver, eqn, stops, t0, y, setup, &mut detect, &mut observe)? {
                LoopEnd::Event(te) => t0 = te,
                LoopEnd::Finished => return Ok(None),
                LoopEnd::Stops => {
                    return Err(search.not_reached(cycle, phase, guard, y));
                }
            }
        }
    }
    Ok(Some(t0))
}

/// The protocol's targets from the free equilibria, before running (docs/model.md §13): the
/// cold state must be longer than L0 (eps_S > 0: something to swell) and the hot state shorter
/// (eps_C < 0: the return to L0 is a downward crossing).
pub(crate) fn protocol_feasible(physics: &Physics) -> Result<(), SimError> {
    let (eps_s, eps_c) = (physics.eps_swollen(), physics.eps_collapsed());
    let refuse = |phase: Phase, reason: String| SimError::Protocol {
        t_min: 0.0,
        cycle: 1,
        phase: phase.name().into(),
        reason,
    };
    if eps_s.is_nan() || eps_s <= 0.0 {
        return Err(refuse(
            Phase::Swell,
            format!(
                "nothing to swell: the cold free equilibrium has eps_S = {eps_s:.4} <= 0 (the \
                 gel at the cold temperature is not longer than L0), so the maximum swelling \
                 would never come; schedule.mode = \"protocol\" needs eps_S > 0 (e.g. \
                 confinement c < 1)"
            ),
        ));
    }
    if eps_c.is_nan() || eps_c >= 0.0 {
        return Err(refuse(
            Phase::Deswell,
            format!(
                "the hot free equilibrium has eps_C = {eps_c:.4} >= 0 (the hot gel is not \
                 shorter than L0), so the length would never come back down to L0; \
                 schedule.mode = \"protocol\" needs eps_C < 0"
            ),
        ));
    }
    Ok(())
}

/// The velocity scale of the stuck test (crate::observe::STICK_FACTOR): 0 for the exact law,
/// else v_eps capped at V_EPS_WARN_FRACTION L0 eps_S / tau_swell.
fn stick_scale(physics: &Physics) -> f64 {
    match physics.wall.stick {
        Stick::Exact => 0.0,
        Stick::Regularised { v_eps } => v_eps.min(
            crate::derived::V_EPS_WARN_FRACTION
                * crate::derived::characteristic_sliding_speed(physics),
        ),
    }
}

fn summarise(
    s: &Scenario,
    physics: &Physics,
    tracker: CycleTracker,
    settle: SettleEvidence,
    solver: Counters,
) -> RunResult {
    let derived = Derived::from_physics(physics);
    let centres = tracker.centre_history();
    let mean_step = least_squares_slope(centres);
    // cycles 2..n only: the first cycle is transient (docs/model.md §8)
    let steady = if centres.len() >= 3 {
        least_squares_slope(&centres[1..])
    } else {
        None
    };
    let steady_note = (centres.len() < 3).then(|| {
        format!(
            "a {}-cycle run has no steady cycles (the steady step and speed use cycles 2..n; \
             the first starts from the non-periodic reference state): run at least 2 cycles",
            centres.len().saturating_sub(1)
        )
    });
    let cycles = tracker.cycles.clone();
    // under the protocol the period varies (docs/model.md §13): period_s is the mean cycle
    // duration, the speed the least-squares slope of the cycle-end centre against the
    // cycle-end time over cycles 2..n; fixed mode keeps step / period
    let protocol = s.schedule.protocol.is_some();
    let period = match cycles.last() {
        Some(last) if protocol => last.end_s / cycles.len() as f64,
        _ => s.schedule.period(),
    };
    let speed = match protocol {
        false => steady.map(|x| x / period),
        true if cycles.len() >= 2 => {
            let points: Vec<(f64, f64)> = cycles.iter().map(|c| (c.end_s, c.centre_m)).collect();
            least_squares_slope_xy(&points)
        }
        true => None,
    };
    let last_duration = match cycles.as_slice() {
        [.., a, b] if protocol => b.end_s - a.end_s,
        [b] if protocol => b.end_s,
        _ => period,
    };
    let l0 = derived.reference_length_m;
    let last = cycles.last();
    let stuck = last.map(|c| c.stuck_length_m).unwrap_or(0.0);
    let locking = LockingEvidence {
        stuck_length_m: stuck,
        stuck_fraction: stuck / l0,
        max_sign_changes: last.map(|c| c.max_sign_changes).unwrap_or(0),
        step_ratio_last_first: match (cycles.first(), last) {
            (Some(f), Some(l)) if f.step_m.abs() > 0.0 && cycles.len() > 1 => {
                Some(l.step_m / f.step_m)
            }
            _ => None,
        },
        criterion: match physics.wall.stick {
            Stick::Regularised { v_eps } if stick_scale(physics) < v_eps => {
                format!(
                    "locked when a core of at least {:.0} % of L0 keeps |v| <= {} x {:.1e} m/s \
                     ({} of L0 eps_S / tau_swell: v_eps is larger) through the whole swelling \
                     phase of the last cycle",
                    LOCKED_CORE_FRACTION * 100.0,
                    crate::observe::STICK_FACTOR,
                    stick_scale(physics),
                    crate::derived::V_EPS_WARN_FRACTION
                )
            }
            Stick::Regularised { .. } => format!(
                "locked when a core of at least {:.0} % of L0 keeps |v| <= {} v_eps through the \
                 whole swelling phase of the last cycle",
                LOCKED_CORE_FRACTION * 100.0,
                crate::observe::STICK_FACTOR
            ),
            Stick::Exact => format!(
                "locked when a core of at least {:.0} % of L0 stays exactly at rest (exact stick) \
                 through the whole swelling phase of the last cycle",
                LOCKED_CORE_FRACTION * 100.0
            ),
        },
    };
    let settled_step = if settle.settled() {
        last.map(|c| c.step_m)
    } else {
        None
    };
    RunResult {
        scenario: s.name.clone(),
        mean_step_m: mean_step,
        mean_step_steady_m: steady,
        speed_m_per_s: speed,
        settled_step_m: settled_step,
        settled_speed_m_per_s: settled_step.map(|x| x / last_duration),
        settle,
        steady_note,
        period_s: period,
        locked: locking.stuck_fraction >= LOCKED_CORE_FRACTION,
        locking,
        cycles,
        derived,
        solver,
        elements: s.numerics.elements,
        stick: physics.wall.stick,
    }
}
