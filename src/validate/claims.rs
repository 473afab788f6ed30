//! The claims and their rules (docs/validation.md). Each rule is stated in its `rule` text and
//! applied to the model's numbers; no verdict is written by hand.

use super::{
    CHANNEL_RADII_M, CSTAR_S_OVER_W, Claim, DRY_LENGTHS_M, ModeRuns, ModelValue, Quantity, REF_C,
    REF_L, REF_SW, S_OVER_W, Theory, Verdict,
};
use crate::compare::optimum::Optimum;
use crate::observe::max_or_nan;
use crate::scenario::Scenario;
use crate::simulate::RunResult;

/// Resolution of a step \[m\]: half a unit of the last digit of the paper's 0.32 cm (§2.2).
pub const STEP_RESOLUTION_M: f64 = 5e-5;
/// Tolerance on the anchor-point position alpha: set at three times alpha_deswell's measured
/// discretisation error at N = 100 when that was 0.016 (-0.543 against -0.559 at N = 1600).
/// Since issue 24's reconstruction of the AP across a stuck core the largest error of alpha at
/// N = 100 is 4.6e-4 (alpha_deswell, exact law, against -0.6911 at N = 1600; alpha_swell
/// 1.6e-4; docs/model.md §11), so the band is now a hundred times the error; kept, so the
/// claims' rules do not change.
pub const ALPHA_TOL: f64 = 0.05;
/// Relative tolerance of eps_AP against (3.11): the paper fits an exponential to its
/// numerical symbols (fig. 6c) and gives no error; 10 % is a generous band for such a fit.
pub const EPS_AP_RTOL: f64 = 0.10;
/// Relative band of "linear in length": step / L_d within 20 % of its value at 0.8 cm (the
/// paper states the scaling without a tolerance).
pub const LINEAR_RTOL: f64 = 0.20;
/// Relative band of "returns to the original length": 2.5 %, 1 mm of the 4 cm particle, the
/// scale of a length read off the paper's photographs (fig. 3a).
pub const LENGTH_RTOL: f64 = 0.025;
/// "On the order of": within a factor 2.
pub const ORDER_FACTOR: f64 = 2.0;

fn cm(x: f64) -> String {
    crate::format::fixed_unsigned_zero(Some(x * 100.0), 4)
}

fn q(name: impl Into<String>, value: f64, unit: &'static str) -> Quantity {
    Quantity {
        name: name.into(),
        value: value.is_finite().then_some(value),
        unit,
    }
}

fn yes(ok: bool) -> &'static str {
    if ok { "yes" } else { "no" }
}

fn steady(r: &RunResult) -> f64 {
    r.mean_step_steady_m.unwrap_or(f64::NAN)
}

/// Mean of `f` over cycles 2..n (the steady cycles), NaN when no cycle has it.
fn steady_mean(r: &RunResult, f: impl Fn(&crate::observe::CycleRecord) -> Option<f64>) -> f64 {
    let v: Vec<f64> = r.cycles.iter().skip(1).filter_map(f).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn c_of(r: f64) -> f64 {
    // the channel radii are the paper's for R_0 = 0.5 cm (eq. 2.1)
    0.005 / r - 1.0
}

fn c_label(i: usize) -> String {
    format!("{:.2}", c_of(CHANNEL_RADII_M[i]))
}

fn value(
    mode: &str,
    value: String,
    quantities: Vec<Quantity>,
    ok: Verdict,
    rule: String,
) -> ModelValue {
    ModelValue {
        mode: mode.into(),
        value,
        quantities,
        verdict: ok,
        rule,
    }
}

/// Each mode's value of a claim by `f`; a mode that could not run a point `f` needs gives
/// "not testable" with the reason (the point and why its schedule stopped).
fn per_mode(
    modes: &[ModeRuns],
    f: impl Fn(&ModeRuns) -> Result<ModelValue, String>,
) -> Vec<ModelValue> {
    modes
        .iter()
        .map(|m| {
            f(m).unwrap_or_else(|why| {
                value(
                    m.name,
                    "no value: a point did not complete its cycles".into(),
                    Vec::new(),
                    Verdict::NotTestable,
                    why,
                )
            })
        })
        .collect()
}

fn claim(
    id: &'static str,
    text: &'static str,
    source: &'static str,
    paper: &str,
    model: Vec<ModelValue>,
    note: String,
) -> Claim {
    let verdict = model.first().map_or(Verdict::NotTestable, |m| m.verdict);
    Claim {
        id,
        claim: text,
        source,
        paper: paper.into(),
        model,
        verdict,
        note,
    }
}

/// Every claim, in the report's order.
pub(super) fn all(s: &Scenario, modes: &[ModeRuns], theory: &Theory) -> Vec<Claim> {
    vec![
        reference_step(modes),
        zero_step(modes),
        grows_with_sw(modes),
        sw03_moves(modes),
        optimum_c(modes, theory),
        cstar_trend(modes, theory),
        linear_in_length(modes),
        anchor_sides(modes),
        alpha_formula(modes),
        symmetric_cycle(modes),
        eps_ap(modes, theory),
        durations(s, modes),
        return_to_l0(modes),
    ]
}

fn reference_step(modes: &[ModeRuns]) -> Claim {
    let paper = 0.0032;
    let model = per_mode(modes, |m| {
        let x = steady(m.reference()?);
        let ok = (x - paper).abs() <= STEP_RESOLUTION_M;
        Ok(value(
            m.name,
            format!("{} cm", cm(x)),
            vec![q("step", x, "m")],
            Verdict::of(ok),
            format!(
                "|step - 0.32 cm| = {} cm within 0.005 cm (half the paper's last digit): {}",
                cm((x - paper).abs()),
                yes(ok)
            ),
        ))
    });
    claim(
        "step-c0.67-sw0.5",
        "the step at c = 0.67, s/w = 0.5",
        "§2.2, fig. 3a",
        "0.32 cm per cycle",
        model,
        "the datum mu_inf was calibrated to (docs/fit.md): agreement by construction, not a prediction"
            .into(),
    )
}

fn zero_step(modes: &[ModeRuns]) -> Claim {
    let model = per_mode(modes, |m| {
        let steps: Vec<f64> = (0..m.grid.len())
            .map(|i| Ok(steady(m.at(i, 0)?)))
            .collect::<Result<_, String>>()?;
        let worst = steps.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
        let ok = steps.iter().all(|x| x.abs() <= STEP_RESOLUTION_M);
        Ok(value(
            m.name,
            format!("largest |step| {} cm over c = 0.25 to 1", cm(worst)),
            (0..steps.len())
                .map(|i| q(format!("step at c = {}", c_label(i)), steps[i], "m"))
                .collect(),
            Verdict::of(ok),
            format!("every |step| within 0.005 cm: {}", yes(ok)),
        ))
    });
    claim(
        "zero-step-sw0",
        "symmetric ridges (s/w = 0) give no net step",
        "§2.2, fig. 3a",
        "\"a small and random motion with a zero effective step size\"",
        model,
        "mu+ = mu- makes the model mirror-symmetric, so its step vanishes by symmetry".into(),
    )
}

fn grows_with_sw(modes: &[ModeRuns]) -> Claim {
    let model = per_mode(modes, |m| {
        let mut ok = true;
        let mut rows = Vec::new();
        let mut qs = Vec::new();
        for i in 0..m.grid.len() {
            let steps: Vec<f64> = (0..S_OVER_W.len())
                .map(|j| Ok(steady(m.at(i, j)?)))
                .collect::<Result<_, String>>()?;
            let monotone = steps.windows(2).all(|w| w[1] >= w[0] - STEP_RESOLUTION_M);
            let rises = steps[steps.len() - 1] - steps[0] > STEP_RESOLUTION_M;
            ok &= monotone && rises;
            rows.push(format!(
                "c = {}: {}",
                c_label(i),
                steps.iter().map(|&x| cm(x)).collect::<Vec<_>>().join(", ")
            ));
            for (j, &x) in steps.iter().enumerate() {
                qs.push(q(
                    format!("step at c = {}, s/w = {}", c_label(i), S_OVER_W[j]),
                    x,
                    "m",
                ));
            }
        }
        Ok(value(
            m.name,
            format!("steps [cm] at s/w = 0, 0.2, 0.3, 0.5: {}", rows.join("; ")),
            qs,
            Verdict::of(ok),
            format!(
                "at every c: never falling by more than 0.005 cm and rising by more than 0.005 cm \
                     from s/w = 0 to 0.5: {}",
                yes(ok)
            ),
        ))
    });
    claim(
        "step-grows-with-sw",
        "the step grows with the ratchet asymmetry s/w at every confinement",
        "§2.2, fig. 3b",
        "\"a strong correlation between the level of asymmetry and the particle's step size, for all c\"",
        model,
        "where a confinement locks at every s/w (its steps all below 0.005 cm) the trend cannot show".into(),
    )
}

fn sw03_moves(modes: &[ModeRuns]) -> Claim {
    let model = per_mode(modes, |m| {
        let (r3, r5) = (m.at(REF_C, 2)?, m.reference()?);
        let (a, b) = (steady(r3), steady(r5));
        let moves = !r3.locked && a > STEP_RESOLUTION_M;
        let ok = moves && a < b;
        Ok(value(
            m.name,
            format!(
                "{} cm{} (s/w = 0.5: {} cm)",
                cm(a),
                if r3.locked { ", friction-locked" } else { "" },
                cm(b)
            ),
            vec![
                q("step at s/w = 0.3", a, "m"),
                q("step at s/w = 0.5", b, "m"),
            ],
            Verdict::of(ok),
            format!(
                "moves (not locked, above 0.005 cm): {}, less than at s/w = 0.5: {}; both: {}",
                yes(moves),
                yes(a < b),
                yes(ok)
            ),
        ))
    });
    claim(
        "sw0.3-moves",
        "at c = 0.67, s/w = 0.3 moves, less than s/w = 0.5",
        "§2.2, fig. 3a",
        "s/w = 0.3 moves forward over eight cycles, by less than s/w = 0.5",
        model,
        "the calibrated friction locks the particle at s/w = 0.3 (docs/fit.md, docs/friction.md): \
         a real disagreement"
            .into(),
    )
}

fn cstar_text(o: &Optimum, digits: usize) -> String {
    match o.confinement {
        Some(c) => format!("{c:.digits$}"),
        None => "none".into(),
    }
}

fn cstar_value(mode: &str, o: &Optimum, digits: usize) -> ModelValue {
    let c = o.confinement.unwrap_or(f64::NAN);
    let (lo, hi) = (0.2 - o.tolerance, 0.5 + o.tolerance);
    let ok = c >= lo && c <= hi;
    value(
        mode,
        format!("c* = {}", cstar_text(o, digits)),
        vec![
            q("c*", c, "1"),
            q("step at c*", o.step_m.unwrap_or(f64::NAN), "m"),
        ],
        Verdict::of(ok),
        format!(
            "c* in [0.2, 0.5] to the search tolerance {}: {}",
            o.tolerance,
            yes(ok)
        ),
    )
}

fn optimum_c(modes: &[ModeRuns], theory: &Theory) -> Claim {
    let k = CSTAR_S_OVER_W.len() - 1; // s/w = 0.5
    let mut model: Vec<ModelValue> = modes
        .iter()
        .map(|m| cstar_value(m.name, &m.cstar[k], 2))
        .collect();
    model.push(cstar_value("quasi-static", &theory.cstar_qs[k], 3));
    model.push(cstar_value("closed form", &theory.cstar_cf[k], 3));
    model.push(cstar_value(
        "quasi-static, paper-literal",
        &theory.cstar_qs_literal[k],
        3,
    ));
    model.push(cstar_value(
        "closed form, paper-literal",
        &theory.cstar_cf_literal[k],
        3,
    ));
    claim(
        "optimum-c",
        "an optimal confinement maximises the step (s/w = 0.5)",
        "§2.2, §4.2, fig. 8b; conclusion",
        "c* \"around c = 0.5\" (§4.2); \"0.2 <= c <= 0.5\" (conclusion)",
        model,
        "c* maximises the steady step over c in [0.05, 1] (docs/compare.md), the rest of the scenario fixed"
            .into(),
    )
}

fn trend_value(mode: &str, optima: &[Optimum], digits: usize) -> ModelValue {
    let cs: Vec<f64> = optima
        .iter()
        .map(|o| o.confinement.unwrap_or(f64::NAN))
        .collect();
    let tol = optima[0].tolerance;
    let ok = cs.windows(2).all(|w| w[1] < w[0] - tol);
    value(
        mode,
        format!(
            "c* = {} at s/w = 0.2, 0.3, 0.5",
            optima
                .iter()
                .map(|o| cstar_text(o, digits))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        CSTAR_S_OVER_W
            .iter()
            .zip(&cs)
            .map(|(sw, &c)| q(format!("c* at s/w = {sw}"), c, "1"))
            .collect(),
        Verdict::of(ok),
        format!(
            "each c* below the previous by more than the search tolerance {tol}: {}",
            yes(ok)
        ),
    )
}

fn cstar_trend(modes: &[ModeRuns], theory: &Theory) -> Claim {
    let mut model: Vec<ModelValue> = modes
        .iter()
        .map(|m| trend_value(m.name, &m.cstar, 2))
        .collect();
    model.push(trend_value("quasi-static", &theory.cstar_qs, 3));
    model.push(trend_value("closed form", &theory.cstar_cf, 3));
    model.push(trend_value(
        "quasi-static, paper-literal",
        &theory.cstar_qs_literal,
        3,
    ));
    model.push(trend_value(
        "closed form, paper-literal",
        &theory.cstar_cf_literal,
        3,
    ));
    claim(
        "cstar-decreases",
        "the optimal confinement decreases with the ratchet asymmetry",
        "§4.2, fig. 8b",
        "\"optimum confinement decreases nonlinearly with substrate asymmetry\"",
        model,
        "the paper's c* line is its closed form (3.8)-(3.11), computed here under both readings \
         (docs/model.md §9) with the calibrated mu_inf and mu_bar; the dynamic model's c* is \
         computed under each schedule mode (docs/validation.md)"
            .into(),
    )
}

fn linear_in_length(modes: &[ModeRuns]) -> Claim {
    let model = per_mode(modes, |m| {
        let steps: Vec<f64> = (0..m.lengths.len())
            .map(|k| Ok(steady(m.length(k)?)))
            .collect::<Result<_, String>>()?;
        let per = |i: usize| steps[i] / DRY_LENGTHS_M[i];
        let reference = per(REF_L);
        let ok = (0..steps.len()).all(|i| (per(i) / reference - 1.0).abs() <= LINEAR_RTOL);
        Ok(value(
            m.name,
            format!(
                "steps {} cm at L_d = 0.4, 0.8, 1.2, 2.4 cm",
                steps.iter().map(|&x| cm(x)).collect::<Vec<_>>().join(", ")
            ),
            DRY_LENGTHS_M
                .iter()
                .zip(&steps)
                .map(|(l, &x)| q(format!("step at L_d = {l} m"), x, "m"))
                .collect(),
            Verdict::of(ok),
            format!(
                "step/L_d within 20 % of its value at L_d = 0.8 cm for every L_d: {}",
                yes(ok)
            ),
        ))
    });
    claim(
        "step-linear-in-length",
        "the step scales linearly with the particle length",
        "conclusion; eq. (3.8)",
        "\"step size scales linearly with particle length\"",
        model,
        "(3.8) is linear in L0 at fixed strains; in the model the strains are not fixed: a longer \
         particle is held back by more friction and moves less"
            .into(),
    )
}

/// The crawling points of a mode's grid: s/w > 0, not friction-locked and a steady step above
/// the resolution (an anchor point of a particle that does not move is creep noise).
fn crawling(m: &ModeRuns) -> impl Iterator<Item = &RunResult> {
    crawling_at(m).map(|(_, r)| r)
}

/// [`crawling`] with each point's "c = .., s/w = .." label.
fn crawling_at(m: &ModeRuns) -> impl Iterator<Item = (String, &RunResult)> {
    m.grid
        .iter()
        .enumerate()
        .flat_map(|(i, row)| {
            row.iter().enumerate().skip(1).filter_map(move |(j, r)| {
                Some((
                    format!("c = {}, s/w = {}", c_label(i), S_OVER_W[j]),
                    r.as_ref().ok()?,
                ))
            })
        })
        .filter(|(_, r)| !r.locked && steady(r) > STEP_RESOLUTION_M)
}

/// The label and value of the largest `f` over the crawling points ("-" and NaN when none).
fn worst_at(m: &ModeRuns, f: impl Fn(&RunResult) -> f64) -> (String, f64) {
    crawling_at(m)
        .map(|(l, r)| (l, f(r)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or(("-".into(), f64::NAN))
}

fn anchor_sides(modes: &[ModeRuns]) -> Claim {
    let model = per_mode(modes, |m| {
        let n = crawling(m).count();
        let (at_sw, lo) = worst_at(m, |r| -steady_mean(r, |c| c.alpha_swell));
        let (at_de, hi) = worst_at(m, |r| steady_mean(r, |c| c.alpha_deswell));
        let lo = -lo;
        let ok = n > 0 && lo > 0.0 && hi < 0.0;
        Ok(value(
            m.name,
            format!(
                "smallest alpha_swell {lo:.2} ({at_sw}), largest alpha_deswell {hi:.2} ({at_de}) \
                     over the {n} crawling points"
            ),
            vec![
                q("smallest alpha_swell", lo, "1"),
                q("largest alpha_deswell", hi, "1"),
            ],
            Verdict::of(ok),
            format!(
                "alpha_swell > 0 (behind the centre) and alpha_deswell < 0 (ahead) at every \
                     crawling grid point: {}",
                yes(ok)
            ),
        ))
    });
    claim(
        "anchor-back-front",
        "the anchor point sits at the back while swelling and at the front while deswelling",
        "§3.1 after eq. (3.6), fig. 5b",
        "for r = mu+/mu- < 1 \"the AP moves to the back of the particle during the swelling stage and to its front during de-swelling\"",
        model,
        "alpha = 1 - 2 X_AP/L0 (docs/model.md §8), +1 at the back; steady cycles 2..n of the points that \
         crawl (s/w > 0, not locked, step above 0.005 cm)".into(),
    )
}

/// Per crawling grid point: (alpha of (3.6), alpha_swell, alpha_deswell).
fn alphas(m: &ModeRuns) -> Vec<(f64, f64, f64)> {
    crawling(m)
        .map(|run| {
            let r = run.derived.mu_plus / run.derived.mu_minus;
            (
                (1.0 - r) / (1.0 + r),
                steady_mean(run, |c| c.alpha_swell),
                steady_mean(run, |c| c.alpha_deswell),
            )
        })
        .collect()
}

fn alpha_formula(modes: &[ModeRuns]) -> Claim {
    let model = per_mode(modes, |m| {
        let a = alphas(m);
        let worst = a
            .iter()
            .map(|(f, s, _)| (s - f).abs())
            .fold(f64::NEG_INFINITY, max_or_nan);
        let ok = !a.is_empty() && worst <= ALPHA_TOL;
        let reference = m.reference()?;
        let r = reference.derived.mu_plus / reference.derived.mu_minus;
        Ok(value(
            m.name,
            format!(
                "largest |alpha_swell - (1 - r)/(1 + r)| = {worst:.2} over {} crawling points \
                     (c = 0.67, s/w = 0.5: {:.2} against {:.2})",
                a.len(),
                steady_mean(reference, |c| c.alpha_swell),
                (1.0 - r) / (1.0 + r)
            ),
            vec![q("largest deviation", worst, "1")],
            Verdict::of(ok),
            format!(
                "every deviation <= {ALPHA_TOL} (a band well above alpha's discretisation error, \
                 docs/model.md §11): {}",
                yes(ok)
            ),
        ))
    });
    claim(
        "alpha-formula",
        "the anchor point of the swelling stroke is at alpha = (1 - r)/(1 + r)",
        "eq. (3.6)",
        "alpha = (1 - r)/(1 + r), r = mu+/mu-",
        model,
        "checked on the dynamic model: the quasi-static theory places its AP by (3.6) by construction"
            .into(),
    )
}

fn symmetric_cycle(modes: &[ModeRuns]) -> Claim {
    let model = per_mode(modes, |m| {
        let a = alphas(m);
        let worst = a
            .iter()
            .map(|(_, s, d)| (s + d).abs())
            .fold(f64::NEG_INFINITY, max_or_nan);
        let ok = !a.is_empty() && worst <= ALPHA_TOL;
        let reference = m.reference()?;
        Ok(value(
            m.name,
            format!(
                "largest |alpha_swell + alpha_deswell| = {worst:.2} (c = 0.67, s/w = 0.5: \
                     {:.2} and {:.2})",
                steady_mean(reference, |c| c.alpha_swell),
                steady_mean(reference, |c| c.alpha_deswell)
            ),
            vec![q("largest asymmetry", worst, "1")],
            Verdict::of(ok),
            format!(
                "every |alpha_swell + alpha_deswell| <= {ALPHA_TOL}: {}",
                yes(ok)
            ),
        ))
    });
    claim(
        "symmetric-cycle",
        "the deswelling stroke mirrors the swelling stroke",
        "§3.2 before eq. (3.8); conclusion",
        "the cycle is \"assumed to occur in a symmetric fashion\": the AP shifts from the back to the front",
        model,
        "an assumption of the paper's step (3.8); the dynamic model deswells slower (tau_deswell = 3 tau_swell) \
         against a different friction history"
            .into(),
    )
}

fn eps_ap(modes: &[ModeRuns], theory: &Theory) -> Claim {
    // the confinements where the free swollen gel is longer than L0 (eps_S > 0): at c = 1
    // eps_S < 0 and there is no swelling stroke to anchor
    let idx: Vec<usize> = (0..CHANNEL_RADII_M.len())
        .filter(|&i| theory.points[i].0.eps_s > 0.0)
        .collect();
    let formula: Vec<f64> = idx
        .iter()
        .map(|&i| theory.points[i].0.eps_ap / theory.points[i].0.eps_s)
        .collect();
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| crate::format::fixed(Some(*x), 2))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let cs = idx
        .iter()
        .map(|&i| c_label(i))
        .collect::<Vec<_>>()
        .join(", ");
    let judge = |name: &str, ratios: Vec<f64>| {
        let worst = ratios
            .iter()
            .zip(&formula)
            .map(|(m, f)| (m / f - 1.0).abs())
            .fold(0.0f64, |a, x| if x.is_nan() { f64::NAN } else { a.max(x) });
        let ok = !ratios.is_empty() && worst <= EPS_AP_RTOL;
        value(
            name,
            format!(
                "eps_AP/eps_S = {} at c = {cs} ((3.11): {})",
                list(&ratios),
                list(&formula)
            ),
            idx.iter()
                .zip(&ratios)
                .map(|(&i, &x)| q(format!("eps_AP/eps_S at c = {}", c_label(i)), x, "1"))
                .collect(),
            Verdict::of(ok),
            format!(
                "every ratio within {} % of (3.11): {}",
                EPS_AP_RTOL * 100.0,
                yes(ok)
            ),
        )
    };
    let qs: Vec<f64> = idx
        .iter()
        .map(|&i| {
            let (cf, q) = &theory.points[i];
            q.as_ref()
                .and_then(|q| q.eps_ap)
                .map_or(f64::NAN, |e| e / cf.eps_s)
        })
        .collect();
    let literal: Vec<f64> = idx.iter().map(|&i| theory.eps_ap_literal[i]).collect();
    let mut model = vec![
        judge("quasi-static", qs),
        judge("quasi-static, paper-literal", literal),
    ];
    model.extend(per_mode(modes, |m| {
        let ratios = idx
            .iter()
            .map(|&i| Ok(steady_mean(m.at(i, REF_SW)?, |c| c.eps_ap) / theory.points[i].0.eps_s))
            .collect::<Result<_, String>>()?;
        Ok(judge(m.name, ratios))
    }));
    claim(
        "eps-ap",
        "the strain at the anchor point decays as eps_S exp(-c mu+/0.9) (s/w = 0.5)",
        "eq. (3.11), fig. 6c",
        "eps_AP = eps_S exp(-c mu+/c_bar), c_bar = 0.9, fitted to the numerical solution of (3.5)",
        model,
        "the quasi-static profile solves (3.5) with the project's corrections (docs/model.md §9), 0 in \
         a locked core; the dynamic value is at the end of the cold phase; c with eps_S > 0 only"
            .into(),
    )
}

fn durations(s: &Scenario, modes: &[ModeRuns]) -> Claim {
    // the phase durations of a square schedule (None for another waveform)
    let input = |key: &str| match s.get(key) {
        Ok(Some(crate::scenario::Value::Number(x))) => x,
        _ => f64::NAN,
    };
    let (t_cold, t_hot) = (input("schedule.t_cold"), input("schedule.t_hot"));
    // the protocol's swell fraction f (its default when the scenario runs the fixed schedule)
    let f = s
        .with(&[(
            "schedule.mode",
            crate::scenario::Value::Text("protocol".into()),
        )])
        .ok()
        .and_then(|p| p.schedule.protocol.map(|p| p.swell_fraction))
        .unwrap_or(f64::NAN);
    let tau = s.kinetics.tau_swell;
    let model = modes
        .iter()
        .map(|m| match &m.durations {
            None => value(
                m.name,
                format!(
                    "inputs: t_cold = {} min, t_hot = {} min",
                    crate::format::shortest(t_cold / 60.0),
                    crate::format::shortest(t_hot / 60.0)
                ),
                vec![q("t_cold", t_cold, "s"), q("t_hot", t_hot, "s")],
                Verdict::NotTestable,
                "the phase durations are the scenario's inputs under this mode, not results".into(),
            ),
            Some(d) => durations_value(m.name, d),
        })
        .collect();
    claim(
        "durations",
        "expansion takes about 2 min and retraction about 6 min",
        "§2.2",
        "\"the expansion time was on the order of 2 min, while the retraction stage was slower, on the order of 6 min\"",
        model,
        format!(
            "a measured duration is partly circular under fitted relaxation times: the protocol's \
             cold phase is set by f and the fitted tau_swell (a freely relaxing gel reaches \
             dL/dt = f max dL/dt after ln(1/f) tau_swell = {:.1} min at f = {}, tau_swell = {} s), \
             so agreement would not test the kinetics",
            (1.0 / f).ln() * tau / 60.0,
            crate::format::shortest(f),
            crate::format::shortest(tau)
        ),
    )
}

/// The measured durations (cold, hot) \[s\] of cycles 2..n against "on the order of" 2 and 6
/// min: each mean within a factor [`ORDER_FACTOR`].
pub(super) fn durations_value(mode: &str, d: &[(f64, f64)]) -> ModelValue {
    let steady: Vec<(f64, f64)> = d.iter().skip(1).copied().collect();
    let n = steady.len().max(1) as f64;
    let cold = steady.iter().map(|x| x.0).sum::<f64>() / n;
    let hot = steady.iter().map(|x| x.1).sum::<f64>() / n;
    let near = |x: f64, target: f64| x / target <= ORDER_FACTOR && target / x <= ORDER_FACTOR;
    let ok = !steady.is_empty() && near(cold, 120.0) && near(hot, 360.0);
    value(
        mode,
        format!(
            "cold {:.1} min, hot {:.1} min (cycles 2..n)",
            cold / 60.0,
            hot / 60.0
        ),
        vec![
            q("mean cold phase", cold, "s"),
            q("mean hot phase", hot, "s"),
        ],
        Verdict::of(ok),
        format!(
            "each mean within a factor {ORDER_FACTOR} of 2 min and 6 min: {}",
            yes(ok)
        ),
    )
}

fn return_to_l0(modes: &[ModeRuns]) -> Claim {
    let model = per_mode(modes, |m| {
        let mut worst: f64 = 0.0;
        let mut at_ref = f64::NAN;
        for i in 0..m.grid.len() {
            let r = m.at(i, REF_SW)?;
            let l0 = r.derived.reference_length_m;
            for c in r.cycles.iter().skip(1) {
                let dev = c.length_m / l0 - 1.0;
                if dev.abs() > worst.abs() || dev.is_nan() {
                    worst = dev;
                }
            }
            if i == REF_C {
                at_ref = steady_mean(r, |c| Some(c.length_m / l0 - 1.0));
            }
        }
        let ok = worst.abs() <= LENGTH_RTOL;
        Ok(value(
            m.name,
            format!(
                "cycle-end length {} of L0 at c = 0.67 (worst over c: {})",
                crate::format::percent(Some(at_ref)),
                crate::format::percent(Some(worst))
            ),
            vec![
                q("mean cycle-end L/L0 - 1 at c = 0.67", at_ref, "1"),
                q("L/L0 - 1 farthest from 0", worst, "1"),
            ],
            Verdict::of(ok),
            format!(
                "every cycle end after the first within {} % of L0 (s/w = 0.5, every c): {}",
                LENGTH_RTOL * 100.0,
                yes(ok)
            ),
        ))
    });
    claim(
        "return-to-l0",
        "the contraction returns the particle to its original length",
        "§2.2",
        "\"the particle reached ... its original unswollen length during the contraction stage\"",
        model,
        "at chi_hot = 0.55 (a free choice, docs/validation.md) a fixed hot phase shrinks the gel past \
         L0; a schedule that ends the hot phase at L0 meets this by construction"
            .into(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn optimum(c: Option<f64>) -> Optimum {
        Optimum {
            model: crate::compare::optimum::StepModel::Dynamic,
            confinement: c,
            step_m: c.map(|_| 3e-3),
            tolerance: 1e-2,
            interval: (0.05, 1.0),
            evaluations: 18,
            note: None,
        }
    }

    /// fig. 8b's trend: each c* below the previous by more than the search tolerance; a
    /// missing optimum (no crawling anywhere) or a difference within the tolerance is not a
    /// decrease.
    #[test]
    fn cstar_trend_rule() {
        let of = |cs: &[Option<f64>]| {
            let o: Vec<Optimum> = cs.iter().map(|&c| optimum(c)).collect();
            trend_value("m", &o, 2).verdict
        };
        assert_eq!(of(&[Some(0.6), Some(0.5), Some(0.4)]), Verdict::Agrees);
        assert_eq!(
            of(&[Some(0.07), Some(0.12), Some(0.45)]),
            Verdict::Disagrees
        );
        assert_eq!(of(&[Some(0.6), Some(0.595), Some(0.4)]), Verdict::Disagrees);
        assert_eq!(of(&[None, Some(0.5), Some(0.4)]), Verdict::Disagrees);
        // the optimum's window [0.2, 0.5] widened by the tolerance
        assert_eq!(
            cstar_value("m", &optimum(Some(0.505)), 2).verdict,
            Verdict::Agrees
        );
        assert_eq!(
            cstar_value("m", &optimum(Some(0.52)), 2).verdict,
            Verdict::Disagrees
        );
        assert_eq!(
            cstar_value("m", &optimum(None), 2).verdict,
            Verdict::Disagrees
        );
    }

    /// The rule the protocol mode's measured durations meet: the mean of cycles 2..n within a
    /// factor 2 of 2 min and 6 min (the first cycle, from the reference state, is left out).
    #[test]
    fn durations_rule() {
        let paper = [(120.0, 360.0); 4];
        assert_eq!(durations_value("m", &paper).verdict, Verdict::Agrees);
        // a first cycle far off does not count
        let first_off = [(1000.0, 10.0), (130.0, 300.0), (110.0, 400.0)];
        assert_eq!(durations_value("m", &first_off).verdict, Verdict::Agrees);
        // factor 2 is the edge: 59 s is off, 61 s on
        assert_eq!(
            durations_value("m", &[(0.0, 0.0), (59.0, 360.0)]).verdict,
            Verdict::Disagrees
        );
        assert_eq!(
            durations_value("m", &[(0.0, 0.0), (61.0, 360.0)]).verdict,
            Verdict::Agrees
        );
        assert_eq!(
            durations_value("m", &[(0.0, 0.0), (120.0, 800.0)]).verdict,
            Verdict::Disagrees
        );
        // one cycle only: nothing steady to judge
        assert_eq!(
            durations_value("m", &[(120.0, 360.0)]).verdict,
            Verdict::Disagrees
        );
    }

    #[test]
    fn a_missing_alpha_fails_the_band_instead_of_vanishing() {
        // f64::max(0.01, NaN) is 0.01: the rule would pass with a point that has no alpha
        let worst = [0.01, f64::NAN, 0.02]
            .into_iter()
            .fold(f64::NEG_INFINITY, max_or_nan);
        // and the rule `worst <= ALPHA_TOL` is then false
        assert!(worst.is_nan() && worst.partial_cmp(&ALPHA_TOL).is_none());
        let worst = [0.01, 0.03, 0.02]
            .into_iter()
            .fold(f64::NEG_INFINITY, max_or_nan);
        assert_eq!(worst, 0.03);
    }
}
