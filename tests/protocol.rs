//! The protocol schedule (`schedule.mode = "protocol"`, docs/model.md §13): the cold phase ends
//! at maximum swelling, the hot phase at the return to L0, each switch located on the dense
//! output to `SolverParameters::event_time_tol`; an event that would fall inside a ramp; the
//! guards; the refusals; fixed mode's reported durations; the periodic solver under the
//! protocol, also with a thermal lag, whose gel temperature at the cycle start is then part
//! of the periodic state (docs/periodic.md).

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

mod common;

use gelcrawl::model::SolverParameters;
use gelcrawl::schedule::Phase;
use gelcrawl::simulate::StepEvent;

/// A bound on |dL/dt| of the default gel [m/s]: L0 = 3.97 cm changes by at most 25 % (eps_S)
/// in a phase whose fastest relaxation takes tens of seconds, about 3e-4 m/s; 1e-3 m/s leaves
/// a factor of three.
const MAX_RATE: f64 = 1e-3;

#[test]
fn every_cycle_ends_its_hot_phase_at_l0_and_reports_its_durations() {
    let s = common::scenario(&["schedule.mode=protocol"]);
    let r = common::simulate(&s);
    let l0 = r.derived.reference_length_m;
    let tol = SolverParameters::DEFAULT.event_time_tol;
    assert_eq!(r.cycles.len(), 8);
    let mut prev_end = 0.0;
    for c in &r.cycles {
        // the event is located to tol in time: L misses L0 by at most |dL/dt| tol (and the
        // bracket's end is on the far side, L <= L0)
        let miss = c.length_m - l0;
        assert!(
            miss <= 0.0 && miss.abs() <= MAX_RATE * tol,
            "cycle {}: L - L0 = {miss:e} m",
            c.index
        );
        let (cold, hot) = (c.cold_s.unwrap(), c.hot_s.unwrap());
        // both events come after their 5 s ramps, and the durations add up to the cycle's
        assert!(
            cold > 5.0 && hot > 5.0,
            "cycle {}: {cold} s, {hot} s",
            c.index
        );
        assert!((prev_end + cold + hot - c.end_s).abs() <= 1e-9 * c.end_s);
        // the hot ramp and the thermal lag overshoot: the cycle dips below L0 before the end
        assert!(c.min_length_m <= c.length_m);
        prev_end = c.end_s;
    }
    // period_s: the mean cycle duration; the speed: the slope of the cycle-end centre against
    // the cycle-end time, which for cycles of near-equal duration is close to step / period
    assert!((r.period_s - prev_end / 8.0).abs() <= 1e-12 * prev_end);
    let step_over_period = r.mean_step_steady_m.unwrap() / r.period_s;
    let speed = r.speed_m_per_s.unwrap();
    assert!(
        (speed - step_over_period).abs() <= 0.1 * step_over_period,
        "{speed} vs {step_over_period}"
    );
}

#[test]
fn the_cold_phase_ends_where_dl_dt_falls_to_f_times_its_maximum() {
    let s = common::scenario(&["schedule.mode=protocol", "schedule.cycles=3"]);
    let f = s.schedule.protocol.unwrap().swell_fraction;
    // per cycle: the largest dL/dt of the cold steps, and dL/dt at the last cold step's end
    let mut max_rate = [f64::NEG_INFINITY; 3];
    let mut last = [(0.0, f64::NAN); 3];
    let mut obs = |e: &StepEvent| -> gelcrawl::Result<()> {
        if e.phase == Phase::Swell {
            let v = e.snapshot.v;
            let rate = v[v.len() - 1] - v[0];
            max_rate[e.cycle] = max_rate[e.cycle].max(rate);
            last[e.cycle] = (e.snapshot.t, rate);
        }
        Ok(())
    };
    let r = gelcrawl::simulate::run(&s, &mut obs, &|| false).unwrap();
    for k in 0..3 {
        let (t, rate) = last[k];
        let start = if k == 0 { 0.0 } else { r.cycles[k - 1].end_s };
        assert!((t - start - r.cycles[k].cold_s.unwrap()).abs() < 1e-9 * t.max(1.0));
        // at the event g = dL/dt - f max = 0 to |dg/dt| tol (negligible) and the velocity
        // solves' tolerance (1e-10 relative): 1e-6 of the maximum is a wide margin
        let g = rate - f * max_rate[k];
        assert!(
            g <= 0.0 && g.abs() <= 1e-6 * max_rate[k],
            "cycle {}: g = {g:e}, max dL/dt = {:e}",
            k + 1,
            max_rate[k]
        );
    }
}

#[test]
fn an_event_that_would_fall_inside_the_ramp_fires_at_the_ramp_end() {
    // the cold phase's event comes about 70 s after its start with 5 s ramps: with 3 min
    // ramps the swelling rate has fallen below f of its peak before the ramp ends, so the
    // rule ("the first root after the ramp") fires at the ramp's end; the hot phase's
    // crossing of L0 still comes after its ramp
    let s = common::scenario(&["schedule.mode=protocol", "schedule.t_ramp=3 min"]);
    let r = common::simulate(&s);
    let l0 = r.derived.reference_length_m;
    for c in &r.cycles {
        let cold = c.cold_s.unwrap();
        assert!(
            (cold - 180.0).abs() <= 1e-12 * c.end_s,
            "cycle {}: {cold}",
            c.index
        );
        assert!(c.hot_s.unwrap() > 180.0);
        assert!((c.length_m - l0).abs() <= MAX_RATE * SolverParameters::DEFAULT.event_time_tol);
    }
}

#[test]
fn a_target_never_reached_ends_the_run_with_a_clear_message_and_exit_code_1() {
    let dir = tempfile::tempdir().unwrap();
    // the cold phase of the default gel needs about 70 s: a 30 s guard stops it
    let o = common::gelcrawl_in(
        dir.path(),
        &[
            "run",
            "--set",
            "schedule.mode=protocol",
            "--set",
            "schedule.max_phase=30 s",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", common::stderr(&o));
    let e = common::stderr(&o);
    for needle in [
        "cold phase of cycle 1",
        "schedule.max_phase = 0.5000 min",
        "the maximum swelling was not reached",
    ] {
        assert!(e.contains(needle), "{needle:?} not in {e}");
    }
    // c = 1: the cold gel is not longer than L0, refused before running
    let o = common::gelcrawl_in(
        dir.path(),
        &[
            "run",
            &format!(
                "{}/scenarios/paper-c1-sw0.5.toml",
                env!("CARGO_MANIFEST_DIR")
            ),
            "--set",
            "schedule.mode=protocol",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", common::stderr(&o));
    let e = common::stderr(&o);
    assert!(
        e.contains("nothing to swell") && e.contains("eps_S = -"),
        "{e}"
    );
}

/// c = 0.25, s/w = 0 (no ratchet): friction holds the gel long, so it does not come back down
/// to L0 within the 60 min guard (docs/model.md §13, "Guards").
const SLOW_RETURN: [&str; 4] = [
    "schedule.mode=protocol",
    "geometry.confinement=0.25",
    "friction.s_over_w=0",
    "schedule.cycles=3",
];

#[test]
fn a_phase_that_times_out_switches_the_bath_under_on_timeout_switch() {
    let switch = [&SLOW_RETURN[..], &["schedule.on_timeout=switch"]].concat();
    let s = common::scenario(&switch);
    let max_phase = s.schedule.protocol.unwrap().max_phase;
    let r = common::simulate(&s);
    let l0 = r.derived.reference_length_m;
    let tol = SolverParameters::DEFAULT.event_time_tol;
    assert_eq!(r.cycles.len(), 3, "the run completes its cycles");
    let mut prev_end = 0.0;
    for c in &r.cycles {
        let (cold, hot) = (c.cold_s.unwrap(), c.hot_s.unwrap());
        // the cold phase reaches its event; the hot one ends at the guard, flagged, with the
        // gel still longer than L0
        assert!(c.timed_out, "cycle {}", c.index);
        assert!(cold < max_phase, "cycle {}: cold {cold} s", c.index);
        assert!(
            (hot - max_phase).abs() <= tol,
            "cycle {}: hot {hot} s, max_phase {max_phase} s",
            c.index
        );
        assert!(c.length_m > l0, "cycle {}: {} m", c.index, c.length_m);
        assert!((prev_end + cold + hot - c.end_s).abs() <= 1e-9 * c.end_s);
        prev_end = c.end_s;
    }
    // the default protocol run reaches every event: no cycle flagged
    let r = common::simulate(&common::scenario(&[
        "schedule.mode=protocol",
        "schedule.cycles=3",
    ]));
    assert!(r.cycles.iter().all(|c| !c.timed_out));

    // the command line: the JSON flag, the text report's count, and "fail" (the default) as
    // before: exit 1 with the guard's message
    let dir = tempfile::tempdir().unwrap();
    let args = |extra: &[&str], json: bool| -> Vec<String> {
        let mut a = vec!["run".to_string(), "-q".into()];
        if json {
            a.push("--json".into());
        }
        for set in SLOW_RETURN.iter().chain(extra) {
            a.push("--set".into());
            a.push(set.to_string());
        }
        a
    };
    let run = |a: Vec<String>| {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        common::gelcrawl_in(dir.path(), &a)
    };
    let o = run(args(&["schedule.on_timeout=switch"], true));
    common::ok(&o);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let flags: Vec<bool> = j["cycles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["timed_out"].as_bool().unwrap())
        .collect();
    assert_eq!(flags, [true, true, true]);
    let o = run(args(&["schedule.on_timeout=switch"], false));
    common::ok(&o);
    let text = common::stdout(&o);
    assert!(
        text.contains(
            "timed-out cycles              3 of 3 (a phase ended at schedule.max_phase = 60 min"
        ) && text.contains("include these cycles"),
        "{text}"
    );
    for extra in [&[][..], &["schedule.on_timeout=fail"]] {
        let o = run(args(extra, false));
        assert_eq!(o.status.code(), Some(1), "{}", common::stderr(&o));
        let e = common::stderr(&o);
        assert!(
            e.contains(
                "the hot phase of cycle 1 lasted schedule.max_phase = 60.0000 min and the length \
                 did not come back down to L0"
            ),
            "{e}"
        );
    }
    // a bad choice is named with its choices (exit 2)
    let o = run(args(&["schedule.on_timeout=wait"], false));
    assert_eq!(o.status.code(), Some(2), "{}", common::stderr(&o));
    let e = common::stderr(&o);
    assert!(
        e.contains("schedule.on_timeout") && e.contains("wait") && e.contains("switch"),
        "{e}"
    );
}

#[test]
fn the_protocol_is_refused_with_a_sine_or_a_table() {
    let dir = tempfile::tempdir().unwrap();
    for waveform in ["sine", "table"] {
        let mut args = vec![
            "run".to_string(),
            "--set".into(),
            "schedule.mode=protocol".into(),
            "--set".into(),
            format!("schedule.waveform={waveform}"),
        ];
        if waveform == "table" {
            args.push("--set".into());
            args.push("schedule.table=[[\"0 min\", \"42 degC\"], [\"8 min\", \"22 degC\"]]".into());
        }
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = common::gelcrawl_in(dir.path(), &a);
        assert_eq!(o.status.code(), Some(2), "{}", common::stderr(&o));
        let e = common::stderr(&o);
        assert!(
            e.contains("schedule.mode")
                && e.contains("needs schedule.waveform = \"square\"")
                && e.contains(&format!("found \"{waveform}\"")),
            "{e}"
        );
    }
}

/// The relative agreement of the periodic orbit with a long protocol run's settled cycles at
/// the default rtol 1e-6 (docs/periodic.md, "The protocol's period map"). Measured against the
/// means of cycles 21-30: the step 1.4e-4 (the run's own steps scatter by up to 7e-4 from cycle
/// to cycle: the cold event's running maximum of dL/dt is taken at the accepted steps, which
/// move from cycle to cycle), so 1e-3, seven times the difference; the cold and hot durations
/// 4.0e-5 and 3.0e-5 and the cycle 3.4e-8, so 2e-4, five times the largest.
const STEP_RTOL: f64 = 1e-3;
const DURATION_RTOL: f64 = 2e-4;

#[test]
fn the_periodic_orbit_under_the_protocol_is_the_long_runs_settled_cycle() {
    let s = common::scenario(&["schedule.mode=protocol", "schedule.cycles=30"]);
    let run = common::simulate(&s);
    let l0 = run.derived.reference_length_m;
    let settled = &run.cycles[20..];
    let k = settled.len() as f64;
    let mean =
        |f: &dyn Fn(&gelcrawl::observe::CycleRecord) -> f64| settled.iter().map(f).sum::<f64>() / k;
    let step = mean(&|c| c.step_m);
    let cold = mean(&|c| c.cold_s.unwrap());
    let hot = mean(&|c| c.hot_s.unwrap());
    let duration = (settled[settled.len() - 1].end_s - run.cycles[19].end_s) / k;

    let opts = gelcrawl::periodic::PeriodicOptions::default();
    let p = gelcrawl::periodic::solve(&s, &opts, &|| false).unwrap();
    assert!(p.converged && p.cycle_residual <= p.tol, "{p:?}");
    let (p_cold, p_hot) = (p.cold_s.unwrap(), p.hot_s.unwrap());
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let diffs = [
        ("step", rel(p.step_m, step), STEP_RTOL),
        ("cycle", rel(p.period_s, duration), DURATION_RTOL),
        ("cold", rel(p_cold, cold), DURATION_RTOL),
        ("hot", rel(p_hot, hot), DURATION_RTOL),
    ];
    eprintln!("orbit against cycles 21-30 (relative): {diffs:?}");
    for (what, d, tol) in diffs {
        assert!(d <= tol, "{what}: {d:e} > {tol:e} (orbit {p:?})");
    }
    // the orbit's durations add up to its cycle, and the speed is step / cycle
    assert!((p_cold + p_hot - p.period_s).abs() <= 1e-9 * p.period_s);
    assert_eq!(p.speed_m_per_s, p.step_m / p.period_s);

    // the orbit's cycle ends at L0 to the event tolerance (L <= L0, the bracket's far side),
    // and the map is a deterministic function of its input: one more period from the orbit
    // repeats the solver's last image bit for bit
    let mut map = gelcrawl::periodic::map::PeriodMap::new(&s, p.shooting_cycle + 1);
    let out = map
        .apply(&p.orbit_lambda, p.shooting_cycle, &|| false)
        .unwrap();
    let miss = out.lambda.iter().sum::<f64>() * map.dx() - l0;
    let tol = SolverParameters::DEFAULT.event_time_tol;
    assert!(
        miss <= 0.0 && miss.abs() <= MAX_RATE * tol,
        "L - L0 = {miss:e} m"
    );
    assert_eq!(out.duration_s, p.period_s);
    assert_eq!((out.cold_s, out.hot_s), (p.cold_s, p.hot_s));
    // and it starts there too: the orbit is a fixed point to the solver's tolerance
    let start = p.orbit_lambda.iter().sum::<f64>() * map.dx();
    assert!((start - l0).abs() <= p.tol * l0, "{start} vs {l0}");
}

#[test]
fn run_periodic_reports_the_protocol_orbits_durations() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::gelcrawl_in(
        dir.path(),
        &[
            "run",
            "--periodic",
            "--json",
            "--set",
            "schedule.mode=protocol",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (cold, hot, period) = (
        j["cold_s"].as_f64().unwrap(),
        j["hot_s"].as_f64().unwrap(),
        j["period_s"].as_f64().unwrap(),
    );
    // an event-set cycle, not the nominal 2 + 6 min
    assert!(
        (cold + hot - period).abs() <= 1e-9 * period && period < 400.0,
        "{j}"
    );
    let o = common::gelcrawl_in(
        dir.path(),
        &["run", "--periodic", "--set", "schedule.mode=protocol"],
    );
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("cycle (protocol)"), "{text}");
    // without a lag the gel temperature is the bath's and not part of the state: no key
    assert!(j.get("gel_temperature_k").is_none(), "{j}");
    // with a lag the gel temperature at the return to L0 is part of the periodic state:
    // reported in the JSON (a kelvin value below the hot bath) and in the text
    let lagged = [
        "run",
        "--periodic",
        "--set",
        "schedule.mode=protocol",
        "--set",
        "kinetics.thermal_lag=10 s",
    ];
    let mut json = lagged.to_vec();
    json.push("--json");
    let o = common::gelcrawl_in(dir.path(), &json);
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let t0 = j["gel_temperature_k"].as_f64().unwrap();
    assert!(t0 < 315.15 && t0 > 295.15, "{j}");
    let o = common::gelcrawl_in(dir.path(), &lagged);
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("gel at cycle start") && text.contains("thermal lag 10 s"),
        "{text}"
    );
    // a phase ended at the guard is no part of the period map: schedule.on_timeout = "switch"
    // is refused there (bad input), naming the key, the value and the one accepted
    let o = common::gelcrawl_in(
        dir.path(),
        &[
            "run",
            "--periodic",
            "--set",
            "schedule.mode=protocol",
            "--set",
            "schedule.on_timeout=switch",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", common::stderr(&o));
    let e = common::stderr(&o);
    assert!(
        e.contains("schedule.on_timeout = \"switch\" is out of range for the periodic solver")
            && e.contains("expected \"fail\""),
        "{e}"
    );
}

#[test]
fn fixed_mode_reports_the_fixed_durations_and_step_over_period() {
    let s = common::scenario(&[]);
    let r = common::simulate(&s);
    let l0 = r.derived.reference_length_m;
    for (k, c) in r.cycles.iter().enumerate() {
        assert_eq!((c.cold_s, c.hot_s), (Some(120.0), Some(360.0)));
        assert!(!c.timed_out, "fixed mode has no guard");
        assert!((c.end_s - 480.0 * (k + 1) as f64).abs() <= 1e-9 * c.end_s);
        // the default gel ends its hot phase below L0 (docs/model.md §13): the minimum is the
        // cycle's end or before it, below L0
        assert!(c.min_length_m <= c.length_m && c.min_length_m < l0);
    }
    assert_eq!(r.period_s, 480.0);
    assert_eq!(r.speed_m_per_s, r.mean_step_steady_m.map(|x| x / 480.0));
}

/// Collects the samples' (t, phase, cycle, bath temperature) at a fixed interval.
struct Labels {
    dt: f64,
    seen: Vec<(f64, Phase, usize, f64)>,
}

impl gelcrawl::simulate::StepObserver for Labels {
    fn step(&mut self, _: &StepEvent) -> gelcrawl::Result<()> {
        Ok(())
    }
    fn sample_interval(&self) -> Option<f64> {
        Some(self.dt)
    }
    fn sample(&mut self, s: &gelcrawl::simulate::Sample) -> gelcrawl::Result<()> {
        self.seen
            .push((s.snapshot.t, s.phase, s.cycle, s.bath_temperature));
        Ok(())
    }
}

#[test]
fn samples_are_labelled_by_the_events_not_by_the_nominal_period() {
    // what the MCAP recorder and the ParaView series receive: under the protocol a sample
    // inside (cycle start, cold event) is cold, inside (cold event, return event) hot, with
    // the bath at the phase's temperature once its ramp is over; the nominal period (8 min)
    // would label most of them wrongly (the protocol's cycles last under 3 min)
    let s = common::scenario(&["schedule.mode=protocol", "schedule.cycles=3"]);
    let mut labels = Labels {
        dt: 2.0,
        seen: Vec::new(),
    };
    let r = gelcrawl::simulate::run(&s, &mut labels, &|| false).unwrap();
    let (cold_t, hot_t) = (295.15, 315.15);
    let mut start = 0.0;
    let mut checked = 0;
    for (k, c) in r.cycles.iter().enumerate() {
        let switch = start + c.cold_s.unwrap();
        for &(t, phase, cycle, bath) in &labels.seen {
            // away from the switches by more than the ramp (5 s) and a sample interval
            if t > start + 7.0 && t < switch - 1.0 {
                assert_eq!((phase, cycle), (Phase::Swell, k), "t = {t}");
                assert!((bath - cold_t).abs() < 1e-9, "t = {t}: {bath}");
                checked += 1;
            } else if t > switch + 7.0 && t < c.end_s - 1.0 {
                assert_eq!((phase, cycle), (Phase::Deswell, k), "t = {t}");
                assert!((bath - hot_t).abs() < 1e-9, "t = {t}: {bath}");
                checked += 1;
            }
        }
        start = c.end_s;
    }
    // no sample after the last return event, and most samples were checked
    let last = labels.seen.last().unwrap().0;
    assert!(last <= start * (1.0 + 1e-12), "{last} > {start}");
    assert!(
        checked * 10 >= labels.seen.len() * 7,
        "{checked} of {}",
        labels.seen.len()
    );
}

/// The gel temperature at the start of each cycle after the first (the return events) of a
/// protocol run, from the step at each cycle end.
fn run_with_cycle_start_gel(
    s: &gelcrawl::scenario::Scenario,
) -> (gelcrawl::simulate::RunResult, Vec<f64>) {
    let mut gel = Vec::new();
    let mut obs = |e: &StepEvent| -> gelcrawl::Result<()> {
        if let Some(c) = e.finished_cycle {
            // the step that ends a cycle ends exactly at its return event
            assert_eq!(e.snapshot.t, c.end_s);
            gel.push(e.gel_temperature);
        }
        Ok(())
    };
    let r = gelcrawl::simulate::run(s, &mut obs, &|| false).expect("run succeeds");
    (r, gel)
}

/// Under the protocol with a thermal lag the gel temperature at the cycle start (a return to
/// L0) is a component of the periodic state (docs/periodic.md, "The protocol's period map"):
/// the orbit's step, durations and gel temperature against a 40-cycle run's settled cycles
/// (the means of cycles 31-40, and the gel at the start of the last cold phase), for the
/// heat-diffusion lag of a bare cylinder (11 s) and a larger one (40 s).
///
/// At rtol 1e-7, not the default 1e-6: the orbit then converges to 100 rtol = 1e-5 in every
/// state coordinate, and with its dominant multiplier below 0.15 its start is within
/// 1e-5 / (1 - 0.15) of the fixed point, so the orbit's own error is well below the run's
/// cycle-to-cycle scatter and the lag-free test's tolerances apply (STEP_RTOL, DURATION_RTOL,
/// measured differences at most 2.9e-5 on the step and 5.5e-5 on the durations). At rtol 1e-6
/// the 40 s orbit stopped at a residual of 9.6e-5, just below its tolerance, and its cold
/// phase was 2.0e-4 from the run's, at DURATION_RTOL itself.
/// The gel temperature: the orbit's coordinate is converged to tol, which is tol times
/// `GelCoordinate::kelvin_per_unit` in kelvin (0.37 mK here); the direct multiplier of the gel
/// temperature is exp(-cycle / lag) < 0.02, so that bounds the orbit's error; measured
/// differences 2.6e-7 K (11 s) and 2.6e-5 K (40 s) at rtol 1e-6, below the run's own scatter.
#[test]
fn the_periodic_orbit_under_the_protocol_with_a_thermal_lag_is_the_long_runs_settled_cycle() {
    for lag in ["11 s", "40 s"] {
        let lag_set = format!("kinetics.thermal_lag={lag}");
        let s = common::scenario(&[
            "schedule.mode=protocol",
            "schedule.cycles=40",
            "numerics.rtol=1e-7",
            &lag_set,
        ]);
        let (run, gel) = run_with_cycle_start_gel(&s);
        assert_eq!(gel.len(), 40);
        let settled = &run.cycles[30..];
        let k = settled.len() as f64;
        let mean = |f: &dyn Fn(&gelcrawl::observe::CycleRecord) -> f64| {
            settled.iter().map(f).sum::<f64>() / k
        };
        let step = mean(&|c| c.step_m);
        let cold = mean(&|c| c.cold_s.unwrap());
        let hot = mean(&|c| c.hot_s.unwrap());
        let duration = (settled[settled.len() - 1].end_s - run.cycles[29].end_s) / k;
        // the gel temperature at the start of the run's last cold phase (the end of cycle 39)
        let gel_last = gel[38];

        let opts = gelcrawl::periodic::PeriodicOptions::default();
        let p = gelcrawl::periodic::solve(&s, &opts, &|| false).unwrap();
        let t0 = p
            .gel_temperature_k
            .expect("the gel temperature is part of the state");
        let map = gelcrawl::periodic::map::PeriodMap::new(&s, p.shooting_cycle + 1);
        let gel_tol = p.tol * map.gel_coordinate().unwrap().kelvin_per_unit;
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let diffs = [
            ("step", rel(p.step_m, step), STEP_RTOL),
            ("cycle", rel(p.period_s, duration), DURATION_RTOL),
            ("cold", rel(p.cold_s.unwrap(), cold), DURATION_RTOL),
            ("hot", rel(p.hot_s.unwrap(), hot), DURATION_RTOL),
            ("gel [K]", (t0 - gel_last).abs(), gel_tol),
        ];
        eprintln!(
            "lag {lag}: orbit against cycles 31-40: {diffs:?}; T_gel0 {t0} K vs {gel_last} K, \
             scatter of the run's last 10: {:e} K; multipliers {:?}; {} integrations, \
             residual {:e}",
            gel[29..]
                .iter()
                .fold(0.0f64, |m, g| m.max((g - gel_last).abs())),
            p.multipliers,
            p.period_integrations,
            p.cycle_residual
        );
        assert!(p.converged && p.cycle_residual <= p.tol, "{p:?}");
        for (what, d, tol) in diffs {
            assert!(d <= tol, "lag {lag}, {what}: {d:e} > {tol:e} (orbit {p:?})");
        }
        // the gel is still warming at the return (below the hot bath), more so for the larger
        // lag; the multipliers are reported as without a lag: an isolated, contracting orbit
        let below = 315.15 - t0;
        assert!(below > 0.0 && below < 20.0, "{t0}");
        assert_eq!(p.reading, gelcrawl::periodic::Reading::Isolated, "{p:?}");
        let mu = p.multipliers.first().expect("a multiplier");
        assert!(mu.modulus > 0.0 && mu.modulus < 1.0, "{mu:?}");
        // one more period from the orbit's state (its stretches and its gel temperature)
        // repeats the solver's image: the state fed back is the state reported (to the
        // round-off of the temperature's coordinate, which may move the adaptive steps; 1e-9
        // of the cycle is a thousandth of the event tolerance)
        let mut map = map;
        let out = map
            .apply(
                &map.state(&p.orbit_lambda, p.gel_temperature_k),
                p.shooting_cycle,
                &|| false,
            )
            .unwrap();
        assert!(
            (out.duration_s - p.period_s).abs() <= 1e-9 * p.period_s,
            "{out:?}"
        );
        assert!((out.gel_k.unwrap() - t0).abs() <= gel_tol, "{out:?}");
        // and the temperature is fed in: the same stretches with the gel at the cold bath's
        // temperature (swelling from the start) run another cycle, by far more than the
        // round-off above
        let cold_gel = map
            .apply(
                &map.state(&p.orbit_lambda, Some(295.15)),
                p.shooting_cycle,
                &|| false,
            )
            .unwrap();
        assert!(
            (cold_gel.duration_s - p.period_s).abs() > 1e-3 * p.period_s,
            "{cold_gel:?}"
        );
    }
}

#[test]
fn the_lagged_protocol_orbits_multipliers_match_its_dense_monodromy_at_n25() {
    // the period map's state is the 25 stretches and the gel temperature's coordinate: the
    // dense monodromy matrix (26 + 1 period integrations) has a column and a row for it, and
    // the Krylov (Anderson) multipliers are its eigenvalues as in fixed mode
    // (tests/periodic.rs, krylov_multipliers_match_the_dense_monodromy_at_n25, the same
    // tolerances: the difference quotients' error plus the Ritz residual)
    let s = common::scenario(&[
        "schedule.mode=protocol",
        "kinetics.thermal_lag=40 s",
        "numerics.elements=25",
        "numerics.rtol=1e-9",
    ]);
    let opts = gelcrawl::periodic::PeriodicOptions::default();
    let r = gelcrawl::periodic::solve(&s, &opts, &|| false).unwrap();
    assert!(r.converged, "{:?}", r.fallback_reason);
    let m = gelcrawl::periodic::dense_monodromy(&s, &r, &|| false).unwrap();
    assert_eq!(m.nrows(), 26);
    let dense = common::eigenvalues_by_modulus(&m);
    let gel_column: Vec<f64> = (0..26).map(|i| m[(i, 25)]).collect();
    eprintln!(
        "dense eigenvalues {:?}; Krylov {:?}; gel column {gel_column:?}; gel row {:?}",
        &dense[..4],
        r.multipliers,
        (0..26).map(|j| m[(25, j)]).collect::<Vec<_>>()
    );
    let k = r.multipliers[0];
    let d = dense[0];
    let tol = 5e-3 + k.ritz_residual;
    assert!(
        (k.modulus - d.0.hypot(d.1)).abs() < tol,
        "dominant multiplier: Krylov {} vs dense {d:?} (tol {tol})",
        k.modulus
    );
    for z in &dense {
        let modulus = z.0.hypot(z.1);
        assert!(modulus.is_finite() && modulus < 1.0, "{z:?}");
    }
}
