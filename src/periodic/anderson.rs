//! Anderson acceleration of the period map (docs/periodic.md §"Anderson acceleration"): the
//! ordinary period integrations themselves span the Krylov space. Every iterate u_k costs one
//! period integration g_k = Phi(u_k), f_k = g_k - u_k; the next iterate is
//! g_k - dG gamma with gamma = argmin ||f_k - dF gamma||_2 over the last `window` differences
//! (Anderson 1965, J. ACM 12; type II in Fang & Saad 2009). On a linear map with the full
//! window it is GMRES on (M - I) u = -b (Walker & Ni 2011, SIAM J. Numer. Anal. 49), without
//! the separate Jacobian-vector products of Newton-Krylov: each integration is both a step and
//! a Krylov vector, so the method never costs more than the fixed-point iteration (brute
//! force) by more than its least-squares arithmetic when the contraction is fast.
//!
//! The difference pairs (du_i, df_i), df_i ~ (M - I) du_i, give the dominant Floquet
//! multipliers by a Rayleigh-Ritz projection ([`super::krylov::ritz_from_pairs`]).

use super::krylov::{Ritz, ritz_from_pairs};
use super::map::PeriodOutcome as Outcome;
use super::{NewtonRecord, Shooter, inf_norm, residual};
use crate::simulate::SimError;
use nalgebra::{DMatrix, DVector};

/// Largest difference ||du||_2 kept for the multipliers: the stretches are O(1), so the
/// relative linearisation error of a pair is O(||du||), about 10 % at 0.1 (measured: the
/// first pair of the 40 s / 120 s schedule at 0.44 adds a spurious multiplier near 0 that the
/// dense monodromy matrix does not have).
const PAIR_MAX: f64 = 0.1;

/// What the Anderson iteration reached.
pub(super) struct AndersonResult {
    /// The best iterate and its image.
    pub base: Vec<f64>,
    pub f_base: Outcome,
    pub converged: bool,
    /// Why it stopped without converging.
    pub reason: Option<String>,
    /// Converged by the step criterion (not the residual).
    pub by_step: bool,
    pub history: Vec<NewtonRecord>,
    /// Ritz values of M - I from the last difference pairs.
    pub ritz: Vec<Ritz>,
}

/// Knobs of [`anderson`].
pub(super) struct AndersonOptions {
    /// Differences kept (the Krylov dimension).
    pub window: usize,
    /// Converged when max |f| is at most this.
    pub tol: f64,
    /// Or when the step and the length changed by at most this (relative) from iterate to
    /// iterate `settle_hits` times in a row (the settle criterion of an ordinary run applied to
    /// the iterates; docs/periodic.md).
    pub step_rtol: Option<f64>,
    pub settle_hits: usize,
    /// Reference length L0 \[m\] (the step's scale floor, as in the settle criterion).
    pub l0: f64,
    pub dx: f64,
    /// Most period integrations (counted from the map's total).
    pub max_integrations: usize,
    /// Relative singular-value cut of the least-squares problem (the differences become
    /// collinear near convergence, and their noise is the map's, ~100 rtol).
    pub cut: f64,
    /// Smallest difference ||du||_2 kept for the multipliers.
    pub fd_delta: f64,
}

/// Anderson-accelerated fixed-point iteration of the period map from `u0`.
pub(super) fn anderson(
    sh: &mut Shooter,
    u0: Vec<f64>,
    opts: &AndersonOptions,
) -> Result<AndersonResult, SimError> {
    let n = u0.len();
    let mut u = u0;
    let mut g = sh.apply(&u)?;
    let mut f = residual(&u, &g);
    let mut res = inf_norm(&f);
    // the history of (u, f, g) since the last restart
    let mut us: Vec<Vec<f64>> = Vec::new();
    let mut fs: Vec<Vec<f64>> = Vec::new();
    let mut gs: Vec<Vec<f64>> = Vec::new();
    let mut history = Vec::new();
    let mut best = (u.clone(), g.clone(), res);
    let mut reason = None;
    let mut converged = false;
    let mut dim = 0;
    let mut by_step = false;
    let mut hits = 0usize;
    let mut last: Option<(f64, f64)> = None;
    // the last difference pairs (du, df), kept for the multipliers across restarts
    let mut pairs: (Vec<Vec<f64>>, Vec<Vec<f64>>) = (Vec::new(), Vec::new());
    for it in 0.. {
        let step_here = sh.step(&u, &g);
        history.push(NewtonRecord {
            iteration: it,
            residual: res,
            step_m: step_here,
            krylov_dimension: dim,
            min_norm: false,
            halvings: 0,
        });
        if !res.is_finite() {
            reason = Some(format!(
                "the cycle residual became {res} at Anderson iteration {it}"
            ));
            break;
        }
        if res < best.2 {
            best = (u.clone(), g.clone(), res);
        }
        if res <= opts.tol {
            converged = true;
            break;
        }
        let length = super::stretches(&u, &g).iter().sum::<f64>() * opts.dx;
        if let (Some(rtol), Some((s0, l0))) = (opts.step_rtol, last) {
            let ds = (step_here - s0).abs() / step_here.abs().max(1e-3 * opts.l0);
            let dl = (length - l0).abs() / length.abs().max(f64::MIN_POSITIVE);
            // NaN-safe: a NaN change is not below the tolerance
            if ds <= rtol && dl <= rtol && res <= 1e3 * opts.tol {
                hits += 1;
            } else {
                hits = 0;
            }
            if hits >= opts.settle_hits.max(1) {
                converged = true;
                by_step = true;
                best = (u.clone(), g.clone(), res);
                break;
            }
        }
        last = Some((step_here, length));
        if sh.map.integrations >= opts.max_integrations {
            reason = Some(format!(
                "the budget of {} period integrations was spent (residual {:.2e} > tol {:.0e})",
                opts.max_integrations, best.2, opts.tol
            ));
            break;
        }
        if let (Some(pu), Some(pf)) = (us.last(), fs.last()) {
            let du: Vec<f64> = u.iter().zip(pu).map(|(a, b)| a - b).collect();
            // df ~ (M - I) du to O(||du||^2): a difference below the Jacobian-vector
            // products' step is the map's noise over a small number, one above PAIR_MAX is
            // not linear (the same trade-off as fd_delta, docs/periodic.md)
            let size = du.iter().map(|x| x * x).sum::<f64>().sqrt();
            if size >= opts.fd_delta && size <= PAIR_MAX {
                pairs.0.push(du);
                pairs.1.push(f.iter().zip(pf).map(|(a, b)| a - b).collect());
            }
            if pairs.0.len() > opts.window {
                pairs.0.remove(0);
                pairs.1.remove(0);
            }
        }
        us.push(u.clone());
        fs.push(f.clone());
        gs.push(g.state().copied().collect());
        if us.len() > opts.window + 1 {
            us.remove(0);
            fs.remove(0);
            gs.remove(0);
        }
        // gamma = argmin ||f_k - dF gamma||, dF_j = f_{j+1} - f_j over the window
        let m = us.len() - 1;
        let mut next: Vec<f64> = g.state().copied().collect();
        dim = m;
        if m > 0 {
            let df = DMatrix::from_fn(n, m, |i, j| fs[j + 1][i] - fs[j][i]);
            let svd = df.svd(true, true);
            let smax = svd.singular_values.iter().fold(0.0f64, |a, s| a.max(*s));
            let gamma = svd
                .solve(&DVector::from_column_slice(&f), opts.cut * smax)
                .unwrap_or_else(|_| DVector::zeros(m));
            for j in 0..m {
                let c = gamma[j];
                if !c.is_finite() {
                    continue;
                }
                for (x, (a, b)) in next.iter_mut().zip(gs[j + 1].iter().zip(&gs[j])) {
                    *x -= c * (a - b);
                }
            }
        }
        let trial = next;
        match sh.apply(&trial) {
            Ok(gt) => {
                let ft = residual(&trial, &gt);
                let rt = inf_norm(&ft);
                if rt.is_finite() && rt <= 10.0 * best.2 {
                    u = trial;
                    g = gt;
                    f = ft;
                    res = rt;
                    continue;
                }
            }
            // an inadmissible extrapolation: restart below
            Err(SimError::Solver { .. }) => {}
            Err(e) => return Err(e),
        }
        // the extrapolation went astray (residual up tenfold, or an inadmissible state):
        // restart the history from the plain period image of the best iterate
        hits = 0;
        last = None;
        us.clear();
        fs.clear();
        gs.clear();
        dim = 0;
        u = best.1.state().copied().collect();
        g = sh.apply(&u)?;
        f = residual(&u, &g);
        res = inf_norm(&f);
    }
    let ritz = ritz_from_pairs(&pairs.0, &pairs.1);
    let (base, f_base, _) = best;
    Ok(AndersonResult {
        base,
        f_base,
        converged,
        reason,
        by_step,
        history,
        ritz,
    })
}
