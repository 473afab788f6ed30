//! One CSV row per grid point: the axis values, the dynamic result (the same numbers as
//! `gelcrawl run --json`), the paper's closed form and the numerical quasi-static step, and the
//! solver statistics. Numbers are SI, written so that they read back exactly.

use crate::grid::Point;
use crate::physics::Physics;
use crate::quasistatic::{QuasiStatic, Swelling, closed_form};
use crate::scenario::to_resolved_toml;
use crate::simulate::{self, RunResult, SimError, StepEvent};
use serde::{Deserialize, Serialize};

/// The result columns after `point` and the axis columns.
pub const RESULT_COLUMNS: [&str; 35] = [
    "status",
    "confinement",
    "s_over_w",
    "mu_plus",
    "mu_minus",
    "reference_length_m",
    "mean_step_m",
    "steady_step_m",
    "speed_m_per_s",
    "settled_step_m",
    "settled_speed_m_per_s",
    "settled_cycle",
    "cycles_run",
    "alpha_swell",
    "alpha_deswell",
    "eps_max",
    "eps_ap",
    "locked",
    "stuck_fraction",
    "closed_form_step_m",
    "quasistatic_step_m",
    "quasistatic_locked",
    "steps",
    "rhs_evals",
    "jacobian_evals",
    "linear_solver_setups",
    "newton_iterations",
    "error_test_failures",
    "newton_failures",
    "velocity_iterations",
    "max_force_residual",
    "scenario_hash",
    "points_total",
    "grid_id",
    "message",
];

/// The index of a result column in a row of a sweep with `axes` axis columns.
pub fn column(name: &str, axes: usize) -> usize {
    1 + axes
        + RESULT_COLUMNS
            .iter()
            .position(|c| *c == name)
            .expect("a result column")
}

/// The header of a sweep CSV with these axis keys.
pub fn header(axis_keys: &[String]) -> Vec<String> {
    std::iter::once("point".to_string())
        .chain(axis_keys.iter().cloned())
        .chain(RESULT_COLUMNS.iter().map(|c| c.to_string()))
        .collect()
}

/// 64-bit FNV-1a: a stable fingerprint of a text (not cryptographic; it detects changed
/// parameters, not tampering).
pub fn fnv1a(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The fingerprint of a point's fully resolved scenario (every key, SI).
pub fn scenario_hash(p: &Point) -> String {
    fnv1a(&to_resolved_toml(&p.scenario))
}

/// The fingerprint of a whole grid: its axis keys and the scenario of every point, in order.
pub fn grid_id(axis_keys: &[String], hashes: &[String]) -> String {
    fnv1a(&format!("{}\n{}", axis_keys.join("\n"), hashes.join("\n")))
}

/// Serde adapters that write a number as [`crate::format::shortest`] does (shortest round-trip text,
/// scientific outside [1e-4, 1e15)), so that the typed CSV reads the same as before; reading
/// parses the text back to the same f64.
mod number {
    use crate::format;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format::shortest(*x))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        f64::deserialize(d)
    }

    /// An optional number: an empty cell when absent.
    pub mod opt {
        use super::*;

        pub fn serialize<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
            match x {
                Some(v) => s.serialize_str(&format::shortest(*v)),
                None => s.serialize_none(),
            }
        }

        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
            Option::<f64>::deserialize(d)
        }
    }
}

/// Whether the dynamic run of a point succeeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Ok,
    Failed,
}

/// The result columns of one grid point, in CSV order: every field is the column of the same
/// name in [`RESULT_COLUMNS`] (a unit test checks it). Lengths in m, speeds in m/s; an absent
/// value (a failed run, an undefined quantity, a non-finite number) is an empty cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    pub status: Status,
    #[serde(with = "number")]
    pub confinement: f64,
    #[serde(with = "number::opt")]
    pub s_over_w: Option<f64>,
    #[serde(with = "number")]
    pub mu_plus: f64,
    #[serde(with = "number")]
    pub mu_minus: f64,
    #[serde(with = "number")]
    pub reference_length_m: f64,
    #[serde(with = "number::opt")]
    pub mean_step_m: Option<f64>,
    #[serde(with = "number::opt")]
    pub steady_step_m: Option<f64>,
    #[serde(with = "number::opt")]
    pub speed_m_per_s: Option<f64>,
    /// The step of the settled orbit (docs/periodic.md): empty when the run did not settle.
    #[serde(with = "number::opt")]
    pub settled_step_m: Option<f64>,
    #[serde(with = "number::opt")]
    pub settled_speed_m_per_s: Option<f64>,
    /// The cycle at which the settle criterion was met (empty: never).
    pub settled_cycle: Option<usize>,
    /// Cycles the run integrated (fewer than schedule.cycles when it stopped once settled).
    pub cycles_run: Option<usize>,
    #[serde(with = "number::opt")]
    pub alpha_swell: Option<f64>,
    #[serde(with = "number::opt")]
    pub alpha_deswell: Option<f64>,
    #[serde(with = "number::opt")]
    pub eps_max: Option<f64>,
    #[serde(with = "number::opt")]
    pub eps_ap: Option<f64>,
    pub locked: Option<bool>,
    #[serde(with = "number::opt")]
    pub stuck_fraction: Option<f64>,
    #[serde(with = "number::opt")]
    pub closed_form_step_m: Option<f64>,
    #[serde(with = "number::opt")]
    pub quasistatic_step_m: Option<f64>,
    pub quasistatic_locked: Option<bool>,
    pub steps: Option<usize>,
    pub rhs_evals: Option<usize>,
    pub jacobian_evals: Option<usize>,
    pub linear_solver_setups: Option<usize>,
    pub newton_iterations: Option<usize>,
    pub error_test_failures: Option<usize>,
    pub newton_failures: Option<usize>,
    pub velocity_iterations: Option<usize>,
    #[serde(with = "number::opt")]
    pub max_force_residual: Option<f64>,
    pub scenario_hash: String,
    pub points_total: usize,
    pub grid_id: String,
    /// Why the run failed (empty when it did not); on one line.
    pub message: String,
}

/// One row of a sweep CSV: the grid index, the axis values as the sweep file gives them (in
/// the order of the header's axis columns), and the results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    pub point: usize,
    pub axes: Vec<String>,
    pub result: PointResult,
}

impl PointResult {
    /// The first number of the row that is NaN or infinite, by column name: gelcrawl writes
    /// only finite numbers (or an empty cell), so such a cell was not written by it.
    pub fn non_finite(&self) -> Option<(&'static str, f64)> {
        let numbers = [
            ("confinement", Some(self.confinement)),
            ("s_over_w", self.s_over_w),
            ("mu_plus", Some(self.mu_plus)),
            ("mu_minus", Some(self.mu_minus)),
            ("reference_length_m", Some(self.reference_length_m)),
            ("mean_step_m", self.mean_step_m),
            ("steady_step_m", self.steady_step_m),
            ("speed_m_per_s", self.speed_m_per_s),
            ("settled_step_m", self.settled_step_m),
            ("settled_speed_m_per_s", self.settled_speed_m_per_s),
            ("alpha_swell", self.alpha_swell),
            ("alpha_deswell", self.alpha_deswell),
            ("eps_max", self.eps_max),
            ("eps_ap", self.eps_ap),
            ("stuck_fraction", self.stuck_fraction),
            ("closed_form_step_m", self.closed_form_step_m),
            ("quasistatic_step_m", self.quasistatic_step_m),
            ("max_force_residual", self.max_force_residual),
        ];
        numbers
            .into_iter()
            .find_map(|(name, x)| x.filter(|x| !x.is_finite()).map(|x| (name, x)))
    }
}

impl SweepRow {
    /// Whether the point's dynamic run succeeded.
    pub fn is_ok(&self) -> bool {
        self.result.status == Status::Ok
    }
}

/// A finite number, or nothing.
fn finite(x: Option<f64>) -> Option<f64> {
    x.filter(|v| v.is_finite())
}

/// One line of text: a row cut off by a kill must stay recognisable.
fn one_line(text: &str) -> String {
    if text.contains(['\n', '\r']) {
        text.replace(['\n', '\r'], " ")
    } else {
        text.to_string()
    }
}

/// Evaluates grid point `index`: resolves its physics once ([`Physics::new`]), runs the
/// dynamic model and makes its CSV row from the same bundle. None when `stop` interrupted
/// the run (the point is not recorded).
pub fn evaluate(
    index: usize,
    point: &Point,
    hash: &str,
    points_total: usize,
    grid: &str,
    stop: &dyn Fn() -> bool,
) -> Option<(Result<RunResult, SimError>, SweepRow)> {
    let physics = Physics::new(&point.scenario);
    let mut quiet = |_: &StepEvent| -> crate::Result<()> { Ok(()) };
    let run = simulate::run_physics(&physics, &mut quiet, stop);
    if matches!(run, Err(SimError::Interrupted { .. })) {
        return None;
    }
    let rec = record(index, point, &physics, hash, points_total, grid, &run);
    Some((run, rec))
}

/// The CSV row of one point whose physics is `physics` (= `Physics::new(&point.scenario)`).
/// `run` is the dynamic result or its failure.
pub fn record(
    index: usize,
    point: &Point,
    physics: &Physics,
    hash: &str,
    points_total: usize,
    grid: &str,
    run: &Result<RunResult, SimError>,
) -> SweepRow {
    let s = &point.scenario;
    let sw = Swelling::from_physics(physics);
    let cf = closed_form(&sw);
    let qs = QuasiStatic::solve(&sw).ok();
    let wall = &physics.wall;
    let ok = run.as_ref().ok();
    let last = ok.and_then(|r| r.cycles.last());
    let eps_max = ok.and_then(|r| r.cycles.iter().map(|c| c.eps_max).reduce(f64::max));
    let stat = |f: fn(&RunResult) -> usize| ok.map(f);
    SweepRow {
        point: index,
        axes: point.labels.iter().map(|(_, v)| one_line(v)).collect(),
        result: PointResult {
            status: if ok.is_some() {
                Status::Ok
            } else {
                Status::Failed
            },
            confinement: cf.confinement,
            s_over_w: finite(s.friction.law.s_over_w()),
            mu_plus: wall.mu_plus,
            mu_minus: wall.mu_minus,
            reference_length_m: cf.reference_length_m,
            mean_step_m: finite(ok.and_then(|r| r.mean_step_m)),
            steady_step_m: finite(ok.and_then(|r| r.mean_step_steady_m)),
            speed_m_per_s: finite(ok.and_then(|r| r.speed_m_per_s)),
            settled_step_m: finite(ok.and_then(|r| r.settled_step_m)),
            settled_speed_m_per_s: finite(ok.and_then(|r| r.settled_speed_m_per_s)),
            settled_cycle: ok.and_then(|r| r.settle.settled_cycle),
            cycles_run: ok.map(|r| r.cycles.len()),
            alpha_swell: finite(last.and_then(|c| c.alpha_swell)),
            alpha_deswell: finite(last.and_then(|c| c.alpha_deswell)),
            eps_max: finite(eps_max),
            eps_ap: finite(last.and_then(|c| c.eps_ap)),
            locked: ok.map(|r| r.locked),
            stuck_fraction: finite(ok.map(|r| r.locking.stuck_fraction)),
            closed_form_step_m: finite(Some(cf.step_m)),
            quasistatic_step_m: finite(qs.as_ref().and_then(|q| q.step_m)),
            quasistatic_locked: qs.as_ref().map(|q| q.regime.is_locked()),
            steps: stat(|r| r.solver.steps),
            rhs_evals: stat(|r| r.solver.rhs_evals),
            jacobian_evals: stat(|r| r.solver.jacobian_evals),
            linear_solver_setups: stat(|r| r.solver.linear_solver_setups),
            newton_iterations: stat(|r| r.solver.newton_iterations),
            error_test_failures: stat(|r| r.solver.error_test_failures),
            newton_failures: stat(|r| r.solver.newton_failures),
            velocity_iterations: stat(|r| r.solver.velocity_iterations),
            max_force_residual: finite(ok.map(|r| r.solver.max_force_residual)),
            scenario_hash: hash.to_string(),
            points_total,
            grid_id: grid.to_string(),
            message: match run {
                // a point asked to settle that never did says so (its status stays ok)
                Ok(r) if r.settle.stop_when_settled && !r.settle.settled() => one_line(&format!(
                    "not settled to schedule.settle_rtol = {:e} within {} cycles (last \
                     cycle-to-cycle change {:.1e})",
                    r.settle.rtol,
                    r.cycles.len(),
                    r.settle.last_change().unwrap_or(f64::NAN)
                )),
                Ok(_) => String::new(),
                Err(e) => one_line(&e.to_string()),
            },
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_reference_values() {
        // published FNV-1a 64 test vectors
        assert_eq!(fnv1a(""), "cbf29ce484222325");
        assert_eq!(fnv1a("a"), "af63dc4c8601ec8c");
        assert_eq!(fnv1a("foobar"), "85944171f73967e8");
    }

    #[test]
    fn typed_row_fields_are_the_result_columns() {
        // the field names of PointResult, as csv writes them in a header, are RESULT_COLUMNS
        let r = PointResult {
            status: Status::Failed,
            confinement: 0.5,
            s_over_w: None,
            mu_plus: 0.2,
            mu_minus: 1.6,
            reference_length_m: 0.04,
            mean_step_m: None,
            steady_step_m: None,
            speed_m_per_s: None,
            settled_step_m: None,
            settled_speed_m_per_s: None,
            settled_cycle: None,
            cycles_run: None,
            alpha_swell: None,
            alpha_deswell: None,
            eps_max: None,
            eps_ap: None,
            locked: None,
            stuck_fraction: None,
            closed_form_step_m: Some(6.472817503279851e-5),
            quasistatic_step_m: Some(0.0),
            quasistatic_locked: Some(true),
            steps: None,
            rhs_evals: None,
            jacobian_evals: None,
            linear_solver_setups: None,
            newton_iterations: None,
            error_test_failures: None,
            newton_failures: None,
            velocity_iterations: None,
            max_force_residual: None,
            scenario_hash: "h".into(),
            points_total: 2,
            grid_id: "g".into(),
            message: "it failed, \"badly\"".into(),
        };
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(&r).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), RESULT_COLUMNS.join(","));
        // numbers as format::shortest writes them; absent values empty; the message quoted
        assert_eq!(
            lines.next().unwrap(),
            "failed,0.5,,0.2,1.6,0.04,,,,,,,,,,,,,,6.472817503279851e-5,0,true,,,,,,,,,,h,2,g,\
             \"it failed, \"\"badly\"\"\""
        );
        // and it reads back to the same values
        let back: PointResult = csv::ReaderBuilder::new()
            .from_reader(text.as_bytes())
            .deserialize()
            .next()
            .unwrap()
            .unwrap();
        assert_eq!(back, r);
    }

    #[test]
    fn columns() {
        let h = header(&["a.b".into()]);
        assert_eq!(h[0], "point");
        assert_eq!(h[1], "a.b");
        assert_eq!(h[column("status", 1)], "status");
        assert_eq!(h[column("message", 1)], "message");
        assert_eq!(h.len(), 2 + RESULT_COLUMNS.len());
    }
}
