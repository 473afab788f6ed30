//! `kinetics.heat = "conduction"` (docs/model.md §4, "Heat conduction") through the command
//! line: bad input named with key, value and range; the periodic solver's refusal under the
//! protocol; a conducting gel lags the bath by its slowest mode. The modal solution itself is
//! checked in src/heat.rs (the series solution, the lag limit, second-order convergence).

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;
mod common;
use common::{scenario, stderr};

use gelcrawl::physics::Physics;

fn refused(args: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let o = common::gelcrawl_in(dir.path(), args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: {err:?} lacks {n:?}");
    }
}

#[test]
fn bad_conduction_input_is_named_with_its_range() {
    for (key, value, range) in [
        ("kinetics.wall_thickness", "0", "must be > 0 m"),
        ("kinetics.wall_conductivity", "-0.2", "must be > 0 W/m/K"),
        ("kinetics.bath_h", "0", "must be > 0 W/m^2/K"),
        ("kinetics.gel_heat_capacity", "0", "must be > 0 J/m^3/K"),
    ] {
        let set = format!("{key}={value}");
        refused(
            &[
                "run",
                "-q",
                "--set",
                "kinetics.heat=conduction",
                "--set",
                &set,
            ],
            &[key, value, range],
        );
    }
    refused(
        &[
            "run",
            "-q",
            "--set",
            "kinetics.heat=conduction",
            "--set",
            "kinetics.thermal_lag=5 s",
        ],
        &["kinetics.thermal_lag = 5 s", "must be 0 s"],
    );
    refused(
        &["run", "-q", "--set", "kinetics.bath_h=100"],
        &["bath_h", "heat = \"conduction\""],
    );
    refused(
        &[
            "run",
            "--periodic",
            "-q",
            "--set",
            "kinetics.heat=conduction",
            "--set",
            "schedule.mode=protocol",
        ],
        &["kinetics.heat = \"conduction\"", "periodic", "protocol"],
    );
}

/// The gel's mean temperature through the first cold phase (20 min): a conducting
/// gel trails the bath, and after a few slowest-mode times it has reached it (within the
/// modes' exp(-t / tau_1) tail); without conduction it is the bath's at every instant.
#[test]
fn a_conducting_gel_trails_the_bath_by_its_slowest_mode() {
    let lag = Physics::new(&scenario(&[]));
    // a cold phase long enough for the gel to arrive
    let heat = Physics::new(&scenario(&[
        "kinetics.heat=conduction",
        "schedule.t_cold=20 min",
        "schedule.t_hot=20 min",
    ]));
    let sched = &heat.schedule;
    let tau1 = gelcrawl::heat::slowest_time(&heat.scenario().kinetics, heat.geom().channel_radius);
    // 64 s with the default printed wall (docs/model.md §4)
    assert!((60.0..70.0).contains(&tau1), "{tau1}");
    let (cold, hot) = (heat.temp_cold, heat.temp_hot);
    for t in [1.0, 5.0, 30.0, 60.0] {
        assert_eq!(lag.schedule.gel(t), lag.schedule.bath(t));
        let g = sched.gel(t);
        assert!(g > sched.bath(t) && g < hot, "t = {t}: gel {g}");
    }
    // after 6 slowest times the gel is within a few exp(-6) of the swing from the bath
    let t = 5.0 + 6.0 * tau1;
    let left = (sched.gel(t) - cold) / (hot - cold);
    assert!(left > 0.0 && left < 4.0 * (-6.0f64).exp(), "{left:e}");
}
