//! The one trajectory type (src/trajectory.rs): the samples a recording streams to disk equal,
//! bit for bit, the trajectory an in-memory user collects from the same run, and a sample
//! exactly at a cycle end is labelled as the cycle that ends there (its cycle, its phase, its
//! step as the last step), by the step loop's sampler, before any sink sees it.

use gelcrawl::record::read::{ReadOptions, read_file};
use gelcrawl::record::{RecordConfig, record_run};
use gelcrawl::scenario::Scenario;
use gelcrawl::simulate::{RunResult, StepEvent};
use gelcrawl::trajectory::{Sampled, Trajectory};

/// The default scenario, two cycles at N = 40, sampled 40 times per period (so that samples
/// fall exactly on both cycle ends).
fn scenario() -> Scenario {
    let mut s = Scenario::embedded_default();
    s.schedule.cycles = 2;
    s.numerics.elements = 40;
    s.output.sample_interval = s.schedule.period() / 40.0;
    s
}

/// Records `s` to an MCAP file while collecting the recording's samples in memory; returns
/// the run, the collected trajectory and the one read back from the file.
fn streamed_and_collected(s: &Scenario) -> (RunResult, Trajectory, Trajectory) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut no_steps = |_: &StepEvent| -> gelcrawl::Result<()> { Ok(()) };
    let mut collect = Sampled {
        interval: s.output.sample_interval,
        sink: Trajectory::new(true),
        steps: &mut no_steps,
    };
    let cfg = RecordConfig {
        command_line: "test".into(),
        scenario_file_name: "s.toml".into(),
    };
    let (run, _) = record_run(s, &cfg, &path, &mut collect, &|| false).expect("records");
    let rec = read_file(&path, ReadOptions { profiles: true }).expect("reads back");
    let streamed = rec.trajectory().expect("pairs states and profiles");
    (run, collect.sink, streamed)
}

#[test]
fn streamed_samples_equal_the_collected_trajectory() {
    let s = scenario();
    let (_, collected, streamed) = streamed_and_collected(&s);
    let expected = gelcrawl::record::expected_samples(s.duration(), s.output.sample_interval);
    assert_eq!(collected.len() as u64, expected);
    assert_eq!(streamed.len(), collected.len());
    assert_eq!((streamed.nodes, streamed.elements), (41, 40));
    // every field but the cross-sections (not recorded), exactly: JSON round-trips f64
    macro_rules! same {
        ($($f:ident),*) => {$(
            assert_eq!(streamed.$f.len(), collected.$f.len(), stringify!($f));
            assert!(streamed.$f == collected.$f, "{} differs", stringify!($f));
        )*};
    }
    same!(
        reference_x_m,
        element_x_m,
        time_s,
        cycle,
        phase,
        cycles_finished,
        last_step_m,
        bath_temperature_k,
        gel_temperature_k,
        back_m,
        centre_m,
        front_m,
        length_m,
        anchor_points,
        anchor_start,
        phase_anchor,
        x_m,
        velocity_m_s,
        stuck,
        wall_shear_pa,
        strain,
        phi,
        axial_stress_pa,
        normal_pressure_pa
    );
    assert_eq!(collected.x_m.len(), collected.len() * 41);
    assert_eq!(collected.area_m2.len(), collected.len() * 40);
    assert_eq!(collected.anchor_start.len(), collected.len() + 1);
}

#[test]
fn a_sample_at_a_cycle_end_belongs_to_the_cycle_that_ends() {
    let s = scenario();
    let (run, tr, _) = streamed_and_collected(&s);
    let period = s.schedule.period();
    assert_eq!(run.cycles.len(), 2);
    for (j, c) in run.cycles.iter().enumerate() {
        let t_end = (j + 1) as f64 * period;
        let k = tr
            .time_s
            .iter()
            .position(|&t| t == t_end)
            .unwrap_or_else(|| panic!("no sample at the end of cycle {}", j + 1));
        // the cycle that ends, in the phase the cycle ended in (the one before it), with that
        // cycle's step as the last step: the schedule alone would say the next cycle's start
        assert_eq!(tr.cycle[k], j, "cycle of the sample at t = {t_end}");
        assert_eq!(tr.phase[k], tr.phase[k - 1], "phase at t = {t_end}");
        assert_eq!(tr.cycles_finished[k], c.index);
        assert_eq!(tr.last_step_m[k], Some(c.step_m));
        // the sample before it: still the cycle, with the previous cycle's step
        assert_eq!(tr.cycle[k - 1], j);
        assert_eq!(tr.cycles_finished[k - 1], j);
        if k + 1 < tr.len() {
            assert_eq!(tr.cycle[k + 1], j + 1);
            assert_eq!(tr.cycles_finished[k + 1], c.index);
            assert_ne!(
                tr.phase[k + 1],
                tr.phase[k],
                "the next cycle starts in the other phase"
            );
        }
    }
}
