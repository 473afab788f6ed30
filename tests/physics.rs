//! Physical and numerical properties of the dynamic model (docs/testing.md lists what each proves).

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;
mod common;
use common::{scenario, simulate, zip_eq};

use gelcrawl::geometry::Confined;
use gelcrawl::model::{Crawler, SolverParameters};
use gelcrawl::physics::Physics;
use gelcrawl::scenario::{FrictionLaw, Scenario, load_scenario};
use gelcrawl::simulate::{RunResult, SimError, StepEvent, run, run_physics, run_with_parameters};

fn steps(r: &RunResult) -> Vec<f64> {
    r.cycles.iter().map(|c| c.step_m).collect()
}

/// Without wall friction (mu = 0, only the lubrication drag) every slice is free: the strain
/// stays uniform and follows the scalar relaxation law of a free slice,
///   d lambda/dt = -lambda s_eq(phi(lambda), T(t)) / (zeta(t) k),
/// and the centre does not move (the drag is symmetric).
#[test]
fn frictionless_gel_relaxes_uniformly_like_a_single_slice() {
    let mut s = scenario(&[
        "schedule.cycles=1",
        "numerics.elements=40",
        "numerics.rtol=1e-8",
    ]);
    // the library builds a frictionless model although scenario files must have mu_plus > 0
    s.friction.law = FrictionLaw::Explicit {
        mu_plus: 0.0,
        mu_minus: 0.0,
    };
    let crawler = Crawler::new(&s);
    let geom: Confined = *crawler.geom();
    let mut samples: Vec<(f64, f64, f64, f64)> = Vec::new(); // t, mean lambda, spread, centre
    let mut obs = |e: &StepEvent| -> gelcrawl::Result<()> {
        let l = e.snapshot.lambda;
        let mean = l.iter().sum::<f64>() / l.len() as f64;
        let spread = l.iter().fold(0.0f64, |m, x| m.max((x - mean).abs()));
        samples.push((e.snapshot.t, mean, spread, e.snapshot.centre()));
        Ok(())
    };
    let r = run(&s, &mut obs, &|| false).unwrap();
    assert_eq!(r.cycles.len(), 1);

    // reference: the scalar ODE by classical RK4 with dt = 0.01 s (error ~1e-10 between kinks)
    let slice = |t: f64, lambda: f64| {
        let f = crawler.forcing(t);
        let (phi, _) = geom.phi(lambda);
        let (seq, _) = crawler.gel().stress(&f.mixing, phi);
        -lambda * seq / (f.zeta * geom.k(phi))
    };
    let (mut t, mut lambda, dt) = (0.0, 1.0, 0.01);
    let mut worst: f64 = 0.0;
    let mut spread_max: f64 = 0.0;
    let centre0 = samples[0].3;
    let mut centre_drift: f64 = 0.0;
    for &(ts, mean, spread, centre) in &samples {
        while t + dt <= ts {
            let k1 = slice(t, lambda);
            let k2 = slice(t + dt / 2.0, lambda + dt / 2.0 * k1);
            let k3 = slice(t + dt / 2.0, lambda + dt / 2.0 * k2);
            let k4 = slice(t + dt, lambda + dt * k3);
            lambda += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            t += dt;
        }
        let exact = lambda + (ts - t) * slice(t, lambda);
        // f64::max drops NaN: a non-finite sample must fail, not vanish
        assert!(mean.is_finite() && exact.is_finite() && spread.is_finite() && centre.is_finite());
        worst = worst.max((mean - exact).abs());
        spread_max = spread_max.max(spread);
        centre_drift = centre_drift.max((centre - centre0).abs());
    }
    // BDF at rtol 1e-8 on O(1) stretches: global error well below 1e-5
    assert!(
        worst < 1e-5,
        "mean stretch differs from the scalar law by {worst:e}"
    );
    // drag forces are ~1e-7 of the osmotic forces, so the profile is uniform to that level
    assert!(spread_max < 1e-6, "strain non-uniformity {spread_max:e}");
    let l0 = geom.reference_length;
    assert!(
        centre_drift < 1e-9 * l0,
        "centre moved by {centre_drift:e} m"
    );
}

/// A symmetric ratchet (s/w = 0, mu_plus = mu_minus) has no preferred direction: the mean step
/// vanishes to round-off relative to L0.
#[test]
fn symmetric_ratchet_does_not_crawl() {
    let r = simulate(&scenario(&["friction.s_over_w=0", "schedule.cycles=3"]));
    let l0 = r.derived.reference_length_m;
    let m = r.mean_step_m.unwrap();
    assert!(
        m.abs() < 1e-10 * l0,
        "mean step {m:e} m with a symmetric wall"
    );
}

/// Turning the ratchet round (mu_plus <-> mu_minus) mirrors the motion: every step reverses.
/// The two runs are mirror images only up to the time integrator's error (the state vector and
/// its error weights are not mirror-symmetric), hence a tolerance at the level of rtol.
#[test]
fn reversed_ratchet_reverses_every_step() {
    let base = scenario(&["schedule.cycles=3", "numerics.rtol=1e-8"]);
    let d = gelcrawl::derived::Derived::new(&base);
    let mut mirrored = base.clone();
    mirrored.friction.law = FrictionLaw::Explicit {
        mu_plus: d.mu_minus,
        mu_minus: d.mu_plus,
    };
    let (a, b) = (steps(&simulate(&base)), steps(&simulate(&mirrored)));
    for (x, y) in zip_eq(&a, &b) {
        assert!((x + y).abs() < 1e-5 * x.abs(), "step {x} vs mirrored {y}");
    }
}

/// The energy state of the chain at one accepted step (docs/model.md §5, "Free energy and
/// dissipation").
#[derive(Debug, Clone, Copy)]
struct EnergyState {
    t: f64,
    bath: f64,
    gel: f64,
    /// Free energy E = sum_e dX w(phi_e) [J] (`Gel::free_energy`).
    energy: f64,
    /// Friction power D_f = -sum_i a_i tau_i v_i and viscous (poroelastic) power
    /// D_v = sum_e A_e zeta k_e lambda_dot_e^2 dX / lambda_e [W].
    d_fric: f64,
    d_visc: f64,
    /// D = -dE/dt at fixed temperature = -sum_e A_e s_eq,e lambda_dot_e dX [W].
    release: f64,
    /// sum_e |A_e s_eq,e| (lambda_e + atol / rtol) dX [J]: the change of E that a relative
    /// error of 1 in every stretch would make (times rtol: the integrator's local error).
    scale: f64,
}

/// Runs `s` and returns the energy state at every accepted step, checking at each that every
/// node's friction power and every element's viscous power is non-negative.
fn energy_trace(s: &Scenario) -> (Vec<EnergyState>, RunResult) {
    let atol_over_rtol = s.numerics.atol / s.numerics.rtol;
    let mut out = Vec::new();
    let mut obs = |e: &StepEvent| -> gelcrawl::Result<()> {
        let (cr, snap, c) = (e.crawler, &e.snapshot, e.coefficients);
        let (lambda, v, dx) = (snap.lambda, snap.v, snap.dx);
        let f = cr.forcing(snap.t);
        let geom = cr.geom();
        let (mut energy, mut d_visc, mut release, mut scale) = (0.0, 0.0, 0.0, 0.0);
        for (el, &l) in lambda.iter().enumerate() {
            let phi = geom.phi(l).0;
            energy += dx * cr.gel().free_energy(&f.mixing, phi);
            let rate = (v[el + 1] - v[el]) / dx;
            let area = geom.area(phi).0;
            let visc = area * f.zeta * geom.k(phi) * rate * rate * dx / l;
            assert!(visc >= 0.0, "viscous power {visc:e} at t = {}", snap.t);
            d_visc += visc;
            let force = c.area[el] * c.s[el];
            release -= force * rate * dx;
            scale += force.abs() * (l + atol_over_rtol) * dx;
        }
        let mut d_fric = 0.0;
        for i in 0..v.len() {
            let p = -c.wall_area[i] * cr.wall_shear(c, v, i) * v[i];
            assert!(
                p >= 0.0,
                "friction power {p:e} < 0 at node {i}, t = {}",
                snap.t
            );
            d_fric += p;
        }
        out.push(EnergyState {
            t: snap.t,
            bath: e.bath_temperature,
            gel: e.gel_temperature,
            energy,
            d_fric,
            d_visc,
            release,
            scale,
        });
        Ok(())
    };
    let r = run(s, &mut obs, &|| false).expect("run succeeds");
    (out, r)
}

/// Thermodynamics of the model (docs/model.md §5): the free energy E (elastic + mixing,
/// `Gel::free_energy`) is the potential of the relaxation law, so at every accepted step the
/// dissipation D = -dE/dt|_T is non-negative and equals the friction plus viscous power
/// (the power of the nodal force balance), and on every constant-bath interval (no thermal
/// lag: the gel temperature is the bath's) E plus the work done against friction never
/// increases and the energy balance E + W_fric + W_visc is conserved. For both stick laws, on
/// the crawling default and on the locked s/w = 0.3 case, at the default rtol.
///
/// Tolerances. Per accepted interval of length h, the work is the trapezoid of the powers at
/// its ends; where a power is monotone over the interval the trapezoid is within
/// h |D(t1) - D(t0)| / 2 of the integral (the integral lies between the left and right sums).
/// The integrator's local error is rtol-weighted: it moves E by at most about
/// rtol sum_e |A s_eq| (lambda + atol/rtol) dX (`EnergyState::scale`); BDF's error
/// estimate is an RMS norm of a predicted error, so a factor 10 of margin on that term.
/// Measured (docs/model.md §11, "Energy balance"): the worst per-interval balance is 0.025 to
/// 0.046 of its tolerance, and E + W_fric falls on every interval.
#[test]
fn free_energy_plus_friction_work_never_increases_and_the_dissipation_is_non_negative() {
    let mut report = Vec::new();
    for stick in ["exact", "regularised"] {
        for sw in ["0.5", "0.3"] {
            let s = scenario(&[
                "schedule.cycles=2",
                &format!("friction.stick={stick}"),
                &format!("friction.s_over_w={sw}"),
            ]);
            assert_eq!(
                s.kinetics.thermal_lag, 0.0,
                "the check needs no thermal lag"
            );
            let rtol = s.numerics.rtol;
            let (trace, r) = energy_trace(&s);
            let residual = r.solver.max_force_residual;
            let mut worst_instant: f64 = 0.0;
            for st in &trace {
                // D - D_f - D_v = sum_i g_i v_i, the power of the nodal residuals: at most
                // (N + 1) x the relative force residual (< 1e-9, the test below) of D, so
                // 1e-6 relative leaves a factor 10 at N = 100 (measured: < 2e-13)
                let total = st.d_fric + st.d_visc;
                assert!(
                    st.release.is_finite() && total.is_finite() && st.energy.is_finite(),
                    "{st:?}"
                );
                let gap = (st.release - total).abs();
                let bound = 1e-6 * total.max(st.release.abs()) + 1e-30;
                worst_instant = worst_instant.max(gap / (total.max(st.release.abs()) + 1e-30));
                assert!(
                    gap <= bound,
                    "{stick}, s/w {sw}: dissipation {:e} but D_f + D_v = {total:e} at t = {}",
                    st.release,
                    st.t
                );
                assert!(
                    st.release >= -bound,
                    "{stick}, s/w {sw}: dissipation {:e} < 0 at t = {}",
                    st.release,
                    st.t
                );
            }
            let (mut intervals, mut worst_balance, mut worst_monotone) =
                (0usize, 0.0f64, f64::NEG_INFINITY);
            let (mut released, mut fric_work, mut visc_work) = (0.0, 0.0, 0.0);
            for w in trace.windows(2) {
                let (a, b) = (w[0], w[1]);
                if !(a.bath == b.bath && a.gel == b.gel && a.gel == a.bath && b.gel == b.bath) {
                    continue; // a ramp: the free energy changes with T
                }
                intervals += 1;
                let h = b.t - a.t;
                let wf = 0.5 * h * (a.d_fric + b.d_fric);
                let wv = 0.5 * h * (a.d_visc + b.d_visc);
                let quadrature =
                    0.5 * h * ((b.d_fric - a.d_fric).abs() + (b.d_visc - a.d_visc).abs());
                let tol = quadrature + 10.0 * rtol * a.scale.max(b.scale);
                let de = b.energy - a.energy;
                let balance = de + wf + wv;
                worst_balance = worst_balance.max(balance.abs() / tol);
                worst_monotone = worst_monotone.max((de + wf) / tol);
                assert!(
                    de + wf <= tol,
                    "{stick}, s/w {sw}: E + W_fric rose by {:e} J (tolerance {tol:e}) over [{}, {}]",
                    de + wf,
                    a.t,
                    b.t
                );
                assert!(
                    balance.abs() <= tol,
                    "{stick}, s/w {sw}: energy balance off by {balance:e} J (tolerance {tol:e}; \
                     dE {de:e}, W_fric {wf:e}, W_visc {wv:e}) over [{}, {}]",
                    a.t,
                    b.t
                );
                released -= de;
                fric_work += wf;
                visc_work += wv;
            }
            // the check must have covered the plateaus, and both kinds of dissipation
            assert!(
                intervals > trace.len() / 2,
                "{intervals} of {} intervals",
                trace.len()
            );
            assert!(fric_work > 0.0 && visc_work > 0.0);
            report.push(format!(
                "{stick:11} s/w {sw}: {intervals} intervals, E released {released:.4e} J, \
                 W_fric {fric_work:.4e} J, W_visc {visc_work:.4e} J, worst balance/tol \
                 {worst_balance:.3}, worst (dE + W_fric)/tol {worst_monotone:.3}, worst \
                 |D - D_f - D_v| / D {worst_instant:.1e}, force residual {residual:.1e}"
            ));
        }
    }
    eprintln!("{}", report.join("\n"));
}

/// Every accepted step satisfies the nodal force balance to solver precision.
#[test]
fn force_balance_at_every_accepted_step() {
    let r = simulate(&scenario(&["schedule.cycles=2"]));
    // the inner velocity solve stops at a relative Newton step of 1e-10 (or after a full step
    // below 1e-7, whose quadratic successor would be ~1e-14): residuals ~1e-9 of the forces
    assert!(
        r.solver.max_force_residual < 1e-9,
        "force residual {:e}",
        r.solver.max_force_residual
    );
}

/// BDF and ESDIRK34 (and TR-BDF2) are different integrators of the same equations: their mean
/// steps agree within a small multiple of the tolerance.
#[test]
fn solvers_agree() {
    let mut steps = Vec::new();
    for solver in ["bdf", "esdirk34", "tr-bdf2"] {
        let r = simulate(&scenario(&[
            "schedule.cycles=2",
            "numerics.rtol=1e-7",
            &format!("numerics.solver={solver}"),
        ]));
        steps.push(r.mean_step_m.unwrap());
    }
    for s in &steps[1..] {
        assert!((s - steps[0]).abs() < 1e-4 * steps[0].abs(), "{steps:?}");
    }
}

/// Friction locking with the default calibration: s/w = 0.3 locks at c = 0.67 (a stuck core,
/// steps decaying to creep), s/w = 0.5 crawls (docs/model.md §8).
#[test]
fn locking_verdict_on_both_sides_of_the_threshold() {
    let crawl = simulate(&scenario(&["schedule.cycles=4"]));
    let lock = simulate(&scenario(&["schedule.cycles=4", "friction.s_over_w=0.3"]));
    assert!(!crawl.locked && crawl.locking.stuck_fraction < 0.01);
    assert!(lock.locked && lock.locking.stuck_fraction > 0.2);
    let ratio = lock.locking.step_ratio_last_first.unwrap();
    assert!(
        ratio < 0.1,
        "locked steps should decay, last/first = {ratio}"
    );
}

/// Regression guard of the calibration, not a validation: mu_inf and mu_bar were calibrated on
/// this very point (c = 0.67, s/w = 0.5, measured 0.32 cm per cycle; docs/model.md §10), so this
/// only checks that the calibrated steady step is still reproduced within 10 %.
#[test]
fn calibration_regression_guard_default_step_is_the_measured_0_32_cm() {
    let crawl = simulate(&scenario(&["schedule.cycles=4"]));
    let step = crawl.mean_step_steady_m.unwrap();
    assert!((step - 0.0032).abs() < 0.1 * 0.0032, "step {step}");
}

/// The Afroze et al. chi(T, phi) law gives the volume transition by itself: swollen below the
/// LCST, collapsed above it, and a crawler driven by a sine schedule with it steps forward.
#[test]
fn afroze_law_swells_cold_collapses_hot_and_crawls() {
    let text = include_str!("../scenarios/example-sine-afroze.toml");
    let o: Vec<String> = ["schedule.cycles=2", "numerics.elements=40"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let s = load_scenario(text, "afroze", &o).unwrap();
    assert!(matches!(
        s.material.chi_law,
        gelcrawl::scenario::ChiLaw::Afroze { .. }
    ));
    let d = gelcrawl::derived::Derived::new(&s);
    assert!(
        d.eps_swollen > 0.0 && d.eps_collapsed < 0.0,
        "{} {}",
        d.eps_swollen,
        d.eps_collapsed
    );
    let r = simulate(&s);
    assert!(
        r.cycles.iter().all(|c| c.step_m > 0.0),
        "steps {:?}",
        steps(&r)
    );
}

/// The velocity solve's knobs reach the solver through `simulate::run_with_parameters`: the
/// defaults reproduce `run_physics` bit for bit; a velocity tolerance a hundred times tighter
/// (1e-12 against 1e-10) costs more Newton iterations per velocity solve (the quadratic phase
/// runs one step further); and a budget of one Newton iteration cannot solve the initial state
/// from rest, so the run fails with a solver error that says so.
#[test]
fn solver_parameters_reach_the_velocity_solve() {
    let s = scenario(&[
        "schedule.cycles=2",
        "numerics.elements=30",
        "friction.stick=regularised",
    ]);
    let physics = Physics::new(&s);
    let mut quiet = |_: &StepEvent| -> gelcrawl::Result<()> { Ok(()) };
    let default = run_with_parameters(&physics, SolverParameters::default(), &mut quiet, &|| false)
        .expect("default run");
    let same = run_physics(&physics, &mut quiet, &|| false).expect("run_physics");
    assert_eq!(steps(&default), steps(&same));
    assert_eq!(
        default.solver.velocity_iterations,
        same.solver.velocity_iterations
    );
    let per_solve = |r: &RunResult| {
        assert!(r.solver.velocity_solves > 0);
        r.solver.velocity_iterations as f64 / r.solver.velocity_solves as f64
    };
    let tight = SolverParameters {
        velocity_tol: 1e-12,
        ..SolverParameters::default()
    };
    let tight = run_with_parameters(&physics, tight, &mut quiet, &|| false).expect("tight run");
    assert!(
        per_solve(&tight) > per_solve(&default),
        "iterations per velocity solve: {} at velocity_tol = 1e-12, {} at 1e-10",
        per_solve(&tight),
        per_solve(&default)
    );
    let starved = SolverParameters {
        velocity_max_iterations: 1,
        ..SolverParameters::default()
    };
    match run_with_parameters(&physics, starved, &mut quiet, &|| false) {
        Err(e @ SimError::Solver { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("did not converge in 1 iterations"),
                "the error names the velocity solve: {msg}"
            );
        }
        other => panic!("a one-iteration velocity budget must fail the run: {other:?}"),
    }
    // the same knobs from the scenario file (`[numerics]`, docs/scenario.md) reach the solve
    // through the ordinary `run`
    let from_file = scenario(&[
        "schedule.cycles=2",
        "numerics.elements=30",
        "friction.stick=regularised",
        "numerics.velocity_tol=1e-12",
    ]);
    let tight_file = run(&from_file, &mut quiet, &|| false).expect("velocity_tol from the file");
    assert_eq!(
        tight_file.solver.velocity_iterations, tight.solver.velocity_iterations,
        "numerics.velocity_tol = 1e-12 from the file runs as SolverParameters {{ velocity_tol: 1e-12 }}"
    );
    let starved_file = scenario(&[
        "schedule.cycles=2",
        "numerics.elements=30",
        "friction.stick=regularised",
        "numerics.velocity_max_iterations=1",
    ]);
    assert!(
        matches!(
            run(&starved_file, &mut quiet, &|| false),
            Err(SimError::Solver { .. })
        ),
        "numerics.velocity_max_iterations = 1 from the file must fail the run"
    );
}
