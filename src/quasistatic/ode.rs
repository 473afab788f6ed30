//! A small embedded Runge–Kutta integrator: Dormand–Prince 5(4) with local error control,
//! its fourth-order dense output and one terminal event.
//!
//! The quasi-static force balance (eq. 3.5) is a smooth, non-stiff scalar ODE along the
//! particle, so an explicit adaptive method is the right tool: tolerances of 1e-10 cost a few
//! dozen steps. (diffsol's implicit solvers would work too but are built for the stiff
//! time-dependent problem.)

/// Error of an integration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OdeError {
    #[error("step size underflow at t = {t:e} (the right-hand side is not finite or not smooth)")]
    StepUnderflow { t: f64 },
    #[error("more than {max_steps} steps")]
    TooManySteps { max_steps: usize },
}

/// Tolerances: each component's error is held below atol + rtol |y|.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    pub rtol: f64,
    pub atol: f64,
    pub max_steps: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-10,
            atol: 1e-13,
            max_steps: 100_000,
        }
    }
}

/// The accepted steps of an integration with the method's continuous extension on each.
#[derive(Debug, Clone, PartialEq)]
pub struct OdeSolution<const N: usize> {
    pub t: Vec<f64>,
    pub y: Vec<[f64; N]>,
    /// seg[k] interpolates between t[k] and t[k + 1].
    seg: Vec<Segment<N>>,
    /// Whether the integration ended at the event (rather than at t_end).
    pub event: bool,
}

/// Dense output of one step (Hairer's DOPRI5 coefficients): with theta = (t - t0)/h,
/// y(t) = c0 + theta (c1 + (1 - theta)(c2 + theta (c3 + (1 - theta) c4))), fourth order.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment<const N: usize> {
    t0: f64,
    h: f64,
    c: [[f64; N]; 5],
}

impl<const N: usize> Segment<N> {
    fn at(&self, t: f64) -> [f64; N] {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let c = &self.c;
        std::array::from_fn(|i| {
            c[0][i] + th * (c[1][i] + th1 * (c[2][i] + th * (c[3][i] + th1 * c[4][i])))
        })
    }
}

impl<const N: usize> OdeSolution<N> {
    /// Last time reached.
    pub fn end(&self) -> f64 {
        *self
            .t
            .last()
            .expect("a trajectory has at least its initial point")
    }

    /// The state at `t` (clamped to the integrated range) from the continuous extension of
    /// the step containing it: fourth order, so interpolation error stays at the level of the
    /// steps' own local error.
    pub fn at(&self, t: f64) -> [f64; N] {
        let n = self.t.len();
        if n == 1 || t <= self.t[0] {
            return self.y[0];
        }
        if t >= self.t[n - 1] {
            return self.y[n - 1];
        }
        let k = self.t.partition_point(|&s| s <= t).clamp(1, n - 1);
        self.seg[k - 1].at(t)
    }
}

// Dormand & Prince (1980) tableau.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order weights minus the embedded fourth-order ones (the error estimate).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Dense-output weights of Hairer's DOPRI5 (stages 1..7; stage 2 has none).
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// The continuous extension of an accepted step from its stages.
fn segment<const N: usize>(
    t0: f64,
    h: f64,
    y: &[f64; N],
    y_new: &[f64; N],
    k: &[[f64; N]; 7],
) -> Segment<N> {
    let mut c = [[0.0; N]; 5];
    for i in 0..N {
        let diff = y_new[i] - y[i];
        let bspl = h * k[0][i] - diff;
        c[0][i] = y[i];
        c[1][i] = diff;
        c[2][i] = bspl;
        c[3][i] = diff - h * k[6][i] - bspl;
        c[4][i] = h * (0..7).map(|j| D[j] * k[j][i]).sum::<f64>();
    }
    Segment { t0, h, c }
}

/// One Dormand–Prince step of size h from (t, y) with derivative k0 = f(t, y); returns the
/// fifth-order solution, the stages (the last one is f at the new point: FSAL) and the RMS
/// scaled error.
fn dp_step<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    t: f64,
    y: &[f64; N],
    k0: [f64; N],
    h: f64,
    tol: &Tolerances,
) -> ([f64; N], [[f64; N]; 7], f64) {
    let mut k = [[0.0; N]; 7];
    k[0] = k0;
    let mut y_new = *y;
    for s in 1..7 {
        let ys: [f64; N] =
            std::array::from_fn(|i| y[i] + h * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>());
        k[s] = f(t + C[s] * h, &ys);
        if s == 6 {
            y_new = ys; // the last stage is the fifth-order solution (FSAL)
        }
    }
    let mut err2 = 0.0;
    for i in 0..N {
        let e = h * (0..7).map(|j| E[j] * k[j][i]).sum::<f64>();
        let sc = tol.atol + tol.rtol * y[i].abs().max(y_new[i].abs());
        err2 += (e / sc).powi(2);
    }
    (y_new, k, (err2 / N as f64).sqrt())
}

/// Integrates y' = f(t, y) from t0 to t_end (t_end > t0), stopping early where
/// `event(y)` crosses zero from below (located on the dense output by bisection).
pub fn integrate<const N: usize>(
    f: impl Fn(f64, &[f64; N]) -> [f64; N],
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    tol: &Tolerances,
    event: impl Fn(&[f64; N]) -> f64,
) -> Result<OdeSolution<N>, OdeError> {
    let span = t_end - t0;
    let mut traj = OdeSolution {
        t: vec![t0],
        y: vec![y0],
        seg: Vec::new(),
        event: false,
    };
    let (mut t, mut y, mut k0) = (t0, y0, f(t0, &y0));
    let mut h = span * 1e-4;
    let mut g_prev = event(&y);
    while t < t_end {
        if traj.t.len() > tol.max_steps {
            return Err(OdeError::TooManySteps {
                max_steps: tol.max_steps,
            });
        }
        h = h.min(t_end - t);
        if h <= span * 1e-15 {
            return Err(OdeError::StepUnderflow { t });
        }
        let (y_new, k, err) = dp_step(&f, t, &y, k0, h, tol);
        let k_new = k[6];
        if !err.is_finite() || y_new.iter().chain(&k_new).any(|v| !v.is_finite()) {
            h *= 0.25;
            continue;
        }
        if err > 1.0 {
            h *= (0.9 * err.powf(-0.2)).max(0.2);
            continue;
        }
        let t_new = if t_end - (t + h) <= span * 1e-14 {
            t_end
        } else {
            t + h
        };
        let seg = segment(t, h, &y, &y_new, &k);
        let g_new = event(&y_new);
        if g_prev < 0.0 && g_new >= 0.0 {
            let ts = locate_event(&seg, t, t_new, &event);
            traj.t.push(ts);
            traj.y.push(seg.at(ts));
            traj.seg.push(seg);
            traj.event = true;
            return Ok(traj);
        }
        traj.t.push(t_new);
        traj.y.push(y_new);
        traj.seg.push(seg);
        (t, y, k0, g_prev) = (t_new, y_new, k_new, g_new);
        h *= (0.9 * err.max(1e-10).powf(-0.2)).min(5.0);
    }
    Ok(traj)
}

/// Bisection for the event on the continuous extension of one accepted step
/// (g(a) < 0 <= g(b)).
fn locate_event<const N: usize>(
    seg: &Segment<N>,
    a: f64,
    b: f64,
    event: &impl Fn(&[f64; N]) -> f64,
) -> f64 {
    let (mut lo, mut hi) = (a, b);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if event(&seg.at(mid)) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_growth_to_tolerance() {
        let tol = Tolerances::default();
        let tr = integrate(|_, y: &[f64; 1]| [y[0]], 0.0, [1.0], 2.0, &tol, |_| -1.0).unwrap();
        assert!((tr.end() - 2.0).abs() < 1e-15);
        assert!((tr.y.last().unwrap()[0] / 2f64.exp() - 1.0).abs() < 1e-9);
        // dense output between steps
        assert!((tr.at(1.234)[0] / 1.234f64.exp() - 1.0).abs() < 1e-9);
        assert!(tr.t.len() < 200, "{} steps", tr.t.len());
    }

    #[test]
    fn event_is_located() {
        // y = e^t reaches 3 at t = ln 3
        let tol = Tolerances::default();
        let tr = integrate(
            |_, y: &[f64; 1]| [y[0]],
            0.0,
            [1.0],
            10.0,
            &tol,
            |y| y[0] - 3.0,
        )
        .unwrap();
        assert!(tr.event);
        assert!((tr.end() - 3f64.ln()).abs() < 1e-9);
    }
}
