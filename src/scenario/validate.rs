//! Physical range checks on a resolved [`Scenario`].
//!
//! [`validate`] reports the first violation, in file order (geometry, material, kinetics,
//! friction, schedule, numerics, output), as [`ScenarioError::Invalid`] naming the dotted key,
//! its value in SI units and the accepted range. Conditions that are legal but questionable (for
//! example a channel narrower than the dry radius, c = 1 in the paper) are not errors here.

use super::error::{ScenarioError, with_unit};
pub use super::error::{fmt_approx, fmt_num};
use super::schema::{self, KEYS};
pub use super::schema::{
    CYCLES_RANGE, ELEMENTS_RANGE, LUBRICATION_GAP_RANGE, LUBRICATION_VISCOSITY_RANGE, MAX_ATOL,
    MAX_CONFINEMENT, MAX_FRICTION, MAX_STEPS_RANGE, TEMPERATURE_RANGE, check_count,
};
use super::{ChiLaw, Confinement, FrictionLaw, Scenario, Waveform};
// plain-number formulas (these modules do not import the scenario types: no import cycle)
use crate::friction::{ratchet_coefficients, ratchet_max_s_over_w};

/// The declared range check of key `k` ([`schema::Check`]: the declared bounds and message, or
/// the key's own message); a key the scenario does not use, or one checked with other keys
/// below, passes.
pub fn check_declared(s: &Scenario, k: &schema::Key) -> Result<(), ScenarioError> {
    let (Some(r), Some(schema::Value::Number(x))) = (k.range, (k.get)(s)) else {
        return Ok(());
    };
    match r.check {
        schema::Check::Declared => r.check(&k.dotted(), x, k.unit),
        schema::Check::Own(message) => match message(x) {
            Some(range) => Err(invalid(&k.dotted(), x, k.unit, range)),
            None => Ok(()),
        },
        schema::Check::WithOtherKeys => Ok(()),
    }
}

/// The checks of every key of `section`, in file order: a count's whole-number range, the
/// declared range ([`check_declared`]), then `after(key)`, the checks between keys that
/// complete that key's.
fn section(
    s: &Scenario,
    section: &str,
    after: impl Fn(&str) -> Result<(), ScenarioError>,
) -> Result<(), ScenarioError> {
    for k in KEYS.iter().filter(|k| k.section == section) {
        if let (schema::Kind::Count { min, max }, Some(v)) = (k.kind, (k.get)(s)) {
            check_count(&k.dotted(), v.number(), min, max)?;
        }
        check_declared(s, k)?;
        after(k.name)?;
    }
    Ok(())
}

fn invalid(field: &str, x: f64, unit: &str, range: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.to_string(),
        value: with_unit(x, unit),
        range: range.into(),
    }
}

fn finite(field: &str, x: f64, unit: &str) -> Result<(), ScenarioError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, x, unit, "must be a finite number"))
    }
}

/// An absolute temperature of a table row (the keys' own is declared with them).
fn temperature(field: &str, t: f64) -> Result<(), ScenarioError> {
    match schema::temperature_message(t) {
        Some(range) => Err(invalid(field, t, "K", range)),
        None => Ok(()),
    }
}

/// Checks every physical range; returns the first violation.
pub fn validate(s: &Scenario) -> Result<(), ScenarioError> {
    geometry(s)?;
    material(s)?;
    kinetics(s)?;
    friction(s)?;
    schedule(s)?;
    numerics(s)?;
    output(s)?;
    derived(s)
}

/// Accepted reference length L0 [m] (eq. 3.9): from a nanometre to a kilometre. Every input
/// can be in range while L0 = L_d R (1+c)^3 / R_d overflows (L_d = 1e308 m gives inf) or leaves
/// anything a gel is (the paper's particle: 3.97 cm).
pub const REFERENCE_LENGTH_RANGE: (f64, f64) = (1e-9, 1e3);

/// Quantities derived from inputs that are each in range can still overflow or vanish
/// (docs/model.md §1, §5, §10): the reference length L0, the swollen equilibrium phi_S and its
/// strain eps_S, the stiffness K_ref and the friction coefficients zeta = tau K_ref. Each must
/// be finite (and positive where it is a scale); the error names the input that set it, found
/// by [`culprit`] (the input whose default repairs the quantity), not a fixed key.
fn derived(s: &Scenario) -> Result<(), ScenarioError> {
    let p = crate::physics::Physics::new(s);
    let l0 = p.geom().reference_length;
    let (lo, hi) = REFERENCE_LENGTH_RANGE;
    let l0_bad = |s: &Scenario| {
        let l0 = crate::physics::Physics::new(s).geom().reference_length;
        !(l0.is_finite() && (lo..=hi).contains(&l0))
    };
    if l0_bad(s) {
        let c = culprit(s, GEOMETRY_INPUTS, &l0_bad);
        return Err(invalid(
            c.key,
            (c.value)(s).unwrap_or(f64::NAN),
            c.unit,
            format!(
                "it gives the reference length L0 = {} m (eq. 3.9), which must be in [{}, {}]",
                fmt_approx(l0),
                with_unit(lo, "m"),
                with_unit(hi, "m")
            ),
        ));
    }
    let eps_s = p.eps_swollen();
    let swollen_bad = |s: &Scenario| {
        let p = crate::physics::Physics::new(s);
        !(p.phi_s > 0.0 && p.phi_s < 1.0 && p.eps_swollen().is_finite())
    };
    if swollen_bad(s) {
        let c = culprit(s, MATERIAL_INPUTS, &swollen_bad);
        return Err(invalid(
            c.key,
            (c.value)(s).unwrap_or(f64::NAN),
            c.unit,
            format!(
                "the material gives no finite swollen equilibrium (phi_S = {}, eps_S = {})",
                fmt_num(p.phi_s),
                fmt_num(eps_s)
            ),
        ));
    }
    let stiffness_bad = |s: &Scenario| {
        let k = crate::physics::Physics::new(s).k_ref;
        !(k.is_finite() && k > 0.0)
    };
    if stiffness_bad(s) {
        let c = culprit(s, MATERIAL_INPUTS, &stiffness_bad);
        return Err(invalid(
            c.key,
            (c.value)(s).unwrap_or(f64::NAN),
            c.unit,
            format!(
                "the material gives the reference stiffness K_ref = {} (docs/model.md §5), \
                 which must be finite and > 0",
                with_unit(p.k_ref, "Pa")
            ),
        ));
    }
    // tau(T) blends both times, so an extreme one spoils the other phase too: the larger is
    // named, with the other
    let k = &s.kinetics;
    let (field, tau, other, other_tau) = if k.tau_swell >= k.tau_deswell {
        (
            "kinetics.tau_swell",
            k.tau_swell,
            "tau_deswell",
            k.tau_deswell,
        )
    } else {
        (
            "kinetics.tau_deswell",
            k.tau_deswell,
            "tau_swell",
            k.tau_swell,
        )
    };
    for temperature in [p.temp_cold, p.temp_hot] {
        let zeta = p.tau(temperature) * p.k_ref;
        if !(zeta.is_finite() && zeta > 0.0) {
            return Err(invalid(
                field,
                tau,
                "s",
                format!(
                    "with kinetics.{other} = {} it gives the poroelastic friction \
                     zeta = tau K_ref = {} at {} (docs/model.md §5), which must be finite and > 0",
                    with_unit(other_tau, "s"),
                    with_unit(zeta, "Pa s"),
                    with_unit(temperature, "K")
                ),
            ));
        }
    }
    Ok(())
}

/// A scenario input a derived quantity depends on: its dotted key, SI unit, value (None when the
/// scenario does not use the key, e.g. a chi coefficient of the other law) and how to put back
/// the value of a reference scenario.
struct Input {
    key: &'static str,
    unit: &'static str,
    value: fn(&Scenario) -> Option<f64>,
    reset: fn(&mut Scenario, &Scenario),
}

/// The inputs of L0 = L_d R_0 (1+c)^3 / R_d (eq. 3.9), the key named when nothing decides first.
const GEOMETRY_INPUTS: &[Input] = &[
    Input {
        key: "geometry.dry_length",
        unit: "m",
        value: |s| Some(s.geometry.dry_length),
        reset: |s, r| s.geometry.dry_length = r.geometry.dry_length,
    },
    Input {
        key: "geometry.dry_radius",
        unit: "m",
        value: |s| Some(s.geometry.dry_radius),
        reset: |s, r| s.geometry.dry_radius = r.geometry.dry_radius,
    },
    Input {
        key: "geometry.reference_radius",
        unit: "m",
        value: |s| Some(s.geometry.reference_radius),
        reset: |s, r| s.geometry.reference_radius = r.geometry.reference_radius,
    },
    Input {
        key: "geometry.confinement",
        unit: "",
        value: |s| match s.geometry.confinement {
            Confinement::Ratio(c) => Some(c),
            Confinement::ChannelRadius(_) => None,
        },
        reset: |s, r| s.geometry.confinement = r.geometry.confinement,
    },
    Input {
        key: "geometry.channel_radius",
        unit: "m",
        value: |s| match s.geometry.confinement {
            Confinement::ChannelRadius(r) => Some(r),
            Confinement::Ratio(_) => None,
        },
        reset: |s, r| s.geometry.confinement = r.geometry.confinement,
    },
];

/// The inputs of the swollen equilibrium phi_S and the stiffness K_ref (docs/model.md §3, §5).
const MATERIAL_INPUTS: &[Input] = &[
    Input {
        key: "material.shear_modulus",
        unit: "Pa",
        value: |s| Some(s.material.shear_modulus),
        reset: |s, r| s.material.shear_modulus = r.material.shear_modulus,
    },
    Input {
        key: "material.solvent_volume",
        unit: "m^3",
        value: |s| Some(s.material.solvent_volume),
        reset: |s, r| s.material.solvent_volume = r.material.solvent_volume,
    },
    Input {
        key: "material.chi_cold",
        unit: "",
        value: |s| match s.material.chi_law {
            ChiLaw::TwoState { chi_cold, .. } => Some(chi_cold),
            ChiLaw::Afroze { .. } => None,
        },
        reset: |s, r| {
            if let (ChiLaw::TwoState { chi_cold, .. }, ChiLaw::TwoState { chi_cold: d, .. }) =
                (&mut s.material.chi_law, &r.material.chi_law)
            {
                *chi_cold = *d;
            }
        },
    },
    Input {
        key: "material.chi_hot",
        unit: "",
        value: |s| match s.material.chi_law {
            ChiLaw::TwoState { chi_hot, .. } => Some(chi_hot),
            ChiLaw::Afroze { .. } => None,
        },
        reset: |s, r| {
            if let (ChiLaw::TwoState { chi_hot, .. }, ChiLaw::TwoState { chi_hot: d, .. }) =
                (&mut s.material.chi_law, &r.material.chi_law)
            {
                *chi_hot = *d;
            }
        },
    },
    Input {
        key: "material.afroze_a0",
        unit: "",
        value: |s| match s.material.chi_law {
            ChiLaw::Afroze { a0, .. } => Some(a0),
            ChiLaw::TwoState { .. } => None,
        },
        reset: |s, r| {
            if let (ChiLaw::Afroze { a0, .. }, ChiLaw::Afroze { a0: d, .. }) =
                (&mut s.material.chi_law, &r.material.chi_law)
            {
                *a0 = *d;
            }
        },
    },
    Input {
        key: "material.afroze_b0",
        unit: "1/K",
        value: |s| match s.material.chi_law {
            ChiLaw::Afroze { b0, .. } => Some(b0),
            ChiLaw::TwoState { .. } => None,
        },
        reset: |s, r| {
            if let (ChiLaw::Afroze { b0, .. }, ChiLaw::Afroze { b0: d, .. }) =
                (&mut s.material.chi_law, &r.material.chi_law)
            {
                *b0 = *d;
            }
        },
    },
    Input {
        key: "material.afroze_a1",
        unit: "",
        value: |s| match s.material.chi_law {
            ChiLaw::Afroze { a1, .. } => Some(a1),
            ChiLaw::TwoState { .. } => None,
        },
        reset: |s, r| {
            if let (ChiLaw::Afroze { a1, .. }, ChiLaw::Afroze { a1: d, .. }) =
                (&mut s.material.chi_law, &r.material.chi_law)
            {
                *a1 = *d;
            }
        },
    },
    Input {
        key: "material.afroze_b1",
        unit: "1/K",
        value: |s| match s.material.chi_law {
            ChiLaw::Afroze { b1, .. } => Some(b1),
            ChiLaw::TwoState { .. } => None,
        },
        reset: |s, r| {
            if let (ChiLaw::Afroze { b1, .. }, ChiLaw::Afroze { b1: d, .. }) =
                (&mut s.material.chi_law, &r.material.chi_law)
            {
                *b1 = *d;
            }
        },
    },
    Input {
        key: "material.lcst",
        unit: "K",
        value: |s| Some(s.material.lcst),
        reset: |s, r| s.material.lcst = r.material.lcst,
    },
    Input {
        key: "material.transition_width",
        unit: "K",
        value: |s| Some(s.material.transition_width),
        reset: |s, r| s.material.transition_width = r.material.transition_width,
    },
];

/// The default scenario with the same chi law as `s` (so that every input of `s` has a default).
fn reference_for(s: &Scenario) -> Option<Scenario> {
    let law = match s.material.chi_law {
        ChiLaw::TwoState { .. } => "two-state",
        ChiLaw::Afroze { .. } => "afroze",
    };
    let mut given = schema::Given::default();
    given.insert(schema::key("material", "chi_law")?, law.into());
    schema::resolve(&given).ok()
}

/// The input to blame for a derived quantity that `bad` finds out of range: the first of
/// `inputs` that, put back to its default with every other input kept, repairs the quantity.
/// When no single input does (several are extreme together), the first input in use.
fn culprit(
    s: &Scenario,
    inputs: &'static [Input],
    bad: &dyn Fn(&Scenario) -> bool,
) -> &'static Input {
    let in_use = || inputs.iter().filter(|i| (i.value)(s).is_some());
    if let Some(r) = reference_for(s) {
        for input in in_use() {
            if (input.value)(s) == (input.value)(&r) {
                continue;
            }
            let mut t = s.clone();
            (input.reset)(&mut t, &r);
            if !bad(&t) {
                return input;
            }
        }
    }
    in_use().next().unwrap_or(&inputs[0])
}

fn geometry(s: &Scenario) -> Result<(), ScenarioError> {
    let g = &s.geometry;
    section(s, "geometry", |name| match (name, g.confinement) {
        ("reference_radius", _) if g.dry_radius >= g.reference_radius => Err(invalid(
            "geometry.dry_radius",
            g.dry_radius,
            "m",
            format!(
                "must be < geometry.reference_radius = {} (the reference state is the freely \
                 swollen gel, so R_d >= R_0 is unphysical)",
                with_unit(g.reference_radius, "m")
            ),
        )),
        ("channel_radius", Confinement::ChannelRadius(r)) if r > g.reference_radius => {
            Err(invalid(
                "geometry.channel_radius",
                r,
                "m",
                format!(
                    "must be <= geometry.reference_radius = {} (a wider channel means \
                     c = R_0/R - 1 < 0, not supported in v1: the gel would start out of \
                     contact with the channel wall)",
                    with_unit(g.reference_radius, "m")
                ),
            ))
        }
        ("channel_radius", Confinement::ChannelRadius(r))
            if r < g.reference_radius / (1.0 + MAX_CONFINEMENT) =>
        {
            Err(invalid(
                "geometry.channel_radius",
                r,
                "m",
                format!(
                    "must be >= R_0/{} = {} m (confinement c = R_0/R - 1 must be <= \
                     {MAX_CONFINEMENT})",
                    1.0 + MAX_CONFINEMENT,
                    fmt_approx(g.reference_radius / (1.0 + MAX_CONFINEMENT))
                ),
            ))
        }
        _ => Ok(()),
    })
}

fn material(s: &Scenario) -> Result<(), ScenarioError> {
    section(s, "material", |_| Ok(()))
}

fn kinetics(s: &Scenario) -> Result<(), ScenarioError> {
    let k = &s.kinetics;
    section(s, "kinetics", |name| {
        if name == "heat" && k.conduction.is_some() && k.thermal_lag != 0.0 {
            // the conduction modes replace the lag: both set is a contradiction
            return Err(invalid(
                "kinetics.thermal_lag",
                k.thermal_lag,
                "s",
                "must be 0 s with kinetics.heat = \"conduction\", whose modes replace the lag \
                 (docs/model.md §4)"
                    .to_string(),
            ));
        }
        Ok(())
    })
}

fn friction(s: &Scenario) -> Result<(), ScenarioError> {
    let f = &s.friction;
    section(s, "friction", |name| {
        match (name, f.law) {
            (
                "s_over_w",
                FrictionLaw::Ratchet {
                    mu_inf,
                    mu_bar,
                    b,
                    c0,
                    s_over_w,
                },
            ) => ratchet_mu_plus(s, mu_inf, mu_bar, b, c0, s_over_w)?,
            ("lubrication_viscosity", _)
                if f.stick == super::StickLaw::Exact && f.lubrication_viscosity <= 0.0 =>
            {
                // without the drag a fully sliding chain has a singular Hessian
                // (docs/friction.md)
                return Err(invalid(
                    "friction.lubrication_viscosity",
                    f.lubrication_viscosity,
                    "Pa s",
                    "must be > 0 Pa s with friction.stick = \"exact\" (the lubrication drag \
                     keeps the velocity problem strictly convex), or set friction.stick = \
                     \"regularised\"",
                ));
            }
            _ => {}
        }
        Ok(())
    })
}

/// mu_plus from eqs. (4.1)-(4.2) must be > 0; names the key to change and its admissible range.
fn ratchet_mu_plus(
    s: &Scenario,
    mu_inf: f64,
    mu_bar: f64,
    b: f64,
    c0: f64,
    s_over_w: f64,
) -> Result<(), ScenarioError> {
    let c = s.geometry.confinement_ratio();
    let (mu_plus, _) = ratchet_coefficients(mu_inf, mu_bar, b, c0, s_over_w, c);
    if mu_plus.is_finite() && mu_plus > 0.0 {
        return Ok(());
    }
    let decay = (-c / c0).exp();
    let context = format!(
        "it gives mu_plus = {} <= 0 at confinement c = {} (eqs. 4.1-4.2 with mu_inf = {}, \
         mu_bar = {}, b = {}, c0 = {})",
        fmt_approx(mu_plus),
        fmt_approx(c),
        fmt_num(mu_inf),
        fmt_num(mu_bar),
        fmt_num(b),
        fmt_num(c0)
    );
    // mu_plus = (mu_inf - b s/w)(1 - decay) + mu_bar decay > 0  <=>  s/w < s_max.
    if s_over_w > 0.0 && b > 0.0 && decay < 1.0 {
        let s_max = ratchet_max_s_over_w(mu_inf, mu_bar, b, c0, c);
        // Rounded down, so that the printed value is admissible.
        let shown = (s_max * 1e4).floor() / 1e4;
        if shown > 0.0 {
            return Err(invalid(
                "friction.s_over_w",
                s_over_w,
                "",
                format!(
                    "{context}; the largest admissible s_over_w is about {shown:.4} (or raise \
                     friction.mu_inf)"
                ),
            ));
        }
    }
    if decay >= 1.0 {
        return Err(invalid(
            "friction.mu_bar",
            mu_bar,
            "",
            format!("{context}; at c = 0, mu_plus = mu_bar, so mu_bar must be > 0"),
        ));
    }
    Err(invalid(
        "friction.mu_inf",
        mu_inf,
        "",
        format!("{context}; friction.mu_inf or friction.mu_bar must be > 0"),
    ))
}

fn schedule(s: &Scenario) -> Result<(), ScenarioError> {
    section(s, "schedule", |name| match (name, &s.schedule.waveform) {
        (
            "temp_hot",
            Waveform::Square {
                temp_cold,
                temp_hot,
                ..
            }
            | Waveform::Sine {
                temp_cold,
                temp_hot,
                ..
            },
        ) if temp_cold >= temp_hot => Err(invalid(
            "schedule.temp_cold",
            *temp_cold,
            "K",
            format!(
                "must be < schedule.temp_hot = {}",
                with_unit(*temp_hot, "K")
            ),
        )),
        ("mode", Waveform::Sine { .. } | Waveform::Table { .. })
            if s.schedule.protocol.is_some() =>
        {
            Err(ScenarioError::Invalid {
                field: "schedule.mode".to_string(),
                value: "\"protocol\"".to_string(),
                range: format!(
                    "needs schedule.waveform = \"square\" (found \"{}\"): the protocol switches \
                     a square wave's bath at the gel's events (docs/model.md §13); use \
                     schedule.mode = \"fixed\" with a sine or a table",
                    match s.schedule.waveform {
                        Waveform::Sine { .. } => "sine",
                        _ => "table",
                    }
                ),
            })
        }
        (
            "t_ramp",
            Waveform::Square {
                t_cold,
                t_hot,
                t_ramp,
                ..
            },
        ) => {
            // a ramp shorter than the phase it starts: the fixed phases, or the protocol's
            // guard on a phase (docs/model.md §13)
            let (bound, (name, mode)) = match s.schedule.protocol {
                Some(p) => (
                    p.max_phase,
                    ("schedule.max_phase", " (schedule.mode = \"protocol\")"),
                ),
                None => (
                    t_cold.min(*t_hot),
                    ("min(schedule.t_cold, schedule.t_hot)", ""),
                ),
            };
            if t_ramp.is_finite() && *t_ramp >= 0.0 && *t_ramp < bound {
                Ok(())
            } else {
                Err(invalid(
                    "schedule.t_ramp",
                    *t_ramp,
                    "s",
                    format!(
                        "must be >= 0 s and < {name} = {}{mode}",
                        with_unit(bound, "s")
                    ),
                ))
            }
        }
        ("table", Waveform::Table { points }) => table(points),
        _ => Ok(()),
    })
}

/// The points of `schedule.table`: at least two, from time 0, times increasing strictly,
/// temperatures in range.
fn table(points: &[(f64, f64)]) -> Result<(), ScenarioError> {
    if points.len() < 2 {
        return Err(ScenarioError::Invalid {
            field: "schedule.table".to_string(),
            value: format!(
                "{} point{}",
                points.len(),
                if points.len() == 1 { "" } else { "s" }
            ),
            range: "needs at least 2 [time, temperature] points (the first at time 0, \
                    the last at the period)"
                .to_string(),
        });
    }
    let mut previous: Option<f64> = None;
    for (i, &(t, temp)) in points.iter().enumerate() {
        let field = format!("schedule.table[{i}][0]");
        finite(&field, t, "s")?;
        match previous {
            None if t != 0.0 => {
                return Err(invalid(&field, t, "s", "the first time must be 0 s"));
            }
            Some(p) if t <= p => {
                return Err(invalid(
                    &field,
                    t,
                    "s",
                    format!(
                        "times must increase strictly: must be > {} (schedule.table[{}][0])",
                        with_unit(p, "s"),
                        i - 1
                    ),
                ));
            }
            _ => {}
        }
        previous = Some(t);
        temperature(&format!("schedule.table[{i}][1]"), temp)?;
    }
    Ok(())
}

fn numerics(s: &Scenario) -> Result<(), ScenarioError> {
    section(s, "numerics", |_| Ok(()))
}

fn output(s: &Scenario) -> Result<(), ScenarioError> {
    section(s, "output", |_| Ok(()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_numbers() {
        assert_eq!(fmt_num(0.0028), "0.0028");
        assert_eq!(fmt_num(158000.0), "158000");
        assert_eq!(fmt_num(3e-29), "3e-29");
        assert_eq!(fmt_num(-0.1), "-0.1");
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(f64::NAN), "NaN");
        assert_eq!(fmt_approx(-0.3870129981004589), "-0.387");
        assert_eq!(fmt_approx(0.0008333333333333334), "0.0008333");
        assert_eq!(fmt_approx(0.6666666666666667), "0.6667");
        assert_eq!(fmt_approx(1234.5678), "1235");
        assert_eq!(fmt_approx(2.0), "2");
    }

    #[test]
    fn ratchet_law_matches_the_paper_form() {
        // s/w = 0: no asymmetry.
        let (p, m) = ratchet_coefficients(0.89, 1.0, 1.453, 0.1748, 0.0, 0.67);
        assert_eq!(p, m);
        // c = 0: both coefficients equal mu_bar.
        let (p, m) = ratchet_coefficients(0.89, 1.0, 1.453, 0.1748, 0.5, 0.0);
        assert!((p - 1.0).abs() < 1e-15 && (m - 1.0).abs() < 1e-15);
        // Large c: mu_inf -/+ b s/w.
        let (p, m) = ratchet_coefficients(0.89, 1.0, 1.453, 0.1748, 0.5, 100.0);
        assert!((p - (0.89 - 0.7265)).abs() < 1e-12 && (m - (0.89 + 0.7265)).abs() < 1e-12);
    }

    /// Each input of the blame tables reads and resets its own key and no other: reset from the
    /// reference, it takes the reference's value, and every other input in use keeps its own.
    #[test]
    fn every_blamed_input_resets_the_key_it_names() {
        let two_state = "[geometry]\ndry_radius = \"0.3 cm\"\ndry_length = \"0.9 cm\"\n\
            reference_radius = \"0.6 cm\"\nchannel_radius = \"0.35 cm\"\n[material]\n\
            shear_modulus = \"150 kPa\"\nsolvent_volume = 3.1e-29\nchi_cold = 0.25\n\
            chi_hot = 0.56\nlcst = \"33 degC\"\ntransition_width = \"0.6 K\"\n";
        let afroze = "[geometry]\nconfinement = 0.5\n[material]\nchi_law = \"afroze\"\n\
            afroze_a0 = -12.9\nafroze_b0 = 0.045\nafroze_a1 = 17.9\nafroze_b1 = -0.057\n";
        let mut checked = 0;
        for text in [two_state, afroze] {
            let s = crate::scenario::parse_scenario_str(text, "test").unwrap();
            let r = reference_for(&s).unwrap();
            for table in [GEOMETRY_INPUTS, MATERIAL_INPUTS] {
                for (i, input) in table.iter().enumerate() {
                    let Some(v) = (input.value)(&s) else { continue };
                    if Some(v) == (input.value)(&r) {
                        continue;
                    }
                    let mut t = s.clone();
                    (input.reset)(&mut t, &r);
                    assert_eq!((input.value)(&t), (input.value)(&r), "{}", input.key);
                    for (j, other) in table.iter().enumerate() {
                        if j != i && (other.value)(&s).is_some() {
                            assert_eq!(
                                (other.value)(&t),
                                (other.value)(&s),
                                "resetting {} changed {}",
                                input.key,
                                other.key
                            );
                        }
                    }
                    checked += 1;
                }
            }
        }
        // every input of both tables, in one scenario or the other: 4 geometry and 6 material
        // inputs of the two-state one, its confinement and 4 afroze coefficients
        assert_eq!(checked, 15);
    }

    #[test]
    fn counts() {
        assert!(check_count("x", 4.0, 4, 10).is_ok());
        assert!(check_count("x", 3.0, 4, 10).is_err());
        assert!(check_count("x", 4.5, 4, 10).is_err());
        assert!(check_count("x", f64::NAN, 4, 10).is_err());
        assert!(check_count("x", -1.0, 0, 10).is_err());
    }
}
