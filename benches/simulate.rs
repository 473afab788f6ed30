//! Criterion benchmarks: one cycle of the default scenario at several N, the full 8-cycle
//! default run, and one right-hand-side / Jacobian evaluation and the velocity (algebraic) solve
//! alone, from rest and warm-started; the exact and the regularised stick law side by side.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use diffsol::{
    NalgebraContext, NalgebraVec, NonLinearOp, NonLinearOpJacobian, OdeEquations, Vector,
};
use gelcrawl::linsolve::ReducedJacobian;
use gelcrawl::model::Crawler;
use gelcrawl::model::equations::CrawlerEquations;
use gelcrawl::scenario::{DEFAULT_SCENARIO_TOML, Scenario, load_scenario};
use gelcrawl::simulate::{StepEvent, run};
use std::hint::black_box;

fn scenario(n: usize, cycles: u32) -> Scenario {
    let o = vec![
        format!("numerics.elements={n}"),
        format!("schedule.cycles={cycles}"),
    ];
    load_scenario(DEFAULT_SCENARIO_TOML, "bench", &o).unwrap()
}

fn simulate(s: &Scenario) -> f64 {
    let mut obs = |_: &StepEvent| -> gelcrawl::Result<()> { Ok(()) };
    run(s, &mut obs, &|| false).unwrap().mean_step_m.unwrap()
}

fn one_cycle(c: &mut Criterion) {
    let mut g = c.benchmark_group("one_cycle");
    g.sample_size(10);
    for n in [25, 50, 100, 200, 400] {
        let s = scenario(n, 1);
        g.bench_with_input(BenchmarkId::from_parameter(n), &s, |b, s| {
            b.iter(|| simulate(black_box(s)))
        });
    }
    g.finish();
}

/// The two stick laws of docs/friction.md side by side, the whole 8-cycle run of the default
/// scenario and of the locked case (s/w = 0.3), at N = 100 and 1600.
fn stick_law(c: &mut Criterion) {
    let mut g = c.benchmark_group("stick_law");
    g.sample_size(10);
    for n in [100, 1600] {
        for (case, sw) in [("default", "0.5"), ("locked", "0.3")] {
            for law in ["regularised", "exact"] {
                let o = vec![
                    format!("numerics.elements={n}"),
                    // the whole 8-cycle run: the stick/slip switching that costs the exact law
                    // most (and its hardest velocity solves, cycle 7) is past the first cycle
                    "schedule.cycles=8".to_string(),
                    format!("friction.s_over_w={sw}"),
                    format!("friction.stick={law}"),
                ];
                let s = load_scenario(DEFAULT_SCENARIO_TOML, "bench", &o).unwrap();
                g.bench_with_input(BenchmarkId::new(format!("{case}_{law}"), n), &s, |b, s| {
                    b.iter(|| simulate(black_box(s)))
                });
            }
        }
    }
    g.finish();
}

fn full_default(c: &mut Criterion) {
    let mut g = c.benchmark_group("default_8_cycles");
    g.sample_size(10);
    for n in [25, 50, 100, 200, 400, 800, 1600] {
        let s = scenario(n, 8);
        g.bench_with_input(BenchmarkId::from_parameter(n), &s, |b, s| {
            b.iter(|| simulate(black_box(s)))
        });
    }
    g.finish();
}

/// The library's own time for what the Python package's `run` does (docs/python.md,
/// "Overhead"): the default run (N = 100, 8 cycles) without samples, and with a sample every
/// output.sample_interval collected into a `gelcrawl::trajectory::Trajectory` with its profiles
/// (what the extension collects before handing numpy arrays to Python);
/// python/bench/overhead.py times the same two from Python.
fn python_overhead(c: &mut Criterion) {
    use gelcrawl::trajectory::{Sampled, Trajectory};
    let mut g = c.benchmark_group("python_overhead");
    g.sample_size(10);
    let s = scenario(100, 8);
    g.bench_function("default_unsampled", |b| b.iter(|| simulate(black_box(&s))));
    g.bench_function("default_sampled", |b| {
        b.iter(|| {
            let mut no_steps = |_: &StepEvent| -> gelcrawl::Result<()> { Ok(()) };
            let mut obs = Sampled {
                interval: s.output.sample_interval,
                sink: Trajectory::new(true),
                steps: &mut no_steps,
            };
            let r = run(black_box(&s), &mut obs, &|| false).unwrap();
            (r.mean_step_m, obs.sink.len())
        })
    });
    g.finish();
}

fn evaluations(c: &mut Criterion) {
    let mut g = c.benchmark_group("evaluation");
    for n in [100, 1600] {
        let eq = CrawlerEquations::new(Crawler::new(&scenario(n, 1)));
        let y = eq.crawler.perturbed_state(1.1, 0.05);
        let x = NalgebraVec::from_vec(y.clone(), NalgebraContext::default());
        let mut out = NalgebraVec::zeros(n + 1, NalgebraContext::default());
        let mut jac = ReducedJacobian::identity(n + 1, 0.0, NalgebraContext::default());
        eq.rhs().call_inplace(&x, 60.0, &mut out); // warm start
        g.bench_function(BenchmarkId::new("rhs_warm", n), |b| {
            b.iter(|| eq.rhs().call_inplace(black_box(&x), 60.0, &mut out))
        });
        g.bench_function(BenchmarkId::new("jacobian", n), |b| {
            b.iter(|| eq.rhs().jacobian_inplace(black_box(&x), 60.0, &mut jac))
        });
        let crawler = &eq.crawler;
        let f = crawler.forcing(60.0);
        let mut ws = gelcrawl::model::Workspace::new(n);
        let mut v = vec![0.0; n + 1];
        g.bench_function(BenchmarkId::new("velocity_cold_start", n), |b| {
            b.iter(|| {
                v.iter_mut().for_each(|x| *x = 0.0);
                crawler
                    .solve_velocity(black_box(&y[..n]), &f, &mut v, &mut ws)
                    .unwrap()
            })
        });
        // the algebraic solve alone as the time stepper sees it: warm-started from the solution
        // at a neighbouring state and time (a step of ~0.1 % in lambda, 0.5 s later)
        v.iter_mut().for_each(|x| *x = 0.0);
        crawler
            .solve_velocity(&y[..n], &f, &mut v, &mut ws)
            .unwrap();
        let v_prev = v.clone();
        let y_next = crawler.perturbed_state(1.101, 0.0505);
        let f_next = crawler.forcing(60.5);
        g.bench_function(BenchmarkId::new("velocity_warm_start", n), |b| {
            b.iter(|| {
                v.copy_from_slice(&v_prev);
                crawler
                    .solve_velocity(black_box(&y_next[..n]), &f_next, &mut v, &mut ws)
                    .unwrap()
            })
        });
    }
    g.finish();
}

// No HTML plots: gelcrawl's own plotters build registers its fonts with ab_glyph (embedded
// DejaVu), and cargo's feature unification hands criterion that same build, in which criterion's
// plots find no font and panic. The measurements and their console report are unaffected.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = one_cycle, full_default, evaluations, stick_law, python_overhead
}
criterion_main!(benches);
