//! The internal numerical knobs of the velocity solve and the time integrator, in one struct
//! with documented defaults (after rapier's `IntegrationParameters`).
//!
//! What a user tunes per scenario (the integrator's rtol and atol, N, the step budget, the
//! method) lives in the scenario's `[numerics]` section ([`crate::scenario::Numerics`]); the
//! values here are properties of the algorithms, fixed for every scenario, and exposed so that
//! tests and studies of the numerics can change them (docs/model.md §11).

/// Tolerances and iteration limits of the inner velocity solve and of the time stepping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverParameters {
    /// Convergence of the velocity Newton iteration: stop when the Newton step's largest
    /// component is below `velocity_tol` (max|v| + v_eps). Default 1e-10: the time integrator's
    /// tolerances (rtol 1e-6 by default) see the velocities through the right-hand side, so the
    /// inner solve is kept four orders tighter.
    pub velocity_tol: f64,
    /// Largest number of Newton iterations of one velocity solve before it fails (the time step
    /// is then retried smaller). Default 200; a warm-started solve takes 2-5.
    pub velocity_max_iterations: usize,
    /// Largest Newton step, relative to max|v| + v_eps, for which a full step that halves the
    /// force residual is accepted without the Armijo test on Psi. The shortcut is for the end of
    /// the iteration, where Psi differences drown in round-off; a larger step may halve the
    /// residual while Psi rises, and at N = 1600 such steps made the iteration cycle (4-cycles
    /// through the stick front, 200 iterations, the time step rejected: 24-31 failed solves per
    /// run). Default 1e-3.
    pub velocity_halving_step: f64,
    /// Most halvings of the line search along one Newton direction. Default 60 (a step of
    /// 2^-60 is below round-off of any velocity: more halvings cannot help).
    pub velocity_line_search_halvings: usize,
    /// Armijo sufficient-decrease constant of the line search on Psi. Default 1e-4 (the usual
    /// choice of Nocedal & Wright).
    pub velocity_armijo: f64,
    /// Early stop of the quadratically converging phase: after a full, unblended step of relative
    /// size below `velocity_quadratic_stop` sqrt(`velocity_tol`), the next step would be below
    /// the tolerance, so it is not computed. Default 0.01 (two orders of safety on the
    /// quadratic-convergence constant).
    pub velocity_quadratic_stop: f64,
    /// First time step tried by the integrator [s]. Default 1e-3 s (the fastest relaxation of
    /// the default scenario takes seconds; the step controller grows it at once).
    pub initial_step: f64,
    /// Relative tolerance for a stop time to count as a multiple of the schedule period (a cycle
    /// end). Default 1e-9 (breakpoints are sums of a few phase lengths, exact to ~1e-15).
    pub cycle_end_tol: f64,
    /// Relative slack with which a fixed-interval sample time still falls inside the last
    /// accepted step. Default 1e-12 (a few ulps of the time).
    pub sample_time_tol: f64,
    /// Time tolerance of the protocol schedule's events \[s\] (`schedule.mode = "protocol"`,
    /// docs/model.md §13): an event (maximum swelling, return to L0) is located on the dense
    /// output to within this. Default 1e-6 s (the length then misses L0 by at most
    /// |dL/dt| 1e-6 s, below 1e-9 m for the default gel).
    pub event_time_tol: f64,
    /// The knobs of the exact-stick (active-set) velocity solve, `friction.stick = "exact"`.
    /// Default [`super::coulomb::COULOMB`] (docs/friction.md).
    pub coulomb: super::coulomb::CoulombParameters,
}

impl SolverParameters {
    /// The defaults (each field's comment says why), also the scenario schema's defaults of the
    /// `[numerics]` solver keys (docs/scenario.md).
    pub const DEFAULT: SolverParameters = SolverParameters {
        velocity_tol: 1e-10,
        velocity_max_iterations: 200,
        velocity_halving_step: 1e-3,
        velocity_line_search_halvings: 60,
        velocity_armijo: 1e-4,
        velocity_quadratic_stop: 0.01,
        initial_step: 1e-3,
        cycle_end_tol: 1e-9,
        sample_time_tol: 1e-12,
        event_time_tol: 1e-6,
        coulomb: super::coulomb::COULOMB,
    };
}

impl Default for SolverParameters {
    fn default() -> Self {
        SolverParameters::DEFAULT
    }
}
