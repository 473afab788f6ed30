//! Physical and numerical properties of the dynamic model (issue 2's test list).

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use gelcrawl::geometry::Confined;
use gelcrawl::model::Crawler;
use gelcrawl::scenario::{DEFAULT_SCENARIO_TOML, FrictionLaw, Scenario, load_scenario};
use gelcrawl::simulate::{RunResult, StepEvent, run};

fn scenario(overrides: &[&str]) -> Scenario {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    load_scenario(DEFAULT_SCENARIO_TOML, "test", &o).expect("valid test scenario")
}

fn simulate(s: &Scenario) -> RunResult {
    let mut obs = |_: &StepEvent| -> Result<(), String> { Ok(()) };
    run(s, &mut obs, &|| false).expect("run succeeds")
}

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
    let mut obs = |e: &StepEvent| -> Result<(), String> {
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
        let (seq, _) = crawler.gel.stress(&f.mixing, phi);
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
    for (x, y) in a.iter().zip(&b) {
        assert!((x + y).abs() < 1e-5 * x.abs(), "step {x} vs mirrored {y}");
    }
}

/// Every accepted step satisfies the nodal force balance to solver precision, and polymer is
/// conserved exactly (phi A lambda per reference length is constant by construction).
#[test]
fn force_balance_and_polymer_conservation() {
    let s = scenario(&["schedule.cycles=2"]);
    let crawler = Crawler::new(&s);
    let geom = *crawler.geom();
    let reference = geom.polymer_per_length(1.0) * geom.reference_length;
    let mut worst_polymer: f64 = 0.0;
    let mut obs = |e: &StepEvent| -> Result<(), String> {
        let total: f64 = e
            .snapshot
            .lambda
            .iter()
            .map(|&l| geom.polymer_per_length(l) * e.snapshot.dx)
            .sum();
        assert!(
            total.is_finite(),
            "non-finite polymer volume at t = {}",
            e.snapshot.t
        );
        worst_polymer = worst_polymer.max((total / reference - 1.0).abs());
        Ok(())
    };
    let r = run(&s, &mut obs, &|| false).unwrap();
    // the inner velocity solve stops at a relative Newton step of 1e-10 (or after a full step
    // below 1e-7, whose quadratic successor would be ~1e-14): residuals ~1e-9 of the forces
    assert!(
        r.solver.max_force_residual < 1e-9,
        "force residual {:e}",
        r.solver.max_force_residual
    );
    assert!(
        worst_polymer < 1e-12,
        "polymer changed by {worst_polymer:e}"
    );
}

/// The steady mean step converges as the mesh is refined, with an observed order >= 1.
///
/// The error changes sign between refinements (stick zones and the anchor point fall between
/// nodes differently at each N), so successive differences are not a clean measure; the order
/// is measured against a finer reference solution (N = 400) instead: e_N = |step_N - step_400|.
/// Time-integration error at rtol 1e-9 is ~1e-10 m, far below the spatial errors (~1e-7 m).
#[test]
fn mean_step_converges_under_mesh_refinement() {
    let mut results = Vec::new();
    for n in [25, 50, 100, 200, 400] {
        let r = simulate(&scenario(&[
            "schedule.cycles=3",
            "numerics.rtol=1e-9",
            "numerics.atol=1e-12",
            &format!("numerics.elements={n}"),
        ]));
        results.push(r.mean_step_steady_m.unwrap());
    }
    let reference = results[4];
    let e: Vec<f64> = results[..4].iter().map(|s| (s - reference).abs()).collect();
    let orders: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("steps {results:?}, errors {e:?}, orders {orders:?}");
    for p in &orders {
        assert!(*p >= 1.0, "observed order {p} (steps {results:?})");
    }
    // at the default N = 100 the step is converged to better than 1e-3 relative
    assert!(e[2] < 1e-3 * reference.abs());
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
