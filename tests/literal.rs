//! The paper-literal reading of the quasi-static theory beside the corrected one
//! (docs/model.md §9, "Two readings of the theory"), and the two claims of the paper it is
//! checked against: fig. 6c's eps_AP = eps_S exp(-c mu+/0.9) and fig. 8b's optimum confinement
//! c* decreasing with s/w.
//!
//! The study's numbers are committed in docs/results/literal-study.json; `study_matches_committed`
//! recomputes them (a few seconds) and is a **regression guard** of those numbers, not a
//! validation: `GELCRAWL_BLESS=1 cargo test --release --test literal` rewrites the file (commit
//! it with the docs that quote it; tests/quoted.rs re-checks the quoted digits).

use gelcrawl::quasistatic::{
    QuasiStatic, Reading, Swelling, Theory, closed_form, eps_ap, optimum_confinement,
};
use gelcrawl::scenario::{self, Scenario};
use serde_json::{Value, json};

fn default_scenario(overrides: &[&str]) -> Scenario {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    scenario::load(None, &o).unwrap().scenario
}

fn at(c: f64, s_over_w: f64) -> Scenario {
    default_scenario(&[
        &format!("geometry.confinement={c}"),
        &format!("friction.s_over_w={s_over_w}"),
    ])
}

/// The paper-literal closed form differs from the corrected one by appendix A's L0 only, so
/// its step is the corrected step times L_d R_0/R_d over (3.9)'s L0, which is (1 + c)^-2. The
/// factor is computed here from the scenario's own lengths (not from the code's (1 + c)^2), and
/// every other intermediate must be bit-identical. 1e-12 relative: a few roundings of a product.
#[test]
fn literal_closed_form_is_the_corrected_one_times_the_l0_ratio() {
    for c in [0.1, 0.25, 3.0 / 7.0, 2.0 / 3.0, 0.9] {
        for s_over_w in [0.2, 0.5] {
            let s = at(c, s_over_w);
            let sw = Swelling::new(&s);
            let cor = closed_form(&sw);
            let lit = closed_form(&sw.read_as(Reading::PaperLiteral));
            let g = &s.geometry;
            let l0_appendix_a = g.dry_length * g.reference_radius / g.dry_radius;
            let ratio = l0_appendix_a / cor.reference_length_m;
            assert!(
                (ratio * (1.0 + c).powi(2) - 1.0).abs() < 1e-12,
                "L0 ratio {ratio} at c = {c}"
            );
            assert!((lit.reference_length_m / l0_appendix_a - 1.0).abs() < 1e-12);
            let step_ratio = lit.step_m / cor.step_m;
            assert!(
                (step_ratio / ratio - 1.0).abs() < 1e-12,
                "step ratio {step_ratio} against {ratio} at c = {c}, s/w = {s_over_w}"
            );
            // everything else is the same formula on the same inputs
            assert_eq!(
                (lit.alpha, lit.eps_s, lit.eps_ap, lit.eps_bar),
                (cor.alpha, cor.eps_s, cor.eps_ap, cor.eps_bar)
            );
            // and reading back restores the corrected stroke exactly (to the rounding of the
            // division and multiplication by (1 + c)^2)
            let back = sw
                .read_as(Reading::PaperLiteral)
                .read_as(Reading::Corrected);
            assert!((back.reference_length() / sw.reference_length() - 1.0).abs() < 1e-15);
        }
    }
}

/// The literal profile's friction term is the corrected one times (phi_c/phi0) / phi_c^(1/3) =
/// (1 + c)^3 / phi_c^(1/3) (stretch phi_c/phi instead of phi0/phi, p_n without phi_c^(1/3)):
/// a constant factor k, so by the autonomy of each branch (phi = Phi(mu xi)) the literal
/// sliding lengths are the corrected ones divided by k. Checked to 1e-7 relative, the
/// branches' integration tolerance (rtol 1e-10) times the event location's error.
#[test]
fn literal_profile_has_the_printed_friction_factor() {
    for c in [0.25, 3.0 / 7.0, 2.0 / 3.0] {
        let sw = Swelling::new(&at(c, 0.5));
        let g = *sw.geom();
        let k = (g.phi_c / g.phi0) / g.phi_c_cbrt;
        let cor = QuasiStatic::solve(&sw).unwrap();
        let lit = QuasiStatic::solve(&sw.read_as(Reading::PaperLiteral)).unwrap();
        for (a, b) in [(cor.l_minus_m, lit.l_minus_m), (cor.l_plus_m, lit.l_plus_m)] {
            let (a, b) = (a.unwrap(), b.unwrap());
            assert!(
                (a / (k * b) - 1.0).abs() < 1e-7,
                "c = {c}: l {a} / (k {k} * {b})"
            );
        }
    }
}

/// s/w = 0 is symmetric friction, r = 1 and alpha = 0 (3.6): zero step in both readings, for
/// the closed form exactly and for the profile to the AP's root-finding tolerance
/// (1e-12 L0 in X_AP, so the step is at most ~1e-12 L0 eps_S).
#[test]
fn symmetric_ridges_give_zero_step_in_both_readings() {
    for c in [0.25, 3.0 / 7.0, 2.0 / 3.0] {
        let sw = Swelling::new(&at(c, 0.0));
        for reading in Reading::ALL {
            let r = sw.read_as(reading);
            assert_eq!(closed_form(&r).step_m, 0.0, "{reading} at c = {c}");
            let q = QuasiStatic::solve(&r).unwrap();
            let step = q.step_m.unwrap();
            assert!(
                step.abs() <= 1e-11 * r.reference_length(),
                "{reading} profile at c = {c}: {step}"
            );
        }
    }
}

/// Bad input is an error naming the field, the value and the range, never a panic or NaN.
#[test]
fn bad_input_is_named() {
    let s = default_scenario(&[]);
    let e = optimum_confinement(Theory::ClosedForm, Reading::Corrected, &s, 1.5).unwrap_err();
    assert!(e.to_string().contains("friction.s_over_w = 1.5"), "{e}");
    let e = eps_ap(Reading::PaperLiteral, &s, -0.1).unwrap_err();
    assert!(e.to_string().contains("geometry.confinement = -0.1"), "{e}");
    let e = eps_ap(Reading::Corrected, &s, 1.0).unwrap_err();
    assert!(e.to_string().contains("does not swell"), "{e}");
    let explicit = default_scenario(&["friction.mu_plus=0.2", "friction.mu_minus=0.9"]);
    let e =
        optimum_confinement(Theory::ClosedForm, Reading::Corrected, &explicit, 0.3).unwrap_err();
    assert!(e.to_string().contains("ratchet"), "{e}");
    let e = Reading::parse("literal").unwrap_err();
    assert!(e.to_string().contains("\"literal\""), "{e}");
    assert_eq!(e.kind(), gelcrawl::ErrorKind::Input);
}

/// The printed (3.5) integrated on (3.9)'s L0: the literal friction term with the corrected
/// reference length (the third reading of the study).
fn printed_on_corrected_l0(s: &Scenario) -> Swelling {
    let sw = Swelling::new(s);
    let mut lit = sw.read_as(Reading::PaperLiteral);
    lit.gel.geom.reference_length = sw.reference_length();
    lit
}

const FIG6C_C: [f64; 3] = [0.25, 3.0 / 7.0, 2.0 / 3.0];
const FIG6C_SW: [f64; 3] = [0.2, 0.3, 0.5];
const FIG8B_SW: [f64; 3] = [0.2, 0.3, 0.5];

/// eps_AP / eps_S of a profile.
fn normalised(sw: &Swelling) -> (f64, bool) {
    let q = QuasiStatic::solve(sw).unwrap();
    (q.eps_ap.unwrap() / sw.eps_s(), q.regime.is_locked())
}

/// The factor k on L0 at which the profile's eps_AP / eps_S equals `target` (bisection in
/// ln k on [1e-4, 1], 60 halvings: k to ~1e-16 relative; eps_AP falls monotonically with the
/// length, since both branches follow phi = Phi(mu xi) and the AP sits at mu+ L0/(mu+ + mu-)).
fn length_factor_for(sw: Swelling, target: f64) -> f64 {
    let l0 = sw.reference_length();
    let at = |k: f64| {
        let mut s = sw;
        s.gel.geom.reference_length = k * l0;
        normalised(&s).0 - target
    };
    let (mut lo, mut hi) = (1e-4f64.ln(), 0.0f64);
    assert!(at(lo.exp()) > 0.0 && at(1.0) < 0.0, "no bracket");
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if at(mid.exp()) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// The least-squares c_bar of ln(eps*) = -c mu+ / c_bar over the points that crawl (None when
/// none does).
fn fitted_c_bar(points: &[(f64, f64, bool)]) -> Option<f64> {
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for &(x, y, locked) in points {
        if !locked && y > 0.0 {
            sxx += x * x;
            sxy += x * y.ln();
        }
    }
    (sxx > 0.0).then(|| -sxx / sxy)
}

fn study() -> Value {
    // fig. 6c: eps_AP / eps_S of the three profiles against (3.11) at the paper's channels
    let mut fig6c = Vec::new();
    let mut fits: Vec<Vec<(f64, f64, bool)>> = vec![Vec::new(); 3];
    for c in FIG6C_C {
        for s_over_w in FIG6C_SW {
            let s = at(c, s_over_w);
            let sw = Swelling::new(&s);
            let x = c * sw.mu_plus;
            let variants = [
                normalised(&sw),
                normalised(&printed_on_corrected_l0(&s)),
                normalised(&sw.read_as(Reading::PaperLiteral)),
            ];
            // the library function agrees with the two named readings
            for (i, reading) in Reading::ALL.into_iter().enumerate() {
                let lib = eps_ap(
                    reading,
                    &default_scenario(&[&format!("friction.s_over_w={s_over_w}")]),
                    c,
                )
                .unwrap();
                let v = variants[2 * i];
                assert_eq!((lib.normalised, lib.locked), v, "{reading} at c = {c}");
            }
            for (f, v) in fits.iter_mut().zip(variants) {
                f.push((x, v.0, v.1));
            }
            let cell = |v: (f64, bool)| json!({"eps_ap_over_eps_s": v.0, "locked": v.1});
            fig6c.push(json!({
                "confinement": c,
                "s_over_w": s_over_w,
                "eps_s": sw.eps_s(),
                "mu_plus": sw.mu_plus,
                "c_mu_plus": x,
                "fit_3_11": (-x / 0.9f64).exp(),
                "corrected": cell(variants[0]),
                "printed_3_5_on_3_9_l0": cell(variants[1]),
                "paper_literal": cell(variants[2]),
            }));
        }
    }
    let c_bar: Vec<Option<f64>> = fits.iter().map(|f| fitted_c_bar(f)).collect();
    // the particle length at which each profile would give (3.11)'s value at the point
    let s = at(0.25, 0.5);
    let fit = (-0.25 * Swelling::new(&s).mu_plus / 0.9f64).exp();
    let l0_for_fit = |sw: Swelling| {
        let l0 = sw.reference_length();
        let k = length_factor_for(sw, fit);
        json!({"reference_length_m": k * l0, "over_reference_length": k})
    };
    let l0_fit = json!({
        "confinement": 0.25,
        "s_over_w": 0.5,
        "corrected": l0_for_fit(Swelling::new(&s)),
        "printed_3_5_on_3_9_l0": l0_for_fit(printed_on_corrected_l0(&s)),
    });
    // fig. 8b: c* of each theory under each reading for the paper's three ratchets
    let s = default_scenario(&[]);
    let mut fig8b = serde_json::Map::new();
    for (name, theory, reading) in [
        (
            "closed_form_corrected",
            Theory::ClosedForm,
            Reading::Corrected,
        ),
        (
            "closed_form_paper_literal",
            Theory::ClosedForm,
            Reading::PaperLiteral,
        ),
        ("profile_corrected", Theory::Profile, Reading::Corrected),
        (
            "profile_paper_literal",
            Theory::Profile,
            Reading::PaperLiteral,
        ),
    ] {
        let row: Vec<Value> = FIG8B_SW
            .iter()
            .map(|&x| match optimum_confinement(theory, reading, &s, x) {
                Ok(c) => json!({"s_over_w": x, "c_star": c}),
                Err(e) => json!({"s_over_w": x, "c_star": null, "note": e.to_string()}),
            })
            .collect();
        fig8b.insert(name.into(), Value::Array(row));
    }
    json!({
        "about": "tests/literal.rs study_matches_committed (GELCRAWL_BLESS=1 rewrites); docs/model.md §9",
        "fig6c": fig6c,
        "fig6c_length_for_3_11": l0_fit,
        "fig6c_fitted_c_bar": {
            "corrected": c_bar[0],
            "printed_3_5_on_3_9_l0": c_bar[1],
            "paper_literal": c_bar[2],
        },
        "fig8b": fig8b,
    })
}

const STUDY: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/docs/results/literal-study.json"
);

/// Compares two JSON documents, numbers to `rel` relative (1e-9: the profiles' rtol 1e-10
/// and c*'s golden-section search are deterministic, so any change is a change of the model).
fn same(a: &Value, b: &Value, rel: f64, path: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= rel * y.abs().max(1e-300),
                "{path}: {x} against committed {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: lengths");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                same(p, q, rel, &format!("{path}/{i}"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{path}: keys"
            );
            for (k, p) in x {
                same(p, &y[k], rel, &format!("{path}/{k}"));
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

/// Regression guard of the committed study (docs/results/literal-study.json), and the
/// findings docs/model.md states about it: (a) no profile follows (3.11) at the paper's
/// channels (the corrected profile's eps_AP/eps_S at c = 0.25, s/w = 0.5 is below half the
/// fit's), (b) no reading gives a c* that decreases with s/w.
#[test]
fn study_matches_committed() {
    let now = study();
    if std::env::var_os("GELCRAWL_BLESS").is_some() {
        let text = serde_json::to_string_pretty(&now).unwrap() + "\n";
        std::fs::write(STUDY, text).unwrap();
    }
    let committed: Value = serde_json::from_str(&std::fs::read_to_string(STUDY).unwrap()).unwrap();
    same(&now, &committed, 1e-9, "");
    // (a) fig. 6c at the point (c = 0.25, s/w = 0.5, the third row)
    let p = &now["fig6c"][2];
    let fit = p["fit_3_11"].as_f64().unwrap();
    let cor = p["corrected"]["eps_ap_over_eps_s"].as_f64().unwrap();
    assert!(cor < 0.5 * fit, "corrected {cor} against (3.11) {fit}");
    // (b) fig. 8b: c* never strictly decreases over s/w = 0.2, 0.3, 0.5 in any reading
    for (name, row) in now["fig8b"].as_object().unwrap() {
        let cs: Vec<Option<f64>> = row
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["c_star"].as_f64())
            .collect();
        let decreasing = cs
            .windows(2)
            .all(|w| matches!(w, [Some(a), Some(b)] if b < a));
        assert!(!decreasing, "{name}: c* {cs:?} decreases with s/w");
    }
}

/// `compare --reading paper-literal` (the library's `CompareOptions::reading`): the closed-form
/// column is the literal one (step ratio (1 + c)^-2 to 1e-12), the quasi-static column the
/// literal profile's, the JSON says which reading only when it is not the default (so the
/// default document is unchanged), and the c* of the closed form equals
/// `optimum_confinement` (the same scan and golden-section search).
#[test]
fn compare_takes_the_reading() {
    use gelcrawl::compare::{CompareOptions, run_comparison};
    let opts = |reading| CompareOptions {
        axes: vec!["geometry.confinement=0.25,0.43,0.67".into()],
        overrides: vec!["friction.s_over_w=0.3".into()],
        no_dynamic: true,
        optimum: true,
        reading,
        ..Default::default()
    };
    let cor = run_comparison(&opts(Reading::Corrected)).unwrap();
    let lit = run_comparison(&opts(Reading::PaperLiteral)).unwrap();
    for (p, q) in lit.points.iter().zip(&cor.points) {
        let c = q.confinement;
        let ratio = p.closed_form_step_m.unwrap() / q.closed_form_step_m.unwrap();
        assert!((ratio * (1.0 + c).powi(2) - 1.0).abs() < 1e-12, "c = {c}");
        let sw = Swelling::new(&at(c, 0.3)).read_as(Reading::PaperLiteral);
        let qs = QuasiStatic::solve(&sw).unwrap();
        assert_eq!(p.quasistatic_step_m, qs.step_m);
    }
    let json_cor = serde_json::to_value(&cor).unwrap();
    let json_lit = serde_json::to_value(&lit).unwrap();
    assert!(json_cor.get("reading").is_none());
    assert_eq!(json_lit["reading"], "paper-literal");
    let s = default_scenario(&[]);
    let opt = &lit.optimum.as_ref().unwrap()[0];
    let lib = optimum_confinement(Theory::ClosedForm, Reading::PaperLiteral, &s, 0.3).unwrap();
    assert_eq!(opt.closed_form.confinement, Some(lib));
}
