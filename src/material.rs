//! Constitutive laws of the PNIPAAm network: Flory–Rehner neo-Hookean elasticity plus
//! Flory–Huggins mixing (paper appendix A), the axial equilibrium stress (3.3) and the wall
//! normal pressure (3.4).

use crate::geometry::Confined;
use crate::scenario::{ChiLaw, Material};

/// Boltzmann constant [J/K].
pub const BOLTZMANN: f64 = 1.380649e-23;

/// The mixing law at one temperature, in the form shared by both chi laws:
/// Pi(phi) = -(kT/nu) [ ln(1-phi) + phi + a phi^2 + b phi^3 ].
///
/// * Two-state law: a = chi(T), b = 0. The paper prints "chi phi" in (3.3)/(A5) but its own
///   derivative (B3) is that of chi phi^2, the standard Flory–Huggins form used here.
/// * Afroze et al. (2000) law chi = chi0 + chi1 phi entering the free energy of mixing:
///   a = chi0 - chi1, b = 2 chi1 (the d chi/d phi term of the osmotic pressure).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Mixing {
    /// kT/nu \[Pa\].
    pub kt_nu: f64,
    pub a: f64,
    pub b: f64,
}

impl Mixing {
    /// Osmotic pressure Pi and dPi/dphi.
    #[inline]
    pub fn osmotic(&self, phi: f64) -> (f64, f64) {
        let pi = -self.kt_nu * ((1.0 - phi).ln() + phi + self.a * phi * phi + self.b * phi.powi(3));
        let dpi =
            -self.kt_nu * (-phi / (1.0 - phi) + 2.0 * self.a * phi + 3.0 * self.b * phi * phi);
        (pi, dpi)
    }
}

/// Material constants with the geometry they act in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gel {
    pub material_g: f64,
    pub nu: f64,
    pub lcst: f64,
    pub width: f64,
    pub law: ChiLaw,
    pub geom: Confined,
}

impl Gel {
    pub fn new(m: &Material, geom: Confined) -> Gel {
        Gel {
            material_g: m.shear_modulus,
            nu: m.solvent_volume,
            lcst: m.lcst,
            width: m.transition_width,
            law: m.chi_law,
            geom,
        }
    }

    /// Switch w(T) = (1 + tanh((T - T_c)/dT))/2: 0 cold (swollen), 1 hot (collapsed).
    #[inline]
    pub fn hotness(&self, temperature: f64) -> f64 {
        0.5 * (1.0 + ((temperature - self.lcst) / self.width).tanh())
    }

    /// The mixing law at gel temperature `temperature` \[K\].
    pub fn mixing(&self, temperature: f64) -> Mixing {
        let kt_nu = BOLTZMANN * temperature / self.nu;
        match self.law {
            ChiLaw::TwoState { chi_cold, chi_hot } => Mixing {
                kt_nu,
                a: chi_cold + (chi_hot - chi_cold) * self.hotness(temperature),
                b: 0.0,
            },
            ChiLaw::Afroze { a0, b0, a1, b1 } => {
                let chi0 = a0 + b0 * temperature;
                let chi1 = a1 + b1 * temperature;
                Mixing {
                    kt_nu,
                    a: chi0 - chi1,
                    b: 2.0 * chi1,
                }
            }
        }
    }

    /// Effective chi at (T, phi), for reports: chi(T) or chi0 + chi1 phi.
    pub fn chi(&self, temperature: f64, phi: f64) -> f64 {
        match self.law {
            ChiLaw::TwoState { .. } => self.mixing(temperature).a,
            ChiLaw::Afroze { a0, b0, a1, b1 } => {
                a0 + b0 * temperature + (a1 + b1 * temperature) * phi
            }
        }
    }

    /// Axial equilibrium stress s_eq (tension positive) and d s_eq / d phi, eq. (3.3):
    /// in contact G (phi_c^(4/3)/phi - phi) - Pi, off the wall G (phi^(1/3) - phi) - Pi.
    #[inline]
    pub fn stress(&self, mix: &Mixing, phi: f64) -> (f64, f64) {
        let g = self.material_g;
        let (pi, dpi) = mix.osmotic(phi);
        if self.geom.in_contact(phi) {
            let a = self.geom.phi_c_4_3;
            (g * (a / phi - phi) - pi, g * (-a / (phi * phi) - 1.0) - dpi)
        } else {
            let c = phi.cbrt();
            (g * (c - phi) - pi, g * (c / (3.0 * phi) - 1.0) - dpi)
        }
    }

    /// The model's free energy per unit reference length of a slice at polymer fraction `phi`
    /// [J/m], elastic (neo-Hookean, (A 2)) plus Flory–Huggins mixing ((A 1), in the form of
    /// [`Mixing`]), whose derivative in the stretch is the axial equilibrium force:
    /// dw/d lambda = A s_eq (docs/model.md §5, "Free energy and dissipation"). With the dry
    /// volume per reference length c_p = phi A lambda and J = 1/phi,
    ///   W_el = (G/2) (I_1 - 3 - 2 ln J),  W_mix = (kT/nu) [(J-1) ln(1-phi) + a (1-phi) - b phi^2 / 2];
    /// in contact w = c_p (W_el + W_mix) with F = diag(phi_c^(-1/3), phi_c^(-1/3), phi_c^(2/3)/phi);
    /// off the wall the isotropic free energy enters with weight 1/3 (only the axial force
    /// works there), continuous at phi_c. Used by the thermodynamic check of tests/physics.rs.
    pub fn free_energy(&self, mix: &Mixing, phi: f64) -> f64 {
        let (g, geom) = (self.material_g, &self.geom);
        let c_p = geom.polymer_per_length(1.0);
        let mixing = |phi: f64| {
            let j = 1.0 / phi;
            mix.kt_nu
                * ((j - 1.0) * (1.0 - phi).ln() + mix.a * (1.0 - phi) - 0.5 * mix.b * phi * phi)
        };
        // isotropic: I_1 = 3 J^(2/3) = 3 phi^(-2/3), ln J = -ln phi
        let isotropic =
            |phi: f64| 0.5 * g * (3.0 * phi.powf(-2.0 / 3.0) - 3.0 + 2.0 * phi.ln()) + mixing(phi);
        if geom.in_contact(phi) {
            // I_1 = 2 phi_c^(-2/3) + (phi_c^(2/3) / phi)^2
            let i1 = 2.0 / geom.phi_c_cbrt.powi(2) + geom.phi_c_4_3 / (phi * phi);
            c_p * (0.5 * g * (i1 - 3.0 + 2.0 * phi.ln()) + mixing(phi))
        } else {
            let at_contact = isotropic(geom.phi_c);
            c_p * (at_contact + (isotropic(phi) - at_contact) / 3.0)
        }
    }

    /// Wall normal pressure p_n and d p_n / d phi, eq. (3.4); zero off the wall.
    #[inline]
    pub fn normal_pressure(&self, phi: f64) -> (f64, f64) {
        let pc = self.geom.phi_c;
        if !self.geom.in_contact(phi) {
            return (0.0, 0.0);
        }
        let s = self.material_g * self.geom.phi_c_cbrt / 3.0;
        (
            s * (pc / phi - phi / pc),
            s * (-pc / (phi * phi) - 1.0 / pc),
        )
    }

    /// Polymer fraction at which the axial equilibrium stress vanishes at `temperature`:
    /// the free-end swollen (or collapsed) equilibrium in the channel, s_eq(phi) = 0.
    ///
    /// s_eq decreases monotonically in phi on (0, 1) (elastic tension falls, osmotic pressure
    /// rises), so a bisection on ln phi brackets the unique root.
    pub fn free_equilibrium(&self, temperature: f64) -> f64 {
        let mix = self.mixing(temperature);
        let (mut lo, mut hi) = (1e-8f64.ln(), (1.0 - 1e-12f64).ln());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.stress(&mix, mid.exp()).0 > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-15 {
                break;
            }
        }
        (0.5 * (lo + hi)).exp()
    }

    /// Bulk stiffness -phi d s_eq/d phi at phi \[Pa\].
    pub fn stiffness(&self, temperature: f64, phi: f64) -> f64 {
        -phi * self.stress(&self.mixing(temperature), phi).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gel(c: f64) -> Gel {
        let geom = Confined::new(
            0.0028,
            0.008,
            0.005,
            crate::geometry::channel_of_confinement(0.005, c),
        );
        Gel {
            material_g: 158e3,
            nu: 3.0e-29,
            lcst: 305.15,
            width: 0.5,
            law: ChiLaw::TwoState {
                chi_cold: 0.243,
                chi_hot: 0.55,
            },
            geom,
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for c in [0.25, 0.67] {
            let g = gel(c);
            let mix = g.mixing(295.15);
            for phi in [0.05, 0.1, 0.3, 0.6] {
                let h = 1e-7 * phi;
                let fd = (g.stress(&mix, phi + h).0 - g.stress(&mix, phi - h).0) / (2.0 * h);
                assert!((fd / g.stress(&mix, phi).1 - 1.0).abs() < 1e-6);
                if g.geom.in_contact(phi + h) {
                    let fd =
                        (g.normal_pressure(phi + h).0 - g.normal_pressure(phi - h).0) / (2.0 * h);
                    assert!((fd / g.normal_pressure(phi).1 - 1.0).abs() < 1e-6);
                }
            }
        }
    }

    #[test]
    fn hot_state_is_more_compact_than_reference_and_cold_state_swells() {
        // docs/model.md §4: with chi_hot = 0.55 the hot confined equilibrium strain is
        // about -0.12 at c = 0.25 and -0.29 at c = 0.67; cold, the gel swells (eps_S > 0).
        for (c, expected) in [(0.25, -0.12), (0.67, -0.29)] {
            let g = gel(c);
            let hot = g.geom.lambda(g.free_equilibrium(315.15)) - 1.0;
            assert!((hot - expected).abs() < 0.015, "c = {c}: hot strain {hot}");
            let cold = g.geom.lambda(g.free_equilibrium(295.15)) - 1.0;
            assert!(cold > 0.1, "c = {c}: cold strain {cold}");
        }
    }

    /// The free energy's stretch derivative is the axial equilibrium force, dw/d lambda =
    /// A s_eq, on both branches and for both chi laws (central differences, 1e-6 relative of
    /// the force scale), and w is continuous where the slice leaves the wall.
    #[test]
    fn free_energy_derivative_is_the_axial_equilibrium_force() {
        for c in [0.25, 0.67] {
            let two_state = gel(c);
            let afroze = Gel {
                law: ChiLaw::Afroze {
                    a0: -12.947,
                    b0: 0.04496,
                    a1: 17.92,
                    b1: -0.0569,
                },
                ..two_state
            };
            for g in [two_state, afroze] {
                for t in [295.15, 315.15] {
                    let mix = g.mixing(t);
                    let geom = g.geom;
                    let w = |lambda: f64| g.free_energy(&mix, geom.phi(lambda).0);
                    let lc = geom.lambda_contact();
                    for lambda in [0.6 * lc, 0.9 * lc, 1.1 * lc, 0.8, 1.0, 1.3, 1.8] {
                        let phi = geom.phi(lambda).0;
                        if phi >= 0.95 {
                            continue;
                        }
                        let h = 1e-6 * lambda;
                        let fd = (w(lambda + h) - w(lambda - h)) / (2.0 * h);
                        let force = geom.area(phi).0 * g.stress(&mix, phi).0;
                        let scale = geom.area(phi).0 * (g.material_g + mix.kt_nu.abs() * 1e-3);
                        assert!(
                            (fd - force).abs() < 1e-6 * scale.max(force.abs()),
                            "c = {c}, T = {t}, lambda = {lambda}: dw/dlambda {fd:e}, A s_eq {force:e}"
                        );
                    }
                    let (below, above) = (w(lc * (1.0 - 1e-12)), w(lc * (1.0 + 1e-12)));
                    assert!((below - above).abs() <= 1e-9 * below.abs().max(1e-30));
                }
            }
        }
    }
}
