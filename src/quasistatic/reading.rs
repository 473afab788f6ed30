//! Two readings of the paper's quasi-static theory, eqs. (3.5)-(3.11) (docs/model.md §9,
//! "Two readings of the theory", and §12, whose typo fixes each reading takes or not).
//!
//! * [`Reading::Corrected`], the project's: L0 from (3.9), the friction of the profile weighted
//!   by the stretch phi0/phi and p_n of (3.4) whole (§12 items 7-9 fixed).
//! * [`Reading::PaperLiteral`]: the equations as printed wherever the printed form is usable:
//!   L0 = L_d R_0/R_d of appendix A (which scales the closed-form step by (1 + c)^-2), and the
//!   profile integrates the printed (3.5)/(B 4): stretch phi_c/phi of (B 2) and p_n without
//!   the factor phi_c^(1/3). What is unusable as printed stays corrected in both (chi phi^2,
//!   the molecular nu, G of (3.3), the consistent ratios of appendix A).
//!
//! On top of them, the two numbers the paper's figures 6c and 8b can be checked with:
//! [`eps_ap`] (the strain at the AP of the numerical profile, fig. 6c) and
//! [`optimum_confinement`] (c* of a model of the step, fig. 8b).

use super::design::with_confinement;
use super::{QuasiStatic, Swelling, closed_form};
use crate::error::{Result, bail};
use crate::optim1d::{Rule, maximise};
use crate::scenario::{FrictionLaw, Scenario};
use serde::Serialize;

/// Which reading of the paper's equations the quasi-static theory uses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reading {
    /// The project's, with the typo fixes of docs/model.md §12 (the default).
    #[default]
    Corrected,
    /// The equations as printed where usable (docs/model.md §9, the table of readings).
    PaperLiteral,
}

impl Reading {
    /// Every reading, in the order the docs list them.
    pub const ALL: [Reading; 2] = [Reading::Corrected, Reading::PaperLiteral];

    /// The name used on the command line and in Python.
    pub fn name(self) -> &'static str {
        match self {
            Reading::Corrected => "corrected",
            Reading::PaperLiteral => "paper-literal",
        }
    }

    pub fn is_corrected(&self) -> bool {
        *self == Reading::Corrected
    }

    /// Parses a reading's name; bad input names the value and the valid choices.
    pub fn parse(text: &str) -> Result<Reading> {
        match Reading::ALL.into_iter().find(|r| r.name() == text) {
            Some(r) => Ok(r),
            None => bail!(
                "reading = {text:?} is not a reading: expected \"corrected\" or \"paper-literal\""
            ),
        }
    }
}

impl std::str::FromStr for Reading {
    type Err = crate::Error;
    fn from_str(s: &str) -> Result<Reading> {
        Reading::parse(s)
    }
}

impl std::fmt::Display for Reading {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which model of the step [`optimum_confinement`] maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Theory {
    /// The closed form (3.6)-(3.11).
    ClosedForm,
    /// The numerical profile, (3.5) integrated from both ends.
    Profile,
}

/// Normalised strain at the AP of the numerical profile, eps_AP / eps_S (the ordinate of the
/// paper's fig. 6c), of the scenario `s` under `reading`, beside the paper's fit (3.11),
/// exp(-c mu+ / c_bar).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EpsAp {
    pub reading: Reading,
    pub confinement: f64,
    pub mu_plus: f64,
    pub mu_minus: f64,
    /// L0 of the reading \[m\].
    pub reference_length_m: f64,
    /// eps_AP / eps_S of the profile (0 when the profile is friction-locked).
    pub normalised: f64,
    /// exp(-c mu+ / c_bar) of (3.11).
    pub fit_3_11: f64,
    pub locked: bool,
}

fn check_unit_interval(key: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if !v.is_finite() || v < lo || v > hi {
        bail!("{key} = {v} is out of range: expected a number in [{lo}, {hi}]");
    }
    Ok(())
}

/// [`EpsAp`] of scenario `s` at confinement `c` (in (0, 1]); bad input when c is out of range or
/// the gel does not swell there (eps_S <= 0), a simulation error when the profile's
/// integration fails.
pub fn eps_ap(reading: Reading, s: &Scenario, c: f64) -> Result<EpsAp> {
    check_unit_interval("geometry.confinement", c, 1e-6, 1.0)?;
    let sw = Swelling::new(&with_confinement(s, c)).read_as(reading);
    let eps_s = sw.eps_s();
    if eps_s.is_nan() || eps_s <= 0.0 {
        bail!(
            "geometry.confinement = {c}: the gel does not swell there (eps_S = {eps_s:.4}), so \
             eps_AP / eps_S is undefined; expected a confinement where eps_S > 0"
        );
    }
    let q = QuasiStatic::solve(&sw)?;
    Ok(EpsAp {
        reading,
        confinement: c,
        mu_plus: sw.mu_plus,
        mu_minus: sw.mu_minus,
        reference_length_m: sw.reference_length(),
        normalised: q.eps_ap.unwrap_or(0.0) / eps_s,
        fit_3_11: (-c * sw.mu_plus / super::C_BAR).exp(),
        locked: q.regime.is_locked(),
    })
}

/// Step per cycle \[m\] of `theory` under `reading` for scenario `s` (NaN when the profile's
/// integration fails; the maximiser never picks it).
pub fn step(theory: Theory, reading: Reading, s: &Scenario) -> f64 {
    let sw = Swelling::new(s).read_as(reading);
    match theory {
        Theory::ClosedForm => closed_form(&sw).step_m,
        Theory::Profile => QuasiStatic::solve(&sw)
            .ok()
            .and_then(|q| q.step_m)
            .unwrap_or(f64::NAN),
    }
}

/// The optimal confinement c* (the argmax of the step over c in [0.05, 1], the green line of the
/// paper's fig. 8b) of `theory` under `reading`, for the scenario `s` with its ratchet set to
/// `s_over_w` (everything else kept). The same search as `compare --optimum` (docs/model.md
/// §9): a scan of 39 points refined by golden section to 1e-4 in c. Bad input when `s` has no
/// ratchet law or `s_over_w` is outside [0, 1); bad input too when the step is nowhere above
/// 0.001 cm (no optimum to report).
pub fn optimum_confinement(
    theory: Theory,
    reading: Reading,
    s: &Scenario,
    s_over_w: f64,
) -> Result<f64> {
    check_unit_interval("friction.s_over_w", s_over_w, 0.0, 0.999)?;
    let mut s = s.clone();
    match &mut s.friction.law {
        FrictionLaw::Ratchet { s_over_w: x, .. } => *x = s_over_w,
        _ => bail!(
            "friction.s_over_w: the scenario gives mu_plus and mu_minus, not the ratchet law \
             (4.1)-(4.2), so the step does not depend on s/w; expected a ratchet scenario"
        ),
    }
    let (lo, hi, n) = (0.05, 1.0, 39);
    let grid: Vec<f64> = (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect();
    let at = |c: f64| step(theory, reading, &with_confinement(&s, c));
    let scan: Vec<f64> = grid.iter().map(|&c| at(c)).collect();
    let best = (0..n)
        .filter(|&i| scan[i].is_finite())
        .max_by(|&a, &b| scan[a].total_cmp(&scan[b]));
    let Some(k) = best.filter(|&k| scan[k] > 1e-5) else {
        bail!(
            "friction.s_over_w = {s_over_w}: no forward step above 0.001 cm for c in [{lo}, {hi}] \
             ({:?}, {reading}), so there is no optimum confinement",
            theory
        );
    };
    let (a, b) = (grid[k.saturating_sub(1)], grid[(k + 1).min(n - 1)]);
    let m = maximise(
        |c| Ok::<_, std::convert::Infallible>(at(c)),
        a,
        b,
        1e-4,
        Rule::Golden,
    )
    .unwrap_or_else(|never| match never {});
    Ok(if m.value >= scan[k] { m.x } else { grid[k] })
}
