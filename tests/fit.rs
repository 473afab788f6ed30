//! `gelcrawl fit` and `gelcrawl optimize` (docs/fit.md): synthetic recovery of three parameters
//! from simulated observations (without and with noise of known size), the Monte Carlo check of
//! the standard errors (ignored: `cargo test --release --test fit -- --ignored`), the optimum
//! confinement of the fig. 8b sweep, and the bad-input errors of the command line.
//!
//! Coarse numerics keep the recovery tests fast (20 elements, 3 cycles): the data are generated
//! by the same numerics, so the truth is an exact zero of the residuals, up to the solver's
//! tolerance: with the default rtol = 1e-6 the weakly determined tau_swell is recovered only
//! to 1.5e-4, so these tests integrate with rtol = 1e-9 (runs of a few milliseconds).

use gelcrawl::fit::{self, Calibration, FitOptions, Measured};
use std::path::Path;
use std::process::Command;

const TRUTH: [f64; 3] = [0.89, 1.0, 40.0];
const KEYS: [&str; 3] = ["friction.mu_inf", "friction.mu_bar", "kinetics.tau_swell"];
/// Uncertainty of the synthetic steps \[m\] (0.01 cm, 3 % of the default step).
const SIGMA_STEP: f64 = 1e-4;
/// Uncertainty of the synthetic trajectory points \[m\].
const SIGMA_TRAJ: f64 = 2e-4;
/// The noise of the Monte Carlo, in units of SIGMA_STEP and SIGMA_TRAJ. OPEN: this test fails.
/// Measured (30 data sets, seed 2017), mean fitted SE / scatter of the estimates: at the full
/// noise 1.64 (mu_inf), 1.21 (mu_bar), 1.59 (tau_swell); at a tenth of it 1.55, 1.20, 1.26;
/// at a tenth with fd_step = 1e-5 1.54, 1.21, 1.26. Central-difference Jacobians give the same
/// standard errors to 1 %, and the ratio does not change with the noise level, so neither the
/// finite differences nor the nonlinearity explain it; not resolved (docs/fit.md).
const MC_NOISE: f64 = 0.1;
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
    for (c, v) in CONFINEMENTS.iter().zip(steps) {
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
    for (p, t) in r.parameters.iter().zip(TRUTH) {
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
    for (p, t) in r.parameters.iter().zip(TRUTH) {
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

/// The fitted standard errors against the scatter of the estimates over 30 noisy data sets
/// (the linearised covariance is what the scatter estimates; the test allows a factor 1.5, the
/// sampling error of a standard deviation from 30 samples being about 13 %).
#[test]
#[ignore = "Monte Carlo of 30 fits, 3-15 min; OPEN: fails (ratio 1.55, see MC_NOISE); cargo test --release --test fit -- --ignored"]
fn standard_errors_match_the_monte_carlo_scatter() {
    let dir = tempfile::tempdir().unwrap();
    let (steps, traj) = truth_data(dir.path());
    let mut rng = Normal(2017);
    let mut est: Vec<Vec<f64>> = vec![Vec::new(); 3];
    let mut se: Vec<Vec<f64>> = vec![Vec::new(); 3];
    let mut se_central: Vec<Vec<f64>> = vec![Vec::new(); 3];
    for _ in 0..30 {
        let (s, t) = noisy(&steps, &traj, &mut rng, MC_NOISE);
        let r = fit_with(dir.path(), &s, &t, MC_NOISE);
        assert!(r.converged, "{:?}", r.stop);
        // the standard errors again from central differences at the estimate
        let cal =
            Calibration::parse(&calibration_text(&s, MC_NOISE), "t", "t", dir.path(), &[]).unwrap();
        let theta: Vec<f64> = r.parameters.iter().map(|p| p.estimate).collect();
        let g = fit::check_gradient(&cal, &theta, &no_stop).unwrap();
        let cov = fit::lm::uncertainty(&g.central).covariance.unwrap();
        for j in 0..3 {
            est[j].push(r.parameters[j].estimate);
            se[j].push(r.parameters[j].standard_error.unwrap());
            se_central[j].push(cov[(j, j)].sqrt());
        }
    }
    let mut ratios = Vec::new();
    for j in 0..3 {
        let n = est[j].len() as f64;
        let mean = est[j].iter().sum::<f64>() / n;
        let sd = (est[j].iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let mse = se[j].iter().sum::<f64>() / n;
        let msc = se_central[j].iter().sum::<f64>() / n;
        let ratio = mse / sd;
        eprintln!(
            "{}: scatter {sd:.4e}, mean fitted SE {mse:.4e} (central differences {msc:.4e}), \
             ratio {ratio:.3}, mean estimate {mean:.6}",
            KEYS[j]
        );
        ratios.push(ratio);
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
/// within the sweep's resolution (0.05), in fewer runs than the sweep's 20-point slice.
#[test]
fn optimum_confinement_matches_the_fig8b_sweep() {
    use gelcrawl::optimize::{Goal, OptimizeOptions, Variable, optimize};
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
        grid: 5,
        xtol: 0.005,
        max_local: 40,
        stop: &no_stop,
    })
    .unwrap();
    let c = r.optimum[0];
    assert!((c - 0.456).abs() < 0.05, "c* = {c}");
    assert!(r.calls_to_optimum < 20, "{} runs", r.calls_to_optimum);
    assert!(r.value.is_finite() && r.value > 0.004, "step {}", r.value);
    // the optimum is a maximum: every fall-off point is lower
    for f in &r.fall_off {
        let v = f.value.expect("the fall-off runs succeed");
        assert!(v <= r.value, "{} at {}: {v} > {}", f.key, f.x, r.value);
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
