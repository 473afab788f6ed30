//! The periodic-orbit solver and the settle criterion (docs/periodic.md). The default suite
//! holds the cheap checks (N = 25 or short runs); the long brute-force comparisons are
//! ignored tests (`cargo test --release --test periodic -- --ignored --nocapture`).

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;
mod common;
use common::zip_eq;

use gelcrawl::periodic::{self, PeriodicOptions, Reading};
use gelcrawl::scenario::{self, Scenario};
use gelcrawl::simulate::{self, RunResult, StepEvent};

fn scenario(overrides: &[&str]) -> Scenario {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    scenario::load(None, &o).expect("valid overrides").scenario
}

fn run(s: &Scenario) -> RunResult {
    let mut quiet = |_: &StepEvent| -> gelcrawl::Result<()> { Ok(()) };
    simulate::run(s, &mut quiet, &|| false).expect("the run succeeds")
}

const FAST_40: [&str; 3] = [
    "schedule.t_cold=40 s",
    "schedule.t_hot=120 s",
    "schedule.t_ramp=2 s",
];
const FAST_20: [&str; 3] = [
    "schedule.t_cold=20 s",
    "schedule.t_hot=60 s",
    "schedule.t_ramp=2 s",
];

fn with(base: &[&str], extra: &[&str]) -> Scenario {
    let all: Vec<&str> = base.iter().chain(extra).copied().collect();
    scenario(&all)
}

#[test]
fn krylov_multipliers_match_the_dense_monodromy_at_n25() {
    // the 40 s / 120 s schedule at N = 25, rtol 1e-9: the Ritz values of the last Newton
    // step's Krylov space against the eigenvalues of the dense monodromy matrix (25 + 1
    // period integrations, nalgebra's Schur decomposition)
    let s = with(&FAST_40, &["numerics.elements=25", "numerics.rtol=1e-9"]);
    let r = periodic::solve(&s, &PeriodicOptions::default(), &|| false).unwrap();
    assert!(r.converged, "{:?}", r.fallback_reason);
    assert!(r.step_m.is_finite() && r.step_m > 0.0);
    let m = periodic::dense_monodromy(&s, &r, &|| false).unwrap();
    let dense = common::eigenvalues_by_modulus(&m);
    eprintln!(
        "dense monodromy eigenvalues (largest first): {:?}",
        &dense[..6]
    );
    eprintln!("Krylov multipliers: {:?}", r.multipliers);
    // the dominant multiplier is resolved by the Krylov space: same modulus within the
    // difference quotients' error (delta ~ 3e-4 gives O(1e-3) in M) plus its Ritz residual
    let k = r.multipliers[0];
    let d = dense[0];
    let tol = 5e-3 + k.ritz_residual;
    assert!(
        (k.modulus - d.0.hypot(d.1)).abs() < tol,
        "dominant multiplier: Krylov {} vs dense {:?} (tol {tol})",
        k.modulus,
        d
    );
    // every well-resolved Ritz value (residual < 1e-2) is within its residual (+ the
    // difference error) of some dense eigenvalue
    for mu in r.multipliers.iter().filter(|m| m.ritz_residual < 1e-2) {
        let nearest = dense
            .iter()
            .map(|z| (z.0 - mu.re).hypot(z.1 - mu.im))
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 5e-3 + mu.ritz_residual,
            "{mu:?}: nearest {nearest}"
        );
    }
    // a stable orbit: every multiplier inside the unit circle (finite, so no NaN slips by)
    for z in &dense {
        let modulus = z.0.hypot(z.1);
        assert!(modulus.is_finite() && modulus < 1.0, "{z:?}");
    }
}

#[test]
fn the_orbit_is_a_fixed_point_of_one_more_period() {
    // the orbit's stretches come back after a period (cycle residual within the tolerance)
    // and its step is the step of that period
    // (on the residual alone: the default also stops on the step, see below)
    let s = with(&FAST_20, &["numerics.elements=25", "numerics.rtol=1e-9"]);
    let opts = PeriodicOptions {
        step_rtol: None,
        ..PeriodicOptions::default()
    };
    let r = periodic::solve(&s, &opts, &|| false).unwrap();
    assert!(r.converged);
    assert!(
        r.cycle_residual <= r.tol,
        "{} > {}",
        r.cycle_residual,
        r.tol
    );
    assert_eq!(r.reading, Reading::Isolated);
    assert!(r.period_integrations >= 3, "{}", r.period_integrations);
    let mut map = periodic::map::PeriodMap::new(&s, r.shooting_cycle + 1);
    let out = map
        .apply(&r.orbit_lambda, r.shooting_cycle, &|| false)
        .unwrap();
    let worst = zip_eq(&out.lambda, &r.orbit_lambda)
        .map(|(a, b)| (a - b).abs())
        // f64::max drops NaN: a NaN difference must fail the test below, not vanish
        .fold(
            0.0,
            |m: f64, d| if d.is_nan() { f64::INFINITY } else { m.max(d) },
        );
    assert!(worst.is_finite() && worst <= r.tol, "{worst}");
    // the step over it: the back end's advance (the length returns)
    assert!(
        (out.back_advance_m - r.step_m).abs() <= 1e-6 * r.step_m,
        "{} vs {}",
        out.back_advance_m,
        r.step_m
    );
}

#[test]
fn friction_locked_orbit_is_never_a_silent_answer() {
    // s/w = 0.3 (friction-locked in the paper's regime): the solver converges and reports
    // its multipliers, or says the orbit creeps (a multiplier at 1), or says it fell back
    let s = scenario(&[
        "friction.s_over_w=0.3",
        "numerics.elements=25",
        "numerics.rtol=1e-9",
    ]);
    let r = periodic::solve(&s, &PeriodicOptions::default(), &|| false).unwrap();
    eprintln!(
        "s/w = 0.3: {:?}, {}, step {:e} m, {} integrations, multipliers {:?}",
        r.reading, r.reading_detail, r.step_m, r.period_integrations, r.multipliers
    );
    assert!(r.step_m.is_finite());
    match r.reading {
        Reading::Isolated => {
            assert!(r.converged && r.cycle_residual <= 10.0 * r.tol);
            assert!(!r.multipliers.is_empty());
            assert!(
                r.multipliers
                    .iter()
                    .all(|m| (m.modulus - 1.0).abs() >= 2e-2)
            );
        }
        Reading::Creeping | Reading::NeutralFamily => {
            assert!(r.converged);
            assert!(r.multipliers.iter().any(|m| (m.modulus - 1.0).abs() < 2e-2));
        }
        Reading::Unresolved => {
            assert!(!r.converged);
            assert!(r.fallback_reason.is_some());
            assert!(r.fallback_settle.is_some());
        }
    }
}

#[test]
fn settle_criterion_stops_the_run_and_reports_the_settled_step() {
    // the default schedule at N = 25, rtol 1e-8: settles within 12 cycles to 1e-4; the run
    // stops at the settle cycle, whose step is the settled step
    let s = scenario(&[
        "numerics.elements=25",
        "numerics.rtol=1e-8",
        "schedule.cycles=12",
        "schedule.settle_rtol=1e-4",
    ]);
    let r = run(&s);
    let k = r.settle.settled_cycle.expect("settles");
    assert_eq!(r.cycles.len(), k, "stops at the settle cycle");
    assert!((3..12).contains(&k), "{k}");
    let last = r.cycles.last().unwrap().step_m;
    assert_eq!(r.settled_step_m, Some(last));
    // the evidence: the last two changes below the tolerance, an earlier one not
    let n = r.settle.step_changes.len();
    assert!(r.settle.step_changes[n - 1] < 1e-4 && r.settle.step_changes[n - 2] < 1e-4);
    assert!(
        r.settle.step_changes[0] >= 1e-4,
        "{:?}",
        r.settle.step_changes
    );
    // beside the least-squares steady step, which still holds the transient of cycle 2
    let lsq = r.mean_step_steady_m.unwrap();
    assert!(lsq.is_finite() && lsq < last, "{lsq} vs {last}");
}

#[test]
fn a_run_that_cannot_settle_says_so() {
    // two cycles cannot show two consecutive small changes
    let s = scenario(&[
        "numerics.elements=25",
        "schedule.cycles=2",
        "schedule.settle_rtol=1e-4",
    ]);
    let r = run(&s);
    assert_eq!(r.cycles.len(), 2);
    assert_eq!(r.settle.settled_cycle, None);
    assert_eq!(r.settled_step_m, None);
    let text = gelcrawl::report::settle_line(&r);
    assert!(text.contains("NOT settled"), "{text}");
}

#[test]
fn anderson_is_never_costlier_than_brute_force_and_agrees_with_it() {
    // N = 25, rtol 1e-10 on both sides, the default schedule and 40 s / 120 s: brute force
    // runs until its step and length change by < 1e-6 twice in a row; Anderson (the default
    // method) stops on the same criterion applied to its iterates. It must converge without
    // Newton, use no more period integrations than brute force needs cycles (each of its
    // integrations is one ordinary cycle or a better-placed one, docs/periodic.md), and its
    // step must agree with brute force's settled step within 1e-5 relative (the bound;
    // both are ~1e-6 from the orbit).
    let numerics = [
        "numerics.elements=25",
        "numerics.rtol=1e-10",
        "numerics.atol=1e-12",
    ];
    for (name, base) in [("default", &[][..]), ("40 s / 120 s", &FAST_40[..])] {
        let s = with(base, &numerics);
        let p = periodic::solve(&s, &PeriodicOptions::default(), &|| false).unwrap();
        let b = brute_force(base, &numerics, 1e-6, 200);
        let k = b.settle.settled_cycle.expect("the brute-force run settles");
        let step = b.settled_step_m.unwrap();
        let rel = (p.step_m - step).abs() / step;
        eprintln!(
            "{name}: {} ({} integrations, residual {:.1e}) vs brute force {k} cycles, rel. \
             difference {rel:.1e}",
            p.method, p.period_integrations, p.cycle_residual
        );
        assert!(
            p.converged && p.method == "anderson",
            "{name}: {}",
            p.method
        );
        assert!(
            p.period_integrations <= k,
            "{name}: {} > {k}",
            p.period_integrations
        );
        assert!(rel.is_finite() && rel < 1e-5, "{name}: {rel}");
        // the dominant multiplier from the iterates' difference pairs is a contraction
        let m = p.multipliers.first().expect("multipliers from the pairs");
        assert!(m.modulus.is_finite() && m.modulus < 1.0, "{m:?}");
    }
}

#[test]
fn anderson_hands_over_to_newton_krylov_when_it_runs_out() {
    // an Anderson budget of 3 integrations cannot reach the tolerance on 20 s / 60 s (its
    // dominant multiplier is 0.57): Newton-Krylov continues from the best iterate, converges,
    // and the result says so
    let s = with(&FAST_20, &["numerics.elements=25", "numerics.rtol=1e-9"]);
    let opts = PeriodicOptions {
        anderson_integrations: 3,
        ..PeriodicOptions::default()
    };
    let r = periodic::solve(&s, &opts, &|| false).unwrap();
    assert_eq!(r.method, "anderson+newton-krylov");
    assert!(
        r.converged && r.cycle_residual <= 10.0 * r.tol,
        "{}",
        r.cycle_residual
    );
    assert!(
        r.reading_detail.contains("Newton-Krylov continued"),
        "{}",
        r.reading_detail
    );
    assert!(r.jacobian_vector_products > 0);
    // the same orbit as Anderson's own, to the tolerance's accuracy
    let full = periodic::solve(&s, &PeriodicOptions::default(), &|| false).unwrap();
    let rel = (r.step_m - full.step_m).abs() / full.step_m;
    assert!(rel.is_finite() && rel < 1e-5, "{rel}");
}

/// The brute-force reference: run until the cycle-to-cycle change is below `rtol` for two
/// consecutive cycles (at most `cycles`).
fn brute_force(base: &[&str], numerics: &[&str], rtol: f64, cycles: u32) -> RunResult {
    let settle = format!("schedule.settle_rtol={rtol}");
    let cyc = format!("schedule.cycles={cycles}");
    let extra: Vec<&str> = numerics
        .iter()
        .copied()
        .chain([
            settle.as_str(),
            cyc.as_str(),
            "numerics.max_steps=100000000",
        ])
        .collect();
    run(&with(base, &extra))
}

fn compare(name: &str, base: &[&str]) -> (f64, usize, usize) {
    let numerics = ["numerics.rtol=1e-11", "numerics.atol=1e-13"];
    let s = with(base, &numerics);
    let p = periodic::solve(&s, &PeriodicOptions::default(), &|| false).unwrap();
    let b = brute_force(base, &numerics, 1e-6, 2000);
    let k = b.settle.settled_cycle.expect("the brute-force run settles");
    let step = b.settled_step_m.unwrap();
    let rel = (p.step_m - step).abs() / step;
    eprintln!(
        "{name}: periodic {:.10e} m ({} period integrations, {:?}, multipliers {:?}); brute force \
         {step:.10e} m settled at cycle {k}; relative difference {rel:.2e}",
        p.step_m,
        p.period_integrations,
        p.reading,
        p.multipliers
            .iter()
            .take(3)
            .map(|m| m.modulus)
            .collect::<Vec<_>>()
    );
    (rel, p.period_integrations, k)
}

#[test]
#[ignore = "long brute-force reference runs (minutes)"]
fn periodic_step_agrees_with_long_runs_on_fast_schedules() {
    // rtol 1e-11, atol 1e-13 on both sides: at 1e-9 the brute force's step wanders by ~1e-5
    // relative from cycle to cycle (its x_0 error grows with the distance travelled,
    // docs/periodic.md), so it never settles to 1e-6. The cost ratio is printed, not asserted:
    // docs/periodic.md reports it (the 1/5 target is not met, and why).
    for (name, base) in [
        ("40 s / 120 s", &FAST_40[..]),
        ("20 s / 60 s", &FAST_20[..]),
        ("default", &[][..]),
    ] {
        let (rel, integrations, cycles) = compare(name, base);
        assert!(rel < 1e-5, "{name}: {rel}");
        eprintln!(
            "{name}: {integrations} period integrations vs {cycles} cycles ({:.2} of them)",
            integrations as f64 / cycles as f64
        );
    }
}

#[test]
#[ignore = "the 64-point bench grid against 40-cycle runs (a minute)"]
fn settled_bench_grid_agrees_with_long_runs() {
    // benches/sweep.rs's grid under schedule.settle_rtol = 1e-3 (at most 8 cycles) against the
    // same points run 40 cycles, at the bench's numerics (rtol 1e-6): the long run's step is
    // the mean of its last 10 cycles. A point whose criterion held has changed by < 1e-3 for
    // two cycles; with a multiplier up to 0.8 the rest of its transient is < 4e-3, so it must
    // be within 5e-3 relative (or 1e-7 m). Points that did not settle are only counted: their
    // steps are still decaying at cycle 8 (docs/periodic.md).
    let (mut settled, mut worst, mut unsettled, mut cycles_run) = (0, 0.0f64, 0, 0);
    for i in 0..8 {
        for j in 0..8 {
            let sw = format!("friction.s_over_w={}", 0.15 + 0.05 * i as f64);
            let c = format!("geometry.confinement={}", 0.25 + 0.75 * j as f64 / 7.0);
            let short = run(&scenario(&[&sw, &c, "schedule.settle_rtol=1e-3"]));
            cycles_run += short.cycles.len();
            let Some(got) = short.settled_step_m else {
                unsettled += 1;
                continue;
            };
            let long = run(&scenario(&[&sw, &c, "schedule.cycles=40"]));
            let tail: Vec<f64> = long.cycles[30..].iter().map(|c| c.step_m).collect();
            let reference = tail.iter().sum::<f64>() / tail.len() as f64;
            let abs = (got - reference).abs();
            let rel = abs / reference.abs().max(f64::MIN_POSITIVE);
            eprintln!("{sw} {c}: settled {got:e} vs long-run {reference:e} ({rel:.1e})");
            assert!(
                rel.is_finite() && (rel < 5e-3 || abs < 1e-7),
                "{sw} {c}: {rel}"
            );
            settled += 1;
            worst = worst.max(rel);
        }
    }
    eprintln!(
        "64 points: {settled} settled (largest deviation {worst:.1e} relative), {unsettled} not \
         within 8 cycles; {cycles_run} cycles run (512 without the criterion)"
    );
}

#[test]
fn run_periodic_prints_the_orbit_and_its_json() {
    // the CLI entry: `gelcrawl run --periodic`, text and JSON (SI)
    let bin = env!("CARGO_BIN_EXE_gelcrawl");
    let args = [
        "run",
        "--periodic",
        "-q",
        "--set",
        "numerics.elements=20",
        "--set",
        "numerics.rtol=1e-8",
    ];
    let out = std::process::Command::new(bin).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    for part in [
        "orbit step",
        "Floquet multipliers",
        "period integrations",
        "reading",
    ] {
        assert!(text.contains(part), "{part}: {text}");
    }
    let out = std::process::Command::new(bin)
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["converged"], true, "{v}");
    let step = v["step_m"].as_f64().unwrap();
    // the default crawler's orbit step, ~3.2 mm (N = 20 shifts it by a few percent)
    assert!(step > 2.5e-3 && step < 4e-3, "{step}");
    assert!(v["period_integrations"].as_u64().unwrap() >= 3);
    // a recording makes no sense for an orbit: refused with exit 2
    let out = std::process::Command::new(bin)
        .args(["run", "--periodic", "-o", "x.mcap"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
#[ignore = "the candidates of docs/periodic.md's cost table against brute force (minutes)"]
fn periodic_cost_candidates() {
    use gelcrawl::periodic::Method;
    let numerics = ["numerics.rtol=1e-11", "numerics.atol=1e-13"];
    for (name, base) in [
        ("40 s / 120 s", &FAST_40[..]),
        ("20 s / 60 s", &FAST_20[..]),
        ("default", &[][..]),
    ] {
        let b = brute_force(base, &numerics, 1e-6, 2000);
        let k = b.settle.settled_cycle.expect("the brute-force run settles");
        let reference = b.settled_step_m.unwrap();
        eprintln!("{name}: brute force {reference:.10e} m settled at cycle {k}");
        let s = with(base, &numerics);
        let mut candidates: Vec<(String, PeriodicOptions)> = vec![(
            "newton-krylov".into(),
            PeriodicOptions {
                method: Method::NewtonKrylov,
                ..PeriodicOptions::default()
            },
        )];
        for (window, step_rtol, hits) in [
            (5, None, 2),
            (10, None, 2),
            (25, None, 2),
            (10, Some(1e-6), 1),
            (10, Some(1e-6), 2),
            (10, Some(1e-7), 2),
            (10, Some(1e-5), 2),
        ] {
            candidates.push((
                format!("anderson m={window} step {step_rtol:?} x{hits}"),
                PeriodicOptions {
                    method: Method::Anderson,
                    window,
                    step_rtol,
                    settle_hits: hits,
                    ..PeriodicOptions::default()
                },
            ));
        }
        for (label, opts) in candidates {
            let p = periodic::solve(&s, &opts, &|| false).unwrap();
            let rel = (p.step_m - reference).abs() / reference;
            eprintln!(
                "  {label:>34}: {} integrations ({:.2} of brute force), residual {:.2e}, \
                 rel. error {rel:.2e}, {}, multipliers {:?}",
                p.period_integrations,
                p.period_integrations as f64 / k as f64,
                p.cycle_residual,
                p.method,
                p.multipliers
                    .iter()
                    .take(4)
                    .map(|m| (m.modulus, m.ritz_residual))
                    .collect::<Vec<_>>()
            );
            assert!(rel.is_finite());
        }
    }
}

#[test]
#[ignore = "dense N = 100 monodromy matrices at rtol 1e-11 and the best any Krylov method can do (a minute)"]
fn krylov_lower_bound_from_the_dense_monodromy() {
    // For the linearised map e -> M e about the orbit u*, every method that combines period
    // images (Anderson, MPE/RRE, Newton-Krylov's GMRES) has after m period integrations an
    // error p(M) e0 with p of degree m, p(1) = 1, e0 = u_ref - u* the reference state's
    // error; brute force has M^m e0. The smallest such error is GMRES's on (I - M) x = e0
    // (residual e0 - (I - M) x = p(M) e0), so its residual history is the lower bound.
    use gelcrawl::periodic::krylov::gmres;
    use gelcrawl::periodic::map::PeriodMap;
    let numerics = ["numerics.rtol=1e-11", "numerics.atol=1e-13"];
    for (name, base, brute) in [
        ("40 s / 120 s", &FAST_40[..], 13usize),
        ("20 s / 60 s", &FAST_20[..], 22),
        ("default", &[][..], 6),
    ] {
        let s = with(base, &numerics);
        let r = periodic::solve(&s, &PeriodicOptions::default(), &|| false).unwrap();
        assert!(r.converged);
        let n = r.orbit_lambda.len();
        let dx = gelcrawl::physics::Physics::new(&s).geom().reference_length / n as f64;
        let mut map = PeriodMap::new(&s, r.shooting_cycle + 1);
        let stop = || false;
        let f0 = map.apply(&r.orbit_lambda, r.shooting_cycle, &stop).unwrap();
        let step_of = |u: &[f64], out: &periodic::map::PeriodOutcome| {
            out.back_advance_m + 0.5 * dx * (out.lambda.iter().sum::<f64>() - u.iter().sum::<f64>())
        };
        let step0 = step_of(&r.orbit_lambda, &f0);
        let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut g = vec![0.0; n]; // gradient of the step
        let mut u = r.orbit_lambda.clone();
        for j in 0..n {
            u[j] += r.fd_delta;
            let f = map.apply(&u, r.shooting_cycle, &stop).unwrap();
            g[j] = (step_of(&u, &f) - step0) / r.fd_delta;
            u[j] = r.orbit_lambda[j];
            for i in 0..n {
                m[(i, j)] = (f.lambda[i] - f0.lambda[i]) / r.fd_delta;
            }
        }
        let mut eig: Vec<f64> = m.complex_eigenvalues().iter().map(|z| z.norm()).collect();
        eig.sort_by(|a, b| b.total_cmp(a));
        let above = |x: f64| eig.iter().filter(|&&e| e > x).count();
        eprintln!(
            "{name}: |mu| largest {:?}; {} above 0.1, {} above 0.01, {} above 1e-3",
            eig.iter()
                .take(10)
                .map(|x| (x * 1e4).round() / 1e4)
                .collect::<Vec<_>>(),
            above(0.1),
            above(0.01),
            above(1e-3)
        );
        let e0: Vec<f64> = r.orbit_lambda.iter().map(|x| 1.0 - x).collect();
        let step_err = |e: &[f64]| zip_eq(&g, e).map(|(a, b)| a * b).sum::<f64>().abs() / step0;
        // brute force: M^k e0
        let mut e = nalgebra::DVector::from_column_slice(&e0);
        let mut picard = vec![];
        for _ in 0..=brute {
            picard.push((e.norm(), step_err(e.as_slice())));
            e = &m * e;
        }
        let a = nalgebra::DMatrix::<f64>::identity(n, n) - &m;
        let mut krylov = vec![(picard[0].0, picard[0].1)];
        for dim in 1..=brute {
            let mut apply = |v: &[f64], out: &mut Vec<f64>| -> Result<(), ()> {
                let y = &a * nalgebra::DVector::from_column_slice(v);
                out.clear();
                out.extend(y.iter());
                Ok(())
            };
            let k = gmres(&e0, 1e-300, dim, 1e-14, &mut apply).unwrap();
            let x = nalgebra::DVector::from_vec(k.solution);
            let res = nalgebra::DVector::from_column_slice(&e0) - &a * x;
            krylov.push((res.norm(), step_err(res.as_slice())));
        }
        let target = picard[brute].0;
        let m_same = krylov.iter().position(|k| k.0 <= target);
        let m_step = krylov.iter().position(|k| k.1 <= 1e-5);
        let p_step = picard.iter().position(|k| k.1 <= 1e-5);
        eprintln!(
            "{name}: ||e_m||_2 brute force {:?}",
            picard
                .iter()
                .map(|p| format!("{:.1e}", p.0))
                .collect::<Vec<_>>()
        );
        eprintln!(
            "{name}: ||e_m||_2 best Krylov {:?}",
            krylov
                .iter()
                .map(|p| format!("{:.1e}", p.0))
                .collect::<Vec<_>>()
        );
        eprintln!(
            "{name}: brute force's error at its settle cycle {brute} ({target:.1e}) is reached \
             by the best Krylov polynomial at m = {m_same:?}; a linearised step error <= 1e-5 \
             at m = {m_step:?} (brute force: m = {p_step:?}); 1/5 of {brute} is {:.1}",
            brute as f64 / 5.0
        );
        assert!(eig.iter().all(|x| x.is_finite()));
    }
}
