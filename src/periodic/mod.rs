//! The periodic steady state solved directly (docs/periodic.md): shooting on the period map of
//! the stretches, F(u) = Phi(u) - u = 0. By default by Anderson acceleration of the period
//! map ([`anderson`]: the integrations themselves span the Krylov space, and their difference
//! pairs give the multipliers), which hands over to Newton-Krylov from its best iterate if it
//! runs out of budget; or by Newton-Krylov from the start. Each Newton step solves
//! (M - I) d = -F(u) by GMRES, M = dPhi/du the monodromy matrix, with M v from differences of
//! two period integrations; the Arnoldi space of the last GMRES gives the dominant Floquet
//! multipliers (Ritz values of M). The translation x_0 -> x_0 + step is factored out: the
//! equations do not depend on x_0 (docs/model.md §7), so its multiplier 1 never enters.
//!
//! A multiplier at 1 makes M - I singular. The Newton step is then the minimum-norm one (the
//! singular directions of the Krylov space dropped), and the result says which reading
//! applies: under the exact Coulomb stick law an exactly stuck core makes the orbit one of a
//! family (neutral directions); under the regularised law it is a slowly creeping mode whose
//! transient lasts ~1/(1 - mu) cycles. When Newton does not converge the solver falls back to
//! integrating periods until the settle criterion holds, and says why.

mod anderson;
pub mod krylov;
pub mod map;

use crate::observe::SettleEvidence;
use crate::scenario::Scenario;
use crate::simulate::SimError;
use krylov::{Krylov, gmres};
use map::{PeriodMap, PeriodOutcome};
use serde::Serialize;
use std::time::Instant;

/// The iteration that solves Phi(u) = u.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Anderson acceleration of the period map (the integrations are the Krylov space), with
    /// Newton-Krylov from its best iterate if it does not converge.
    Anderson,
    /// Newton-Krylov with Jacobian-vector products from difference quotients.
    NewtonKrylov,
}

/// Knobs of the periodic solver.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicOptions {
    pub method: Method,
    /// Anderson's window: difference pairs kept.
    pub window: usize,
    /// Anderson's budget of period integrations, after which Newton-Krylov takes over.
    pub anderson_integrations: usize,
    /// Anderson also stops when the step and the length change by at most this (relative)
    /// from iterate to iterate `settle_hits` times in a row: the settle criterion of the
    /// brute-force runs it is compared with (docs/periodic.md), provided the cycle residual is
    /// within 1000 tol (so that a slow mode's small changes cannot fake it). None: the
    /// residual only.
    pub step_rtol: Option<f64>,
    pub settle_hits: usize,
    /// Ordinary cycles integrated from the reference state before shooting (the last of them
    /// is the first evaluation of the period map).
    pub initial_cycles: u32,
    /// Converged when ||Phi(u) - u||_inf (stretches, dimensionless) is below this; None:
    /// 100 numerics.rtol, the period map's noise floor (docs/periodic.md), at least 1e-12.
    pub tol: Option<f64>,
    /// Relative perturbation size of the difference quotients, ||delta u||_2; None:
    /// sqrt(100 numerics.rtol), the square root of the period map's noise (docs/periodic.md).
    pub fd_delta: Option<f64>,
    /// GMRES forcing term: each Newton step solves to this relative residual.
    pub forcing: f64,
    pub max_newton: usize,
    /// Largest Krylov dimension per Newton step.
    pub max_krylov: usize,
    /// Budget of period integrations for Newton (the fallback has its own).
    pub max_integrations: usize,
    /// A multiplier within this of 1 is "at 1": neutral (exact stick) or creeping (a transient
    /// along it lasts more than ~1/neutral_tol = 50 cycles).
    pub neutral_tol: f64,
    /// Singular values of the Hessenberg matrix below this fraction of the largest are
    /// dropped for the minimum-norm Newton step.
    pub singular_cut: f64,
    /// The fallback integration's settle tolerance (at least 300 numerics.rtol, above the
    /// cycle-to-cycle noise) and cycle budget.
    pub fallback_rtol: f64,
    pub fallback_cycles: usize,
}

impl Default for PeriodicOptions {
    fn default() -> Self {
        PeriodicOptions {
            method: Method::Anderson,
            window: 10,
            anderson_integrations: 60,
            step_rtol: Some(1e-6),
            settle_hits: 2,
            initial_cycles: 2,
            tol: None,
            fd_delta: None,
            forcing: 1e-3,
            max_newton: 12,
            max_krylov: 25,
            max_integrations: 150,
            neutral_tol: 2e-2,
            singular_cut: 1e-3,
            fallback_rtol: 1e-6,
            fallback_cycles: 400,
        }
    }
}

/// A Floquet multiplier of the orbit (an eigenvalue of M, from the Arnoldi space).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Multiplier {
    pub re: f64,
    pub im: f64,
    pub modulus: f64,
    /// Residual estimate of the Ritz pair (small: resolved by the Krylov space).
    pub ritz_residual: f64,
    /// Cycles for a transient along this mode to decay tenfold, -1/log10 |mu| (None at |mu| >= 1).
    pub cycles_per_decade: Option<f64>,
}

/// Which reading of the orbit applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reading {
    /// Every multiplier resolved is away from 1: an isolated orbit; Newton converged.
    Isolated,
    /// Regularised stick law with a multiplier within `neutral_tol` of 1: a creeping mode.
    Creeping,
    /// Exact stick law with a multiplier within `neutral_tol` of 1: an exactly stuck core
    /// makes the orbit one of a family (minimum-norm Newton steps pick one).
    NeutralFamily,
    /// Newton did not converge; the result is the fallback integration's.
    Unresolved,
}

/// One Newton iteration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NewtonRecord {
    pub iteration: usize,
    /// ||Phi(u) - u||_inf at the iterate.
    pub residual: f64,
    /// Step of the period started at the iterate \[m\].
    pub step_m: f64,
    /// Krylov dimension of the step taken from it (0 for the last).
    pub krylov_dimension: usize,
    /// Whether the step was the minimum-norm one, and how often it was halved.
    pub min_norm: bool,
    pub halvings: usize,
}

/// The periodic orbit of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodicResult {
    pub scenario: String,
    /// "anderson", "anderson+newton-krylov" (Anderson stopped, Newton-Krylov finished),
    /// "newton-krylov", or "integration" after a fallback.
    pub method: String,
    pub converged: bool,
    /// Why Newton was abandoned (None when it converged).
    pub fallback_reason: Option<String>,
    pub reading: Reading,
    pub reading_detail: String,
    /// Step of the orbit: displacement of the centre over one period \[m\].
    pub step_m: f64,
    pub speed_m_per_s: f64,
    /// The orbit's cycle duration \[s\]: the schedule's period in fixed mode; under the
    /// protocol the time from the cycle start (a return to L0) to the next return, set by the
    /// events (docs/periodic.md).
    pub period_s: f64,
    /// The orbit's cold and hot phase durations \[s\]: the square wave's t_cold and t_hot in
    /// fixed mode, the protocol's measured ones (docs/model.md §13); None for a sine or a
    /// table.
    pub cold_s: Option<f64>,
    pub hot_s: Option<f64>,
    /// Length of the crawler at the period's start on the orbit \[m\].
    pub length_m: f64,
    /// ||Phi(u) - u||_inf reached (stretches, dimensionless), and the tolerance.
    pub cycle_residual: f64,
    pub tol: f64,
    /// Period integrations spent, all included (initial cycles, residuals, Jacobian-vector
    /// products, line-search trials, fallback cycles).
    pub period_integrations: usize,
    /// Ordinary cycles before shooting (0 for Anderson, which starts at the reference state).
    pub initial_cycles: u32,
    /// Iterations, Anderson's and Newton's (the key keeps its name for the JSON's readers).
    pub newton_iterations: usize,
    pub jacobian_vector_products: usize,
    /// The 0-based cycle whose forcing the orbit is computed under (past a thermal lag's
    /// start-up transient).
    pub shooting_cycle: u32,
    /// Floquet multipliers, largest modulus first (the translation's exact 1 excluded).
    pub multipliers: Vec<Multiplier>,
    pub fd_delta: f64,
    pub history: Vec<NewtonRecord>,
    /// The fallback's settle evidence (None when Newton converged).
    pub fallback_settle: Option<SettleEvidence>,
    /// Stretches at the period's start on the orbit.
    pub orbit_lambda: Vec<f64>,
    /// Under the protocol with a thermal lag, the gel temperature at the orbit's cycle start
    /// (the return to L0) \[K\]: a component of the periodic state (docs/periodic.md, "The
    /// protocol's period map"). Absent otherwise (not written to the JSON).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gel_temperature_k: Option<f64>,
    pub elements: usize,
    pub rtol: f64,
    /// The stick law that ran, serialised as "exact" or "regularised".
    pub stick: crate::physics::Stick,
    /// Integrator work over all period integrations.
    pub solver: crate::counters::Counters,
}

/// The 0-based cycle to shoot on: late enough that the thermal lag's start-up transient (it
/// decays as exp(-t / thermal_lag) from a gel that starts at the bath temperature) is below
/// 1e-14 of the swing, and at least `initial_cycles`.
/// At most [`crate::limits::MAX_SHOOTING_CYCLE`]: the schedule is resolved up to that cycle, and
/// a lag that needs more is refused beforehand by [`crate::limits::check_periodic`].
pub fn shooting_cycle(s: &Scenario, initial_cycles: u32) -> u32 {
    let transient = warm_up_cycles(s).ceil();
    let transient = if transient > 0.0 {
        transient.min(f64::from(crate::limits::MAX_SHOOTING_CYCLE)) as u32
    } else {
        0
    };
    transient
        .max(initial_cycles)
        .min(crate::limits::MAX_SHOOTING_CYCLE)
}

/// The cycles the thermal lag's start-up transient takes to fall below 1e-14 of the swing,
/// 14 ln(10) thermal_lag / period (0 without a lag; not rounded, not capped).
pub fn warm_up_cycles(s: &Scenario) -> f64 {
    let lag = crate::heat::slowest_time(&s.kinetics, s.geometry.confinement_and_radius().1);
    if lag > 0.0 {
        lag * 14.0 * std::f64::consts::LN_10 / s.schedule.period()
    } else {
        0.0
    }
}

struct Shooter<'a> {
    map: PeriodMap,
    cycle: u32,
    stop: &'a dyn Fn() -> bool,
    dx: f64,
}

impl Shooter<'_> {
    fn apply(&mut self, u: &[f64]) -> Result<PeriodOutcome, SimError> {
        self.map.apply(u, self.cycle, self.stop)
    }
    /// (Phi'(base) - I) v by a forward difference of period integrations, with a perturbation
    /// of 2-norm `delta` (docs/periodic.md); `f_base` = Phi(base). One period integration.
    fn jacobian_vector(
        &mut self,
        base: &[f64],
        f_base: &PeriodOutcome,
        delta: f64,
        v: &[f64],
        out: &mut Vec<f64>,
    ) -> Result<(), SimError> {
        let eps = delta / l2(v).max(f64::MIN_POSITIVE);
        let trial: Vec<f64> = base.iter().zip(v).map(|(a, x)| a + eps * x).collect();
        let f = self.apply(&trial)?;
        out.clear();
        out.extend(
            f.state()
                .zip(f_base.state())
                .zip(v)
                .map(|((a, b), x)| (a - b) / eps - x),
        );
        Ok(())
    }
    /// Step (centre displacement) of a period from state u to its outcome.
    fn step(&self, u: &[f64], out: &PeriodOutcome) -> f64 {
        let l0: f64 = stretches(u, out).iter().sum::<f64>() * self.dx;
        let l1: f64 = out.lambda.iter().sum::<f64>() * self.dx;
        out.back_advance_m + 0.5 * (l1 - l0)
    }
}

fn inf_norm(r: &[f64]) -> f64 {
    // NaN-propagating (f64::max would drop it)
    r.iter()
        .fold(0.0f64, |m, x| crate::observe::max_or_nan(m, x.abs()))
}

fn l2(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Phi(u) - u in the state coordinates (the stretches, then the gel temperature's under the
/// protocol with a thermal lag, [`map::GelCoordinate`]).
fn residual(u: &[f64], out: &PeriodOutcome) -> Vec<f64> {
    out.state().zip(u).map(|(a, b)| a - b).collect()
}

/// The stretches of state `u` (its first components, as many as the outcome's).
fn stretches<'u>(u: &'u [f64], out: &PeriodOutcome) -> &'u [f64] {
    &u[..out.lambda.len().min(u.len())]
}

/// The loosest numerics.rtol the periodic solver accepts (docs/periodic.md). Its tolerance on
/// the cycle residual max |Phi(u) - u| is 100 rtol, and the reference state's own residual is
/// about 0.25 (the paper's gel, eps_S): measured on the default scenario, rtol 1e-4 (tolerance
/// 1e-2) gives the orbit step 0.32008 cm against 0.31990 cm at 1e-6; rtol 1e-3 stops after
/// one iteration 3.4 % off; rtol 1e-2 and above "converge" at the reference state itself.
pub const MAX_PERIODIC_RTOL: f64 = 1e-4;

/// Refuses a scenario whose numerics.rtol is above [`MAX_PERIODIC_RTOL`] for the periodic
/// solver (`run --periodic`, `optimize --steady periodic`), naming the key, value and range.
pub fn check_rtol(s: &Scenario) -> Result<(), crate::scenario::ScenarioError> {
    let rtol = s.numerics.rtol;
    if rtol <= MAX_PERIODIC_RTOL {
        return Ok(());
    }
    Err(crate::scenario::ScenarioError::Invalid {
        field: "numerics.rtol".into(),
        value: crate::format::message(rtol),
        range: format!(
            "the periodic solver needs numerics.rtol <= {} (its tolerance on the cycle residual \
             is 100 rtol, which must stay well below the reference state's own residual, about \
             0.25; docs/periodic.md)",
            crate::format::message(MAX_PERIODIC_RTOL)
        ),
    })
}

/// Solve the periodic orbit of scenario `s` (its schedule's `cycles` and `settle_rtol` are
/// ignored). Errors only for an integration failure or an interrupt; a Newton failure falls
/// back to integration and says so in the result.
///
/// The stages, in order: [`Setup::new`] (shooting cycle, tolerances), [`start`] (Anderson
/// acceleration or the initial cycles), [`newton_krylov`] (from the start's best iterate),
/// [`floquet_multipliers`] (from the last Krylov space), [`read_orbit`] (which reading
/// applies), [`fallback_integration`] when Newton did not converge, and the assembly of the
/// [`PeriodicResult`].
pub fn solve(
    s: &Scenario,
    opts: &PeriodicOptions,
    stop: &dyn Fn() -> bool,
) -> Result<PeriodicResult, SimError> {
    let start_time = Instant::now();
    let mut setup = Setup::new(s, opts);
    let mut sh = setup.shooter(s, stop);
    if sh.map.protocol() {
        // the protocol's targets, refused as the ordinary run refuses them
        crate::simulate::protocol_feasible(sh.map.physics())?;
    }
    let started = start(&mut sh, &setup, opts, stop)?;
    let mut newton = newton_krylov(&mut sh, &setup, opts, started)?;
    let multipliers = floquet_multipliers(&mut sh, &setup, opts, &mut newton)?;
    let stick = sh.map.physics().wall.stick;
    let (reading, detail) = read_orbit(&setup, opts, &newton, &multipliers, stick.is_exact());
    let (step, method, fallback_settle) = if newton.converged {
        let method = match (opts.method, newton.newton_start == newton.history.len()) {
            (Method::NewtonKrylov, _) => "newton-krylov",
            (Method::Anderson, true) => "anderson",
            (Method::Anderson, false) => "anderson+newton-krylov",
        };
        (sh.step(&newton.base, &newton.f_base), method, None)
    } else {
        let (step, settle) = fallback_integration(&mut sh, &setup, opts, &mut newton)?;
        (step, "integration", Some(settle))
    };
    // the orbit's cycle: a protocol period's duration is the map's output (the events')
    let f = &newton.f_base;
    let (cold_s, hot_s) = (f.cold_s, f.hot_s);
    let period = if sh.map.protocol() {
        f.duration_s
    } else {
        sh.map.period()
    };
    let orbit_lambda = newton.base[..setup.n].to_vec();
    let length = orbit_lambda.iter().sum::<f64>() * setup.dx;
    // the gel temperature at the orbit's cycle start (a component of the state under the
    // protocol with a thermal lag)
    let gel_temperature_k = sh
        .map
        .gel_coordinate()
        .zip(newton.base.get(setup.n))
        .map(|(g, x)| g.kelvin(*x));
    let newton_iterations = newton.history.len().saturating_sub(1);
    Ok(PeriodicResult {
        scenario: s.name.clone(),
        method: method.to_string(),
        converged: newton.converged,
        fallback_reason: newton.fallback_reason,
        reading,
        reading_detail: detail,
        step_m: step,
        speed_m_per_s: step / period,
        period_s: period,
        cold_s,
        hot_s,
        length_m: length,
        cycle_residual: newton.res,
        tol: setup.tol,
        period_integrations: sh.map.integrations,
        initial_cycles: match opts.method {
            Method::Anderson => 0,
            Method::NewtonKrylov => setup.m0,
        },
        newton_iterations,
        jacobian_vector_products: newton.jv,
        shooting_cycle: setup.cycle,
        multipliers,
        fd_delta: setup.delta,
        history: newton.history,
        fallback_settle,
        orbit_lambda,
        gel_temperature_k,
        elements: setup.n,
        rtol: s.numerics.rtol,
        stick,
        solver: crate::counters::Counters {
            wall_time_s: start_time.elapsed().as_secs_f64(),
            ..sh.map.counters.clone()
        },
    })
}

/// The shooting problem's fixed numbers: the cycle shot on, the mesh, the tolerance on the
/// cycle residual and the difference step.
struct Setup {
    /// Ordinary cycles before shooting (at least 1).
    m0: u32,
    /// The 0-based cycle whose forcing every period is integrated under.
    cycle: u32,
    n: usize,
    dx: f64,
    tol: f64,
    delta: f64,
    /// The scenario's numerics.rtol (the fallback's settle tolerance floor).
    rtol: f64,
}

impl Setup {
    fn new(s: &Scenario, opts: &PeriodicOptions) -> Setup {
        let m0 = opts.initial_cycles.max(1);
        // at most 100 MAX_PERIODIC_RTOL: a looser tolerance "converges" at the reference state
        let tol = opts
            .tol
            .unwrap_or((100.0 * s.numerics.rtol).clamp(1e-12, 100.0 * MAX_PERIODIC_RTOL));
        let delta = opts
            .fd_delta
            .unwrap_or_else(|| (100.0 * s.numerics.rtol).sqrt().clamp(1e-7, 1e-2));
        Setup {
            m0,
            cycle: shooting_cycle(s, m0),
            n: s.numerics.elements,
            dx: 0.0,
            tol,
            delta,
            rtol: s.numerics.rtol,
        }
    }

    /// The period map under the shooting cycle's forcing (room for the fallback's cycles after
    /// the shooting cycle is not needed: every period is integrated under its forcing); fills
    /// in the mesh from it.
    fn shooter<'a>(&mut self, s: &Scenario, stop: &'a dyn Fn() -> bool) -> Shooter<'a> {
        let map = PeriodMap::new(s, self.cycle + 1);
        self.dx = map.dx();
        self.n = map.elements();
        Shooter {
            map,
            cycle: self.cycle,
            stop,
            dx: self.dx,
        }
    }
}

/// The iterate after the start (Anderson's best, or the state after the initial cycles) and
/// what the start found.
struct Started {
    base: Vec<f64>,
    f_base: PeriodOutcome,
    history: Vec<NewtonRecord>,
    converged: bool,
    /// Ritz values of Anderson's difference pairs.
    anderson_ritz: Option<Vec<krylov::Ritz>>,
    /// Why Anderson stopped without converging.
    anderson_note: Option<String>,
    /// Anderson converged on the step criterion.
    by_step: bool,
}

/// The start: Anderson acceleration from the reference state (its period image is the first
/// ordinary cycle), or the initial cycles from the reference state, the last one under the
/// shooting cycle's forcing (base = state at its start, f_base = Phi(base)).
fn start(
    sh: &mut Shooter,
    setup: &Setup,
    opts: &PeriodicOptions,
    stop: &dyn Fn() -> bool,
) -> Result<Started, SimError> {
    let (n, dx, cycle, m0) = (setup.n, setup.dx, setup.cycle, setup.m0);
    // the reference state, with the gel at the hot bath's temperature (the run's start)
    let mut u = sh.map.state(&vec![1.0; n], None);
    Ok(match opts.method {
        Method::Anderson => {
            let a = anderson::anderson(
                sh,
                u,
                &anderson::AndersonOptions {
                    window: opts.window,
                    tol: setup.tol,
                    step_rtol: opts.step_rtol,
                    settle_hits: opts.settle_hits,
                    l0: dx * n as f64,
                    dx,
                    max_integrations: opts.anderson_integrations.min(opts.max_integrations),
                    cut: 1e-12,
                    fd_delta: setup.delta,
                },
            )?;
            Started {
                base: a.base,
                f_base: a.f_base,
                history: a.history,
                converged: a.converged,
                anderson_ritz: Some(a.ritz),
                anderson_note: a.reason,
                by_step: a.by_step,
            }
        }
        Method::NewtonKrylov => {
            for k in 0..m0 - 1 {
                let c = cycle + 1 - m0 + k;
                u = sh.map.apply(&u, c, stop)?.state().copied().collect();
            }
            let f = sh.apply(&u)?;
            Started {
                base: u,
                f_base: f,
                history: Vec::new(),
                converged: false,
                anderson_ritz: None,
                anderson_note: None,
                by_step: false,
            }
        }
    })
}

/// The state of the shooting after Newton-Krylov: the iterate, its image and residual, the
/// history, and what Newton did.
struct Newton {
    base: Vec<f64>,
    f_base: PeriodOutcome,
    /// ||Phi(base) - base||_inf.
    res: f64,
    history: Vec<NewtonRecord>,
    converged: bool,
    /// History entries of the start (Newton's iterations are numbered from here).
    newton_start: usize,
    /// The Krylov space of the last GMRES solve.
    last_krylov: Option<Krylov>,
    /// Jacobian-vector products (period integrations) spent.
    jv: usize,
    fallback_reason: Option<String>,
    used_min_norm: bool,
    /// Stopped at the period map's noise floor.
    at_floor: bool,
    anderson_ritz: Option<Vec<krylov::Ritz>>,
    anderson_note: Option<String>,
    by_step: bool,
}

/// Newton-Krylov from the start's iterate (nothing to do when the start converged): each step
/// solves (M - I) d = -F(u) by GMRES and is searched by [`newton_line_search`].
fn newton_krylov(
    sh: &mut Shooter,
    setup: &Setup,
    opts: &PeriodicOptions,
    started: Started,
) -> Result<Newton, SimError> {
    let tol = setup.tol;
    let newton_start = started.history.len();
    let mut r = residual(&started.base, &started.f_base);
    let res = inf_norm(&r);
    let mut nk = Newton {
        base: started.base,
        f_base: started.f_base,
        res,
        history: started.history,
        converged: started.converged,
        newton_start,
        last_krylov: None,
        jv: 0,
        fallback_reason: None,
        used_min_norm: false,
        at_floor: false,
        anderson_ritz: started.anderson_ritz,
        anderson_note: started.anderson_note,
        by_step: started.by_step,
    };
    for it in newton_start..=newton_start + opts.max_newton {
        if nk.converged {
            break;
        }
        let res = nk.res;
        let step_here = sh.step(&nk.base, &nk.f_base);
        if res.is_finite() && res <= tol {
            nk.history.push(NewtonRecord {
                iteration: it,
                residual: res,
                step_m: step_here,
                krylov_dimension: 0,
                min_norm: false,
                halvings: 0,
            });
            nk.converged = true;
            break;
        }
        if !res.is_finite() {
            nk.fallback_reason = Some(format!(
                "the cycle residual became {res} at Newton iteration {it}"
            ));
            break;
        }
        if it == newton_start + opts.max_newton {
            nk.fallback_reason = Some(format!(
                "no convergence in {} Newton iterations (residual {res:.2e} > tol {:.0e})",
                opts.max_newton, tol
            ));
            break;
        }
        if sh.map.integrations >= opts.max_integrations {
            nk.fallback_reason = Some(format!(
                "the budget of {} period integrations was spent (residual {res:.2e} > tol {:.0e})",
                opts.max_integrations, tol
            ));
            break;
        }
        // GMRES on (M - I) d = -r, M v = (Phi(base + eps v) - Phi(base)) / eps
        let b: Vec<f64> = r.iter().map(|x| -x).collect();
        let budget = opts
            .max_integrations
            .saturating_sub(sh.map.integrations + 1)
            .max(1);
        let (base, f_base, jv) = (&nk.base, &nk.f_base, &mut nk.jv);
        let mut apply = |v: &[f64], out: &mut Vec<f64>| -> Result<(), SimError> {
            sh.jacobian_vector(base, f_base, setup.delta, v, out)?;
            *jv += 1;
            Ok(())
        };
        let k = gmres(
            &b,
            opts.forcing,
            opts.max_krylov.min(budget),
            opts.singular_cut,
            &mut apply,
        )?;
        let accepted = newton_line_search(sh, opts, &nk.base, &k, res)?;
        nk.history.push(NewtonRecord {
            iteration: it,
            residual: res,
            step_m: step_here,
            krylov_dimension: k.dimension,
            min_norm: accepted.as_ref().is_some_and(|a| a.min_norm),
            halvings: accepted.as_ref().map_or(0, |a| a.halvings),
        });
        nk.last_krylov = Some(k);
        match accepted {
            Some(a) => {
                nk.used_min_norm |= a.min_norm;
                nk.base = a.trial;
                nk.f_base = a.image;
                r = a.residual;
                nk.res = a.res;
            }
            None if res <= 10.0 * tol => {
                // the residual is at the period map's noise floor: no step can reduce it
                nk.converged = true;
                nk.at_floor = true;
                break;
            }
            None => {
                nk.fallback_reason = Some(format!(
                    "the Newton step from residual {res:.2e} did not reduce it (full, minimum-norm \
                     and halved steps tried) at iteration {it}: the period map is not smooth \
                     enough here, or the residual is at the integration's noise floor"
                ));
                break;
            }
        }
    }
    Ok(nk)
}

/// A Newton step the line search accepted.
struct Accepted {
    trial: Vec<f64>,
    image: PeriodOutcome,
    residual: Vec<f64>,
    res: f64,
    min_norm: bool,
    halvings: usize,
}

/// The search along GMRES's solution `k` from `base` (residual `res`): the full step first;
/// the minimum-norm step when a multiplier sits at 1 or the full step does not reduce the
/// residual; each halved up to 3 times. None when no trial reduces the residual.
fn newton_line_search(
    sh: &mut Shooter,
    opts: &PeriodicOptions,
    base: &[f64],
    k: &Krylov,
    res: f64,
) -> Result<Option<Accepted>, SimError> {
    let near_one = k
        .ritz()
        .iter()
        .any(|t| (t.re.powi(2) + t.im.powi(2)).sqrt() < opts.neutral_tol);
    let mut candidates: Vec<(bool, &Vec<f64>)> = Vec::new();
    if !(near_one && k.dropped > 0) {
        candidates.push((false, &k.solution));
    }
    if k.dropped > 0 {
        candidates.push((true, &k.min_norm_solution));
    }
    for (min_norm, d) in candidates {
        let mut scale = 1.0;
        for halvings in 0..4 {
            let trial: Vec<f64> = base.iter().zip(d).map(|(a, x)| a + scale * x).collect();
            let f = match sh.apply(&trial) {
                Ok(f) => f,
                // an inadmissible trial is a too-long step: halve it
                Err(SimError::Solver { .. }) => {
                    scale *= 0.5;
                    continue;
                }
                Err(e) => return Err(e),
            };
            let rt = residual(&trial, &f);
            let nt = inf_norm(&rt);
            if nt.is_finite() && nt < res {
                return Ok(Some(Accepted {
                    trial,
                    image: f,
                    residual: rt,
                    res: nt,
                    min_norm,
                    halvings,
                }));
            }
            scale *= 0.5;
        }
    }
    Ok(None)
}

/// The Floquet multipliers, largest modulus first: from the last Krylov space (Newton's, else
/// Anderson's difference pairs); at a first-guess convergence, from a short Arnoldi run at the
/// orbit (stored as Newton's last space).
fn floquet_multipliers(
    sh: &mut Shooter,
    setup: &Setup,
    opts: &PeriodicOptions,
    nk: &mut Newton,
) -> Result<Vec<Multiplier>, SimError> {
    let anderson_ritz = nk
        .anderson_ritz
        .take()
        .filter(|r| !r.is_empty() && nk.last_krylov.is_none());
    if nk.last_krylov.is_none() && anderson_ritz.is_none() && nk.converged {
        let b: Vec<f64> = (0..nk.base.len()).map(|e| (1.0 + e as f64).sin()).collect();
        let (base, f_base, jv) = (&nk.base, &nk.f_base, &mut nk.jv);
        let mut apply = |v: &[f64], out: &mut Vec<f64>| -> Result<(), SimError> {
            sh.jacobian_vector(base, f_base, setup.delta, v, out)?;
            *jv += 1;
            Ok(())
        };
        nk.last_krylov = Some(gmres(&b, 1e-3, 6, opts.singular_cut, &mut apply)?);
    }
    let mut m: Vec<Multiplier> = nk
        .last_krylov
        .as_ref()
        .map(|k| k.ritz())
        .or(anderson_ritz)
        .unwrap_or_default()
        .into_iter()
        .map(|t| {
            let (re, im) = (t.re + 1.0, t.im);
            let modulus = (re * re + im * im).sqrt();
            Multiplier {
                re,
                im,
                modulus,
                ritz_residual: t.residual,
                cycles_per_decade: (modulus < 1.0 && modulus > 0.0).then(|| -1.0 / modulus.log10()),
            }
        })
        .collect();
    m.sort_by(|a, b| b.modulus.total_cmp(&a.modulus));
    Ok(m)
}

/// Which reading of the orbit applies (docs/periodic.md) and its explanation, with notes on
/// how the iteration stopped.
fn read_orbit(
    setup: &Setup,
    opts: &PeriodicOptions,
    nk: &Newton,
    multipliers: &[Multiplier],
    exact: bool,
) -> (Reading, String) {
    let (res, tol) = (nk.res, setup.tol);
    let near_one = multipliers
        .iter()
        .find(|m| ((m.re - 1.0).powi(2) + m.im.powi(2)).sqrt() < opts.neutral_tol);
    let (reading, mut detail) = match (nk.converged, near_one) {
        (false, Some(m)) => (
            Reading::Unresolved,
            format!(
                "Newton did not converge; its Krylov space has a multiplier at 1 (mu = \
                 {:.6}{:+.1e}i): {}; the step is the fallback integration's",
                m.re,
                m.im,
                if exact {
                    "the neutral directions of an exactly stuck core (exact stick law: the \
                     orbit is one of a family, and the period map is not smooth there)"
                } else {
                    "a creeping mode (regularised stick law)"
                }
            ),
        ),
        (false, None) => (
            Reading::Unresolved,
            "Newton did not converge; the step is the fallback integration's".to_string(),
        ),
        (true, Some(m)) if exact => (
            Reading::NeutralFamily,
            format!(
                "a multiplier at 1 (mu = {:.6}{:+.1e}i, within {:.0e}) under the exact stick \
                 law: an exactly stuck core makes the orbit one of a family; {} Newton steps \
                 picked this member",
                m.re,
                m.im,
                opts.neutral_tol,
                if nk.used_min_norm {
                    "minimum-norm"
                } else {
                    "full"
                }
            ),
        ),
        (true, Some(m)) => (
            Reading::Creeping,
            format!(
                "a multiplier at 1 (mu = {:.6}{:+.1e}i, within {:.0e}) under the regularised \
                 stick law: a creeping mode, a transient along it lasts ~{:.0} cycles",
                m.re,
                m.im,
                opts.neutral_tol,
                1.0 / (1.0 - m.modulus).abs().max(f64::MIN_POSITIVE)
            ),
        ),
        (true, None) => (
            Reading::Isolated,
            match multipliers.first() {
                Some(m) => format!(
                    "isolated orbit: dominant multiplier |mu| = {:.4} (a transient decays tenfold \
                     in {} cycles)",
                    m.modulus,
                    m.cycles_per_decade
                        .map_or("-".to_string(), |c| format!("{c:.1}"))
                ),
                None => "isolated orbit".to_string(),
            },
        ),
    };
    if nk.at_floor {
        detail.push_str(&format!(
            "; Newton stopped at the integration's noise floor (residual {res:.1e}, within 10x \
             the tolerance {tol:.0e}; tighten numerics.rtol to go lower)"
        ));
    }
    if nk.by_step {
        detail.push_str(&format!(
            "; converged on the step: it and the length changed by at most {:.0e} (relative) \
             over the last {} iterates (cycle residual {res:.1e})",
            opts.step_rtol.unwrap_or(f64::NAN),
            opts.settle_hits
        ));
    }
    if let Some(why) = &nk.anderson_note {
        detail.push_str(&format!(
            "; Anderson acceleration stopped ({why}) and Newton-Krylov continued from its best \
             iterate"
        ));
    }
    (reading, detail)
}

/// The fallback when Newton did not converge: integrate periods from the best iterate until
/// the settle criterion holds. Leaves the last iterate and its residual in `nk`; returns the
/// last step and the settle evidence.
fn fallback_integration(
    sh: &mut Shooter,
    setup: &Setup,
    opts: &PeriodicOptions,
    nk: &mut Newton,
) -> Result<(f64, SettleEvidence), SimError> {
    let dx = setup.dx;
    let l0 = sh.map.dx() * setup.n as f64;
    let mut ev = SettleEvidence::new(opts.fallback_rtol.max(300.0 * setup.rtol), true);
    let mut cycles = Vec::new();
    let mut u = nk.base.clone();
    let mut f = nk.f_base.clone();
    let mut step = sh.step(&u, &f);
    for index in 1..=opts.fallback_cycles {
        step = sh.step(&u, &f);
        cycles.push(crate::observe::CycleRecord {
            index,
            step_m: step,
            centre_m: 0.0,
            length_m: f.lambda.iter().sum::<f64>() * dx,
            alpha_swell: None,
            alpha_deswell: None,
            eps_max: 0.0,
            eps_ap: None,
            eps_back_swell: 0.0,
            eps_front_swell: 0.0,
            stuck_length_m: 0.0,
            stuck_fraction: 0.0,
            max_sign_changes: 0,
            end_s: 0.0,
            cold_s: None,
            hot_s: None,
            timed_out: false,
            min_length_m: 0.0,
            swell_time_s: None,
            deswell_time_s: None,
        });
        if ev.end_cycle(&cycles, l0) {
            break;
        }
        u = f.state().copied().collect();
        f = sh.apply(&u)?;
    }
    nk.base = u;
    nk.res = inf_norm(&residual(&nk.base, &f));
    nk.f_base = f;
    Ok((step, ev))
}

/// The dense monodromy matrix M = dPhi/du at the orbit of `r` by forward differences of
/// period integrations, column by column with the solver's difference step (one integration
/// per component of the state, and one: for checking the Krylov multipliers at small N). The
/// state is the stretches, and under the protocol with a thermal lag the gel temperature's
/// coordinate ([`map::GelCoordinate`]).
pub fn dense_monodromy(
    s: &Scenario,
    r: &PeriodicResult,
    stop: &dyn Fn() -> bool,
) -> Result<nalgebra::DMatrix<f64>, SimError> {
    let mut map = PeriodMap::new(s, r.shooting_cycle + 1);
    let orbit = map.state(&r.orbit_lambda, r.gel_temperature_k);
    let n = orbit.len();
    let base: Vec<f64> = map
        .apply(&orbit, r.shooting_cycle, stop)?
        .state()
        .copied()
        .collect();
    let mut m = nalgebra::DMatrix::zeros(n, n);
    let mut u = orbit.clone();
    for j in 0..n {
        u[j] += r.fd_delta;
        let f = map.apply(&u, r.shooting_cycle, stop)?;
        u[j] = orbit[j];
        for (i, (a, b)) in f.state().zip(&base).enumerate() {
            m[(i, j)] = (a - b) / r.fd_delta;
        }
    }
    Ok(m)
}
