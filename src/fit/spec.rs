//! The calibration file (`*.fit.toml`, docs/fit.md): a base scenario, the parameters to fit
//! and the observations.
//!
//! ```toml
//! name = "paper-calibration"
//! base = "paper-c0.67-sw0.5.toml"      # relative to this file; omit for the embedded default
//!
//! [set]                                # overrides of every run (optional)
//! numerics.elements = 100
//!
//! [fit]                                # solver settings (optional)
//! max_iterations = 30
//! fd_step = 1e-3                       # finite-difference step relative to the parameter scale
//! differences = "forward"              # or "central"
//!
//! [[parameter]]
//! key = "friction.mu_inf"              # any numeric scenario key
//! start = 0.8                          # values with units as in scenario files ("40 s")
//! min = 0.5
//! max = 1.2
//!
//! [[observation]]                      # a steady step, the fit over all cycles, or a speed
//! name = "c = 0.67, s/w = 0.5"
//! set = { "friction.s_over_w" = 0.5 }
//! quantity = "mean_step"               # "step" (cycles 2..), "mean_step" (all), "speed"
//! value = "0.32 cm"
//! sigma = "0.016 cm"
//!
//! [[observation]]                      # or a trajectory (docs/fit.md: the CSV columns)
//! trajectory = "track.csv"
//! ```

use super::trajectory::Trajectory;
use crate::format;
use crate::scenario::{Scenario, ScenarioSource};
// a calibration file's `[set]` tables and values read as a sweep file's are (one reader)
use crate::error::{Context, Result, bail, input};
use crate::sweep::spec::{flatten, override_text as value_text};
use crate::units::{Dim, parse_quantity};
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CalibrationFile {
    name: Option<String>,
    description: Option<String>,
    base: Option<String>,
    #[serde(default)]
    set: toml::Table,
    #[serde(default)]
    fit: FitFile,
    #[serde(default)]
    parameter: Vec<ParameterFile>,
    #[serde(default)]
    observation: Vec<ObservationFile>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct FitFile {
    max_iterations: Option<i64>,
    fd_step: Option<f64>,
    differences: Option<super::lm::Differences>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParameterFile {
    key: String,
    start: toml::Value,
    min: toml::Value,
    max: toml::Value,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObservationFile {
    name: Option<String>,
    #[serde(default)]
    set: toml::Table,
    quantity: Option<String>,
    value: Option<toml::Value>,
    sigma: Option<toml::Value>,
    trajectory: Option<String>,
}

/// The finite-difference step (`fit.fd_step`, relative to the parameter's scale) must be at least
/// this many times the loosest numerics.rtol of the observations' runs: a run's relative error is
/// about rtol, so a difference of two runs a step h apart carries an error of about rtol / h of
/// the derivative; at h = 100 rtol that is 1 %. Below it the Jacobian is integration noise (at
/// fd_step = 1e-300 it is zero and the fit "converges" at its start).
pub const FD_STEP_RTOL_FACTOR: f64 = 100.0;
/// The largest finite-difference step: beyond a tenth of the scale the difference is no longer
/// a derivative of a nonlinear model.
pub const MAX_FD_STEP: f64 = 0.1;
/// Accepted uncertainty of an observation (a scalar's `sigma`, a trajectory's sigma columns),
/// as multiples of its scale: the reference length L0 for a step or a position, L0 per period for
/// a speed. Above L0 an observation says nothing (every plausible model is within one sigma: at
/// 1e300 m the fit stops at its start as "converged"); below 1e-9 L0 (40 nm for the paper's gel,
/// far below what a video resolves or the simulation reproduces) the squared residuals overflow
/// (at 1e-300 m, chi^2 = inf).
pub const SIGMA_RANGE: (f64, f64) = (1e-9, 1.0);

/// A fitted parameter: a scenario key, its start and bounds in SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    pub key: String,
    pub start: f64,
    pub lower: f64,
    pub upper: f64,
    /// The SI unit of the value ("" for a pure number).
    pub unit: String,
}

/// What a scalar observation measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Observable {
    /// The steady step: least-squares slope of the centre over cycles 2..end \[m\].
    Step,
    /// The least-squares slope over all cycles, the paper's procedure \[m\].
    MeanStep,
    /// The steady step over the period \[m/s\].
    Speed,
}

impl Observable {
    pub fn parse(text: &str) -> Option<Observable> {
        Some(match text {
            "step" => Observable::Step,
            "mean_step" => Observable::MeanStep,
            "speed" => Observable::Speed,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        match self {
            Observable::Step => "step",
            Observable::MeanStep => "mean_step",
            Observable::Speed => "speed",
        }
    }
    pub fn dim(self) -> Dim {
        match self {
            Observable::Step | Observable::MeanStep => Dim::Length,
            Observable::Speed => Dim::Velocity,
        }
    }
    /// The value of this quantity of a run.
    pub fn of(self, run: &crate::simulate::RunResult) -> Option<f64> {
        match self {
            Observable::Step => run.mean_step_steady_m,
            Observable::MeanStep => run.mean_step_m,
            Observable::Speed => run.speed_m_per_s,
        }
    }
}

/// What an observation compares with the simulation.
#[derive(Debug, Clone, PartialEq)]
pub enum Measured {
    Scalar {
        quantity: Observable,
        value: f64,
        sigma: f64,
    },
    Trajectory(Trajectory),
}

/// One observation: a variation of the base scenario and what was measured in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    pub name: String,
    /// Its `--set` overrides (after the calibration's common ones).
    pub overrides: Vec<String>,
    pub measured: Measured,
}

impl Observation {
    /// The number of residuals it contributes.
    pub fn len(&self) -> usize {
        match &self.measured {
            Measured::Scalar { .. } => 1,
            Measured::Trajectory(t) => t.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A parsed calibration.
#[derive(Debug, Clone)]
pub struct Calibration {
    pub name: String,
    pub description: String,
    pub base: ScenarioSource,
    pub overrides: Vec<String>,
    pub parameters: Vec<Parameter>,
    pub observations: Vec<Observation>,
    pub lm: super::lm::LmOptions,
    /// The trajectory files read (paths as resolved against the calibration's directory), so
    /// that no output of `fit` may overwrite one.
    pub trajectory_files: Vec<std::path::PathBuf>,
}

/// The SI value of `text` for the scenario key `key` (number or "number unit"), with its SI
/// unit: the candidate dimensions of the unit are tried and the one for which the scenario
/// built with the SI number equals the scenario built with the text is taken, so a unit of
/// the wrong dimension, an unknown key or an invalid value fails with the scenario's message.
pub fn resolve_value(
    source: &ScenarioSource,
    overrides: &[String],
    key: &str,
    text: &str,
) -> Result<(f64, String)> {
    let mut with_text = overrides.to_vec();
    with_text.push(format!("{key}={text}"));
    let (reference, _) = source.scenario(&with_text)?;
    let bare: Option<f64> = text.trim().parse().ok();
    let mut candidates: Vec<(f64, &'static str)> = Vec::new();
    if let Some(x) = bare {
        candidates.push((x, ""));
    } else {
        for d in Dim::WITH_UNITS {
            if let Ok(x) = parse_quantity(text, d) {
                candidates.push((x, d.si_unit()));
            }
        }
    }
    if candidates.is_empty() {
        bail!("{key} = {text:?} is not a number, nor a number with a unit");
    }
    for (x, unit) in candidates {
        if !x.is_finite() {
            continue;
        }
        if same_scenario(source, overrides, key, x, &reference)? {
            return Ok((x, unit.to_string()));
        }
    }
    bail!(
        "{key} = {text:?}: the value could not be turned into a number in SI units that gives \
         the same scenario; is {key} a numeric key?"
    )
}

fn same_scenario(
    source: &ScenarioSource,
    overrides: &[String],
    key: &str,
    x: f64,
    reference: &Scenario,
) -> Result<bool> {
    let mut o = overrides.to_vec();
    o.push(format!("{key}={}", format::shortest(x)));
    Ok(match source.scenario(&o) {
        Ok((s, _)) => &s == reference,
        Err(_) => false,
    })
}

fn quantity_of(v: &toml::Value, dim: Dim, what: &str) -> Result<f64> {
    let text = value_text(v, what)?;
    let x = parse_quantity(&text, dim).map_err(|e| input!("{what} = {text:?}: {e}"))?;
    if !x.is_finite() {
        bail!("{what} = {text:?} is not finite");
    }
    Ok(x)
}

impl Calibration {
    /// Reads a calibration file; `extra` overrides follow its `[set]` (e.g. the friction law
    /// of a re-run, `friction.stick=exact`).
    pub fn from_file(path: &Path, extra: &[String]) -> Result<Calibration> {
        let text = crate::limits::read_input(path)
            .with_context(|| format!("cannot read calibration file {}", path.display()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let stem = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let stem = stem.strip_suffix(".toml").unwrap_or(&stem);
        let stem = stem.strip_suffix(".fit").unwrap_or(stem).to_string();
        Calibration::parse(&text, &path.display().to_string(), &stem, dir, extra)
            .with_context(|| format!("in calibration file {}", path.display()))
    }

    /// Parses calibration text; `dir` resolves `base` and trajectory paths.
    pub fn parse(
        text: &str,
        source: &str,
        name: &str,
        dir: &Path,
        extra: &[String],
    ) -> Result<Calibration> {
        let file: CalibrationFile = toml::from_str(text).with_context(|| source.to_string())?;
        let base = match file.base.as_deref() {
            None | Some("default") => ScenarioSource::embedded(),
            Some(b) => {
                let p = dir.join(b);
                ScenarioSource::file(&p).map_err(|e| input!("base = {b:?}: {e}"))?
            }
        };
        let mut overrides = Vec::new();
        flatten("", &file.set, &mut overrides)?;
        overrides.extend(extra.iter().cloned());
        base.scenario(&overrides)
            .map_err(|e| input!("the base scenario with [set]: {e}"))?;
        if file.parameter.is_empty() {
            bail!("no [[parameter]]: name at least one scenario key to fit");
        }
        let mut parameters: Vec<Parameter> = Vec::new();
        for (i, p) in file.parameter.iter().enumerate() {
            let key = p.key.trim().to_string();
            let what = format!("parameter {} ({key})", i + 1);
            if parameters.iter().any(|q| q.key == key) {
                bail!("{what}: the key is fitted twice");
            }
            let value = |v: &toml::Value, field: &str| -> Result<(f64, String)> {
                let t = value_text(v, &format!("{what}.{field}"))?;
                resolve_value(&base, &overrides, &key, &t)
                    .with_context(|| format!("{what}: {field} = {t:?}"))
            };
            let (start, unit) = value(&p.start, "start")?;
            let (lower, _) = value(&p.min, "min")?;
            let (upper, _) = value(&p.max, "max")?;
            if lower >= upper {
                bail!(
                    "{what}: min = {} must be below max = {} ({})",
                    format::shortest(lower),
                    format::shortest(upper),
                    si(&unit)
                );
            }
            if !(lower..=upper).contains(&start) {
                bail!(
                    "{what}: start = {} lies outside its bounds [{}, {}] ({})",
                    format::shortest(start),
                    format::shortest(lower),
                    format::shortest(upper),
                    si(&unit)
                );
            }
            parameters.push(Parameter {
                key,
                start,
                lower,
                upper,
                unit,
            });
        }
        if file.observation.is_empty() {
            bail!("no [[observation]]: give at least one measured step, speed or trajectory");
        }
        let mut observations = Vec::new();
        let mut trajectory_files = Vec::new();
        // the loosest solver tolerance of any observation: the floor of fit.fd_step
        let mut rtol_max: f64 = 0.0;
        for (i, o) in file.observation.iter().enumerate() {
            let name = o
                .name
                .clone()
                .unwrap_or_else(|| format!("observation {}", i + 1));
            let what = format!("observation {} ({name})", i + 1);
            let mut own = Vec::new();
            flatten("", &o.set, &mut own).with_context(|| what.clone())?;
            for ov in &own {
                let key = ov.split('=').next().unwrap_or_default().trim();
                if parameters.iter().any(|p| p.key == key) {
                    bail!("{what}: sets {key}, which is a fitted parameter");
                }
            }
            let mut all = overrides.clone();
            all.extend(own.iter().cloned());
            let scenario = base
                .scenario(&all)
                .map_err(|e| input!("{what}: invalid scenario: {e}"))?;
            // the scenario must be valid over the parameter box too: its corners' centre
            for p in &parameters {
                for x in [p.start, p.lower, p.upper] {
                    let mut a = all.clone();
                    a.push(format!("{}={}", p.key, format::shortest(x)));
                    base.scenario(&a).map_err(|e| {
                        input!(
                            "{what}: invalid scenario at {} = {}: {e}",
                            p.key,
                            format::shortest(x)
                        )
                    })?;
                }
            }
            rtol_max = rtol_max.max(scenario.0.numerics.rtol);
            // the scale an uncertainty is judged against: the gel's reference length L0
            let l0 = crate::physics::Physics::new(&scenario.0)
                .geom()
                .reference_length;
            let measured = match (&o.trajectory, &o.quantity, &o.value, &o.sigma) {
                (Some(t), None, None, None) => {
                    let path = dir.join(t);
                    trajectory_files.push(path.clone());
                    let traj = Trajectory::from_file(&path).with_context(|| what.clone())?;
                    traj.check_sigma(SIGMA_RANGE.0 * l0, SIGMA_RANGE.1 * l0)
                        .with_context(|| what.clone())?;
                    let end = scenario.0.duration();
                    if let Some(last) = traj.times_s.last()
                        && *last > end * (1.0 + 1e-12)
                    {
                        bail!(
                            "{what}: the trajectory {} ends at t = {} min, after the end of \
                             its scenario's schedule ({} min)",
                            path.display(),
                            format::shortest(last / 60.0),
                            format::shortest(end / 60.0)
                        );
                    }
                    Measured::Trajectory(traj)
                }
                (Some(_), _, _, _) => bail!(
                    "{what}: a trajectory observation takes no quantity, value or sigma \
                     (the uncertainties are columns of the file)"
                ),
                (None, q, Some(v), Some(s)) => {
                    let qt = q.as_deref().unwrap_or("step");
                    let quantity = Observable::parse(qt).ok_or_else(|| {
                        input!(
                            "{what}: quantity = {qt:?} is not known: expected \"step\", \
                             \"mean_step\" or \"speed\""
                        )
                    })?;
                    let value = quantity_of(v, quantity.dim(), &format!("{what}.value"))?;
                    let sigma = quantity_of(s, quantity.dim(), &format!("{what}.sigma"))?;
                    // L0 for a step, L0 per period for a speed (SIGMA_RANGE)
                    let (scale, unit, scale_name) = match quantity {
                        Observable::Speed => {
                            let v = l0 / scenario.0.schedule.period();
                            (
                                v,
                                "m/s",
                                format!("L0 per period = {} m/s", format::approx(v)),
                            )
                        }
                        Observable::Step | Observable::MeanStep => (
                            l0,
                            "m",
                            format!("the reference length L0 = {} m", format::approx(l0)),
                        ),
                    };
                    let (lo, hi) = (SIGMA_RANGE.0 * scale, SIGMA_RANGE.1 * scale);
                    if !(lo..=hi).contains(&sigma) {
                        bail!(
                            "{what}: sigma = {} {unit} is out of range: must be in [{} {unit}, \
                             {} {unit}] ({} to {} times {scale_name}; docs/fit.md)",
                            format::message(sigma),
                            format::message(lo),
                            format::message(hi),
                            format::message(SIGMA_RANGE.0),
                            format::message(SIGMA_RANGE.1),
                        );
                    }
                    Measured::Scalar {
                        quantity,
                        value,
                        sigma,
                    }
                }
                (None, _, _, _) => bail!(
                    "{what}: give `value` and `sigma` (with `quantity`), or a `trajectory` file"
                ),
            };
            observations.push(Observation {
                name,
                overrides: own,
                measured,
            });
        }
        let mut lm = super::lm::LmOptions::default();
        if let Some(m) = file.fit.max_iterations {
            let max = crate::limits::MAX_FIT_ITERATIONS;
            if !(1..=max).contains(&m) {
                bail!("fit.max_iterations = {m} is out of range: expected 1 to {max}");
            }
            lm.max_iterations = m as usize;
        }
        if let Some(h) = file.fit.fd_step {
            let lo = FD_STEP_RTOL_FACTOR * rtol_max;
            if !(h.is_finite() && lo <= h && h <= MAX_FD_STEP) {
                bail!(
                    "fit.fd_step = {} is out of range: must be in [{}, {MAX_FD_STEP}] (at least \
                     {FD_STEP_RTOL_FACTOR} times numerics.rtol = {} of the observations' runs, \
                     so that a difference of two runs is not their integration error; docs/fit.md)",
                    format::message(h),
                    // to 4 digits (100 x 1e-6 is 9.999999999999999e-5 in binary)
                    format::message(format!("{lo:.3e}").parse().unwrap_or(lo)),
                    format::message(rtol_max)
                );
            }
            lm.fd_step = h;
        }
        if let Some(d) = file.fit.differences {
            lm.differences = d;
        }
        Ok(Calibration {
            name: file.name.unwrap_or_else(|| name.to_string()),
            description: file.description.unwrap_or_default(),
            base,
            overrides,
            parameters,
            observations,
            lm,
            trajectory_files,
        })
    }

    /// The number of residuals.
    pub fn residual_count(&self) -> usize {
        self.observations.iter().map(Observation::len).sum()
    }

    /// The overrides of observation `i` (common, then its own); the parameters are set on the
    /// resolved scenario ([`Calibration::with_parameters`]).
    pub fn overrides_of(&self, i: usize) -> Vec<String> {
        let mut o = self.overrides.clone();
        o.extend(self.observations[i].overrides.iter().cloned());
        o
    }

    /// `s` with every parameter at `theta`, as typed values ([`Scenario::with`]): the same
    /// scenario, to the bit, as `--set KEY=x` overrides of their shortest texts after the
    /// others.
    pub fn with_parameters(&self, s: &Scenario, theta: &[f64]) -> Result<Scenario> {
        let values: Vec<(&str, crate::scenario::Value)> = self
            .parameters
            .iter()
            .zip(theta)
            .map(|(p, x)| (p.key.as_str(), (*x).into()))
            .collect();
        Ok(s.with(&values)?)
    }

    /// The base scenario (with `[set]`) at `theta`: the fitted scenario.
    pub fn scenario_at(&self, theta: &[f64]) -> Result<Scenario> {
        let s = self.base.scenario(&self.overrides)?.0;
        self.with_parameters(&s, theta)
    }
}

fn si(unit: &str) -> String {
    if unit.is_empty() {
        "a pure number".into()
    } else {
        format!("SI units, {unit}")
    }
}
