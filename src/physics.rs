//! The physics of a scenario, resolved once: the confined geometry, the gel, the wall law with
//! its two friction coefficients, the relaxation-time law, the temperature schedule, and the
//! free equilibria and reference stiffness taken at the schedule's extreme temperatures.
//!
//! [`Physics::new`] is the one place where a validated [`Scenario`] becomes numbers. The
//! dynamic model ([`crate::model::Crawler`]), the quasi-static theory
//! ([`crate::quasistatic::Swelling`]), the derived report ([`crate::derived::Derived`]) and the
//! sweep row all take their coefficients from one bundle instead of recomputing them.

pub use crate::friction::Stick;
use crate::friction::{WallLaw, ratchet_coefficients};
use crate::geometry::Confined;
use crate::material::Gel;
use crate::scenario::{FrictionLaw, Kinetics, Scenario, StickLaw};
use crate::schedule::TemperatureSchedule;
use std::cell::Cell;

thread_local! {
    static BUILDS: Cell<u64> = const { Cell::new(0) };
}

/// How many bundles [`Physics::new`] has built on the calling thread. Always on: one
/// thread-local increment per bundle (once per run, never in the time loop); counted per thread
/// so that tests running in parallel, and sweep workers, do not disturb each other's counts.
pub fn builds_on_this_thread() -> u64 {
    BUILDS.with(Cell::get)
}

/// The two relaxation times of the poroelastic friction; [`Physics::tau`] blends them with the
/// gel's switch w(T) (docs/model.md §5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relaxation {
    /// Relaxation time when cold (swelling) [s].
    pub tau_swell: f64,
    /// Relaxation time when hot (deswelling) [s].
    pub tau_deswell: f64,
}

impl Relaxation {
    pub fn new(k: &Kinetics) -> Relaxation {
        Relaxation {
            tau_swell: k.tau_swell,
            tau_deswell: k.tau_deswell,
        }
    }
}

/// A scenario's physics with every derived coefficient resolved (SI units), and the scenario it
/// was resolved from (so that nothing can pair a bundle with another scenario).
#[derive(Debug, Clone, PartialEq)]
pub struct Physics {
    /// The validated scenario these numbers come from (private: the numbers follow from it).
    scenario: Scenario,
    /// The gel in its channel (the geometry is `gel.geom`).
    pub gel: Gel,
    /// The wall law with mu_plus and mu_minus of eqs. (4.1)-(4.2) (or as given).
    pub wall: WallLaw,
    pub relaxation: Relaxation,
    /// The bath temperature history and the gel temperature following it.
    pub schedule: TemperatureSchedule,
    /// The coldest and hottest bath temperatures of the schedule [K].
    pub temp_cold: f64,
    pub temp_hot: f64,
    /// Free-end swollen equilibrium at the coldest temperature: s_eq(phi_S) = 0.
    pub phi_s: f64,
    /// Free-end collapsed equilibrium at the hottest temperature.
    pub phi_h: f64,
    /// K_ref = -phi ds_eq/dphi at phi_S [Pa] (docs/model.md §5).
    pub k_ref: f64,
}

impl Physics {
    /// Resolves a validated scenario.
    pub fn new(s: &Scenario) -> Physics {
        BUILDS.with(|b| b.set(b.get() + 1));
        let g = &s.geometry;
        let geom = Confined::new(
            g.dry_radius,
            g.dry_length,
            g.reference_radius,
            g.confinement_and_radius(),
        );
        let gel = Gel::new(&s.material, geom);
        let f = &s.friction;
        let (mu_plus, mu_minus) = match f.law {
            FrictionLaw::Ratchet {
                mu_inf,
                mu_bar,
                b,
                c0,
                s_over_w,
            } => ratchet_coefficients(mu_inf, mu_bar, b, c0, s_over_w, geom.c),
            FrictionLaw::Explicit { mu_plus, mu_minus } => (mu_plus, mu_minus),
        };
        let stick = match f.stick {
            StickLaw::Exact => Stick::Exact,
            StickLaw::Regularised => Stick::Regularised { v_eps: f.v_eps },
        };
        let wall = WallLaw::new(
            mu_plus,
            mu_minus,
            stick,
            f.lubrication_viscosity,
            f.lubrication_gap,
        );
        let temp_cold = s.schedule.coldest();
        let temp_hot = s.schedule.hottest();
        let phi_s = gel.free_equilibrium(temp_cold);
        Physics {
            scenario: s.clone(),
            gel,
            wall,
            relaxation: Relaxation::new(&s.kinetics),
            // the gel fills the channel: it conducts heat as a cylinder of the channel's
            // radius (docs/model.md §4, "Heat conduction")
            schedule: TemperatureSchedule::with_modes(
                &s.schedule,
                crate::heat::HeatModes::of(&s.kinetics, geom.channel_radius),
            ),
            temp_cold,
            temp_hot,
            phi_s,
            phi_h: gel.free_equilibrium(temp_hot),
            k_ref: gel.stiffness(temp_cold, phi_s),
        }
    }

    /// The scenario the bundle was resolved from.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The confined geometry.
    pub fn geom(&self) -> &Confined {
        &self.gel.geom
    }

    /// Relaxation time of the poroelastic friction at gel temperature `temperature` [s]:
    /// tau(T) = tau_swell + (tau_deswell - tau_swell) w(T) (docs/model.md §5), with w(T) the
    /// gel's switch [`Gel::hotness`].
    #[inline]
    pub fn tau(&self, temperature: f64) -> f64 {
        let r = &self.relaxation;
        r.tau_swell + (r.tau_deswell - r.tau_swell) * self.gel.hotness(temperature)
    }

    /// Strain of the free swollen state, lambda(phi_S) - 1.
    pub fn eps_swollen(&self) -> f64 {
        self.gel.geom.lambda(self.phi_s) - 1.0
    }

    /// Strain of the free collapsed state, lambda(phi_H) - 1.
    pub fn eps_collapsed(&self) -> f64 {
        self.gel.geom.lambda(self.phi_h) - 1.0
    }
}
