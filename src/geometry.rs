//! Geometry of the confined cylinder and the kinematics of one Lagrangian slice.
//!
//! Reference state (paper section 2 and appendix A): a dry cylinder (R_d, L_d) swollen freely to
//! R_0 (phi0 = (R_d/R_0)^3), then pushed into a channel of radius R; c = R_0/R - 1 (2.1).
//!
//! The module takes plain numbers (it does not know the scenario types), so that the scenario's
//! validation can use its formulas without an import cycle; [`crate::physics::Physics`] builds
//! the [`Confined`] of a scenario.

use std::cell::Cell;

/// (c, R) from the confinement c: R = R_0/(1+c) (eq. 2.1).
pub fn channel_of_confinement(reference_radius: f64, c: f64) -> (f64, f64) {
    (c, reference_radius / (1.0 + c))
}

/// (c, R) from the channel radius R: c = R_0/R - 1 (eq. 2.1).
pub fn confinement_of_channel(reference_radius: f64, channel_radius: f64) -> (f64, f64) {
    (reference_radius / channel_radius - 1.0, channel_radius)
}

thread_local! {
    static BUILDS: Cell<u64> = const { Cell::new(0) };
}

/// How many [`Confined`] values [`Confined::new`] has built on the calling thread. Always on:
/// one thread-local increment per build (a few per run, never in the time loop); per thread, so
/// that tests running in parallel and sweep workers do not disturb each other's counts.
pub fn builds_on_this_thread() -> u64 {
    BUILDS.with(Cell::get)
}

/// Derived geometric constants of a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Confined {
    /// Dry radius R_d \[m\].
    pub dry_radius: f64,
    /// Channel radius R \[m\].
    pub channel_radius: f64,
    /// Confinement c = R_0/R - 1 (2.1).
    pub c: f64,
    /// Polymer fraction of the free-swollen reference state, phi0 = (R_d/R_0)^3.
    pub phi0: f64,
    /// Polymer fraction at which a freely swelling gel just touches the wall, (R_d/R)^3 (A3).
    pub phi_c: f64,
    /// Reference length L0 = L_d R (1+c)^3 / R_d (3.9).
    pub reference_length: f64,
    /// phi_c^(1/3) and phi_c^(4/3), precomputed for the stress laws (3.3)-(3.4).
    pub phi_c_cbrt: f64,
    pub phi_c_4_3: f64,
}

impl Confined {
    /// The confined cylinder of dry radius R_d and length L_d, free-swollen radius R_0, in a
    /// channel given as (c, R) (see [`channel_of_confinement`], [`confinement_of_channel`]).
    pub fn new(
        dry_radius: f64,
        dry_length: f64,
        reference_radius: f64,
        (c, r): (f64, f64),
    ) -> Confined {
        BUILDS.with(|b| b.set(b.get() + 1));
        let phi0 = (dry_radius / reference_radius).powi(3);
        let phi_c = phi0 * (1.0 + c).powi(3);
        Confined {
            dry_radius,
            channel_radius: r,
            c,
            phi0,
            phi_c,
            reference_length: dry_length * r * (1.0 + c).powi(3) / dry_radius,
            phi_c_cbrt: phi_c.cbrt(),
            phi_c_4_3: phi_c * phi_c.cbrt(),
        }
    }

    /// Stretch at which the slice leaves the wall: lambda(phi_c) = phi0/phi_c.
    pub fn lambda_contact(&self) -> f64 {
        self.phi0 / self.phi_c
    }

    /// Polymer fraction of a slice of axial stretch `lambda` (relative to the reference) and
    /// its derivative d phi / d lambda. In contact (lambda >= phi0/phi_c) the radius is R and
    /// phi = phi0/lambda; off the wall the slice deforms isotropically,
    /// lambda = (phi0/phi_c) (phi_c/phi)^(1/3).
    #[inline]
    pub fn phi(&self, lambda: f64) -> (f64, f64) {
        let lc = self.lambda_contact();
        if lambda >= lc {
            let phi = self.phi0 / lambda;
            (phi, -phi / lambda)
        } else {
            let phi = self.phi_c * (lc / lambda).powi(3);
            (phi, -3.0 * phi / lambda)
        }
    }

    /// Axial stretch of a slice of polymer fraction `phi` (inverse of [`Self::phi`]).
    pub fn lambda(&self, phi: f64) -> f64 {
        if phi <= self.phi_c {
            self.phi0 / phi
        } else {
            self.lambda_contact() * (self.phi_c / phi).cbrt()
        }
    }

    /// Whether a slice of polymer fraction `phi` touches the wall.
    #[inline]
    pub fn in_contact(&self, phi: f64) -> bool {
        phi <= self.phi_c
    }

    /// k(phi) = -d ln phi / d ln lambda: 1 in contact, 3 off the wall.
    #[inline]
    pub fn k(&self, phi: f64) -> f64 {
        if self.in_contact(phi) { 1.0 } else { 3.0 }
    }

    /// Radius of a slice of polymer fraction `phi`: the channel radius R in contact, the
    /// isotropically deformed R_d phi^(-1/3) off the wall (docs/model.md §1; appendix A of the
    /// paper). The cross-section [`Self::area`] is pi r^2 of it; the 3-D field output
    /// (`vtk`) draws the gel's tube with this radius.
    #[inline]
    pub fn radius(&self, phi: f64) -> f64 {
        if self.in_contact(phi) {
            self.channel_radius
        } else {
            self.dry_radius * phi.cbrt().recip()
        }
    }

    /// Cross-section A(phi) and dA/dphi: pi R^2 in contact, pi R_d^2 phi^(-2/3) off the wall.
    #[inline]
    pub fn area(&self, phi: f64) -> (f64, f64) {
        use std::f64::consts::PI;
        if self.in_contact(phi) {
            (PI * self.channel_radius.powi(2), 0.0)
        } else {
            let a = PI * self.dry_radius.powi(2) * phi.powf(-2.0 / 3.0);
            (a, -2.0 / 3.0 * a / phi)
        }
    }

    /// Polymer volume per unit reference length (a conserved quantity): phi A lambda.
    pub fn polymer_per_length(&self, lambda: f64) -> f64 {
        let (phi, _) = self.phi(lambda);
        phi * self.area(phi).0 * lambda
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper(c: f64) -> Confined {
        Confined::new(0.0028, 0.008, 0.005, channel_of_confinement(0.005, c))
    }

    #[test]
    fn reference_state_and_polymer_volume() {
        let g = paper(0.67);
        // phi0 = (0.28/0.5)^3
        assert!((g.phi0 - 0.175616).abs() < 1e-12);
        // the dry polymer volume pi R_d^2 L_d is carried by the reference state
        let dry = std::f64::consts::PI * 0.0028f64.powi(2) * 0.008;
        let reference = g.polymer_per_length(1.0) * g.reference_length;
        assert!((dry - reference).abs() < 1e-15 * 1e6);
        // and is the same per reference length on and off the wall
        for lambda in [0.1, 0.2, g.lambda_contact(), 0.5, 1.0, 1.6] {
            let p = g.polymer_per_length(lambda);
            assert!((p / g.polymer_per_length(1.0) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn radius_is_that_of_the_cross_section_and_continuous_at_contact() {
        let g = paper(0.67);
        for lambda in [0.3, 0.45, g.lambda_contact(), 0.8, 1.0, 1.4] {
            let (phi, _) = g.phi(lambda);
            let r = g.radius(phi);
            let a = g.area(phi).0;
            // pi r^2 = A to rounding (the two are computed by different expressions)
            assert!(
                (std::f64::consts::PI * r * r / a - 1.0).abs() < 1e-14,
                "{lambda}"
            );
            assert!(r <= g.channel_radius * (1.0 + 1e-15));
        }
        // leaving the wall: the free radius at phi_c is R (phi_c = (R_d/R)^3, (A3))
        let just_off = g.radius(g.phi_c * (1.0 + 1e-12));
        assert!((just_off / g.channel_radius - 1.0).abs() < 1e-11);
    }

    #[test]
    fn kinematics_invert_and_are_continuous() {
        let g = paper(0.25);
        for lambda in [0.2, 0.4, 0.51, 0.6, 1.0, 1.3] {
            let (phi, dphi) = g.phi(lambda);
            assert!((g.lambda(phi) / lambda - 1.0).abs() < 1e-12);
            let h = 1e-7 * lambda;
            let fd = (g.phi(lambda + h).0 - g.phi(lambda - h).0) / (2.0 * h);
            assert!((fd / dphi - 1.0).abs() < 1e-6);
        }
        let lc = g.lambda_contact();
        assert!((g.phi(lc * (1.0 + 1e-12)).0 - g.phi(lc * (1.0 - 1e-12)).0).abs() < 1e-9);
    }
}
