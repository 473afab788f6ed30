//! Scenarios: what a user describes (geometry, material, kinetics, friction, schedule,
//! numerics, output), fully resolved to SI units.
//!
//! The types in this file are the resolved, validated form every other module works with. Every
//! key of a scenario file is declared once in [`schema`] (kind, unit, default, range, doc);
//! [`file`](mod@file) reads TOML with units and overrides, [`validate`] checks the ranges.

pub mod error;
pub mod file;
pub mod schema;
pub mod source;
pub mod validate;

use serde::Serialize;

pub use error::ScenarioError;
pub use file::{Replaced, apply_overrides, load_scenario, load_scenario_file, parse_scenario_str};
pub use schema::{Value, to_resolved_toml};
pub use source::{Loaded, ScenarioSource, load};

/// The paper's c = 0.67, s/w = 0.5 experiment, compiled into the binary.
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("../../scenarios/paper-c0.67-sw0.5.toml");
/// Name shown for the embedded default scenario.
pub const DEFAULT_SCENARIO_NAME: &str = "embedded default (paper-c0.67-sw0.5.toml)";
/// File name of the embedded default scenario (as attached to a recording).
pub const DEFAULT_SCENARIO_FILE_NAME: &str = "paper-c0.67-sw0.5.toml";

/// A complete, validated scenario (SI units throughout: m, s, Pa, K).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub geometry: Geometry,
    pub material: Material,
    pub kinetics: Kinetics,
    pub friction: Friction,
    pub schedule: Schedule,
    pub numerics: Numerics,
    pub output: Output,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Geometry {
    /// Dry radius R_d \[m\].
    pub dry_radius: f64,
    /// Dry length L_d \[m\].
    pub dry_length: f64,
    /// Free-swollen reference radius R_0 \[m\].
    pub reference_radius: f64,
    /// Confinement: either c directly or the channel radius R (eq. 2.1: c = R_0/R - 1).
    pub confinement: Confinement,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Confinement {
    /// c = R_0/R - 1 (dimensionless).
    Ratio(f64),
    /// Channel radius R \[m\].
    ChannelRadius(f64),
}

#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Material {
    /// Shear modulus G of the dry network \[Pa\].
    pub shear_modulus: f64,
    /// Molecular volume of the solvent nu [m^3] (kT/nu is the osmotic stress scale).
    pub solvent_volume: f64,
    /// Transition temperature T_c of w(T) \[K\].
    pub lcst: f64,
    /// Width dT of the tanh switch w(T) \[K\].
    pub transition_width: f64,
    pub chi_law: ChiLaw,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ChiLaw {
    /// The paper's law: chi = chi_cold + (chi_hot - chi_cold) w(T).
    TwoState { chi_cold: f64, chi_hot: f64 },
    /// Afroze et al. (2000): chi = (a0 + b0 T) + (a1 + b1 T) phi, T in kelvin.
    Afroze { a0: f64, b0: f64, a1: f64, b1: f64 },
}

#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Kinetics {
    /// Relaxation time when cold (swelling) \[s\].
    pub tau_swell: f64,
    /// Relaxation time when hot (deswelling) \[s\].
    pub tau_deswell: f64,
    /// First-order lag of the gel temperature behind the bath \[s\]; 0 = none.
    pub thermal_lag: f64,
    /// `kinetics.heat = "conduction"`: radial heat conduction through the gel and the channel
    /// wall (docs/model.md §4, "Heat conduction"); None: `"lag"` (`thermal_lag`).
    pub conduction: Option<Conduction>,
}

/// The composite cylinder of `kinetics.heat = "conduction"` (docs/model.md §4): the channel
/// wall around the gel and the convection to the bath. SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Conduction {
    /// Thickness of the channel wall \[m\].
    pub wall_thickness: f64,
    /// Thermal conductivity of the wall \[W/m/K\].
    pub wall_conductivity: f64,
    /// Volumetric heat capacity of the wall \[J/m^3/K\].
    pub wall_heat_capacity: f64,
    /// Thermal conductivity of the gel \[W/m/K\].
    pub gel_conductivity: f64,
    /// Volumetric heat capacity of the gel \[J/m^3/K\].
    pub gel_heat_capacity: f64,
    /// Heat transfer coefficient from the wall's outer surface to the bath \[W/m^2/K\].
    pub bath_h: f64,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Friction {
    pub law: FrictionLaw,
    /// How the wall law treats stick (docs/friction.md); default regularised.
    pub stick: StickLaw,
    /// Stick regularisation velocity v_eps [m/s] (used by the regularised law only).
    pub v_eps: f64,
    /// Lubricating film viscosity eta_w [Pa s].
    pub lubrication_viscosity: f64,
    /// Lubricating film thickness h_lub \[m\].
    pub lubrication_gap: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionLaw {
    /// Eqs. (4.1)-(4.2): coefficients from the ratchet design s/w and the confinement.
    Ratchet {
        mu_inf: f64,
        mu_bar: f64,
        b: f64,
        c0: f64,
        s_over_w: f64,
    },
    /// Coefficients given directly (forward, backward).
    Explicit { mu_plus: f64, mu_minus: f64 },
}

/// `friction.stick`: the exact set-valued Coulomb stick (at rest the wall shear along +x takes
/// any value in [-p_n mu+, p_n mu-]), or the regularised law p_n mu v / sqrt(v^2 + v_eps^2) of docs/model.md §6.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StickLaw {
    #[default]
    Exact,
    Regularised,
}

impl StickLaw {
    pub fn name(self) -> &'static str {
        match self {
            StickLaw::Exact => "exact",
            StickLaw::Regularised => "regularised",
        }
    }
}

impl FrictionLaw {
    /// The ratchet design s/w, when the coefficients come from one.
    pub fn s_over_w(&self) -> Option<f64> {
        match *self {
            FrictionLaw::Ratchet { s_over_w, .. } => Some(s_over_w),
            FrictionLaw::Explicit { .. } => None,
        }
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Schedule {
    pub waveform: Waveform,
    /// Number of full temperature cycles (with `settle_rtol`, the most cycles run).
    pub cycles: u32,
    /// Stop the run once the cycle-to-cycle relative change of the step and of the length is
    /// below this for two consecutive cycles (docs/periodic.md); None: run every cycle.
    pub settle_rtol: Option<f64>,
    /// `schedule.mode = "protocol"`: the switches follow the gel (docs/model.md §13); None:
    /// the fixed durations of the waveform (`"fixed"`).
    pub protocol: Option<Protocol>,
}

/// The protocol schedule's parameters (docs/model.md §13): the cold phase ends at maximum
/// swelling, the hot phase at the return to L0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Protocol {
    /// f: the cold phase ends at the first root, after the cold ramp, of
    /// dL/dt - f max(dL/dt so far in the phase).
    pub swell_fraction: f64,
    /// The longest a phase may last without its event \[s\]; then `on_timeout` applies.
    pub max_phase: f64,
    /// What a phase lasting `max_phase` without its event does: fail the run, or switch the
    /// bath there and go on with the cycle flagged (docs/model.md §13).
    pub on_timeout: OnTimeout,
}

/// `schedule.on_timeout`: a protocol phase that reaches `schedule.max_phase` without its event
/// fails the run (`SimError::Protocol`), or ends there as if its event had come (the bath
/// switches; the cycle is flagged `timed_out`, docs/model.md §13).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OnTimeout {
    #[default]
    Fail,
    Switch,
}

impl OnTimeout {
    pub fn name(self) -> &'static str {
        match self {
            OnTimeout::Fail => "fail",
            OnTimeout::Switch => "switch",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Waveform {
    /// Starts hot; each cycle is a cold phase then a hot phase, each beginning with a linear ramp.
    Square {
        temp_cold: f64,
        temp_hot: f64,
        t_cold: f64,
        t_hot: f64,
        t_ramp: f64,
    },
    /// T = mid + amp cos(2 pi t / period): starts at the hot peak.
    Sine {
        temp_cold: f64,
        temp_hot: f64,
        period: f64,
    },
    /// One period as (time \[s\], temperature \[K\]) points, linearly interpolated and repeated.
    /// The first time is 0, times increase strictly, the last time is the period.
    Table { points: Vec<(f64, f64)> },
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    #[default]
    Bdf,
    Esdirk34,
    TrBdf2,
}

impl SolverKind {
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Bdf => "bdf",
            SolverKind::Esdirk34 => "esdirk34",
            SolverKind::TrBdf2 => "tr-bdf2",
        }
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Numerics {
    /// Number of Lagrangian elements N.
    pub elements: usize,
    pub solver: SolverKind,
    /// Relative tolerance of the time integrator.
    pub rtol: f64,
    /// Absolute tolerance on the stretches lambda (dimensionless) and on x_0 / L0.
    pub atol: f64,
    /// Time-step budget per cycle (the run's budget is `max_steps` × cycles,
    /// `simulate::step_budget`).
    pub max_steps: usize,
    /// The velocity solve's and the step loop's knobs (`numerics.velocity_tol`, ...,
    /// src/model/params.rs); not part of the serialised scenario.
    #[serde(skip)]
    pub parameters: crate::model::SolverParameters,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Output {
    /// Simulated time between logged samples \[s\].
    pub sample_interval: f64,
    /// Simulated seconds per second of playback.
    pub time_scale: f64,
}

// The zero values of the variant enums: where schema::resolve starts (a scenario with every
// field zero, `Scenario::blank`); the choice keys switch the variant as they are set.
impl Default for Confinement {
    fn default() -> Confinement {
        Confinement::Ratio(0.0)
    }
}

impl Default for ChiLaw {
    fn default() -> ChiLaw {
        ChiLaw::TwoState {
            chi_cold: 0.0,
            chi_hot: 0.0,
        }
    }
}

impl Default for FrictionLaw {
    fn default() -> FrictionLaw {
        FrictionLaw::Explicit {
            mu_plus: 0.0,
            mu_minus: 0.0,
        }
    }
}

impl Default for Waveform {
    fn default() -> Waveform {
        Waveform::Table { points: Vec::new() }
    }
}

impl Scenario {
    /// The embedded default scenario (always valid).
    pub fn embedded_default() -> Scenario {
        parse_scenario_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME)
            .expect("the embedded default scenario is valid")
    }

    /// Total simulated time \[s\].
    pub fn duration(&self) -> f64 {
        self.schedule.period() * self.schedule.cycles as f64
    }
}

impl Geometry {
    /// The confinement c = R_0/R - 1 and the channel radius R (eq. 2.1), whichever of the two
    /// the scenario gives.
    pub fn confinement_and_radius(&self) -> (f64, f64) {
        match self.confinement {
            Confinement::Ratio(c) => {
                crate::geometry::channel_of_confinement(self.reference_radius, c)
            }
            Confinement::ChannelRadius(r) => {
                crate::geometry::confinement_of_channel(self.reference_radius, r)
            }
        }
    }

    /// The confinement c = R_0/R - 1 (eq. 2.1).
    pub fn confinement_ratio(&self) -> f64 {
        self.confinement_and_radius().0
    }
}

impl Schedule {
    /// The coldest bath temperature of the schedule \[K\] (the swelling state phi_S is taken
    /// there).
    pub fn coldest(&self) -> f64 {
        match &self.waveform {
            Waveform::Square { temp_cold, .. } | Waveform::Sine { temp_cold, .. } => *temp_cold,
            Waveform::Table { points } => points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min),
        }
    }

    /// The hottest bath temperature of the schedule \[K\].
    pub fn hottest(&self) -> f64 {
        match &self.waveform {
            Waveform::Square { temp_hot, .. } | Waveform::Sine { temp_hot, .. } => *temp_hot,
            Waveform::Table { points } => {
                points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max)
            }
        }
    }

    /// Period of one temperature cycle \[s\].
    pub fn period(&self) -> f64 {
        match &self.waveform {
            Waveform::Square { t_cold, t_hot, .. } => t_cold + t_hot,
            Waveform::Sine { period, .. } => *period,
            Waveform::Table { points } => points.last().map(|p| p.0).unwrap_or(0.0),
        }
    }
}
