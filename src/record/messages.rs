//! The gelcrawl.State and gelcrawl.Profile messages, built from a [`StepEvent`].

use crate::model::Crawler;
use crate::observe::{AnchorPoint, STICK_FACTOR};
use crate::schedule::Phase;
use crate::simulate::StepEvent;
use serde::Serialize;

const CELSIUS: f64 = 273.15;

/// Which kind of state record this is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordKind {
    /// A fixed-interval sample.
    Sample,
    /// The exact state at the end of a cycle (emitted from the accepted step that ends it).
    CycleEnd,
}

pub fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::Swell => "swell",
        Phase::Deswell => "deswell",
    }
}

/// gelcrawl.State (see `schemas::state_schema`).
#[derive(Debug, Clone, Serialize)]
pub struct StateMessage<'a> {
    pub t_s: f64,
    pub t_min: f64,
    pub record: RecordKind,
    pub bath_temperature_k: f64,
    pub gel_temperature_k: f64,
    pub bath_temperature_c: f64,
    pub gel_temperature_c: f64,
    pub chi: f64,
    pub mean_phi: f64,
    pub phase: &'static str,
    pub cycle: usize,
    pub cycles_finished: usize,
    pub centre_m: f64,
    pub back_m: f64,
    pub front_m: f64,
    pub length_m: f64,
    pub anchor_points: &'a [AnchorPoint],
    pub last_step_m: Option<f64>,
    pub finished_cycle: Option<usize>,
}

impl<'a> StateMessage<'a> {
    pub fn new(e: &'a StepEvent, record: RecordKind) -> StateMessage<'a> {
        let s = &e.snapshot;
        let phi = &e.coefficients.phi;
        let mean_phi = phi.iter().sum::<f64>() / phi.len().max(1) as f64;
        StateMessage {
            t_s: s.t,
            t_min: s.t / 60.0,
            record,
            bath_temperature_k: e.bath_temperature,
            gel_temperature_k: e.gel_temperature,
            bath_temperature_c: e.bath_temperature - CELSIUS,
            gel_temperature_c: e.gel_temperature - CELSIUS,
            chi: e.crawler.gel.chi(e.gel_temperature, mean_phi),
            mean_phi,
            phase: phase_name(e.phase),
            cycle: e.cycle + 1,
            cycles_finished: e.last_cycle.map(|c| c.index).unwrap_or(0),
            centre_m: s.centre(),
            back_m: s.back(),
            front_m: s.front(),
            length_m: s.length(),
            anchor_points: e.anchor_points,
            last_step_m: e.last_cycle.map(|c| c.step_m),
            finished_cycle: match record {
                RecordKind::CycleEnd => e.finished_cycle.map(|c| c.index),
                RecordKind::Sample => None,
            },
        }
    }
}

/// gelcrawl.Profile (see `schemas::profile_schema`); the buffers are reused between samples.
#[derive(Debug, Clone, Default, Serialize)]
#[allow(non_snake_case)]
pub struct ProfileMessage {
    pub t_s: f64,
    pub nodes: usize,
    pub elements: usize,
    pub X_m: Vec<f64>,
    pub x_m: Vec<f64>,
    pub velocity_m_s: Vec<f64>,
    pub wall_shear_pa: Vec<f64>,
    pub stuck: Vec<u8>,
    pub element_X_m: Vec<f64>,
    pub phi: Vec<f64>,
    pub strain: Vec<f64>,
    pub axial_stress_pa: Vec<f64>,
    pub normal_pressure_pa: Vec<f64>,
}

impl ProfileMessage {
    /// Refill from an event.
    pub fn fill(&mut self, e: &StepEvent) {
        let s = &e.snapshot;
        let c = e.coefficients;
        let n = s.n();
        self.t_s = s.t;
        self.nodes = n + 1;
        self.elements = n;
        self.X_m.clear();
        self.X_m.extend((0..=n).map(|i| i as f64 * s.dx));
        s.positions(&mut self.x_m);
        self.velocity_m_s.clear();
        self.velocity_m_s.extend_from_slice(s.v);
        self.wall_shear_pa.clear();
        self.wall_shear_pa
            .extend((0..=n).map(|i| e.crawler.wall.shear(c.node_pn[i], s.v[i])));
        self.stuck.clear();
        self.stuck.extend(
            s.v.iter()
                .map(|v| u8::from(v.abs() < STICK_FACTOR * s.v_eps)),
        );
        self.element_X_m.clear();
        self.element_X_m
            .extend((0..n).map(|e| (e as f64 + 0.5) * s.dx));
        self.phi.clear();
        self.phi.extend_from_slice(&c.phi[..n]);
        self.strain.clear();
        self.strain.extend(s.lambda.iter().map(|l| l - 1.0));
        self.axial_stress_pa.clear();
        self.axial_stress_pa
            .extend((0..n).map(|k| Crawler::element_force(c, k, s.v) / c.area[k]));
        self.normal_pressure_pa.clear();
        self.normal_pressure_pa.extend_from_slice(&c.pn[..n]);
    }
}
