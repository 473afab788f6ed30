//! The quasi-static reference theory (src/quasistatic): the paper's closed form checked by hand,
//! the numerical profile against the dynamic model in the slow-schedule limit, the anchor point
//! against eq. (3.6), and the locking design rules.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use gelcrawl::compare::optimum::{StepModel, optimal_confinement};
use gelcrawl::quasistatic::{
    ClosedForm, QuasiStatic, Regime, Swelling, closed_form, critical_confinement,
    critical_friction_scale, critical_length, critical_s_over_w,
};
use gelcrawl::scenario::{DEFAULT_SCENARIO_TOML, Scenario, load_scenario};
use gelcrawl::simulate::{self, RunResult, StepEvent};

/// The embedded paper scenario with the given overrides (the channel radius of the file is
/// dropped when the confinement is set).
fn scenario(overrides: &[String]) -> Scenario {
    let mut all = Vec::new();
    if overrides
        .iter()
        .any(|o| o.starts_with("geometry.confinement="))
    {
        all.push("geometry.channel_radius=".to_string());
    }
    all.extend_from_slice(overrides);
    load_scenario(DEFAULT_SCENARIO_TOML, "test", &all).expect("valid scenario")
}

fn paper_point(c: f64, s_over_w: f64) -> Scenario {
    scenario(&[
        format!("geometry.confinement={c}"),
        format!("friction.s_over_w={s_over_w}"),
    ])
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

// ------------------------------------------------------------------------------------------
// Closed form (paper section 3.2)
// ------------------------------------------------------------------------------------------

/// The closed form redone by hand from the paper's numbers (appendix C) for a channel of
/// radius `r_cm` at s/w = 0.5. Every line is one equation; the numbers in the comments of the
/// test below are what these lines give.
fn closed_form_by_hand(r_cm: f64) -> ClosedForm {
    let (r_d, l_d, r_0) = (0.28, 0.8, 0.5); // cm
    let g = 158e3; // Pa
    let chi = 0.243; // cold (22 degC is 20 transition widths below T_c: w(T) ~ 4e-18)
    let kt_nu = 1.380649e-23 * 295.15 / 3.0e-29; // Pa, T = 22 degC, nu = water molecule
    let (b, c0, mu_inf, mu_bar, s_over_w, c_bar) = (1.453, 0.1748, 0.89, 1.0, 0.5, 0.9);

    let c = r_0 / r_cm - 1.0; // (2.1)
    let phi0 = (r_d / r_0).powi(3);
    let phi_c = phi0 * (1.0 + c).powi(3); // (A3)
    let l0_cm = l_d * r_cm * (1.0 + c).powi(3) / r_d; // (3.9)
    let decay = (-c / c0).exp();
    let (inf_p, inf_m) = (mu_inf - b * s_over_w, mu_inf + b * s_over_w); // (4.1)
    let mu_p = inf_p + (mu_bar - inf_p) * decay; // (4.2)
    let mu_m = inf_m + (mu_bar - inf_m) * decay;
    let r = mu_p / mu_m;
    let alpha = (1.0 - r) / (1.0 + r); // (3.6)
    // phi_S: s_eq(phi) = G (phi_c^(4/3)/phi - phi) + (kT/nu)(ln(1-phi) + phi + chi phi^2) = 0
    // (3.3) with the chi phi^2 of (B3); s_eq falls monotonically in phi, so bisect.
    let s_eq =
        |p: f64| g * (phi_c.powf(4.0 / 3.0) / p - p) + kt_nu * ((1.0 - p).ln() + p + chi * p * p);
    let (mut lo, mut hi) = (1e-6, 0.999);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if s_eq(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    let phi_s = 0.5 * (lo + hi);
    let eps_s = phi0 / phi_s - 1.0;
    let eps_ap = eps_s * (-c * mu_p / c_bar).exp(); // (3.11)
    let eps_bar = eps_ap + (eps_s - eps_ap) * alpha / (1.0 + alpha); // (3.10)
    let step_cm = alpha * l0_cm * eps_bar; // (3.8)
    ClosedForm {
        confinement: c,
        mu_plus: mu_p,
        mu_minus: mu_m,
        r,
        alpha,
        reference_length_m: l0_cm / 100.0,
        phi0,
        phi_c,
        phi_s,
        eps_s,
        eps_ap,
        eps_bar,
        step_m: step_cm / 100.0,
    }
}

#[test]
fn closed_form_matches_the_hand_computation_for_the_paper_channels() {
    // phi0 = (0.28/0.5)^3 = 0.175616, kT/nu = 1.3583e8 Pa. Per channel (s/w = 0.5):
    //  R [cm]  c       phi_c   L0 [cm]  mu+     mu-     alpha   phi_S   eps_S   eps_AP  eps_bar
    //  0.40    0.2500  0.3430  2.2321   0.3636  1.4690  0.6032  0.0972  0.8064  0.7289  0.7581
    //  0.35    0.4286  0.5120  2.9155   0.2356  1.5634  0.7381  0.1155  0.5205  0.4653  0.4888
    //  0.30    0.6667  0.8130  3.9683   0.1820  1.6029  0.7961  0.1406  0.2492  0.2178  0.2317
    //  0.25    1.0000  1.4049  5.7143   0.1662  1.6145  0.8133  0.1767 -0.0063 -0.0052 -0.0057
    // and step = alpha L0 eps_bar = 1.0206, 1.0518, 0.7321, -0.0265 cm.
    // (c = 1: the channel is narrower than the dry radius, phi_c > 1, and the cold equilibrium is
    // no more swollen than the reference: the formulas stay defined and give a tiny backward step.)
    let table = [
        (0.40, 1.0206, 0.6032, 0.7289),
        (0.35, 1.0518, 0.7381, 0.4653),
        (0.30, 0.7321, 0.7961, 0.2178),
        (0.25, -0.0265, 0.8133, -0.0052),
    ];
    for (r_cm, step_cm, alpha, eps_ap) in table {
        let hand = closed_form_by_hand(r_cm);
        let s = scenario(&[format!("geometry.channel_radius={r_cm} cm")]);
        let module = closed_form(&Swelling::new(&s));
        // the printed table is the hand computation rounded to 4 digits
        assert!(
            (hand.step_m * 100.0 - step_cm).abs() < 1e-4,
            "R = {r_cm}: {hand:?}"
        );
        assert!((hand.alpha - alpha).abs() < 1e-4 && (hand.eps_ap - eps_ap).abs() < 1e-4);
        // same equations in the same floating-point arithmetic; phi_S differs only by the two
        // bisections' tolerances (~1e-15), so 1e-9 relative is generous
        let pairs = [
            (module.confinement, hand.confinement),
            (module.reference_length_m, hand.reference_length_m),
            (module.mu_plus, hand.mu_plus),
            (module.mu_minus, hand.mu_minus),
            (module.alpha, hand.alpha),
            (module.phi_c, hand.phi_c),
            (module.phi_s, hand.phi_s),
            (module.eps_s, hand.eps_s),
            (module.eps_ap, hand.eps_ap),
            (module.eps_bar, hand.eps_bar),
            (module.step_m, hand.step_m),
        ];
        for (i, (m, h)) in pairs.into_iter().enumerate() {
            assert!(
                rel(m, h) < 1e-9,
                "R = {r_cm} cm, quantity {i}: module {m}, hand {h}"
            );
        }
    }
}

// ------------------------------------------------------------------------------------------
// Slow-schedule limit: the dynamic first stroke against the numerical quasi-static profile
// ------------------------------------------------------------------------------------------

/// The dynamic model's first cold phase of 40 min (60 tau_swell) from the reference state:
/// strain per element at its end, the run's result and the quasi-static solution.
struct SlowStroke {
    strain: Vec<f64>,
    dx: f64,
    run: RunResult,
    qs: QuasiStatic,
}

fn slow_stroke(c: f64, s_over_w: f64) -> SlowStroke {
    let s = scenario(&[
        format!("geometry.confinement={c}"),
        format!("friction.s_over_w={s_over_w}"),
        "schedule.t_cold=40 min".into(),
        "schedule.cycles=1".into(),
    ]);
    let t_cold = 2400.0;
    let mut captured: Option<(Vec<f64>, f64)> = None;
    let mut obs = |e: &StepEvent| -> gelcrawl::Result<()> {
        // the end of the first cold phase is a schedule breakpoint: a step ends exactly there
        if captured.is_none() && (e.snapshot.t - t_cold).abs() < 1e-9 * t_cold {
            let strain = e.snapshot.lambda.iter().map(|l| l - 1.0).collect();
            captured = Some((strain, e.snapshot.dx));
        }
        Ok(())
    };
    let run = simulate::run(&s, &mut obs, &|| false).expect("dynamic run");
    let (strain, dx) = captured.expect("a step ends at t_cold");
    let qs = QuasiStatic::solve(&Swelling::new(&s)).expect("quasi-static profile");
    SlowStroke {
        strain,
        dx,
        run,
        qs,
    }
}

impl SlowStroke {
    /// Largest |eps_dyn - eps_qs| over element centres with X in [a, b].
    fn max_difference(&self, a: f64, b: f64) -> f64 {
        (0..self.strain.len())
            .map(|e| ((e as f64 + 0.5) * self.dx, self.strain[e]))
            .filter(|(x, _)| *x >= a && *x <= b)
            .map(|(x, eps)| (eps - self.qs.strain_at(x).unwrap()).abs())
            // f64::max drops NaN: a non-finite difference must fail the test, not vanish
            .inspect(|d| assert!(d.is_finite(), "non-finite strain difference"))
            .fold(0.0, f64::max)
    }

    /// The outer half of each sliding zone: [0, l_b/2] and [L0 - l_f/2, L0], l_b, l_f the
    /// lengths of the back and front sliding zones (up to the AP, or l-, l+ when locked).
    fn end_zones(&self) -> ((f64, f64), (f64, f64)) {
        let l0 = self.qs.reference_length_m;
        let (back, front) = match self.qs.regime {
            Regime::Crawls => {
                let x = self.qs.x_ap_m.unwrap();
                (x, l0 - x)
            }
            _ => (self.qs.l_minus_m.unwrap(), self.qs.l_plus_m.unwrap()),
        };
        ((0.0, 0.5 * back), (l0 - 0.5 * front, l0))
    }

    fn end_zone_difference(&self) -> f64 {
        let ((a, b), (c, d)) = self.end_zones();
        self.max_difference(a, b).max(self.max_difference(c, d))
    }
}

#[test]
fn slow_first_stroke_matches_the_quasi_static_profile_when_crawling() {
    // c = 0.25, s/w = 0.5: the quasi-static particle crawls with a large margin (AP at
    // X/L0 = 0.20). Measured (N = 100): end zones 0.019, whole particle 0.047 (just behind the
    // AP: the dynamic slices there stop sliding first and stay more swollen than the fully
    // sliding quasi-static state; docs/model.md §9 reports 0.03-0.06 for an independent
    // implementation). The end-zone remainder comes from the regularised friction: at 40 min the
    // gel still creeps at |v| ~ 1-3 v_eps, where mu v/sqrt(v^2 + v_eps^2) is 5-30 % below mu, so
    // the dynamic gel is slightly less compressed. Bounds: 0.03 in the end zones (1.5x the
    // measurement, still 1/15 of the strain drop eps_S - eps_AP = 0.49 the profile resolves),
    // 0.07 overall.
    let st = slow_stroke(0.25, 0.5);
    assert_eq!(st.qs.regime, Regime::Crawls);
    let l0 = st.qs.reference_length_m;
    let end = st.end_zone_difference();
    let all = st.max_difference(0.0, l0);
    eprintln!("c = 0.25: end zones {end:.4}, whole particle {all:.4}");
    assert!(end < 0.03, "end-zone strain difference {end}");
    assert!(all < 0.07, "largest strain difference {all}");
    // the free ends reach eps_S in both models (the last element centre is dX/2 inside)
    assert!((st.strain[0] - st.qs.eps_s).abs() < 0.03);
    // the swelling anchor point: measured 0.583 (dynamic, rate-weighted over the phase) vs 0.603
    let alpha_dyn = st.run.cycles[0].alpha_swell.unwrap();
    assert!(
        (alpha_dyn - st.qs.alpha.unwrap()).abs() < 0.05,
        "alpha {alpha_dyn}"
    );
    assert!(!st.run.locked);
}

#[test]
fn slow_first_stroke_matches_the_locked_quasi_static_profile() {
    // c = 0.67, s/w = 0.3: quasi-statically locked (margin 2.9 cm of L0 = 4.0 cm). The dynamic
    // gel swells only in the two end zones and keeps a core at the reference state. Measured:
    // end zones 0.016 (0.030 over the whole particle, at the inner edge of the back zone),
    // core |eps| < 0.002. Bounds: 0.03 in the end zones (the same creep argument as above;
    // 1/8 of eps_S = 0.25), 0.005 in the core away from its edges (10 % of the core length on
    // each side, where the zones' tails spread).
    let st = slow_stroke(0.67, 0.3);
    assert_eq!(st.qs.regime, Regime::Locked);
    let end = st.end_zone_difference();
    let (lm, lp, l0) = (
        st.qs.l_minus_m.unwrap(),
        st.qs.l_plus_m.unwrap(),
        st.qs.reference_length_m,
    );
    let (a, b) = (lm, l0 - lp);
    let (a, b) = (a + 0.1 * (b - a), b - 0.1 * (b - a));
    let core = (0..st.strain.len())
        .filter(|&e| (a..=b).contains(&((e as f64 + 0.5) * st.dx)))
        .map(|e| st.strain[e].abs())
        .inspect(|d| assert!(d.is_finite(), "non-finite core strain"))
        .fold(0.0, f64::max);
    eprintln!("c = 0.67, s/w = 0.3: end zones {end:.4}, core {core:.4}");
    assert!(end < 0.03, "end-zone strain difference {end}");
    assert!(core < 0.005, "core strain {core}");
}

#[test]
fn slow_first_stroke_locking_verdicts_agree_on_both_sides_of_the_threshold() {
    // At c = 0.67 the quasi-static threshold is s/w = 0.555 (critical_s_over_w); s/w = 0.3 lies
    // well below it (margin +2.9 cm), s/w = 0.6 above it (margin -0.6 cm). The dynamic verdict
    // (a core stuck through the whole swelling phase) agrees on both. (Between ~0.45 and 0.555
    // the dynamic first stroke does not lock although its end-of-phase profile has the
    // quasi-static stuck core: that core slid during the first minutes, before friction had
    // built up. docs/compare.md discusses it.)
    let threshold = critical_s_over_w(&paper_point(0.67, 0.5)).unwrap();
    assert!((threshold - 0.555).abs() < 0.005, "threshold {threshold}");
    for (s_over_w, locked) in [(0.3, true), (0.6, false)] {
        let st = slow_stroke(0.67, s_over_w);
        assert_eq!(
            st.qs.regime.is_locked(),
            locked,
            "quasi-static at s/w = {s_over_w}"
        );
        assert_eq!(st.run.locked, locked, "dynamic at s/w = {s_over_w}");
    }
}

// ------------------------------------------------------------------------------------------
// The anchor point against (3.6)
// ------------------------------------------------------------------------------------------

#[test]
fn alpha_is_eq_3_6_while_crawling_and_moves_to_the_centre_when_locked() {
    // Both branches solve the same autonomous ODE d phi/d xi = mu g(phi) from phi_S, so
    // phi = Phi(mu xi) and continuity of S at the AP gives mu- X_AP = mu+ (L0 - X_AP): exactly
    // (3.6), whatever the (non-uniform) normal pressure. With friction scaled by k -> 0 (or
    // c -> 0) the particle crawls and alpha = (3.6) to the integration tolerance (measured
    // 5e-11, asserted to 1e-8). Above the locking threshold k* the single AP no longer exists:
    // the anchor is a stuck core [l-, L0 - l+] whose middle sits at alpha = (3.6) (l- + l+)/L0,
    // i.e. below (3.6) and falling toward 0 (the particle's centre) as friction grows, since
    // l+- ~ 1/k.
    let base = Swelling::new(&paper_point(0.67, 0.5));
    let alpha_36 = closed_form(&base).alpha;
    let k_star = critical_friction_scale(&base).unwrap();
    assert!((0.5..0.7).contains(&k_star), "k* = {k_star}");
    let mut previous = alpha_36;
    for k in [0.01, 0.1, 0.3, 0.5, 0.59, 0.61, 1.0, 2.0, 5.0] {
        let sw = base.with_friction(k * base.mu_plus, k * base.mu_minus);
        let q = QuasiStatic::solve(&sw).unwrap();
        let alpha = q.alpha.unwrap();
        if k < k_star {
            assert_eq!(q.regime, Regime::Crawls);
            assert!(
                (alpha - alpha_36).abs() < 1e-8,
                "k = {k}: {alpha} vs {alpha_36}"
            );
        } else {
            assert_eq!(q.regime, Regime::Locked);
            let expected =
                alpha_36 * (q.l_minus_m.unwrap() + q.l_plus_m.unwrap()) / q.reference_length_m;
            // l+- are events located on the integrator's dense output (measured ~2e-11)
            assert!(
                (alpha - expected).abs() < 1e-8,
                "k = {k}: {alpha} vs {expected}"
            );
            assert!(
                alpha > 0.0 && alpha < previous,
                "k = {k}: {alpha} after {previous}"
            );
            previous = alpha;
        }
    }
    // confinement -> 0: normal pressure and friction asymmetry vanish (4.2), alpha -> 0, and
    // the profile (crawling) still follows (3.6). The AP is located less precisely here: the
    // profile flattens as p_n -> 0, and an error d phi of the branches moves the meeting point by
    // d phi / (d phi/dX); measured 2.4e-10 at c = 0.05, asserted to 1e-8.
    let mut last = 1.0;
    for c in [0.2, 0.1, 0.05, 0.01] {
        let sw = Swelling::new(&paper_point(c, 0.5));
        let q = QuasiStatic::solve(&sw).unwrap();
        let a36 = closed_form(&sw).alpha;
        assert_eq!(q.regime, Regime::Crawls);
        assert!(
            (q.alpha.unwrap() - a36).abs() < 1e-8,
            "c = {c}: {:?} vs {a36}",
            q.alpha
        );
        assert!(a36 < last);
        last = a36;
    }
    assert!(last < 0.05, "alpha at c = 0.01: {last}");
}

// ------------------------------------------------------------------------------------------
// Profile bookkeeping and design rules
// ------------------------------------------------------------------------------------------

#[test]
fn step_is_the_strain_integral_between_the_anchor_points() {
    // (3.8) with eps_bar the mean strain over [X_AP, L0 - X_AP] (fig. 6a). The module gets it
    // from a quadrature carried along the ODE; recompute it with Simpson's rule on strain_at
    // (2000 panels: error ~1e-10 for this smooth profile).
    let sw = Swelling::new(&paper_point(0.25, 0.5));
    let q = QuasiStatic::solve(&sw).unwrap();
    let (l0, x_ap) = (q.reference_length_m, q.x_ap_m.unwrap());
    let (a, b) = (x_ap, l0 - x_ap);
    let n = 2000;
    let h = (b - a) / n as f64;
    let integral = (0..=n)
        .map(|i| {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * q.strain_at(a + i as f64 * h).unwrap()
        })
        .sum::<f64>()
        * h
        / 3.0;
    assert!(
        rel(q.step_m.unwrap(), integral) < 1e-7,
        "{} vs {integral}",
        q.step_m.unwrap()
    );
    // the ends are free: strain eps_S there; the AP carries the lowest strain
    assert!((q.strain_at(0.0).unwrap() - q.eps_s).abs() < 1e-12);
    assert!((q.strain_at(l0).unwrap() - q.eps_s).abs() < 1e-12);
    assert!((q.strain_at(x_ap).unwrap() - q.eps_ap.unwrap()).abs() < 1e-9);
}

#[test]
fn critical_length_and_ratchet_separate_crawling_from_locking() {
    // The design rules are roots of the locking margin: a particle 1 % shorter than the critical
    // length crawls, 1 % longer locks; likewise s/w 0.005 above and below the critical ratchet
    // and c 0.005 below and above the critical confinement.
    let s = paper_point(0.67, 0.5);
    let crit = critical_length(&Swelling::new(&s)).unwrap();
    for (factor, regime) in [(0.99, Regime::Crawls), (1.01, Regime::Locked)] {
        let t = scenario(&[
            "geometry.confinement=0.67".into(),
            format!("geometry.dry_length={}", factor * crit.dry_length_m),
        ]);
        let q = QuasiStatic::solve(&Swelling::new(&t)).unwrap();
        assert_eq!(q.regime, regime, "dry length x {factor}");
    }
    let sw_crit = critical_s_over_w(&s).unwrap();
    for (ds, regime) in [(0.005, Regime::Crawls), (-0.005, Regime::Locked)] {
        let q = QuasiStatic::solve(&Swelling::new(&paper_point(0.67, sw_crit + ds))).unwrap();
        assert_eq!(q.regime, regime, "s/w = {}", sw_crit + ds);
    }
    let c_crit = critical_confinement(&s, 1.0).unwrap();
    for (dc, regime) in [(-0.005, Regime::Crawls), (0.005, Regime::Locked)] {
        let q = QuasiStatic::solve(&Swelling::new(&paper_point(c_crit + dc, 0.5))).unwrap();
        assert_eq!(q.regime, regime, "c = {}", c_crit + dc);
    }
}

#[test]
fn optimal_confinement_of_the_closed_form_matches_a_fine_scan() {
    // golden section to 1e-4 in c after a coarse scan; a brute-force scan on a 1e-3 grid must
    // agree to within its own spacing
    let s = paper_point(0.5, 0.5);
    let opt = optimal_confinement(&s, StepModel::ClosedForm);
    let c_star = opt.confinement.unwrap();
    let step = |c: f64| closed_form(&Swelling::new(&paper_point(c, 0.5))).step_m;
    let best = (50..=1000)
        .map(|i| i as f64 * 1e-3)
        .max_by(|a, b| step(*a).total_cmp(&step(*b)))
        .unwrap();
    assert!((c_star - best).abs() < 1.5e-3, "c* = {c_star}, scan {best}");
    assert!(opt.step_m.unwrap() >= step(best) * (1.0 - 1e-6));
}

#[test]
fn dynamic_optimal_confinement_is_near_the_measured_optimum() {
    // docs/model.md §10: with the calibrated friction the largest dynamic step lies near
    // c = 0.43-0.5, as measured (the paper: c ~ 0.5). The maximiser's tolerance is 1e-2 in c;
    // measured c* = 0.452 (0.44 cm per cycle). About 20 simulations, ~5 s on two cores.
    let opt = optimal_confinement(&paper_point(0.67, 0.5), StepModel::Dynamic);
    let c_star = opt.confinement.unwrap();
    assert!((0.40..=0.52).contains(&c_star), "dynamic c* = {c_star}");
    // and the theories put it lower (closed form 0.35, quasi-static 0.30)
    for model in [StepModel::ClosedForm, StepModel::QuasiStatic] {
        let c = optimal_confinement(&paper_point(0.67, 0.5), model)
            .confinement
            .unwrap();
        assert!(c < c_star - 0.05, "{}: c* = {c}", model.name());
    }
}
