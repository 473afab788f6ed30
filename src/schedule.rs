//! The bath temperature schedule and the gel temperature that follows it.
//!
//! Square waves and tables are piecewise linear in time; a first-order thermal lag
//! (dT_gel/dt = (T_bath - T_gel)/tau_T) of a linear input has a closed-form solution, so the gel
//! temperature is exact on every segment and needs no extra state in the ODE.

use crate::scenario::{Schedule, Waveform};
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Cold bath: the gel swells.
    Swell,
    /// Hot bath: the gel shrinks.
    Deswell,
}

impl Phase {
    /// The phase's key in recordings and CSV tables: "swell" or "deswell".
    pub fn key(self) -> &'static str {
        match self {
            Phase::Swell => "swell",
            Phase::Deswell => "deswell",
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Phase::Swell => "swell (cold)",
            Phase::Deswell => "deswell (hot)",
        }
    }
}

/// One linear piece of the bath temperature, with the gel temperature at its start.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    t0: f64,
    t1: f64,
    bath0: f64,
    slope: f64,
    gel0: f64,
}

#[derive(Debug, Clone, PartialEq)]
enum Shape {
    Linear(Vec<Segment>),
    Sine { mid: f64, amp: f64, omega: f64 },
}

/// The resolved temperature history of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct TemperatureSchedule {
    period: f64,
    cycles: u32,
    lag: f64,
    shape: Shape,
    /// Square wave: length of the cold phase; otherwise phases follow the bath temperature.
    cold_phase: Option<f64>,
    mid: f64,
    breakpoints: Vec<f64>,
}

/// Gel temperature after `dt` on a linear bath ramp starting at `bath0` with `slope`, from gel
/// temperature `gel0`, lag `tau`.
#[inline]
fn lagged(bath0: f64, slope: f64, gel0: f64, tau: f64, dt: f64) -> f64 {
    if tau <= 0.0 {
        return bath0 + slope * dt;
    }
    let particular = bath0 + slope * (dt - tau);
    particular + (gel0 - (bath0 - slope * tau)) * (-dt / tau).exp()
}

impl TemperatureSchedule {
    pub fn new(s: &Schedule, lag: f64) -> TemperatureSchedule {
        let period = s.period();
        let end = period * s.cycles as f64;
        // knots of one period as (time, temperature), jumps allowed (repeated times)
        let (knots, cold_phase, mid): (Vec<(f64, f64)>, Option<f64>, f64) = match &s.waveform {
            Waveform::Square {
                temp_cold,
                temp_hot,
                t_cold,
                t_hot,
                t_ramp,
            } => (
                vec![
                    (0.0, *temp_hot),
                    (*t_ramp, *temp_cold),
                    (*t_cold, *temp_cold),
                    (t_cold + t_ramp, *temp_hot),
                    (t_cold + t_hot, *temp_hot),
                ],
                Some(*t_cold),
                0.5 * (temp_cold + temp_hot),
            ),
            Waveform::Table { points } => {
                let lo = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
                let hi = points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
                (points.clone(), None, 0.5 * (lo + hi))
            }
            Waveform::Sine {
                temp_cold,
                temp_hot,
                period,
            } => {
                let mid = 0.5 * (temp_cold + temp_hot);
                let mut breakpoints: Vec<f64> = (1..=s.cycles).map(|k| k as f64 * period).collect();
                breakpoints.dedup();
                return TemperatureSchedule {
                    period: *period,
                    cycles: s.cycles,
                    lag,
                    shape: Shape::Sine {
                        mid,
                        amp: 0.5 * (temp_hot - temp_cold),
                        omega: 2.0 * std::f64::consts::PI / period,
                    },
                    cold_phase: None,
                    mid,
                    breakpoints,
                };
            }
        };
        let mut segments = Vec::new();
        let mut gel = knots[0].1;
        let mut breakpoints = Vec::new();
        for k in 0..s.cycles {
            let offset = k as f64 * period;
            for w in knots.windows(2) {
                let (ta, tb) = (w[0].0 + offset, w[1].0 + offset);
                if tb <= ta {
                    continue; // a jump: the next segment starts from the new temperature
                }
                let slope = (w[1].1 - w[0].1) / (tb - ta);
                segments.push(Segment {
                    t0: ta,
                    t1: tb,
                    bath0: w[0].1,
                    slope,
                    gel0: gel,
                });
                gel = lagged(w[0].1, slope, gel, lag, tb - ta);
                breakpoints.push(tb);
            }
        }
        if let Some(last) = breakpoints.last_mut() {
            *last = end; // exact end time, free of round-off in the offsets
        }
        breakpoints.dedup();
        TemperatureSchedule {
            period,
            cycles: s.cycles,
            lag,
            shape: Shape::Linear(segments),
            cold_phase,
            mid,
            breakpoints,
        }
    }

    pub fn period(&self) -> f64 {
        self.period
    }

    pub fn cycles(&self) -> u32 {
        self.cycles
    }

    pub fn end(&self) -> f64 {
        self.period * self.cycles as f64
    }

    /// Times where the forcing is not smooth (ramp ends, phase switches, cycle ends), ending
    /// with the end of the run. The integrator stops exactly at each.
    pub fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    fn segment(segments: &[Segment], t: f64) -> &Segment {
        let i = segments.partition_point(|s| s.t1 < t);
        &segments[i.min(segments.len() - 1)]
    }

    /// Bath temperature at time t \[K\].
    pub fn bath(&self, t: f64) -> f64 {
        match &self.shape {
            Shape::Linear(segs) => {
                if t <= 0.0 {
                    return segs[0].bath0;
                }
                let s = Self::segment(segs, t);
                s.bath0 + s.slope * (t.min(s.t1) - s.t0)
            }
            Shape::Sine { mid, amp, omega } => mid + amp * (omega * t).cos(),
        }
    }

    /// Gel temperature at time t \[K\] (equal to the bath's without thermal lag).
    pub fn gel(&self, t: f64) -> f64 {
        match &self.shape {
            Shape::Linear(segs) => {
                if t <= 0.0 {
                    return segs[0].gel0;
                }
                let s = Self::segment(segs, t);
                lagged(s.bath0, s.slope, s.gel0, self.lag, t.min(s.t1) - s.t0)
            }
            Shape::Sine { mid, amp, omega } => {
                let tau = self.lag;
                if tau <= 0.0 {
                    return mid + amp * (omega * t).cos();
                }
                // periodic response of the lag to amp cos(wt), plus the decaying transient that
                // starts the gel at the bath temperature
                let d = 1.0 + (omega * tau).powi(2);
                let periodic =
                    |t: f64| amp * ((omega * t).cos() + omega * tau * (omega * t).sin()) / d;
                mid + periodic(t) + (amp - periodic(0.0)) * (-t / tau).exp()
            }
        }
    }

    /// Index (0-based) of the cycle containing t; t exactly at a cycle end belongs to the
    /// cycle it ends.
    pub fn cycle_of(&self, t: f64) -> usize {
        let k = (t / self.period).ceil() as usize;
        k.saturating_sub(1)
            .min(self.cycles.saturating_sub(1) as usize)
    }

    /// Phase at time t: the square wave's explicit cold/hot phases, otherwise whether the bath
    /// is colder than the middle of its range.
    pub fn phase(&self, t: f64) -> Phase {
        match self.cold_phase {
            Some(t_cold) => {
                let tau = t - self.period * (t / self.period).floor();
                if tau < t_cold {
                    Phase::Swell
                } else {
                    Phase::Deswell
                }
            }
            None => {
                if self.bath(t) < self.mid {
                    Phase::Swell
                } else {
                    Phase::Deswell
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(lag: f64) -> TemperatureSchedule {
        TemperatureSchedule::new(
            &Schedule {
                waveform: Waveform::Square {
                    temp_cold: 295.15,
                    temp_hot: 315.15,
                    t_cold: 120.0,
                    t_hot: 360.0,
                    t_ramp: 5.0,
                },
                cycles: 3,
                settle_rtol: None,
            },
            lag,
        )
    }

    #[test]
    fn square_wave_shape_and_breakpoints() {
        let s = square(0.0);
        assert_eq!(s.bath(0.0), 315.15);
        assert!((s.bath(2.5) - 305.15).abs() < 1e-9);
        assert_eq!(s.bath(60.0), 295.15);
        assert!((s.bath(122.5) - 305.15).abs() < 1e-9);
        assert_eq!(s.bath(480.0 + 60.0), 295.15);
        assert_eq!(s.breakpoints().len(), 12);
        assert_eq!(*s.breakpoints().last().unwrap(), 1440.0);
        assert_eq!(s.phase(10.0), Phase::Swell);
        assert_eq!(s.phase(130.0), Phase::Deswell);
        assert_eq!(s.cycle_of(480.0), 0);
        assert_eq!(s.cycle_of(480.1), 1);
    }

    #[test]
    fn thermal_lag_solves_its_ode() {
        // integrate dT/dt = (T_bath - T)/tau with small explicit steps and compare
        let tau = 30.0;
        let s = square(tau);
        let (mut t, mut temp, dt) = (0.0, 315.15, 1e-3);
        while t < 700.0 {
            let k1 = (s.bath(t) - temp) / tau;
            let k2 = (s.bath(t + dt) - (temp + dt * k1)) / tau;
            temp += 0.5 * dt * (k1 + k2);
            t += dt;
            if (t % 50.0) < dt {
                assert!(
                    (temp - s.gel(t)).abs() < 1e-5,
                    "t = {t}: {temp} vs {}",
                    s.gel(t)
                );
            }
        }
    }
}
