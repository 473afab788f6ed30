//! Solver statistics of a run in one type (after rapier's `counters`): what the time integrator
//! did (from diffsol's statistics), what the equations were asked for, and what the inner
//! velocity solves cost. The equations count into a [`Counters`] as they are evaluated; at the
//! end of a run the integrator's own numbers, the largest force residual and the wall-clock
//! time are filled in, and the same value is reported (`gelcrawl run --json`, `solver`) and
//! written to the sweep CSV.

use serde::Serialize;

#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Counters {
    /// The time-stepping method (`bdf`, `esdirk34`, `tr-bdf2`).
    pub method: String,
    /// Accepted time steps.
    pub steps: usize,
    /// Evaluations of the right-hand side (each one velocity solve).
    pub rhs_evals: usize,
    /// Evaluations of the Jacobian (each one velocity solve and one assembly).
    pub jacobian_evals: usize,
    /// Factorisations of the Newton matrix.
    pub linear_solver_setups: usize,
    /// Newton iterations of the implicit time stepper.
    pub newton_iterations: usize,
    /// Steps rejected by the error test.
    pub error_test_failures: usize,
    /// Steps whose Newton iteration failed.
    pub newton_failures: usize,
    /// Velocity solves (right-hand sides, Jacobians, accepted steps and samples).
    pub velocity_solves: usize,
    /// Newton iterations summed over the velocity solves.
    pub velocity_iterations: usize,
    /// Velocity solves that failed (no convergence, singular, inadmissible stretches); each
    /// makes the time stepper retry with a smaller step.
    pub velocity_failures: usize,
    /// Largest |force residual| / force scale over the accepted steps.
    pub max_force_residual: f64,
    pub wall_time_s: f64,
}
