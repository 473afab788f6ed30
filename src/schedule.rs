//! The bath temperature schedule and the gel temperature that follows it.
//!
//! Square waves and tables are piecewise linear in time; a first-order thermal lag
//! (dT_gel/dt = (T_bath - T_gel)/tau_T) of a linear input has a closed-form solution, so the gel
//! temperature is exact on every segment and needs no extra state in the ODE.

use crate::heat::{HEAT_MODES, HeatModes};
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

/// The lagged temperatures y_n of the heat modes (docs/model.md §4), one per mode.
type Lagged = [f64; HEAT_MODES];

/// One linear piece of the bath temperature, with the modes' lagged temperatures at its start.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    t0: f64,
    t1: f64,
    bath0: f64,
    slope: f64,
    gel0: Lagged,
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
    /// The gel's temperature as lags of the bath: one of weight 1 (`kinetics.heat = "lag"`)
    /// or the conduction modes (docs/model.md §4).
    modes: HeatModes,
    shape: Shape,
    /// Square wave: length of the cold phase; otherwise phases follow the bath temperature.
    cold_phase: Option<f64>,
    mid: f64,
    breakpoints: Vec<f64>,
    /// `schedule.mode = "protocol"`: the switches so far (docs/model.md §13); None: fixed.
    protocol: Option<ProtocolClock>,
}

/// One switch of the protocol's bath: from `t` the bath ramps linearly over `t_ramp` from
/// `bath0` to the phase's temperature; `gel` holds the modes' lagged temperatures at `t` and
/// `gel_ramp` at the ramp's end. `timed_out`: the phase before it reached `schedule.max_phase`
/// without its event and `schedule.on_timeout = "switch"` ended it there.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Switch {
    t: f64,
    phase: Phase,
    bath0: f64,
    gel: Lagged,
    gel_ramp: Lagged,
    timed_out: bool,
}

/// The protocol schedule's switch times, learnt as the run's events fire (docs/model.md §13).
/// The right-hand side reads the last switch at every call; the list grows only at an event
/// (its capacity is reserved for every cycle, so no allocation), behind a mutex so that the
/// resolved physics stays `Sync`.
#[derive(Debug)]
pub struct ProtocolClock {
    temp_cold: f64,
    temp_hot: f64,
    t_ramp: f64,
    /// The scenario's `schedule.swell_fraction`, `schedule.max_phase` \[s\] and
    /// `schedule.on_timeout`.
    pub swell_fraction: f64,
    pub max_phase: f64,
    pub on_timeout: crate::scenario::OnTimeout,
    switches: std::sync::Mutex<Vec<Switch>>,
}

impl Clone for ProtocolClock {
    fn clone(&self) -> Self {
        ProtocolClock {
            switches: std::sync::Mutex::new(self.switches_vec()),
            ..*self
        }
    }
}

impl PartialEq for ProtocolClock {
    fn eq(&self, other: &Self) -> bool {
        self.temp_cold == other.temp_cold
            && self.temp_hot == other.temp_hot
            && self.t_ramp == other.t_ramp
            && self.swell_fraction == other.swell_fraction
            && self.max_phase == other.max_phase
            && self.on_timeout == other.on_timeout
            && self.switches_vec() == other.switches_vec()
    }
}

impl ProtocolClock {
    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<Switch>> {
        // a panic while holding the lock cannot leave the list half-written (pushes only)
        self.switches.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn switches_vec(&self) -> Vec<Switch> {
        self.lock().clone()
    }

    fn target(&self, phase: Phase) -> f64 {
        match phase {
            Phase::Swell => self.temp_cold,
            Phase::Deswell => self.temp_hot,
        }
    }

    /// The switch of a phase starting at `t` from bath `bath0` and lagged temperatures `gel`.
    fn switch(&self, t: f64, phase: Phase, bath0: f64, gel: Lagged, modes: &HeatModes) -> Switch {
        let target = self.target(phase);
        let gel_ramp = if self.t_ramp > 0.0 {
            let slope = (target - bath0) / self.t_ramp;
            advance(modes, bath0, slope, &gel, self.t_ramp)
        } else {
            gel
        };
        Switch {
            t,
            phase,
            bath0,
            gel,
            gel_ramp,
            timed_out: false,
        }
    }

    /// The switch in force at t: the last one at or before t (the first before it).
    fn at(switches: &[Switch], t: f64) -> Switch {
        match switches.last() {
            Some(last) if t >= last.t => *last,
            _ => {
                let i = switches.partition_point(|s| s.t <= t);
                switches[i.saturating_sub(1)]
            }
        }
    }

    fn bath_of(&self, sw: &Switch, t: f64) -> f64 {
        let target = self.target(sw.phase);
        let dt = t - sw.t;
        if dt >= self.t_ramp {
            target
        } else {
            sw.bath0 + (target - sw.bath0) * (dt.max(0.0) / self.t_ramp)
        }
    }

    fn gel_of(&self, sw: &Switch, t: f64, modes: &HeatModes) -> f64 {
        let target = self.target(sw.phase);
        let dt = (t - sw.t).max(0.0);
        if dt >= self.t_ramp {
            mean(modes, target, 0.0, &sw.gel_ramp, dt - self.t_ramp)
        } else {
            let slope = (target - sw.bath0) / self.t_ramp;
            mean(modes, sw.bath0, slope, &sw.gel, dt)
        }
    }

    /// The modes' lagged temperatures at t.
    fn lagged_of(&self, sw: &Switch, t: f64, modes: &HeatModes) -> Lagged {
        let target = self.target(sw.phase);
        let dt = (t - sw.t).max(0.0);
        if dt >= self.t_ramp {
            advance(modes, target, 0.0, &sw.gel_ramp, dt - self.t_ramp)
        } else {
            let slope = (target - sw.bath0) / self.t_ramp;
            advance(modes, sw.bath0, slope, &sw.gel, dt)
        }
    }
}

/// Every mode's lagged temperature after `dt` on a linear bath ramp from `bath0` with `slope`.
#[inline]
fn advance(modes: &HeatModes, bath0: f64, slope: f64, gel0: &Lagged, dt: f64) -> Lagged {
    let mut out = *gel0;
    for (i, y) in out.iter_mut().enumerate().take(modes.n) {
        *y = lagged(bath0, slope, gel0[i], modes.tau[i], dt);
    }
    out
}

/// The gel's mean temperature after `dt` on a linear bath ramp: rest x bath + sum_n w_n y_n
/// (docs/model.md §4); one lag of weight 1 is that lag, bit for bit.
#[inline]
fn mean(modes: &HeatModes, bath0: f64, slope: f64, gel0: &Lagged, dt: f64) -> f64 {
    if modes.n == 1 && modes.weight[0] == 1.0 {
        return lagged(bath0, slope, gel0[0], modes.tau[0], dt);
    }
    let mut t = modes.rest * (bath0 + slope * dt);
    for i in 0..modes.n {
        t += modes.weight[i] * lagged(bath0, slope, gel0[i], modes.tau[i], dt);
    }
    t
}

/// Every mode at the temperature `t` (the gel at rest in a bath at `t`).
fn uniform(t: f64) -> Lagged {
    [t; HEAT_MODES]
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
    /// The schedule of a gel that lags the bath by `lag` \[s\] (`kinetics.heat = "lag"`).
    pub fn new(s: &Schedule, lag: f64) -> TemperatureSchedule {
        TemperatureSchedule::with_modes(s, HeatModes::lag(lag))
    }

    /// The schedule of a gel whose mean temperature is the weighted lags `modes`.
    pub fn with_modes(s: &Schedule, modes: HeatModes) -> TemperatureSchedule {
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
                    modes,
                    shape: Shape::Sine {
                        mid,
                        amp: 0.5 * (temp_hot - temp_cold),
                        omega: 2.0 * std::f64::consts::PI / period,
                    },
                    cold_phase: None,
                    mid,
                    breakpoints,
                    protocol: None,
                };
            }
        };
        let mut segments = Vec::new();
        let mut gel = uniform(knots[0].1);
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
                gel = advance(&modes, w[0].1, slope, &gel, tb - ta);
                breakpoints.push(tb);
            }
        }
        if let Some(last) = breakpoints.last_mut() {
            *last = end; // exact end time, free of round-off in the offsets
        }
        breakpoints.dedup();
        let protocol = match (&s.protocol, &s.waveform) {
            (
                Some(p),
                Waveform::Square {
                    temp_cold,
                    temp_hot,
                    t_ramp,
                    ..
                },
            ) => {
                let clock = ProtocolClock {
                    temp_cold: *temp_cold,
                    temp_hot: *temp_hot,
                    t_ramp: *t_ramp,
                    swell_fraction: p.swell_fraction,
                    max_phase: p.max_phase,
                    on_timeout: p.on_timeout,
                    switches: std::sync::Mutex::new(Vec::new()),
                };
                let first = clock.switch(0.0, Phase::Swell, *temp_hot, uniform(*temp_hot), &modes);
                {
                    let mut v = clock.lock();
                    v.reserve_exact(2 * s.cycles as usize + 1);
                    v.push(first);
                }
                Some(clock)
            }
            _ => None,
        };
        TemperatureSchedule {
            period,
            cycles: s.cycles,
            modes,
            shape: Shape::Linear(segments),
            cold_phase,
            mid,
            breakpoints,
            protocol,
        }
    }

    /// The protocol's clock (`schedule.mode = "protocol"`), None in fixed mode.
    pub fn protocol(&self) -> Option<&ProtocolClock> {
        self.protocol.as_ref()
    }

    /// Protocol: forget every switch but the run's start (a run begins with this).
    pub fn reset_protocol(&self) {
        if let Some(p) = &self.protocol {
            p.lock().truncate(1);
        }
    }

    /// Protocol: forget every switch but the cycle start at t = 0 (the bath hot, ramping to
    /// cold), with the gel at `gel` \[K\] there: the start of the periodic solver's protocol
    /// cycle under a thermal lag, where the gel temperature is part of the periodic state
    /// (docs/periodic.md, "The protocol's period map"). `gel` = `schedule.temp_hot` is
    /// [`Self::reset_protocol`].
    pub fn reset_protocol_from(&self, gel: f64) {
        if let Some(p) = &self.protocol {
            // one lag (the periodic solver under the protocol refuses conduction's modes,
            // src/limits.rs): its one mode starts at `gel`
            let first = p.switch(0.0, Phase::Swell, p.temp_hot, uniform(gel), &self.modes);
            let mut v = p.lock();
            v.truncate(1);
            match v.first_mut() {
                Some(start) => *start = first,
                None => v.push(first),
            }
        }
    }

    /// Protocol: the gel temperature \[K\] at the last switch (the last event's, or the start),
    /// None in fixed mode.
    pub fn protocol_last_gel(&self) -> Option<f64> {
        self.protocol
            .as_ref()
            .and_then(|p| p.lock().last().map(|s| s.gel[0]))
    }

    /// Protocol: the bath switches to `phase` at `t` (an event, or with `timed_out` the guard
    /// `schedule.max_phase` under `schedule.on_timeout = "switch"`; docs/model.md §13). The
    /// gel temperature is continuous through the switch.
    pub fn switch_protocol(&self, t: f64, phase: Phase, timed_out: bool) {
        if let Some(p) = &self.protocol {
            let bath0 = self.bath(t);
            let gel = p.lagged_of(&ProtocolClock::at(&p.lock(), t), t, &self.modes);
            let sw = Switch {
                timed_out,
                ..p.switch(t, phase, bath0, gel, &self.modes)
            };
            p.lock().push(sw);
        }
    }

    /// Whether a phase of the 0-based cycle `k` ended at `schedule.max_phase` without its event
    /// (`schedule.on_timeout = "switch"`, docs/model.md §13); false in fixed mode.
    pub fn cycle_timed_out(&self, k: usize) -> bool {
        match &self.protocol {
            Some(p) => {
                let v = p.lock();
                (2 * k + 1..=2 * k + 2).any(|i| v.get(i).is_some_and(|s| s.timed_out))
            }
            None => false,
        }
    }

    /// Protocol: the start times of the phases so far (cold, hot, cold, ...), from t = 0.
    pub fn protocol_switch_times(&self) -> Vec<f64> {
        match &self.protocol {
            Some(p) => p.lock().iter().map(|s| s.t).collect(),
            None => Vec::new(),
        }
    }

    /// The cold and hot phase durations of the 0-based cycle `k` [s]: the square wave's
    /// t_cold and t_hot in fixed mode (the durations the schedule imposed), the measured ones
    /// between the events under the protocol (None for a phase not ended), None for a sine or
    /// a table (whose phases are not durations the schedule sets).
    pub fn phase_durations(&self, k: usize, waveform: &Waveform) -> (Option<f64>, Option<f64>) {
        match (&self.protocol, waveform) {
            (Some(p), _) => {
                let v = p.lock();
                let t = |i: usize| v.get(i).map(|s| s.t);
                let (c0, h, c1) = (t(2 * k), t(2 * k + 1), t(2 * k + 2));
                (c0.zip(h).map(|(a, b)| b - a), h.zip(c1).map(|(a, b)| b - a))
            }
            (None, Waveform::Square { t_cold, t_hot, .. }) => (Some(*t_cold), Some(*t_hot)),
            (None, _) => (None, None),
        }
    }

    pub fn period(&self) -> f64 {
        self.period
    }

    pub fn cycles(&self) -> u32 {
        self.cycles
    }

    /// The end of the run \[s\]; infinite under the protocol, whose end is an event.
    pub fn end(&self) -> f64 {
        if self.protocol.is_some() {
            return f64::INFINITY;
        }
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
        if let Some(p) = &self.protocol {
            let sw = ProtocolClock::at(&p.lock(), t);
            return p.bath_of(&sw, t);
        }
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
        if let Some(p) = &self.protocol {
            let sw = ProtocolClock::at(&p.lock(), t);
            return p.gel_of(&sw, t, &self.modes);
        }
        match &self.shape {
            Shape::Linear(segs) => {
                if t <= 0.0 {
                    return mean(&self.modes, segs[0].bath0, 0.0, &segs[0].gel0, 0.0);
                }
                let s = Self::segment(segs, t);
                mean(&self.modes, s.bath0, s.slope, &s.gel0, t.min(s.t1) - s.t0)
            }
            Shape::Sine { mid, amp, omega } => {
                let m = &self.modes;
                if m.n == 1 && m.weight[0] == 1.0 {
                    return Self::sine_lag(*mid, *amp, *omega, m.tau[0], t);
                }
                let mut temp = m.rest * (mid + amp * (omega * t).cos());
                for i in 0..m.n {
                    temp += m.weight[i] * Self::sine_lag(*mid, *amp, *omega, m.tau[i], t);
                }
                temp
            }
        }
    }

    /// A lag `tau` of the sine bath mid + amp cos(omega t) that starts at the bath temperature.
    fn sine_lag(mid: f64, amp: f64, omega: f64, tau: f64, t: f64) -> f64 {
        if tau <= 0.0 {
            return mid + amp * (omega * t).cos();
        }
        // periodic response of the lag to amp cos(wt), plus the decaying transient that
        // starts the gel at the bath temperature
        let d = 1.0 + (omega * tau).powi(2);
        let periodic = |t: f64| amp * ((omega * t).cos() + omega * tau * (omega * t).sin()) / d;
        mid + periodic(t) + (amp - periodic(0.0)) * (-t / tau).exp()
    }

    /// Index (0-based) of the cycle containing t; t exactly at a cycle end belongs to the
    /// cycle it ends.
    pub fn cycle_of(&self, t: f64) -> usize {
        if let Some(p) = &self.protocol {
            // cycle starts strictly before t: a cycle's end belongs to it
            let v = p.lock();
            let begun = v
                .iter()
                .filter(|s| s.phase == Phase::Swell && s.t < t)
                .count();
            return begun.saturating_sub(1);
        }
        let k = (t / self.period).ceil() as usize;
        k.saturating_sub(1)
            .min(self.cycles.saturating_sub(1) as usize)
    }

    /// Phase at time t: the square wave's explicit cold/hot phases, otherwise whether the bath
    /// is colder than the middle of its range.
    pub fn phase(&self, t: f64) -> Phase {
        if let Some(p) = &self.protocol {
            return ProtocolClock::at(&p.lock(), t).phase;
        }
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
                protocol: None,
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
