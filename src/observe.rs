//! Observables of the crawler (docs/model.md §8): centre, ends and length, anchor points
//! (zero crossings of the nodal velocity), strains, stick/slip, the step of each cycle and the
//! friction-locking verdict.

use crate::schedule::Phase;
use serde::Serialize;

/// A node counts as stuck when |v| <= STICK_FACTOR x the snapshot's `v_eps`: regularisation
/// creep of a stuck core runs at a few v_eps, real sliding at 1e-7..1e-5 m/s. The simulation
/// passes min(v_eps, V_EPS_WARN_FRACTION L0 eps_S / tau_swell) (`derived`): a regularisation
/// so large that its creep is comparable with real sliding does not make sliding nodes count as
/// stuck. With the exact stick law the snapshot's v_eps is 0: stuck means exactly at rest, from
/// the active set (docs/friction.md).
pub const STICK_FACTOR: f64 = 10.0;

/// A run is reported friction-locked when a core at least this fraction of L0 stays stuck
/// through a whole swelling phase (an unlocked crawler's anchor point moves, so no finite core
/// stays stuck; near the AP the stuck window is ~ STICK_FACTOR v_eps / (dv/dX), microns).
pub const LOCKED_CORE_FRACTION: f64 = 0.05;

/// One anchor point: where the nodal velocity changes sign.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AnchorPoint {
    /// Reference position X_AP \[m\].
    pub reference_m: f64,
    /// Current position x_AP \[m\].
    pub position_m: f64,
    /// alpha = 1 - 2 X_AP / L0 (3.6): +1 at the back, -1 at the front.
    pub alpha: f64,
    /// True where v goes from backward (behind) to forward (in front): the AP of an extension.
    pub extending: bool,
}

/// The kinematic state of the chain at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot<'a> {
    pub t: f64,
    /// Stretches lambda_e (N) and back-end position x_0.
    pub lambda: &'a [f64],
    pub x0: f64,
    /// Node velocities (N + 1).
    pub v: &'a [f64],
    pub dx: f64,
    pub v_eps: f64,
}

impl Snapshot<'_> {
    pub fn n(&self) -> usize {
        self.lambda.len()
    }
    pub fn reference_length(&self) -> f64 {
        self.dx * self.n() as f64
    }
    pub fn length(&self) -> f64 {
        self.lambda.iter().sum::<f64>() * self.dx
    }
    pub fn back(&self) -> f64 {
        self.x0
    }
    pub fn front(&self) -> f64 {
        self.x0 + self.length()
    }
    /// The paper's geometric centre (x_0 + x_N)/2.
    pub fn centre(&self) -> f64 {
        self.x0 + 0.5 * self.length()
    }
    /// Current node positions.
    pub fn positions(&self, out: &mut Vec<f64>) {
        out.clear();
        let mut x = self.x0;
        out.push(x);
        for l in self.lambda {
            x += l * self.dx;
            out.push(x);
        }
    }
    /// Largest strain lambda - 1 along the particle, reconstructed to second order
    /// (docs/model.md §8): the element strains are second-order values at the element centres,
    /// so the maximum of the largest element and its two neighbours is the vertex of the
    /// parabola through them (clamped to that stencil), and at an end element the linear
    /// extrapolation of the two end elements to the end node. Never below the largest element.
    pub fn eps_max(&self) -> f64 {
        let l = self.lambda;
        let n = l.len();
        let (mut i, mut best) = (0, f64::NEG_INFINITY);
        for (e, &x) in l.iter().enumerate() {
            if x > best {
                (i, best) = (e, x);
            }
        }
        if n < 3 {
            return best - 1.0;
        }
        let peak = if i == 0 {
            1.5 * l[0] - 0.5 * l[1]
        } else if i == n - 1 {
            1.5 * l[n - 1] - 0.5 * l[n - 2]
        } else {
            let (a, b, c) = (l[i - 1], l[i], l[i + 1]);
            let curv = a - 2.0 * b + c;
            if curv < 0.0 {
                // vertex offset (a - c) / (2 curv) is within [-1/2, 1/2] since b is the largest
                b - (a - c) * (a - c) / (8.0 * curv)
            } else {
                b
            }
        };
        peak.max(best) - 1.0
    }
    /// Strain at reference position X, linear between element centres.
    pub fn strain_at(&self, x_ref: f64) -> f64 {
        let n = self.n();
        let s = (x_ref / self.dx - 0.5).clamp(0.0, (n - 1) as f64);
        let e = (s.floor() as usize).min(n - 1);
        let f = s - e as f64;
        let next = (e + 1).min(n - 1);
        (1.0 - f) * self.lambda[e] + f * self.lambda[next] - 1.0
    }
    /// Whether node i sticks: |v_i| <= STICK_FACTOR x the snapshot's stick scale `v_eps`, i.e.
    /// exactly at rest (v_i = 0) under the exact stick law. The one stuck test of the crate:
    /// the locking verdict ([`CycleTracker::observe`]), the anchor points and every recorded
    /// `stuck` field (MCAP, VTK, Python, through `record::messages::ProfileMessage::fill`) use
    /// it (docs/model.md §8).
    #[inline]
    pub fn stuck(&self, i: usize) -> bool {
        self.v[i].abs() <= STICK_FACTOR * self.v_eps
    }
    /// Anchor points: sign changes of the velocity between consecutive sliding nodes j < i
    /// (stuck nodes, |v| below STICK_FACTOR v_eps, are skipped so creep noise does not count;
    /// docs/model.md §8). Between neighbours (i = j + 1) the AP is the zero of v interpolated
    /// linearly in X. Across a stuck core (nodes j+1..i-1) it is the core's centre, its two
    /// edges located inside their elements by [`Snapshot::core_edge`]: then alpha is the
    /// paper's (3.6) (L+ - L-)/L0 with L+-, the lengths sliding on either side of the core.
    pub fn anchor_points(&self, out: &mut Vec<AnchorPoint>) {
        out.clear();
        let l0 = self.reference_length();
        let mut prev: Option<usize> = None;
        let mut x_cur = self.x0;
        for i in 0..=self.n() {
            if i > 0 {
                x_cur += self.lambda[i - 1] * self.dx;
            }
            if self.stuck(i) {
                continue;
            }
            if let Some(j) = prev {
                let (vj, vi) = (self.v[j], self.v[i]);
                if vj.signum() != vi.signum() {
                    let xj = self.x0 + self.lambda[..j].iter().sum::<f64>() * self.dx;
                    let (xr, position) = if i == j + 1 {
                        let f = vj / (vj - vi);
                        // current position: interpolate the node positions between j and i
                        ((j as f64 + f) * self.dx, xj + f * (x_cur - xj))
                    } else {
                        let back = self.core_edge(j, true);
                        let front = self.core_edge(i, false);
                        let xr = 0.5 * (back + front);
                        // current position: along the chain's piecewise-linear x(X)
                        let e = ((xr / self.dx) as usize).clamp(j, i - 1);
                        let xe = xj + self.lambda[j..e].iter().sum::<f64>() * self.dx;
                        (xr, xe + (xr - e as f64 * self.dx) * self.lambda[e])
                    };
                    out.push(AnchorPoint {
                        reference_m: xr,
                        position_m: position,
                        alpha: 1.0 - 2.0 * xr / l0,
                        extending: vj < 0.0,
                    });
                }
            }
            prev = Some(i);
        }
    }

    /// Reference position of the edge of a stuck core next to sliding node `j`: ahead of it
    /// (`ahead`, the core's back edge) or behind it (the front edge), within the element
    /// between `j` and its stuck neighbour k (docs/model.md §8). The edge is where the stuck
    /// test's level |v| = STICK_FACTOR v_eps is crossed. Under the regularised law (a level
    /// above 0) |v| crosses it with a non-zero slope: linear interpolation of |v| between j
    /// and k, second order. Under the exact law the level is 0 and the velocity touches it
    /// tangentially (F and s_eq are continuous across the edge and dv/dX = 0 in the core, so
    /// v ~ (X - X_edge)^2): the edge is the zero of the linear extrapolation of sqrt|v| from j
    /// and the sliding node beyond it, also second order. Clamped to the element; its midpoint
    /// when the velocity does not fall towards the core.
    pub fn core_edge(&self, j: usize, ahead: bool) -> f64 {
        let level = STICK_FACTOR * self.v_eps;
        let step = |k: usize| {
            if ahead {
                k.checked_add(1)
            } else {
                k.checked_sub(1)
            }
        };
        let k = step(j).filter(|&k| k <= self.n());
        let beyond = if ahead {
            j.checked_sub(1)
        } else {
            j.checked_add(1)
        };
        let beyond = beyond.filter(|&b| b <= self.n() && !self.stuck(b));
        let a = self.v[j].abs();
        let d = match (k, beyond) {
            (Some(k), _) if level > 0.0 && a > self.v[k].abs() => {
                (a - level) / (a - self.v[k].abs())
            }
            (_, Some(b)) if level == 0.0 && self.v[b].abs() > a && self.v[b] * self.v[j] > 0.0 => {
                let (sa, sb) = (a.sqrt(), self.v[b].abs().sqrt());
                sa / (sb - sa)
            }
            _ => 0.5,
        }
        .clamp(0.0, 1.0);
        let dir = if ahead { 1.0 } else { -1.0 };
        (j as f64 + dir * d) * self.dx
    }
}

/// What one cycle did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleRecord {
    /// 1-based cycle number.
    pub index: usize,
    /// Displacement of the centre over the cycle \[m\].
    pub step_m: f64,
    /// Centre and length at the end of the cycle \[m\].
    pub centre_m: f64,
    pub length_m: f64,
    /// Mean alpha of the extension AP while swelling, and of the contraction AP while
    /// shrinking, weighted by the rate of length change (null when no AP existed).
    pub alpha_swell: Option<f64>,
    pub alpha_deswell: Option<f64>,
    /// Largest strain anywhere during the cycle.
    pub eps_max: f64,
    /// Strain at the swelling AP at the end of the swelling phase.
    pub eps_ap: Option<f64>,
    /// Strain of the back and front end elements at the end of the swelling phase.
    pub eps_back_swell: f64,
    pub eps_front_swell: f64,
    /// Longest run of nodes stuck through the whole swelling phase [m of reference length].
    pub stuck_length_m: f64,
    /// The same as a fraction of the reference length L0.
    pub stuck_fraction: f64,
    /// Largest number of velocity sign changes seen at one instant of the cycle.
    pub max_sign_changes: usize,
    /// Time at the end of the cycle \[s\].
    pub end_s: f64,
    /// Durations of the cold and hot phases \[s\]: the square wave's t_cold and t_hot in fixed
    /// mode, the measured ones between the events under `schedule.mode = "protocol"`
    /// (docs/model.md §13); null for a sine or a table.
    pub cold_s: Option<f64>,
    pub hot_s: Option<f64>,
    /// Whether a phase of the cycle ended at `schedule.max_phase` without its event
    /// (`schedule.on_timeout = "switch"`, docs/model.md §13); false in fixed mode.
    pub timed_out: bool,
    /// Smallest length at the accepted steps of the cycle \[m\] (with the start's): the
    /// undershoot below L0 from the ramp and the thermal lag.
    pub min_length_m: f64,
    /// Time from the start of the cold phase (its ramp) to 0.9 of the phase's largest length
    /// rise \[s\], and from the start of the hot phase to 0.9 of its largest fall, located on
    /// the cubic Hermite interpolant of (L, dL/dt) between accepted steps (docs/model.md §8,
    /// "Swell and deswell times"); null when the length did not rise (fall), or for a sine or
    /// a table. Under short fixed phases this times a truncated rise.
    pub swell_time_s: Option<f64>,
    pub deswell_time_s: Option<f64>,
}

/// The fraction of a phase's largest length change whose first crossing times the phase
/// (`CycleRecord::swell_time_s`, `deswell_time_s`).
pub const PHASE_TIME_FRACTION: f64 = 0.9;

/// The larger of two values, NaN if either is (`f64::max` drops a NaN, so a maximum over
/// values one of which is NaN would look valid).
/// Accepted steps per phase the swell/deswell-time log holds before it grows.
const PHASE_LOG_CAPACITY: usize = 4096;

pub fn max_or_nan(m: f64, x: f64) -> f64 {
    if m.is_nan() || x.is_nan() {
        f64::NAN
    } else {
        m.max(x)
    }
}

/// The time, from the first point, at which `sign` (L - L_first) first reaches `fraction` of
/// its largest value over `points` = (t, L, dL/dt) in time order (`sign` = +1: a rise, -1: a
/// fall); None when it never rises above zero. The crossing is bracketed by the first point at
/// or above the threshold and the one before, and located on the cubic Hermite interpolant of L
/// and dL/dt between them (interpolation error h^4 max|L''''| / 384 over a step h) to 1e-9 of
/// the step by Brent's method (docs/model.md §8).
pub fn crossing_time(points: &[[f64; 3]], sign: f64, fraction: f64) -> Option<f64> {
    let first = points.first()?;
    let (t_start, l_start) = (first[0], first[1]);
    let rise = |p: &[f64; 3]| sign * (p[1] - l_start);
    let top = points.iter().map(rise).fold(f64::NEG_INFINITY, max_or_nan);
    if top.is_nan() || top <= 0.0 {
        return None;
    }
    let target = fraction * top;
    let i = points.iter().position(|p| rise(p) >= target)?;
    if i == 0 {
        return Some(0.0);
    }
    let (a, b) = (&points[i - 1], &points[i]);
    let h = b[0] - a[0];
    if h.is_nan() || h <= 0.0 {
        return Some(b[0] - t_start);
    }
    let (u0, u1) = (rise(a), rise(b));
    let (d0, d1) = (sign * a[2] * h, sign * b[2] * h);
    let hermite = |s: f64| {
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * u0
            + (s3 - 2.0 * s2 + s) * d0
            + (-2.0 * s3 + 3.0 * s2) * u1
            + (s3 - s2) * d1
            - target
    };
    let s = crate::optim1d::brent_root(hermite, 0.0, 1.0, 1e-9).unwrap_or(1.0);
    Some(a[0] + s * h - t_start)
}

#[derive(Debug, Clone, Default)]
struct PhaseAccumulator {
    alpha_weighted: f64,
    weight: f64,
    /// Per node: stuck at every observation of the phase so far.
    stuck_throughout: Vec<bool>,
    observed: bool,
}

impl PhaseAccumulator {
    fn reset(&mut self, nodes: usize) {
        self.alpha_weighted = 0.0;
        self.weight = 0.0;
        self.stuck_throughout.clear();
        self.stuck_throughout.resize(nodes, true);
        self.observed = false;
    }
    fn alpha(&self) -> Option<f64> {
        (self.weight > 0.0).then(|| self.alpha_weighted / self.weight)
    }
    fn longest_stuck_run(&self) -> usize {
        let (mut best, mut run) = (0, 0);
        for &s in &self.stuck_throughout {
            run = if s { run + 1 } else { 0 };
            best = best.max(run);
        }
        best
    }
}

/// Accumulates per-cycle observables from the accepted steps of a run.
#[derive(Debug, Clone)]
pub struct CycleTracker {
    n_nodes: usize,
    dx: f64,
    current_cycle: usize,
    cycle_start_centre: f64,
    centre_history: Vec<f64>,
    swell: PhaseAccumulator,
    deswell: PhaseAccumulator,
    eps_max: f64,
    eps_ap: Option<f64>,
    eps_ends: (f64, f64),
    max_sign_changes: usize,
    prev_length: Option<(f64, f64)>,
    /// alpha of the extension and of the contraction AP at the last observation (the phase
    /// means integrate alpha by the trapezoid rule over each step).
    prev_alpha: (Option<f64>, Option<f64>),
    /// Smallest length at the observations of the cycle so far.
    min_length: f64,
    aps: Vec<AnchorPoint>,
    /// (t, L, dL/dt) of the current phase's observations from its start (the observation
    /// before its first step), for its swell or deswell time; cleared, not freed, per phase.
    phase_log: Vec<[f64; 3]>,
    log_phase: Option<Phase>,
    last_point: [f64; 3],
    phase_times: (Option<f64>, Option<f64>),
    pub cycles: Vec<CycleRecord>,
}

impl CycleTracker {
    pub fn new(initial: &Snapshot) -> CycleTracker {
        let n_nodes = initial.n() + 1;
        let mut t = CycleTracker {
            n_nodes,
            dx: initial.dx,
            current_cycle: 0,
            cycle_start_centre: initial.centre(),
            centre_history: vec![initial.centre()],
            swell: PhaseAccumulator::default(),
            deswell: PhaseAccumulator::default(),
            eps_max: initial.eps_max(),
            eps_ap: None,
            eps_ends: (0.0, 0.0),
            max_sign_changes: 0,
            prev_length: Some((initial.t, initial.length())),
            prev_alpha: (None, None),
            min_length: initial.length(),
            aps: Vec::new(),
            // room for a phase of PHASE_LOG_CAPACITY accepted steps (the default run takes
            // about 100 per phase); the log is cleared, not freed, between phases, so it
            // reallocates only when a phase is longer than every earlier one
            phase_log: Vec::with_capacity(PHASE_LOG_CAPACITY),
            log_phase: None,
            last_point: point(initial),
            phase_times: (None, None),
            cycles: Vec::new(),
        };
        t.swell.reset(n_nodes);
        t.deswell.reset(n_nodes);
        initial.anchor_points(&mut t.aps);
        t.prev_alpha = t.phase_alphas(initial);
        t
    }

    /// alpha of the phase anchor of a swelling and of a shrinking phase in `s`, from the
    /// anchor points last found (`self.aps`, of `s`).
    fn phase_alphas(&self, s: &Snapshot) -> (Option<f64>, Option<f64>) {
        let of = |phase| phase_anchor(&self.aps, s.v, self.dx, phase).map(|a| a.alpha);
        (of(Phase::Swell), of(Phase::Deswell))
    }

    /// Centres at the start of the run and at the end of every finished cycle.
    pub fn centre_history(&self) -> &[f64] {
        &self.centre_history
    }

    /// Anchor points found at the last observation.
    pub fn last_anchor_points(&self) -> &[AnchorPoint] {
        &self.aps
    }

    /// Observe an accepted step ending at `s.t`; `phase` is that of the step's interval.
    pub fn observe(&mut self, s: &Snapshot, phase: Phase) {
        if self.log_phase != Some(phase) {
            // the phase began at the previous observation (phases switch at breakpoints or
            // events, where an accepted step ends)
            self.close_phase();
            self.log_phase = Some(phase);
            self.phase_log.push(self.last_point);
        }
        self.last_point = point(s);
        self.phase_log.push(self.last_point);
        let length = s.length();
        self.min_length = self.min_length.min(length);
        // the phase means weight alpha by |dL| over each step (the rate of length change
        // integrated over the step), alpha integrated by the trapezoid rule: the mean of the
        // phase AP's alpha at the step's two ends, or the one end where it exists
        let weight = match self.prev_length {
            Some((t0, l0)) if s.t > t0 => (length - l0).abs(),
            _ => 0.0,
        };
        self.prev_length = Some((s.t, length));
        s.anchor_points(&mut self.aps);
        self.max_sign_changes = self.max_sign_changes.max(self.aps.len());
        self.eps_max = self.eps_max.max(s.eps_max());
        let alphas = self.phase_alphas(s);
        let (before, now) = match phase {
            Phase::Swell => (self.prev_alpha.0, alphas.0),
            Phase::Deswell => (self.prev_alpha.1, alphas.1),
        };
        self.prev_alpha = alphas;
        let acc = match phase {
            Phase::Swell => &mut self.swell,
            Phase::Deswell => &mut self.deswell,
        };
        acc.observed = true;
        // the AP of the phase: extension while swelling, contraction while shrinking; the one
        // with the steepest velocity change if several (`phase_anchor`)
        let mean = match (before, now) {
            (Some(a), Some(b)) => Some(0.5 * (a + b)),
            (a, b) => a.or(b),
        };
        if let Some(alpha) = mean {
            acc.alpha_weighted += alpha * weight;
            acc.weight += weight;
        }
        for (i, st) in acc.stuck_throughout.iter_mut().enumerate() {
            *st &= s.stuck(i);
        }
        if phase == Phase::Swell {
            // strain at the mean swelling AP, refreshed until the phase ends
            self.eps_ap = self
                .swell
                .alpha()
                .map(|a| s.strain_at((1.0 - a) * 0.5 * s.reference_length()));
            self.eps_ends = (s.lambda[0] - 1.0, s.lambda[s.n() - 1] - 1.0);
        }
    }

    /// Times the phase logged so far (if any) and starts an empty log.
    fn close_phase(&mut self) {
        match self.log_phase.take() {
            Some(Phase::Swell) => {
                self.phase_times.0 = crossing_time(&self.phase_log, 1.0, PHASE_TIME_FRACTION)
            }
            Some(Phase::Deswell) => {
                self.phase_times.1 = crossing_time(&self.phase_log, -1.0, PHASE_TIME_FRACTION)
            }
            None => {}
        }
        self.phase_log.clear();
    }

    /// Close the cycle that ends at snapshot `s` (the state at the cycle's end time).
    pub fn end_cycle(&mut self, s: &Snapshot) {
        self.close_phase();
        let (swell_time_s, deswell_time_s) = std::mem::take(&mut self.phase_times);
        let centre = s.centre();
        let stuck_nodes = if self.swell.observed {
            self.swell.longest_stuck_run()
        } else {
            0
        };
        self.current_cycle += 1;
        self.cycles.push(CycleRecord {
            index: self.current_cycle,
            step_m: centre - self.cycle_start_centre,
            centre_m: centre,
            length_m: s.length(),
            alpha_swell: self.swell.alpha(),
            alpha_deswell: self.deswell.alpha(),
            eps_max: self.eps_max,
            eps_ap: self.eps_ap,
            eps_back_swell: self.eps_ends.0,
            eps_front_swell: self.eps_ends.1,
            stuck_length_m: stuck_nodes.saturating_sub(1) as f64 * self.dx,
            stuck_fraction: stuck_nodes.saturating_sub(1) as f64 * self.dx / s.reference_length(),
            max_sign_changes: self.max_sign_changes,
            end_s: s.t,
            cold_s: None,
            hot_s: None,
            timed_out: false,
            min_length_m: self.min_length,
            swell_time_s,
            deswell_time_s,
        });
        self.min_length = s.length();
        self.centre_history.push(centre);
        self.cycle_start_centre = centre;
        self.swell.reset(self.n_nodes);
        self.deswell.reset(self.n_nodes);
        self.eps_max = s.eps_max();
        self.eps_ap = None;
        self.max_sign_changes = 0;
    }
}

/// (t, L, dL/dt) of a snapshot: dL/dt = v_N - v_0.
fn point(s: &Snapshot) -> [f64; 3] {
    let rate = match (s.v.first(), s.v.last()) {
        (Some(back), Some(front)) => front - back,
        _ => 0.0,
    };
    [s.t, s.length(), rate]
}

/// The anchor point of a phase among `aps`: the extension AP while swelling, the contraction
/// AP while shrinking; the one with the steepest velocity change if there are several: |v_hi -
/// v_lo| between the nearest nodes either side of it (nodes spaced `dx` in X) whose velocity
/// has the sign of that side, so a stuck core (v = 0 under the exact law) is measured between
/// the sliding nodes that bound it.
pub fn phase_anchor<'a>(
    aps: &'a [AnchorPoint],
    v: &[f64],
    dx: f64,
    phase: Phase,
) -> Option<&'a AnchorPoint> {
    let want_extending = phase == Phase::Swell;
    let last = v.len().saturating_sub(2);
    aps.iter()
        .filter(|a| a.extending == want_extending)
        .max_by(|a, b| {
            let slope = |ap: &AnchorPoint| {
                // behind the AP v has the sign `behind`, ahead the opposite one
                let behind = if ap.extending { -1.0 } else { 1.0 };
                let mut lo = ((ap.reference_m / dx) as usize).min(last);
                let mut hi = lo + 1;
                while lo > 0 && v[lo] * behind <= 0.0 {
                    lo -= 1;
                }
                while hi < v.len() - 1 && v[hi] * behind >= 0.0 {
                    hi += 1;
                }
                (v[hi] - v[lo]).abs()
            };
            slope(a).total_cmp(&slope(b))
        })
}

/// The step's cycle-to-cycle change is taken relative to max(|step|, SETTLE_STEP_FLOOR L0), so
/// that a crawler creeping at less than a thousandth of its length per cycle settles in absolute
/// terms instead of chasing relative noise in a vanishing step (docs/periodic.md).
pub const SETTLE_STEP_FLOOR: f64 = 1e-3;

/// The settle tolerance of the verdict when a run does not ask to stop (`schedule.settle_rtol`
/// unset): at the default integrator tolerance (numerics.rtol = 1e-6) the cycle-to-cycle noise
/// of the step is about 1e-4 relative, so a tighter verdict would flicker.
pub const DEFAULT_SETTLE_RTOL: f64 = 1e-3;

/// The settle criterion (docs/periodic.md §"Settled"): a run has settled at cycle k when the
/// relative change of the step and of the length from cycle k-2 to k-1 and from k-1 to k are
/// both below `rtol`. The step of the settled orbit is then the step of the last cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SettleEvidence {
    /// The tolerance tested.
    pub rtol: f64,
    /// Whether the run was asked to stop once settled (`schedule.settle_rtol`).
    pub stop_when_settled: bool,
    /// 1-based cycle at which the criterion was first met (None: never within the run).
    pub settled_cycle: Option<usize>,
    /// Per cycle from the second: relative change of the step from the cycle before, and of
    /// the length at the cycle's end.
    pub step_changes: Vec<f64>,
    pub length_changes: Vec<f64>,
    pub criterion: String,
}

impl SettleEvidence {
    pub fn new(rtol: f64, stop_when_settled: bool) -> SettleEvidence {
        SettleEvidence {
            rtol,
            stop_when_settled,
            settled_cycle: None,
            step_changes: Vec::new(),
            length_changes: Vec::new(),
            criterion: format!(
                "settled when the cycle-to-cycle change of the step (relative to max(|step|, \
                 {SETTLE_STEP_FLOOR} L0)) and of the length are both below {rtol:e} for two \
                 consecutive cycles"
            ),
        }
    }

    /// Take in the cycles finished so far (call after every cycle end) with the reference
    /// length `l0`; true when the criterion is met for the first time at the last cycle.
    pub fn end_cycle(&mut self, cycles: &[CycleRecord], l0: f64) -> bool {
        let k = cycles.len();
        if k < 2 {
            return false;
        }
        let (a, b) = (&cycles[k - 2], &cycles[k - 1]);
        let ds = (b.step_m - a.step_m).abs() / b.step_m.abs().max(SETTLE_STEP_FLOOR * l0);
        let dl = (b.length_m - a.length_m).abs() / b.length_m.abs();
        self.step_changes.push(ds);
        self.length_changes.push(dl);
        if self.settled_cycle.is_some() {
            return false;
        }
        let m = self.step_changes.len();
        // NaN compares false: a non-finite change never settles
        let small =
            |i: usize| self.step_changes[i] < self.rtol && self.length_changes[i] < self.rtol;
        if m >= 2 && small(m - 1) && small(m - 2) {
            self.settled_cycle = Some(b.index);
            return true;
        }
        false
    }

    /// Whether the criterion was met.
    pub fn settled(&self) -> bool {
        self.settled_cycle.is_some()
    }

    /// The larger of the last cycle's step and length changes (None before the second cycle).
    pub fn last_change(&self) -> Option<f64> {
        match (self.step_changes.last(), self.length_changes.last()) {
            (Some(a), Some(b)) if a.is_nan() || b.is_nan() => Some(f64::NAN),
            (Some(a), Some(b)) => Some(a.max(*b)),
            _ => None,
        }
    }
}

/// Least-squares slope of y_k against k (k = 0, 1, ...), as the paper fits its 8 cycles.
pub fn least_squares_slope(y: &[f64]) -> Option<f64> {
    let n = y.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let kbar = (nf - 1.0) / 2.0;
    let ybar = y.iter().sum::<f64>() / nf;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, &v) in y.iter().enumerate() {
        let dk = k as f64 - kbar;
        sxy += dk * (v - ybar);
        sxx += dk * dk;
    }
    Some(sxy / sxx)
}

/// Least-squares slope of y against x through the points (x, y); None for fewer than two
/// points or equal x's.
pub fn least_squares_slope_xy(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let xbar = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let ybar = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for &(x, y) in points {
        sxy += (x - xbar) * (y - ybar);
        sxx += (x - xbar) * (x - xbar);
    }
    (sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A snapshot at time `t` of a chain starting at x = 0.
    fn snapshot<'a>(t: f64, lambda: &'a [f64], v: &'a [f64], dx: f64, v_eps: f64) -> Snapshot<'a> {
        Snapshot {
            t,
            lambda,
            x0: 0.0,
            v,
            dx,
            v_eps,
        }
    }

    #[test]
    fn slope_against_time_of_a_line_is_exact() {
        // uneven times: the slope of centre = 0.1 + 2e-5 t is 2e-5 to round-off
        let pts: Vec<(f64, f64)> = [0.0, 130.0, 470.0, 500.0, 910.0]
            .iter()
            .map(|&t| (t, 0.1 + 2e-5 * t))
            .collect();
        assert!((least_squares_slope_xy(&pts).unwrap() - 2e-5).abs() < 1e-18);
        assert_eq!(least_squares_slope_xy(&[(1.0, 2.0), (1.0, 3.0)]), None);
    }

    /// L = 1 - exp(-t/tau) sampled every h: the 0.9 crossing is tau ln 10, and the Hermite
    /// locator's error is within its bound h^4 max|L''''| / (384 |L'(t*)|) = h^4 / (38.4 tau^3)
    /// (|L''''| <= 1/tau^4, L'(t*) = 0.1/tau); linear interpolation between the same samples
    /// misses by far more (second order), so the test sees the cubic. A fall (sign -1) and
    /// uneven steps time the same.
    #[test]
    fn crossing_locator_times_an_exponential_to_its_interpolation_bound() {
        let tau: f64 = 40.0;
        for h in [20.0f64, 10.0, 5.0] {
            // the largest rise is the last sample's, 1 - exp(-40 h / tau): 0.9 of it (tau ln 10
            // when the samples run long enough)
            let top = 1.0 - (-40.0 * h / tau).exp();
            let exact = -tau * (1.0 - 0.9 * top).ln();
            let pts: Vec<[f64; 3]> = (0..=40)
                .map(|k| {
                    let t = k as f64 * h;
                    [t, 1.0 - (-t / tau).exp(), (-t / tau).exp() / tau]
                })
                .collect();
            let got = crossing_time(&pts, 1.0, 0.9).unwrap();
            let bound = h.powi(4) / (38.4 * tau.powi(3));
            assert!(
                (got - exact).abs() <= bound,
                "h = {h}: {got} vs {exact}, bound {bound:e}"
            );
            // the linear interpolation's error at the same h, for contrast
            let i = pts.iter().position(|p| p[1] >= 0.9 * top).unwrap();
            let (a, b) = (pts[i - 1], pts[i]);
            let linear = a[0] + (0.9 * top - a[1]) / (b[1] - a[1]) * h;
            assert!((linear - exact).abs() > 10.0 * (got - exact).abs());
            let falling: Vec<[f64; 3]> = pts
                .iter()
                .map(|p| [p[0] + 7.0, 2.0 - p[1], -p[2]])
                .collect();
            let fall = crossing_time(&falling, -1.0, 0.9).unwrap();
            assert!((fall - got).abs() < 1e-9 * exact);
        }
        // uneven steps: the crossing between t = 80 and 100 s
        let ts = [0.0, 3.0, 30.0, 80.0, 100.0, 400.0];
        let pts: Vec<[f64; 3]> = ts
            .iter()
            .map(|&t| [t, 1.0 - (-t / tau).exp(), (-t / tau).exp() / tau])
            .collect();
        let got = crossing_time(&pts, 1.0, 0.9).unwrap();
        // the largest rise is at 400 s, 1 - exp(-10): the target is 0.9 of it
        let exact = -tau * (1.0 - 0.9 * (1.0 - (-10.0f64).exp())).ln();
        assert!((got - exact).abs() <= 20f64.powi(4) / (38.4 * tau.powi(3)));
        // no rise: no time
        assert_eq!(crossing_time(&pts, -1.0, 0.9), None);
        assert_eq!(crossing_time(&[], 1.0, 0.9), None);
    }

    #[test]
    fn slope_of_a_line_is_exact() {
        let y: Vec<f64> = (0..9).map(|k| 0.3 + 0.0032 * k as f64).collect();
        assert!((least_squares_slope(&y).unwrap() - 0.0032).abs() < 1e-15);
        assert_eq!(least_squares_slope(&[1.0]), None);
    }

    #[test]
    fn anchor_point_of_a_linear_velocity_field() {
        // v = X - X_AP with X_AP at 0.3 L0 -> alpha = 0.4
        let n = 10;
        let lambda = vec![1.0; n];
        let dx = 0.1;
        let v: Vec<f64> = (0..=n).map(|i| (i as f64 * dx - 0.3) * 1e-5).collect();
        let s = snapshot(0.0, &lambda, &v, dx, 1e-8);
        let mut aps = Vec::new();
        s.anchor_points(&mut aps);
        assert_eq!(aps.len(), 1);
        assert!((aps[0].alpha - 0.4).abs() < 1e-12);
        assert!(aps[0].extending);
        assert!((aps[0].position_m - 0.3).abs() < 1e-12);
    }

    /// The largest error of the contraction AP's reference position over 64 placements of a
    /// stuck core [X_a, X_b] of a manufactured velocity field on N elements of a unit chain.
    fn core_anchor_error(n: usize, v_eps: f64, field: &dyn Fn(f64, f64, f64) -> f64) -> f64 {
        let dx = 1.0 / n as f64;
        let lambda = vec![1.0; n];
        let mut aps = Vec::new();
        let mut worst: f64 = 0.0;
        for k in 0..64 {
            // core edges off the grid, moving by irrational fractions of a node
            let xa = 0.31 + 0.2 * (k as f64 * 0.618_034).fract();
            let xb = xa + 0.23 + 0.1 * (k as f64 * 0.414_214).fract();
            let v: Vec<f64> = (0..=n).map(|i| field(i as f64 * dx, xa, xb)).collect();
            let s = snapshot(0.0, &lambda, &v, dx, v_eps);
            s.anchor_points(&mut aps);
            assert_eq!(aps.len(), 1, "one contraction AP, N = {n}, core {xa}..{xb}");
            assert!(!aps[0].extending);
            // unit stretches: the current position is the reference one
            assert!((aps[0].position_m - aps[0].reference_m).abs() < 1e-12);
            worst = worst.max((aps[0].reference_m - 0.5 * (xa + xb)).abs());
        }
        worst
    }

    /// Observed orders log2(e(h) / e(h/2)) at N = 20, 40, 80.
    fn orders(v_eps: f64, field: &dyn Fn(f64, f64, f64) -> f64) -> [f64; 2] {
        let e: Vec<f64> = [20, 40, 80]
            .iter()
            .map(|&n| core_anchor_error(n, v_eps, field))
            .collect();
        [(e[0] / e[1]).log2(), (e[1] / e[2]).log2()]
    }

    #[test]
    fn stuck_core_anchor_is_second_order_under_the_exact_law() {
        // exact law: v = 0 in the core and touches 0 tangentially at its edges (docs/model.md
        // §8); the material behind slides forward, ahead backward (a contraction)
        let field = |x: f64, xa: f64, xb: f64| {
            if x < xa {
                let d = xa - x;
                3e-6 * d * d * (1.0 + 2.0 * d)
            } else if x > xb {
                let d = x - xb;
                -2e-6 * d * d * (1.0 + 3.0 * d)
            } else {
                0.0
            }
        };
        let o = orders(0.0, &field);
        assert!(o.iter().all(|&o| o >= 1.8), "orders {o:?}");
        // the interpolation across the core it replaces is off by a fraction of the core
        assert!(core_anchor_error(80, 0.0, &field) < 1e-3);
    }

    #[test]
    fn stuck_core_anchor_is_second_order_under_the_regularised_law() {
        // regularised law: the stuck level is 10 v_eps; the velocity is smooth (the law is) and
        // |v| crosses the level with a non-zero slope at the core's edges (u = -1, +1), creeping
        // below it inside and through 0 off the core's centre
        let v_eps = 1e-8;
        let level = STICK_FACTOR * v_eps;
        let field = move |x: f64, xa: f64, xb: f64| {
            let u = (2.0 * x - xa - xb) / (xb - xa);
            level * (-0.5 * (u + u * u * u) + 0.3 * (1.0 - u * u) * (-u * u).exp())
        };
        let o = orders(v_eps, &field);
        assert!(o.iter().all(|&o| o >= 1.8), "orders {o:?}");
    }

    #[test]
    fn phase_means_integrate_alpha_by_the_trapezoid_rule() {
        // a contraction AP moving at constant speed while the length falls at a constant rate:
        // the |dL|-weighted mean of alpha is its mean over the phase exactly, whatever the steps
        let n = 40;
        let dx = 1.0 / n as f64;
        let mut lambda = vec![1.0; n];
        let at =
            |x_ap: f64| -> Vec<f64> { (0..=n).map(|i| (x_ap - i as f64 * dx) * 1e-5).collect() };
        let v0 = at(0.3);
        let s0 = Snapshot {
            t: 0.0,
            lambda: &lambda,
            x0: 0.0,
            v: &v0,
            dx,
            v_eps: 0.0,
        };
        let mut tr = CycleTracker::new(&s0);
        // uneven steps over t in [0, 1]: X_AP = 0.3 + 0.4 t, alpha = 0.4 - 0.8 t, mean 0
        for &t in &[0.05, 0.3, 0.35, 0.8, 1.0] {
            let x_ap: f64 = 0.3 + 0.4 * t;
            let v = at(x_ap);
            lambda.iter_mut().for_each(|l| *l = 1.0 - 0.1 * t);
            let s = snapshot(t, &lambda, &v, dx, 0.0);
            tr.observe(&s, Phase::Deswell);
        }
        let s1 = Snapshot {
            t: 1.0,
            lambda: &lambda,
            x0: 0.0,
            v: &v0,
            dx,
            v_eps: 0.0,
        };
        tr.end_cycle(&s1);
        let a = tr.cycles[0].alpha_deswell.unwrap();
        assert!(a.abs() < 1e-12, "alpha_deswell {a}");
    }
}
