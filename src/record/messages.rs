//! The recorded messages as typed structs: gelcrawl.State and gelcrawl.Profile (built from a
//! [`Sample`], the fields of [`crate::trajectory`]; their JSON schemas are derived from these types in [`super::schemas`]) and
//! foxglove.Log. The same types are written by the recorder and read back by [`super::read`].
//!
//! An optional field is absent from the message when it has no value (never `null`): Foxglove's
//! JSON-schema parser accepts one type per field, so the schema says "number, not required".

use crate::observe::{AnchorPoint, CycleRecord};
use crate::schedule::Phase;
use crate::trajectory::Sample;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

const CELSIUS: f64 = 273.15;

/// Which kind of state record this is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RecordKind {
    // plain comments, not doc comments, on the variants: documented variants make the schema
    // a oneOf of string consts, which Foxglove's parser refuses (`schemas::outside_foxglove_subset`)
    // a fixed-interval sample
    Sample,
    // the exact state at the end of a cycle (emitted from the accepted step that ends it)
    CycleEnd,
}

/// The temperature phase as recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PhaseName {
    // cold bath: the gel swells (plain comments, see RecordKind)
    Swell,
    // hot bath: the gel shrinks
    Deswell,
}

impl From<Phase> for PhaseName {
    fn from(p: Phase) -> Self {
        match p {
            Phase::Swell => PhaseName::Swell,
            Phase::Deswell => PhaseName::Deswell,
        }
    }
}

impl From<PhaseName> for Phase {
    fn from(p: PhaseName) -> Self {
        match p {
            PhaseName::Swell => Phase::Swell,
            PhaseName::Deswell => Phase::Deswell,
        }
    }
}

pub fn phase_name(p: Phase) -> &'static str {
    p.key()
}

/// One anchor point: a zero crossing of the sliding velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AnchorPointRecord {
    /// Reference position X_AP [m]
    pub reference_m: f64,
    /// Current position x_AP [m]
    pub position_m: f64,
    /// alpha = 1 - 2 X_AP / L0: +1 at the back, -1 at the front
    pub alpha: f64,
    /// true for the anchor point of an extension
    pub extending: bool,
}

impl From<&AnchorPoint> for AnchorPointRecord {
    fn from(a: &AnchorPoint) -> Self {
        AnchorPointRecord {
            reference_m: a.reference_m,
            position_m: a.position_m,
            alpha: a.alpha,
            extending: a.extending,
        }
    }
}

impl From<&AnchorPointRecord> for AnchorPoint {
    fn from(a: &AnchorPointRecord) -> Self {
        AnchorPoint {
            reference_m: a.reference_m,
            position_m: a.position_m,
            alpha: a.alpha,
            extending: a.extending,
        }
    }
}

/// State of the hydrogel crawler at one instant (SI units unless named otherwise)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "gelcrawl.State")]
pub struct StateMessage {
    /// Simulated time [s] (the log time is this divided by the time scale)
    pub t_s: f64,
    /// Simulated time [min]
    pub t_min: f64,
    /// sample: fixed-interval sample; cycle_end: the exact state at the end of a cycle
    pub record: RecordKind,
    /// Bath temperature [K]
    pub bath_temperature_k: f64,
    /// Gel temperature [K]
    pub gel_temperature_k: f64,
    /// Bath temperature [degC]
    pub bath_temperature_c: f64,
    /// Gel temperature [degC]
    pub gel_temperature_c: f64,
    /// Flory-Huggins chi at the gel temperature and the mean polymer fraction
    pub chi: f64,
    /// Mean polymer fraction over the elements
    pub mean_phi: f64,
    /// Temperature phase (at a cycle end: the phase of the cycle that ends there)
    pub phase: PhaseName,
    /// Cycle (1-based) this instant belongs to (at a cycle end: the cycle that ends there)
    #[schemars(range(min = 1))]
    pub cycle: u32,
    /// Cycles finished so far
    pub cycles_finished: u32,
    /// Geometric centre (x_0 + x_N)/2 [m]
    pub centre_m: f64,
    /// Back end x_0 [m]
    pub back_m: f64,
    /// Front end x_N [m]
    pub front_m: f64,
    /// Current length [m]
    pub length_m: f64,
    /// Anchor points: zero crossings of the sliding velocity
    pub anchor_points: Vec<AnchorPointRecord>,
    /// Step (centre displacement) of the last finished cycle [m]; absent before the first cycle
    /// ends
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub last_step_m: Option<f64>,
    /// On cycle_end records only: the cycle (1-based) that ends here
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "u32", range(min = 1))]
    pub finished_cycle: Option<u32>,
}

impl StateMessage {
    /// The state of sample `e`: a fixed-interval sample, or (`RecordKind::CycleEnd`) the
    /// accepted step that ends the cycle `finished`.
    pub fn new(e: &Sample, record: RecordKind, finished: Option<&CycleRecord>) -> StateMessage {
        let s = &e.snapshot;
        let mean_phi = e.mean_phi();
        StateMessage {
            t_s: s.t,
            t_min: s.t / 60.0,
            record,
            bath_temperature_k: e.bath_temperature,
            gel_temperature_k: e.gel_temperature,
            bath_temperature_c: e.bath_temperature - CELSIUS,
            gel_temperature_c: e.gel_temperature - CELSIUS,
            chi: e.crawler.gel().chi(e.gel_temperature, mean_phi),
            mean_phi,
            phase: e.phase.into(),
            cycle: e.cycle as u32 + 1,
            cycles_finished: e.cycles_finished() as u32,
            centre_m: s.centre(),
            back_m: s.back(),
            front_m: s.front(),
            length_m: s.length(),
            anchor_points: e.anchor_points.iter().map(Into::into).collect(),
            last_step_m: e.last_step_m(),
            finished_cycle: match record {
                RecordKind::CycleEnd => finished.map(|c| c.index as u32),
                RecordKind::Sample => None,
            },
        }
    }
}

/// Fields along the particle: node arrays have N + 1 entries (back to front), element arrays N
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "gelcrawl.Profile")]
#[allow(non_snake_case)]
pub struct ProfileMessage {
    /// Simulated time [s]
    pub t_s: f64,
    /// Number of nodes N + 1
    #[schemars(range(min = 2))]
    pub nodes: u32,
    /// Number of elements N
    #[schemars(range(min = 1))]
    pub elements: u32,
    /// Node reference positions X [m]
    pub X_m: Vec<f64>,
    /// Node current positions x [m]
    pub x_m: Vec<f64>,
    /// Node sliding velocities v [m/s]
    pub velocity_m_s: Vec<f64>,
    /// Wall shear stress on the gel at each node: the wall's force on the gel per unit wall area,
    /// along +x [Pa], from the law that ran (exact stick: the static reaction at nodes at rest)
    pub wall_shear_pa: Vec<f64>,
    /// 1 where the node sticks (exact stick law: v = 0; regularised: |v| <= 10 x the stick
    /// scale), the test of the locking verdict; 0 where it slides
    #[schemars(inner(range(min = 0, max = 1)))]
    pub stuck: Vec<u8>,
    /// Element centre reference positions [m]
    pub element_X_m: Vec<f64>,
    /// Polymer fraction per element
    pub phi: Vec<f64>,
    /// Axial strain lambda - 1 per element
    pub strain: Vec<f64>,
    /// Axial stress F / A per element [Pa] (tension positive)
    pub axial_stress_pa: Vec<f64>,
    /// Normal pressure on the wall per element [Pa]
    pub normal_pressure_pa: Vec<f64>,
}

impl ProfileMessage {
    /// Refill from a sample (the buffers are reused between samples).
    pub fn fill(&mut self, e: &Sample) {
        let s = &e.snapshot;
        let c = e.coefficients;
        let n = s.n();
        self.t_s = s.t;
        self.nodes = n as u32 + 1;
        self.elements = n as u32;
        self.X_m.clear();
        self.X_m.extend((0..=n).map(|i| e.reference_x(i)));
        s.positions(&mut self.x_m);
        self.velocity_m_s.clear();
        self.velocity_m_s.extend_from_slice(s.v);
        self.wall_shear_pa.clear();
        self.wall_shear_pa.extend((0..=n).map(|i| e.wall_shear(i)));
        self.stuck.clear();
        self.stuck.extend((0..=n).map(|i| u8::from(e.stuck(i))));
        self.element_X_m.clear();
        self.element_X_m
            .extend((0..n).map(|k| e.element_reference_x(k)));
        self.phi.clear();
        self.phi.extend_from_slice(&c.phi[..n]);
        self.strain.clear();
        self.strain.extend((0..n).map(|k| e.strain(k)));
        self.axial_stress_pa.clear();
        self.axial_stress_pa
            .extend((0..n).map(|k| e.axial_stress(k)));
        self.normal_pressure_pa.clear();
        self.normal_pressure_pa.extend_from_slice(&c.pn[..n]);
    }
}

/// foxglove.Time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    pub sec: u64,
    pub nsec: u64,
}

impl Time {
    pub fn from_ns(ns: u64) -> Time {
        Time {
            sec: ns / 1_000_000_000,
            nsec: ns % 1_000_000_000,
        }
    }
}

/// foxglove.Log (Foxglove's official schema, [`super::schemas::FOXGLOVE_LOG`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogMessage {
    pub timestamp: Time,
    /// 1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL.
    pub level: u8,
    pub message: String,
    pub name: String,
    pub file: String,
    pub line: u32,
}

/// Level INFO of foxglove.Log.
pub const LOG_INFO: u8 = 2;
