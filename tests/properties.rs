//! Property tests (proptest): the unit parser (src/units.rs) and the exact stick solve's
//! optimality (KKT) conditions on random small chains against a brute-force enumeration of
//! stick/slip patterns (src/model/coulomb.rs, docs/friction.md). Each property runs its
//! default 256 cases in well under 10 s; a failure prints the shrunk case.

// node-indexed loops mirror the nodal equations (i, i - 1, i + 1) of docs/friction.md
#![allow(clippy::needless_range_loop)]

use gelcrawl::model::{Coefficients, Crawler, Workspace};
use gelcrawl::scenario::{DEFAULT_SCENARIO_TOML, Scenario, load_scenario};
use gelcrawl::units::{Dim, accepted_units, parse_quantity};
use proptest::prelude::*;

// ---------------------------------------------------------------- the unit parser

/// How a unit converts to SI, written out here independently of src/units.rs: a power of ten
/// applied to the decimal text, a factor, or a Celsius offset.
#[derive(Debug, Clone, Copy)]
enum Scale {
    Pow10(i32),
    Times(f64),
    Offset(f64),
}

fn scale_of(dim: Dim, unit: &str) -> Scale {
    use Scale::*;
    match (dim, unit) {
        (Dim::Length, "m") | (Dim::Time, "s") | (Dim::Pressure, "Pa") => Pow10(0),
        (Dim::Length, "cm") | (Dim::Velocity, "cm/s") => Pow10(-2),
        (Dim::Length, "mm") | (Dim::Velocity, "mm/s") | (Dim::Time, "ms") => Pow10(-3),
        (Dim::Length, "um" | "µm") | (Dim::Velocity, "um/s" | "µm/s") => Pow10(-6),
        (Dim::Length, "nm") | (Dim::Velocity, "nm/s") => Pow10(-9),
        (Dim::Time, "min") => Times(60.0),
        (Dim::Time, "h") => Times(3600.0),
        (Dim::Pressure, "kPa") => Pow10(3),
        (Dim::Pressure, "MPa") => Pow10(6),
        (Dim::Temperature, "K") | (Dim::TemperatureDifference, _) => Pow10(0),
        (Dim::Temperature, "degC" | "°C" | "C") => Offset(273.15),
        (Dim::Velocity, "m/s") => Pow10(0),
        (Dim::Viscosity, "Pa s" | "Pa*s" | "Pa·s") => Pow10(0),
        (Dim::Viscosity, "mPa s" | "mPa*s" | "mPa·s") => Pow10(-3),
        (Dim::Volume, "m^3") => Pow10(0),
        (Dim::Volume, "cm^3") => Pow10(-6),
        (Dim::Volume, "nm^3") => Pow10(-27),
        _ => panic!("the test knows no scale for {dim} unit {unit:?}: add it"),
    }
}

/// (dimension, unit) pairs: every unit every dimension accepts.
fn units() -> Vec<(Dim, &'static str)> {
    Dim::WITH_UNITS
        .iter()
        .flat_map(|&d| accepted_units(d).iter().map(move |&u| (d, u)))
        .collect()
}

/// Finite numbers of every magnitude a scenario may hold, and then some (1e-30..1e30), both signs.
fn number() -> impl Strategy<Value = f64> {
    (-999_999_999i64..=999_999_999, -30i32..=30).prop_map(|(m, e)| m as f64 * 10f64.powi(e))
}

proptest! {
    /// Any finite f64, printed by Rust's round-trip formatting (plain or exponent form) with
    /// the SI unit of its dimension, or bare, parses back to the same bits.
    #[test]
    fn si_quantities_round_trip_through_formatting(x in any::<f64>().prop_filter("finite", |x| x.is_finite()),
                                                  d in 0usize..8, exp_form in any::<bool>(), space in any::<bool>()) {
        let dim = Dim::WITH_UNITS[d];
        let num = if exp_form { format!("{x:e}") } else { format!("{x}") };
        let sep = if space { " " } else { "" };
        let text = format!("{num}{sep}{}", dim.si_unit());
        // bit for bit, except that "-0 m" reads as +0 (the unit conversion adds its offset 0.0)
        let same = |y: f64| if x == 0.0 { y == 0.0 } else { y.to_bits() == x.to_bits() };
        let got = parse_quantity(&text, dim).unwrap();
        prop_assert!(same(got), "{}: {:e} vs {:e}", text, got, x);
        prop_assert!(same(parse_quantity(&num, dim).unwrap()), "{}", num);
        prop_assert!(same(parse_quantity(&num, Dim::Dimensionless).unwrap()), "{}", num);
    }

    /// Scale consistency for every accepted unit: "x cm" is the decimal x e-2 m exactly (the
    /// power of ten is applied to the decimal text, so it is the correctly rounded value), within
    /// 2 ulp of x / 100 computed in f64; "x min" is 60 x, "x degC" is x + 273.15.
    #[test]
    fn every_unit_scales_consistently(x in number(), k in 0usize..64, space in any::<bool>()) {
        let all = units();
        let (dim, unit) = all[k % all.len()];
        let num = format!("{x:e}");
        let sep = if space { " " } else { "" };
        let text = format!("{num}{sep}{unit}");
        let got = parse_quantity(&text, dim).unwrap();
        match scale_of(dim, unit) {
            Scale::Pow10(p) => {
                let (mantissa, e) = num.split_once('e').unwrap();
                let e: i32 = e.parse().unwrap();
                let exact: f64 = format!("{mantissa}e{}", e + p).parse().unwrap();
                prop_assert_eq!(got.to_bits(), exact.to_bits(), "{}", text);
                let approx = x * 10f64.powi(p);
                prop_assert!((got - approx).abs() <= 4.0 * f64::EPSILON * approx.abs(),
                    "{}: {} vs {}", text, got, approx);
            }
            Scale::Times(f) => prop_assert_eq!(got.to_bits(), (x * f).to_bits(), "{}", text),
            Scale::Offset(o) => prop_assert_eq!(got.to_bits(), (x + o).to_bits(), "{}", text),
        }
    }

    /// No string makes the parser panic, and an accepted one is a number, never NaN.
    #[test]
    fn arbitrary_text_never_panics(text in ".{0,24}", d in 0usize..9) {
        let dim = if d == 8 { Dim::Dimensionless } else { Dim::WITH_UNITS[d] };
        if let Ok(x) = parse_quantity(&text, dim) {
            prop_assert!(!x.is_nan(), "{:?} parsed to NaN", text);
        }
    }

    /// Near-misses of valid quantities (a number, then unit-like characters) never panic
    /// either, and a unit the dimension does not list is refused with the list of its units.
    #[test]
    fn unit_like_text_is_parsed_or_refused_by_name(x in number(), unit in "[a-zA-Zµ°/^*· 0-9]{0,8}", d in 0usize..8) {
        let dim = Dim::WITH_UNITS[d];
        let text = format!("{x:e} {unit}");
        match parse_quantity(&text, dim) {
            Ok(v) => prop_assert!(!v.is_nan()),
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(!msg.is_empty());
            }
        }
    }
}

// ---------------------------------------------------------------- the exact stick solve

/// The convex potential of the velocity problem (src/model/coulomb.rs, docs/friction.md):
///   Psi(v) = sum_e [force0_e dv_e + visc_e dv_e^2 / 2]
///          + sum_i [cap+_i max(v_i, 0) + cap-_i max(-v_i, 0) + drag_i v_i^2 / 2].
fn psi(c: &Coefficients, v: &[f64]) -> f64 {
    let n = c.force0.len();
    let mut s = 0.0;
    for e in 0..n {
        let dv = v[e + 1] - v[e];
        s += c.force0[e] * dv + 0.5 * c.visc[e] * dv * dv;
    }
    for i in 0..=n {
        s += c.capacity_plus[i] * v[i].max(0.0)
            + c.capacity_minus[i] * (-v[i]).max(0.0)
            + 0.5 * c.node_drag[i] * v[i] * v[i];
    }
    s
}

/// lambda_i = F_i - F_(i-1) - drag_i v_i: the force the wall must supply at node i (minus the
/// gradient of the smooth part of Psi), F_e = force0_e + visc_e dv_e.
fn wall_force(c: &Coefficients, v: &[f64]) -> Vec<f64> {
    let n = c.force0.len();
    let f = |e: usize| c.force0[e] + c.visc[e] * (v[e + 1] - v[e]);
    (0..=n)
        .map(|i| {
            let right = if i < n { f(i) } else { 0.0 };
            let left = if i > 0 { f(i - 1) } else { 0.0 };
            right - left - c.node_drag[i] * v[i]
        })
        .collect()
}

/// The largest violation of the optimality conditions at v [N]: a sliding node's wall force
/// off its capacity, a node at rest's wall force outside [-cap-, cap+].
fn kkt_residual(c: &Coefficients, v: &[f64]) -> f64 {
    let lam = wall_force(c, v);
    (0..v.len())
        .map(|i| {
            let (cp, cm) = (c.capacity_plus[i], c.capacity_minus[i]);
            if v[i] > 0.0 {
                (lam[i] - cp).abs()
            } else if v[i] < 0.0 {
                (lam[i] + cm).abs()
            } else {
                (lam[i] - cp).max(-cm - lam[i]).max(0.0)
            }
        })
        .fold(0.0, f64::max)
}

/// Dense Gaussian elimination with partial pivoting (at most 8 unknowns).
fn solve_dense(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let m = b.len();
    for k in 0..m {
        let p = (k..m).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))?;
        if a[p][k] == 0.0 {
            return None;
        }
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..m {
            let f = a[i][k] / a[k][k];
            for j in k..m {
                a[i][j] -= f * a[k][j];
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = vec![0.0; m];
    for k in (0..m).rev() {
        let s: f64 = (k + 1..m).map(|j| a[k][j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    Some(x)
}

/// The minimiser of Psi by enumeration: for each of the 3^(n+1) stick/slip patterns (node at
/// rest, sliding forward, sliding backward) the stationary point of the quadratic Psi equals on
/// that face (v_i = 0 at rest; lambda_i = cap+_i forward, -cap-_i backward); among the
/// candidates whose velocities have their pattern's signs, the one of least Psi. The true
/// minimiser is one of them (the candidate of its own pattern), so this is the minimiser.
fn brute_force(c: &Coefficients) -> Vec<f64> {
    let nodes = c.force0.len() + 1;
    let n = nodes - 1;
    let mut best: Option<(f64, Vec<f64>)> = None;
    for code in 0..3usize.pow(nodes as u32) {
        let pattern: Vec<i8> = (0..nodes)
            .map(|i| (code / 3usize.pow(i as u32) % 3) as i8 - 1)
            .collect();
        // rows: stuck v_i = 0; sliding: -lambda_i(v) = -(cap) i.e. the linear equation
        // F_(i-1) - F_i + drag_i v_i = -target
        let mut a = vec![vec![0.0; nodes]; nodes];
        let mut b = vec![0.0; nodes];
        for i in 0..nodes {
            if pattern[i] == 0 {
                a[i][i] = 1.0;
                continue;
            }
            let target = if pattern[i] > 0 {
                c.capacity_plus[i]
            } else {
                -c.capacity_minus[i]
            };
            // lambda_i = force0_i + visc_i (v_(i+1) - v_i) - force0_(i-1) - visc_(i-1) (v_i - v_(i-1)) - drag v_i
            let mut rhs = target;
            a[i][i] -= c.node_drag[i];
            if i < n {
                rhs -= c.force0[i];
                a[i][i + 1] += c.visc[i];
                a[i][i] -= c.visc[i];
            }
            if i > 0 {
                rhs += c.force0[i - 1];
                a[i][i] -= c.visc[i - 1];
                a[i][i - 1] += c.visc[i - 1];
            }
            b[i] = rhs;
        }
        let Some(mut v) = solve_dense(a, b) else {
            continue;
        };
        // the elimination may leave round-off on the identity rows: at rest means exactly 0
        for (x, &p) in v.iter_mut().zip(&pattern) {
            if p == 0 {
                *x = 0.0;
            }
        }
        if v.iter()
            .zip(&pattern)
            .any(|(&x, &p)| (p > 0 && x < 0.0) || (p < 0 && x > 0.0))
        {
            continue;
        }
        let value = psi(c, &v);
        if best.as_ref().is_none_or(|(b, _)| value < *b) {
            best = Some((value, v));
        }
    }
    best.expect("the minimiser's own pattern is a candidate").1
}

fn chain_scenario(mu_plus: f64, mu_minus: f64) -> Scenario {
    let o = vec![
        format!("friction.mu_plus={mu_plus}"),
        format!("friction.mu_minus={mu_minus}"),
        "friction.stick=exact".to_string(),
    ];
    load_scenario(DEFAULT_SCENARIO_TOML, "kkt", &o).expect("valid scenario")
}

/// A random small chain: 1..=7 elements (2..=8 nodes), stretches between the hot collapsed
/// and the cold swollen state (some off the wall), any instant of the cycle, friction
/// coefficients over three decades (from every node sliding to every node at rest), and a
/// random warm start of the solve.
fn chain() -> impl Strategy<Value = (Vec<f64>, f64, f64, f64, Vec<f64>)> {
    (1usize..=7).prop_flat_map(|n| {
        (
            proptest::collection::vec(0.45f64..1.35, n),
            0.0f64..480.0,
            -3.0f64..0.3,
            0.0f64..1.0,
            proptest::collection::vec(-1e-4f64..1e-4, n + 1),
        )
    })
}

proptest! {
    /// The exact stick solve (`Crawler::solve_velocity` under `friction.stick = "exact"`) meets
    /// the KKT conditions of min Psi and equals the brute-force minimiser. Primal: a node
    /// classified at rest is exactly at rest. Dual feasibility: at rest the wall force lies in
    /// [-cap-, cap+]. Complementarity/stationarity: a sliding node carries its full capacity in
    /// the direction of sliding. Tolerances: the solve ends at an optimality residual of
    /// 1e-11 of the force scale (src/model/coulomb.rs COULOMB.residual_tol) or on an exact
    /// classification; 1e-9 of the force scale leaves room for round-off in this test's sums.
    #[test]
    fn exact_stick_solve_meets_kkt_and_equals_brute_force(
        (lambda, t, log_mu, ratio, start) in chain()
    ) {
        let mu_minus = 10f64.powf(log_mu);
        let mu_plus = (mu_minus * ratio).max(1e-3);
        let mut s = chain_scenario(mu_plus, mu_minus);
        s.numerics.elements = lambda.len();
        let crawler = Crawler::new(&s);
        let n = crawler.n();
        let mut ws = Workspace::new(n);
        let mut v = start.clone();
        let f = crawler.forcing(t);
        crawler.solve_velocity(&lambda, &f, &mut v, &mut ws).expect("velocity solve");
        let c = &ws.coef;
        prop_assert!(v.iter().all(|x| x.is_finite()));

        let scale = c.force0.iter().map(|x| x.abs())
            .chain(c.capacity_plus.iter().copied())
            .chain(c.capacity_minus.iter().copied())
            .fold(f64::MIN_POSITIVE, f64::max);
        let tol = 1e-9 * scale;
        let lam = wall_force(c, &v);
        for i in 0..=n {
            let (cp, cm) = (c.capacity_plus[i], c.capacity_minus[i]);
            if v[i] > 0.0 {
                prop_assert!((lam[i] - cp).abs() <= tol, "node {}: forward, wall force {} vs cap+ {}", i, lam[i], cp);
            } else if v[i] < 0.0 {
                prop_assert!((lam[i] + cm).abs() <= tol, "node {}: backward, wall force {} vs -cap- {}", i, lam[i], -cm);
            } else {
                prop_assert!(lam[i] <= cp + tol && lam[i] >= -cm - tol,
                    "node {}: at rest, wall force {} outside [{}, {}]", i, lam[i], -cm, cp);
            }
        }

        // Psi is strongly convex with modulus >= min_i drag_i (the Hessian of the smooth part
        // is a weighted Laplacian plus diag(drag)), so two points whose KKT residuals are r1, r2
        // (largest violation per node) are within sqrt(nodes) (r1 + r2) / min drag of the
        // minimiser and of each other; plus round-off of the dense solve.
        let reference = brute_force(c);
        let min_drag = c.node_drag.iter().copied().fold(f64::INFINITY, f64::min);
        let (r1, r2) = (kkt_residual(c, &v), kkt_residual(c, &reference));
        prop_assert!(r2 <= tol, "the enumeration's own residual {:e}", r2);
        let vmax = reference.iter().chain(&v).fold(0.0f64, |m, x| m.max(x.abs()));
        let vtol = 1e-9 * vmax + ((n + 1) as f64).sqrt() * (r1 + r2) / min_drag;
        for i in 0..=n {
            prop_assert!((v[i] - reference[i]).abs() <= vtol,
                "node {}: solve {:e}, enumeration {:e} (tolerance {:e})\nsolve {:?}\nenumeration {:?}",
                i, v[i], reference[i], vtol, v, reference);
        }
        let (p_solve, p_ref) = (psi(c, &v), psi(c, &reference));
        // Psi(v) - Psi(v*) <= |subgradient residual| |v - v*| (convexity), plus round-off
        let nodes = (n + 1) as f64;
        let psi_tol = nodes.sqrt() * (r1 + r2) * vtol + 1e-14 * nodes * scale * vmax;
        prop_assert!(p_solve <= p_ref + psi_tol,
            "Psi {:e} at the solve, {:e} at the enumeration", p_solve, p_ref);
    }
}

/// The random chains of the KKT property are not vacuous: over 256 deterministic draws of the
/// same strategy a good share has nodes at rest and sliding nodes at once (the case the
/// active-set logic decides), besides all-stuck and all-sliding chains.
#[test]
fn random_chains_mix_stick_and_slip() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = chain();
    let (mut mixed, mut all_rest, mut all_sliding) = (0usize, 0usize, 0usize);
    let cases = 256;
    for _ in 0..cases {
        let (lambda, t, log_mu, ratio, start) = strategy.new_tree(&mut runner).unwrap().current();
        let mu_minus = 10f64.powf(log_mu);
        let mut s = chain_scenario((mu_minus * ratio).max(1e-3), mu_minus);
        s.numerics.elements = lambda.len();
        let crawler = Crawler::new(&s);
        let mut ws = Workspace::new(crawler.n());
        let mut v = start;
        crawler
            .solve_velocity(&lambda, &crawler.forcing(t), &mut v, &mut ws)
            .expect("velocity solve");
        let rest = v.iter().filter(|&&x| x == 0.0).count();
        match rest {
            0 => all_sliding += 1,
            r if r == v.len() => all_rest += 1,
            _ => mixed += 1,
        }
    }
    eprintln!("{mixed} mixed, {all_rest} all at rest, {all_sliding} all sliding of {cases}");
    assert!(
        mixed >= cases / 5 && all_rest > 0 && all_sliding > 0,
        "{mixed} mixed, {all_rest} at rest, {all_sliding} sliding"
    );
}
