//! Friction locking as a design rule (docs/model.md §9): the largest particle, friction or
//! confinement that still crawls, and the smallest ratchet asymmetry that does.
//!
//! A particle crawls while the sliding zones from its two ends meet, i.e. while the locking
//! margin L0 - (l- + l+) is negative (see [`super::profile`]). Each threshold below is the root
//! of that margin in one design variable.

use super::Swelling;
use super::profile::sliding_lengths;
use crate::friction::{ratchet_coefficients, ratchet_max_s_over_w};
use crate::optim1d::brent_root;
use crate::scenario::{Confinement, FrictionLaw, Scenario};
use serde::Serialize;

/// Locking margin L0 - (l- + l+) \[m\]: negative = crawls, positive = locked. None when a
/// sliding length is unbounded (the particle cannot lock) or the integration failed.
pub fn locking_margin(sw: &Swelling) -> Option<f64> {
    let (lm, lp) = sliding_lengths(sw).ok()?;
    Some(sw.reference_length() - (lm? + lp?))
}

/// The margin as a plain number for root finding: an unbounded sliding length counts as a
/// very negative margin (safely crawling), a failed integration as NaN.
fn margin_value(sw: &Swelling) -> f64 {
    match sliding_lengths(sw) {
        Ok((Some(a), Some(b))) => sw.reference_length() - (a + b),
        Ok(_) => -1e3 * sw.reference_length(),
        Err(_) => f64::NAN,
    }
}

/// The longest particle that still crawls.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriticalLength {
    /// L0 at which l- + l+ = L0 \[m\].
    pub reference_length_m: f64,
    /// The dry length giving that L0 through (3.9): L_d = L0 R_d / (R (1+c)^3) \[m\].
    pub dry_length_m: f64,
}

/// Largest particle length that still crawls. The sliding lengths l+- depend on the gel, the
/// channel and the friction but not on L0 (the force balance is local), so the root of the
/// margin in L0 is explicit: L0_max = l- + l+. None when a sliding length is unbounded.
pub fn critical_length(sw: &Swelling) -> Option<CriticalLength> {
    let (lm, lp) = sliding_lengths(sw).ok()?;
    let l0 = lm? + lp?;
    let g = sw.geom();
    Some(CriticalLength {
        reference_length_m: l0,
        dry_length_m: l0 * g.dry_radius / (g.channel_radius * (1.0 + g.c).powi(3)),
    })
}

/// Largest factor k by which both friction coefficients can be multiplied (k mu+, k mu-) with
/// the particle still crawling: the root of the margin in ln k on [1e-3, 1e3]. Values above 1
/// are the safety factor on friction. None when there is no threshold in that range.
pub fn critical_friction_scale(sw: &Swelling) -> Option<f64> {
    let margin = |ln_k: f64| {
        let k = ln_k.exp();
        margin_value(&sw.with_friction(k * sw.mu_plus, k * sw.mu_minus))
    };
    let k = brent_root(margin, 1e-3f64.ln(), 1e3f64.ln(), 1e-10)?;
    Some(k.exp())
}

/// Smallest ratchet asymmetry s/w that does not lock, searched on [0, s_max) where s_max makes
/// mu+ vanish ([`ratchet_max_s_over_w`]). Raising s/w lowers mu+ faster than it raises mu- in
/// 1/mu+ + 1/mu-, so the margin falls monotonically with s/w. Some(0) when even symmetric
/// ridges do not lock (a symmetric channel still gives no step: alpha = 0); None when no s/w
/// unlocks it, or the friction law is not the ratchet law. s/w enters only through mu+- (4.1),
/// so the physics is resolved once and each root step changes only the two coefficients.
pub fn critical_s_over_w(s: &Scenario) -> Option<f64> {
    critical_s_over_w_of(&Swelling::new(s), &s.friction.law)
}

/// [`critical_s_over_w`] of a resolved swelling stroke `sw` whose friction follows `law`.
pub fn critical_s_over_w_of(sw: &Swelling, law: &FrictionLaw) -> Option<f64> {
    let FrictionLaw::Ratchet {
        mu_inf,
        mu_bar,
        b,
        c0,
        ..
    } = *law
    else {
        return None;
    };
    let c = sw.geom().c;
    let s_max = ratchet_max_s_over_w(mu_inf, mu_bar, b, c0, c);
    let margin = |x: f64| {
        let (mu_plus, mu_minus) = ratchet_coefficients(mu_inf, mu_bar, b, c0, x, c);
        margin_value(&sw.with_friction(mu_plus, mu_minus))
    };
    if margin(0.0) <= 0.0 {
        return Some(0.0);
    }
    brent_root(margin, 0.0, 0.999 * s_max, 1e-10)
}

/// The scenario at confinement c (channel radius R_0/(1+c)).
pub fn with_confinement(s: &Scenario, c: f64) -> Scenario {
    let mut s = s.clone();
    s.geometry.confinement = Confinement::Ratio(c);
    s
}

/// Largest confinement below which the particle never locks: scanning c upward from 0 (where
/// p_n -> 0 and the sliding lengths diverge) to `c_max` in 64 steps, the first zero of the
/// margin, refined by Brent to 1e-8. Confinement lengthens L0 (3.9) and raises p_n and mu+-
/// (4.2), all in favour of locking. None when it does not lock up to `c_max`.
pub fn critical_confinement(s: &Scenario, c_max: f64) -> Option<f64> {
    let margin = |c: f64| margin_value(&Swelling::new(&with_confinement(s, c)));
    let n = 64;
    let mut prev = 1e-4;
    for i in 1..=n {
        let c = c_max * i as f64 / n as f64;
        if margin(c) > 0.0 {
            return brent_root(margin, prev, c, 1e-8);
        }
        prev = c;
    }
    None
}
