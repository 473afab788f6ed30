//! Trajectory observations: a CSV of times and displacements (of the centre, optionally of the
//! front and back) with their uncertainties, and the simulated trajectory at the same times.
//!
//! Columns (header required, any order, units in the names as in the reports):
//! `t_min, centre_cm, sigma_centre_cm` and optionally `front_cm, sigma_front_cm, back_cm,
//! sigma_back_cm`. Positions are displacements from the start of the run (t = 0, the reference
//! state of docs/model.md §1): a video's positions minus the first frame's. Times strictly
//! increase; every cell is present and finite; uncertainties are positive.

use crate::error::{Context, Result, bail, input};
use crate::scenario::Scenario;
use crate::simulate::{self, RunResult, SimError, StepEvent};
use crate::trajectory::Sampled;
use std::path::Path;

/// Which point of the particle a series follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Point {
    Centre,
    Front,
    Back,
}

impl Point {
    pub fn name(self) -> &'static str {
        match self {
            Point::Centre => "centre",
            Point::Front => "front",
            Point::Back => "back",
        }
    }
}

/// One measured series: displacements \[m\] and uncertainties \[m\] at the trajectory's times.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub point: Point,
    pub values_m: Vec<f64>,
    pub sigma_m: Vec<f64>,
}

/// A measured trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub file: String,
    pub times_s: Vec<f64>,
    pub series: Vec<Series>,
}

impl Trajectory {
    /// Every uncertainty in `[lo, hi]` \[m\] (the range of `fit::spec::SIGMA_RANGE` for this
    /// observation), or an error naming the file, line, column and value.
    pub fn check_sigma(&self, lo: f64, hi: f64) -> Result<()> {
        for s in &self.series {
            for (j, &x) in s.sigma_m.iter().enumerate() {
                if !(lo..=hi).contains(&x) {
                    bail!(
                        "trajectory {}: line {}: sigma_{}_cm = {} is out of range: must be in \
                         [{}, {}] cm ({} to {} times the reference length L0; docs/fit.md)",
                        self.file,
                        j + 2,
                        s.point.name(),
                        crate::format::message(x * 100.0),
                        crate::format::message(lo * 100.0),
                        crate::format::message(hi * 100.0),
                        crate::format::message(super::spec::SIGMA_RANGE.0),
                        crate::format::message(super::spec::SIGMA_RANGE.1)
                    );
                }
            }
        }
        Ok(())
    }

    /// The number of residuals: one per time and series.
    pub fn len(&self) -> usize {
        self.times_s.len() * self.series.len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn from_file(path: &Path) -> Result<Trajectory> {
        let text = crate::limits::read_input(path)
            .with_context(|| format!("cannot read the trajectory file {}", path.display()))?;
        Trajectory::parse(&text, &path.display().to_string())
    }

    pub fn parse(text: &str, file: &str) -> Result<Trajectory> {
        let mut rd = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header: Vec<String> = rd
            .headers()
            .with_context(|| format!("trajectory {file}: cannot read the header"))?
            .iter()
            .map(str::to_string)
            .collect();
        for h in &header {
            if ![
                "t_min",
                "centre_cm",
                "sigma_centre_cm",
                "front_cm",
                "sigma_front_cm",
                "back_cm",
                "sigma_back_cm",
            ]
            .contains(&h.as_str())
            {
                bail!(
                    "trajectory {file}: unknown column {h:?}; expected t_min, centre_cm, \
                     sigma_centre_cm and optionally front_cm, sigma_front_cm, back_cm, \
                     sigma_back_cm"
                );
            }
        }
        // a repeated column would be read from its first copy and the other ignored
        for (j, h) in header.iter().enumerate() {
            if let Some(k) = header[..j].iter().position(|g| g == h) {
                bail!(
                    "trajectory {file}: line 1: column {h:?} appears twice (columns {} and {}); \
                     give each column once",
                    k + 1,
                    j + 1
                );
            }
        }
        let col = |name: &str| header.iter().position(|h| h == name);
        let t_col = col("t_min").ok_or_else(|| input!("trajectory {file}: no t_min column"))?;
        let mut pairs = Vec::new();
        for point in [Point::Centre, Point::Front, Point::Back] {
            let v = col(&format!("{}_cm", point.name()));
            let s = col(&format!("sigma_{}_cm", point.name()));
            match (v, s) {
                (Some(v), Some(s)) => pairs.push((point, v, s)),
                (None, None) if point != Point::Centre => {}
                (None, None) => bail!("trajectory {file}: no centre_cm column"),
                (Some(_), None) => bail!(
                    "trajectory {file}: {0}_cm has no uncertainty column sigma_{0}_cm",
                    point.name()
                ),
                (None, Some(_)) => bail!(
                    "trajectory {file}: sigma_{0}_cm without a {0}_cm column",
                    point.name()
                ),
            }
        }
        let mut times = Vec::new();
        let mut series: Vec<Series> = pairs
            .iter()
            .map(|(p, _, _)| Series {
                point: *p,
                values_m: Vec::new(),
                sigma_m: Vec::new(),
            })
            .collect();
        for (r, rec) in rd.records().enumerate() {
            let line = r + 2;
            let rec = rec.with_context(|| format!("trajectory {file}: line {line}"))?;
            let cell = |c: usize| -> Result<f64> {
                let name = &header[c];
                let text = rec.get(c).unwrap_or("").trim();
                if text.is_empty() {
                    bail!("trajectory {file}: line {line}: {name} is missing");
                }
                let x: f64 = text.parse().map_err(|_| {
                    input!("trajectory {file}: line {line}: {name} = {text:?} is not a number")
                })?;
                if !x.is_finite() {
                    bail!("trajectory {file}: line {line}: {name} = {text} is not finite");
                }
                Ok(x)
            };
            let t = cell(t_col)? * 60.0;
            if t < 0.0 {
                bail!("trajectory {file}: line {line}: t_min is negative");
            }
            if let Some(prev) = times.last()
                && t <= *prev
            {
                bail!(
                    "trajectory {file}: line {line}: t_min = {} does not come after the previous \
                     time {} (times must strictly increase)",
                    crate::format::message(t / 60.0),
                    crate::format::message(prev / 60.0)
                );
            }
            times.push(t);
            for (k, (_, v, s)) in pairs.iter().enumerate() {
                let value = cell(*v)? * 0.01;
                let sigma = cell(*s)? * 0.01;
                if sigma <= 0.0 {
                    bail!(
                        "trajectory {file}: line {line}: {} must be positive",
                        header[*s]
                    );
                }
                series[k].values_m.push(value);
                series[k].sigma_m.push(sigma);
            }
        }
        if times.is_empty() {
            bail!("trajectory {file}: no data rows");
        }
        Ok(Trajectory {
            file: file.to_string(),
            times_s: times,
            series,
        })
    }
}

/// The simulated displacements of `points` at `times` (from t = 0) and the run.
///
/// The run is sampled at an interval that divides the smallest gap between the times (and is
/// at most 5 s), and the samples are interpolated linearly: times on that grid are exact
/// samples of the solver's interpolant.
pub fn simulate_at(
    s: &Scenario,
    times: &[f64],
    points: &[Point],
    stop: &dyn Fn() -> bool,
) -> Result<(Vec<Vec<f64>>, RunResult), SimError> {
    let end = s.duration();
    let mut gap = f64::INFINITY;
    let mut prev = 0.0;
    for &t in times {
        if t > prev {
            gap = gap.min(t - prev);
        }
        prev = t;
    }
    let gap = if gap.is_finite() { gap } else { 5.0 };
    let dt = (gap / (gap / 5.0).ceil()).max(end * 1e-6);
    let mut no_steps = |_: &StepEvent| -> crate::Result<()> { Ok(()) };
    let mut sampled = Sampled {
        interval: dt,
        sink: crate::trajectory::Trajectory::new(false),
        steps: &mut no_steps,
    };
    let run = simulate::run(s, &mut sampled, stop)?;
    // under the protocol the run's end is its last return event, not the nominal duration
    // checked against the observations (docs/model.md §13): observations past it would be
    // read at the end's value
    if let (Some(&last), Some(c)) = (times.last(), run.cycles.last())
        && s.schedule.protocol.is_some()
        && last > c.end_s * (1.0 + 1e-12)
    {
        return Err(SimError::Protocol {
            t_min: c.end_s / 60.0,
            cycle: c.index,
            phase: crate::schedule::Phase::Deswell.name().into(),
            reason: format!(
                "the observed trajectory runs to t = {:.3} min, past the protocol run's end at \
                 its last return event: raise schedule.cycles",
                last / 60.0
            ),
        });
    }
    let tr = &sampled.sink;
    let out = points
        .iter()
        .map(|p| {
            let x = match p {
                Point::Centre => &tr.centre_m,
                Point::Front => &tr.front_m,
                Point::Back => &tr.back_m,
            };
            let x0 = x.first().copied().unwrap_or(0.0);
            times
                .iter()
                .map(|&t| interpolate(&tr.time_s, x, t) - x0)
                .collect()
        })
        .collect();
    Ok((out, run))
}

/// Linear interpolation of (ts, xs) at t, clamped to the ends.
fn interpolate(ts: &[f64], xs: &[f64], t: f64) -> f64 {
    if ts.is_empty() {
        return f64::NAN;
    }
    let i = ts.partition_point(|&u| u < t);
    if i == 0 {
        return xs[0];
    }
    if i >= ts.len() {
        return xs[ts.len() - 1];
    }
    let (t0, t1) = (ts[i - 1], ts[i]);
    if t1 == t {
        return xs[i];
    }
    let w = (t - t0) / (t1 - t0);
    xs[i - 1] + w * (xs[i] - xs[i - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_converts() {
        let t = Trajectory::parse(
            "t_min,centre_cm,sigma_centre_cm,front_cm,sigma_front_cm\n0,0,0.01,0,0.02\n8,0.3,0.01,0.5,0.02\n",
            "x.csv",
        )
        .unwrap();
        assert_eq!(t.times_s, [0.0, 480.0]);
        assert_eq!(t.series.len(), 2);
        assert_eq!(t.series[1].point, Point::Front);
        assert!((t.series[0].values_m[1] - 0.003).abs() < 1e-15);
        assert_eq!(t.len(), 4);
    }

    #[test]
    fn bad_files_name_the_problem() {
        for (text, needle) in [
            (
                "t_min,centre_cm,sigma_centre_cm\n1,0,0.1\n0.5,0,0.1\n",
                "strictly increase",
            ),
            (
                "t_min,centre_cm,sigma_centre_cm\n1,0,0.1\n2,,0.1\n",
                "line 3: centre_cm is missing",
            ),
            (
                "t_min,centre_cm,sigma_centre_cm\n,0,0.1\n",
                "t_min is missing",
            ),
            ("t_min,centre_cm\n1,0\n", "no uncertainty column"),
            (
                "t_min,centre_cm,sigma_centre_cm,x\n1,0,0.1,3\n",
                "unknown column \"x\"",
            ),
            (
                "t_min,centre_cm,sigma_centre_cm\n1,0,0\n",
                "must be positive",
            ),
            ("t_min,centre_cm,sigma_centre_cm\n", "no data rows"),
        ] {
            let e = format!("{:#}", Trajectory::parse(text, "x.csv").unwrap_err());
            assert!(e.contains(needle), "{needle:?} not in {e}");
        }
    }

    #[test]
    fn interpolation_is_exact_on_samples_and_linear_between() {
        let ts = [0.0, 1.0, 2.0];
        let xs = [0.0, 10.0, 30.0];
        assert_eq!(interpolate(&ts, &xs, 1.0), 10.0);
        assert_eq!(interpolate(&ts, &xs, 1.5), 20.0);
        assert_eq!(interpolate(&ts, &xs, 5.0), 30.0);
    }
}
