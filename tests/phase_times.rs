//! `cycles[].swell_time_s` and `deswell_time_s` (docs/model.md §8, "Swell and deswell times"):
//! a free gel under the relaxation law times its phases as tau ln 10.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;
mod common;
use common::scenario;

use gelcrawl::scenario::FrictionLaw;
use gelcrawl::simulate::{StepEvent, run};

/// The swell and deswell times of the second cycle of a frictionless gel (every slice free,
/// tests/physics.rs) under long phases (20 tau each), no ramp and no lag, with `chi_hot`
/// (near 0.263 the hot equilibrium at 42 degC is the cold one at 22 degC: the osmotic pressure
/// scales with kT, so the swing is set by chi_hot - 0.263; `gelcrawl check` prints both).
fn free_gel_times(chi_hot: f64) -> (f64, f64, f64) {
    let mut s = scenario(&[
        "schedule.cycles=2",
        "schedule.t_ramp=0",
        "schedule.t_cold=800 s",
        "schedule.t_hot=2400 s",
        "numerics.elements=20",
        "numerics.rtol=1e-8",
        &format!("material.chi_hot={chi_hot}"),
    ]);
    // the library builds a frictionless model although scenario files must have mu_plus > 0
    s.friction.law = FrictionLaw::Explicit {
        mu_plus: 0.0,
        mu_minus: 0.0,
    };
    let mut obs = |_: &StepEvent| -> gelcrawl::Result<()> { Ok(()) };
    let r = run(&s, &mut obs, &|| false).unwrap();
    let c = &r.cycles[1];
    // the strain swing between the hot and the cold state (the strain stays uniform), the
    // linearisation's small parameter
    let swing = c.eps_max - (c.min_length_m / r.derived.reference_length_m - 1.0);
    (c.swell_time_s.unwrap(), c.deswell_time_s.unwrap(), swing)
}

/// Near its equilibrium a free slice relaxes as exp(-t/tau) (docs/model.md §5: the
/// linearisation at phi_S gives tau exactly), so 0.9 of the rise is reached at tau ln 10 =
/// 92.1 s cold (tau_swell = 40 s). Away from phi_S the local time is tau K_ref / K(phi, T), so
/// the swell time differs from tau ln 10 at first order in the swing: the test asserts the
/// relative error is below 1e-3 at a swing of 1e-2 (measured 3.7e-4) and halves, within 20 %,
/// with the swing (first order, so its limit is tau ln 10). The deswell time's limit is
/// tau_deswell K_ref / K(phi_S, T_hot) ln 10, not tau_deswell ln 10: K_ref is taken cold and
/// the osmotic stiffness scales with kT (§5); the two swings extrapolate to -0.4 %, so the
/// deswell time is asserted within 1 % of 276.3 s.
#[test]
fn a_free_gel_swells_and_deswells_in_tau_ln_10() {
    let ln10 = std::f64::consts::LN_10;
    let (swell_ref, deswell_ref) = (40.0 * ln10, 120.0 * ln10);
    let (s1, d1, w1) = free_gel_times(0.2702);
    let (s2, d2, w2) = free_gel_times(0.2664);
    let e = |t: f64, r: f64| (t - r) / r;
    let (es1, ed1, es2, ed2) = (
        e(s1, swell_ref),
        e(d1, deswell_ref),
        e(s2, swell_ref),
        e(d2, deswell_ref),
    );
    eprintln!("swing {w1:.3e}: swell {s1} ({es1:.3e}), deswell {d1} ({ed1:.3e})");
    eprintln!("swing {w2:.3e}: swell {s2} ({es2:.3e}), deswell {d2} ({ed2:.3e})");
    assert!((0.008..0.012).contains(&w1) && (0.004..0.006).contains(&w2));
    assert!(es1.abs() < 1e-3 && es2.abs() < 1e-3);
    let ratio = (es1 / es2) / (w1 / w2);
    assert!(
        (ratio - 1.0).abs() < 0.2,
        "error not first order in the swing: {es1:e} / {es2:e} at swings {w1:e} / {w2:e}"
    );
    assert!(ed1.abs() < 1e-2 && ed2.abs() < 1e-2);
}
