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

// the binary's maths, so the live point equals the CLI's committed row to the last bits
use gelcrawl_portable_math as _;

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
/// step 1.97 exact / 1.78 regularised, eps_max 2.23 / 2.23 since its second-order
/// reconstruction (it was 1.02 as the largest element strain), alpha_swell 1.71 / 2.02 and
/// eps_ap 4.22 / 3.61 since the AP across a stuck core is reconstructed (issue 24; they were
/// 2.33 / 1.69 and 2.94 / 2.37 over larger errors at every N but 200)): about three
/// quarters of the smaller measured value, so eps_max must
/// stay clearly above first order. The N = 1600 reference's own error biases the fit little
/// (for a second-order output e_1600 ~ e_200 / 64) and the time-integration error at rtol 1e-9
/// (~1e-9 m on the step, the table of §11) is two decades below e_200.
const ORDER_MIN: [f64; 4] = [1.5, 1.6, 1.3, 1.8];
/// Largest error at the default N = 100 (measured largest of both laws: 5.8e-7 m, 8.1e-5,
/// 2.2e-4, 1.7e-5; alpha_swell's was 5.3e-4 and eps_ap's 4.7e-5 before issue 24's
/// reconstruction of the AP): about twice the measured value, rounded up.
const ERROR_AT_100_MAX: [f64; 4] = [1.2e-6, 2.0e-4, 5.0e-4, 4.0e-5];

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

/// The committed studies of `run --error-estimate` (scripts/error-estimate-study.py,
/// docs/model.md §11 "Error estimate"): the default scenario, on which the safety factor was
/// measured, and two held-out scenarios (`--set geometry.confinement=.. --set
/// friction.s_over_w=..`), each with the number of rows it must hold (two laws x four grids x
/// three quantities; c = 0.43, s/w = 0.3 never settles, so it has no settled-step rows).
const STUDIES: [(&str, usize); 3] = [
    ("error-estimate.csv", 2 * 4 * 3),
    ("error-estimate-c0.43-sw0.3.csv", 2 * 4 * 2),
    ("error-estimate-c0.25-sw0.5.csv", 2 * 4 * 3),
];

type Row = std::collections::HashMap<String, String>;

/// One committed study (a file of `STUDIES`), one row per stick law, N and quantity.
fn error_estimate_study_file(file: &str) -> Vec<Row> {
    let path = format!("{}/docs/results/{file}", env!("CARGO_MANIFEST_DIR"));
    let mut r = csv::Reader::from_path(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    r.deserialize().map(|row| row.expect("a CSV row")).collect()
}

/// The default scenario's study.
fn error_estimate_study() -> Vec<Row> {
    error_estimate_study_file(STUDIES[0].0)
}

fn cell(row: &Row, k: &str) -> f64 {
    row[k]
        .parse()
        .unwrap_or_else(|_| panic!("{k} = {:?}", row[k]))
}

/// Rows of the studies where the estimate is a bound but more than 10x the actual error
/// (docs/model.md §11 "Error estimate"). On the default scenario one: the regularised law's
/// settled step at N = 200, whose actual error (8.1e-8 m, 2.5e-5 relative) is accidentally
/// small, 1/27 of its N = 100 error. Held out (the factor was not fitted there), the errors
/// that fall much faster than the differences the estimate sees: the steps of c = 0.25 at
/// N = 100 (the error falls 18x from N = 50 and the space difference does not show it) and
/// three more of c = 0.25, the regularised law's locked-like steps of c = 0.43, s/w = 0.3 at
/// N = 200 and 400 (errors of 1.6e-9 and 2.7e-10 m beside time differences of 1.6e-8 and
/// 1.8e-8 m). `estimate_cannot_be_useful_everywhere` shows that no estimator increasing in
/// the differences it sees could be both a bound and within 10x on every row.
const NOT_USEFUL: [(&str, &str, &str, &str); 9] = [
    ("error-estimate.csv", "regularised", "200", "settled_step_m"),
    (
        "error-estimate-c0.43-sw0.3.csv",
        "regularised",
        "200",
        "steady_step_m",
    ),
    (
        "error-estimate-c0.43-sw0.3.csv",
        "regularised",
        "400",
        "steady_step_m",
    ),
    (
        "error-estimate-c0.25-sw0.5.csv",
        "exact",
        "100",
        "steady_step_m",
    ),
    (
        "error-estimate-c0.25-sw0.5.csv",
        "exact",
        "100",
        "settled_step_m",
    ),
    (
        "error-estimate-c0.25-sw0.5.csv",
        "exact",
        "400",
        "settled_step_m",
    ),
    (
        "error-estimate-c0.25-sw0.5.csv",
        "regularised",
        "100",
        "steady_step_m",
    ),
    (
        "error-estimate-c0.25-sw0.5.csv",
        "regularised",
        "100",
        "settled_step_m",
    ),
    (
        "error-estimate-c0.25-sw0.5.csv",
        "regularised",
        "200",
        "steady_step_m",
    ),
];

/// The error estimate is conservative and useful on the committed studies (the criterion of
/// issue 24): at N = 50, 100, 200 and 400, for the steady step, the settled step and eps_max,
/// actual <= estimate <= 10 max(actual, 1e-6 |reference|), with actual the error against
/// N = 1600, rtol 1e-10 (a bound, so no two-sided factor: the errors change sign near N = 100).
/// Every row of every study is a bound; every row of the default exact law is within 10x; the
/// `NOT_USEFUL` rows, and only they, are more than 10x.
#[test]
fn error_estimate_study_is_conservative_and_useful() {
    for (file, count) in STUDIES {
        let rows = error_estimate_study_file(file);
        assert_eq!(rows.len(), count, "{file}: rows");
        for row in &rows {
            let (value, reference) = (cell(row, "value"), cell(row, "reference"));
            let actual = (value - reference).abs();
            // the CSV's actual error and differences are the ones recomputed from its
            // full-precision columns
            assert!((cell(row, "actual_error") - actual).abs() <= 1e-6 * actual + 1e-300);
            for (diff, other) in [("space_diff", "coarse"), ("time_diff", "loose")] {
                let d = value - cell(row, other);
                assert!((cell(row, diff) - d).abs() <= 1e-6 * d.abs() + 1e-300);
            }
            let estimate = cell(row, "estimate");
            let what = format!(
                "{file}: {} N = {} {}",
                row["stick"], row["elements"], row["quantity"]
            );
            assert!(
                estimate >= actual,
                "{what}: estimate {estimate:e} < actual {actual:e}"
            );
            let upper = 10.0 * actual.max(1e-6 * reference.abs());
            let key = (
                file,
                row["stick"].as_str(),
                row["elements"].as_str(),
                row["quantity"].as_str(),
            );
            assert_eq!(
                estimate <= upper,
                !NOT_USEFUL.contains(&key),
                "{what}: estimate {estimate:e}, 10x bound {upper:e}"
            );
        }
    }
}

/// Why the held-out exceptions are not the estimator's to remove (docs/model.md §11 "Error
/// estimate"): two rows where the second sees larger differences in space and in time, so
/// that any estimate non-decreasing in |Q(N) - Q(N/2)| and |Q(rtol) - Q(10 rtol)| is at least
/// as large there, yet its actual error is more than 10 times smaller than the first's: an
/// estimate that bounds the first cannot be within 10x of the second.
#[test]
fn estimate_cannot_be_useful_everywhere() {
    let find = |file: &str, n: &str| {
        error_estimate_study_file(file)
            .into_iter()
            .find(|r| {
                r["stick"] == "exact" && r["elements"] == n && r["quantity"] == "steady_step_m"
            })
            .expect("the row")
    };
    let a = find("error-estimate.csv", "50");
    let b = find("error-estimate-c0.25-sw0.5.csv", "100");
    for k in ["space_diff", "time_diff"] {
        assert!(cell(&b, k).abs() >= cell(&a, k).abs(), "{k}");
    }
    let floor_b = 1e-6 * cell(&b, "reference").abs();
    assert!(
        cell(&a, "actual_error") > 10.0 * cell(&b, "actual_error").max(floor_b),
        "{} vs {}",
        a["actual_error"],
        b["actual_error"]
    );
}

/// One cheap live point of the study: the default scenario at N = 50 (exact stick) re-run
/// with `gelcrawl::estimate::error_estimate` gives its committed row (the runs are
/// deterministic with the portable maths: values to 1e-12 relative, the estimate to the CSV's
/// 7 printed digits).
#[test]
fn error_estimate_live_point_matches_the_study() {
    let s = scenario(&["numerics.elements=50"]);
    let base = simulate(&s);
    let e = gelcrawl::estimate::error_estimate(&s, &base, &|| false).expect("estimate");
    let rows = error_estimate_study();
    let picks = [
        ("steady_step_m", e.steady_step_m.as_ref()),
        ("settled_step_m", e.settled_step_m.as_ref()),
        ("eps_max", e.eps_max.as_ref()),
    ];
    for (name, q) in picks {
        let q = q.unwrap_or_else(|| panic!("{name} estimated"));
        let row = rows
            .iter()
            .find(|r| r["stick"] == "exact" && r["elements"] == "50" && r["quantity"] == name)
            .expect("the N = 50 exact row");
        for (k, live, rel) in [
            ("value", q.value, 1e-12),
            ("coarse", q.coarse, 1e-12),
            ("loose", q.loose, 1e-12),
            ("estimate", q.total, 1e-6),
        ] {
            let committed = cell(row, k);
            assert!(
                (live - committed).abs() <= rel * committed.abs(),
                "{name} {k}: live {live:e}, committed {committed:e}"
            );
        }
    }
}

/// `run --error-estimate`: the JSON is the plain run's document plus an `error_estimate`
/// object whose parts add up (total = space + time, each non-negative), the text report prints
/// its lines, and a mesh too small to halve is bad input (exit 2) naming the key and range.
#[test]
fn run_error_estimate_cli() {
    let dir = std::env::temp_dir();
    let args = ["run", "-q", "--json", "--set", "numerics.elements=20"];
    let plain = common::gelcrawl_in(&dir, &args);
    common::ok(&plain);
    let with = common::gelcrawl_in(&dir, &[&args[..], &["--error-estimate"]].concat());
    common::ok(&with);
    let mut a: serde_json::Value = serde_json::from_str(&common::stdout(&plain)).unwrap();
    let mut b: serde_json::Value = serde_json::from_str(&common::stdout(&with)).unwrap();
    let e = b
        .as_object_mut()
        .unwrap()
        .remove("error_estimate")
        .expect("error_estimate");
    for v in [&mut a, &mut b] {
        v["solver"].as_object_mut().unwrap().remove("wall_time_s");
    }
    assert_eq!(a, b, "the run's own fields are unchanged");
    assert_eq!(e["coarse_elements"], 10);
    // the looser tolerance is the decimal ten times the default 1e-6, not 9.999999999999999e-6
    assert_eq!(e["loose_rtol"].as_f64(), Some(1e-5), "{}", e["loose_rtol"]);
    for q in ["steady_step_m", "settled_step_m", "eps_max"] {
        let (s, t, total) = (
            e[q]["space"].as_f64().unwrap(),
            e[q]["time"].as_f64().unwrap(),
            e[q]["total"].as_f64().unwrap(),
        );
        assert!(s >= 0.0 && t >= 0.0 && total == s + t, "{q}: {}", e[q]);
    }
    let text = common::gelcrawl_in(
        &dir,
        &[
            "run",
            "-q",
            "--error-estimate",
            "--set",
            "numerics.elements=20",
        ],
    );
    common::ok(&text);
    let out = common::stdout(&text);
    assert!(
        out.contains("error estimate                N = 20 against N/2 = 10"),
        "{out}"
    );
    assert!(out.contains("  steady step "), "{out}");
    let bad = common::gelcrawl_in(
        &dir,
        &[
            "run",
            "-q",
            "--error-estimate",
            "--set",
            "numerics.elements=7",
        ],
    );
    assert_eq!(bad.status.code(), Some(2), "{}", common::stderr(&bad));
    let msg = common::stderr(&bad);
    assert!(
        msg.contains("numerics.elements = 7") && msg.contains("at least 8"),
        "{msg}"
    );
}
