//! The gel's temperature as a weighted sum of first-order lags (docs/model.md §4, "Heat
//! conduction"): `kinetics.heat = "lag"` is one lag of weight 1 (`kinetics.thermal_lag`);
//! `"conduction"` the radial eigenmodes of the composite cylinder (gel, channel wall annulus,
//! convection to the bath), each a lag of its own time constant, weighted by its share of the
//! gel's cross-section mean temperature.
//!
//! The modes come from a cell-centred finite-volume discretisation in r (exact logarithmic
//! conductances between cell centres, the Robin condition to the bath through the outer half
//! cell), whose generalised eigenproblem K v = lambda C v is made symmetric tridiagonal by
//! C^(-1/2) and solved for its lowest [`HEAT_MODES`] eigenpairs by Sturm bisection and inverse
//! iteration: O(cells x modes), once per resolved scenario.

use crate::scenario::{Conduction, Kinetics};

/// The most modes a temperature history carries (fixed, so that a switch of the protocol and a
/// segment of the schedule stay `Copy`-sized and the right-hand side never allocates).
pub const HEAT_MODES: usize = 8;

/// Finite-volume cells across the gel's radius and across the wall (docs/model.md §4: the
/// slowest mode's time moves by about 1e-5 relative from this grid to four times finer).
pub const GEL_CELLS: usize = 200;
pub const WALL_CELLS: usize = 50;

/// The gel's cross-section mean temperature as `rest` x T_bath + sum_n weight_n y_n, each y_n a
/// first-order lag of the bath with time constant tau_n (`rest` = 1 - sum of the weights: the
/// modes left out, faster than the last kept, follow the bath at once).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeatModes {
    pub n: usize,
    pub tau: [f64; HEAT_MODES],
    pub weight: [f64; HEAT_MODES],
    pub rest: f64,
}

impl HeatModes {
    /// One lag of weight 1 (`kinetics.heat = "lag"`; 0 s: the gel at the bath's temperature).
    pub fn lag(tau: f64) -> HeatModes {
        let mut m = HeatModes {
            n: 1,
            tau: [0.0; HEAT_MODES],
            weight: [0.0; HEAT_MODES],
            rest: 0.0,
        };
        m.tau[0] = tau;
        m.weight[0] = 1.0;
        m
    }

    /// The modes of a scenario's kinetics for a gel of radius `radius` \[m\].
    pub fn of(k: &Kinetics, radius: f64) -> HeatModes {
        match &k.conduction {
            None => HeatModes::lag(k.thermal_lag),
            Some(c) => {
                let modes = composite_modes(&Cylinder::of(c, radius), GEL_CELLS, WALL_CELLS);
                HeatModes::from_modes(&modes)
            }
        }
    }

    /// The first [`HEAT_MODES`] of `modes` (tau, weight), slowest first.
    pub fn from_modes(modes: &[(f64, f64)]) -> HeatModes {
        let mut m = HeatModes {
            n: modes.len().min(HEAT_MODES),
            tau: [0.0; HEAT_MODES],
            weight: [0.0; HEAT_MODES],
            rest: 1.0,
        };
        for (i, &(tau, w)) in modes.iter().take(HEAT_MODES).enumerate() {
            m.tau[i] = tau;
            m.weight[i] = w;
            m.rest -= w;
        }
        m
    }

    /// The slowest time constant \[s\] (the lag-equivalent time).
    pub fn slowest(&self) -> f64 {
        self.tau[..self.n]
            .iter()
            .copied()
            .fold(0.0, crate::observe::max_or_nan)
    }

    /// The mean gel temperature rise after a unit step of the bath at t = 0, from rest.
    pub fn step_response(&self, t: f64) -> f64 {
        let mut y = self.rest;
        for i in 0..self.n {
            y += self.weight[i] * (1.0 - (-t / self.tau[i]).exp());
        }
        y
    }
}

/// The slowest time constant of a scenario's gel temperature \[s\]: `kinetics.thermal_lag`, or
/// the slowest conduction mode's for a gel of radius `radius` (the periodic solver's warm-up,
/// docs/periodic.md).
pub fn slowest_time(k: &Kinetics, radius: f64) -> f64 {
    match &k.conduction {
        None => k.thermal_lag,
        Some(c) => kth_time(&Cylinder::of(c, radius)),
    }
}

/// The slowest mode's time alone (one bisection, no eigenvector).
fn kth_time(cyl: &Cylinder) -> f64 {
    modes(cyl, GEL_CELLS, WALL_CELLS, 1)[0].0
}

/// The composite cylinder: a gel of radius `r_gel` in a wall annulus of thickness `wall`, in a
/// bath through the heat transfer coefficient `h`. Conductivities k \[W/m/K\], volumetric heat
/// capacities c \[J/m^3/K\]. `wall` = 0: a bare gel cylinder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    pub r_gel: f64,
    pub k_gel: f64,
    pub c_gel: f64,
    pub wall: f64,
    pub k_wall: f64,
    pub c_wall: f64,
    pub h: f64,
}

impl Cylinder {
    pub fn of(c: &Conduction, radius: f64) -> Cylinder {
        Cylinder {
            r_gel: radius,
            k_gel: c.gel_conductivity,
            c_gel: c.gel_heat_capacity,
            wall: c.wall_thickness,
            k_wall: c.wall_conductivity,
            c_wall: c.wall_heat_capacity,
            h: c.bath_h,
        }
    }
}

/// The lowest [`HEAT_MODES`] modes (tau \[s\], weight) of the composite cylinder discretised
/// with `gel_cells` cells across the gel and `wall_cells` across the wall (none when
/// `wall` = 0), slowest first. The weights of all the cells' modes sum to 1.
pub fn composite_modes(cyl: &Cylinder, gel_cells: usize, wall_cells: usize) -> Vec<(f64, f64)> {
    modes(cyl, gel_cells, wall_cells, HEAT_MODES)
}

/// As [`composite_modes`], for the lowest `count` modes.
pub fn modes(cyl: &Cylinder, gel_cells: usize, wall_cells: usize, count: usize) -> Vec<(f64, f64)> {
    let wall_cells = if cyl.wall > 0.0 { wall_cells } else { 0 };
    let n = gel_cells + wall_cells;
    // faces, conductivities and capacities per cell
    let mut faces = Vec::with_capacity(n + 1);
    for i in 0..=gel_cells {
        faces.push(cyl.r_gel * i as f64 / gel_cells as f64);
    }
    for i in 1..=wall_cells {
        faces.push(cyl.r_gel + cyl.wall * i as f64 / wall_cells as f64);
    }
    let k: Vec<f64> = (0..n)
        .map(|i| if i < gel_cells { cyl.k_gel } else { cyl.k_wall })
        .collect();
    let area: Vec<f64> = (0..n)
        .map(|i| 0.5 * (faces[i + 1] * faces[i + 1] - faces[i] * faces[i]))
        .collect();
    let cap: Vec<f64> = (0..n)
        .map(|i| area[i] * if i < gel_cells { cyl.c_gel } else { cyl.c_wall })
        .collect();
    let centre: Vec<f64> = (0..n).map(|i| 0.5 * (faces[i] + faces[i + 1])).collect();
    // conductance (per radian and length) between the centres of cells i and i + 1, and from
    // the last centre to the bath: 1 / (ln(r_face/r_i)/k_i + ln(r_{i+1}/r_face)/k_{i+1})
    let link: Vec<f64> = (0..n.saturating_sub(1))
        .map(|i| {
            let rf = faces[i + 1];
            1.0 / ((rf / centre[i]).ln() / k[i] + (centre[i + 1] / rf).ln() / k[i + 1])
        })
        .collect();
    let r_out = faces[n];
    let bath = 1.0 / ((r_out / centre[n - 1]).ln() / k[n - 1] + 1.0 / (cyl.h * r_out));
    // the symmetric tridiagonal C^(-1/2) K C^(-1/2)
    let mut diag = vec![0.0; n];
    let mut off = vec![0.0; n.saturating_sub(1)];
    for i in 0..n {
        let mut d = if i + 1 < n { link[i] } else { bath };
        if i > 0 {
            d += link[i - 1];
        }
        diag[i] = d / cap[i];
        if i + 1 < n {
            off[i] = -link[i] / (cap[i] * cap[i + 1]).sqrt();
        }
    }
    let gel_area: f64 = area[..gel_cells].iter().sum();
    let mut out = Vec::with_capacity(count);
    let mut u = vec![0.0; n];
    for m in 0..count.min(n) {
        let lambda = kth_eigenvalue(&diag, &off, m);
        eigenvector(&diag, &off, lambda, &mut u);
        // v = C^(-1/2) u (v^T C v = 1); 1 = sum beta_n v_n with beta_n = v^T C 1; the gel's
        // mean of v_n is g_n; weight beta_n g_n
        let beta: f64 = (0..n).map(|i| cap[i].sqrt() * u[i]).sum();
        let g: f64 = (0..gel_cells)
            .map(|i| area[i] * u[i] / cap[i].sqrt())
            .sum::<f64>()
            / gel_area;
        out.push((1.0 / lambda, beta * g));
    }
    out
}

/// The number of eigenvalues below `x` of the symmetric tridiagonal (diag, off) (Sturm).
fn below(diag: &[f64], off: &[f64], x: f64) -> usize {
    let mut count = 0;
    let mut q = 1.0;
    for i in 0..diag.len() {
        let b2 = if i > 0 { off[i - 1] * off[i - 1] } else { 0.0 };
        q = diag[i] - x - if i > 0 { b2 / q } else { 0.0 };
        if q == 0.0 {
            q = -f64::EPSILON * (diag[i].abs() + x.abs()).max(f64::MIN_POSITIVE);
        }
        if q < 0.0 {
            count += 1;
        }
    }
    count
}

/// The (0-based) `m`-th smallest eigenvalue by bisection on the Sturm count, to round-off.
fn kth_eigenvalue(diag: &[f64], off: &[f64], m: usize) -> f64 {
    let mut hi = 0.0f64;
    for i in 0..diag.len() {
        let r = if i > 0 { off[i - 1].abs() } else { 0.0 } + off.get(i).map_or(0.0, |b| b.abs());
        hi = hi.max(diag[i] + r);
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if below(diag, off, mid) > m {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The unit eigenvector of (diag, off) for the eigenvalue `lambda`, by inverse iteration
/// (tridiagonal solves of (A - lambda I) x = u).
fn eigenvector(diag: &[f64], off: &[f64], lambda: f64, u: &mut [f64]) {
    let n = diag.len();
    for (i, x) in u.iter_mut().enumerate() {
        *x = 1.0 + 1e-3 * i as f64 / n as f64;
    }
    let scale = diag.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    let tiny = f64::EPSILON * scale;
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    for _ in 0..4 {
        // Thomas algorithm on (A - lambda I)
        let mut piv = diag[0] - lambda;
        if piv.abs() < tiny {
            piv = tiny;
        }
        d[0] = u[0] / piv;
        for i in 1..n {
            c[i - 1] = off[i - 1] / piv;
            piv = diag[i] - lambda - off[i - 1] * c[i - 1];
            if piv.abs() < tiny {
                piv = tiny;
            }
            d[i] = (u[i] - off[i - 1] * d[i - 1]) / piv;
        }
        u[n - 1] = d[n - 1];
        for i in (0..n - 1).rev() {
            u[i] = d[i] - c[i] * u[i + 1];
        }
        let norm = u.iter().map(|x| x * x).sum::<f64>().sqrt();
        for x in u.iter_mut() {
            *x /= norm;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// J_n(x) = (1/pi) int_0^pi cos(n s - x sin s) ds by the trapezoid rule (periodic
    /// integrand: exponential convergence; 400 points are exact to round-off for x < 60).
    fn bessel(n: f64, x: f64) -> f64 {
        let m = 400;
        let h = std::f64::consts::PI / m as f64;
        let f = |s: f64| (n * s - x * s.sin()).cos();
        let mut sum = 0.5 * (f(0.0) + f(std::f64::consts::PI));
        for i in 1..m {
            sum += f(i as f64 * h);
        }
        sum * h / std::f64::consts::PI
    }

    /// The first `count` roots of b J1(b) = Bi J0(b).
    fn biot_roots(bi: f64, count: usize) -> Vec<f64> {
        let f = |b: f64| b * bessel(1.0, b) - bi * bessel(0.0, b);
        let mut roots = Vec::new();
        let (mut a, step) = (1e-9, 0.01);
        while roots.len() < count {
            let b = a + step;
            if f(a) * f(b) <= 0.0 {
                roots.push(crate::optim1d::brent_root(f, a, b, 1e-14).unwrap());
            }
            a = b;
        }
        roots
    }

    fn bare(h: f64) -> Cylinder {
        Cylinder {
            r_gel: 3e-3,
            k_gel: 0.6,
            c_gel: 4.18e6,
            wall: 0.0,
            k_wall: 0.2,
            c_wall: 2.2e6,
            h,
        }
    }

    /// A bare gel cylinder with a finite Biot number against the series solution of its mean
    /// temperature after a step of the bath, 1 - sum 4 Bi^2 / (b_n^2 (b_n^2 + Bi^2))
    /// exp(-b_n^2 alpha t / R^2), b_n J1(b_n) = Bi J0(b_n) (Carslaw & Jaeger 1959 §7.6):
    /// within 1e-3 at every t, and the weights and times mode by mode.
    #[test]
    fn a_bare_cylinder_follows_the_series_solution() {
        for bi in [0.5, 1.0, 5.0] {
            let cyl = bare(bi * 0.6 / 3e-3);
            let alpha = cyl.k_gel / cyl.c_gel;
            let modes = HeatModes::from_modes(&composite_modes(&cyl, GEL_CELLS, WALL_CELLS));
            let roots = biot_roots(bi, 60);
            let series = |t: f64| {
                roots
                    .iter()
                    .map(|b| {
                        4.0 * bi * bi / (b * b * (b * b + bi * bi))
                            * (-b * b * alpha * t / (3e-3f64 * 3e-3)).exp()
                    })
                    .sum::<f64>()
            };
            let mut worst = 0.0f64;
            for i in 0..=400 {
                let t = i as f64 * 0.25;
                let exact = 1.0 - series(t);
                worst = worst.max((modes.step_response(t) - exact).abs());
            }
            assert!(worst < 1e-3, "Bi = {bi}: mean temperature off by {worst:e}");
            // the slowest mode's time and weight
            let b = roots[0];
            let tau1 = 9e-6 / (b * b * alpha);
            let w1 = 4.0 * bi * bi / (b * b * (b * b + bi * bi));
            assert!(
                (modes.tau[0] / tau1 - 1.0).abs() < 1e-4,
                "{} vs {tau1}",
                modes.tau[0]
            );
            assert!(
                (modes.weight[0] - w1).abs() < 1e-4,
                "{} vs {w1}",
                modes.weight[0]
            );
        }
    }

    /// As Bi -> infinity with no wall, the slowest mode is the lag model's 11 s origin,
    /// R^2 / (2.405^2 alpha): within 1e-4 at Bi = 1e5 (the Robin term moves it by ~2/Bi, the
    /// grid by ~(2.405 / 200)^2 / 12).
    #[test]
    fn a_bare_cylinder_at_a_large_biot_number_has_the_lag_models_time() {
        let cyl = bare(1e5 * 0.6 / 3e-3);
        let alpha = cyl.k_gel / cyl.c_gel;
        let j01 = 2.404_825_557_695_773;
        let tau = 9e-6 / (j01 * j01 * alpha);
        let m = HeatModes::from_modes(&composite_modes(&cyl, GEL_CELLS, WALL_CELLS));
        assert!(
            (m.slowest() / tau - 1.0).abs() < 1e-4,
            "{} vs {tau}",
            m.slowest()
        );
        assert!((tau - 10.9).abs() < 0.1);
    }

    /// The composite cylinder (gel, the default printed wall, stirred bath) converges in the
    /// discretisation at second order: the slowest time and the step response against a grid
    /// 16 times finer, fitted over four doublings.
    #[test]
    fn the_composite_cylinder_converges_at_second_order() {
        let cyl = Cylinder {
            wall: 1.5e-3,
            h: 500.0,
            ..bare(0.0)
        };
        let fine = HeatModes::from_modes(&composite_modes(&cyl, 1600, 400));
        let mut errors = Vec::new();
        for s in [1usize, 2, 4, 8] {
            let m = HeatModes::from_modes(&composite_modes(&cyl, 25 * s, 6 * s));
            let mut e = (m.slowest() / fine.slowest() - 1.0).abs();
            for i in 1..=100 {
                let t = i as f64 * 2.0;
                e = e.max((m.step_response(t) - fine.step_response(t)).abs());
            }
            errors.push(e);
        }
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(order > 1.8, "order {order} from {errors:?}");
        }
    }

    #[test]
    fn the_weights_of_every_mode_sum_to_one() {
        let cyl = Cylinder {
            wall: 1.5e-3,
            h: 500.0,
            ..bare(0.0)
        };
        let all = modes(&cyl, 40, 10, 50);
        let sum: f64 = all.iter().map(|m| m.1).sum();
        assert!((sum - 1.0).abs() < 1e-12, "{sum}");
        assert!(all.windows(2).all(|w| w[0].0 > w[1].0));
    }
}
