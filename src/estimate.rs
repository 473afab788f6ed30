//! A posteriori estimate of the discretisation error of a run's headline outputs
//! (`gelcrawl run --error-estimate`, docs/model.md §11 "Error estimate"): the run is repeated
//! at half the elements and at a ten times looser tolerance, and the differences are turned
//! into space and time error bounds by a two-point Richardson estimate with a measured safety
//! factor.

use crate::observe::CycleRecord;
use crate::scenario::Scenario;
use crate::scenario::schema::{ELEMENTS_RANGE, MAX_ATOL};
use crate::simulate::{self, RunResult, StepEvent};
use serde::Serialize;

/// Spatial order assumed for the Richardson estimate: the scheme's (element-centred strains,
/// second order; the fitted orders of the steps and eps_max are 1.9-2.3, docs/model.md §11
/// "Convergence table").
pub const SPACE_ORDER: f64 = 2.0;
/// Order of the error in the integrator's tolerance: measured, not the method's order (the
/// errors of the steps fall like rtol^0.5, eps_max's like rtol^0.75: the smaller is taken,
/// docs/model.md §11 "Convergence table").
pub const TIME_ORDER: f64 = 0.5;
/// Refinement ratio in space (N against N/2) and in tolerance (rtol against 10 rtol).
pub const SPACE_RATIO: f64 = 2.0;
pub const TIME_RATIO: f64 = 10.0;
/// Safety factor on each two-point estimate, measured (docs/model.md §11 "Error estimate",
/// docs/results/error-estimate.csv): on the default scenario at N = 50..400 the plain
/// two-point estimates (factor 1) of the three outputs fall between 0.46 and 4.1 times the
/// actual error. They underestimate at N = 50 (pre-asymptotic: the step's local order between
/// N = 25 and 50 is 1.55, not 2) and at N = 200 (the time error sits on a plateau that a
/// tenfold tolerance change does not see), and overestimate where the error crosses zero (N =
/// 100). A factor in [2.15, 2.43] makes every estimate a bound within 10x; 2.3 is that window's
/// middle. (Roache's grid convergence index takes 3 for two grids: too pessimistic here.)
pub const SAFETY_FACTOR: f64 = 2.3;

/// The error estimate of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuantityError {
    /// The run's value.
    pub value: f64,
    /// The value at N/2 elements and at the looser tolerance.
    pub coarse: f64,
    pub loose: f64,
    /// Estimated space and time parts of the error of `value` (absolute, non-negative).
    pub space: f64,
    pub time: f64,
    /// space + time: the estimated bound on |value - converged value|.
    pub total: f64,
    /// total / |value|.
    pub relative: f64,
}

/// The error estimate of a run (`run --error-estimate`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ErrorEstimate {
    pub elements: usize,
    pub coarse_elements: usize,
    pub rtol: f64,
    pub loose_rtol: f64,
    /// Orders used, and whether they are assumed (the scheme's) or measured (docs/model.md §11).
    pub space_order: f64,
    pub space_order_source: String,
    pub time_order: f64,
    pub time_order_source: String,
    pub safety_factor: f64,
    /// The steady step (least-squares slope over cycles 2..n) [m].
    pub steady_step_m: Option<QuantityError>,
    /// The settled step (the last cycle's step, when the run settled) [m].
    pub settled_step_m: Option<QuantityError>,
    /// The last cycle's largest strain.
    pub eps_max: Option<QuantityError>,
    pub method: String,
}

/// `x` times [`TIME_RATIO`] (10: one decade) as the decimal it means: the shortest decimal of `x` with its
/// exponent raised by one (1e-6 gives exactly the f64 of 1e-5, where `1e-6 * 10.0` is
/// 9.999999999999999e-6), so the looser run's tolerance and the reported `loose_rtol` are the
/// value a user would type.
pub fn looser(x: f64) -> f64 {
    let text = format!("{x:e}");
    match text.split_once('e') {
        Some((mantissa, exponent)) if x.is_finite() => exponent
            .parse::<i32>()
            .ok()
            .and_then(|e| format!("{mantissa}e{}", e + 1).parse().ok())
            .unwrap_or(x * TIME_RATIO),
        _ => x * TIME_RATIO,
    }
}

/// Two-point estimate of the error of the finer value `fine` from `coarser`, refinement
/// `ratio` and order `order`: F |fine - coarser| / (ratio^order - 1).
pub fn two_point(fine: f64, coarser: f64, ratio: f64, order: f64) -> f64 {
    SAFETY_FACTOR * (fine - coarser).abs() / (ratio.powf(order) - 1.0)
}

fn last_eps_max(r: &RunResult) -> Option<f64> {
    r.cycles.last().map(|c: &CycleRecord| c.eps_max)
}

fn last_step(r: &RunResult) -> Option<f64> {
    r.cycles.last().map(|c| c.step_m)
}

fn quantity(value: Option<f64>, coarse: Option<f64>, loose: Option<f64>) -> Option<QuantityError> {
    let (value, coarse, loose) = (value?, coarse?, loose?);
    let space = two_point(value, coarse, SPACE_RATIO, SPACE_ORDER);
    let time = two_point(value, loose, TIME_RATIO, TIME_ORDER);
    let total = space + time;
    Some(QuantityError {
        value,
        coarse,
        loose,
        space,
        time,
        total,
        relative: total / value.abs(),
    })
}

/// The scenarios of the two extra runs: N/2 elements, and rtol and atol ten times looser.
/// Bad input (a mesh or tolerance that cannot be coarsened within the declared ranges) is an
/// error naming the key.
pub fn variants(s: &Scenario) -> crate::Result<(Scenario, Scenario)> {
    let n = s.numerics.elements;
    let half = n / 2;
    if (half as u64) < ELEMENTS_RANGE.0 {
        return Err(crate::Error::input(format!(
            "--error-estimate re-runs at half the elements: numerics.elements = {n} is too \
             small, must be at least {} (so that N/2 is at least {})",
            2 * ELEMENTS_RANGE.0,
            ELEMENTS_RANGE.0
        )));
    }
    let (rtol, atol) = (looser(s.numerics.rtol), looser(s.numerics.atol));
    if rtol > 0.1 || atol > MAX_ATOL {
        return Err(crate::Error::input(format!(
            "--error-estimate re-runs at a {TIME_RATIO} times looser tolerance: numerics.rtol = \
             {} and numerics.atol = {} must be at most {} and {} (so that the looser ones are \
             within range)",
            crate::format::message(s.numerics.rtol),
            crate::format::message(s.numerics.atol),
            crate::format::message(0.1 / TIME_RATIO),
            crate::format::message(MAX_ATOL / TIME_RATIO)
        )));
    }
    let mut coarse = s.clone();
    coarse.numerics.elements = half;
    let mut loose = s.clone();
    loose.numerics.rtol = rtol;
    loose.numerics.atol = atol;
    Ok((coarse, loose))
}

/// Estimate the discretisation error of `base`, the run of `s`, by running `s` at N/2 and at
/// ten times looser tolerances (`stop` polled as in [`simulate::run`]).
pub fn error_estimate(
    s: &Scenario,
    base: &RunResult,
    stop: &dyn Fn() -> bool,
) -> crate::Result<ErrorEstimate> {
    let (coarse_s, loose_s) = variants(s)?;
    let mut quiet = |_: &StepEvent| -> crate::Result<()> { Ok(()) };
    let coarse = simulate::run(&coarse_s, &mut quiet, stop)
        .map_err(|e| crate::Error::from(e).context("the N/2 run of --error-estimate"))?;
    let loose = simulate::run(&loose_s, &mut quiet, stop).map_err(|e| {
        crate::Error::from(e).context("the looser-tolerance run of --error-estimate")
    })?;
    Ok(combine(s, base, &coarse, &loose))
}

/// The estimate from the three runs (the base, N/2, looser tolerance).
pub fn combine(
    s: &Scenario,
    base: &RunResult,
    coarse: &RunResult,
    loose: &RunResult,
) -> ErrorEstimate {
    ErrorEstimate {
        elements: s.numerics.elements,
        coarse_elements: s.numerics.elements / 2,
        rtol: s.numerics.rtol,
        loose_rtol: looser(s.numerics.rtol),
        space_order: SPACE_ORDER,
        space_order_source: "assumed: the scheme's order".into(),
        time_order: TIME_ORDER,
        time_order_source: "measured: the steps' errors against rtol (docs/model.md §11)".into(),
        safety_factor: SAFETY_FACTOR,
        steady_step_m: quantity(
            base.mean_step_steady_m,
            coarse.mean_step_steady_m,
            loose.mean_step_steady_m,
        ),
        // the comparison runs' last step, settled or not (it is the settled step when they are)
        settled_step_m: quantity(base.settled_step_m, last_step(coarse), last_step(loose)),
        eps_max: quantity(
            last_eps_max(base),
            last_eps_max(coarse),
            last_eps_max(loose),
        ),
        method: format!(
            "space: {SAFETY_FACTOR} |Q(N) - Q(N/2)| / (2^{SPACE_ORDER} - 1); time: \
             {SAFETY_FACTOR} |Q(rtol) - Q({TIME_RATIO} rtol)| / ({TIME_RATIO}^{TIME_ORDER} - 1) \
             (rtol and atol both scaled); total = space + time"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The looser tolerance is the typed decimal ten times larger, bit for bit (the product
    /// misses it by an ulp for the default 1e-6), and never more than an ulp or so from the
    /// product for any other value.
    #[test]
    fn looser_is_the_decimal_ten_times_larger() {
        assert_ne!(1e-6 * TIME_RATIO, 1e-5, "the product this exists for");
        for (x, want) in [(1e-6, 1e-5), (1e-9, 1e-8), (2.5e-7, 2.5e-6), (3e-3, 3e-2)] {
            assert_eq!(looser(x), want, "{x:e}");
        }
        for x in [1.234567e-7, 0.3e-4, 7.77e-11, 0.01] {
            let (a, b) = (looser(x), x * TIME_RATIO);
            assert!(
                (a - b).abs() <= 2.0 * f64::EPSILON * b,
                "{x:e}: {a:e} vs {b:e}"
            );
        }
    }
}
