//! The step per cycle against the ratchet design s/w, from the library alone (no CLI): the
//! embedded default scenario (the paper's c = 0.67 experiment) with `--set`-style overrides,
//! simulated: the steady step and whether friction locks the particle (docs/model.md §8).
//!
//! Run with `cargo run --release --example steps_vs_ratchet`.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use gelcrawl::scenario::{self, Scenario};
use gelcrawl::simulate::{self, StepEvent};

fn scenario_with(s_over_w: f64) -> Scenario {
    let overrides = [
        format!("friction.s_over_w={s_over_w}"),
        // a coarse grid and four cycles: enough for a steady step, fast for an example
        "numerics.elements=40".to_string(),
        "schedule.cycles=4".to_string(),
    ];
    scenario::load(None, &overrides)
        .expect("the overrides are valid")
        .scenario
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("s/w   steady step [cm/cycle]  speed [cm/min]  locked");
    for s_over_w in [0.2, 0.3, 0.4, 0.5] {
        let s = scenario_with(s_over_w);
        // no progress to follow and no interruption: a no-op observer and a stop that never fires
        let mut observer = |_: &StepEvent| -> gelcrawl::Result<()> { Ok(()) };
        let run = simulate::run(&s, &mut observer, &|| false)?;
        // SI inside; reported in cm and minutes
        let show =
            |x: Option<f64>, scale: f64| x.map_or("-".into(), |x| format!("{:.4}", x * scale));
        println!(
            "{s_over_w:<5} {:>22}  {:>14}  {}",
            show(run.mean_step_steady_m, 100.0),
            show(run.speed_m_per_s, 6000.0),
            if run.locked { "yes" } else { "no" }
        );
    }
    Ok(())
}
