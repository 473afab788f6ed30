//! `gelcrawl fit` and `gelcrawl optimize` (docs/fit.md): synthetic recovery of three parameters
//! from simulated observations (without and with noise of known size), the Monte Carlo check of
//! the standard errors (ignored: `cargo test --release --test fit -- --ignored`), the optimum
//! confinement of the fig. 8b sweep, and the bad-input errors of the command line.
//!
//! Coarse numerics keep the recovery tests fast (20 elements, 3 cycles): the data are generated
//! by the same numerics, so the truth is an exact zero of the residuals, up to the solver's
//! tolerance: with the default rtol = 1e-6 the weakly determined tau_swell is recovered only
//! to 1.5e-4, so these tests integrate with rtol = 1e-9 (runs of a few milliseconds).

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;
mod common;
use common::zip_eq;

use gelcrawl::fit::{self, Calibration, FitOptions, Measured};
use std::path::Path;
use std::process::Command;

const TRUTH: [f64; 3] = [0.89, 1.0, 40.0];
const KEYS: [&str; 3] = ["friction.mu_inf", "friction.mu_bar", "kinetics.tau_swell"];
/// Uncertainty of the synthetic steps \[m\] (0.01 cm, 3 % of the default step).
const SIGMA_STEP: f64 = 1e-4;
/// Uncertainty of the synthetic trajectory points \[m\].
const SIGMA_TRAJ: f64 = 2e-4;
/// The noise of the Monte Carlo, in units of SIGMA_STEP and SIGMA_TRAJ.
const MC_NOISE: f64 = 0.1;
/// Data sets of the Monte Carlo (GELCRAWL_MC_SETS overrides) and the seed of their noise
/// (GELCRAWL_MC_SEED overrides).
const MC_SETS: usize = 100;
const MC_SEED: u64 = 2017;
const CONFINEMENTS: [f64; 4] = [0.15, 0.25, 0.43, 0.67];

fn no_stop() -> bool {
    false
}

/// The calibration text: three parameters started 20-25 % away from the truth (mu_inf above it:
/// below 0.73 the ratchet law gives mu+ <= 0 at s/w = 0.5), four steps at s/w = 0.5 and a trajectory of the centre every minute at c = 0.67.
fn calibration_text(steps: &[f64], f: f64) -> String {
    let mut t = String::from(
        "name = \"synthetic\"\n[set]\nnumerics.elements = 20\nschedule.cycles = 3\n\
         numerics.rtol = 1e-9\nnumerics.atol = 1e-12\n\
         [fit]\nmax_iterations = 40\n\
         [[parameter]]\nkey = \"friction.mu_inf\"\nstart = 1.07\nmin = 0.76\nmax = 1.3\n\
         [[parameter]]\nkey = \"friction.mu_bar\"\nstart = 1.25\nmin = 0.5\nmax = 2.0\n\
         [[parameter]]\nkey = \"kinetics.tau_swell\"\nstart = \"50 s\"\nmin = \"20 s\"\nmax = \"80 s\"\n",
    );
    for (c, v) in zip_eq(&CONFINEMENTS, steps) {
        t += &format!(
            "[[observation]]\nname = \"c = {c}\"\nset = {{ \"geometry.confinement\" = {c} }}\n\
             quantity = \"step\"\nvalue = {v:e}\nsigma = {:e}\n",
            f * SIGMA_STEP
        );
    }
    t += "[[observation]]\nname = \"track\"\ntrajectory = \"track.csv\"\n";
    t
}

fn trajectory_csv(values_m: &[f64], f: f64) -> String {
    let mut t = String::from("t_min,centre_cm,sigma_centre_cm\n");
    for (i, v) in values_m.iter().enumerate() {
        t += &format!("{},{:e},{:e}\n", i + 1, v * 100.0, f * SIGMA_TRAJ * 100.0);
    }
    t
}

/// A deterministic standard normal sequence (splitmix64 and Box-Muller).
struct Normal(u64);
impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// The simulated observations at the truth: four steps and 24 trajectory points.
fn truth_data(dir: &Path) -> (Vec<f64>, Vec<f64>) {
    std::fs::write(dir.join("track.csv"), trajectory_csv(&[0.0; 24], 1.0)).unwrap();
    let cal = Calibration::parse(&calibration_text(&[0.0; 4], 1.0), "t", "t", dir, &[]).unwrap();
    let p = fit::Problem::new(&cal, &no_stop);
    let steps = (0..4)
        .map(|i| p.observation_residuals(i, &TRUTH).unwrap()[0] * SIGMA_STEP)
        .collect();
    let traj = p
        .observation_residuals(4, &TRUTH)
        .unwrap()
        .iter()
        .map(|r| r * SIGMA_TRAJ)
        .collect();
    (steps, traj)
}

/// The fit of `steps` and `traj` with the uncertainties SIGMA_STEP and SIGMA_TRAJ times `f`.
fn fit_with(dir: &Path, steps: &[f64], traj: &[f64], f: f64) -> fit::FitResult {
    std::fs::write(dir.join("track.csv"), trajectory_csv(traj, f)).unwrap();
    let cal = Calibration::parse(&calibration_text(steps, f), "t", "t", dir, &[]).unwrap();
    assert!(matches!(
        cal.observations[4].measured,
        Measured::Trajectory(_)
    ));
    fit::fit(&FitOptions {
        calibration: &cal,
        stop: &no_stop,
    })
    .unwrap()
}

/// The data with normal noise of SIGMA_STEP and SIGMA_TRAJ times `f`.
fn noisy(steps: &[f64], traj: &[f64], rng: &mut Normal, f: f64) -> (Vec<f64>, Vec<f64>) {
    (
        steps
            .iter()
            .map(|s| s + f * SIGMA_STEP * rng.next())
            .collect(),
        traj.iter()
            .map(|s| s + f * SIGMA_TRAJ * rng.next())
            .collect(),
    )
}

#[test]
fn recovers_three_parameters_without_and_with_noise() {
    let dir = tempfile::tempdir().unwrap();
    let (steps, traj) = truth_data(dir.path());
    for s in &steps {
        assert!(s.is_finite() && *s > 1e-4, "a synthetic step {s}");
    }
    // noise-free: the truth is an exact zero of the residuals; the fit must find it to 1e-5
    let r = fit_with(dir.path(), &steps, &traj, 1.0);
    assert!(r.converged, "{:?}", r.stop);
    for (p, t) in zip_eq(&r.parameters, TRUTH) {
        let rel = (p.estimate - t).abs() / t;
        assert!(
            rel < 1e-5,
            "{}: {} vs {t} (relative {rel:e})",
            p.key,
            p.estimate
        );
        assert_eq!(
            p.key,
            KEYS[r.parameters.iter().position(|q| q.key == p.key).unwrap()]
        );
    }
    assert!(r.chi_square < 1e-6, "chi-square {}", r.chi_square);
    // noise of known size: each estimate within two of its standard errors of the truth
    let mut rng = Normal(15);
    let (s2, t2) = noisy(&steps, &traj, &mut rng, 1.0);
    let r = fit_with(dir.path(), &s2, &t2, 1.0);
    assert!(r.converged, "{:?}", r.stop);
    for (p, t) in zip_eq(&r.parameters, TRUTH) {
        let se = p.standard_error.expect("identifiable");
        assert!(se.is_finite() && se > 0.0);
        assert!(
            (p.estimate - t).abs() < 2.0 * se,
            "{}: {} vs {t}, SE {se}",
            p.key,
            p.estimate
        );
    }
    assert_eq!(r.degrees_of_freedom, 4 + 24 - 3);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

/// The fitted standard errors against the scatter of the estimates over MC_SETS noisy data sets
/// (the linearised covariance is what the scatter estimates; the test allows a factor 1.5).
///
/// Besides the fits, the test evaluates the linearised estimator at the truth,
/// θ_lin = θ* + (J₀ᵀJ₀)⁻¹ J₀ᵀ z with J₀ the central-difference Jacobian at the truth and z the
/// normalised noise of each data set: its scatter over the same data sets is what the fits'
/// scatter must be if the fits reach their minima and the problem is linear over a few standard
/// errors, and its covariance is (J₀ᵀJ₀)⁻¹ exactly, so what remains of the ratio is the
/// sampling error of the noise draws. The ratio's sampling distribution for MC_SETS sets is
/// drawn through the same linear estimator (2000 batches). Measured (docs/fit.md, "The Monte
/// Carlo of the standard errors"): 30 sets of seed 2017 gave 1.55, 1.20, 1.26, beyond that
/// distribution's 5-95 % range 0.83-1.30 while the fits equal the linearised estimator to
/// 0.5 % in scatter; 100 sets give 1.16, 1.20, 1.11 (5-95 %: 0.90-1.13); the largest remaining
/// Gauss-Newton step is 3.8e-3 SE; mean chi-square 25.2 for 25 degrees of freedom. 30 sets
/// of seed 15 (GELCRAWL_MC_SETS=30 GELCRAWL_MC_SEED=15): 0.95, 0.83, 0.98.
#[test]
#[ignore = "Monte Carlo of 100 fits, 10-30 min; cargo test --release --test fit -- --ignored --nocapture"]
fn standard_errors_match_the_monte_carlo_scatter() {
    use nalgebra::DVector;
    let sets: usize = std::env::var("GELCRAWL_MC_SETS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(MC_SETS);
    let seed: u64 = std::env::var("GELCRAWL_MC_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(MC_SEED);
    let dir = tempfile::tempdir().unwrap();
    let (steps, traj) = truth_data(dir.path());
    // the Jacobian at the truth (its residuals do not enter a Jacobian)
    std::fs::write(
        dir.path().join("track.csv"),
        trajectory_csv(&traj, MC_NOISE),
    )
    .unwrap();
    let cal0 = Calibration::parse(
        &calibration_text(&steps, MC_NOISE),
        "t",
        "t",
        dir.path(),
        &[],
    )
    .unwrap();
    let j0 = fit::check_gradient(&cal0, &TRUTH, &no_stop)
        .unwrap()
        .central;
    let cov0 = fit::lm::uncertainty(&j0).covariance.unwrap();
    let gain = &cov0 * j0.transpose(); // θ_lin − θ* = gain z
    let mut rng = Normal(seed);
    let mut est: Vec<Vec<f64>> = vec![Vec::new(); 3];
    let mut lin: Vec<Vec<f64>> = vec![Vec::new(); 3];
    let mut se: Vec<Vec<f64>> = vec![Vec::new(); 3];
    let mut worst_step: f64 = 0.0;
    let mut chi2 = Vec::new();
    for k in 0..sets {
        let state = rng.0;
        let (s, t) = noisy(&steps, &traj, &mut rng, MC_NOISE);
        // the same normal numbers again: the normalised noise z of this data set
        let mut again = Normal(state);
        let z: Vec<f64> = (0..steps.len() + traj.len())
            .map(|_| again.next())
            .collect();
        assert_eq!(again.0, rng.0);
        let r = fit_with(dir.path(), &s, &t, MC_NOISE);
        assert!(r.converged, "set {k}: {:?}", r.stop);
        assert!(
            r.parameters.iter().all(|p| !p.at_bound),
            "set {k} at a bound"
        );
        // the Gauss-Newton step that remains at the estimate, in standard errors
        let cal =
            Calibration::parse(&calibration_text(&s, MC_NOISE), "t", "t", dir.path(), &[]).unwrap();
        let theta: Vec<f64> = r.parameters.iter().map(|p| p.estimate).collect();
        let jc = fit::check_gradient(&cal, &theta, &no_stop).unwrap().central;
        let res: Vec<f64> = r
            .observations
            .iter()
            .flat_map(|o| o.normalised_residual.iter().copied())
            .collect();
        let cv = fit::lm::uncertainty(&jc).covariance.unwrap();
        let gn = -(&cv * jc.transpose() * DVector::from_vec(res));
        let zl = &gain * DVector::from_vec(z);
        for j in 0..3 {
            let e = r.parameters[j].standard_error.unwrap();
            worst_step = worst_step.max(gn[j].abs() / e);
            est[j].push(r.parameters[j].estimate);
            lin[j].push(TRUTH[j] + zl[j]);
            se[j].push(e);
        }
        chi2.push(r.chi_square);
        eprintln!(
            "set {k}: {} iterations, {:?}, chi2 {:.2}, remaining step {:.2e} {:.2e} {:.2e} SE, \
             estimate - linear {:+.3} {:+.3} {:+.3} SE",
            r.iterations,
            r.stop,
            r.chi_square,
            gn[0] / se[0][k],
            gn[1] / se[1][k],
            gn[2] / se[2][k],
            (est[0][k] - lin[0][k]) / se[0][k],
            (est[1][k] - lin[1][k]) / se[1][k],
            (est[2][k] - lin[2][k]) / se[2][k],
        );
    }
    let sd = |x: &[f64]| {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        (
            (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt(),
            m,
        )
    };
    let n = sets as f64;
    let mean_chi2 = chi2.iter().sum::<f64>() / n;
    eprintln!(
        "{sets} sets, seed {seed}: mean chi-square {mean_chi2:.2} (expected {}), largest \
         remaining Gauss-Newton step {worst_step:.1e} SE",
        4 + 24 - 3
    );
    // the sampling distribution of the ratio for `sets` samples, from the linear model
    // (2000 repetitions of `sets` normal vectors through the gain)
    let reps = 2000;
    let mut lin_ratio: Vec<Vec<f64>> = vec![Vec::new(); 3];
    let mut g = Normal(seed ^ 0x5eed);
    for _ in 0..reps {
        let mut xs: Vec<Vec<f64>> = vec![Vec::new(); 3];
        for _ in 0..sets {
            let z = DVector::from_vec((0..28).map(|_| g.next()).collect::<Vec<f64>>());
            let d = &gain * z;
            for j in 0..3 {
                xs[j].push(d[j]);
            }
        }
        for j in 0..3 {
            lin_ratio[j].push(cov0[(j, j)].sqrt() / sd(&xs[j]).0);
        }
    }
    // which residuals carry each estimate: the share of its variance from each residual
    for j in 0..3 {
        let row: Vec<f64> = (0..gain.ncols()).map(|i| gain[(j, i)].powi(2)).collect();
        let total: f64 = row.iter().sum();
        let mut order: Vec<usize> = (0..row.len()).collect();
        order.sort_by(|a, b| row[*b].total_cmp(&row[*a]));
        let top: Vec<String> = order[..4]
            .iter()
            .map(|&i| format!("residual {i} {:.0} %", 100.0 * row[i] / total))
            .collect();
        eprintln!("{}: variance from {}", KEYS[j], top.join(", "));
    }
    let mut ratios = Vec::new();
    let mut lin_ratios = Vec::new();
    for j in 0..3 {
        let (sd_fit, mean) = sd(&est[j]);
        let (sd_lin, _) = sd(&lin[j]);
        let mse = se[j].iter().sum::<f64>() / n;
        let ratio = mse / sd_fit;
        let mut lr = lin_ratio[j].clone();
        lr.sort_by(f64::total_cmp);
        let q = |f: f64| lr[((reps - 1) as f64 * f) as usize];
        eprintln!(
            "{}: scatter {sd_fit:.4e} (linearised estimator on the same data {sd_lin:.4e}), mean \
             fitted SE {mse:.4e} (at the truth {:.4e}), ratio {ratio:.3} (linearised {:.3}); \
             ratio's sampling distribution for {sets} sets: median {:.3}, 5-95 % {:.3}-{:.3}; \
             mean estimate {mean:.6}",
            KEYS[j],
            cov0[(j, j)].sqrt(),
            mse / sd_lin,
            q(0.5),
            q(0.05),
            q(0.95),
        );
        ratios.push(ratio);
        lin_ratios.push((sd_fit, sd_lin));
    }
    // the fits reach their minima (the remaining step is a small fraction of an SE) and agree
    // with the linearised estimator on the same data: the scatter is the linear theory's
    assert!(worst_step < 0.05, "a fit stopped {worst_step} SE short");
    for (j, (a, b)) in lin_ratios.iter().enumerate() {
        assert!(
            (a / b - 1.0).abs() < 0.05,
            "{}: fits {a} vs linearised {b}",
            KEYS[j]
        );
    }
    for (j, ratio) in ratios.iter().enumerate() {
        assert!(
            (1.0 / 1.5..=1.5).contains(ratio),
            "{}: ratio {ratio}",
            KEYS[j]
        );
    }
}

/// `optimize` over the confinement at s/w = 0.5 with the sweep's numerics finds the optimum of
/// the fig. 8b sweep (scenarios/paper-fig8b.sweep.toml: grid optimum 0.45, refined 0.456)
/// within the sweep's resolution (0.05), in fewer runs than the sweep's 20-point slice, with
/// each of the three steady states. Their optimal steps agree within 1 % (the least-squares
/// step over cycles 2..8 carries the cycle-2 transient, 0.4 % below the settled step at the
/// default), and the settled and periodic optima are the settled run's and the orbit's steps.
#[test]
fn optimum_confinement_matches_the_fig8b_sweep() {
    use gelcrawl::optimize::{Goal, OptimizeOptions, Steady, Variable, optimize};
    let mut values = Vec::new();
    for steady in [Steady::Lsq, Steady::Settled, Steady::Periodic] {
        let r = optimize(&OptimizeOptions {
            base: gelcrawl::scenario::ScenarioSource::embedded(),
            overrides: vec!["friction.s_over_w=0.5".into()],
            variables: vec![Variable {
                key: "geometry.confinement".into(),
                lower: 0.05,
                upper: 1.0,
                unit: String::new(),
            }],
            goal: Goal::Step,
            steady,
            grid: 5,
            xtol: 0.005,
            max_local: 40,
            stop: &no_stop,
        })
        .unwrap();
        let c = r.optimum[0];
        assert!((c - 0.456).abs() < 0.05, "{steady:?}: c* = {c}");
        assert!(
            r.calls_to_optimum < 20,
            "{steady:?}: {} runs",
            r.calls_to_optimum
        );
        assert!(
            r.value.is_finite() && r.value > 0.004,
            "{steady:?}: step {}",
            r.value
        );
        assert!(r.note.is_none(), "{steady:?}: {:?}", r.note);
        // the optimum is a maximum: every fall-off point is lower
        for f in &r.fall_off {
            let v = f.value.expect("the fall-off runs succeed");
            assert!(
                v <= r.value,
                "{steady:?}: {} at {}: {v} > {}",
                f.key,
                f.x,
                r.value
            );
        }
        match steady {
            Steady::Lsq => assert_eq!(Some(r.value), r.run.mean_step_steady_m),
            Steady::Settled => assert_eq!(Some(r.value), r.run.settled_step_m),
            Steady::Periodic => {
                let (s, _) = gelcrawl::scenario::ScenarioSource::embedded()
                    .scenario(&[
                        "friction.s_over_w=0.5".into(),
                        format!("geometry.confinement={}", gelcrawl::format::shortest(c)),
                    ])
                    .unwrap();
                let p = gelcrawl::periodic::solve(
                    &s,
                    &gelcrawl::periodic::PeriodicOptions::default(),
                    &no_stop,
                )
                .unwrap();
                assert!(p.converged, "{}", p.reading_detail);
                assert_eq!(p.step_m, r.value);
            }
        }
        values.push(r.value);
    }
    for v in &values {
        assert!(
            (v / values[1] - 1.0).abs() < 0.01,
            "optimal steps {values:?}"
        );
    }
}

fn gelcrawl(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gelcrawl"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn bad_input_is_one_clear_error_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let good_param =
        "[[parameter]]\nkey = \"friction.mu_inf\"\nstart = 0.9\nmin = 0.8\nmax = 1.2\n";
    let good_obs = "[[observation]]\nname = \"ref\"\nvalue = \"0.32 cm\"\nsigma = \"0.02 cm\"\n";
    let traj_obs = "[[observation]]\nname = \"video\"\ntrajectory = \"t.csv\"\n";
    let cases: Vec<(&str, String, Option<&str>, &str)> = vec![
        (
            "unknown key",
            format!(
                "[[parameter]]\nkey = \"friction.mu_infinity\"\nstart = 0.9\nmin = 0.8\nmax = 1.2\n{good_obs}"
            ),
            None,
            "mu_infinity",
        ),
        (
            "start outside its bounds",
            format!(
                "[[parameter]]\nkey = \"friction.mu_inf\"\nstart = 1.5\nmin = 0.8\nmax = 1.2\n{good_obs}"
            ),
            None,
            "start = 1.5 lies outside its bounds [0.8, 1.2]",
        ),
        (
            "invalid observation scenario",
            format!(
                "{good_param}[[observation]]\nname = \"bad c\"\nset = {{ \"geometry.confinement\" = -1 }}\nvalue = 0.003\nsigma = 0.0002\n"
            ),
            None,
            "observation 1 (bad c): invalid scenario",
        ),
        (
            "unsorted trajectory",
            format!("{good_param}{traj_obs}"),
            Some("t_min,centre_cm,sigma_centre_cm\n1,0.1,0.01\n3,0.2,0.01\n2,0.3,0.01\n"),
            "line 4: t_min = 2 does not come after the previous time 3",
        ),
        (
            "missing trajectory time",
            format!("{good_param}{traj_obs}"),
            Some("t_min,centre_cm,sigma_centre_cm\n1,0.1,0.01\n,0.2,0.01\n"),
            "line 3: t_min is missing",
        ),
        (
            "unit of the wrong dimension",
            format!(
                "[[parameter]]\nkey = \"kinetics.tau_swell\"\nstart = \"40 cm\"\nmin = \"20 s\"\nmax = \"80 s\"\n{good_obs}"
            ),
            None,
            "kinetics.tau_swell",
        ),
    ];
    for (what, text, csv, needle) in cases {
        let path = dir.path().join("c.fit.toml");
        std::fs::write(&path, &text).unwrap();
        if let Some(csv) = csv {
            std::fs::write(dir.path().join("t.csv"), csv).unwrap();
        }
        let o = gelcrawl(&["fit", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert!(err.contains(needle), "{what}: {needle:?} not in {err}");
        assert_eq!(err.trim().lines().count(), 1, "{what}: one line: {err}");
        assert!(o.stdout.is_empty(), "{what}");
    }
    // optimize: a bound that is not a valid value of the key
    let o = gelcrawl(&["optimize", "--vary", "geometry.confinement=-1:1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("geometry.confinement"), "{err}");
}

/// A fit's warnings are printed once: in table mode as the table's WARNING lines (not again on
/// stderr), with --json in the document and once on stderr.
#[test]
fn fit_warnings_print_once() {
    let dir = tempfile::tempdir().unwrap();
    // two parameters and one residual: the "cannot determine them all" warning is certain
    let text = "name = \"two for one\"\n[set]\nnumerics.elements = 20\nschedule.cycles = 3\n\
                [fit]\nmax_iterations = 3\n\
                [[parameter]]\nkey = \"friction.mu_inf\"\nstart = 0.9\nmin = 0.8\nmax = 1.2\n\
                [[parameter]]\nkey = \"friction.mu_bar\"\nstart = 1.0\nmin = 0.5\nmax = 2.0\n\
                [[observation]]\nname = \"ref\"\nquantity = \"mean_step\"\nvalue = \"0.32 cm\"\n\
                sigma = \"0.02 cm\"\n";
    let path = dir.path().join("w.fit.toml");
    std::fs::write(&path, text).unwrap();
    let needle = "1 residual(s) for 2 parameters";
    let o = gelcrawl(&["fit", path.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(out.matches(needle).count(), 1, "table: {out}");
    assert_eq!(
        err.matches(needle).count(),
        0,
        "stderr of the table mode: {err}"
    );
    let o = gelcrawl(&["fit", path.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let w = doc["warnings"].as_array().unwrap();
    assert_eq!(
        w.iter()
            .filter(|x| x.as_str().unwrap().contains(needle))
            .count(),
        1
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches(needle).count(), 1, "stderr with --json: {err}");
}

/// `optimize` whose every grid run fails (a budget of 20 steps per cycle ends each in cycle 1) is
/// a solver failure: exit status 1, one message naming the first failed design and its cause.
#[test]
fn optimize_with_every_run_failing_exits_1() {
    let o = gelcrawl(&[
        "optimize",
        "--set",
        "numerics.max_steps=20",
        "--vary",
        "geometry.confinement=0.2:0.8",
        "--grid",
        "3",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("every grid point failed; the first: geometry.confinement = 0.2"),
        "{err}"
    );
    assert!(err.contains("max_steps"), "{err}");
    assert!(o.stdout.is_empty());
}
