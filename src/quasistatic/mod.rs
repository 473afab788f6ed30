//! The paper's quasi-static theory of one swelling stroke (Vernerey & Shen 2017, section 3;
//! docs/model.md §9), the reference the dynamic simulation is compared with.
//!
//! Two versions of the theory:
//! * [`closed_form`](mod@closed_form): the paper's closed-form step, eqs. (3.6)-(3.11) with friction (4.1)-(4.2);
//! * [`profile`]: the swollen profile obtained by integrating the force balance (3.1) with
//!   s_eq(phi) = S (eq. 3.5) from both free ends, the anchor point placed by continuity of the
//!   axial stress, and the friction-locked profile when the single-AP one does not exist.
//!
//! Each under one of two readings of the paper's equations ([`reading`]): corrected (the
//! default, docs/model.md §12's typo fixes) or paper-literal (as printed where usable).
//!
//! On top of them: the locking design rules ([`design`]); [`ode`] and [`crate::optim1d`] are the
//! small numerical tools they use. The optimal confinement c* over the three models of the step
//! (closed form, quasi-static, dynamic) is a driver, [`crate::compare::optimum`].
//!
//! Both versions describe the end of a long cold phase starting from the reference state
//! (phi = phi0 everywhere) and, like the paper, take the shrinking stroke as the mirror image of
//! the swelling one.

pub mod closed_form;
pub mod design;
pub mod ode;
pub mod profile;
pub mod reading;

pub use closed_form::{C_BAR, ClosedForm, closed_form};
pub use design::{
    CriticalLength, critical_confinement, critical_friction_scale, critical_length,
    critical_s_over_w, critical_s_over_w_of, locking_margin,
};
pub use profile::{QuasiStatic, Regime};
pub use reading::{EpsAp, Reading, Theory, eps_ap, optimum_confinement};

use crate::geometry::Confined;
use crate::material::{Gel, Mixing};
use crate::physics::Physics;
use crate::scenario::Scenario;

/// Everything the quasi-static theory needs from a scenario: the gel in its channel at the cold
/// temperature, the two friction coefficients and the free swollen state phi_S.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swelling {
    pub gel: Gel,
    /// Mixing law at the cold (swelling) temperature.
    pub mix: Mixing,
    /// The coldest bath temperature of the schedule \[K\].
    pub temperature: f64,
    /// Forward and backward friction coefficients (4.1)-(4.2) (or as given).
    pub mu_plus: f64,
    pub mu_minus: f64,
    /// Free-end swollen state: s_eq(phi_S) = 0 at the cold temperature.
    pub phi_s: f64,
    /// Which reading of the paper's equations (docs/model.md §9): it sets L0 (in `gel.geom`)
    /// and the friction term of the profile's (3.5). [`Swelling::read_as`] switches it.
    pub reading: Reading,
}

impl Swelling {
    /// The swelling stroke of a scenario, resolving its physics (see
    /// [`Swelling::from_physics`] when the bundle is at hand).
    pub fn new(s: &Scenario) -> Swelling {
        Swelling::from_physics(&Physics::new(s))
    }

    /// The swelling stroke of resolved physics.
    pub fn from_physics(p: &Physics) -> Swelling {
        Swelling {
            gel: p.gel,
            mix: p.gel.mixing(p.temp_cold),
            temperature: p.temp_cold,
            mu_plus: p.wall.mu_plus,
            mu_minus: p.wall.mu_minus,
            phi_s: p.phi_s,
            reading: Reading::Corrected,
        }
    }

    /// The same stroke under another reading of the paper's equations (docs/model.md §9, the
    /// table of readings). Paper-literal takes appendix A's reference length L0 = L_d R_0/R_d,
    /// which is (3.9)'s L_d R (1 + c)^3/R_d divided by (1 + c)^2 since R_0 = R (1 + c) (2.1);
    /// the profile then integrates the printed (3.5) ([`profile::branch`]).
    pub fn read_as(&self, reading: Reading) -> Swelling {
        let mut out = Swelling { reading, ..*self };
        let g = &mut out.gel.geom;
        let scale = (1.0 + g.c).powi(2);
        match (self.reading, reading) {
            (Reading::Corrected, Reading::PaperLiteral) => g.reference_length /= scale,
            (Reading::PaperLiteral, Reading::Corrected) => g.reference_length *= scale,
            _ => {}
        }
        out
    }

    /// The same gel against other friction coefficients.
    pub fn with_friction(&self, mu_plus: f64, mu_minus: f64) -> Swelling {
        Swelling {
            mu_plus,
            mu_minus,
            ..*self
        }
    }

    pub fn geom(&self) -> &Confined {
        &self.gel.geom
    }

    /// Reference length L0 (3.9) \[m\].
    pub fn reference_length(&self) -> f64 {
        self.gel.geom.reference_length
    }

    /// Free swollen strain eps_S = phi0/phi_S - 1 (text after eq. 3.10): the paper's
    /// in-contact form, which is [`Physics::eps_swollen`] whenever phi_S <= phi_c (the swollen
    /// gel touches the wall, as the theory assumes); kept as the paper writes it.
    pub fn eps_s(&self) -> f64 {
        self.gel.geom.phi0 / self.phi_s - 1.0
    }
}
