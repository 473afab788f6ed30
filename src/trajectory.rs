//! One sampled trajectory: the [`Sample`] view the step loop's sampler shows its observer at
//! every fixed-interval sample (docs/model.md §11, "Sampling"), the [`SampleSink`] that consumes
//! samples as they come, and [`Trajectory`], the struct of arrays of the in-memory users (fit,
//! plot, Python, the web crate, the benches).
//!
//! The fields of a sample (positions, stuck flags, wall shear, strains, stresses...) are named
//! once here: the MCAP recorder's profile message (`record::messages::ProfileMessage::fill`),
//! the VTK writer and [`Trajectory::push`] all read them through [`Sample`]'s methods.
//! Streaming sinks (the recorder, the VTK series, recordings reach 4 GB) write each sample and
//! keep nothing; only a [`Trajectory`] collects them.
//!
//! A sample exactly at a cycle end belongs to the cycle that ends there (its phase, its cycle,
//! that cycle's step as the last step): the sampler in `simulate` labels it so before any
//! observer sees it, the one place that decides it.

use crate::model::{Coefficients, Crawler};
use crate::observe::{AnchorPoint, CycleRecord, Snapshot, phase_anchor};
use crate::schedule::Phase;

/// One sampled instant, borrowed from the step loop (nothing is copied).
#[derive(Clone)]
pub struct Sample<'a> {
    pub snapshot: Snapshot<'a>,
    /// The phase the instant belongs to (at a cycle end: the phase of the cycle that ends).
    pub phase: Phase,
    /// 0-based cycle the instant belongs to (at a cycle end: the cycle that ends).
    pub cycle: usize,
    pub bath_temperature: f64,
    pub gel_temperature: f64,
    pub anchor_points: &'a [AnchorPoint],
    /// Coefficients of the velocity problem at this state (phi, p_n, forces...).
    pub coefficients: &'a Coefficients,
    pub crawler: &'a Crawler,
    /// The last finished cycle so far (at a cycle end: the cycle that ends).
    pub last_cycle: Option<&'a CycleRecord>,
}

impl Sample<'_> {
    pub fn t(&self) -> f64 {
        self.snapshot.t
    }
    /// Elements N.
    pub fn elements(&self) -> usize {
        self.snapshot.n()
    }
    /// Cycles finished so far.
    pub fn cycles_finished(&self) -> usize {
        self.last_cycle.map(|c| c.index).unwrap_or(0)
    }
    /// Step of the last finished cycle \[m\].
    pub fn last_step_m(&self) -> Option<f64> {
        self.last_cycle.map(|c| c.step_m)
    }
    /// Mean polymer fraction over the elements.
    pub fn mean_phi(&self) -> f64 {
        let phi = &self.coefficients.phi;
        phi.iter().sum::<f64>() / phi.len().max(1) as f64
    }
    /// Reference position X of node i \[m\].
    pub fn reference_x(&self, i: usize) -> f64 {
        i as f64 * self.snapshot.dx
    }
    /// Reference position of the centre of element k \[m\].
    pub fn element_reference_x(&self, k: usize) -> f64 {
        (k as f64 + 0.5) * self.snapshot.dx
    }
    /// Wall shear stress on the gel at node i along +x \[Pa\] (`Crawler::wall_shear`).
    pub fn wall_shear(&self, i: usize) -> f64 {
        self.crawler
            .wall_shear(self.coefficients, self.snapshot.v, i)
    }
    /// Whether node i sticks (`Snapshot::stuck`, the locking verdict's test).
    pub fn stuck(&self, i: usize) -> bool {
        self.snapshot.stuck(i)
    }
    /// Axial strain lambda - 1 of element k.
    pub fn strain(&self, k: usize) -> f64 {
        self.snapshot.lambda[k] - 1.0
    }
    /// Axial stress F / A of element k \[Pa\] (tension positive).
    pub fn axial_stress(&self, k: usize) -> f64 {
        Crawler::element_force(self.coefficients, k, self.snapshot.v) / self.coefficients.area[k]
    }
}

/// Consumes samples as they come.
pub trait SampleSink {
    fn push(&mut self, s: &Sample) -> crate::Result<()>;
}

/// The samples of a run as a struct of arrays. Node fields hold N + 1 values per sample and
/// element fields N, flattened sample by sample (sample k's nodes are
/// `x_m[k * nodes..(k + 1) * nodes]`); with `profiles` off only the per-sample scalars are kept.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// Whether the node and element fields are kept.
    pub profiles: bool,
    /// Nodes N + 1 and elements N (0 before the first sample).
    pub nodes: usize,
    pub elements: usize,
    /// Node reference positions X \[m\] and element centres' \[m\] (of the first sample).
    pub reference_x_m: Vec<f64>,
    pub element_x_m: Vec<f64>,
    // per sample
    pub time_s: Vec<f64>,
    /// 0-based cycle and phase (a sample at a cycle end: the cycle that ends and its phase).
    pub cycle: Vec<usize>,
    pub phase: Vec<Phase>,
    pub cycles_finished: Vec<usize>,
    pub last_step_m: Vec<Option<f64>>,
    pub bath_temperature_k: Vec<f64>,
    pub gel_temperature_k: Vec<f64>,
    pub back_m: Vec<f64>,
    pub centre_m: Vec<f64>,
    pub front_m: Vec<f64>,
    pub length_m: Vec<f64>,
    /// Anchor points of every sample, sample k's at `anchor_start[k]..anchor_start[k + 1]`.
    pub anchor_points: Vec<AnchorPoint>,
    pub anchor_start: Vec<usize>,
    /// The anchor point of the sample's phase (`observe::phase_anchor`), if any.
    pub phase_anchor: Vec<Option<AnchorPoint>>,
    // per sample and node
    pub x_m: Vec<f64>,
    pub velocity_m_s: Vec<f64>,
    pub stuck: Vec<bool>,
    pub wall_shear_pa: Vec<f64>,
    // per sample and element
    pub strain: Vec<f64>,
    pub phi: Vec<f64>,
    pub area_m2: Vec<f64>,
    pub axial_stress_pa: Vec<f64>,
    pub normal_pressure_pa: Vec<f64>,
    /// Reused for the positions of one sample.
    scratch: Vec<f64>,
}

impl Trajectory {
    /// An empty trajectory; `profiles` keeps the node and element fields too.
    pub fn new(profiles: bool) -> Trajectory {
        Trajectory {
            profiles,
            anchor_start: vec![0],
            ..Trajectory::default()
        }
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Drops every sample, keeping the buffers (a one-sample buffer of a streaming sink).
    pub fn clear(&mut self) {
        for v in [
            &mut self.reference_x_m,
            &mut self.element_x_m,
            &mut self.time_s,
            &mut self.bath_temperature_k,
            &mut self.gel_temperature_k,
            &mut self.back_m,
            &mut self.centre_m,
            &mut self.front_m,
            &mut self.length_m,
            &mut self.x_m,
            &mut self.velocity_m_s,
            &mut self.wall_shear_pa,
            &mut self.strain,
            &mut self.phi,
            &mut self.area_m2,
            &mut self.axial_stress_pa,
            &mut self.normal_pressure_pa,
        ] {
            v.clear();
        }
        self.cycle.clear();
        self.phase.clear();
        self.cycles_finished.clear();
        self.last_step_m.clear();
        self.anchor_points.clear();
        self.anchor_start.clear();
        self.anchor_start.push(0);
        self.phase_anchor.clear();
        self.stuck.clear();
    }

    /// The anchor points of sample k.
    pub fn anchor_points_of(&self, k: usize) -> &[AnchorPoint] {
        &self.anchor_points[self.anchor_start[k]..self.anchor_start[k + 1]]
    }

    /// The node field `field` (one of the node arrays) of sample k.
    pub fn nodes_of<'f, T>(&self, field: &'f [T], k: usize) -> &'f [T] {
        &field[k * self.nodes..(k + 1) * self.nodes]
    }

    /// The element field `field` (one of the element arrays) of sample k.
    pub fn elements_of<'f, T>(&self, field: &'f [T], k: usize) -> &'f [T] {
        &field[k * self.elements..(k + 1) * self.elements]
    }
}

impl SampleSink for Trajectory {
    fn push(&mut self, s: &Sample) -> crate::Result<()> {
        if self.anchor_start.is_empty() {
            self.anchor_start.push(0);
        }
        let snap = &s.snapshot;
        let n = snap.n();
        if self.time_s.is_empty() {
            self.nodes = n + 1;
            self.elements = n;
            if self.profiles {
                self.reference_x_m.clear();
                self.reference_x_m.extend((0..=n).map(|i| s.reference_x(i)));
                self.element_x_m.clear();
                self.element_x_m
                    .extend((0..n).map(|k| s.element_reference_x(k)));
            }
        } else if n != self.elements {
            return Err(crate::Error::failed(format!(
                "a sample of {n} elements in a trajectory of {}",
                self.elements
            )));
        }
        self.time_s.push(snap.t);
        self.cycle.push(s.cycle);
        self.phase.push(s.phase);
        self.cycles_finished.push(s.cycles_finished());
        self.last_step_m.push(s.last_step_m());
        self.bath_temperature_k.push(s.bath_temperature);
        self.gel_temperature_k.push(s.gel_temperature);
        self.back_m.push(snap.back());
        self.centre_m.push(snap.centre());
        self.front_m.push(snap.front());
        self.length_m.push(snap.length());
        self.anchor_points.extend_from_slice(s.anchor_points);
        self.anchor_start.push(self.anchor_points.len());
        self.phase_anchor
            .push(phase_anchor(s.anchor_points, snap.v, snap.dx, s.phase).copied());
        if self.profiles {
            let c = s.coefficients;
            snap.positions(&mut self.scratch);
            self.x_m.extend_from_slice(&self.scratch);
            self.velocity_m_s.extend_from_slice(snap.v);
            self.stuck.extend((0..=n).map(|i| s.stuck(i)));
            self.wall_shear_pa.extend((0..=n).map(|i| s.wall_shear(i)));
            self.strain.extend((0..n).map(|k| s.strain(k)));
            self.phi.extend_from_slice(&c.phi[..n]);
            self.area_m2.extend_from_slice(&c.area[..n]);
            self.axial_stress_pa
                .extend((0..n).map(|k| s.axial_stress(k)));
            self.normal_pressure_pa.extend_from_slice(&c.pn[..n]);
        }
        Ok(())
    }
}

/// A step observer that sends the samples at `interval` \[s\] to `sink` and every accepted
/// step to `steps` (e.g. a progress report): how an in-memory user collects a [`Trajectory`].
pub struct Sampled<'o, K: SampleSink> {
    pub interval: f64,
    pub sink: K,
    pub steps: &'o mut dyn crate::simulate::StepObserver,
}

impl<K: SampleSink> crate::simulate::StepObserver for Sampled<'_, K> {
    fn step(&mut self, e: &crate::simulate::StepEvent) -> crate::Result<()> {
        self.steps.step(e)
    }
    fn sample_interval(&self) -> Option<f64> {
        Some(self.interval)
    }
    fn sample(&mut self, s: &Sample) -> crate::Result<()> {
        self.sink.push(s)
    }
}
