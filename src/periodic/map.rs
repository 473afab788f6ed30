//! The period map of the stretch state (docs/periodic.md §"The period map"): integrate the
//! reduced ODE of docs/model.md §7 over one period from stretches `lambda` (back end at x_0 = 0)
//! and return the stretches at the period's end and the back end's advance. The crawler's
//! equations do not depend on x_0 (the channel is uniform along its axis), so a periodic
//! motion is a fixed point of the stretch part of the map, and x_0 advances by the step.
//!
//! Under `schedule.mode = "protocol"` (docs/model.md §13, docs/periodic.md §"The protocol's
//! period map") a period is one protocol cycle: from the cycle-start state (the return to L0)
//! with the cold ramp starting at t = 0, through the maximum-swelling event, to the next
//! return to L0, located by the ordinary run's event loop ([`protocol_loop`]); the period's
//! duration is an output of the map. With a thermal lag the gel temperature at the cycle start
//! is one more component of the map's state ([`GelCoordinate`]): the cycle starts at an event,
//! where a lagging gel is not at the bath's temperature.
//!
//! Every application starts a fresh solver and fresh equations (warm-start history and the
//! protocol's switch times included), so the map is a deterministic function of its input:
//! the Jacobian-vector products of [`super`] are differences of two applications.

use crate::counters::Counters;
use crate::model::equations::CrawlerEquations;
use crate::physics::Physics;
use crate::scenario::Scenario;
use crate::schedule::Phase;
use crate::simulate::{
    Flow, LoopSetup, SimError, SolverTask, problem_of, protocol_loop, solver_failure, step_loop,
    with_solver,
};
use diffsol::{OdeSolverMethod, Vector};

/// The gel temperature as a component of the period map's state, under the protocol with a
/// thermal lag (docs/periodic.md, "The protocol's period map"): the coordinate is
/// (T_gel - T_hot) / (T_hot - T_cold) (eps_S - eps_C), the gel's offset from the hot bath as a
/// fraction of the bath's swing times the free equilibria's strain swing (docs/model.md §3,
/// §13), so that a unit of it moves the free equilibrium stretch by about a unit, as a unit of
/// a stretch does: the residual's max norm, its tolerance (100 rtol) and the difference step
/// weigh it as one more stretch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GelCoordinate {
    /// `schedule.temp_hot` \[K\]: the coordinate's zero (the bath at every cycle start).
    pub hot: f64,
    /// Kelvin per unit of the coordinate: (T_hot - T_cold) / (eps_S - eps_C).
    pub kelvin_per_unit: f64,
}

impl GelCoordinate {
    /// The coordinate of gel temperature `t_k` \[K\].
    pub fn of(&self, t_k: f64) -> f64 {
        (t_k - self.hot) / self.kelvin_per_unit
    }
    /// The gel temperature \[K\] of coordinate `x`.
    pub fn kelvin(&self, x: f64) -> f64 {
        self.hot + x * self.kelvin_per_unit
    }
}

/// The period map of one scenario, counting its applications.
pub struct PeriodMap {
    /// The physics of the scenario with its schedule resolved over the map's cycles.
    physics: Physics,
    period: f64,
    /// Under the protocol with a thermal lag: the gel temperature's coordinate, the last
    /// component of the state (None: the state is the stretches alone).
    gel: Option<GelCoordinate>,
    /// Period integrations so far.
    pub integrations: usize,
    /// The integrator's work summed over them (steps, RHS, Jacobians, ...).
    pub counters: Counters,
}

/// What one period did.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodOutcome {
    /// Stretches at the end of the period.
    pub lambda: Vec<f64>,
    /// Under the protocol with a thermal lag: the gel temperature at the period's end (the
    /// return to L0) \[K\] and its coordinate ([`GelCoordinate`]), the last component of the
    /// map's image; None otherwise.
    pub gel_k: Option<f64>,
    pub gel_coordinate: Option<f64>,
    /// Advance of the back end x_0 over the period \[m\].
    pub back_advance_m: f64,
    /// The period's duration \[s\]: the schedule's period in fixed mode, the time of the
    /// return to L0 under the protocol.
    pub duration_s: f64,
    /// The cold and hot phase durations \[s\] (the square wave's t_cold and t_hot in fixed
    /// mode, between the protocol's events; None for a sine or a table).
    pub cold_s: Option<f64>,
    pub hot_s: Option<f64>,
}

impl PeriodOutcome {
    /// The map's image in its state coordinates: the stretches, then (protocol with a thermal
    /// lag) the gel temperature's coordinate.
    pub fn state(&self) -> impl Iterator<Item = &f64> {
        self.lambda.iter().chain(self.gel_coordinate.iter())
    }
}

impl PeriodMap {
    /// The map of scenario `s` over cycles up to `cycles` (the schedule is resolved for that
    /// many cycles, so that a thermal lag's start-up transient can be left behind).
    pub fn new(s: &Scenario, cycles: u32) -> PeriodMap {
        let mut scenario = s.clone();
        scenario.schedule.cycles = cycles.max(1);
        scenario.schedule.settle_rtol = None;
        let physics = Physics::new(&scenario);
        let gel = match &scenario.schedule.waveform {
            crate::scenario::Waveform::Square {
                temp_cold,
                temp_hot,
                ..
            } if scenario.schedule.protocol.is_some() && scenario.kinetics.thermal_lag > 0.0 => {
                Some(GelCoordinate {
                    hot: *temp_hot,
                    kelvin_per_unit: (temp_hot - temp_cold)
                        / (physics.eps_swollen() - physics.eps_collapsed()),
                })
            }
            _ => None,
        };
        PeriodMap {
            period: scenario.schedule.period(),
            physics,
            gel,
            integrations: 0,
            counters: Counters {
                method: s.numerics.solver.name().to_string(),
                ..Counters::default()
            },
        }
    }

    /// The resolved physics the map integrates (its schedule over the map's cycles).
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// The schedule's period \[s\] (under the protocol its nominal t_cold + t_hot; a protocol
    /// period's duration is [`PeriodOutcome::duration_s`]).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Whether the map integrates protocol cycles (`schedule.mode = "protocol"`).
    pub fn protocol(&self) -> bool {
        self.physics.schedule.protocol().is_some()
    }

    pub fn elements(&self) -> usize {
        self.physics.scenario().numerics.elements
    }

    /// The gel temperature's coordinate when it is part of the state (the protocol with a
    /// thermal lag), else None.
    pub fn gel_coordinate(&self) -> Option<GelCoordinate> {
        self.gel
    }

    /// Components of the map's state: the stretches, and the gel temperature under the
    /// protocol with a thermal lag.
    pub fn state_len(&self) -> usize {
        self.elements() + usize::from(self.gel.is_some())
    }

    /// The state of stretches `lambda` with the gel at `gel_k` \[K\] (the hot bath's
    /// temperature when None; ignored when the gel temperature is not part of the state).
    pub fn state(&self, lambda: &[f64], gel_k: Option<f64>) -> Vec<f64> {
        let mut u = lambda.to_vec();
        if let Some(g) = self.gel {
            u.push(g.of(gel_k.unwrap_or(g.hot)));
        }
        u
    }

    /// Reference element length dX \[m\].
    pub fn dx(&self) -> f64 {
        self.physics.geom().reference_length / self.elements() as f64
    }

    /// Integrate cycle `cycle` (0-based, within the map's cycles) from state `state` with the
    /// back end at 0: the stretches, and under the protocol with a thermal lag then the gel
    /// temperature's coordinate at the cycle start ([`Self::state`]). `stop` is polled between
    /// steps. Under the protocol every cycle is the same map (its forcing starts afresh at the
    /// cycle start), so `cycle` only names it.
    pub fn apply(
        &mut self,
        state: &[f64],
        cycle: u32,
        stop: &dyn Fn() -> bool,
    ) -> Result<PeriodOutcome, SimError> {
        let s = self.physics.scenario();
        let method = s.numerics.solver.name().to_string();
        let fail = |reason: String| SimError::Solver {
            method: method.clone(),
            t_min: self.period * cycle as f64 / 60.0,
            cycle: cycle as usize + 1,
            phase: Phase::Swell.name().into(),
            reason,
            hint: "could not set up the period integration".into(),
        };
        let setup = |e: diffsol::DiffsolError| fail(e.to_string());
        let n = self.elements();
        if state.len() != self.state_len() {
            return Err(fail(format!(
                "the period map's state has {} components, expected {} (the stretches{})",
                state.len(),
                self.state_len(),
                if self.gel.is_some() {
                    " and the gel temperature"
                } else {
                    ""
                }
            )));
        }
        if self.gel.is_some() {
            // the coordinate's scale needs eps_S > 0 > eps_C, the protocol's own targets
            // (refused as the ordinary run refuses them, not a NaN temperature)
            crate::simulate::protocol_feasible(&self.physics)?;
        }
        let lambda = &state[..n];
        let problem = problem_of(&self.physics, self.physics.scenario().numerics.parameters)
            .map_err(|e| fail(e.to_string()))?;
        // under the protocol every period starts at t = 0 with only the cold ramp's switch,
        // the gel at the state's temperature under a thermal lag
        match self.gel {
            Some(g) => problem
                .eqn
                .crawler
                .schedule()
                .reset_protocol_from(g.kelvin(state[n])),
            None => problem.eqn.crawler.schedule().reset_protocol(),
        }
        let (t0, t1) = if self.protocol() {
            (0.0, self.period)
        } else {
            (self.period * cycle as f64, self.period * (cycle + 1) as f64)
        };
        let out = with_solver(
            s.numerics.solver,
            &problem,
            setup,
            Advance {
                problem: &problem,
                lambda,
                t0,
                t1,
                method: &method,
                max_steps: s.numerics.max_steps,
                stop,
                gel: self.gel,
            },
        )?;
        self.integrations += 1;
        let (outcome, stats) = out;
        let inner = problem.eqn.inner();
        let c = &mut self.counters;
        let [steps, setups, newton, etf, nf] = stats;
        c.steps += steps;
        c.linear_solver_setups += setups;
        c.newton_iterations += newton;
        c.error_test_failures += etf;
        c.newton_failures += nf;
        c.rhs_evals += inner.counters.rhs_evals;
        c.jacobian_evals += inner.counters.jacobian_evals;
        c.velocity_solves += inner.counters.velocity_solves;
        c.velocity_iterations += inner.counters.velocity_iterations;
        c.velocity_failures += inner.counters.velocity_failures;
        Ok(outcome)
    }
}

/// One period from (lambda, x_0 = 0) at t0 to t1, stopping at every breakpoint in between.
struct Advance<'a, 'r> {
    problem: &'a diffsol::OdeSolverProblem<CrawlerEquations>,
    lambda: &'r [f64],
    t0: f64,
    t1: f64,
    method: &'r str,
    max_steps: usize,
    stop: &'r dyn Fn() -> bool,
    gel: Option<GelCoordinate>,
}

impl<'a> SolverTask<'a> for Advance<'a, '_> {
    type Output = (PeriodOutcome, [usize; 5]);
    fn run<S: OdeSolverMethod<'a, CrawlerEquations>>(
        self,
        mut solver: S,
    ) -> Result<Self::Output, SimError> {
        let Advance {
            problem,
            lambda,
            t0,
            t1,
            method,
            max_steps,
            stop,
            gel,
        } = self;
        let eqn = &problem.eqn;
        let crawler = &eqn.crawler;
        let schedule = crawler.schedule();
        let n = crawler.n();
        let fail =
            |t: f64, reason: String, hint: &str| solver_failure(method, schedule, t, reason, hint);
        let mut y = lambda.to_vec();
        y.push(0.0);
        // consistent start: the velocities at (lambda, t0) give dy/dt
        eqn.solve_at(&y, t0).map_err(|e| {
            fail(
                t0,
                e.to_string(),
                "the velocity solve at the period start failed",
            )
        })?;
        eqn.record_accepted(t0);
        let mut dy = vec![0.0; n + 1];
        crawler.rates(&eqn.inner().v, &mut dy);
        {
            let st = solver.state_mut();
            st.y.inner_mut().as_mut_slice().copy_from_slice(&y);
            st.dy.inner_mut().as_mut_slice().copy_from_slice(&dy);
            *st.t = t0;
            *st.h = crawler.params.initial_step;
        }
        let budget_failure = |_: usize| {
            (
                format!("reached numerics.max_steps = {max_steps} time steps in one period"),
                "raise numerics.max_steps or loosen numerics.rtol".to_string(),
            )
        };
        let failure_hint = |_: &str| {
            "try a tighter numerics.rtol, the bdf solver, or a larger friction.v_eps".to_string()
        };
        let setup = LoopSetup {
            method,
            schedule,
            budget: max_steps,
            budget_failure: &budget_failure,
            per_cycle: None,
            failure_hint: &failure_hint,
            stop,
        };
        let waveform = &crawler.physics.scenario().schedule.waveform;
        // nothing to observe: the period's end state is all the map returns
        let (duration_s, (cold_s, hot_s)) = match schedule.protocol() {
            None => {
                // breakpoints strictly inside (t0, t1], then t1 itself
                let tol = 1e-9 * t1.abs().max(1.0);
                let mut stops: Vec<f64> = schedule
                    .breakpoints()
                    .iter()
                    .copied()
                    .filter(|&t| t > t0 + tol && t < t1 - tol)
                    .collect();
                stops.push(t1);
                step_loop(&mut solver, eqn, &stops, t0, &mut y, &setup, |_| {
                    Ok(Flow::Continue)
                })?;
                (t1 - t0, schedule.phase_durations(0, waveform))
            }
            Some(clock) => {
                // one cycle from t0 = 0: the cold ramp, the maximum swelling, the hot phase,
                // the return to L0 (the same event loop as the run's, simulate::protocol_loop)
                let fired = std::cell::Cell::new(None);
                let end = protocol_loop(
                    &mut solver,
                    eqn,
                    clock,
                    crawler.params.event_time_tol,
                    1,
                    &mut y,
                    &setup,
                    &fired,
                    |_| Ok(Flow::Continue),
                )?;
                let end = end.ok_or_else(|| {
                    fail(t0, "the period ended early".into(), "an internal error")
                })?;
                (end - t0, schedule.phase_durations(0, waveform))
            }
        };
        let st = solver.get_statistics();
        let stats = [
            st.number_of_steps,
            st.number_of_linear_solver_setups,
            st.number_of_nonlinear_solver_iterations,
            st.number_of_error_test_failures,
            st.number_of_nonlinear_solver_fails,
        ];
        let back = y[n];
        y.truncate(n);
        // the gel temperature at the return event (the last switch's, computed from the hot
        // phase's closed form before the bath switched)
        let gel_k = gel.and(schedule.protocol_last_gel());
        Ok((
            PeriodOutcome {
                lambda: y,
                gel_k,
                gel_coordinate: gel.zip(gel_k).map(|(g, t)| g.of(t)),
                back_advance_m: back,
                duration_s,
                cold_s,
                hot_s,
            },
            stats,
        ))
    }
}
