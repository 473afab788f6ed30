//! Bounded Levenberg–Marquardt on nalgebra (docs/fit.md, "The method").
//!
//! Minimises ½‖r(θ)‖² for a residual vector r that is already weighted (each component divided
//! by its uncertainty), within box bounds lower ≤ θ ≤ upper. The `levenberg-marquardt` crate was
//! not used: its 0.15 release builds on nalgebra 0.34, the project on 0.35, and it has no bounds.
//!
//! - Damping: Marquardt's scaled form (JᵀJ + λ diag JᵀJ) δ = −Jᵀr, with Nielsen's update of λ
//!   from the gain ratio ρ (actual over predicted reduction).
//! - Bounds: by projection. A trial point θ + δ is clipped into the box; a component at a bound
//!   whose gradient points out of the box is frozen for that step (its row and column dropped),
//!   so the step is taken in the free subspace.
//! - Jacobian: forward (or central) differences of the residual, one batch of evaluations per
//!   iteration so the caller can run them in parallel (see [`Residuals::eval`]).
//! - At the end: the covariance (JᵀJ)⁻¹ (the residuals are weighted by known uncertainties, so
//!   it is not rescaled by χ²/dof), from the SVD of J; the condition number of J with its
//!   columns scaled to unit length, which is independent of the parameters' units.

use crate::error::{Result, bail};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// A weighted residual vector evaluated at several parameter points at once.
pub trait Residuals: Sync {
    /// r(θ) at every point of `points`, in order (each of the same length).
    fn eval(&self, points: &[Vec<f64>]) -> Result<Vec<Vec<f64>>>;
}

/// Finite differences of the residuals for the Jacobian.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Differences {
    /// (r(θ + h e_j) − r(θ)) / h: p evaluations per Jacobian.
    Forward,
    /// (r(θ + h e_j) − r(θ − h e_j)) / 2h: 2p evaluations per Jacobian.
    Central,
}

impl Differences {
    pub fn name(self) -> &'static str {
        match self {
            Differences::Forward => "forward",
            Differences::Central => "central",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct LmOptions {
    pub max_iterations: usize,
    /// Stop when the step is below `xtol` times the parameter scale in every component.
    pub xtol: f64,
    /// Stop when an accepted step reduces the cost by less than `ftol` of it.
    pub ftol: f64,
    /// Stop when the projected gradient, scaled, is below `gtol`.
    pub gtol: f64,
    /// Finite-difference step relative to the parameter's scale.
    pub fd_step: f64,
    pub differences: Differences,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iterations: 50,
            xtol: 1e-8,
            ftol: 1e-14,
            gtol: 1e-12,
            fd_step: 1e-3,
            differences: Differences::Forward,
        }
    }
}

/// Why the iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stop {
    /// The step fell below `xtol`.
    StepSize,
    /// The cost reduction fell below `ftol`.
    CostReduction,
    /// The projected gradient fell below `gtol` (including a zero residual).
    Gradient,
    /// `max_iterations` reached.
    MaxIterations,
    /// No step reduced the cost even at a large damping.
    NoProgress,
}

impl Stop {
    pub fn describe(self) -> &'static str {
        match self {
            Stop::StepSize => "converged: the step fell below the tolerance",
            Stop::CostReduction => "converged: the cost no longer decreases",
            Stop::Gradient => "converged: the gradient vanishes",
            Stop::MaxIterations => "stopped: the iteration limit was reached",
            Stop::NoProgress => "stopped: no step reduces the cost further",
        }
    }

    pub fn converged(self) -> bool {
        !matches!(self, Stop::MaxIterations | Stop::NoProgress)
    }
}

/// The outcome of a fit.
#[derive(Debug, Clone)]
pub struct LmResult {
    pub theta: Vec<f64>,
    /// Weighted residuals at `theta`.
    pub residuals: Vec<f64>,
    /// ½‖r‖².
    pub cost: f64,
    /// The Jacobian of the weighted residuals at `theta` (rows: residuals).
    pub jacobian: DMatrix<f64>,
    pub iterations: usize,
    /// Residual vectors evaluated (each is one run per observation).
    pub evaluations: usize,
    pub stop: Stop,
    /// Parameters at a bound at the end.
    pub at_bound: Vec<bool>,
}

/// Covariance and conditioning of a Jacobian (weighted residuals).
#[derive(Debug, Clone)]
pub struct Uncertainty {
    /// (JᵀJ)⁻¹; None when J has a zero singular value.
    pub covariance: Option<DMatrix<f64>>,
    /// Condition number of J with unit-length columns (∞ when a column is zero).
    pub condition: f64,
    /// Singular values of the column-scaled J, largest first.
    pub singular_values: Vec<f64>,
    /// The right singular vector of the smallest singular value (column-scaled problem).
    pub weakest_direction: Vec<f64>,
}

/// Covariance (JᵀJ)⁻¹ and conditioning of `j` (see the module notes).
pub fn uncertainty(j: &DMatrix<f64>) -> Uncertainty {
    let p = j.ncols();
    let norms: Vec<f64> = (0..p).map(|c| j.column(c).norm()).collect();
    let mut scaled = j.clone();
    for (c, n) in norms.iter().enumerate() {
        if *n > 0.0 {
            scaled.column_mut(c).scale_mut(1.0 / n);
        }
    }
    let svd = scaled.clone().svd(false, true);
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|a, b| svd.singular_values[*b].total_cmp(&svd.singular_values[*a]));
    let sv: Vec<f64> = order.iter().map(|&i| svd.singular_values[i]).collect();
    let zero_column = norms.iter().any(|n| *n == 0.0 || !n.is_finite());
    let smax = sv.first().copied().unwrap_or(0.0);
    let smin = if sv.len() < p {
        0.0
    } else {
        sv.last().copied().unwrap_or(0.0)
    };
    let condition = if zero_column || smin <= 0.0 {
        f64::INFINITY
    } else {
        smax / smin
    };
    let weakest_direction = match (&svd.v_t, order.last()) {
        (Some(vt), Some(&i)) if sv.len() == p => vt.row(i).iter().copied().collect(),
        _ => {
            // fewer residuals than parameters: a direction in the null space is the weakest;
            // report the column with the smallest norm
            let mut e = vec![0.0; p];
            if let Some((c, _)) = norms.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)) {
                e[c] = 1.0;
            }
            e
        }
    };
    // (JᵀJ)⁻¹ = D⁻¹ (SᵀS)⁻¹ D⁻¹ in the scaled problem, with V from the SVD
    let covariance = if condition.is_finite() && condition < 1e14 {
        let vt = svd.v_t.as_ref().expect("v_t requested");
        let mut c = DMatrix::zeros(p, p);
        for (k, s) in svd.singular_values.iter().enumerate() {
            let v = vt.row(k);
            for a in 0..p {
                for b in 0..p {
                    c[(a, b)] += v[a] * v[b] / (s * s);
                }
            }
        }
        for a in 0..p {
            for b in 0..p {
                c[(a, b)] /= norms[a] * norms[b];
            }
        }
        Some(c)
    } else {
        None
    };
    Uncertainty {
        covariance,
        condition,
        singular_values: sv,
        weakest_direction,
    }
}

struct Bounds<'a> {
    lower: &'a [f64],
    upper: &'a [f64],
    scale: &'a [f64],
}

impl Bounds<'_> {
    fn project(&self, x: &mut [f64]) {
        for (i, v) in x.iter_mut().enumerate() {
            *v = v.clamp(self.lower[i], self.upper[i]);
        }
    }
}

/// The Jacobian of `f` at `theta` (where it is `r0`) by finite differences, one batch.
fn jacobian(
    f: &dyn Residuals,
    theta: &[f64],
    r0: &[f64],
    b: &Bounds,
    o: &LmOptions,
) -> Result<DMatrix<f64>> {
    let p = theta.len();
    let mut points = Vec::new();
    let mut steps = Vec::new();
    for j in 0..p {
        let h = o.fd_step * b.scale[j];
        // step inwards when the forward point would leave the box
        let forward_room = b.upper[j] - theta[j] >= h;
        let back_room = theta[j] - b.lower[j] >= h;
        match o.differences {
            Differences::Forward => {
                let hj = if forward_room || !back_room { h } else { -h };
                let mut x = theta.to_vec();
                x[j] += hj;
                points.push(x);
                steps.push((hj, None));
            }
            Differences::Central => {
                let (hp, hm) = match (forward_room, back_room) {
                    (true, true) | (false, false) => (h, h),
                    (true, false) => (2.0 * h, 0.0),
                    (false, true) => (0.0, 2.0 * h),
                };
                let mut xp = theta.to_vec();
                xp[j] += hp;
                let mut xm = theta.to_vec();
                xm[j] -= hm;
                points.push(xp);
                points.push(xm);
                steps.push((hp, Some(hm)));
            }
        }
    }
    let rs = f.eval(&points)?;
    let n = r0.len();
    let mut jac = DMatrix::zeros(n, p);
    let mut k = 0;
    for (j, (hp, hm)) in steps.iter().enumerate() {
        match hm {
            None => {
                for i in 0..n {
                    jac[(i, j)] = (rs[k][i] - r0[i]) / hp;
                }
                k += 1;
            }
            Some(hm) => {
                let (rp, rm) = (&rs[k], &rs[k + 1]);
                let rp: &[f64] = if *hp == 0.0 { r0 } else { rp };
                let rm: &[f64] = if *hm == 0.0 { r0 } else { rm };
                for i in 0..n {
                    jac[(i, j)] = (rp[i] - rm[i]) / (hp + hm);
                }
                k += 2;
            }
        }
    }
    Ok(jac)
}

/// The Jacobian of `f` at `theta` by finite differences (for comparing forward and central
/// differences); returns it with the number of residual evaluations it took.
pub fn finite_difference_jacobian(
    f: &dyn Residuals,
    theta: &[f64],
    lower: &[f64],
    upper: &[f64],
    scale: &[f64],
    o: &LmOptions,
) -> Result<(DMatrix<f64>, usize)> {
    let r0 = f.eval(&[theta.to_vec()])?.remove(0);
    let b = Bounds {
        lower,
        upper,
        scale,
    };
    let evals = 1 + match o.differences {
        Differences::Forward => theta.len(),
        Differences::Central => 2 * theta.len(),
    };
    Ok((jacobian(f, theta, &r0, &b, o)?, evals))
}

fn half_norm2(r: &[f64]) -> f64 {
    0.5 * r.iter().map(|x| x * x).sum::<f64>()
}

/// Bounded Levenberg–Marquardt from `start` (projected into the box). `scale` is each
/// parameter's typical size (positive): it sets the finite-difference steps and the step
/// tolerance.
pub fn minimise(
    f: &dyn Residuals,
    start: &[f64],
    lower: &[f64],
    upper: &[f64],
    scale: &[f64],
    o: &LmOptions,
) -> Result<LmResult> {
    let p = start.len();
    if lower.len() != p || upper.len() != p || scale.len() != p {
        bail!("bounds and scales must have one entry per parameter");
    }
    if let Some(i) = (0..p).find(|&i| !(scale[i] > 0.0 && scale[i].is_finite())) {
        bail!("the scale of parameter {} must be positive", i + 1);
    }
    let b = Bounds {
        lower,
        upper,
        scale,
    };
    let mut theta = start.to_vec();
    b.project(&mut theta);
    let mut r = f.eval(&[theta.clone()])?.remove(0);
    let mut evaluations = 1;
    let mut cost = half_norm2(&r);
    let mut lambda = 1e-3;
    let mut nu = 2.0;
    let mut iterations = 0;
    let per_jacobian = match o.differences {
        Differences::Forward => p,
        Differences::Central => 2 * p,
    };
    let mut jac = jacobian(f, &theta, &r, &b, o)?;
    evaluations += per_jacobian;
    let stop = 'outer: loop {
        if cost == 0.0 {
            break Stop::Gradient;
        }
        if iterations >= o.max_iterations {
            break Stop::MaxIterations;
        }
        iterations += 1;
        let rv = DVector::from_column_slice(&r);
        let g = jac.transpose() * &rv;
        let a = jac.transpose() * &jac;
        // free components: not at a bound with the descent direction (−g) pointing outside
        let free: Vec<usize> = (0..p)
            .filter(|&j| {
                let at_lower = theta[j] <= lower[j] && g[j] > 0.0;
                let at_upper = theta[j] >= upper[j] && g[j] < 0.0;
                !(at_lower || at_upper)
            })
            .collect();
        let gnorm = free
            .iter()
            .map(|&j| (g[j] * scale[j]).abs())
            .fold(0.0, f64::max);
        if !gnorm.is_finite() {
            bail!("the residuals' gradient is not finite at {theta:?}");
        }
        if free.is_empty() || gnorm <= o.gtol * (2.0 * cost).max(f64::MIN_POSITIVE) {
            break Stop::Gradient;
        }
        let m = free.len();
        let dmax = free.iter().map(|&j| a[(j, j)]).fold(0.0, f64::max);
        let mut rejections = 0;
        loop {
            let mut lhs = DMatrix::zeros(m, m);
            let mut rhs = DVector::zeros(m);
            for (u, &ju) in free.iter().enumerate() {
                rhs[u] = -g[ju];
                for (w, &jw) in free.iter().enumerate() {
                    lhs[(u, w)] = a[(ju, jw)];
                }
                lhs[(u, u)] += lambda * a[(ju, ju)].max(1e-12 * dmax).max(f64::MIN_POSITIVE);
            }
            let Some(chol) = lhs.cholesky() else {
                lambda *= nu;
                nu *= 2.0;
                rejections += 1;
                if rejections > 30 {
                    break 'outer Stop::NoProgress;
                }
                continue;
            };
            let delta = chol.solve(&rhs);
            let mut trial = theta.clone();
            for (u, &ju) in free.iter().enumerate() {
                trial[ju] += delta[u];
            }
            b.project(&mut trial);
            let step: Vec<f64> = (0..p).map(|j| trial[j] - theta[j]).collect();
            let small = (0..p).all(|j| step[j].abs() <= o.xtol * scale[j]);
            if small {
                break 'outer Stop::StepSize;
            }
            let rt = f.eval(&[trial.clone()])?.remove(0);
            evaluations += 1;
            let cost_t = half_norm2(&rt);
            let sv = DVector::from_column_slice(&step);
            let predicted = -(g.dot(&sv) + 0.5 * sv.dot(&(&a * &sv)));
            if cost_t.is_finite() && cost_t < cost {
                let rho = if predicted > 0.0 {
                    (cost - cost_t) / predicted
                } else {
                    1.0
                };
                lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                nu = 2.0;
                let reduction = (cost - cost_t) / cost;
                theta = trial;
                r = rt;
                cost = cost_t;
                jac = jacobian(f, &theta, &r, &b, o)?;
                evaluations += per_jacobian;
                if reduction <= o.ftol {
                    break 'outer Stop::CostReduction;
                }
                break;
            }
            lambda *= nu;
            nu *= 2.0;
            rejections += 1;
            if rejections > 30 {
                break 'outer Stop::NoProgress;
            }
        }
    };
    let at_bound = (0..p)
        .map(|j| theta[j] <= lower[j] || theta[j] >= upper[j])
        .collect();
    Ok(LmResult {
        theta,
        residuals: r,
        cost,
        jacobian: jac,
        iterations,
        evaluations,
        stop,
        at_bound,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// r(θ) given by a closure of one point.
    struct F<G: Fn(&[f64]) -> Vec<f64> + Sync>(G);
    impl<G: Fn(&[f64]) -> Vec<f64> + Sync> Residuals for F<G> {
        fn eval(&self, points: &[Vec<f64>]) -> Result<Vec<Vec<f64>>> {
            Ok(points.iter().map(|x| (self.0)(x)).collect())
        }
    }

    #[test]
    fn rosenbrock_minimum() {
        // r = (10 (y − x²), 1 − x): minimum 0 at (1, 1), a curved valley
        let f = F(|x: &[f64]| vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]]);
        let o = LmOptions {
            max_iterations: 200,
            ..LmOptions::default()
        };
        let r = minimise(&f, &[-1.2, 1.0], &[-5.0; 2], &[5.0; 2], &[1.0; 2], &o).unwrap();
        assert!(r.stop.converged(), "{:?}", r.stop);
        // forward differences with h = 1e-3: the zero-residual minimum is found to the
        // differences' own accuracy (the residual at the end is what is exact)
        for v in &r.theta {
            assert!((v - 1.0).abs() < 1e-8, "{:?}", r.theta);
        }
    }

    #[test]
    fn exponential_fit_with_known_covariance() {
        // y = a exp(−k t) sampled with unit weights: the covariance must equal (JᵀJ)⁻¹ of the
        // analytic Jacobian at the solution
        let t: Vec<f64> = (0..12).map(|i| i as f64 * 0.5).collect();
        let (a0, k0) = (2.0, 0.7);
        let data: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, t)| a0 * (-k0 * t).exp() + 0.01 * ((i * 7 % 5) as f64 - 2.0))
            .collect();
        let f = F(|x: &[f64]| {
            t.iter()
                .zip(&data)
                .map(|(t, y)| (x[0] * (-x[1] * t).exp() - y) / 0.01)
                .collect()
        });
        let r = minimise(
            &f,
            &[1.0, 0.3],
            &[0.0, 0.0],
            &[10.0, 10.0],
            &[1.0, 1.0],
            &LmOptions::default(),
        )
        .unwrap();
        assert!(r.stop.converged(), "{:?}", r.stop);
        let (a, k) = (r.theta[0], r.theta[1]);
        let mut j = DMatrix::zeros(t.len(), 2);
        for (i, t) in t.iter().enumerate() {
            j[(i, 0)] = (-k * t).exp() / 0.01;
            j[(i, 1)] = -a * t * (-k * t).exp() / 0.01;
        }
        let exact = (j.transpose() * &j).try_inverse().unwrap();
        let u = uncertainty(&r.jacobian);
        let c = u.covariance.unwrap();
        for a in 0..2 {
            for b in 0..2 {
                // forward differences, h = 1e-3: a first-order error of about h |r''| / |r'|
                // ~ 1e-3 in each column of J, about twice that in (JᵀJ)⁻¹
                assert!(
                    (c[(a, b)] - exact[(a, b)]).abs() <= 1e-2 * exact[(a, b)].abs(),
                    "{c} vs {exact}"
                );
            }
        }
        assert!(u.condition.is_finite() && u.condition > 1.0);
    }

    #[test]
    fn bound_is_respected_and_reported() {
        // minimum of (x − 3)² at 3, outside [0, 2]: the fit ends on the upper bound
        let f = F(|x: &[f64]| vec![x[0] - 3.0, x[1] - 0.5]);
        let r = minimise(
            &f,
            &[1.0, 1.0],
            &[0.0, 0.0],
            &[2.0, 2.0],
            &[1.0, 1.0],
            &LmOptions::default(),
        )
        .unwrap();
        assert_eq!(r.theta[0], 2.0);
        assert!((r.theta[1] - 0.5).abs() < 1e-9, "{:?}", r.theta);
        assert_eq!(r.at_bound, [true, false]);
    }

    #[test]
    fn a_parameter_without_effect_is_unidentifiable() {
        let f = F(|x: &[f64]| vec![x[0] - 1.0, 2.0 * (x[0] - 1.0)]);
        let r = minimise(
            &f,
            &[0.0, 0.0],
            &[-5.0; 2],
            &[5.0; 2],
            &[1.0; 2],
            &LmOptions::default(),
        )
        .unwrap();
        let u = uncertainty(&r.jacobian);
        assert!(u.condition.is_infinite());
        assert!(u.covariance.is_none());
        assert!((r.theta[0] - 1.0).abs() < 1e-9);
    }
}
