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
//! with the per-node constants precomputed in [`Coefficients`]); each direction is one
//! (twisted) Thomas solve that also returns the step's size and its slope along the gradient.

use super::{Coefficients, Crawler, Workspace};
use crate::friction::WallLaw;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VelocityError {
    #[error("the stretches left the admissible range (phi >= 1 or non-finite lambda)")]
    Inadmissible,
    #[error("the velocity Newton iteration did not converge in {0} iterations")]
    NoConvergence(usize),
    #[error("the Hessian of the dissipation potential is singular")]
    Singular,
}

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
    let v_eps = wall.v_eps();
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
        let (psi_w, slope, curv, excess) = WallLaw::node_terms(v_eps, cap_plus[i], cap_minus[i], x);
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

/// Solve (H + theta extra) d = -grad into ws.step (H is diagonally dominant: diag >= |lower| +
/// |upper|; its off-diagonals are -visc), building the blended diagonal on the fly. Returns
/// (max |d_i|, grad . d), or None on a zero or non-finite pivot.
///
/// A twisted ("burn at both ends") Thomas algorithm: rows 0..m are eliminated downward and rows
/// n..m upward in one interleaved loop, the two meet at the middle row m, and the back
/// substitution runs outward from m, again as two interleaved chains. Each elimination step
/// waits for the previous pivot's reciprocal (a division's latency), so two independent chains
/// take about half the time of one; the reciprocal pivots are kept in ws.work, one division
/// per row.
fn newton_direction(ws: &mut Workspace, theta: f64) -> Option<(f64, f64)> {
    let n = ws.coef.visc.len();
    let visc = &ws.coef.visc[..n];
    let (diag, extra, grad) = (&ws.diag[..=n], &ws.extra[..=n], &ws.grad[..=n]);
    let (inv, step) = (&mut ws.work[..=n], &mut ws.step[..=n]);
    let pivot_diag = |i: usize| diag[i] + theta * extra[i];
    // rows 0..m downward (top) and n..m+1 upward (bottom); n - m is m or m + 1
    let m = n / 2;
    let (mut inv_top, mut y_top) = (0.0, 0.0);
    if m > 0 {
        inv_top = 1.0 / pivot_diag(0);
        y_top = -grad[0];
        inv[0] = inv_top;
        step[0] = y_top;
    }
    let mut inv_bot = 1.0 / pivot_diag(n);
    let mut y_bot = -grad[n];
    inv[n] = inv_bot;
    step[n] = y_bot;
    for k in 1..m {
        // top row i: multiplier H[i][i-1] / pivot = -visc_(i-1) / d_(i-1)
        let i = k;
        let f = visc[i - 1] * inv_top;
        y_top = -grad[i] + f * y_top;
        inv_top = 1.0 / (pivot_diag(i) - f * visc[i - 1]);
        inv[i] = inv_top;
        step[i] = y_top;
        // bottom row j: multiplier H[j][j+1] / pivot = -visc_j / d_(j+1)
        let j = n - k;
        let f = visc[j] * inv_bot;
        y_bot = -grad[j] + f * y_bot;
        inv_bot = 1.0 / (pivot_diag(j) - f * visc[j]);
        inv[j] = inv_bot;
        step[j] = y_bot;
    }
    if n - m > m && m + 1 < n {
        // the bottom chain's extra row m + 1
        let j = m + 1;
        let f = visc[j] * inv_bot;
        y_bot = -grad[j] + f * y_bot;
        inv_bot = 1.0 / (pivot_diag(j) - f * visc[j]);
        inv[j] = inv_bot;
        step[j] = y_bot;
    }
    // the middle row takes both neighbours' eliminations
    let (mut d_mid, mut y_mid) = (pivot_diag(m), -grad[m]);
    if m > 0 {
        let f = visc[m - 1] * inv_top;
        d_mid -= f * visc[m - 1];
        y_mid += f * y_top;
    }
    if m < n {
        let f = visc[m] * inv_bot;
        d_mid -= f * visc[m];
        y_mid += f * y_bot;
    }
    if d_mid == 0.0 {
        return None;
    }
    let mid = y_mid / d_mid;
    inv[m] = 1.0 / d_mid;
    step[m] = mid;
    let mut smax = mid.abs();
    let mut slope = grad[m] * mid;
    // back substitution outward: s_i = (y_i + visc_i s_(i+1)) / d_i above the middle,
    // s_j = (y_j + visc_(j-1) s_(j-1)) / d_j below it
    let (mut up, mut down) = (mid, mid);
    for k in 1..=m {
        let i = m - k;
        up = (step[i] + visc[i] * up) * inv[i];
        step[i] = up;
        smax = max_abs(smax, up);
        slope += grad[i] * up;
        let j = m + k;
        down = (step[j] + visc[j - 1] * down) * inv[j];
        step[j] = down;
        smax = max_abs(smax, down);
        slope += grad[j] * down;
    }
    if n - m > m {
        let j = n;
        down = (step[j] + visc[j - 1] * down) * inv[j];
        step[j] = down;
        smax = max_abs(smax, down);
        slope += grad[j] * down;
    }
    // a zero or non-finite pivot anywhere shows in the sum
    (smax.is_finite() && slope.is_finite()).then_some((smax, slope))
}

impl Crawler {
    /// Solve the force balance for the node velocities at stretches `lambda` and time `t`,
    /// starting from (and overwriting) `v`. Leaves the coefficients at lambda in `ws.coef`.
    /// Returns the number of Newton iterations (counted in [`crate::counters::Counters`]);
    /// tolerances and limits are `self.params` ([`super::SolverParameters`]).
    pub fn solve_velocity(
        &self,
        lambda: &[f64],
        forcing: &super::Forcing,
        v: &mut [f64],
        ws: &mut Workspace,
    ) -> Result<usize, VelocityError> {
        if !self.coefficients(lambda, forcing, &mut ws.coef) {
            return Err(VelocityError::Inadmissible);
        }
        if v.iter().all(|x| x.is_finite()) {
            ws.v.copy_from_slice(v);
        } else {
            ws.v.iter_mut().for_each(|x| *x = 0.0);
        }
        let stats = if self.physics.wall.exact() {
            self.coulomb(ws)?
        } else {
            self.newton(ws)?
        };
        v.copy_from_slice(&ws.v);
        Ok(stats)
    }

    /// The line-searched Newton iteration on Psi from ws.v (see the module comment).
    fn newton(&self, ws: &mut Workspace) -> Result<usize, VelocityError> {
        self.newton_with(&self.physics.wall, ws)
    }

    /// [`Self::newton`] for the regularised law `wall`.
    pub(super) fn newton_with(
        &self,
        wall: &WallLaw,
        ws: &mut Workspace,
    ) -> Result<usize, VelocityError> {
        let p = &self.params;
        let eps = wall.v_eps();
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
        for it in 0..p.velocity_max_iterations {
            // Newton direction: (H + theta * extra) d = -grad
            let Some((smax, slope)) = newton_direction(ws, theta) else {
                return Err(VelocityError::Singular);
            };
            let vmax = cur.vmax;
            if smax <= p.velocity_tol * (vmax + eps) {
                // converged: the last tiny step refines to round-off
                for (x, d) in ws.v.iter_mut().zip(&ws.step) {
                    *x += d;
                }
                return Ok(it + 1);
            }
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..p.velocity_line_search_halvings {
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
                // otherwise the Armijo test on Psi decides (see SolverParameters::velocity_halving_step)
                let halves = alpha == 1.0
                    && trial.gmax <= 0.5 * cur.gmax
                    && smax <= p.velocity_halving_step * (vmax + eps);
                if halves || trial.psi <= cur.psi + p.velocity_armijo * alpha * slope {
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
                && smax <= p.velocity_tol.sqrt() * p.velocity_quadratic_stop * (vmax + eps)
            {
                return Ok(it + 1);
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
        Err(VelocityError::NoConvergence(p.velocity_max_iterations))
    }
}
