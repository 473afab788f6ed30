//! The discretised crawler: a Lagrangian chain of N elements (stretch lambda_e, hence polymer
//! fraction phi_e) and N+1 nodes (positions x_i, velocities v_i), docs/model.md §7.
//!
//! Element e carries the axial force (paper eq. 3.1 with the poroelastic law of docs/model.md §5)
//!   F_e = A_e [ s_eq(phi_e) + zeta k_e (v_{e+1} - v_e) / (lambda_e dX) ],
//! and node i the balance F_i - F_{i-1} + (wall friction on node i) = 0 with free ends
//! (F_{-1} = F_N = 0). At fixed lambda these N+1 equations are the stationarity conditions of
//! the strictly convex dissipation potential
//!   Psi(v) = sum_e [ A_e s_e dv_e + visc_e dv_e^2 / 2 ] + sum_i a_i psi_w(p_i, v_i),
//! dv_e = v_{e+1} - v_e, visc_e = A_e zeta k_e / (lambda_e dX), a_i the node's lateral wall
//! area 2 pi R l_i and psi_w the wall potential of [`crate::friction::WallLaw`]. The time
//! integrator sees only the reduced ODE in y = (lambda, x_0):
//!   d lambda_e/dt = (v_{e+1} - v_e)/dX,  d x_0/dt = v_0,
//! with v(lambda, t) from [`velocity`]; its exact Jacobian is assembled in [`Crawler::jacobian_factors`].

pub mod coulomb;
pub mod equations;
pub mod params;
pub mod velocity;

use crate::friction::WallLaw;
use crate::geometry::Confined;
use crate::material::{Gel, Mixing};
use crate::physics::Physics;
use crate::scenario::Scenario;
use crate::schedule::TemperatureSchedule;
use std::f64::consts::PI;

pub use params::SolverParameters;
pub use velocity::VelocityError;

/// Temperature-dependent coefficients at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forcing {
    /// Gel temperature \[K\].
    pub temperature: f64,
    pub mixing: Mixing,
    /// Poroelastic friction zeta = tau(T) K_ref [Pa s].
    pub zeta: f64,
}

/// Element and node coefficients of the velocity problem at fixed lambda (no allocation: the
/// buffers live in [`Workspace`]).
///
/// [`Crawler::coefficients`] fills the values every velocity solve needs; the derivatives with
/// respect to lambda (`dphi`, `darea`, `ds`, `dpn`) are filled only by
/// [`Crawler::coefficient_derivatives`] for the Jacobian, which is formed a few dozen times per
/// run against thousands of velocity solves.
#[derive(Debug, Clone, Default)]
pub struct Coefficients {
    /// Per element: phi, dphi/dlambda, A, dA/dphi, s_eq, ds_eq/dphi, p_n, dp_n/dphi, k, visc.
    pub phi: Vec<f64>,
    pub dphi: Vec<f64>,
    pub area: Vec<f64>,
    pub darea: Vec<f64>,
    pub s: Vec<f64>,
    pub ds: Vec<f64>,
    pub pn: Vec<f64>,
    pub dpn: Vec<f64>,
    pub k: Vec<f64>,
    pub visc: Vec<f64>,
    /// Per element: the equilibrium part A_e s_e of the axial force.
    pub force0: Vec<f64>,
    /// Per node: lateral wall area a_i and averaged normal pressure p_i.
    pub wall_area: Vec<f64>,
    pub node_pn: Vec<f64>,
    /// Per node, the velocity problem's constants: the friction capacities a_i p_i mu_plus and
    /// a_i p_i mu_minus \[N\], the lubrication drag a_i eta_w / h_lub, and the v-independent part
    /// of the Hessian diagonal visc_(i-1) + visc_i + a_i eta_w / h_lub.
    pub capacity_plus: Vec<f64>,
    pub capacity_minus: Vec<f64>,
    pub node_drag: Vec<f64>,
    pub diag0: Vec<f64>,
    /// The mixing law the coefficients were computed with (for the derivatives).
    pub mixing: Mixing,
}

impl Coefficients {
    pub fn new(n_elements: usize) -> Self {
        let e = vec![0.0; n_elements];
        let nd = vec![0.0; n_elements + 1];
        Self {
            phi: e.clone(),
            dphi: e.clone(),
            area: e.clone(),
            darea: e.clone(),
            s: e.clone(),
            ds: e.clone(),
            pn: e.clone(),
            dpn: e.clone(),
            k: e.clone(),
            visc: e.clone(),
            force0: e,
            wall_area: nd.clone(),
            node_pn: nd.clone(),
            capacity_plus: nd.clone(),
            capacity_minus: nd.clone(),
            node_drag: nd.clone(),
            diag0: nd,
            mixing: Mixing::default(),
        }
    }
}

/// Scratch memory of the velocity solve and the Jacobian assembly. The iterate, its gradient
/// and its v-dependent Hessian diagonal are kept for the current point and for the trial point,
/// and swapped when a trial is accepted.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    pub coef: Coefficients,
    pub v: Vec<f64>,
    pub grad: Vec<f64>,
    pub diag: Vec<f64>,
    /// a_i (majoriser curvature - curvature): what blending adds to the diagonal.
    pub extra: Vec<f64>,
    pub trial: Vec<f64>,
    pub trial_grad: Vec<f64>,
    pub trial_diag: Vec<f64>,
    pub trial_extra: Vec<f64>,
    pub step: Vec<f64>,
    /// Reciprocal pivots of the Thomas sweep.
    pub work: Vec<f64>,
    /// Exact stick law: each node's classification (stuck, sliding forward or backward, see
    /// [`coulomb`]).
    pub active: Vec<coulomb::NodeState>,
    /// Exact stick law: the breakpoints (step length, node) of the exact line search on Psi
    /// ([`coulomb`]), sorted in place.
    pub breaks: Vec<(f64, u32)>,
}

impl Workspace {
    pub fn new(n_elements: usize) -> Self {
        let nd = vec![0.0; n_elements + 1];
        Self {
            coef: Coefficients::new(n_elements),
            v: nd.clone(),
            grad: nd.clone(),
            diag: nd.clone(),
            extra: nd.clone(),
            trial: nd.clone(),
            trial_grad: nd.clone(),
            trial_diag: nd.clone(),
            trial_extra: nd.clone(),
            step: nd.clone(),
            work: nd,
            active: vec![coulomb::NodeState::Stuck; n_elements + 1],
            breaks: vec![(0.0, 0); n_elements + 1],
        }
    }
}

/// The Lagrangian mesh: N elements of reference length dX = L0 / N (docs/model.md §7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mesh {
    /// Number of elements N.
    pub n: usize,
    /// Reference element length dX = L0 / N \[m\].
    pub dx: f64,
}

impl Mesh {
    /// N equal elements over the reference length of `geom`.
    pub fn new(geom: &Confined, elements: usize) -> Mesh {
        Mesh {
            n: elements,
            dx: geom.reference_length / elements as f64,
        }
    }
}

/// The discretised crawler of one scenario: its resolved physics, the mesh and the numerical
/// knobs.
#[derive(Debug, Clone)]
pub struct Crawler {
    /// The scenario's resolved physics (gel, wall law, schedule, relaxation time, K_ref).
    pub physics: Physics,
    pub mesh: Mesh,
    /// Tolerances and iteration limits of the velocity solve and the integrator.
    pub params: SolverParameters,
}

impl Crawler {
    /// The crawler of a scenario on `numerics.elements` elements with the default
    /// [`SolverParameters`], resolving its physics (see [`Crawler::from_physics`] when the
    /// bundle is at hand).
    pub fn new(s: &Scenario) -> Crawler {
        Crawler::from_physics(&Physics::new(s), s.numerics.parameters)
    }

    /// The crawler of resolved physics on its scenario's `numerics.elements` elements, with the
    /// solver parameters `params`.
    pub fn from_physics(p: &Physics, params: SolverParameters) -> Crawler {
        Crawler {
            mesh: Mesh::new(p.geom(), p.scenario().numerics.elements),
            physics: p.clone(),
            params,
        }
    }

    pub fn geom(&self) -> &Confined {
        &self.physics.gel.geom
    }

    /// The gel's material law.
    #[inline]
    pub fn gel(&self) -> &Gel {
        &self.physics.gel
    }

    /// The wall law.
    #[inline]
    pub fn wall(&self) -> &WallLaw {
        &self.physics.wall
    }

    /// The bath temperature history and the gel temperature following it.
    pub fn schedule(&self) -> &TemperatureSchedule {
        &self.physics.schedule
    }

    /// Number of elements N.
    #[inline]
    pub fn n(&self) -> usize {
        self.mesh.n
    }

    /// Number of ODE states (N stretches and x_0).
    pub fn nstates(&self) -> usize {
        self.mesh.n + 1
    }

    pub fn forcing(&self, t: f64) -> Forcing {
        let p = &self.physics;
        let temperature = p.schedule.gel(t);
        Forcing {
            temperature,
            mixing: p.gel.mixing(temperature),
            zeta: p.tau(temperature) * p.k_ref,
        }
    }

    /// A smooth non-uniform state (lambda_e = base + amp sin(3 e/N), x_0 = 0), for tests and
    /// benchmarks of single evaluations.
    pub fn perturbed_state(&self, base: f64, amp: f64) -> Vec<f64> {
        let n = self.mesh.n;
        let mut y: Vec<f64> = (0..n)
            .map(|e| base + amp * (3.0 * e as f64 / n as f64).sin())
            .collect();
        y.push(0.0);
        y
    }

    /// The reference state: uniform lambda = 1, back end at x = 0.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut y = vec![1.0; self.mesh.n + 1];
        y[self.mesh.n] = 0.0;
        y
    }

    /// Fill the element and node coefficients at stretches `lambda` (all but the derivatives,
    /// see [`Coefficients`]). Returns false if some lambda is not admissible (non-finite, or so
    /// compressed that phi >= 1).
    pub fn coefficients(&self, lambda: &[f64], f: &Forcing, c: &mut Coefficients) -> bool {
        // local copies of the constants: `Crawler` holds the protocol's switch times behind a
        // Mutex, so `&self` is not `Freeze` and the compiler must assume the stores below may
        // change what it points to; reading them through `self` in the loop stopped their
        // hoisting out of it (+1.6 % instructions of a default run, docs/performance.md)
        let g = *self.geom();
        let (gel, mixing, zeta) = (self.physics.gel, f.mixing, f.zeta);
        let (n, dx) = (self.mesh.n, self.mesh.dx);
        let lambda = &lambda[..n];
        c.mixing = f.mixing;
        {
            let (phi_o, area_o, s_o) = (&mut c.phi[..n], &mut c.area[..n], &mut c.s[..n]);
            let (pn_o, k_o, visc_o) = (&mut c.pn[..n], &mut c.k[..n], &mut c.visc[..n]);
            let force0_o = &mut c.force0[..n];
            for e in 0..n {
                let l = lambda[e];
                let phi = g.phi(l).0;
                // one test for every inadmissible lambda: phi = phi0/lambda or
                // phi_c (lambda_c/lambda)^3 is NaN for a NaN lambda, 0 for +inf, infinite or
                // negative for lambda <= 0, and >= 1 when compressed too far
                if !(phi > 0.0 && phi < 1.0) {
                    return false;
                }
                let a = g.area(phi).0;
                let s = gel.stress(&mixing, phi).0;
                let k = g.k(phi);
                phi_o[e] = phi;
                area_o[e] = a;
                s_o[e] = s;
                pn_o[e] = gel.normal_pressure(phi).0;
                k_o[e] = k;
                visc_o[e] = a * zeta * k / (l * dx);
                force0_o[e] = a * s;
            }
        }
        let two_pi_r = 2.0 * PI * g.channel_radius;
        let w = &self.physics.wall;
        let (mu_plus, mu_minus, drag) = (w.mu_plus, w.mu_minus, w.drag);
        let (pn, visc) = (&c.pn[..n], &c.visc[..n]);
        let (wall_area, node_pn) = (&mut c.wall_area[..=n], &mut c.node_pn[..=n]);
        let (cap_plus, cap_minus) = (&mut c.capacity_plus[..=n], &mut c.capacity_minus[..=n]);
        let (node_drag, diag0) = (&mut c.node_drag[..=n], &mut c.diag0[..=n]);
        for i in 0..=n {
            let (len, p, visc_sum) = if i == 0 {
                (0.5 * lambda[0] * dx, pn[0], visc[0])
            } else if i == n {
                (0.5 * lambda[n - 1] * dx, pn[n - 1], visc[n - 1])
            } else {
                (
                    0.5 * (lambda[i - 1] + lambda[i]) * dx,
                    0.5 * (pn[i - 1] + pn[i]),
                    visc[i - 1] + visc[i],
                )
            };
            let a = two_pi_r * len;
            wall_area[i] = a;
            node_pn[i] = p;
            cap_plus[i] = a * p * mu_plus;
            cap_minus[i] = a * p * mu_minus;
            node_drag[i] = a * drag;
            diag0[i] = visc_sum + a * drag;
        }
        true
    }

    /// Fill the lambda-derivatives of the element coefficients (dphi, dA, ds_eq, dp_n) at the
    /// stretches the last [`Self::coefficients`] call used.
    pub fn coefficient_derivatives(&self, lambda: &[f64], c: &mut Coefficients) {
        // local copies, as in `coefficients`
        let (g, gel, mixing) = (*self.geom(), self.physics.gel, c.mixing);
        for e in 0..self.mesh.n {
            let (phi, dphi) = g.phi(lambda[e]);
            c.dphi[e] = dphi;
            c.darea[e] = g.area(phi).1;
            c.ds[e] = gel.stress(&mixing, phi).1;
            c.dpn[e] = gel.normal_pressure(phi).1;
        }
    }

    /// Axial force of element e at node velocities v.
    #[inline]
    pub fn element_force(c: &Coefficients, e: usize, v: &[f64]) -> f64 {
        c.force0[e] + c.visc[e] * (v[e + 1] - v[e])
    }

    /// Residual of the nodal force balance g_i = F_i - F_{i-1} + a_i tau_w(v_i) \[N\]
    /// (minus the gradient of the dissipation potential), in one pass with the wall terms of
    /// the velocity solve. With the exact stick law a node at rest takes the wall force that
    /// balances it clipped to its capacities [-cap-, cap+] (the optimality residual of
    /// [`coulomb`], in newtons).
    pub fn force_residual(&self, c: &Coefficients, v: &[f64], g: &mut [f64]) {
        let n = self.mesh.n;
        let (v, g) = (&v[..=n], &mut g[..=n]);
        let (cap_plus, cap_minus) = (&c.capacity_plus[..=n], &c.capacity_minus[..=n]);
        let drag = &c.node_drag[..=n];
        let (exact, v_eps) = (self.physics.wall.exact(), self.physics.wall.v_eps());
        let mut left = 0.0;
        for i in 0..=n {
            let right = if i < n {
                Self::element_force(c, i, v)
            } else {
                0.0
            };
            g[i] = if exact {
                // the exact law's wall force at rest is whatever balances, up to the capacity
                let r = right - left - drag[i] * v[i];
                let x = v[i];
                if x > 0.0 {
                    r - cap_plus[i]
                } else if x < 0.0 {
                    r + cap_minus[i]
                } else {
                    r - r.clamp(-cap_minus[i], cap_plus[i])
                }
            } else {
                let (_, slope, _, _) = WallLaw::node_terms(v_eps, cap_plus[i], cap_minus[i], v[i]);
                right - left - (slope + drag[i] * v[i])
            };
            left = right;
        }
    }

    /// Wall shear stress on the gel at node i, along +x \[Pa\] (the wall's force on the gel per
    /// unit wall area), from the law that ran, at converged velocities v (docs/model.md §6-7):
    /// under the regularised law, and at a sliding node under the exact law, tau_w(p_i, v_i);
    /// at a node at rest under the exact law, the static reaction that balances the node,
    /// tau_i = (F_(i-1) - F_i) / a_i (the drag vanishes at v = 0), i.e. -lambda_i / a_i with
    /// lambda_i the active-set multiplier of the stick constraint ([`coulomb`]), inside
    /// [-mu+ p_i, mu- p_i] at a solution. Computed on demand from the coefficients, no allocation.
    pub fn wall_shear(&self, c: &Coefficients, v: &[f64], i: usize) -> f64 {
        let n = self.mesh.n;
        if self.physics.wall.exact() && v[i] == 0.0 {
            let right = if i < n {
                Self::element_force(c, i, v)
            } else {
                0.0
            };
            let left = if i > 0 {
                Self::element_force(c, i - 1, v)
            } else {
                0.0
            };
            (left - right) / c.wall_area[i]
        } else {
            self.physics.wall.shear(c.node_pn[i], v[i])
        }
    }

    /// Force scale for relative force-balance checks: the largest |A s_eq| of any element.
    pub fn force_scale(c: &Coefficients) -> f64 {
        c.area
            .iter()
            .zip(&c.s)
            .map(|(a, s)| (a * s).abs())
            .fold(0.0, f64::max)
    }

    /// Right-hand side of the reduced ODE from converged velocities.
    pub fn rates(&self, v: &[f64], dy: &mut [f64]) {
        let inv = 1.0 / self.mesh.dx;
        for e in 0..self.mesh.n {
            dy[e] = (v[e + 1] - v[e]) * inv;
        }
        dy[self.mesh.n] = v[0];
    }

    /// Banded factors of the exact Jacobian of the reduced ODE at (lambda, v converged):
    /// the Hessian H of the dissipation potential (tridiagonal) and B = d grad / d lambda,
    /// written into `jac` (see [`crate::linsolve::ReducedJacobian`]). `c` holds the
    /// coefficients of the velocity solve at lambda; their derivatives are filled here.
    pub fn jacobian_factors(
        &self,
        lambda: &[f64],
        v: &[f64],
        c: &mut Coefficients,
        jac: &mut crate::linsolve::ReducedJacobian,
    ) {
        let n = self.mesh.n;
        self.coefficient_derivatives(lambda, c);
        let c = &*c;
        self.hessian(c, v, &mut jac.h_lower, &mut jac.h_diag, &mut jac.h_upper);
        let half_perimeter_dx = PI * self.geom().channel_radius * self.mesh.dx;
        // dF_e/dlambda_e at fixed v
        let dforce = |e: usize| {
            let dv = v[e + 1] - v[e];
            let dphi = c.dphi[e];
            let d_as = (c.darea[e] * c.s[e] + c.area[e] * c.ds[e]) * dphi;
            // visc = A zeta k / (lambda dX): d/dlambda = visc (dA/dphi dphi/A - 1/lambda)
            let dvisc = c.visc[e] * (c.darea[e] * dphi / c.area[e] - 1.0 / lambda[e]);
            d_as + dvisc * dv
        };
        for i in 0..=n {
            let (_, dpsi, _) = self.physics.wall.potential(c.node_pn[i], v[i]);
            let dpsi_dp = self.physics.wall.slope_per_pressure(v[i]);
            let ends = i == 0 || i == n;
            let pn_weight = if ends { 1.0 } else { 0.5 };
            // gradient_i = F_{i-1} - F_i + a_i psi_w'(p_i, v_i)
            jac.b_left[i] = if i > 0 {
                let e = i - 1;
                dforce(e)
                    + half_perimeter_dx * dpsi
                    + c.wall_area[i] * dpsi_dp * pn_weight * c.dpn[e] * c.dphi[e]
            } else {
                0.0
            };
            jac.b_right[i] = if i < n {
                -dforce(i)
                    + half_perimeter_dx * dpsi
                    + c.wall_area[i] * dpsi_dp * pn_weight * c.dpn[i] * c.dphi[i]
            } else {
                0.0
            };
        }
        if self.physics.wall.exact() {
            // exact stick: a node at rest stays at rest under small changes of lambda (its
            // force stays inside the capacity away from switching points), dv_i = 0: its row
            // of the implicit-function system becomes the identity with a zero right-hand side
            for i in 0..=n {
                if v[i] == 0.0 {
                    jac.h_lower[i] = 0.0;
                    jac.h_upper[i] = 0.0;
                    jac.h_diag[i] = 1.0;
                    jac.b_left[i] = 0.0;
                    jac.b_right[i] = 0.0;
                }
            }
        }
        jac.inv_dx = 1.0 / self.mesh.dx;
    }

    /// Tridiagonal Hessian of the dissipation potential at v.
    pub fn hessian(
        &self,
        c: &Coefficients,
        v: &[f64],
        lower: &mut [f64],
        diag: &mut [f64],
        upper: &mut [f64],
    ) {
        let n = self.mesh.n;
        for i in 0..=n {
            let (_, _, curv) = self.physics.wall.potential(c.node_pn[i], v[i]);
            let left = if i > 0 { c.visc[i - 1] } else { 0.0 };
            let right = if i < n { c.visc[i] } else { 0.0 };
            diag[i] = left + right + c.wall_area[i] * curv;
            lower[i] = -left;
            upper[i] = -right;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inadmissible_stretches_are_rejected() {
        let crawler = Crawler::new(&Scenario::embedded_default());
        let f = crawler.forcing(0.0);
        let mut c = Coefficients::new(crawler.n());
        let mut lambda = crawler.initial_state();
        lambda.truncate(crawler.n());
        assert!(crawler.coefficients(&lambda, &f, &mut c));
        // phi = phi0 / lambda >= 1 (compressed past the dry state)
        let dry = 0.999 * crawler.geom().phi0;
        for bad in [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            -0.5,
            dry,
        ] {
            lambda[7] = bad;
            assert!(!crawler.coefficients(&lambda, &f, &mut c), "lambda = {bad}");
        }
    }
}
