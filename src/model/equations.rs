//! The reduced ODE handed to diffsol: state y = (lambda_0 .. lambda_{N-1}, x_0), right-hand
//! side f(y, t) = (D v, v_0) with v from the inner velocity solve, exact Jacobian as the banded
//! factors of [`ReducedJacobian`], identity mass. Described once here; the time steppers
//! (BDF, ESDIRK34, TR-BDF2) are swapped in `simulate` without touching it.

use super::{Crawler, VelocityError, Workspace};
use crate::counters::Counters;
use crate::linsolve::ReducedJacobian;
use diffsol::{
    ConstantOp, NalgebraContext, NalgebraVec, NonLinearOp, NonLinearOpJacobian, OdeEquations,
    OdeEquationsRef, Op, UnitCallable, Vector, VectorCommon,
};
use std::cell::RefCell;

pub type V = NalgebraVec<f64>;
pub type M = ReducedJacobian;

/// Inner-solve state shared by every evaluation: the last velocities (warm start), scratch
/// memory and counters.
#[derive(Debug, Clone)]
pub struct InnerState {
    pub v: Vec<f64>,
    pub ws: Workspace,
    /// What the evaluations cost so far (rhs_evals, jacobian_evals, velocity_solves,
    /// velocity_iterations; the integrator's own numbers are filled in by `simulate`).
    pub counters: Counters,
    /// First velocity-solve failure since the last reset, with its time.
    pub failure: Option<(f64, VelocityError)>,
    /// Time of the last solve.
    last_t: f64,
    /// The last two accepted (t, v), newest first, for the warm start at a new time.
    history: [(f64, Vec<f64>); 2],
    history_len: usize,
}

/// The crawler as diffsol equations.
pub struct CrawlerEquations {
    pub crawler: Crawler,
    ctx: NalgebraContext,
    inner: RefCell<InnerState>,
}

impl CrawlerEquations {
    pub fn new(crawler: Crawler) -> Self {
        let n = crawler.n();
        Self {
            crawler,
            ctx: NalgebraContext::default(),
            inner: RefCell::new(InnerState {
                v: vec![0.0; n + 1],
                ws: Workspace::new(n),
                counters: Counters::default(),
                failure: None,
                last_t: f64::NAN,
                history: [(0.0, vec![0.0; n + 1]), (0.0, vec![0.0; n + 1])],
                history_len: 0,
            }),
        }
    }

    pub fn inner(&self) -> std::cell::Ref<'_, InnerState> {
        self.inner.borrow()
    }

    pub fn take_failure(&self) -> Option<(f64, VelocityError)> {
        self.inner.borrow_mut().failure.take()
    }

    /// Solve the velocities at state `y`, time `t` (warm-started from the last solve, or at a
    /// new time from the accepted history, see `InnerState::extrapolate`); on
    /// success the velocities are in `inner().v` and the coefficients in `inner().ws.coef`.
    pub fn solve_at(&self, y: &[f64], t: f64) -> Result<(), VelocityError> {
        let mut guard = self.inner.borrow_mut();
        let inner = &mut *guard;
        let n = self.crawler.n();
        if t != inner.last_t && inner.history_len == 2 {
            inner.extrapolate(t);
        }
        inner.last_t = t;
        let forcing = self.crawler.forcing(t);
        let res = self
            .crawler
            .solve_velocity(&y[..n], &forcing, &mut inner.v, &mut inner.ws);
        inner.counters.velocity_solves += 1;
        match res {
            Ok(iterations) => {
                inner.counters.velocity_iterations += iterations;
                Ok(())
            }
            Err(e) => {
                inner.counters.velocity_failures += 1;
                // restart the next solve cold: the warm start may be what failed
                inner.v.iter_mut().for_each(|x| *x = 0.0);
                if inner.failure.is_none() {
                    inner.failure = Some((t, e.clone()));
                }
                Err(e)
            }
        }
    }
}

/// The velocity solve of a recorder's sample, kept apart from [`InnerState`]: a sample solved
/// there would move the integrator's warm start, history and exact-stick classification, and
/// the next accepted solve would converge (within its tolerance) to a different velocity, so a
/// recorded run would take different steps than an unrecorded one (docs/model.md §11,
/// "Sampling").
#[derive(Debug, Clone)]
pub struct SampleSolve {
    pub v: Vec<f64>,
    pub ws: Workspace,
}

impl SampleSolve {
    pub fn new(n_elements: usize) -> Self {
        Self {
            v: vec![0.0; n_elements + 1],
            ws: Workspace::new(n_elements),
        }
    }
}

impl CrawlerEquations {
    /// Solve the velocities at a sample `(y, t)` in `out`, warm-started from a copy of the
    /// integrator's last velocities and stick classification, leaving the integrator's state
    /// (warm start, history, counters) untouched. No allocation.
    pub fn solve_sample(
        &self,
        y: &[f64],
        t: f64,
        out: &mut SampleSolve,
    ) -> Result<(), VelocityError> {
        let n = self.crawler.n();
        {
            let inner = self.inner.borrow();
            out.v.copy_from_slice(&inner.v);
            out.ws.active.copy_from_slice(&inner.ws.active);
        }
        let forcing = self.crawler.forcing(t);
        self.crawler
            .solve_velocity(&y[..n], &forcing, &mut out.v, &mut out.ws)
            .map(|_| ())
    }
}

impl InnerState {
    /// Warm start at a new time: the velocities extrapolated linearly from the last two
    /// accepted steps, except that a node the extrapolation would carry across zero starts at
    /// rest (it is coming to a stick point, not reversing).
    fn extrapolate(&mut self, t: f64) {
        let [(t1, v1), (t0, v0)] = &self.history;
        if *t1 <= *t0 {
            return;
        }
        let s = (t - t1) / (t1 - t0);
        for ((x, a), b) in self.v.iter_mut().zip(v1).zip(v0) {
            let g = a + s * (a - b);
            *x = if g * a >= 0.0 { g } else { 0.0 };
        }
    }
}

impl CrawlerEquations {
    /// Record the velocities of the last solve as the accepted ones at time t.
    pub fn record_accepted(&self, t: f64) {
        let mut guard = self.inner.borrow_mut();
        let inner = &mut *guard;
        inner.history.swap(0, 1);
        inner.history[0].0 = t;
        inner.history[0].1.copy_from_slice(&inner.v);
        inner.history_len = (inner.history_len + 1).min(2);
    }
}

impl Op for CrawlerEquations {
    type T = f64;
    type V = V;
    type M = M;
    type C = NalgebraContext;
    fn context(&self) -> &Self::C {
        &self.ctx
    }
    fn nstates(&self) -> usize {
        self.crawler.nstates()
    }
    fn nout(&self) -> usize {
        self.crawler.nstates()
    }
    fn nparams(&self) -> usize {
        0
    }
}

/// The right-hand side operator.
pub struct Rhs<'a>(&'a CrawlerEquations);
/// The initial state operator (the reference state).
pub struct Init<'a>(&'a CrawlerEquations);

macro_rules! op_for {
    ($t:ident) => {
        impl Op for $t<'_> {
            type T = f64;
            type V = V;
            type M = M;
            type C = NalgebraContext;
            fn context(&self) -> &Self::C {
                &self.0.ctx
            }
            fn nstates(&self) -> usize {
                self.0.crawler.nstates()
            }
            fn nout(&self) -> usize {
                self.0.crawler.nstates()
            }
            fn nparams(&self) -> usize {
                0
            }
        }
    };
}
op_for!(Rhs);
op_for!(Init);

impl NonLinearOp for Rhs<'_> {
    fn call_inplace(&self, x: &V, t: f64, y: &mut V) {
        let eq = self.0;
        let xs = x.inner().as_slice();
        let ok = eq.solve_at(xs, t).is_ok();
        let mut inner = eq.inner.borrow_mut();
        inner.counters.rhs_evals += 1;
        let ys = y.inner_mut().as_mut_slice();
        if ok {
            eq.crawler.rates(&inner.v, ys);
        } else {
            // the Newton iteration of the time stepper treats this as a failed step and retries
            // with a smaller one; the failure is kept for the error report
            ys.iter_mut().for_each(|v| *v = f64::NAN);
        }
    }
}

impl NonLinearOpJacobian for Rhs<'_> {
    fn jac_mul_inplace(&self, x: &V, t: f64, v: &V, y: &mut V) {
        let mut j = ReducedJacobian::identity(self.0.crawler.nstates(), 0.0, self.0.ctx);
        self.jacobian_inplace(x, t, &mut j);
        j.apply_j(v.inner().as_slice(), y.inner_mut().as_mut_slice());
    }

    fn jacobian_inplace(&self, x: &V, t: f64, y: &mut M) {
        let eq = self.0;
        let xs = x.inner().as_slice();
        let ok = eq.solve_at(xs, t).is_ok();
        let mut guard = eq.inner.borrow_mut();
        let inner = &mut *guard;
        inner.counters.jacobian_evals += 1;
        y.a = 0.0;
        y.b = 1.0;
        if ok {
            let n = eq.crawler.n();
            eq.crawler
                .jacobian_factors(&xs[..n], &inner.v, &mut inner.ws.coef, y);
        } else {
            y.h_diag.iter_mut().for_each(|v| *v = f64::NAN);
        }
    }
}

impl ConstantOp for Init<'_> {
    fn call_inplace(&self, _t: f64, y: &mut V) {
        y.inner_mut()
            .as_mut_slice()
            .copy_from_slice(&self.0.crawler.initial_state());
    }
}

impl<'a> OdeEquationsRef<'a> for CrawlerEquations {
    type Mass = UnitCallable<M>;
    type Rhs = Rhs<'a>;
    type Root = UnitCallable<M>;
    type Init = Init<'a>;
    type Out = UnitCallable<M>;
    type Reset = UnitCallable<M>;
}

impl OdeEquations for CrawlerEquations {
    fn rhs(&self) -> Rhs<'_> {
        Rhs(self)
    }
    fn mass(&self) -> Option<UnitCallable<M>> {
        None
    }
    fn init(&self) -> Init<'_> {
        Init(self)
    }
    fn set_params(&mut self, _p: &V) {}
    fn get_params(&self, _p: &mut V) {}
}
