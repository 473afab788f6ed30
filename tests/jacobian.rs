//! The analytic Jacobian of the reduced ODE (implicit-function theorem through the velocity
//! solve) against central finite differences of the right-hand side, in contact and off the
//! wall, and the O(N) linear solver against a dense LU of the same Newton matrix.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;
mod common;
use common::zip_eq;

use diffsol::{
    NalgebraContext, NalgebraVec, NonLinearOp, NonLinearOpJacobian, OdeEquations, Vector,
    VectorCommon,
};
use gelcrawl::linsolve::{FixedOp, ReducedJacobian, ReducedLu};
use gelcrawl::model::Crawler;
use gelcrawl::model::equations::CrawlerEquations;
use gelcrawl::scenario::{DEFAULT_SCENARIO_TOML, load_scenario};

fn equations(overrides: &[&str]) -> CrawlerEquations {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let s = load_scenario(DEFAULT_SCENARIO_TOML, "test", &o).unwrap();
    let mut crawler = Crawler::new(&s);
    // finite differences with steps of 1e-6 need the function to ~1e-13: solve the
    // velocities nearly to round-off (the time stepper uses 1e-10). 1e-14 is below what the
    // Newton iteration reaches off the wall: there it fails (NoConvergence after 200
    // iterations), which the finiteness checks below now report instead of passing on NaN
    crawler.params.velocity_tol = 1e-13;
    CrawlerEquations::new(crawler)
}

/// A smooth, non-uniform state: lambda_e = base + amp sin(...) with x_0 = 0.
fn state(n: usize, base: f64, amp: f64) -> Vec<f64> {
    let mut y: Vec<f64> = (0..n)
        .map(|e| base + amp * (1.7 * e as f64 / n as f64 + 0.3).sin())
        .collect();
    y.push(0.0);
    y
}

fn rhs(eq: &CrawlerEquations, y: &[f64], t: f64) -> Vec<f64> {
    let x = NalgebraVec::from_vec(y.to_vec(), NalgebraContext::default());
    let mut out = NalgebraVec::zeros(y.len(), NalgebraContext::default());
    eq.rhs().call_inplace(&x, t, &mut out);
    out.inner().as_slice().to_vec()
}

fn check_jacobian(eq: &CrawlerEquations, y: &[f64], t: f64) {
    let n = y.len();
    let x = NalgebraVec::from_vec(y.to_vec(), NalgebraContext::default());
    let mut j = ReducedJacobian::identity(n, 0.0, NalgebraContext::default());
    eq.rhs().jacobian_inplace(&x, t, &mut j);
    let dense = j.to_dense();
    // a failed velocity solve fills the Jacobian (and the right-hand side) with NaN, which
    // f64::max would silently drop below: every entry must be finite
    assert!(
        dense.iter().all(|v| v.is_finite()),
        "the analytic Jacobian has a non-finite entry (failed velocity solve?)"
    );
    let matrix_scale = dense.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst: f64 = 0.0;
    for col in 0..n {
        // step relative to the state (x_0 is a length: step relative to L0)
        // (f does not depend on x_0 at all, so its step can be large)
        let h = if col + 1 < n {
            1e-6 * y[col].abs()
        } else {
            1e-3
        };
        let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
        yp[col] += h;
        ym[col] -= h;
        let (fp, fm) = (rhs(eq, &yp, t), rhs(eq, &ym, t));
        assert!(
            fp.iter().chain(&fm).all(|v| v.is_finite()),
            "the right-hand side is non-finite at column {col}: {:?}",
            eq.take_failure()
        );
        let fd: Vec<f64> = zip_eq(&fp, &fm).map(|(a, b)| (a - b) / (2.0 * h)).collect();
        // the x_0 column is zero (translation invariance): measure it against the matrix scale
        let scale = fd
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(1e-3 * matrix_scale);
        for row in 0..n {
            let err = (dense[(row, col)] - fd[row]).abs() / scale;
            assert!(err.is_finite(), "non-finite error at row {row}, col {col}");
            if err > 1e-6 && worst <= 1e-6 {
                eprintln!(
                    "first mismatch at row {row}, col {col}: analytic {} vs fd {}",
                    dense[(row, col)],
                    fd[row]
                );
            }
            worst = worst.max(err);
        }
    }
    // central differences of a function whose inner solve converges to 1e-13 relative leave
    // ~1e-7 noise: the analytic Jacobian must agree to 1e-6 of each column's size
    eprintln!("t = {t}: largest relative difference {worst:e}");
    assert!(
        worst < 1e-6,
        "Jacobian differs from finite differences by {worst:e} (relative)"
    );
}

#[test]
fn jacobian_in_contact_while_swelling_and_shrinking() {
    let eq = equations(&["numerics.elements=24"]);
    // cold (t = 60 s, swelling) and hot (t = 200 s, shrinking), non-uniform stretch
    check_jacobian(&eq, &state(24, 1.1, 0.08), 60.0);
    check_jacobian(&eq, &state(24, 0.9, 0.05), 200.0);
}

/// The exact stick law (docs/friction.md): rows of nodes at rest are zero (dv = 0), sliding
/// rows as for a sliding node of the regularised law; these states have no node at a switching
/// point, so the finite differences see one smooth branch.
#[test]
fn jacobian_exact_stick_in_contact() {
    let eq = equations(&["numerics.elements=24", "friction.stick=exact"]);
    check_jacobian(&eq, &state(24, 1.1, 0.08), 60.0);
    check_jacobian(&eq, &state(24, 0.9, 0.05), 200.0);
}

#[test]
fn jacobian_off_the_wall() {
    // a wide channel (c = 0.25: off the wall below lambda = 0.512) and a strongly shrunk gel
    let eq = equations(&["numerics.elements=20", "geometry.channel_radius=0.4 cm"]);
    check_jacobian(&eq, &state(20, 0.45, 0.03), 200.0);
    // mixed: part of the chain on the wall, part off it
    check_jacobian(&eq, &state(20, 0.52, 0.06), 200.0);
}

/// The check itself cannot pass on a failed velocity solve: at lambda = 0.1 the gel would be
/// compressed past its dry state (phi = phi0/lambda > 1), the solve fails, and the NaN it
/// leaves must fail the comparison instead of vanishing in a max.
#[test]
#[should_panic(expected = "non-finite")]
fn jacobian_check_fails_on_a_failed_velocity_solve() {
    let eq = equations(&["numerics.elements=12"]);
    check_jacobian(&eq, &state(12, 0.1, 0.01), 60.0);
}

#[test]
fn reduced_solver_matches_dense_lu() {
    use diffsol_la::LinearSolver;
    let eq = equations(&["numerics.elements=30"]);
    let y = state(30, 1.05, 0.05);
    let n = y.len();
    let x = NalgebraVec::from_vec(y, NalgebraContext::default());
    let mut j = ReducedJacobian::identity(n, 0.0, NalgebraContext::default());
    eq.rhs().jacobian_inplace(&x, 60.0, &mut j);
    // Newton matrix I - c J for a BDF-like c
    let ident = ReducedJacobian::identity(n, 1.0, NalgebraContext::default());
    let mut newton = ReducedJacobian::identity(n, 0.0, NalgebraContext::default());
    diffsol::Matrix::scale_add_and_assign(&mut newton, &ident, -5.0, &j);
    let dense = newton.to_dense();
    let rhs: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).cos()).collect();
    let expected = dense
        .lu()
        .solve(&nalgebra::DVector::from_vec(rhs.clone()))
        .unwrap();
    let op = FixedOp(newton);
    let mut solver = ReducedLu::default();
    solver.set_sparsity(&op);
    solver.set_linearisation(&op);
    let mut b = NalgebraVec::from_vec(rhs, NalgebraContext::default());
    solver.solve_in_place(&mut b).unwrap();
    for i in 0..n {
        let got = b.inner().as_slice()[i];
        assert!(
            (got - expected[i]).abs() < 1e-9 * (1.0 + expected[i].abs()),
            "{i}: {got} vs {}",
            expected[i]
        );
    }
}
