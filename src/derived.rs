//! Quantities derived from a scenario before any simulation, for reports: the reference state,
//! friction coefficients, the swollen equilibrium and the poroelastic friction, plus design
//! warnings. They are read off the resolved [`Physics`] (nothing is computed here twice).

use crate::physics::Physics;
use crate::scenario::Scenario;
use serde::Serialize;

/// The regularised law is warned about when v_eps exceeds this fraction of L0 eps_S / tau_swell
/// (measured, docs/friction.md: at the default scenario 1e-6 m/s, 4e-3 of it, moves the step
/// by 12 %; 1e-8 m/s, 4e-5 of it, by 0.1 % against the exact law).
pub const V_EPS_WARN_FRACTION: f64 = 1e-3;

/// The characteristic sliding speed L0 eps_S / tau_swell of resolved physics [m/s]: how fast
/// the gel's ends move while it swells (docs/friction.md), the scale against which v_eps and the
/// stuck threshold of the regularised law are judged.
pub fn characteristic_sliding_speed(p: &Physics) -> f64 {
    let geom = p.geom();
    geom.reference_length * (geom.lambda(p.phi_s) - 1.0).abs() / p.relaxation.tau_swell
}
/// The free swollen strain eps_S above which a scenario is warned about: the gel would swell
/// freely to more than 11 times its reference length (the paper's gel: eps_S = 0.25).
pub const EPS_SWOLLEN_WARN: f64 = 10.0;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Derived {
    pub phi0: f64,
    pub phi_c: f64,
    pub confinement: f64,
    pub reference_length_m: f64,
    pub channel_radius_m: f64,
    pub mu_plus: f64,
    pub mu_minus: f64,
    /// Free-end swollen equilibrium at the cold temperature: s_eq(phi_S) = 0.
    pub phi_swollen: f64,
    /// eps_S = lambda(phi_S) - 1.
    pub eps_swollen: f64,
    /// Free-end equilibrium at the hot temperature and its strain.
    pub phi_collapsed: f64,
    pub eps_collapsed: f64,
    /// K_ref = -phi ds_eq/dphi at phi_S \[Pa\].
    pub stiffness_pa: f64,
    /// zeta = tau K_ref, cold and hot [Pa s].
    pub zeta_cold_pa_s: f64,
    pub zeta_hot_pa_s: f64,
    /// kT/nu at the cold temperature \[Pa\].
    pub osmotic_scale_pa: f64,
    pub warnings: Vec<String>,
}

impl Derived {
    /// The derived quantities of a scenario (resolving its physics; when the bundle is at hand,
    /// [`Derived::from_physics`] does not resolve it again).
    pub fn new(s: &Scenario) -> Derived {
        Derived::from_physics(&Physics::new(s))
    }

    /// The derived quantities of resolved physics.
    pub fn from_physics(p: &Physics) -> Derived {
        let geom = p.geom();
        let gel = &p.gel;
        let wall = &p.wall;
        let (cold, hot) = (p.temp_cold, p.temp_hot);
        let (phi_s, phi_h, k_ref) = (p.phi_s, p.phi_h, p.k_ref);
        let mut warnings = Vec::new();
        if geom.phi_c > 1.0 {
            warnings.push(format!(
                "the channel radius {:.3} cm is smaller than the dry radius {:.3} cm (phi_c = {:.3} > 1): \
                 the gel can never leave the wall; the formulas stay defined but this is outside \
                 the paper's model",
                geom.channel_radius * 100.0,
                geom.dry_radius * 100.0,
                geom.phi_c
            ));
        }
        if phi_s >= geom.phi0 {
            warnings.push(format!(
                "the cold equilibrium (phi_S = {phi_s:.4}) is not more swollen than the reference \
                 state (phi0 = {:.4}): the gel does not expand when cooled",
                geom.phi0
            ));
        }
        if !gel.geom.in_contact(phi_h) {
            warnings.push(format!(
                "the hot equilibrium (phi = {phi_h:.4}) is off the wall (phi_c = {:.4}): the gel \
                 shrinks out of contact when hot",
                geom.phi_c
            ));
        }
        let (cold_state, hot_state) = (gel.hotness(cold), gel.hotness(hot));
        if cold_state > 0.1 || hot_state < 0.9 {
            warnings.push(format!(
                "the schedule does not cross the transition cleanly: w(T_cold) = {cold_state:.2}, \
                 w(T_hot) = {hot_state:.2} (w = 0 fully cold, 1 fully hot)"
            ));
        }
        // a valid but absurd material (docs/model.md §10: the paper's gel has eps_S = 0.25)
        let eps_s = p.eps_swollen();
        if eps_s.abs() > EPS_SWOLLEN_WARN {
            warnings.push(format!(
                "the free swollen strain eps_S = {} is beyond any gel (the paper's: 0.25; \
                 warned above {EPS_SWOLLEN_WARN}): check material.shear_modulus, \
                 material.solvent_volume and the chi parameters",
                crate::format::approx(eps_s)
            ));
        }
        // the regularised law creeps at ~ v_eps under loads below capacity: against the
        // characteristic sliding speed L0 eps_S / tau_swell (docs/friction.md)
        let v_char = characteristic_sliding_speed(p);
        let v_eps = p.wall.v_eps();
        if !p.wall.exact() && v_eps > V_EPS_WARN_FRACTION * v_char {
            warnings.push(format!(
                "friction.v_eps = {:.1e} m/s is {:.1e} of the characteristic sliding speed \
                 L0 eps_S / tau_swell = {:.1e} m/s: a regularisation this large changes the step and \
                 the locking verdict; use friction.stick = \"exact\" or v_eps <= {:.1e} m/s",
                v_eps,
                v_eps / v_char,
                v_char,
                V_EPS_WARN_FRACTION * v_char
            ));
        }
        warnings.extend(crate::limits::stiff_time_constants(
            p.relaxation.tau_swell,
            p.relaxation.tau_deswell,
            p.schedule.period(),
        ));
        Derived {
            phi0: geom.phi0,
            phi_c: geom.phi_c,
            confinement: geom.c,
            reference_length_m: geom.reference_length,
            channel_radius_m: geom.channel_radius,
            mu_plus: wall.mu_plus,
            mu_minus: wall.mu_minus,
            phi_swollen: phi_s,
            eps_swollen: p.eps_swollen(),
            phi_collapsed: phi_h,
            eps_collapsed: p.eps_collapsed(),
            stiffness_pa: k_ref,
            zeta_cold_pa_s: p.tau(cold) * k_ref,
            zeta_hot_pa_s: p.tau(hot) * k_ref,
            // gel.nu is material.solvent_volume
            osmotic_scale_pa: crate::material::BOLTZMANN * cold / gel.nu,
            warnings,
        }
    }
}
