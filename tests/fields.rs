//! Issue 22: every recorded field of the MCAP profile and state messages against the physics it
//! claims, under both stick laws (`friction.stick = "exact"`, the default, and "regularised"),
//! on the default scenario and on the locked one (`friction.s_over_w = 0.3`). Each case runs the
//! CLI in a temporary directory, reads the recording back, and evaluates the model's documented
//! formulas (docs/model.md §1-§8) here, from the resolved scenario stored in the file, without
//! calling the library's physics:
//!
//! * the discrete force balance at every node, F_i - F_(i-1) + a_i tau_i = 0 (§7), with
//!   F_e = axial_stress_e A(phi_e) and a_i = 2 pi R l_i, l_i half of each neighbouring element's
//!   current length (an end node half of its one element);
//! * the wall shear from the law that ran (§6, docs/friction.md): at sliding nodes (and every
//!   node under the regularised law) tau_w(p_i, v_i); at nodes at rest under the exact law the
//!   static reaction, inside the friction cone -mu+ p_i <= tau_i <= mu- p_i (tau along +x, the
//!   wall's stress on the gel);
//! * stuck <=> v = 0 under the exact law, stuck <=> |v| <= 10 x the stick scale under the
//!   regularised law (§8, the locking verdict's test);
//! * phi from the stretch (§2), the normal pressure (3.4), the axial stress from the relaxation
//!   law S = s_eq(phi, T) + zeta k (v_(e+1) - v_e) / (lambda dX) (§3, §5);
//! * the state messages: the bath schedule (§4), the gel temperature (no lag), chi (§4), the mean
//!   phi, the ends, centre and length against the profile's nodes, the anchor points against
//!   the velocity signs (§8), the last step against the cycle-end centres.
//!
//! The strain (lambda - 1 from the same positions) and alpha = 1 - 2 X_AP / L0 are identities
//! of the recorder and not tested as physics. At a node at rest under the exact law the
//! recorded reaction is defined by its node's balance (the active-set multiplier over the wall
//! area), so there the balance checks only the recorded wall area and sign convention against
//! the formulas above; the physics at rest is the friction cone, which a wrong active set (a
//! node held at rest beyond its static friction) violates.
//!
//! GELCRAWL_TEST_BIN runs the tests against another build (e.g. the one before the fix).

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use gelcrawl::record::messages::{ProfileMessage, RecordKind, StateMessage};
use gelcrawl::record::read::{ReadOptions, Recording, read_file};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::process::{Command, Stdio};

fn bin() -> String {
    std::env::var("GELCRAWL_TEST_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_gelcrawl").into())
}

/// Boltzmann's constant [J/K] (SI, exact).
const K_B: f64 = 1.380649e-23;
/// The stuck threshold factor of docs/model.md §8.
const STICK_FACTOR: f64 = 10.0;
/// The stick scale's cap as a fraction of L0 eps_S / tau_swell (docs/model.md §8, §11).
const STICK_SCALE_FRACTION: f64 = 1e-3;

/// Runs `gelcrawl run -q -o run.mcap` with the overrides in a temporary directory and reads the
/// recording back with its profiles.
fn record(sets: &[&str]) -> Recording {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["run", "-q", "-o", "run.mcap"];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    let out = Command::new(bin())
        .args(&args)
        .current_dir(dir.path())
        .stdin(Stdio::null())
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "gelcrawl {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    read_file(&dir.path().join("run.mcap"), ReadOptions { profiles: true }).unwrap()
}

/// The model's inputs, from the resolved scenario of the recording (SI, every key given).
struct Model {
    rd: f64,
    r: f64,
    g: f64,
    nu: f64,
    chi_cold: f64,
    chi_hot: f64,
    lcst: f64,
    width: f64,
    tau_swell: f64,
    tau_deswell: f64,
    mu_plus: f64,
    mu_minus: f64,
    exact: bool,
    v_eps: f64,
    drag: f64,
    temp_cold: f64,
    temp_hot: f64,
    t_cold: f64,
    t_hot: f64,
    t_ramp: f64,
    cycles: u32,
    elements: usize,
    // derived here from the formulas
    phi0: f64,
    phi_c: f64,
    l0: f64,
    k_ref: f64,
    eps_s: f64,
}

fn num(t: &toml::Table, section: &str, key: &str) -> f64 {
    let v = &t[section][key];
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .unwrap_or_else(|| panic!("{section}.{key} = {v:?} is not a number"))
}

impl Model {
    fn of(rec: &Recording) -> Model {
        let text = rec
            .metadata
            .get("resolved_scenario")
            .expect("the recording stores its resolved scenario");
        let t: toml::Table = toml::from_str(text).unwrap();
        let f = |s: &str, k: &str| num(&t, s, k);
        assert_eq!(t["material"]["chi_law"].as_str(), Some("two-state"));
        assert_eq!(t["schedule"]["waveform"].as_str(), Some("square"));
        assert_eq!(f("kinetics", "thermal_lag"), 0.0);
        let (rd, ld, r0, r) = (
            f("geometry", "dry_radius"),
            f("geometry", "dry_length"),
            f("geometry", "reference_radius"),
            f("geometry", "channel_radius"),
        );
        // (2.1) and the ratchet law (4.1)-(4.2)
        let c = r0 / r - 1.0;
        let e = (-c / f("friction", "c0")).exp();
        let sw = f("friction", "s_over_w");
        let (mu_inf, mu_bar, b) = (
            f("friction", "mu_inf"),
            f("friction", "mu_bar"),
            f("friction", "b"),
        );
        let mu = |m_inf: f64| m_inf + (mu_bar - m_inf) * e;
        let mut m = Model {
            rd,
            r,
            g: f("material", "shear_modulus"),
            nu: f("material", "solvent_volume"),
            chi_cold: f("material", "chi_cold"),
            chi_hot: f("material", "chi_hot"),
            lcst: f("material", "lcst"),
            width: f("material", "transition_width"),
            tau_swell: f("kinetics", "tau_swell"),
            tau_deswell: f("kinetics", "tau_deswell"),
            mu_plus: mu(mu_inf - b * sw),
            mu_minus: mu(mu_inf + b * sw),
            exact: t["friction"]["stick"].as_str() == Some("exact"),
            v_eps: f("friction", "v_eps"),
            drag: f("friction", "lubrication_viscosity") / f("friction", "lubrication_gap"),
            temp_cold: f("schedule", "temp_cold"),
            temp_hot: f("schedule", "temp_hot"),
            t_cold: f("schedule", "t_cold"),
            t_hot: f("schedule", "t_hot"),
            t_ramp: f("schedule", "t_ramp"),
            cycles: f("schedule", "cycles") as u32,
            elements: f("numerics", "elements") as usize,
            phi0: (rd / r0).powi(3),
            phi_c: (rd / r).powi(3),
            l0: ld * r / rd * (1.0 + c).powi(3),
            k_ref: 0.0,
            eps_s: 0.0,
        };
        // the free swollen state at the cold temperature: s_eq(phi_S) = 0, by bisection in
        // ln phi (s_eq decreases in phi, §3), and K_ref = -phi ds_eq/dphi there (§5)
        let (mut lo, mut hi) = (1e-8f64.ln(), (1.0 - 1e-12f64).ln());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if m.s_eq(mid.exp(), m.temp_cold) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let phi_s = (0.5 * (lo + hi)).exp();
        m.k_ref = -phi_s * m.ds_eq(phi_s, m.temp_cold);
        m.eps_s = m.stretch(phi_s) - 1.0;
        m
    }

    /// The switch w(T) of §4.
    fn w(&self, t: f64) -> f64 {
        0.5 * (1.0 + ((t - self.lcst) / self.width).tanh())
    }
    /// Two-state chi(T) (§4).
    fn chi(&self, t: f64) -> f64 {
        self.chi_cold + (self.chi_hot - self.chi_cold) * self.w(t)
    }
    /// Osmotic pressure Pi(phi, T) and dPi/dphi (§3).
    fn pi(&self, phi: f64, t: f64) -> (f64, f64) {
        let kt = K_B * t / self.nu;
        let chi = self.chi(t);
        (
            -kt * ((1.0 - phi).ln() + phi + chi * phi * phi),
            -kt * (-phi / (1.0 - phi) + 2.0 * chi * phi),
        )
    }
    fn in_contact(&self, phi: f64) -> bool {
        phi <= self.phi_c
    }
    /// Equilibrium axial stress s_eq (3.3)/(A 6)/(A 7).
    fn s_eq(&self, phi: f64, t: f64) -> f64 {
        let el = if self.in_contact(phi) {
            self.g * (self.phi_c.powf(4.0 / 3.0) / phi - phi)
        } else {
            self.g * (phi.cbrt() - phi)
        };
        el - self.pi(phi, t).0
    }
    fn ds_eq(&self, phi: f64, t: f64) -> f64 {
        let el = if self.in_contact(phi) {
            -self.g * (self.phi_c.powf(4.0 / 3.0) / (phi * phi) + 1.0)
        } else {
            -self.g * (1.0 - phi.cbrt() / (3.0 * phi))
        };
        el - self.pi(phi, t).1
    }
    /// The size of the terms of s_eq (for round-off tolerances).
    fn s_eq_terms(&self, phi: f64, t: f64) -> f64 {
        let kt = K_B * t / self.nu;
        self.g * (self.phi_c.powf(4.0 / 3.0) / phi + phi)
            + kt * ((1.0 - phi).ln().abs() + phi + self.chi(t) * phi * phi)
    }
    /// Stretch of a slice at polymer fraction phi (§2).
    fn stretch(&self, phi: f64) -> f64 {
        if self.in_contact(phi) {
            self.phi0 / phi
        } else {
            self.phi0 / self.phi_c * (self.phi_c / phi).cbrt()
        }
    }
    /// Polymer fraction at stretch lambda (§2): phi0 / lambda in contact (lambda >= phi0/phi_c),
    /// else phi_c (lambda_c / lambda)^3.
    fn phi_of(&self, lambda: f64) -> f64 {
        let lc = self.phi0 / self.phi_c;
        if lambda >= lc {
            self.phi0 / lambda
        } else {
            self.phi_c * (lc / lambda).powi(3)
        }
    }
    /// Cross-section A(phi) (§2).
    fn area(&self, phi: f64) -> f64 {
        if self.in_contact(phi) {
            PI * self.r * self.r
        } else {
            PI * self.rd * self.rd * phi.powf(-2.0 / 3.0)
        }
    }
    /// k(phi) of §2.
    fn k(&self, phi: f64) -> f64 {
        if self.in_contact(phi) { 1.0 } else { 3.0 }
    }
    /// Normal pressure p_n (3.4).
    fn p_n(&self, phi: f64) -> f64 {
        if self.in_contact(phi) {
            self.g * self.phi_c.cbrt() / 3.0 * (self.phi_c / phi - phi / self.phi_c)
        } else {
            0.0
        }
    }
    /// Relaxation coefficient zeta(T) = tau(T) K_ref (§5).
    fn zeta(&self, t: f64) -> f64 {
        (self.tau_swell + (self.tau_deswell - self.tau_swell) * self.w(t)) * self.k_ref
    }
    /// Wall shear of a sliding node (exact law) or of any node (regularised law), along +x (§6).
    fn tau_w(&self, p: f64, v: f64) -> f64 {
        let mu = if v > 0.0 { self.mu_plus } else { self.mu_minus };
        let slip = if self.exact {
            v.signum()
        } else {
            v / (v * v + self.v_eps * self.v_eps).sqrt()
        };
        -p * mu * slip - self.drag * v
    }
    /// The stuck test's velocity scale (§8): 0 for the exact law, else v_eps capped at
    /// 1e-3 L0 eps_S / tau_swell.
    fn stick_scale(&self) -> f64 {
        if self.exact {
            0.0
        } else {
            self.v_eps
                .min(STICK_SCALE_FRACTION * self.l0 * self.eps_s.abs() / self.tau_swell)
        }
    }
    fn period(&self) -> f64 {
        self.t_cold + self.t_hot
    }
    /// The square-wave bath (§4): linear through (0, hot), (ramp, cold), (t_cold, cold),
    /// (t_cold + ramp, hot), (period, hot), repeated.
    fn bath(&self, t: f64) -> f64 {
        let tau = t - self.period() * (t / self.period()).floor();
        let (c, h) = (self.temp_cold, self.temp_hot);
        if tau < self.t_ramp {
            h + (c - h) * tau / self.t_ramp
        } else if tau < self.t_cold {
            c
        } else if tau < self.t_cold + self.t_ramp {
            c + (h - c) * (tau - self.t_cold) / self.t_ramp
        } else {
            h
        }
    }
}

/// Largest errors seen, per check, relative to each check's tolerance (printed by the test).
#[derive(Default, Debug)]
struct Worst(HashMap<&'static str, f64>);

impl Worst {
    /// Records |err| / tol for `what` and fails the test when it exceeds 1 (a NaN fails too).
    fn check(&mut self, what: &'static str, err: f64, tol: f64, context: impl Fn() -> String) {
        let r = err.abs() / tol;
        assert!(
            r <= 1.0,
            "{what}: error {err:e} > tolerance {tol:e} at {}",
            context()
        );
        let w = self.0.entry(what).or_insert(0.0);
        if r > *w {
            *w = r;
        }
    }
}

/// What one case measured.
#[derive(Debug, Default)]
struct Counts {
    node_samples: usize,
    stuck: usize,
    at_rest: usize,
    stuck_with_shear: usize,
    profiles: usize,
}

fn check_profile(m: &Model, p: &ProfileMessage, st: &StateMessage, w: &mut Worst, n: &mut Counts) {
    let ne = m.elements;
    assert_eq!(p.nodes as usize, ne + 1);
    assert_eq!(p.elements as usize, ne);
    for (name, len, want) in [
        ("X_m", p.X_m.len(), ne + 1),
        ("x_m", p.x_m.len(), ne + 1),
        ("velocity_m_s", p.velocity_m_s.len(), ne + 1),
        ("wall_shear_pa", p.wall_shear_pa.len(), ne + 1),
        ("stuck", p.stuck.len(), ne + 1),
        ("element_X_m", p.element_X_m.len(), ne),
        ("phi", p.phi.len(), ne),
        ("strain", p.strain.len(), ne),
        ("axial_stress_pa", p.axial_stress_pa.len(), ne),
        ("normal_pressure_pa", p.normal_pressure_pa.len(), ne),
    ] {
        assert_eq!(len, want, "{name} at t = {}", p.t_s);
    }
    let t_gel = st.gel_temperature_k;
    let dx = m.l0 / ne as f64;
    let at = |i: usize| move || format!("t = {} s, index {i}", p.t_s);
    // reference positions: the mesh of L0 (3.9) in N elements
    for i in 0..=ne {
        w.check("X_m", p.X_m[i] - i as f64 * dx, 1e-14 * m.l0, at(i));
    }
    for e in 0..ne {
        w.check(
            "element_X_m",
            p.element_X_m[e] - (e as f64 + 0.5) * dx,
            1e-14 * m.l0,
            at(e),
        );
    }
    // per element: phi from the stretch (§2), p_n (3.4), S from the relaxation law (§5)
    let mut force = Vec::with_capacity(ne);
    for e in 0..ne {
        let lambda = p.strain[e] + 1.0;
        let phi = p.phi[e];
        assert!(phi > 0.0 && phi < 1.0, "phi = {phi} at {}", at(e)());
        // the stretch carries the round-off of lambda - 1 + 1 (1 ulp of 1)
        w.check("phi", phi - m.phi_of(lambda), 1e-14 * phi, at(e));
        let pn = m.p_n(phi);
        let pn_terms = m.g * m.phi_c.cbrt() / 3.0 * (m.phi_c / phi + phi / m.phi_c);
        w.check(
            "normal_pressure_pa",
            p.normal_pressure_pa[e] - pn,
            1e-13 * pn_terms,
            at(e),
        );
        let dv = p.velocity_m_s[e + 1] - p.velocity_m_s[e];
        let visc = m.zeta(t_gel) * m.k(phi) * dv / (lambda * dx);
        let s = m.s_eq(phi, t_gel) + visc;
        // round-off of the terms of s_eq (k_B T / nu ~ 1.4e8 Pa times O(1) logarithms) and of
        // the viscous term; the library evaluates the same formulas in another order (and with
        // the libm crate's functions), 1e-12 of the terms leaves 1e4 ulps for it
        let terms = m.s_eq_terms(phi, t_gel) + visc.abs();
        w.check(
            "axial_stress_pa",
            p.axial_stress_pa[e] - s,
            1e-12 * terms,
            at(e),
        );
        force.push(p.axial_stress_pa[e] * m.area(phi));
    }
    // per node: wall area, pressure, shear law, stuck test, force balance (§6-§8)
    let x = &p.x_m;
    let scale = force.iter().fold(0.0f64, |a, f| a.max(f.abs()));
    let two_pi_r = 2.0 * PI * m.r;
    let stick = STICK_FACTOR * m.stick_scale();
    for i in 0..=ne {
        n.node_samples += 1;
        let v = p.velocity_m_s[i];
        let tau = p.wall_shear_pa[i];
        assert!(
            v.is_finite() && tau.is_finite(),
            "v = {v}, tau = {tau} at {}",
            at(i)()
        );
        let (len, pres) = if i == 0 {
            (0.5 * (x[1] - x[0]), m.p_n(p.phi[0]))
        } else if i == ne {
            (0.5 * (x[ne] - x[ne - 1]), m.p_n(p.phi[ne - 1]))
        } else {
            (
                0.5 * (x[i + 1] - x[i - 1]),
                0.5 * (m.p_n(p.phi[i - 1]) + m.p_n(p.phi[i])),
            )
        };
        let a = two_pi_r * len;
        let stuck = p.stuck[i];
        assert!(stuck <= 1, "stuck = {stuck} at {}", at(i)());
        let stuck = stuck == 1;
        n.stuck += usize::from(stuck);
        n.at_rest += usize::from(v == 0.0);
        // the stuck flag is the locking verdict's test (§8)
        if m.exact {
            assert_eq!(
                stuck,
                v == 0.0,
                "exact law: stuck must be v == 0 (v = {v:e}) at {}",
                at(i)()
            );
        } else {
            assert_eq!(
                stuck,
                v.abs() <= stick,
                "regularised law: stuck must be |v| <= {stick:e} (v = {v:e}) at {}",
                at(i)()
            );
        }
        let capacity = pres * m.mu_plus.max(m.mu_minus);
        if m.exact && v == 0.0 {
            // the static reaction: inside the friction cone, -mu+ p <= tau <= mu- p, up to the
            // active-set solve's acceptance residual (1e-11 of the largest element force or
            // node capacity, docs/friction.md) spread over the node's area, times 10 for the
            // recomputation of the forces here
            let slack = 1e-10 * scale.max(a * capacity) / a;
            let outside = (tau - m.mu_minus * pres)
                .max(-m.mu_plus * pres - tau)
                .max(0.0);
            w.check("wall_shear_pa in the friction cone", outside, slack, at(i));
            n.stuck_with_shear += usize::from(tau != 0.0);
        } else {
            // the law that ran at the node's velocity
            let want = m.tau_w(pres, v);
            w.check(
                "wall_shear_pa = tau_w(p, v)",
                tau - want,
                1e-12 * (capacity + m.drag * v.abs()) + 1e-300,
                at(i),
            );
        }
        // the discrete force balance F_i - F_(i-1) + a_i tau_i = 0
        let right = if i < ne { force[i] } else { 0.0 };
        let left = if i > 0 { force[i - 1] } else { 0.0 };
        let residual = right - left + a * tau;
        // the velocity solve's tolerance: the exact law ends on an exact classification, so
        // the balance holds to round-off of the force terms (measured 1.7e-14 of the largest
        // element force; 1e-12 allows for longer chains of sums); the regularised Newton stops
        // on a step of 1e-10 of max |v| (docs/model.md §11), which at a nearly stuck node's
        // friction curvature a p mu / v_eps leaves up to ~1e-8 of it (measured 7.6e-9)
        let tol = if m.exact { 1e-12 } else { 1e-7 };
        w.check("force balance", residual, tol * scale, at(i));
    }
    n.profiles += 1;
}

/// The state message of a sample against the schedule, the profile and the velocity signs.
fn check_state(m: &Model, st: &StateMessage, p: &ProfileMessage, w: &mut Worst) {
    let t = st.t_s;
    let ctx = || format!("state at t = {t} s");
    assert_eq!(st.record, RecordKind::Sample);
    w.check("t_min", st.t_min - t / 60.0, 1e-15 * t.max(1.0), ctx);
    w.check(
        "bath_temperature_k",
        st.bath_temperature_k - m.bath(t),
        1e-10,
        ctx,
    );
    // no thermal lag: the gel follows the bath
    w.check(
        "gel_temperature_k",
        st.gel_temperature_k - st.bath_temperature_k,
        1e-12,
        ctx,
    );
    w.check(
        "bath_temperature_c",
        st.bath_temperature_c - (st.bath_temperature_k - 273.15),
        1e-12,
        ctx,
    );
    w.check(
        "gel_temperature_c",
        st.gel_temperature_c - (st.gel_temperature_k - 273.15),
        1e-12,
        ctx,
    );
    w.check("chi", st.chi - m.chi(st.gel_temperature_k), 1e-14, ctx);
    let mean_phi = p.phi.iter().sum::<f64>() / p.phi.len() as f64;
    w.check("mean_phi", st.mean_phi - mean_phi, 1e-14, ctx);
    let ne = m.elements;
    let (back, front) = (p.x_m[0], p.x_m[ne]);
    let size = m.l0 + back.abs() + front.abs();
    w.check("back_m", st.back_m - back, 1e-14 * size, ctx);
    w.check("front_m", st.front_m - front, 1e-13 * size, ctx);
    w.check(
        "centre_m",
        st.centre_m - 0.5 * (back + front),
        1e-13 * size,
        ctx,
    );
    w.check("length_m", st.length_m - (front - back), 1e-13 * size, ctx);
    // cycle and phase, away from the instants where they switch (§4)
    let period = m.period();
    let tau = t - period * (t / period).floor();
    let near = |a: f64| (tau - a).abs() < 1e-6 || (tau - a - period).abs() < 1e-6;
    if !(near(0.0) || near(m.t_cold)) {
        let cycle = (t / period).floor() as u32 + 1;
        assert_eq!(st.cycle, cycle.min(m.cycles), "{}", ctx());
        let swell = tau < m.t_cold;
        assert_eq!(
            st.phase,
            if swell {
                gelcrawl::record::messages::PhaseName::Swell
            } else {
                gelcrawl::record::messages::PhaseName::Deswell
            },
            "{}",
            ctx()
        );
    }
    // anchor points: the velocity changes sign between the sliding nodes that bracket X_AP,
    // backward behind and forward ahead for an extending AP (§8)
    let stick = STICK_FACTOR * m.stick_scale();
    let v = &p.velocity_m_s;
    for ap in &st.anchor_points {
        let dx = m.l0 / ne as f64;
        let k = ap.reference_m / dx;
        assert!(
            k > 0.0 && k < ne as f64,
            "AP at X = {} outside the gel, {}",
            ap.reference_m,
            ctx()
        );
        let below = (0..=k.floor() as usize).rev().find(|&i| v[i].abs() > stick);
        let above = (k.ceil() as usize..=ne).find(|&i| v[i].abs() > stick);
        let (j, i) = (
            below.expect("a sliding node behind the AP"),
            above.expect("ahead"),
        );
        let (vj, vi) = (v[j], v[i]);
        assert!(
            vj * vi < 0.0,
            "no sign change across the AP at {}: {vj:e}, {vi:e}",
            ctx()
        );
        assert_eq!(ap.extending, vj < 0.0, "{}", ctx());
        assert!(
            ap.position_m >= p.x_m[j] && ap.position_m <= p.x_m[i],
            "AP position {} outside [{}, {}] at {}",
            ap.position_m,
            p.x_m[j],
            p.x_m[i],
            ctx()
        );
    }
}

/// Runs one case and checks every message; returns what it counted.
fn check_case(sets: &[&str], exact: bool) -> Counts {
    let rec = record(sets);
    let m = Model::of(&rec);
    assert_eq!(m.exact, exact);
    let mut w = Worst::default();
    let mut n = Counts::default();
    let states: HashMap<u64, &StateMessage> = rec
        .states
        .iter()
        .filter(|s| s.message.record == RecordKind::Sample)
        .map(|s| (s.message.t_s.to_bits(), &s.message))
        .collect();
    assert!(rec.profiles.len() > 100, "{} profiles", rec.profiles.len());
    for p in &rec.profiles {
        let p = &p.message;
        let st = states
            .get(&p.t_s.to_bits())
            .unwrap_or_else(|| panic!("no state message at t = {}", p.t_s));
        check_profile(&m, p, st, &mut w, &mut n);
        check_state(&m, st, p, &mut w);
    }
    // the cycle ends: each last step is the centre's displacement since the previous cycle end
    let mut prev = None;
    let first = rec.states.first().map(|s| s.message.centre_m).unwrap();
    for s in rec
        .states
        .iter()
        .filter(|s| s.message.record == RecordKind::CycleEnd)
    {
        let s = &s.message;
        let c = s.finished_cycle.expect("a cycle end names its cycle");
        assert_eq!(c, prev.map(|(k, _)| k + 1).unwrap_or(1));
        let start = prev.map(|(_, x)| x).unwrap_or(first);
        let step = s.last_step_m.expect("a cycle end has a last step");
        w.check(
            "last_step_m",
            step - (s.centre_m - start),
            1e-12 * m.l0,
            || format!("cycle {c}"),
        );
        prev = Some((c, s.centre_m));
    }
    assert_eq!(
        prev.map(|(k, _)| k),
        Some(m.cycles),
        "every cycle ends in the file"
    );
    let mut worst: Vec<_> = w.0.into_iter().collect();
    worst.sort_by(|a, b| a.0.cmp(b.0));
    eprintln!("{sets:?}: {n:?}");
    for (what, r) in worst {
        eprintln!("  {what}: worst error {r:.2e} of its tolerance");
    }
    n
}

#[test]
fn default_case_exact_stick() {
    let n = check_case(&[], true);
    assert_eq!(n.stuck, n.at_rest);
}

#[test]
fn default_case_regularised_stick() {
    check_case(&["friction.stick=regularised"], false);
}

/// The locked crawler: most node samples are at rest (51 810 of them when this was written), each flagged stuck,
/// with the static wall reaction that balances its node. Inside the stuck core the stretch
/// stays at its value from the start of the stroke (uniform, the reference state's in the
/// first cycle), so neighbouring forces are equal and the reaction is exactly 0 there; it is
/// not 0 where the axial force changes along the core (measured: 24 547 of the 51 810).
#[test]
fn locked_case_exact_stick() {
    let n = check_case(&["friction.s_over_w=0.3"], true);
    assert!(n.at_rest * 2 > n.node_samples, "{n:?}");
    assert_eq!(n.stuck, n.at_rest);
    assert!(n.stuck_with_shear * 4 > n.stuck, "{n:?}");
}

/// The locked crawler under the regularised law: a stuck core (|v| <= 10 v_eps) at a large part
/// of the node samples (docs/model.md §11: 59 % of the last cycle's nodes).
#[test]
fn locked_case_regularised_stick() {
    let n = check_case(
        &["friction.s_over_w=0.3", "friction.stick=regularised"],
        false,
    );
    assert!(n.stuck * 4 > n.node_samples, "{n:?}");
}
