//! The velocity problem at fixed stretches: minimise the strictly convex dissipation potential
//! Psi(v) (see the module comment of `model`) by Newton's method with a backtracking line search.
//!
//! Psi is only C1 at v_i = 0 when mu_plus != mu_minus (its curvature jumps between
//! mu_plus p / v_eps and mu_minus p / v_eps), so a plain Newton step can overshoot a node back
//! and forth across its stick point. When the full step fails to make progress, the step is
//! recomputed with the friction curvature replaced by its majoriser p mu / sqrt(v^2 + v_eps^2)
//! (an iteratively-reweighted step that always descends) and line-searched on Psi.

use super::{Coefficients, Crawler, Workspace};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VelocityStats {
    pub iterations: usize,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VelocityError {
    #[error("the stretches left the admissible range (phi >= 1 or non-finite lambda)")]
    Inadmissible,
    #[error("the velocity Newton iteration did not converge in {0} iterations")]
    NoConvergence(usize),
    #[error("the Hessian of the dissipation potential is singular")]
    Singular,
}

const MAX_ITERATIONS: usize = 200;

/// Solve (H + theta extra) d = -grad into ws.step by the Thomas algorithm (H is diagonally
/// dominant: diag >= |lower| + |upper|), building the blended diagonal on the fly and keeping
/// the reciprocal pivots in ws.work, so each row costs one division. Returns false on a zero
/// or non-finite pivot.
fn newton_direction(ws: &mut Workspace, theta: f64) -> bool {
    let n1 = ws.grad.len();
    let (lower, upper) = (&ws.h_lower[..n1], &ws.h_upper[..n1]);
    let (diag, extra, grad) = (&ws.diag[..n1], &ws.extra[..n1], &ws.grad[..n1]);
    let (inv, step) = (&mut ws.work[..n1], &mut ws.step[..n1]);
    let mut d = diag[0] + theta * extra[0];
    let mut inv_prev = 1.0 / d;
    let mut x_prev = -grad[0];
    inv[0] = inv_prev;
    step[0] = x_prev;
    for i in 1..n1 {
        let f = lower[i] * inv_prev;
        d = diag[i] + theta * extra[i] - f * upper[i - 1];
        x_prev = -grad[i] - f * x_prev;
        inv_prev = 1.0 / d;
        inv[i] = inv_prev;
        step[i] = x_prev;
    }
    if !inv_prev.is_finite() || d == 0.0 {
        return false;
    }
    let mut next = step[n1 - 1] * inv[n1 - 1];
    step[n1 - 1] = next;
    for i in (0..n1 - 1).rev() {
        next = (step[i] - upper[i] * next) * inv[i];
        step[i] = next;
    }
    next.is_finite()
}

impl Crawler {
    /// Dissipation potential at v (element part + wall part).
    fn potential(&self, c: &Coefficients, v: &[f64]) -> f64 {
        let mut psi = 0.0;
        for e in 0..self.n {
            let dv = v[e + 1] - v[e];
            psi += c.area[e] * c.s[e] * dv + 0.5 * c.visc[e] * dv * dv;
        }
        for i in 0..=self.n {
            psi += c.wall_area[i] * self.wall.potential(c.node_pn[i], v[i]).0;
        }
        psi
    }

    /// One pass over the chain at v: the gradient of the potential (minus the force residual),
    /// the Hessian diagonal and the majoriser excess; returns max |gradient|.
    fn evaluate(
        &self,
        c: &Coefficients,
        v: &[f64],
        grad: &mut [f64],
        diag: &mut [f64],
        extra: &mut [f64],
    ) -> f64 {
        let n = self.n;
        let mut m: f64 = 0.0;
        let (mut left_force, mut left_visc) = (0.0, 0.0);
        for i in 0..=n {
            let (right_force, right_visc) = if i < n {
                (Self::element_force(c, i, v), c.visc[i])
            } else {
                (0.0, 0.0)
            };
            let (slope, curv, maj) = self.wall.slope_and_curvatures(c.node_pn[i], v[i]);
            let a = c.wall_area[i];
            let g = left_force - right_force + a * slope;
            grad[i] = g;
            m = m.max(g.abs());
            diag[i] = left_visc + right_visc + a * curv;
            extra[i] = a * (maj - curv);
            left_force = right_force;
            left_visc = right_visc;
        }
        m
    }

    /// Solve the force balance for the node velocities at stretches `lambda` and time `t`,
    /// starting from (and overwriting) `v`. Leaves the coefficients at lambda in `ws.coef`.
    pub fn solve_velocity(
        &self,
        lambda: &[f64],
        forcing: &super::Forcing,
        v: &mut [f64],
        ws: &mut Workspace,
    ) -> Result<VelocityStats, VelocityError> {
        if !self.coefficients(lambda, forcing, &mut ws.coef) {
            return Err(VelocityError::Inadmissible);
        }
        if v.iter().any(|x| !x.is_finite()) {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
        let n = self.n;
        // the off-diagonal of the Hessian (-visc) does not depend on v
        for i in 0..=n {
            ws.h_lower[i] = if i > 0 { -ws.coef.visc[i - 1] } else { 0.0 };
            ws.h_upper[i] = if i < n { -ws.coef.visc[i] } else { 0.0 };
        }
        let eps = self.wall.v_eps;
        let mut gnorm = self.evaluate(&ws.coef, v, &mut ws.grad, &mut ws.diag, &mut ws.extra);
        let mut psi: Option<f64> = None;
        // curvature blend toward the majoriser: raised after a step that needed backtracking
        // (Newton overshooting a stick point), relaxed after full steps
        let mut theta: f64 = 0.0;
        for it in 0..MAX_ITERATIONS {
            // Newton direction: (H + theta * extra) d = -grad
            if !newton_direction(ws, theta) {
                return Err(VelocityError::Singular);
            }
            let vmax = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let smax = ws.step.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if smax <= self.velocity_tol * (vmax + eps) {
                // converged: the last tiny step refines to round-off
                for i in 0..=n {
                    v[i] += ws.step[i];
                }
                return Ok(VelocityStats { iterations: it + 1 });
            }
            let slope: f64 = ws.grad.iter().zip(&ws.step).map(|(g, d)| g * d).sum();
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..60 {
                for i in 0..=n {
                    ws.trial[i] = v[i] + alpha * ws.step[i];
                }
                let tnorm = self.evaluate(
                    &ws.coef,
                    &ws.trial,
                    &mut ws.trial_grad,
                    &mut ws.trial_diag,
                    &mut ws.trial_extra,
                );
                // near the minimum Psi differences drown in round-off: a full step that halves
                // the force residual is accepted first (the common case of a warm start);
                // otherwise the Armijo test on Psi decides (Psi is evaluated only then)
                let halves = alpha == 1.0 && tnorm <= 0.5 * gnorm;
                let ok = halves || {
                    let base = *psi.get_or_insert_with(|| self.potential(&ws.coef, v));
                    let trial_psi = self.potential(&ws.coef, &ws.trial);
                    let armijo = trial_psi <= base + 1e-4 * alpha * slope;
                    if armijo {
                        psi = Some(trial_psi);
                    }
                    armijo
                };
                if ok {
                    v.copy_from_slice(&ws.trial);
                    std::mem::swap(&mut ws.grad, &mut ws.trial_grad);
                    std::mem::swap(&mut ws.diag, &mut ws.trial_diag);
                    std::mem::swap(&mut ws.extra, &mut ws.trial_extra);
                    gnorm = tnorm;
                    if halves {
                        psi = None;
                    }
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            // Newton converges quadratically once the stick/slip pattern has settled: after a
            // full, unblended step of relative size below sqrt(tol), the next one would be below
            // tol, so stop without computing it
            if accepted
                && alpha == 1.0
                && theta == 0.0
                && smax <= self.velocity_tol.sqrt() * 0.01 * (vmax + eps)
            {
                return Ok(VelocityStats { iterations: it + 1 });
            }
            if !accepted {
                if theta >= 1.0 {
                    return Err(VelocityError::NoConvergence(it + 1));
                }
                theta = 1.0;
                continue;
            }
            theta = if alpha < 1.0 {
                (2.0 * theta + 0.25).min(1.0)
            } else if theta < 0.02 {
                0.0
            } else {
                0.5 * theta
            };
        }
        Err(VelocityError::NoConvergence(MAX_ITERATIONS))
    }
}
