//! The velocity problem at fixed stretches: minimise the strictly convex dissipation potential
//! Psi(v) (see the module comment of `model`) by Newton's method with a backtracking line search.
//!
//! Psi is only C1 at v_i = 0 when mu_plus != mu_minus (its curvature jumps between
//! mu_plus p / v_eps and mu_minus p / v_eps), so a plain Newton step can overshoot a node back
//! and forth across its stick point. When the full step fails to make progress, the step is
//! recomputed with the friction curvature replaced by its majoriser p mu / sqrt(v^2 + v_eps^2)
//! (an iteratively-reweighted step that always descends) and line-searched on Psi.
//!
//! Cost: each trial point is one sweep over the chain that yields the gradient, the Hessian
//! diagonal, the blend excess and Psi together (one square root and one division per node,
//! with the per-node constants precomputed in [`Coefficients`]); each direction is one Thomas
//! solve that also returns the step's size and its slope along the gradient.

use super::{Coefficients, Crawler, Workspace};
use crate::friction::WallLaw;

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

/// Largest Newton step, relative to max|v| + v_eps, for which a full step that halves the
/// force residual is accepted without the Armijo test on Psi. The shortcut is for the end of
/// the iteration, where Psi differences drown in round-off; a larger step may halve the
/// residual while Psi rises, and at N = 1600 such steps made the iteration cycle (4-cycles
/// through the stick front, 200 iterations, the time step rejected: 24-31 failed solves per run).
const HALVING_STEP: f64 = 1e-3;

/// max(m, |x|) for m >= 0 in one instruction (f64::max also orders NaNs, which costs several;
/// a NaN x is ignored either way).
#[inline(always)]
fn max_abs(m: f64, x: f64) -> f64 {
    let a = x.abs();
    if a > m { a } else { m }
}

/// What one sweep over the chain returns besides the gradient and the Hessian diagonal.
#[derive(Debug, Clone, Copy)]
struct Sweep {
    /// max_i |gradient_i| [N].
    gmax: f64,
    /// The dissipation potential Psi at the point.
    psi: f64,
    /// max_i |v_i|.
    vmax: f64,
}

/// One pass over the chain at x = base + alpha step (TRIAL, x written to `out`) or x = base:
/// the gradient of Psi (minus the force residual), the Hessian diagonal, the majoriser excess
/// of the diagonal and Psi itself, sharing each node's square root.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn sweep<const TRIAL: bool>(
    wall: &WallLaw,
    c: &Coefficients,
    base: &[f64],
    step: &[f64],
    alpha: f64,
    out: &mut [f64],
    grad: &mut [f64],
    diag: &mut [f64],
    extra: &mut [f64],
) -> Sweep {
    let n = c.force0.len();
    let (force0, visc) = (&c.force0[..n], &c.visc[..n]);
    let (cap_plus, cap_minus) = (&c.capacity_plus[..=n], &c.capacity_minus[..=n]);
    let (drag, diag0) = (&c.node_drag[..=n], &c.diag0[..=n]);
    let (base, step) = (&base[..=n], &step[..=n]);
    let (out, grad) = (&mut out[..=n], &mut grad[..=n]);
    let (diag, extra) = (&mut diag[..=n], &mut extra[..=n]);
    let at = |i: usize| {
        if TRIAL {
            base[i] + alpha * step[i]
        } else {
            base[i]
        }
    };
    let (mut gmax, mut psi, mut vmax) = (0.0f64, 0.0, 0.0f64);
    let mut left_force = 0.0;
    let mut x = at(0);
    for i in 0..=n {
        let (right_force, x_next) = if i < n {
            let x_next = at(i + 1);
            let dv = x_next - x;
            psi += force0[i] * dv + 0.5 * visc[i] * dv * dv;
            (force0[i] + visc[i] * dv, x_next)
        } else {
            (0.0, 0.0)
        };
        if TRIAL {
            out[i] = x;
        }
        let (psi_w, slope, curv, excess) = wall.node_terms(cap_plus[i], cap_minus[i], x);
        psi += psi_w + 0.5 * drag[i] * x * x;
        let g = left_force - right_force + slope + drag[i] * x;
        grad[i] = g;
        diag[i] = diag0[i] + curv;
        extra[i] = excess;
        gmax = max_abs(gmax, g);
        vmax = max_abs(vmax, x);
        left_force = right_force;
        x = x_next;
    }
    Sweep { gmax, psi, vmax }
}

/// Solve (H + theta extra) d = -grad into ws.step by the Thomas algorithm (H is diagonally
/// dominant: diag >= |lower| + |upper|; its off-diagonals are -visc), building the blended
/// diagonal on the fly and keeping the reciprocal pivots in ws.work, so each row costs one
/// division. Returns (max |d_i|, grad . d), or None on a zero or non-finite pivot.
fn newton_direction(ws: &mut Workspace, theta: f64) -> Option<(f64, f64)> {
    let n = ws.coef.visc.len();
    let visc = &ws.coef.visc[..n];
    let (diag, extra, grad) = (&ws.diag[..=n], &ws.extra[..=n], &ws.grad[..=n]);
    let (inv, step) = (&mut ws.work[..=n], &mut ws.step[..=n]);
    let mut d = diag[0] + theta * extra[0];
    let mut inv_prev = 1.0 / d;
    let mut x_prev = -grad[0];
    inv[0] = inv_prev;
    step[0] = x_prev;
    for i in 1..=n {
        // multiplier of row i: H[i][i-1] / pivot, H[i][i-1] = H[i-1][i] = -visc_(i-1)
        let f = -visc[i - 1] * inv_prev;
        d = diag[i] + theta * extra[i] + f * visc[i - 1];
        x_prev = -grad[i] - f * x_prev;
        inv_prev = 1.0 / d;
        inv[i] = inv_prev;
        step[i] = x_prev;
    }
    if !inv_prev.is_finite() || d == 0.0 {
        return None;
    }
    let mut next = step[n] * inv[n];
    step[n] = next;
    let mut smax = next.abs();
    let mut slope = grad[n] * next;
    for i in (0..n).rev() {
        next = (step[i] + visc[i] * next) * inv[i];
        step[i] = next;
        smax = max_abs(smax, next);
        slope += grad[i] * next;
    }
    // a non-finite step anywhere shows in the sum
    (smax.is_finite() && slope.is_finite()).then_some((smax, slope))
}

impl Crawler {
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
        if v.iter().all(|x| x.is_finite()) {
            ws.v.copy_from_slice(v);
        } else {
            ws.v.iter_mut().for_each(|x| *x = 0.0);
        }
        let stats = self.newton(ws)?;
        v.copy_from_slice(&ws.v);
        Ok(stats)
    }

    /// The line-searched Newton iteration on Psi from ws.v (see the module comment).
    fn newton(&self, ws: &mut Workspace) -> Result<VelocityStats, VelocityError> {
        let wall = &self.wall;
        let eps = wall.v_eps;
        let mut cur = sweep::<false>(
            wall,
            &ws.coef,
            &ws.v,
            &ws.step,
            0.0,
            &mut ws.trial,
            &mut ws.grad,
            &mut ws.diag,
            &mut ws.extra,
        );
        // curvature blend toward the majoriser: raised after a step that needed backtracking
        // (Newton overshooting a stick point), relaxed after full steps
        let mut theta: f64 = 0.0;
        for it in 0..MAX_ITERATIONS {
            // Newton direction: (H + theta * extra) d = -grad
            let Some((smax, slope)) = newton_direction(ws, theta) else {
                return Err(VelocityError::Singular);
            };
            let vmax = cur.vmax;
            if smax <= self.velocity_tol * (vmax + eps) {
                // converged: the last tiny step refines to round-off
                for (x, d) in ws.v.iter_mut().zip(&ws.step) {
                    *x += d;
                }
                return Ok(VelocityStats { iterations: it + 1 });
            }
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..60 {
                let trial = sweep::<true>(
                    wall,
                    &ws.coef,
                    &ws.v,
                    &ws.step,
                    alpha,
                    &mut ws.trial,
                    &mut ws.trial_grad,
                    &mut ws.trial_diag,
                    &mut ws.trial_extra,
                );
                // near the minimum Psi differences drown in round-off: there a full step that
                // halves the force residual is accepted first (the common case of a warm start);
                // otherwise the Armijo test on Psi decides (see HALVING_STEP)
                let halves = alpha == 1.0
                    && trial.gmax <= 0.5 * cur.gmax
                    && smax <= HALVING_STEP * (vmax + eps);
                if halves || trial.psi <= cur.psi + 1e-4 * alpha * slope {
                    std::mem::swap(&mut ws.v, &mut ws.trial);
                    std::mem::swap(&mut ws.grad, &mut ws.trial_grad);
                    std::mem::swap(&mut ws.diag, &mut ws.trial_diag);
                    std::mem::swap(&mut ws.extra, &mut ws.trial_extra);
                    cur = trial;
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
