//! The exact (set-valued) Coulomb stick law of docs/friction.md: analytic stick and slip of a
//! single element and of a uniform chain, the optimality conditions at every accepted step of a
//! locked run, the symmetric ratchet, against the regularised law where they differ.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

mod common;
use common::zip_eq;

use gelcrawl::model::coulomb::NodeState;
use gelcrawl::model::{Crawler, Workspace};
use gelcrawl::scenario::{DEFAULT_SCENARIO_TOML, Scenario, load_scenario};
use gelcrawl::simulate::{RunResult, StepEvent, run};

fn scenario(overrides: &[&str]) -> Scenario {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    load_scenario(DEFAULT_SCENARIO_TOML, "test", &o).expect("valid test scenario")
}

/// Velocities of a uniform chain (lambda = 1, the reference state) at t = 60 s (cold: the
/// gel wants to swell, so the end nodes are loaded by the element forces, the interior nodes
/// not at all), with the workspace holding the coefficients.
fn uniform_chain(elements: usize, overrides: &[&str]) -> (Crawler, Vec<f64>, Workspace) {
    // scenario files ask for N >= 4; the model itself takes any N >= 1
    let mut s = scenario(overrides);
    s.numerics.elements = elements;
    let crawler = Crawler::new(&s);
    let n = crawler.n();
    let lambda = vec![1.0; n];
    let mut ws = Workspace::new(n);
    let mut v = vec![0.0; n + 1];
    let f = crawler.forcing(60.0);
    crawler
        .solve_velocity(&lambda, &f, &mut v, &mut ws)
        .expect("velocity solve");
    assert!(v.iter().all(|x| x.is_finite()));
    (crawler, v, ws)
}

/// Below capacity (one element, symmetric ratchet, mu ~ 0.9: the end loads A |s_eq| are ~ 1/4 of
/// the end nodes' capacities) the exact law keeps both nodes exactly at rest; the regularised
/// law creeps at a fraction of v_eps. (A longer uniform chain puts the same end load on an end
/// node of 1/N the wall area, so it is above capacity beyond a few elements.)
#[test]
fn below_capacity_the_exact_law_stays_at_rest_while_the_regularised_law_creeps() {
    let n = 1;
    let (crawler, v, ws) = uniform_chain(n, &["friction.s_over_w=0", "friction.stick=exact"]);
    let c = &ws.coef;
    let last = crawler.n();
    // the precondition that makes the test meaningful: the end loads below capacity
    let load = c.force0[0].abs();
    assert!(load > 0.0, "the chain must be loaded");
    for i in [0, last] {
        let cap = c.capacity_plus[i].min(c.capacity_minus[i]);
        assert!(
            load < 0.5 * cap,
            "{n}: load {load} vs capacity {cap} at node {i}"
        );
    }
    assert!(v.iter().all(|&x| x == 0.0), "{n}: exact law moved: {v:?}");

    let (crawler, v, _) = uniform_chain(n, &["friction.s_over_w=0", "friction.stick=regularised"]);
    let vmax = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let v_eps = crawler.wall().v_eps();
    assert!(
        vmax > 0.0 && vmax < v_eps,
        "{n}: regularised creep {vmax:e} should be in (0, v_eps = {v_eps:e})"
    );
}

/// Above capacity (mu = 0.001) a single element slides at the speed the force balance gives:
/// node 0 and node 1 each carry the sliding friction of their direction,
///   F - d0 v0 = wall force on node 0,  -F - d1 v1 = wall force on node 1,
///   F = f0 + visc (v1 - v0),  wall force = +cap+ (v > 0) or -cap- (v < 0),
/// a 2x2 linear system for each sign pattern, exactly one of which is self-consistent.
#[test]
fn above_capacity_a_single_element_slides_at_the_force_balance_speed() {
    let (_, v, ws) = uniform_chain(
        1,
        &[
            "friction.s_over_w=0",
            "friction.mu_inf=0.001",
            "friction.mu_bar=0.001",
            "friction.stick=exact",
        ],
    );
    let c = &ws.coef;
    let (f0, visc, d0, d1) = (c.force0[0], c.visc[0], c.node_drag[0], c.node_drag[1]);
    let cap = |i: usize, s: f64| {
        if s > 0.0 {
            c.capacity_plus[i]
        } else {
            -c.capacity_minus[i]
        }
    };
    let mut found = None;
    for s0 in [-1.0, 1.0] {
        for s1 in [-1.0, 1.0] {
            // -(visc + d0) v0 + visc v1 = w0 - f0;  visc v0 - (visc + d1) v1 = w1 + f0
            let (a11, a12, a21, a22) = (-(visc + d0), visc, visc, -(visc + d1));
            let (r1, r2) = (cap(0, s0) - f0, cap(1, s1) + f0);
            let det = a11 * a22 - a12 * a21;
            let v0 = (r1 * a22 - a12 * r2) / det;
            let v1 = (a11 * r2 - a21 * r1) / det;
            if v0 * s0 > 0.0 && v1 * s1 > 0.0 {
                assert!(found.is_none(), "two consistent sign patterns");
                found = Some((v0, v1));
            }
        }
    }
    let (v0, v1) = found.expect("one consistent sign pattern");
    for (got, want) in [(v[0], v0), (v[1], v1)] {
        assert!(
            (got - want).abs() <= 1e-9 * want.abs(),
            "sliding speed {got:e}, force balance {want:e}"
        );
    }
}

fn run_checked(s: &Scenario, mut each: impl FnMut(&StepEvent)) -> RunResult {
    let mut obs = |e: &StepEvent| -> gelcrawl::Result<()> {
        each(e);
        Ok(())
    };
    run(s, &mut obs, &|| false).expect("run succeeds")
}

/// At every accepted step of a locked run (c = 0.67, s/w = 0.3) the exact law's velocities
/// satisfy the optimality conditions: sliding nodes balance with their sliding friction,
/// nodes at rest need a wall force within [-cap-, cap+]. The residual (relative to the largest
/// element force or capacity) involves no v_eps; 1e-9 leaves room for the round-off of a
/// tridiagonal solve at N = 60. The run must also lock with a stuck core exactly at rest.
#[test]
fn optimality_conditions_hold_at_every_accepted_step_of_a_locked_run() {
    let s = scenario(&[
        "friction.s_over_w=0.3",
        "friction.stick=exact",
        "schedule.cycles=3",
        "numerics.elements=60",
    ]);
    let n = s.numerics.elements;
    let (mut active, mut scratch, mut wall) = (
        vec![NodeState::Stuck; n + 1],
        vec![0.0; n + 1],
        vec![0.0; n + 1],
    );
    let (mut worst, mut steps, mut at_rest) = (0.0f64, 0usize, 0usize);
    let r = run_checked(&s, |e| {
        let res = Crawler::coulomb_residual(
            e.coefficients,
            e.snapshot.v,
            &mut active,
            &mut scratch,
            &mut wall,
        );
        assert!(res.is_finite());
        worst = worst.max(res);
        steps += 1;
        at_rest = at_rest.max(e.snapshot.v.iter().filter(|&&x| x == 0.0).count());
    });
    assert!(steps > 100, "{steps} accepted steps");
    assert!(worst < 1e-9, "optimality residual {worst:e}");
    assert!(at_rest > n / 4, "largest stuck set {at_rest} nodes");
    assert!(r.locked, "s/w = 0.3 at c = 0.67 locks");
    assert_eq!(r.stick, gelcrawl::physics::Stick::Exact);
    assert_eq!(r.stick.to_string(), "exact");
}

/// Symmetric ratchet (s/w = 0, mu+ = mu-): the exact law gives no net motion and a mirror
/// symmetric swelling (equal end strains, the anchor point at the centre). Tolerances: the
/// step 1e-6 of L0 per cycle, the strains 1e-6 (the time stepper's rtol is 1e-6).
#[test]
fn symmetric_ratchet_has_zero_step_and_mirror_symmetry() {
    let s = scenario(&[
        "friction.s_over_w=0",
        "friction.stick=exact",
        "schedule.cycles=3",
        "numerics.elements=40",
    ]);
    let r = run_checked(&s, |_| {});
    let l0 = r.derived.reference_length_m;
    for c in &r.cycles {
        assert!(
            c.step_m.abs() < 1e-6 * l0,
            "cycle {}: step {:e}",
            c.index,
            c.step_m
        );
        assert!(
            (c.eps_back_swell - c.eps_front_swell).abs() < 1e-6,
            "cycle {}: end strains {} vs {}",
            c.index,
            c.eps_back_swell,
            c.eps_front_swell
        );
        if let Some(a) = c.alpha_swell {
            assert!(a.abs() < 1e-3, "cycle {}: alpha {a}", c.index);
        }
    }
}

/// The default scenario (c = 0.67, s/w = 0.5, N = 100) with the exact law: the run whose
/// velocity solve at t = 48.04 min used to fail (an active-set cycle at a near tie, docs/friction.md)
/// completes, every accepted step satisfies the optimality conditions to round-off, and the
/// steady step agrees with the regularised law's within 0.3 % (the target: the
/// regularised creep at v_eps = 1e-8 m/s changes the default's step by ~0.1 %).
#[test]
fn default_scenario_runs_with_the_exact_law_and_matches_the_regularised_step() {
    let exact = run_checked(&scenario(&["friction.stick=exact"]), |_| {});
    let regularised = run_checked(&scenario(&["friction.stick=regularised"]), |_| {});
    let r = exact.solver.max_force_residual;
    assert!(r.is_finite() && r < 1e-12, "optimality residual {r:e}");
    let (a, b) = (
        exact.mean_step_steady_m.expect("steady step"),
        regularised.mean_step_steady_m.expect("steady step"),
    );
    assert!(a.is_finite() && b.is_finite() && b > 0.0);
    assert!(
        (a / b - 1.0).abs() < 3e-3,
        "exact {a:e} vs regularised {b:e}"
    );
}

/// The globalised solve from a cold start (v = 0) on perturbed non-uniform chains, hot and cold,
/// at N = 400, with friction coefficients from nearly frictionless to locked: it always ends
/// at the exact law's solution, certified by an optimality residual at round-off (1e-12
/// relative: a tridiagonal solve of N = 400 loses a few hundred ulps at most).
#[test]
fn the_globalised_solve_converges_from_a_cold_start() {
    for mu in ["0.02", "0.3", "0.89"] {
        let mut s = scenario(&[
            "friction.stick=exact",
            &format!("friction.mu_inf={mu}"),
            &format!("friction.mu_bar={}", if mu == "0.89" { "1" } else { mu }),
            "friction.s_over_w=0",
        ]);
        s.numerics.elements = 400;
        let crawler = Crawler::new(&s);
        let n = crawler.n();
        let mut ws = Workspace::new(n);
        let (mut active, mut scratch, mut wall) = (
            vec![NodeState::Stuck; n + 1],
            vec![0.0; n + 1],
            vec![0.0; n + 1],
        );
        for t in [60.0, 150.0, 400.0, 900.0] {
            for (base, amp) in [(1.05, 0.02), (0.9, 0.05), (1.3, 0.1)] {
                let y = crawler.perturbed_state(base, amp);
                let f = crawler.forcing(t);
                let mut v = vec![0.0; n + 1];
                crawler
                    .solve_velocity(&y[..n], &f, &mut v, &mut ws)
                    .unwrap_or_else(|e| panic!("mu {mu}, t {t}, base {base}: {e}"));
                let res =
                    Crawler::coulomb_residual(&ws.coef, &v, &mut active, &mut scratch, &mut wall);
                assert!(
                    res.is_finite() && res < 1e-12,
                    "mu {mu}, t {t}, base {base}: residual {res:e}"
                );
            }
        }
    }
}

/// The regularised law's stuck test follows the motion, not v_eps alone: with v_eps = 1e-5 m/s
/// (4e-2 of L0 eps_S / tau_swell, warned about) the default crawler steps ~0.5 cm per cycle,
/// and its creeping core, faster than 1e-3 of that characteristic speed, must not be reported
/// as a stuck core (the absolute 10 v_eps said FRICTION-LOCKED here).
#[test]
fn a_large_regularisation_does_not_make_a_crawling_run_locked() {
    let r = run_checked(
        &scenario(&["friction.stick=regularised", "friction.v_eps=1e-5 m/s"]),
        |_| {},
    );
    let step = r.mean_step_steady_m.expect("steady step");
    assert!(step > 1e-3, "the crawler moves: {step:e} m per cycle");
    assert!(!r.locked, "stuck fraction {}", r.locking.stuck_fraction);
    assert!(
        r.derived
            .warnings
            .iter()
            .any(|w| w.contains("friction.v_eps"))
    );
}

/// The exact law's answer does not depend on the numerical knobs of its solve
/// ([`CoulombParameters`]): at accepted states of a locked run (c = 0.67, s/w = 0.3), the
/// velocity solve with each knob moved (complementarity constant, tolerances, the predictor's
/// trigger, v_eps, levels, budget and creep threshold, the iteration cap, the front proposals
/// on or off), from rest and from the run's own velocities, gives the run's velocities to
/// 1e-9 of max |v| (the minimiser is unique; the knobs only change the path to it, and every
/// path ends on an exact classification or a round-off residual of 1e-11). Same velocities at
/// every state means the same right-hand side, hence the same time integration.
#[test]
fn the_exact_solution_does_not_depend_on_the_knobs_of_its_solve() {
    use gelcrawl::model::coulomb::{COULOMB, CoulombParameters};
    let s = scenario(&[
        "friction.s_over_w=0.3",
        "friction.stick=exact",
        "schedule.cycles=2",
        "numerics.elements=60",
    ]);
    let mut states: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut k = 0usize;
    run_checked(&s, |e| {
        k += 1;
        if k.is_multiple_of(7) {
            let snap = &e.snapshot;
            states.push((snap.t, snap.lambda.to_vec(), snap.v.to_vec()));
        }
    });
    assert!(states.len() > 30, "{} states", states.len());
    let variants: Vec<(&str, CoulombParameters)> = vec![
        (
            "c_scale 0.1",
            CoulombParameters {
                c_scale: 0.1,
                ..COULOMB
            },
        ),
        (
            "c_scale 10",
            CoulombParameters {
                c_scale: 10.0,
                ..COULOMB
            },
        ),
        (
            "residual_tol 1e-13",
            CoulombParameters {
                residual_tol: 1e-13,
                ..COULOMB
            },
        ),
        (
            "step_tol 1e-14",
            CoulombParameters {
                step_tol: 1e-14,
                ..COULOMB
            },
        ),
        (
            "descent_slack 1e-10",
            CoulombParameters {
                descent_slack: 1e-10,
                ..COULOMB
            },
        ),
        (
            "predictor_after 2",
            CoulombParameters {
                predictor_after: 2,
                ..COULOMB
            },
        ),
        (
            "predictor_after 40",
            CoulombParameters {
                predictor_after: 40,
                ..COULOMB
            },
        ),
        (
            "predictor_v_eps 1e-8",
            CoulombParameters {
                predictor_v_eps: 1e-8,
                ..COULOMB
            },
        ),
        (
            "predictor_v_eps 1e-11",
            CoulombParameters {
                predictor_v_eps: 1e-11,
                ..COULOMB
            },
        ),
        (
            "predictor_levels 8",
            CoulombParameters {
                predictor_levels: 8,
                ..COULOMB
            },
        ),
        (
            "predictor_budget 10",
            CoulombParameters {
                predictor_budget: 10,
                ..COULOMB
            },
        ),
        (
            "predictor_creep 3",
            CoulombParameters {
                predictor_creep: 3.0,
                ..COULOMB
            },
        ),
        (
            "max_iterations 1000",
            CoulombParameters {
                max_iterations: 1000,
                ..COULOMB
            },
        ),
        (
            "fronts off",
            CoulombParameters {
                fronts: 0,
                ..COULOMB
            },
        ),
        (
            "fronts always",
            CoulombParameters {
                fronts: usize::MAX,
                ..COULOMB
            },
        ),
    ];
    for (name, knobs) in variants {
        let mut crawler = Crawler::new(&s);
        crawler.params.coulomb = knobs;
        let n = crawler.n();
        let mut ws = Workspace::new(n);
        for (t, lambda, v_run) in &states {
            let vmax = v_run.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(vmax.is_finite() && vmax > 0.0);
            for cold in [true, false] {
                let mut v = if cold {
                    vec![0.0; n + 1]
                } else {
                    v_run.clone()
                };
                crawler
                    .solve_velocity(lambda, &crawler.forcing(*t), &mut v, &mut ws)
                    .unwrap_or_else(|e| panic!("{name}, t {t}: {e}"));
                let dev = zip_eq(&v, v_run).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(
                    dev.is_finite() && dev <= 1e-9 * vmax,
                    "{name}, t {t}, cold {cold}: |dv| {dev:e} of max |v| {vmax:e}"
                );
            }
        }
    }
}

/// The exact law does not use v_eps: the locked run's steps per cycle at v_eps = 1e-6 and
/// 1e-10 m/s equal those at the default 1e-8 m/s within the tolerance (2 % or 1e-7 m,
/// whichever is larger; in fact they are identical, v_eps only enters the predictor's
/// regularised problem through nothing but `predictor_v_eps`).
#[test]
fn the_exact_steps_do_not_depend_on_v_eps() {
    let steps = |v_eps: &str| -> Vec<f64> {
        let s = scenario(&[
            "friction.s_over_w=0.3",
            "friction.stick=exact",
            "schedule.cycles=4",
            "numerics.elements=40",
            &format!("friction.v_eps={v_eps} m/s"),
        ]);
        run_checked(&s, |_| {})
            .cycles
            .iter()
            .map(|c| c.step_m)
            .collect()
    };
    let base = steps("1e-8");
    assert_eq!(base.len(), 4);
    for v_eps in ["1e-6", "1e-10"] {
        for (a, b) in zip_eq(&steps(v_eps), &base) {
            assert!(a.is_finite() && b.is_finite());
            let tol = (0.02 * b.abs()).max(1e-7);
            assert!((a - b).abs() <= tol, "v_eps {v_eps}: step {a:e} vs {b:e}");
        }
    }
}
