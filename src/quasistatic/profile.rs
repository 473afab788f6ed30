//! The numerical quasi-static swollen profile (paper eqs. 3.1-3.5, docs/model.md §9).
//!
//! At the end of a long cold phase every slice carries its equilibrium stress, S = s_eq(phi),
//! and the whole gel slides except at the anchor point (AP): behind it (X < X_AP) the material
//! moved backward, so the wall pushes it forward with mu- p_n; in front of it the material moved
//! forward and the wall pulls it back with mu+ p_n. With F = A S the axial force (A = pi R^2 in
//! contact) the force balance dF/dX + 2 pi R lambda tau_w = 0 becomes, in the reference
//! distance xi from either free end (xi = X behind the AP, xi = L0 - X in front),
//!
//!   dS/dxi = -(2/R) lambda(phi) mu p_n(phi),   i.e.   dphi/dxi = (2/R) mu lambda p_n / |s_eq'|,
//!
//! with mu = mu- from the back end and mu+ from the front end, and S = 0 (phi = phi_S) at both
//! ends. The whole stroke stays on the wall (phi_S < phi <= phi0 <= phi_c), so A is constant.
//! This is the paper's (3.5)/(B4) with two differences, both following the dynamic model: the
//! stretch lambda = phi0/phi relative to the reference state multiplies the friction (the
//! paper's (B2) writes phi_c/phi, a stretch relative to the touching state), and p_n keeps the
//! factor phi_c^(1/3) of (3.4) that the printed (3.5) drops. Friction makes both branches
//! compressive (S < 0, so phi > phi_S) toward the AP, which sits where the two stresses meet
//! (continuity of S).
//!
//! A consequence worth knowing: with constant coefficients both branches solve the same
//! autonomous ODE, phi = Phi(mu xi), so S is continuous where mu- X_AP = mu+ (L0 - X_AP), which
//! is exactly (3.6) whatever the non-uniform normal pressure. The integration is nevertheless
//! done branch by branch with a root find, as the paper describes, so that position-dependent
//! coefficients would need no change.
//!
//! The single-AP profile needs strain >= 0 (phi <= phi0) everywhere: material that moved
//! backward must have swollen. If a branch reaches phi0 after a sliding length l- (back) or
//! l+ (front) and l- + l+ < L0, the two sliding zones never meet: the core between them cannot
//! swell (its friction holds more than swelling can push) and stays at the reference state. The
//! particle is friction-locked and its quasi-static step is zero.

use super::ode::{self, OdeError, OdeSolution, Tolerances};
use super::{Reading, Swelling};
use crate::geometry::Confined;
use crate::optim1d::brent_root;
use serde::Serialize;

/// Which quasi-static state the stroke ends in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// One anchor point, the whole gel swollen: the crawler steps.
    Crawls,
    /// Sliding end zones l-, l+ and a stuck core at the reference state: no step.
    Locked,
    /// phi_S >= phi0: the gel does not swell when cold (no stroke, step 0; e.g. a channel
    /// narrower than the dry radius, c = 1 in the paper's set-up).
    NoSwelling,
}

impl Regime {
    pub fn is_locked(self) -> bool {
        self == Regime::Locked
    }

    pub fn name(self) -> &'static str {
        match self {
            Regime::Crawls => "crawls",
            Regime::Locked => "locked",
            Regime::NoSwelling => "no swell",
        }
    }
}

/// Branches are followed to this many reference lengths before l+- is declared unbounded (the
/// sliding length diverges as c -> 0, where p_n(phi0) -> 0).
const MAX_SLIDING_LENGTHS: f64 = 1e3;

/// The quasi-static end-of-stroke state and what the paper's kinematics make of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuasiStatic {
    pub regime: Regime,
    pub confinement: f64,
    pub mu_plus: f64,
    pub mu_minus: f64,
    pub reference_length_m: f64,
    pub phi0: f64,
    pub phi_s: f64,
    /// Strain at the free ends, eps_S = phi0/phi_S - 1.
    pub eps_s: f64,
    /// Reference position of the anchor: the AP when crawling, the middle of the stuck core
    /// when locked \[m\].
    pub x_ap_m: Option<f64>,
    /// alpha = 1 - 2 X_AP/L0 (3.6) of that anchor.
    pub alpha: Option<f64>,
    /// Strain and axial stress at the anchor (0 and s_eq(phi0) in a locked core).
    pub eps_ap: Option<f64>,
    pub stress_ap_pa: Option<f64>,
    /// Mean strain between the swelling AP and its mirror image L0 - X_AP (the effective domain
    /// of fig. 6a, length |alpha| L0).
    pub eps_bar: Option<f64>,
    /// Mean strain over the whole particle.
    pub eps_mean: Option<f64>,
    /// Step of the paper's kinematics (3.8): alpha L0 eps_bar \[m\]; 0 when locked or not
    /// swelling.
    pub step_m: Option<f64>,
    /// Reference length from the back / front end over which a branch stays swollen
    /// (phi < phi0); None when longer than 1000 L0 (practically unbounded) \[m\].
    pub l_minus_m: Option<f64>,
    pub l_plus_m: Option<f64>,
    /// L0 - (l- + l+): negative = crawls (by that much length to spare), positive = locked.
    pub locking_margin_m: Option<f64>,
    #[serde(skip)]
    geom: Confined,
    #[serde(skip)]
    back: Option<OdeSolution<2>>,
    #[serde(skip)]
    front: Option<OdeSolution<2>>,
}

/// One branch, integrated from a free end with friction coefficient `mu`: the state is
/// (phi, Q) with Q(xi) = integral of the strain over [0, xi]. Stops where phi reaches phi0.
/// Under [`Reading::PaperLiteral`] the friction term is the printed (3.5)/(B 4)'s,
/// (2 mu G / 3R) ((phi_c/phi)^2 - 1): the stretch phi_c/phi of (B 2) and p_n of (3.4) without
/// its factor phi_c^(1/3) (docs/model.md §12 items 8 and 9, taken literally); the strain Q
/// integrates is (3.7)'s phi0/phi - 1 in both readings.
pub fn branch(sw: &Swelling, mu: f64, xi_max: f64) -> Result<OdeSolution<2>, OdeError> {
    let (gel, mix, geom) = (sw.gel, sw.mix, *sw.geom());
    let radius = geom.channel_radius;
    let literal = sw.reading == Reading::PaperLiteral;
    let rhs = move |_: f64, y: &[f64; 2]| {
        let phi = y[0];
        if !(phi > 0.0 && phi < 1.0) {
            return [f64::NAN; 2]; // outside the material's domain: the step is rejected
        }
        let (p_n, lambda) = match literal {
            true => (
                gel.normal_pressure(phi).0 / geom.phi_c_cbrt,
                geom.phi_c / phi,
            ),
            false => (gel.normal_pressure(phi).0, geom.lambda(phi)),
        };
        let strain = geom.lambda(phi) - 1.0;
        let (_, ds) = gel.stress(&mix, phi);
        [2.0 * mu * lambda * p_n / (radius * -ds), strain]
    };
    let phi0 = geom.phi0;
    ode::integrate(
        rhs,
        0.0,
        [sw.phi_s, 0.0],
        xi_max,
        &Tolerances::default(),
        |y| y[0] - phi0,
    )
}

/// Sliding length of a branch: where it reaches phi0 (strain 0), if within `xi_max`.
fn sliding_length(tr: &OdeSolution<2>) -> Option<f64> {
    tr.event.then(|| tr.end())
}

/// Reference lengths l- and l+ over which the back and front branches stay swollen (both 0
/// when the gel does not swell at all).
pub fn sliding_lengths(sw: &Swelling) -> Result<(Option<f64>, Option<f64>), OdeError> {
    if sw.phi_s >= sw.geom().phi0 {
        return Ok((Some(0.0), Some(0.0)));
    }
    let xi_max = MAX_SLIDING_LENGTHS * sw.reference_length();
    Ok((
        sliding_length(&branch(sw, sw.mu_minus, xi_max)?),
        sliding_length(&branch(sw, sw.mu_plus, xi_max)?),
    ))
}

impl QuasiStatic {
    /// Solve the quasi-static stroke of one gel and channel.
    pub fn solve(sw: &Swelling) -> Result<QuasiStatic, OdeError> {
        let l0 = sw.reference_length();
        let mut q = QuasiStatic::empty(sw);
        if sw.phi_s >= sw.geom().phi0 {
            // nothing swells, nothing slides: no stroke (and no sliding zones to report)
            q.step_m = Some(0.0);
            return Ok(q);
        }
        let xi_max = MAX_SLIDING_LENGTHS * l0;
        let back = branch(sw, sw.mu_minus, xi_max)?;
        let front = branch(sw, sw.mu_plus, xi_max)?;
        let (lm, lp) = (sliding_length(&back), sliding_length(&front));
        q.l_minus_m = lm;
        q.l_plus_m = lp;
        q.locking_margin_m = lm.zip(lp).map(|(a, b)| l0 - (a + b));
        q.back = Some(back);
        q.front = Some(front);
        match q.locking_margin_m {
            Some(m) if m > 0.0 => q.finish_locked(sw),
            _ => q.finish_crawling(sw),
        }
        Ok(q)
    }

    fn empty(sw: &Swelling) -> QuasiStatic {
        let g = sw.geom();
        QuasiStatic {
            regime: Regime::NoSwelling,
            confinement: g.c,
            mu_plus: sw.mu_plus,
            mu_minus: sw.mu_minus,
            reference_length_m: g.reference_length,
            phi0: g.phi0,
            phi_s: sw.phi_s,
            eps_s: sw.eps_s(),
            x_ap_m: None,
            alpha: None,
            eps_ap: None,
            stress_ap_pa: None,
            eps_bar: None,
            eps_mean: None,
            step_m: None,
            l_minus_m: None,
            l_plus_m: None,
            locking_margin_m: None,
            geom: *g,
            back: None,
            front: None,
        }
    }

    fn branches(&self) -> (&OdeSolution<2>, &OdeSolution<2>) {
        let b = self
            .back
            .as_ref()
            .expect("branches are set before finishing");
        let f = self
            .front
            .as_ref()
            .expect("branches are set before finishing");
        (b, f)
    }

    /// Single AP: where the compressive stresses of the two branches meet. Each branch is
    /// valid only while it stays swollen (xi <= l), so the AP lies in
    /// [max(0, L0 - l+), min(L0, l-)]; there h(X) = S_back(X) - S_front(X) goes from >= 0 to
    /// <= 0 (S falls monotonically along each branch), a valid bracket.
    fn anchor_point(&self, sw: &Swelling) -> f64 {
        let l0 = self.reference_length_m;
        let (back, front) = self.branches();
        let stress = |phi: f64| sw.gel.stress(&sw.mix, phi).0;
        let h = |x: f64| stress(back.at(x)[0]) - stress(front.at(l0 - x)[0]);
        let lo = (l0 - self.l_plus_m.unwrap_or(f64::INFINITY)).max(0.0);
        let hi = self.l_minus_m.unwrap_or(f64::INFINITY).min(l0);
        brent_root(h, lo, hi, 1e-12 * l0).unwrap_or(0.5 * (lo + hi))
    }

    /// Integral of the strain over the effective domain of fig. 6a, between X_AP and its mirror
    /// image L0 - X_AP: it lies inside the longer branch, whose quadrature Q gives it directly.
    fn strain_between_anchor_points(&self, x_ap: f64) -> f64 {
        let l0 = self.reference_length_m;
        let (back, front) = self.branches();
        let (a, b) = (x_ap.min(l0 - x_ap), x_ap.max(l0 - x_ap));
        if x_ap <= 0.5 * l0 {
            front.at(l0 - a)[1] - front.at(l0 - b)[1]
        } else {
            back.at(b)[1] - back.at(a)[1]
        }
    }

    fn finish_crawling(&mut self, sw: &Swelling) {
        let l0 = self.reference_length_m;
        let x_ap = self.anchor_point(sw);
        let (back, front) = self.branches();
        let phi_ap = back.at(x_ap)[0];
        let eps_ap = self.geom.lambda(phi_ap) - 1.0;
        let total = back.at(x_ap)[1] + front.at(l0 - x_ap)[1];
        let zone = (l0 - 2.0 * x_ap).abs(); // |alpha| L0
        let eps_bar = if zone > 1e-12 * l0 {
            self.strain_between_anchor_points(x_ap) / zone
        } else {
            eps_ap
        };
        let alpha = 1.0 - 2.0 * x_ap / l0;
        self.regime = Regime::Crawls;
        self.x_ap_m = Some(x_ap);
        self.alpha = Some(alpha);
        self.eps_ap = Some(eps_ap);
        self.stress_ap_pa = Some(sw.gel.stress(&sw.mix, phi_ap).0);
        self.eps_bar = Some(eps_bar);
        self.eps_mean = Some(total / l0);
        self.step_m = Some(alpha * l0 * eps_bar); // (3.8)
    }

    /// Locked: end zones [0, l-] and [L0 - l+, L0] swollen, the core at phi0. The stuck core
    /// plays the AP's role; its middle is reported as the anchor.
    fn finish_locked(&mut self, sw: &Swelling) {
        let l0 = self.reference_length_m;
        let (lm, lp) = (
            self.l_minus_m.expect("locked has both lengths"),
            self.l_plus_m.expect("locked has both lengths"),
        );
        let (back, front) = self.branches();
        let total = back.at(lm)[1] + front.at(lp)[1];
        let x_mid = 0.5 * (lm + l0 - lp);
        self.regime = Regime::Locked;
        self.x_ap_m = Some(x_mid);
        self.alpha = Some(1.0 - 2.0 * x_mid / l0);
        self.eps_ap = Some(0.0);
        self.stress_ap_pa = Some(sw.gel.stress(&sw.mix, self.phi0).0);
        self.eps_bar = Some(0.0);
        self.eps_mean = Some(total / l0);
        self.step_m = Some(0.0);
    }

    /// Strain eps(X) = lambda(phi(X)) - 1 (3.7) at reference position X in [0, L0].
    /// None when the gel does not swell ([`Regime::NoSwelling`]).
    pub fn strain_at(&self, x: f64) -> Option<f64> {
        let l0 = self.reference_length_m;
        let x = x.clamp(0.0, l0);
        let phi = match self.regime {
            Regime::NoSwelling => return None,
            Regime::Crawls => {
                let (back, front) = self.branches();
                if x <= self.x_ap_m? {
                    back.at(x)[0]
                } else {
                    front.at(l0 - x)[0]
                }
            }
            Regime::Locked => {
                let (back, front) = self.branches();
                if x <= self.l_minus_m? {
                    back.at(x)[0]
                } else if x >= l0 - self.l_plus_m? {
                    front.at(l0 - x)[0]
                } else {
                    self.phi0
                }
            }
        };
        Some(self.geom.lambda(phi) - 1.0)
    }
}
