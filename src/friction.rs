//! Friction with the ratcheted wall: the paper's asymmetric Coulomb law (section 3, appendix B)
//! regularised for stick–slip, plus a small lubrication drag.
//!
//! Wall shear stress at a point sliding with velocity v:
//!   tau_w(v) = -p_n mu(v) v / sqrt(v^2 + v_eps^2) - (eta_w / h_lub) v,
//! mu = mu_plus forward (v > 0), mu_minus backward. The hard switch of mu at v = 0 is kept (it
//! is the paper's model); tau_w is continuous there, only its slope jumps. Every velocity solve
//! goes through the convex dissipation potential below, whose minimiser is unique, so the kink
//! costs the line-searched Newton of `model::velocity` nothing but a few iterations.

//!
//! Plain numbers in, plain numbers out (the module does not know the scenario types):
//! [`crate::physics::Physics`] resolves a scenario's friction law to a [`WallLaw`] once, and
//! the scenario's validation uses [`ratchet_coefficients`] and [`ratchet_max_s_over_w`].

/// sign(v) with sign(0) = 0 (f64::signum gives +-1 at +-0).
#[inline]
pub fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Friction coefficients of eqs. (4.1)-(4.2): mu_inf^(+/-) = mu_inf -/+ b (s/w),
/// mu^(+/-) = mu_inf^(+/-) + (mu_bar - mu_inf^(+/-)) exp(-c/c0).
pub fn ratchet_coefficients(
    mu_inf: f64,
    mu_bar: f64,
    b: f64,
    c0: f64,
    s_over_w: f64,
    c: f64,
) -> (f64, f64) {
    let decay = (-c / c0).exp();
    let plus = mu_inf - b * s_over_w;
    let minus = mu_inf + b * s_over_w;
    (
        plus + (mu_bar - plus) * decay,
        minus + (mu_bar - minus) * decay,
    )
}

/// The ratchet asymmetry s/w at which mu_plus of eqs. (4.1)-(4.2) vanishes at confinement c:
/// mu_plus = (mu_inf - b s/w)(1 - decay) + mu_bar decay = 0 with decay = exp(-c/c0), i.e.
/// s/w = (mu_inf (1 - decay) + mu_bar decay) / (b (1 - decay)). Admissible designs have
/// s/w below it. Infinite or NaN when b = 0 or c = 0 (then s/w does not reach mu_plus).
pub fn ratchet_max_s_over_w(mu_inf: f64, mu_bar: f64, b: f64, c0: f64, c: f64) -> f64 {
    let decay = (-c / c0).exp();
    (mu_inf * (1.0 - decay) + mu_bar * decay) / (b * (1.0 - decay))
}

/// The stick law of the wall (docs/friction.md): how the wall holds a node at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stick {
    /// Exact set-valued Coulomb stick: psi(v) = p_n mu(v) |v| + drag v^2 / 2, solved by the
    /// active-set method of `model::coulomb`.
    Exact,
    /// Coulomb friction regularised over the velocity `v_eps` [m/s]:
    /// psi(v) = p_n mu(v) (sqrt(v^2 + v_eps^2) - v_eps) + drag v^2 / 2.
    Regularised { v_eps: f64 },
}

impl Stick {
    /// The law's name in scenario files and results: "exact" or "regularised".
    pub fn name(self) -> &'static str {
        match self {
            Stick::Exact => "exact",
            Stick::Regularised { .. } => "regularised",
        }
    }

    #[inline]
    pub fn is_exact(self) -> bool {
        matches!(self, Stick::Exact)
    }
}

impl std::fmt::Display for Stick {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Serialised as its name (the results' `"stick": "exact"`), v_eps is in the scenario.
impl serde::Serialize for Stick {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// The wall law, with everything resolved to numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLaw {
    pub mu_plus: f64,
    pub mu_minus: f64,
    /// Exact or regularised stick.
    pub stick: Stick,
    /// Lubrication drag coefficient eta_w / h_lub [Pa s / m].
    pub drag: f64,
}

impl WallLaw {
    /// The wall law of friction coefficients mu_plus (forward), mu_minus (backward), stick law
    /// `stick` and a lubricating film of viscosity eta_w [Pa s] and thickness h_lub [m].
    pub fn new(
        mu_plus: f64,
        mu_minus: f64,
        stick: Stick,
        lubrication_viscosity: f64,
        lubrication_gap: f64,
    ) -> WallLaw {
        WallLaw {
            mu_plus,
            mu_minus,
            stick,
            drag: lubrication_viscosity / lubrication_gap,
        }
    }

    /// True under the exact stick law.
    #[inline]
    pub fn exact(&self) -> bool {
        self.stick.is_exact()
    }

    /// The regularisation velocity v_eps [m/s] of the regularised law, 0 for the exact law
    /// (whose potential has no regularisation).
    #[inline]
    pub fn v_eps(&self) -> f64 {
        match self.stick {
            Stick::Exact => 0.0,
            Stick::Regularised { v_eps } => v_eps,
        }
    }

    #[inline]
    fn mu(&self, v: f64) -> f64 {
        if v > 0.0 { self.mu_plus } else { self.mu_minus }
    }

    /// Dissipation potential per unit wall area, its derivative (minus the wall shear stress)
    /// and its curvature at sliding velocity v under normal pressure p_n:
    ///   psi(v) = p_n mu(v) (sqrt(v^2 + v_eps^2) - v_eps) + drag v^2 / 2.
    /// psi is convex and C1 (both branches have zero slope at v = 0).
    ///
    /// For the exact law psi(v) = p_n mu(v) |v| + drag v^2 / 2: the slope returned at v = 0 is the
    /// subgradient 0 and the curvature the drag's (the friction part is piecewise linear).
    #[inline]
    pub fn potential(&self, p_n: f64, v: f64) -> (f64, f64, f64) {
        let Stick::Regularised { v_eps: e } = self.stick else {
            let m = p_n * self.mu(v);
            return (
                m * v.abs() + 0.5 * self.drag * v * v,
                m * sign(v) + self.drag * v,
                self.drag,
            );
        };
        let r = (v * v + e * e).sqrt();
        let m = p_n * self.mu(v);
        (
            m * (r - e) + 0.5 * self.drag * v * v,
            m * v / r + self.drag * v,
            m * e * e / (r * r * r) + self.drag,
        )
    }

    /// The friction part of a node's terms in the velocity solve, from its friction capacities
    /// `cap_plus` = a p_n mu_plus and `cap_minus` = a p_n mu_minus (a the node's wall area; the
    /// drag is added by the caller): the potential a p_n mu (sqrt(v^2 + v_eps^2) - v_eps), its
    /// slope, its curvature and the majoriser excess a p_n mu / sqrt(v^2 + v_eps^2) - curvature,
    /// sharing one square root and one division (the inner loop of the velocity solve).
    /// The caller passes the regularised law's [`Self::v_eps`], read once outside its loop.
    #[inline]
    pub fn node_terms(v_eps: f64, cap_plus: f64, cap_minus: f64, v: f64) -> (f64, f64, f64, f64) {
        let e = v_eps;
        let r = (v * v + e * e).sqrt();
        let cap = if v > 0.0 { cap_plus } else { cap_minus };
        let inv_r = 1.0 / r;
        let w = cap * inv_r;
        let curv = w * (e * inv_r) * (e * inv_r);
        (cap * (r - e), w * v, curv, w - curv)
    }

    /// d psi'/d p_n = mu(v) v / sqrt(v^2 + v_eps^2): how the friction force per area grows with
    /// the normal pressure.
    #[inline]
    pub fn slope_per_pressure(&self, v: f64) -> f64 {
        let Stick::Regularised { v_eps: e } = self.stick else {
            return self.mu(v) * sign(v);
        };
        self.mu(v) * v / (v * v + e * e).sqrt()
    }

    /// Wall shear stress on the gel tau_w(v) (the force per area the wall exerts, along +x).
    #[inline]
    pub fn shear(&self, p_n: f64, v: f64) -> f64 {
        -self.potential(p_n, v).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_coefficients() {
        // c = 0.67, s/w = 0.5 with mu_inf = 0.89, mu_bar = 1: exp(-0.67/0.1748) = 0.02164,
        // mu_inf+ = 0.89 - 1.453*0.5 = 0.1635, mu+ = 0.1635 + 0.8365*0.02164 = 0.1816.
        let (p, m) = ratchet_coefficients(0.89, 1.0, 1.453, 0.1748, 0.5, 0.67);
        assert!((p - 0.18160).abs() < 2e-4, "{p}");
        assert!((m - 1.60317).abs() < 2e-4, "{m}");
        let (p, m) = ratchet_coefficients(0.89, 1.0, 1.453, 0.1748, 0.0, 0.67);
        assert_eq!(p, m);
    }

    #[test]
    fn potential_derivatives() {
        let w = WallLaw {
            mu_plus: 0.2,
            mu_minus: 1.6,
            stick: Stick::Regularised { v_eps: 1e-8 },
            drag: 1e3,
        };
        for v in [-3e-6f64, -2e-8, 1e-9, 5e-8, 4e-6] {
            let h = 1e-4 * v.abs();
            let (_, d, c) = w.potential(1e4, v);
            let fd = (w.potential(1e4, v + h).0 - w.potential(1e4, v - h).0) / (2.0 * h);
            assert!((fd / d - 1.0).abs() < 1e-6);
            let fd2 = (w.potential(1e4, v + h).1 - w.potential(1e4, v - h).1) / (2.0 * h);
            assert!((fd2 / c - 1.0).abs() < 1e-5);
            // the velocity solve's fused terms (drag added separately)
            let (psi, slope, curv, excess) =
                WallLaw::node_terms(w.v_eps(), 1e4 * w.mu_plus, 1e4 * w.mu_minus, v);
            let (psi0, ..) = w.potential(1e4, v);
            let psi = psi + 0.5 * w.drag * v * v;
            let (slope, curv) = (slope + w.drag * v, curv + w.drag);
            assert!((psi / psi0 - 1.0).abs() < 1e-12);
            assert!((slope / d - 1.0).abs() < 1e-12 && (curv / c - 1.0).abs() < 1e-12);
            assert!(excess >= 0.0);
        }
    }
}
