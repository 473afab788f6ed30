//! Spatial and time convergence of the headline outputs (docs/model.md §11, "Mesh
//! convergence" and "Time-integration error"), for both stick laws.
//!
//! Space: the steady step, the last cycle's eps_max, alpha_swell and eps_ap on N = 25..200
//! against a reference at N = 1600 (3 cycles, rtol 1e-9). The N = 1600 runs take too long for
//! the suite, so their values are test data (tests/data/mesh_reference.json), written by the
//! ignored test `write_mesh_reference` (`cargo test --release --test convergence --
//! --ignored write_mesh_reference`): the cheap grids are checked against it in CI, and the
//! reference itself is a regression guard, re-run by hand after a change of the model.
//!
//! Time: the steady step at rtol 1e-4..1e-7 against rtol 1e-9 (N = 100).

mod common;

use common::{scenario, simulate, zip_eq};

const STICKS: [&str; 2] = ["exact", "regularised"];
const GRIDS: [usize; 4] = [25, 50, 100, 200];
const REFERENCE_N: usize = 1600;
const OUTPUTS: [&str; 4] = ["step_m", "eps_max", "alpha_swell", "eps_ap"];

/// The headline outputs of the mesh study: the steady step [m] and the last cycle's eps_max,
/// alpha_swell and eps_ap.
fn headline(stick: &str, n: usize) -> [f64; 4] {
    let r = simulate(&scenario(&[
        "schedule.cycles=3",
        "numerics.rtol=1e-9",
        "numerics.atol=1e-12",
        &format!("numerics.elements={n}"),
        &format!("friction.stick={stick}"),
    ]));
    let last = r.cycles.last().expect("cycles");
    let out = [
        r.mean_step_steady_m.expect("steady step"),
        last.eps_max,
        last.alpha_swell.expect("alpha_swell"),
        last.eps_ap.expect("eps_ap"),
    ];
    assert!(out.iter().all(|x| x.is_finite()), "{out:?}");
    out
}

/// Least-squares slope of ln e against ln N: the observed order is minus it.
fn fitted_order(n: &[usize], e: &[f64]) -> f64 {
    let pts: Vec<(f64, f64)> = zip_eq(n, e)
        .map(|(&n, &e)| ((n as f64).ln(), e.ln()))
        .collect();
    let k = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / k,
        pts.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    -sxy / sxx
}

fn sci(x: &[f64]) -> String {
    let v: Vec<String> = x.iter().map(|x| format!("{x:.2e}")).collect();
    v.join(", ")
}

fn reference() -> serde_json::Value {
    serde_json::from_str(include_str!("data/mesh_reference.json")).expect("reference JSON")
}

/// Writes the N = 1600 reference values (and prints the whole table of docs/model.md §11).
/// Slow (several minutes); run by hand after a change of the model.
#[test]
#[ignore]
fn write_mesh_reference() {
    let mut json = serde_json::Map::new();
    for stick in STICKS {
        let r = headline(stick, REFERENCE_N);
        let mut m = serde_json::Map::new();
        for (name, v) in zip_eq(&OUTPUTS, &r) {
            m.insert(name.to_string(), serde_json::json!(v));
        }
        json.insert(stick.to_string(), serde_json::Value::Object(m));
        eprintln!("{stick} N = {REFERENCE_N}: {r:?}");
        for n in GRIDS.iter().chain(&[400, 800]) {
            let h = headline(stick, *n);
            let e: Vec<String> = zip_eq(&h, &r)
                .map(|(a, b)| format!("{:+.2e}", a - b))
                .collect();
            eprintln!("{stick} N = {n}: {h:?} errors {e:?}");
        }
    }
    let text = serde_json::to_string_pretty(&serde_json::Value::Object(json)).unwrap() + "\n";
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/mesh_reference.json"
    );
    std::fs::write(path, text).expect("write the reference");
}

/// Smallest fitted order over N = 25..200 for each output (measured, docs/model.md §11:
/// step 1.97 exact / 1.78 regularised, eps_max 2.20 / 2.20 since its second-order
/// reconstruction (it was 1.02 as the largest element strain), alpha_swell 2.33 / 1.69,
/// eps_ap 2.94 / 2.37): about three quarters of the smaller measured value, so eps_max must
/// stay clearly above first order. The N = 1600 reference's own error biases the fit little
/// (for a second-order output e_1600 ~ e_200 / 64) and the time-integration error at rtol 1e-9
/// (~1e-9 m on the step, the table of §11) is two decades below e_200.
const ORDER_MIN: [f64; 4] = [1.5, 1.6, 1.3, 1.8];
/// Largest error at the default N = 100 (measured largest of both laws: 5.8e-7 m, 8.1e-5,
/// 5.3e-4, 4.7e-5): about twice the measured value, rounded up.
const ERROR_AT_100_MAX: [f64; 4] = [1.2e-6, 2.0e-4, 1.1e-3, 1.0e-4];

/// Spatial convergence of the headline outputs for both stick laws: the errors on
/// N = 25..200 against the committed N = 1600 reference fall with the fitted order of
/// `ORDER_MIN` at least, and the error at N = 100 is below `ERROR_AT_100_MAX`. The error
/// changes sign between N = 50 and 100 (stick zones and the AP fall between nodes
/// differently), so successive differences (a three-grid estimate) are no measure; the fit
/// of ln |e| against ln N over four grids against the finer reference is.
#[test]
fn headline_outputs_converge_under_mesh_refinement() {
    let reference = reference();
    let mut report = Vec::new();
    for stick in STICKS {
        let r: Vec<f64> = OUTPUTS
            .iter()
            .map(|k| reference[stick][*k].as_f64().expect("reference value"))
            .collect();
        let runs: Vec<[f64; 4]> = GRIDS.iter().map(|&n| headline(stick, n)).collect();
        for (k, name) in OUTPUTS.iter().enumerate() {
            let e: Vec<f64> = runs.iter().map(|h| (h[k] - r[k]).abs()).collect();
            assert!(
                e.iter().all(|x| x.is_finite() && *x > 0.0),
                "{stick} {name}: {e:?}"
            );
            let p = fitted_order(&GRIDS, &e);
            report.push(format!(
                "{stick} {name}: errors {}, fitted order {p:.2}",
                sci(&e)
            ));
            assert!(
                p >= ORDER_MIN[k],
                "{stick} {name}: fitted order {p:.2} < {} (errors {e:?} at N = {GRIDS:?})",
                ORDER_MIN[k]
            );
            assert!(
                e[2] <= ERROR_AT_100_MAX[k],
                "{stick} {name}: error {:e} at N = 100 > {:e}",
                e[2],
                ERROR_AT_100_MAX[k]
            );
        }
    }
    eprintln!("{}", report.join("\n"));
}

/// The steady step of the default scenario (3 cycles, N = 100) at relative tolerance `rtol`
/// (atol = rtol / 1000, the default ratio).
fn step_at_rtol(stick: &str, rtol: f64) -> f64 {
    let r = simulate(&scenario(&[
        "schedule.cycles=3",
        &format!("numerics.rtol={rtol:e}"),
        &format!("numerics.atol={:e}", rtol * 1e-3),
        &format!("friction.stick={stick}"),
    ]));
    r.mean_step_steady_m.expect("steady step")
}

/// Prints the time-convergence table of docs/model.md §11 (rtol 1e-3..1e-8 against 1e-10).
#[test]
#[ignore]
fn print_time_convergence_table() {
    for stick in STICKS {
        let reference = step_at_rtol(stick, 1e-10);
        for rtol in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9] {
            let s = step_at_rtol(stick, rtol);
            eprintln!(
                "{stick} rtol {rtol:e}: step {s:.12e} m, error {:+.2e} m ({:+.2e} relative)",
                s - reference,
                (s - reference) / reference
            );
        }
    }
}

/// Time convergence of the steady step (N = 100, 3 cycles, both stick laws): against rtol
/// 1e-9 the error at rtol 1e-4, 1e-5, 1e-6, 1e-7 falls with a fitted rate (slope of ln |e|
/// against ln rtol) of at least 0.35, by at least 10x from 1e-4 to 1e-7, and is below 1.5e-4
/// relative at the default 1e-6. Measured (docs/model.md §11): rate 0.53 exact, 0.51
/// regularised; 35x and 28x; 1.2e-5 and 1.0e-4 relative at 1e-6. The error does not fall at
/// every step (exact law: 3.9e-8 m at 1e-6, 4.5e-8 m at 1e-7; regularised: 1.6e-6 m at 1e-4,
/// 1.8e-6 m at 1e-5): the stick/slip kinks make the local error estimates of the BDF steps an
/// imperfect guide, so the test asserts the trend, not each decade. The reference's own error
/// (~1e-9 m at rtol 1e-9) is a few per cent of the smallest error compared.
#[test]
fn steady_step_converges_as_rtol_shrinks() {
    const RTOLS: [f64; 4] = [1e-4, 1e-5, 1e-6, 1e-7];
    let mut report = Vec::new();
    for stick in STICKS {
        let reference = step_at_rtol(stick, 1e-9);
        let e: Vec<f64> = RTOLS
            .iter()
            .map(|&rtol| (step_at_rtol(stick, rtol) - reference).abs())
            .collect();
        assert!(
            e.iter().all(|x| x.is_finite() && *x > 0.0),
            "{stick}: {e:?}"
        );
        // the fit of ln e against ln rtol: fitted_order fits against ln N, so pass 1/rtol
        let inverse: Vec<usize> = RTOLS.iter().map(|r| (1.0 / r).round() as usize).collect();
        let rate = fitted_order(&inverse, &e);
        report.push(format!(
            "{stick}: errors {} m, fitted rate {rate:.2}",
            sci(&e)
        ));
        assert!(rate >= 0.35, "{stick}: rate {rate:.2}, errors {e:?}");
        assert!(e[3] * 10.0 <= e[0], "{stick}: errors {e:?}");
        assert!(
            e[2] <= 1.5e-4 * reference.abs(),
            "{stick}: error {:e} at the default rtol",
            e[2]
        );
    }
    eprintln!("{}", report.join("\n"));
}
