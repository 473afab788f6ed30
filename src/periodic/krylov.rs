//! GMRES with the Arnoldi process kept (docs/periodic.md §"Newton-Krylov"): the same Krylov
//! space gives the Newton step and, through the Ritz values of its Hessenberg matrix, the
//! dominant eigenvalues of the operator (Saad, "Iterative methods for sparse linear systems",
//! §6.5; Lust et al. 1998 use the same space for the Floquet multipliers).

use nalgebra::{DMatrix, DVector};

/// A finished Arnoldi/GMRES solve.
#[derive(Debug, Clone)]
pub struct Krylov {
    /// The solution of min ||A d - b|| over the space.
    pub solution: Vec<f64>,
    /// The minimum-norm solution with the singular values of the Hessenberg matrix below
    /// `cut` sigma_max dropped (equal to `solution` when none is dropped).
    pub min_norm_solution: Vec<f64>,
    /// Singular values dropped for `min_norm_solution`.
    pub dropped: usize,
    /// ||A d - b|| / ||b|| of `solution` (from the small least-squares problem).
    pub relative_residual: f64,
    /// The square Hessenberg matrix H_k (k x k) of A restricted to the space, and the
    /// subdiagonal entry h_{k+1,k} that closes it.
    pub hessenberg: DMatrix<f64>,
    pub closing: f64,
    /// Dimension k of the space (applications of A).
    pub dimension: usize,
}

/// A Ritz value of A with its residual estimate |h_{k+1,k}| |last component of its unit
/// eigenvector of H_k| (small: the pair is an eigenpair of A to that accuracy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ritz {
    pub re: f64,
    pub im: f64,
    pub residual: f64,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Least squares min ||beta e1 - Hbar y|| by SVD; returns (y, y_min_norm, dropped, residual).
fn small_lsq(hbar: &DMatrix<f64>, beta: f64, cut: f64) -> (DVector<f64>, DVector<f64>, usize, f64) {
    let rows = hbar.nrows();
    let mut rhs = DVector::zeros(rows);
    rhs[0] = beta;
    let svd = hbar.clone().svd(true, true);
    let smax = svd.singular_values.iter().fold(0.0f64, |m, s| m.max(*s));
    let full = svd
        .solve(&rhs, smax * 1e-14)
        .unwrap_or_else(|_| DVector::zeros(hbar.ncols()));
    let dropped = svd
        .singular_values
        .iter()
        .filter(|s| **s <= cut * smax)
        .count();
    let trunc = svd
        .solve(&rhs, cut * smax)
        .unwrap_or_else(|_| DVector::zeros(hbar.ncols()));
    let res = (&rhs - hbar * &full).norm();
    (full, trunc, dropped, res)
}

/// The operator of [`gmres`]: writes A v into its second argument, or fails.
pub type Operator<'a, E> = dyn FnMut(&[f64], &mut Vec<f64>) -> Result<(), E> + 'a;

/// GMRES on A d = b from d = 0, with A applied by `apply` (which may fail), stopping when the
/// relative residual is below `rtol` or after `max_dim` applications. Modified Gram-Schmidt
/// with one reorthogonalisation (the space is small and A's applications are period
/// integrations, so the arithmetic here is free).
pub fn gmres<E>(
    b: &[f64],
    rtol: f64,
    max_dim: usize,
    cut: f64,
    apply: &mut Operator<'_, E>,
) -> Result<Krylov, E> {
    let n = b.len();
    let beta = norm(b);
    let mut basis: Vec<Vec<f64>> = vec![b.iter().map(|x| x / beta).collect()];
    let max_dim = max_dim.min(n).max(1);
    let mut h = DMatrix::<f64>::zeros(max_dim + 1, max_dim);
    let mut w = Vec::with_capacity(n);
    let mut k = 0;
    let mut result = None;
    while k < max_dim {
        apply(&basis[k], &mut w)?;
        for _pass in 0..2 {
            for (i, v) in basis.iter().enumerate() {
                let c = dot(&w, v);
                h[(i, k)] += c;
                w.iter_mut().zip(v).for_each(|(x, y)| *x -= c * y);
            }
        }
        let hk = norm(&w);
        h[(k + 1, k)] = hk;
        k += 1;
        let hbar = h.view((0, 0), (k + 1, k)).into_owned();
        let (y, yt, dropped, res) = small_lsq(&hbar, beta, cut);
        let rel = res / beta;
        let breakdown = hk <= 1e-14 * beta;
        if rel <= rtol || breakdown || k == max_dim {
            result = Some((y, yt, dropped, rel));
            break;
        }
        basis.push(w.iter().map(|x| x / hk).collect());
    }
    let (y, yt, dropped, rel) = result.expect("the loop ends with a result");
    let combine = |y: &DVector<f64>| {
        let mut d = vec![0.0; n];
        for (j, v) in basis.iter().enumerate().take(k) {
            d.iter_mut().zip(v).for_each(|(x, vj)| *x += y[j] * vj);
        }
        d
    };
    Ok(Krylov {
        solution: combine(&y),
        min_norm_solution: combine(&yt),
        dropped,
        relative_residual: rel,
        hessenberg: h.view((0, 0), (k, k)).into_owned(),
        closing: h[(k, k - 1)],
        dimension: k,
    })
}

impl Krylov {
    /// The Ritz values of A on the space, with their residual estimates, largest real part
    /// first.
    pub fn ritz(&self) -> Vec<Ritz> {
        let k = self.dimension;
        let hk = &self.hessenberg;
        let eig = hk.clone().complex_eigenvalues();
        let mut out = Vec::with_capacity(k);
        for theta in eig.iter() {
            // eigenvector of H_k for theta: null vector of (H_k - theta I) by inverse-free
            // back substitution on the Hessenberg form (x_k = 1, rows k-1 .. 1 give x_{k-1} ..)
            let residual = ritz_residual(hk, self.closing, theta.re, theta.im);
            out.push(Ritz {
                re: theta.re,
                im: theta.im,
                residual,
            });
        }
        out.sort_by(|a, b| b.re.total_cmp(&a.re));
        out
    }
}

/// |h_{k+1,k}| |e_k^T x| for the unit eigenvector x of the Hessenberg matrix `h` at the
/// eigenvalue re + i im, from the SVD of (H - theta I) in complex arithmetic as a 2k x 2k real
/// matrix (the right singular vector of the smallest singular value).
fn ritz_residual(h: &DMatrix<f64>, closing: f64, re: f64, im: f64) -> f64 {
    let k = h.nrows();
    let x = null_vector(h, re, im);
    let last = (x[k - 1].powi(2) + x[2 * k - 1].powi(2)).sqrt();
    let total = x.norm();
    closing.abs() * last / total.max(f64::MIN_POSITIVE)
}

/// Ritz values of an operator A from difference pairs df_i ~ A du_i (Rayleigh-Ritz on the
/// span of the du_i): with du = U S V^T (directions below 1e-8 of the largest dropped),
/// Q = U and A Q ~ df V S^-1, the Ritz values are the eigenvalues of H = Q^T A Q, and each
/// residual is ||(A Q - Q H) y|| for its unit eigenvector y of H. The pairs of an Anderson
/// iteration give the multipliers of the period map this way (Lust et al. 1998 build their
/// Newton-Picard basis from the same kind of iterates).
pub fn ritz_from_pairs(du: &[Vec<f64>], df: &[Vec<f64>]) -> Vec<Ritz> {
    let k = du.len().min(df.len());
    if k == 0 {
        return Vec::new();
    }
    let n = du[0].len();
    let u_mat = DMatrix::from_fn(n, k, |i, j| du[j][i]);
    let f_mat = DMatrix::from_fn(n, k, |i, j| df[j][i]);
    let svd = u_mat.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return Vec::new();
    };
    let smax = svd.singular_values.iter().fold(0.0f64, |a, s| a.max(*s));
    let keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&i| svd.singular_values[i] > 1e-8 * smax && smax > 0.0)
        .collect();
    let r = keep.len();
    if r == 0 {
        return Vec::new();
    }
    let q = DMatrix::from_fn(n, r, |i, j| u[(i, keep[j])]);
    // A Q = df V S^-1 (V's columns are v_t's rows)
    let vs = DMatrix::from_fn(k, r, |i, j| vt[(keep[j], i)] / svd.singular_values[keep[j]]);
    let aq = &f_mat * vs;
    let h = q.transpose() * &aq;
    let e = &aq - &q * &h;
    let mut out = Vec::with_capacity(r);
    for theta in h.clone().complex_eigenvalues().iter() {
        let y = null_vector(&h, theta.re, theta.im);
        let (yr, yi) = (
            DVector::from_fn(r, |i, _| y[i]),
            DVector::from_fn(r, |i, _| y[i + r]),
        );
        let norm_y = (yr.norm_squared() + yi.norm_squared()).sqrt();
        let residual = ((&e * &yr).norm_squared() + (&e * &yi).norm_squared()).sqrt()
            / norm_y.max(f64::MIN_POSITIVE);
        out.push(Ritz {
            re: theta.re,
            im: theta.im,
            residual,
        });
    }
    out.sort_by(|a, b| b.re.total_cmp(&a.re));
    out
}

/// The unit null vector (re parts, then im parts) of H - theta I, theta = re + i im, from the
/// SVD of its 2k x 2k real form.
fn null_vector(h: &DMatrix<f64>, re: f64, im: f64) -> DVector<f64> {
    let k = h.nrows();
    let mut m = DMatrix::<f64>::zeros(2 * k, 2 * k);
    for i in 0..k {
        for j in 0..k {
            let a = h[(i, j)] - if i == j { re } else { 0.0 };
            let b = if i == j { -im } else { 0.0 };
            // [a -b; b a] block form of the complex entry a + i b
            m[(i, j)] = a;
            m[(i, j + k)] = -b;
            m[(i + k, j)] = b;
            m[(i + k, j + k)] = a;
        }
    }
    let svd = m.svd(false, true);
    let Some(vt) = svd.v_t else {
        return DVector::zeros(2 * k);
    };
    let imin = (0..svd.singular_values.len())
        .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
        .unwrap_or(0);
    vt.row(imin).transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gmres_solves_a_small_system_and_finds_its_eigenvalues() {
        // A = diag(-1, -0.5, -0.1) rotated: GMRES converges in 3 steps, the Ritz values are
        // the eigenvalues
        let q = DMatrix::from_row_slice(3, 3, &[0.6, 0.8, 0.0, -0.8, 0.6, 0.0, 0.0, 0.0, 1.0]);
        let d = DMatrix::from_diagonal(&DVector::from_vec(vec![-1.0, -0.5, -0.1]));
        let a = &q * d * q.transpose();
        let b = vec![1.0, 2.0, 3.0];
        let mut apply = |v: &[f64], out: &mut Vec<f64>| -> Result<(), ()> {
            let r = &a * DVector::from_column_slice(v);
            out.clear();
            out.extend(r.iter());
            Ok(())
        };
        let k = gmres(&b, 1e-12, 10, 1e-10, &mut apply).unwrap();
        let x = DVector::from_vec(k.solution.clone());
        let r = &a * x - DVector::from_vec(b);
        assert!(r.norm() < 1e-10, "{}", r.norm());
        let mut eig: Vec<f64> = k.ritz().iter().map(|r| r.re).collect();
        eig.sort_by(f64::total_cmp);
        assert_eq!(eig.len(), 3, "{eig:?}");
        for (e, want) in eig.iter().zip([-1.0, -0.5, -0.1]) {
            assert!((e - want).abs() < 1e-10, "{e} vs {want}");
        }
    }

    #[test]
    fn ritz_from_pairs_recovers_the_eigenvalues_of_a_linear_map() {
        // A = Q diag(-0.9, -0.6, -0.2) Q^T on R^3, pairs df = A du from three independent du:
        // the Rayleigh-Ritz values are A's eigenvalues with zero residual
        let q = DMatrix::from_row_slice(3, 3, &[0.6, 0.8, 0.0, -0.8, 0.6, 0.0, 0.0, 0.0, 1.0]);
        let d = DMatrix::from_diagonal(&DVector::from_vec(vec![-0.9, -0.6, -0.2]));
        let a = &q * d * q.transpose();
        let du: Vec<Vec<f64>> = vec![
            vec![1.0, 0.2, 0.0],
            vec![0.1, 1.0, 0.3],
            vec![0.0, 0.5, 1.0],
        ];
        let df: Vec<Vec<f64>> = du
            .iter()
            .map(|v| {
                (&a * DVector::from_column_slice(v))
                    .iter()
                    .copied()
                    .collect()
            })
            .collect();
        let ritz = ritz_from_pairs(&du, &df);
        assert_eq!(ritz.len(), 3);
        for (r, want) in ritz.iter().zip([-0.2, -0.6, -0.9]) {
            assert!((r.re - want).abs() < 1e-12 && r.im.abs() < 1e-12, "{r:?}");
            assert!(r.residual < 1e-12, "{r:?}");
        }
        // two pairs span a 2-d subspace that is not invariant: the residuals say so
        let ritz = ritz_from_pairs(&du[..2], &df[..2]);
        assert_eq!(ritz.len(), 2);
        assert!(ritz.iter().any(|r| r.residual > 1e-3), "{ritz:?}");
    }

    #[test]
    fn min_norm_step_drops_a_singular_direction() {
        // A singular (one zero eigenvalue), b with a component outside the range: the
        // truncated solution stays bounded and has no component along the null vector
        let a = DMatrix::from_diagonal(&DVector::from_vec(vec![-1.0, -0.5, 1e-13]));
        let b = vec![1.0, 1.0, 1.0];
        let mut apply = |v: &[f64], out: &mut Vec<f64>| -> Result<(), ()> {
            let r = &a * DVector::from_column_slice(v);
            out.clear();
            out.extend(r.iter());
            Ok(())
        };
        let k = gmres(&b, 1e-12, 3, 1e-8, &mut apply).unwrap();
        assert_eq!(k.dropped, 1);
        let d = &k.min_norm_solution;
        assert!(
            (d[0] + 1.0).abs() < 1e-9 && (d[1] + 2.0).abs() < 1e-9,
            "{d:?}"
        );
        assert!(d[2].abs() < 1e-6, "{d:?}");
    }
}
