//! Human-readable reports in the units researchers use (cm, min, kPa, degC).

use crate::derived::Derived;
use crate::format::{fixed as opt, whole_or_exp};
use crate::periodic::{PeriodicResult, Reading};
use crate::scenario::{ChiLaw, FrictionLaw, Scenario, Waveform};
use crate::simulate::RunResult;
use std::fmt::Write;

const CELSIUS: f64 = 273.15;

/// `text` with every control character (terminal escape sequences, NUL) shown as an escape,
/// so that a crafted name cannot drive the terminal; newlines are kept when `lines`. Every
/// report that prints a user-supplied text (a scenario, sweep, calibration or observation name,
/// a recording's metadata) passes it through here.
pub fn printable_with(text: &str, lines: bool) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() && !(lines && c == '\n') {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// [`printable_with`] on one line (newlines escaped too).
pub fn printable(text: &str) -> String {
    printable_with(text, false)
}

fn cm(x: f64) -> f64 {
    x * 100.0
}

/// One line describing the schedule.
pub fn schedule_line(s: &Scenario) -> String {
    let c = |t: f64| t - CELSIUS;
    let w = match &s.schedule.waveform {
        Waveform::Square {
            temp_cold,
            temp_hot,
            t_ramp,
            ..
        } if s.schedule.protocol.is_some() => {
            let p = s.schedule.protocol.expect("guarded");
            format!(
                "square wave {:.1} / {:.1} degC by protocol (cold until maximum swelling, f = {}; \
                 hot until L0), ramps {:.0} s, phases at most {:.0} min",
                c(*temp_cold),
                c(*temp_hot),
                p.swell_fraction,
                t_ramp,
                p.max_phase / 60.0
            )
        }
        Waveform::Square {
            temp_cold,
            temp_hot,
            t_cold,
            t_hot,
            t_ramp,
        } => format!(
            "square wave {:.1} / {:.1} degC, cold {:.2} min, hot {:.2} min, ramps {:.0} s",
            c(*temp_cold),
            c(*temp_hot),
            t_cold / 60.0,
            t_hot / 60.0,
            t_ramp
        ),
        Waveform::Sine {
            temp_cold,
            temp_hot,
            period,
        } => format!(
            "sine {:.1} / {:.1} degC, period {:.2} min",
            c(*temp_cold),
            c(*temp_hot),
            period / 60.0
        ),
        Waveform::Table { points } => format!(
            "table of {} points, period {:.2} min",
            points.len(),
            s.schedule.period() / 60.0
        ),
    };
    format!("{w}, {} cycles", s.schedule.cycles)
}

/// The derived quantities (`gelcrawl check`).
pub fn derived_report(s: &Scenario, d: &Derived) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "scenario       {}", printable(&s.name));
    if !s.description.is_empty() {
        let _ = writeln!(o, "               {}", printable(&s.description));
    }
    let g = &s.geometry;
    let _ = writeln!(
        o,
        "geometry       dry R_d = {:.3} cm, L_d = {:.3} cm; free-swollen R_0 = {:.3} cm",
        cm(g.dry_radius),
        cm(g.dry_length),
        cm(g.reference_radius)
    );
    let _ = writeln!(
        o,
        "channel        R = {:.4} cm, confinement c = R_0/R - 1 = {:.4}",
        cm(d.channel_radius_m),
        d.confinement
    );
    let _ = writeln!(
        o,
        "reference      phi0 = {:.5}, phi_c = {:.5}, L0 = {:.4} cm (eq. 3.9)",
        d.phi0,
        d.phi_c,
        cm(d.reference_length_m)
    );
    let law = match s.material.chi_law {
        ChiLaw::TwoState { chi_cold, chi_hot } => {
            format!("two-state chi: {chi_cold} cold, {chi_hot} hot")
        }
        ChiLaw::Afroze { .. } => "Afroze et al. chi(T, phi)".to_string(),
    };
    let _ = writeln!(
        o,
        "material       G = {:.1} kPa, kT/nu = {:.1} MPa, {law}, LCST {:.1} degC",
        s.material.shear_modulus / 1e3,
        d.osmotic_scale_pa / 1e6,
        s.material.lcst - CELSIUS
    );
    let _ = writeln!(
        o,
        "equilibria     cold phi_S = {:.5}, eps_S = {:+.4}; hot phi = {:.5}, eps = {:+.4}",
        d.phi_swollen, d.eps_swollen, d.phi_collapsed, d.eps_collapsed
    );
    let _ = writeln!(
        o,
        "kinetics       tau = {} s cold, {} s hot; K_ref = {:.1} kPa; zeta = {:.3e} / {:.3e} Pa s",
        whole_or_exp(s.kinetics.tau_swell),
        whole_or_exp(s.kinetics.tau_deswell),
        d.stiffness_pa / 1e3,
        d.zeta_cold_pa_s,
        d.zeta_hot_pa_s
    );
    if s.kinetics.conduction.is_some() {
        // only under conduction: the default's report is unchanged
        let (_, radius) = s.geometry.confinement_and_radius();
        let m = crate::heat::HeatModes::of(&s.kinetics, radius);
        let _ = writeln!(
            o,
            "heat           conduction through gel and wall (docs/model.md §4): slowest mode {:.1} s (weight {:.2}), {} modes",
            m.tau[0], m.weight[0], m.n
        );
    }
    let _ = writeln!(
        o,
        "friction       mu+ = {:.4}, mu- = {:.4}, {}",
        d.mu_plus,
        d.mu_minus,
        friction_line(s)
    );
    let _ = writeln!(o, "schedule       {}", schedule_line(s));
    let _ = writeln!(
        o,
        "numerics       N = {} elements, {} rtol {:.0e} atol {:.0e}, at most {} steps per cycle",
        s.numerics.elements,
        s.numerics.solver.name(),
        s.numerics.rtol,
        s.numerics.atol,
        s.numerics.max_steps
    );
    for w in &d.warnings {
        let _ = writeln!(o, "warning: {w}");
    }
    o
}

/// Decimals of the cycle table's columns: the digits the measured error of the default
/// scenario at N = 100 supports (against N = 1600, rtol 1e-10, cycles 2-8; docs/model.md §11
/// "Printed digits"): steps, centres and lengths to 1.2e-4, 3.4e-4 and 2.0e-4 cm (3 decimals
/// of a cm), alpha_swell and alpha_deswell to 5.1e-4 and 5.7e-4 (2; alpha_deswell's was 1.7e-2
/// before the AP across a stuck core was reconstructed, issue 24), eps_max to 9.6e-5 (3, the
/// cm's decimals) and eps_AP to 4.8e-5 (4). A last digit is printed when the error is at most
/// half its unit.
struct CycleDecimals {
    cm: usize,
    alpha_swell: usize,
    alpha_deswell: usize,
    eps_ap: usize,
}
const CYCLE_DECIMALS: CycleDecimals = CycleDecimals {
    cm: 3,
    alpha_swell: 2,
    alpha_deswell: 2,
    eps_ap: 4,
};

/// Decimals of a value known to `err`: the last digit's half unit is at least `err`.
pub fn half_unit_decimals(err: f64) -> usize {
    supported_decimals(2.0 * err)
}

/// The protocol's phase durations (mean and range over the cycles, in min) and the smallest
/// length of the run (docs/model.md §13), on one line.
fn protocol_line(r: &RunResult) -> String {
    let stats = |xs: Vec<f64>| -> String {
        if xs.is_empty() {
            return "-".to_string();
        }
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        format!("{:.2} min ({:.2}-{:.2})", mean / 60.0, lo / 60.0, hi / 60.0)
    };
    let cold = stats(r.cycles.iter().filter_map(|c| c.cold_s).collect());
    let hot = stats(r.cycles.iter().filter_map(|c| c.hot_s).collect());
    let min_length = r
        .cycles
        .iter()
        .map(|c| c.min_length_m)
        .fold(f64::INFINITY, f64::min);
    format!(
        "protocol phases               cold {cold}, hot {hot}; minimum length {:.3} cm ({:+.2} % of L0)",
        min_length * 100.0,
        (min_length / r.derived.reference_length_m - 1.0) * 100.0
    )
}

/// Under `schedule.on_timeout = "switch"` (docs/model.md §13): how many cycles had a phase end
/// at `schedule.max_phase` without its event, and that the steady step, the speed and the
/// settled step include them.
fn timed_out_line(r: &RunResult, max_phase: f64) -> String {
    let n = r.cycles.iter().filter(|c| c.timed_out).count();
    let what = if n == 0 {
        "every phase reached its event".to_string()
    } else {
        format!(
            "a phase ended at schedule.max_phase = {} min without its event; the steady step, \
             the speed and the settled step include these cycles",
            crate::format::approx(max_phase / 60.0)
        )
    };
    format!(
        "timed-out cycles              {n} of {} ({what})",
        r.cycles.len()
    )
}

/// The last cycle's swell and deswell times (docs/model.md §8), to three significant digits
/// (they move by about 1e-4 relative from N = 100 to 400 on the default scenario); None for a
/// sine or a table, or when neither was timed.
fn phase_times_line(r: &RunResult) -> Option<String> {
    let c = r.cycles.last()?;
    if c.swell_time_s.is_none() && c.deswell_time_s.is_none() {
        return None;
    }
    let t = |x: Option<f64>| match x {
        Some(x) => {
            let decimals = (2 - x.abs().max(1e-300).log10().floor() as i32).max(0) as usize;
            format!("{x:.decimals$} s")
        }
        None => "-".to_string(),
    };
    Some(format!(
        "swell / deswell time          {} / {} (last cycle, from each phase's start to 0.9 of its length rise / fall)",
        t(c.swell_time_s),
        t(c.deswell_time_s)
    ))
}

/// The settled step and the settle criterion's evidence (docs/periodic.md), on one line: the
/// step and speed printed to the digits the settle tolerance supports.
pub fn settle_line(r: &RunResult) -> String {
    let e = &r.settle;
    let change = match e.last_change() {
        Some(x) if x.is_finite() => format!("{x:.1e}"),
        Some(_) => "not finite".to_string(),
        None => "none, fewer than 2 cycles".to_string(),
    };
    // the settled step is known to its settle tolerance (relative), not better
    let d = r
        .settled_step_m
        .map_or(5, |step| half_unit_decimals(e.rtol * cm(step.abs())));
    match (e.settled_cycle, r.settled_step_m) {
        (Some(k), Some(step)) => format!(
            "settled step                  {:.d$} cm/cycle, {} cm/min (settled at cycle {k} to \
             rtol {:.0e}{}; last change {change})",
            cm(step),
            opt(
                r.settled_speed_m_per_s.map(|v| cm(v) * 60.0),
                half_unit_decimals(e.rtol * cm(step.abs()) * 60.0 / r.period_s)
            ),
            e.rtol,
            if e.stop_when_settled {
                ", run stopped there"
            } else {
                ""
            }
        ),
        _ => format!(
            "settled step                  - (NOT settled to rtol {:.0e} within {} cycles: last \
             cycle-to-cycle change {change}{})",
            e.rtol,
            r.cycles.len(),
            if e.stop_when_settled {
                "; raise schedule.cycles"
            } else {
                ""
            }
        ),
    }
}

/// Where the friction coefficients come from and which stick law ran (docs/friction.md).
fn friction_line(s: &Scenario) -> String {
    let source = match s.friction.law {
        FrictionLaw::Ratchet { s_over_w, .. } => format!("ratchet s/w = {s_over_w} (eqs. 4.1-4.2)"),
        FrictionLaw::Explicit { .. } => "given explicitly".to_string(),
    };
    let stick = match s.friction.stick {
        crate::scenario::StickLaw::Regularised => {
            format!(", v_eps = {:.1e} m/s", s.friction.v_eps)
        }
        crate::scenario::StickLaw::Exact => String::new(),
    };
    format!("{source}; {} stick{stick}", s.friction.stick.name())
}

/// The per-cycle table and summary of a run (`gelcrawl run`).
pub fn run_report(s: &Scenario, r: &RunResult) -> String {
    let mut o = String::new();
    let d = &r.derived;
    let _ = writeln!(
        o,
        "{}: R = {:.3} cm (c = {:.3}), L0 = {:.3} cm, mu+ = {:.3}, mu- = {:.3}, eps_S = {:.3}",
        printable(&s.name),
        cm(d.channel_radius_m),
        d.confinement,
        cm(d.reference_length_m),
        d.mu_plus,
        d.mu_minus,
        d.eps_swollen
    );
    let _ = writeln!(o, "schedule: {}", schedule_line(s));
    let _ = writeln!(o, "friction: {}", friction_line(s));
    for w in &d.warnings {
        let _ = writeln!(o, "warning: {w}");
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "{:>5} {:>10} {:>11} {:>11} {:>11} {:>13} {:>8} {:>8} {:>10}",
        "cycle",
        "step [cm]",
        "centre [cm]",
        "length [cm]",
        "alpha_swell",
        "alpha_deswell",
        "eps_max",
        "eps_AP",
        "stuck [cm]"
    );
    for c in &r.cycles {
        let _ = writeln!(
            o,
            "{:>5} {:>10.d$} {:>11.d$} {:>11.d$} {:>11} {:>13} {:>8.d$} {:>8} {:>10.3}",
            c.index,
            cm(c.step_m),
            cm(c.centre_m),
            cm(c.length_m),
            opt(c.alpha_swell, CYCLE_DECIMALS.alpha_swell),
            opt(c.alpha_deswell, CYCLE_DECIMALS.alpha_deswell),
            c.eps_max,
            opt(c.eps_ap, CYCLE_DECIMALS.eps_ap),
            cm(c.stuck_length_m),
            d = CYCLE_DECIMALS.cm
        );
    }
    let _ = writeln!(o);
    let n = r.cycles.len();
    let _ = writeln!(
        o,
        "mean step (LSQ, cycles 1-{n})   {} cm/cycle",
        opt(r.mean_step_m.map(cm), 4)
    );
    if n >= 2 {
        let _ = writeln!(
            o,
            "steady step (cycles 2-{n})      {} cm/cycle",
            opt(r.mean_step_steady_m.map(cm), 4)
        );
    }
    match &r.steady_note {
        None => {
            let _ = writeln!(
                o,
                "speed                         {} cm/min ({} {:.2} min)",
                opt(r.speed_m_per_s.map(|v| cm(v) * 60.0), 4),
                if s.schedule.protocol.is_some() {
                    "mean cycle"
                } else {
                    "period"
                },
                r.period_s / 60.0
            );
        }
        Some(note) => {
            let _ = writeln!(o, "steady step and speed         - ({note})");
        }
    }
    if let Some(p) = s.schedule.protocol {
        let _ = writeln!(o, "{}", protocol_line(r));
        if p.on_timeout == crate::scenario::OnTimeout::Switch {
            let _ = writeln!(o, "{}", timed_out_line(r, p.max_phase));
        }
    }
    if let Some(line) = phase_times_line(r) {
        let _ = writeln!(o, "{line}");
    }
    let _ = writeln!(o, "{}", settle_line(r));
    let l = &r.locking;
    if r.locked {
        let _ = writeln!(
            o,
            "FRICTION-LOCKED: a core of {:.3} cm ({:.0} % of L0) stayed stuck through the whole last \
             swelling phase; only the ends breathe and the step decays to creep (last/first cycle \
             step = {}). The paper's closed form ignores locking. To crawl: raise s/w, lower the \
             confinement or shorten the particle.",
            cm(l.stuck_length_m),
            l.stuck_fraction * 100.0,
            opt(l.step_ratio_last_first, 3)
        );
    } else {
        let _ = writeln!(
            o,
            "friction locking              no (longest core stuck through the last swelling phase: \
             {:.3} cm = {:.1} % of L0; up to {} velocity sign changes)",
            cm(l.stuck_length_m),
            l.stuck_fraction * 100.0,
            l.max_sign_changes
        );
    }
    let st = &r.solver;
    let _ = writeln!(
        o,
        "solver                        {}: {} steps, {} RHS, {} Jacobians, {} factorisations, {} Newton \
         iterations, {:.1} velocity iterations/solve, {} failed velocity solves, max force residual {:.1e}, {:.3} s",
        st.method,
        st.steps,
        st.rhs_evals,
        st.jacobian_evals,
        st.linear_solver_setups,
        st.newton_iterations,
        st.velocity_iterations as f64 / st.velocity_solves.max(1) as f64,
        st.velocity_failures,
        st.max_force_residual,
        st.wall_time_s
    );
    o
}

/// The periodic orbit (`gelcrawl run --periodic`, docs/periodic.md).
pub fn periodic_report(s: &Scenario, r: &PeriodicResult) -> String {
    let mut o = String::new();
    let by = match r.method.as_str() {
        "anderson" => "Anderson-accelerated shooting",
        "anderson+newton-krylov" => "Anderson-accelerated, then Newton-Krylov shooting",
        "newton-krylov" => "Newton-Krylov shooting",
        _ => "shooting, then integration (fallback)",
    };
    let _ = writeln!(o, "{}: periodic orbit by {by}", printable(&s.name));
    let _ = writeln!(o, "schedule: {}", schedule_line(s));
    let _ = writeln!(o, "friction: {}", friction_line(s));
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "{:>4} {:>14} {:>12} {:>7} {:>9}",
        "iter", "cycle residual", "step [cm]", "Krylov", "min-norm"
    );
    for h in &r.history {
        let _ = writeln!(
            o,
            "{:>4} {:>14.3e} {:>12.6} {:>7} {:>9}",
            h.iteration,
            h.residual,
            cm(h.step_m),
            h.krylov_dimension,
            if h.min_norm { "yes" } else { "" }
        );
    }
    let _ = writeln!(o);
    match &r.fallback_reason {
        None => {
            let _ = writeln!(
                o,
                "converged                     yes: cycle residual {:.2e} {} {:.0e} (max |Phi(u) - u| of the stretches{}){}",
                r.cycle_residual,
                if r.cycle_residual <= r.tol { "<=" } else { ">" },
                r.tol,
                if r.gel_temperature_k.is_some() {
                    " and the gel temperature's coordinate"
                } else {
                    ""
                },
                if r.cycle_residual <= r.tol {
                    ""
                } else {
                    "; converged on the step, see the reading"
                }
            );
        }
        Some(why) => {
            let settled = r
                .fallback_settle
                .as_ref()
                .and_then(|e| e.settled_cycle)
                .map_or("did NOT settle".to_string(), |k| {
                    format!("settled after {k} cycles")
                });
            let _ = writeln!(
                o,
                "converged                     NO: {why}; fell back to integration, which {settled} \
                 (cycle residual {:.2e})",
                r.cycle_residual
            );
        }
    }
    let _ = writeln!(
        o,
        "orbit step                    {:.6} cm/cycle, length {:.4} cm",
        cm(r.step_m),
        cm(r.length_m)
    );
    let _ = writeln!(
        o,
        "speed                         {:.5} cm/min (period {:.2} min)",
        cm(r.speed_m_per_s) * 60.0,
        r.period_s / 60.0
    );
    if let (Some(_), Some(cold), Some(hot)) = (&s.schedule.protocol, r.cold_s, r.hot_s) {
        // to 0.1 s: the orbit's durations agree with a long run's settled ones to 1e-4
        // relative (docs/periodic.md, "The protocol's period map")
        let _ = writeln!(
            o,
            "cycle (protocol)              {:.1} s: cold {:.1} s to the maximum swelling, hot {:.1} s to the return to L0",
            r.period_s, cold, hot
        );
    }
    if let Some(t) = r.gel_temperature_k {
        // to 1 mK: the orbit's gel temperature agrees with a 40-cycle run's to 3e-5 K at
        // rtol 1e-6 and moves by 2e-5 K from rtol 1e-6 to 1e-8 (docs/periodic.md, "The
        // protocol's period map")
        let _ = writeln!(
            o,
            "gel at cycle start            {:.3} degC (thermal lag {} s; part of the periodic state)",
            t - 273.15,
            crate::format::approx(s.kinetics.thermal_lag)
        );
    }
    let mults: Vec<String> = r
        .multipliers
        .iter()
        .take(4)
        .map(|m| {
            if m.im.abs() > 1e-9 {
                format!("{:.4}{:+.4}i (|mu| {:.4})", m.re, m.im, m.modulus)
            } else {
                format!("{:.4}", m.re)
            }
        })
        .collect();
    let _ = writeln!(
        o,
        "Floquet multipliers           {} (largest first, from the Krylov space or the iterates)",
        if mults.is_empty() {
            "-".to_string()
        } else {
            mults.join(", ")
        }
    );
    let label = match r.reading {
        Reading::Isolated => "isolated",
        Reading::Creeping => "CREEPING",
        Reading::NeutralFamily => "NEUTRAL FAMILY",
        Reading::Unresolved => "UNRESOLVED",
    };
    let _ = writeln!(
        o,
        "reading                       {label}: {}",
        r.reading_detail
    );
    let st = &r.solver;
    let _ = writeln!(
        o,
        "cost                          {} period integrations ({} initial cycles, {} \
         iterations, {} Jacobian-vector products); {}: {} steps, {} RHS, rtol {:.0e}, \
         difference step {:.1e}, {:.3} s",
        r.period_integrations,
        r.initial_cycles,
        r.newton_iterations,
        r.jacobian_vector_products,
        st.method,
        st.steps,
        st.rhs_evals,
        r.rtol,
        r.fd_delta,
        st.wall_time_s
    );
    o
}

/// Decimals down to the first significant digit of `err` (10^-d <= err), 0 to 12.
pub fn supported_decimals(err: f64) -> usize {
    if !(err.is_finite() && err > 0.0) {
        return 12;
    }
    (-err.log10()).floor().clamp(0.0, 12.0) as usize
}

/// The text report of `run --error-estimate`: each output with its estimated error, printed
/// to the digits the estimate supports.
pub fn error_estimate_report(e: &crate::estimate::ErrorEstimate) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "error estimate                N = {} against N/2 = {}, rtol {:.0e} against {:.0e}; space order \
         {} ({}), time order {} ({}), safety factor {}",
        e.elements,
        e.coarse_elements,
        e.rtol,
        e.loose_rtol,
        e.space_order,
        e.space_order_source,
        e.time_order,
        e.time_order_source,
        e.safety_factor
    );
    let rows: [(&str, &Option<crate::estimate::QuantityError>, f64, &str); 3] = [
        ("steady step", &e.steady_step_m, 100.0, " cm/cycle"),
        ("settled step", &e.settled_step_m, 100.0, " cm/cycle"),
        ("eps_max (last cycle)", &e.eps_max, 1.0, ""),
    ];
    for (name, q, k, unit) in rows {
        match q {
            None => {
                let _ = writeln!(o, "  {name:<27} - (not available in this run)");
            }
            Some(q) => {
                let d = half_unit_decimals(q.total * k);
                let _ = writeln!(
                    o,
                    "  {name:<27} {:.d$}{unit} +- {:.1e} ({:.1e} relative; space {:.1e}, time {:.1e})",
                    q.value * k,
                    q.total * k,
                    q.relative,
                    q.space * k,
                    q.time * k
                );
            }
        }
    }
    o
}
