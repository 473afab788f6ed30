//! Linear solvers for the Newton matrix I - c J of the reduced ODE, measured on the same
//! matrices: gelcrawl's O(N) Schur-complement solver (ReducedLu), a dense LU of I - c J
//! (nalgebra, what a dense Jacobian route would do: J is dense), and faer's sparse LU of the
//! equivalent banded augmented system [[I, -c D], [B, H]] of size 2N + 2.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use diffsol::{Matrix, NalgebraContext, NalgebraVec, NonLinearOpJacobian, OdeEquations, Vector};
use diffsol_la::LinearSolver;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use gelcrawl::linsolve::{FixedOp, ReducedJacobian, ReducedLu};
use gelcrawl::model::Crawler;
use gelcrawl::model::equations::CrawlerEquations;
use gelcrawl::scenario::Scenario;
use std::hint::black_box;

/// The Newton matrix I - c J at a swelling state of the default scenario with N elements.
fn newton_matrix(n: usize, c: f64) -> ReducedJacobian {
    let mut s = Scenario::embedded_default();
    s.numerics.elements = n;
    let eq = CrawlerEquations::new(Crawler::new(&s));
    let y = eq.crawler.perturbed_state(1.1, 0.05);
    let x = NalgebraVec::from_vec(y, NalgebraContext::default());
    let mut j = ReducedJacobian::identity(n + 1, 0.0, NalgebraContext::default());
    eq.rhs().jacobian_inplace(&x, 60.0, &mut j);
    let ident = ReducedJacobian::identity(n + 1, 1.0, NalgebraContext::default());
    let mut m = ReducedJacobian::identity(n + 1, 0.0, NalgebraContext::default());
    m.scale_add_and_assign(&ident, -c, &j);
    m
}

/// Triplets of the augmented system in (z_lambda (N), z_x (1), u (N + 1)) order:
/// a z + b D u = r, a z_x + b u_0 = r_x, B z + H u = 0.
fn augmented(m: &ReducedJacobian) -> Vec<Triplet<usize, usize, f64>> {
    let n1 = m.nstates();
    let ne = n1 - 1;
    let u = |i: usize| n1 + i;
    let mut t = Vec::new();
    for e in 0..ne {
        t.push(Triplet::new(e, e, m.a));
        t.push(Triplet::new(e, u(e), -m.b * m.inv_dx));
        t.push(Triplet::new(e, u(e + 1), m.b * m.inv_dx));
    }
    t.push(Triplet::new(ne, ne, m.a));
    t.push(Triplet::new(ne, u(0), m.b));
    for i in 0..n1 {
        if i > 0 {
            t.push(Triplet::new(u(i), i - 1, m.b_left[i]));
            t.push(Triplet::new(u(i), u(i - 1), m.h_lower[i]));
        }
        if i < ne {
            t.push(Triplet::new(u(i), i, m.b_right[i]));
        }
        t.push(Triplet::new(u(i), u(i), m.h_diag[i]));
        if i + 1 < n1 {
            t.push(Triplet::new(u(i), u(i + 1), m.h_upper[i]));
        }
    }
    t
}

fn solvers(c: &mut Criterion) {
    let mut g = c.benchmark_group("newton_solve");
    g.sample_size(10);
    for n in [100, 400, 1600] {
        let m = newton_matrix(n, 10.0);
        let rhs: Vec<f64> = (0..=n).map(|i| (0.37 * i as f64).cos()).collect();
        let op = FixedOp(m.clone());
        g.bench_function(BenchmarkId::new("reduced_schur_O(N)", n), |b| {
            let mut solver = ReducedLu::default();
            solver.set_sparsity(&op);
            b.iter(|| {
                solver.set_linearisation(black_box(&op));
                let mut x = NalgebraVec::from_vec(rhs.clone(), NalgebraContext::default());
                solver.solve_in_place(&mut x).unwrap();
                x
            })
        });
        let dense = m.to_dense();
        g.bench_function(BenchmarkId::new("dense_lu_nalgebra", n), |b| {
            b.iter(|| {
                let lu = black_box(&dense).clone().lu();
                lu.solve(&nalgebra::DVector::from_vec(rhs.clone())).unwrap()
            })
        });
        let size = 2 * (n + 1);
        let sparse =
            SparseColMat::<usize, f64>::try_new_from_triplets(size, size, &augmented(&m)).unwrap();
        let mut full_rhs = rhs.clone();
        full_rhs.resize(size, 0.0);
        let col = faer::col::Col::from_fn(size, |i| full_rhs[i]);
        // the three solve the same system
        {
            let mut solver = ReducedLu::default();
            solver.set_sparsity(&op);
            solver.set_linearisation(&op);
            let mut x = NalgebraVec::from_vec(rhs.clone(), NalgebraContext::default());
            solver.solve_in_place(&mut x).unwrap();
            let xf = sparse.sp_lu().unwrap().solve(&col);
            let xd = dense
                .clone()
                .lu()
                .solve(&nalgebra::DVector::from_vec(rhs.clone()))
                .unwrap();
            for i in 0..=n {
                let r = x.get_index(i);
                assert!(
                    (r - xf[i]).abs() < 1e-8 * (1.0 + r.abs()),
                    "faer differs at {i}"
                );
                assert!(
                    (r - xd[i]).abs() < 1e-8 * (1.0 + r.abs()),
                    "dense differs at {i}"
                );
            }
        }
        g.bench_function(BenchmarkId::new("faer_sparse_lu_augmented", n), |b| {
            b.iter(|| {
                let lu = black_box(&sparse).sp_lu().unwrap();
                lu.solve(&col)
            })
        });
    }
    g.finish();
}

// No HTML plots: gelcrawl's own plotters build registers its fonts with ab_glyph (embedded
// DejaVu), and cargo's feature unification hands criterion that same build, in which criterion's
// plots find no font and panic. The measurements and their console report are unaffected.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = solvers
}
criterion_main!(benches);
