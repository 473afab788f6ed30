//! The documented default limits (README "Limits"), checked before anything is allocated or
//! run: a grid of more than [`MAX_GRID_POINTS`] points, a recording estimated above
//! [`MAX_OUTPUT_BYTES`] and more worker threads than [`max_jobs`] are refused (exit 2) unless
//! an explicit flag (`--max-points`, `--max-output`) raises the first two.

use crate::scenario::Scenario;

/// Default largest grid of `compare --axis`, `sweep` and `plot profiles`.
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// Default largest estimated recording of `run -o` [bytes].
pub const MAX_OUTPUT_BYTES: u64 = 4_000_000_000;

/// An estimated recording above this is announced on stderr [bytes].
pub const NOTE_OUTPUT_BYTES: u64 = 100_000_000;

/// Worker threads per core at most: more only add switching (the work is CPU-bound).
pub const JOBS_PER_CORE: usize = 4;

/// The cores available to this process.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The largest `--jobs`: [`JOBS_PER_CORE`] times the cores.
pub fn max_jobs() -> usize {
    JOBS_PER_CORE * cores()
}

/// Checks a `--jobs` value: 1 to [`max_jobs`].
pub fn check_jobs(n: usize) -> crate::Result<usize> {
    let max = max_jobs();
    if (1..=max).contains(&n) {
        Ok(n)
    } else {
        Err(crate::error::input!(
            "--jobs {n} is out of range: expected 1 to {max} ({JOBS_PER_CORE} × the {} cores \
             here)",
            cores()
        ))
    }
}

/// The number of points of a product grid with these axis sizes, or an error naming them when
/// it exceeds `max` (the product is computed without overflow, nothing is allocated).
pub fn check_grid_size(sizes: &[(String, usize)], max: usize) -> crate::Result<usize> {
    let total = sizes
        .iter()
        .try_fold(1usize, |acc, (_, n)| acc.checked_mul(*n));
    match total {
        Some(t) if t <= max => Ok(t),
        _ => {
            let shown: Vec<String> = sizes.iter().map(|(k, n)| format!("{k}: {n}")).collect();
            let total = total.map_or_else(|| "more than 2^64".to_string(), |t| t.to_string());
            Err(crate::error::input!(
                "the grid has {total} points ({}), above the limit of {max}: use fewer values, \
                 or raise the limit with --max-points",
                shown.join(" × ")
            ))
        }
    }
}

/// The latest cycle the periodic solver shoots on (`run --periodic`, `optimize --steady
/// periodic`, Python `periodic()`): the most `schedule.cycles` allows, since the forcing of
/// that cycle is resolved (about 250 B per cycle) as a run of as many cycles would.
pub const MAX_SHOOTING_CYCLE: u32 = crate::scenario::validate::CYCLES_RANGE.1 as u32;

/// Checks a scenario for the periodic solver (docs/periodic.md): its numerics.rtol
/// ([`crate::periodic::check_rtol`]) and that the thermal lag's start-up transient decays
/// within [`MAX_SHOOTING_CYCLE`] cycles (a lag of thousands of periods keeps the gel near its
/// start temperature for every practical number of cycles, so no periodic state is reached).
/// Under the protocol a thermal lag is accepted: the gel temperature at the cycle start is a
/// component of the periodic state (docs/periodic.md, "The protocol's period map").
pub fn check_periodic(s: &Scenario) -> crate::Result<()> {
    if let Some(p) = s.schedule.protocol
        && p.on_timeout == crate::scenario::OnTimeout::Switch
    {
        // the period map's phases end at their events only (docs/periodic.md)
        return Err(crate::error::input!(
            "schedule.on_timeout = \"switch\" is out of range for the periodic solver: \
             expected \"fail\". The period map is one protocol cycle whose phases end at their \
             events, from a return to L0 to the next (docs/periodic.md); it does not end a phase \
             at schedule.max_phase nor flag one. Run the protocol as an ordinary run (with \
             schedule.settle_rtol to stop on the settled cycles) or set \
             schedule.on_timeout = \"fail\""
        ));
    }
    if s.schedule.protocol.is_some() && s.kinetics.conduction.is_some() {
        // a single lag's temperature at the event is one more component of the periodic state
        // (docs/periodic.md); conduction's modes would be several, which the map does not carry
        return Err(crate::error::input!(
            "kinetics.heat = \"conduction\" is out of range for the periodic solver under \
             schedule.mode = \"protocol\": expected \"lag\". The protocol's cycle starts at the \
             return to L0, an event, where the conducting gel's temperature modes differ from \
             the bath's, so each would be a component of the periodic state; the period map \
             carries one lagged temperature, not the modes (docs/periodic.md). Use \
             kinetics.heat = \"lag\" (kinetics.thermal_lag may be > 0), or run the protocol as an \
             ordinary run (with schedule.settle_rtol to stop on the settled orbit)"
        ));
    }
    crate::periodic::check_rtol(s)?;
    let need = crate::periodic::warm_up_cycles(s);
    if need <= f64::from(MAX_SHOOTING_CYCLE) {
        return Ok(());
    }
    let fmt = crate::format::approx;
    let period = s.schedule.period();
    let max_lag = f64::from(MAX_SHOOTING_CYCLE) * period / (14.0 * std::f64::consts::LN_10);
    Err(crate::error::input!(
        "kinetics.thermal_lag = {} s is out of range for the periodic solver: expected 0 to {} \
         s ({MAX_SHOOTING_CYCLE} cycles of {} s / (14 ln 10)). The gel's start-up transient \
         exp(-t / thermal_lag) falls below 1e-14 of the swing only after {} cycles, beyond the \
         {MAX_SHOOTING_CYCLE} cycles a run may have (schedule.cycles): the gel does not reach \
         its periodic state in any practical run",
        fmt(s.kinetics.thermal_lag),
        fmt(max_lag),
        fmt(period),
        fmt(need.ceil()),
    ))
}

/// The largest MCAP record, or chunk once decompressed, that `inspect`, `plot run --mcap` and
/// Python `read_recording` read [bytes]: gelcrawl's chunks hold about 1 MB (the mcap writer's
/// default chunk size; one profile message of N = 25 000 elements is a few MB), so a larger
/// length is a corrupt file, refused before anything is allocated.
pub const MAX_RECORD_BYTES: u64 = 256_000_000;

/// The largest ratio of a chunk's claimed uncompressed size to its compressed size (above
/// 4 kB): zstd on gelcrawl's JSON messages reaches far less (measured in README "Limits"), so a
/// higher claim is a corrupt length field.
pub const MAX_CHUNK_RATIO: u64 = 1000;

/// The largest `--max-time` [s]: a year (a larger limit is no limit).
pub const MAX_WALL_TIME_S: f64 = 3.2e7;

/// The most values of one sweep-file range axis (`count`).
pub const MAX_AXIS_VALUES: i64 = 1_000_000;

/// The most iterations of `fit` (`fit.max_iterations` of a calibration file).
pub const MAX_FIT_ITERATIONS: i64 = 10_000;

/// The most runs of `optimize`'s local search (`--max-local`): each is a whole simulation.
pub const MAX_LOCAL_RUNS: usize = 10_000;

/// The most temperature cycles of a run (`schedule.cycles`).
pub const MAX_CYCLES: u64 = crate::scenario::validate::CYCLES_RANGE.1;

/// The most elements N (`numerics.elements`).
pub const MAX_ELEMENTS: u64 = crate::scenario::validate::ELEMENTS_RANGE.1;

/// The largest step budget per cycle (`numerics.max_steps`).
pub const MAX_STEPS: u64 = crate::scenario::validate::MAX_STEPS_RANGE.1;

/// A relaxation time below this fraction of the period is warned about (docs/limits.md,
/// "Stiff time constants"): the integrator resolves every phase switch's transient on the
/// scale of tau, so the steps per cycle grow while the motion no longer changes (measured on
/// the default 480 s period: the step is within 0.4 % of its tau -> 0 value below 0.01 s =
/// 2e-5 periods; 1321 steps per cycle at 1e-3 s, 8454 at 1e-6 s, the whole 200 000 budget at
/// 1e-7 s and below).
pub const STIFF_TAU_FRACTION: f64 = 1e-6;

/// Warnings for relaxation times below [`STIFF_TAU_FRACTION`] of the period \[s\].
pub fn stiff_time_constants(tau_swell: f64, tau_deswell: f64, period: f64) -> Vec<String> {
    let fmt = crate::format::message;
    [
        ("kinetics.tau_swell", tau_swell),
        ("kinetics.tau_deswell", tau_deswell),
    ]
    .into_iter()
    .filter(|(_, tau)| *tau < STIFF_TAU_FRACTION * period)
    .map(|(key, tau)| {
        format!(
            "{key} = {} s is {:.1e} of the {} s period, below {STIFF_TAU_FRACTION:e}: the \
             integrator resolves each phase switch on this time scale, so every cycle costs \
             far more steps (measured on the default scenario: 294 per cycle at 40 s, 8454 at \
             1e-6 s, the whole budget of 200000, 11 s, at 1e-7 s and below) while the gel just \
             follows its equilibrium; a tau of {} s gives the same motion (within 0.4 %)",
            fmt(tau),
            tau / period,
            fmt(period),
            fmt(STIFF_TAU_FRACTION * period)
        )
    })
    .collect()
}

/// The largest scenario or sweep file read [bytes]: real ones are a few kB; a device such as
/// /dev/zero or a huge file is refused instead of read until memory runs out.
pub const MAX_INPUT_BYTES: u64 = 16_000_000;

/// Reads a text input file of at most [`MAX_INPUT_BYTES`].
pub(crate) fn read_input(path: &std::path::Path) -> std::io::Result<String> {
    use std::io::Read;
    let mut bytes = Vec::new();
    crate::atomic::open_read(path)?
        .take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "it is larger than {} (a scenario or sweep file is a few kB)",
                human_bytes(MAX_INPUT_BYTES as f64)
            ),
        ));
    }
    String::from_utf8(bytes).map_err(|_| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        )
    })
}

/// The largest result CSV read from something that is not a regular file (a device, a FIFO)
/// [bytes]: a regular file is read whole (its size is what it holds), but `/dev/zero` or
/// `/dev/full` given as a shard would be read until memory runs out.
pub const MAX_STREAM_INPUT_BYTES: u64 = 256_000_000;

/// Reads a result file (a sweep CSV, a shard): whole if it is a regular file, else at most
/// [`MAX_STREAM_INPUT_BYTES`].
pub(crate) fn read_results(path: &std::path::Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let file = crate::atomic::open_read(path)?;
    if file.metadata()?.is_file() {
        let mut bytes = Vec::new();
        (&file).read_to_end(&mut bytes)?;
        return Ok(bytes);
    }
    let mut bytes = Vec::new();
    file.take(MAX_STREAM_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_STREAM_INPUT_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "it is not a regular file and holds more than {} (a device such as /dev/zero?)",
                human_bytes(MAX_STREAM_INPUT_BYTES as f64)
            ),
        ));
    }
    Ok(bytes)
}

/// Checks output.time_scale against the recording's nanosecond log times: the whole run must
/// fit (2^64 ns) and one sample interval must be at least 1 ns of playback, or every time
/// saturates or collapses to the same value.
pub fn check_time_scale(s: &Scenario) -> crate::Result<()> {
    let x = s.output.time_scale;
    let shown = crate::format::message(x);
    let end_ns = s.duration() / x * 1e9;
    let step_ns = s.output.sample_interval / x * 1e9;
    if end_ns.is_nan() || end_ns >= 1.8e19 {
        return Err(crate::error::input!(
            "output.time_scale = {shown} is too small: the {} s run would last {end_ns:.3e} ns of \
             playback, beyond the 2^64 ns of MCAP log times; use a time scale of at least {:.3e}",
            s.duration(),
            s.duration() * 1e9 / 1.8e19
        ));
    }
    if step_ns.is_nan() || step_ns < 1.0 {
        return Err(crate::error::input!(
            "output.time_scale = {shown} is too large: one output.sample_interval ({} s) would be \
             {step_ns:.3e} ns of playback, below the 1 ns resolution of MCAP log times; use a \
             time scale of at most {:.3e}",
            s.output.sample_interval,
            s.output.sample_interval * 1e9
        ));
    }
    Ok(())
}

/// Bytes per recorded sample: a fixed part plus one per element, fitted to recordings of the
/// default scenario at N = 25, 100, 400 elements (3.2, 9.6, 30.4 kB per sample, the scene,
/// state and profile messages zstd-compressed), rounded up.
const SAMPLE_BYTES_FIXED: f64 = 1_500.0;
const SAMPLE_BYTES_PER_ELEMENT: f64 = 80.0;

/// The estimated size of the recording of `s` [bytes]: one sample every
/// output.sample_interval over the whole run.
pub fn recording_bytes_estimate(s: &Scenario) -> f64 {
    let samples = (s.duration() / s.output.sample_interval).floor() + 1.0;
    samples * (SAMPLE_BYTES_FIXED + SAMPLE_BYTES_PER_ELEMENT * s.numerics.elements as f64)
}

/// Bytes per sample of a `run --vtk` series (one gel file, and its line of run.pvd): a fixed
/// part plus one per element, fitted to series of the default scenario at N = 25, 100, 400
/// elements, 2 cycles (measured: 9.67, 28.3, 101.7 kB per sample: 3.5-3.8 kB + 245-248 B per
/// element), rounded up.
const VTK_SAMPLE_BYTES_FIXED: f64 = 4_000.0;
const VTK_SAMPLE_BYTES_PER_ELEMENT: f64 = 250.0;

/// The estimated size of the `--vtk` series of `s` [bytes]: one gel file every
/// output.sample_interval over the whole run (the wall file is small and left out).
pub fn vtk_bytes_estimate(s: &Scenario) -> f64 {
    let samples = (s.duration() / s.output.sample_interval).floor() + 1.0;
    samples * (VTK_SAMPLE_BYTES_FIXED + VTK_SAMPLE_BYTES_PER_ELEMENT * s.numerics.elements as f64)
}

/// Checks the estimated recording against `max` bytes; Ok(estimate) or an error with the
/// numbers and what to change.
pub fn check_recording(s: &Scenario, max: u64) -> crate::Result<f64> {
    check_estimate("the recording", recording_bytes_estimate(s), s, max)
}

/// Checks the estimated `--vtk` series against `max` bytes, as [`check_recording`].
pub fn check_vtk(s: &Scenario, max: u64) -> crate::Result<f64> {
    check_estimate("the --vtk series", vtk_bytes_estimate(s), s, max)
}

fn check_estimate(what: &str, est: f64, s: &Scenario, max: u64) -> crate::Result<f64> {
    if est.is_finite() && est <= max as f64 {
        return Ok(est);
    }
    Err(crate::error::input!(
        "{what} would be about {} ({:.3e} samples every output.sample_interval = {} s \
         over {} s), above the limit of {}: raise output.sample_interval, or the limit with \
         --max-output",
        human_bytes(est),
        (s.duration() / s.output.sample_interval).floor() + 1.0,
        s.output.sample_interval,
        s.duration(),
        human_bytes(max as f64)
    ))
}

/// "1.2 GB" (decimal units).
pub fn human_bytes(b: f64) -> String {
    let units = [
        (1e15, "PB"),
        (1e12, "TB"),
        (1e9, "GB"),
        (1e6, "MB"),
        (1e3, "kB"),
    ];
    if !b.is_finite() {
        return "an unbounded size".into();
    }
    for (scale, unit) in units {
        if b >= scale {
            return format!("{:.1} {unit}", b / scale);
        }
    }
    format!("{b:.0} B")
}

/// Parses a size: a whole number of bytes with an optional k, M, G or T suffix (decimal).
pub fn parse_size(text: &str) -> crate::Result<u64> {
    let t = text.trim();
    let (num, scale) = match t.char_indices().last() {
        Some((i, 'k' | 'K')) => (&t[..i], 1e3),
        Some((i, 'M')) => (&t[..i], 1e6),
        Some((i, 'G')) => (&t[..i], 1e9),
        Some((i, 'T')) => (&t[..i], 1e12),
        _ => (t, 1.0),
    };
    match num.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 && x * scale < 1.8e19 => Ok((x * scale) as u64),
        _ => Err(crate::error::input!(
            "{text:?} is not a size: expected a positive number of bytes, optionally with k, M, \
             G or T (e.g. 10G)"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_size_without_overflow() {
        let a = |n| ("a".to_string(), n);
        assert_eq!(check_grid_size(&[a(10), a(20)], 1000).unwrap(), 200);
        let e = check_grid_size(&[a(1_000_000), a(1_000_000)], MAX_GRID_POINTS)
            .unwrap_err()
            .to_string();
        assert!(e.contains("1000000000000 points"), "{e}");
        let e = check_grid_size(&[a(usize::MAX), a(3)], MAX_GRID_POINTS)
            .unwrap_err()
            .to_string();
        assert!(e.contains("more than 2^64"), "{e}");
    }

    #[test]
    fn sizes() {
        assert_eq!(parse_size("10G").unwrap(), 10_000_000_000);
        assert_eq!(parse_size("512").unwrap(), 512);
        assert!(parse_size("-1").is_err() && parse_size("x").is_err());
    }
}
