//! The velocity problem with the exact (set-valued) Coulomb stick, docs/friction.md and
//! docs/model.md §6-7: minimise
//!   Psi(v) = sum_e [ A_e s_e dv_e + visc_e dv_e^2 / 2 ] + sum_i [ phi_i(v_i) + drag_i v_i^2 / 2 ],
//!   phi_i(v) = cap+_i max(v, 0) + cap-_i max(-v, 0),
//! cap+-_i = a_i p_i mu+- the node's friction capacities. Psi is a strictly convex quadratic
//! (tridiagonal Hessian H, a Stieltjes matrix: positive diagonal, non-positive off-diagonals,
//! diagonally dominant, strictly by the lubrication drag) plus a separable piecewise-linear
//! term. Its optimality conditions, with g(v) = H v + b the gradient of the smooth part and
//! lambda = -g the force the wall must supply, are
//!   v_i > 0: lambda_i = cap+_i,   v_i < 0: lambda_i = -cap-_i,   v_i = 0: -cap-_i <= lambda_i <= cap+_i.
//!
//! They are solved by the primal-dual active-set method, i.e. the semismooth Newton method on
//! the complementarity function v_i - prox(v_i + lambda_i / c_i) (Hintermüller, Ito & Kunisch
//! 2003; Stadler 2004 for exactly this "simplified friction" problem): from the current
//! (v, lambda) classify each node with t_i = lambda_i + c_i v_i as sliding forward (t_i > cap+_i),
//! backward (t_i < -cap-_i) or stuck, then solve the linear system with v_i = 0 on the stuck
//! nodes and the sliding friction force on the others. That system is H with the stuck rows
//! replaced by identity rows: tridiagonal, its non-trivial blocks principal submatrices of H, so
//! one Thomas sweep without pivoting solves it in O(N). The iteration stops when the
//! classification reproduces itself after a full step — then the conditions above hold exactly,
//! and the stuck nodes are at rest exactly (v_i = 0.0) — or when the optimality residual, which
//! involves no v_eps, is at round-off level (a node exactly at its capacity may flip between the
//! sets).
//!
//! Globalisation (docs/friction.md): the plain iteration can cycle (two-sided bounds; a stretch
//! classified sliding on both sides of its true stick point slides on the drag alone and
//! overshoots), so every step is made a descent step of Psi. A full step is taken when it does
//! not raise Psi; otherwise Psi is minimised exactly along the step direction (Psi is convex and
//! piecewise quadratic along any line: one sorted pass over the nodes' sign changes). If the
//! active-set direction is not a descent direction at all, the direction is that of the smooth
//! quadratic Psi equals on the current face (nodes at rest held at rest, the others keeping their
//! sign), releasing from rest the nodes whose wall force exceeds capacity, and as the last
//! resort only the most violated one: the primal active-set step of convex quadratic
//! programming (Nocedal & Wright, Numerical Optimization, 2nd ed., §16.5), which descends
//! whenever v is not optimal. Psi decreases strictly at every step, and Psi is strictly convex
//! (the drag), so the iteration cannot cycle. Such steps can be slow (a stick/slip front moving
//! about one node per step), so an unsettled solve restarts from the minimiser of the
//! regularised potential, with a v_eps lowered tenfold at each restart (a continuation whose
//! classification tends to the exact one); that minimiser is only a starting point.
//! Every parameter of the method is in [`CoulombParameters`].

use super::{Coefficients, Crawler, VelocityError, Workspace};

/// The numerical knobs of the exact-stick velocity solve, in one place. None of them changes
/// the converged solution (the iteration ends on an exact classification or a round-off level
/// residual); `c_scale` and the cap only change how many iterations that takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombParameters {
    /// The complementarity constant c_i = c_scale H_ii [N s/m]: how strongly the current
    /// velocity, against the current force, decides the next classification.
    pub c_scale: f64,
    /// Optimality residual (largest force violation of the conditions above, relative to the
    /// largest element force or node capacity) accepted when the classification still changes.
    pub residual_tol: f64,
    /// Relative size of the last step (against max |v|) below which a round-off residual ends
    /// the iteration although a node at a tie still flips its classification.
    pub step_tol: f64,
    /// Round-off slack of the descent test of a full step: Psi may rise by this fraction of the
    /// magnitude of the terms of its change (a full step at the solution changes Psi by
    /// round-off only).
    pub descent_slack: f64,
    /// Iterations after which, still unsettled, the iteration restarts once from the
    /// minimiser of the regularised potential with `predictor_v_eps` (the line-searched Newton
    /// of `velocity`): from a cold start the active-set iteration moves a stick/slip front by
    /// about one node per iteration, the smooth Newton places it at once. A starting guess only
    /// (its creeping nodes set at rest); the globalised iteration then ends at the exact law's
    /// solution.
    pub predictor_after: usize,
    /// Regularisation velocity of that predictor [m/s] (not the scenario's v_eps).
    pub predictor_v_eps: f64,
    /// Levels of the predictor's continuation: v_eps = predictor_v_eps, / 10, / 100, ...
    pub predictor_levels: usize,
    /// Iterations from one level's predictor before the next level is tried.
    pub predictor_budget: usize,
    /// Predictor nodes slower than predictor_creep x predictor_v_eps start the iteration at rest.
    pub predictor_creep: f64,
    /// Largest number of iterations (linear solves) of one velocity solve.
    pub max_iterations: usize,
    /// Iterations (of each start) that begin with front proposals ([`walk_fronts`],
    /// [`place_reversal`]): a stick/slip front then moves as far as the force balance asks in
    /// one step instead of one node per step. A proposal whose step would raise Psi is dropped
    /// for the plain step; after these iterations the plain globalised iteration goes on (a
    /// proposal can flip a node at a tie back and forth). 0 turns them off.
    pub fronts: usize,
}

/// The default knobs of the exact-stick solve (measured in docs/friction.md), the `coulomb`
/// field of [`super::SolverParameters`].
pub const COULOMB: CoulombParameters = CoulombParameters {
    c_scale: 1.0,
    residual_tol: 1e-11,
    step_tol: 1e-12,
    descent_slack: 1e-12,
    predictor_after: 8,
    predictor_v_eps: 1e-9,
    predictor_levels: 5,
    predictor_budget: 30,
    predictor_creep: 10.0,
    max_iterations: 200,
    fronts: 4,
};

/// Which nodes at rest loaded beyond capacity a primal active-set direction releases.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Release {
    Pdas,
    All,
    None,
    Worst,
}

/// Relative margin (of cap+ + cap-) by which a node's wall force must exceed its capacity for
/// the front walk to release it: a tie left to the plain iteration.
const WALK_MARGIN: f64 = 1e-9;

/// A node's classification in the active-set iteration, stored in `Workspace::active`: held at
/// rest by the wall, or sliding forward (+x, against mu_plus) or backward (against mu_minus).
/// One byte per node, its discriminant the sign of the sliding direction.
#[repr(i8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NodeState {
    Backward = -1,
    #[default]
    Stuck = 0,
    Forward = 1,
}

impl NodeState {
    /// The sliding direction: -1, 0 or +1.
    #[inline(always)]
    pub fn sign(self) -> f64 {
        f64::from(self as i8)
    }

    /// The state of sliding direction `sign` (+1 forward, -1 backward, 0 at rest). The
    /// classification pass does not build its states this way: it picks the variant and the
    /// row's right-hand side in one compare chain, as the bare i8 codes compiled (a state built
    /// from comparison signs, then matched again for the row, cost +3 % instructions on the
    /// default run at N = 100; callgrind).
    #[inline(always)]
    pub fn of_sign(sign: i8) -> NodeState {
        match sign {
            1 => NodeState::Forward,
            -1 => NodeState::Backward,
            _ => NodeState::Stuck,
        }
    }
}

/// One pass over the chain at v: the force the wall must supply lambda_i = -g_i(v) (written to
/// `lambda_out`), each node's next classification written to `active`, the right-hand side of
/// the next Newton step (minus the residual of the active-set equations at v: g_i + cap+_i = 0
/// forward, g_i - cap-_i = 0 backward, v_i = 0 stuck) written to `rhs`, whether any
/// classification changed, and the optimality residual of v relative to the force scale.
/// FACE classifies by the face of v instead (a moving node keeps its direction, a node at rest
/// is released only when its wall force exceeds the capacity): the primal active-set step.
#[inline(always)]
fn classify<const FACE: bool>(
    c: &Coefficients,
    v: &[f64],
    active: &mut [NodeState],
    rhs: &mut [f64],
    lambda_out: &mut [f64],
    c_scale: f64,
) -> (bool, f64) {
    let n = c.force0.len();
    let (force0, visc) = (&c.force0[..n], &c.visc[..n]);
    let (cap_plus, cap_minus) = (&c.capacity_plus[..=n], &c.capacity_minus[..=n]);
    let (drag, diag0) = (&c.node_drag[..=n], &c.diag0[..=n]);
    let (v, active, rhs) = (&v[..=n], &mut active[..=n], &mut rhs[..=n]);
    let lambda_out = &mut lambda_out[..=n];
    let mut changed = false;
    let (mut resid, mut scale, mut scale_force) = (0.0f64, 0.0f64, 0.0f64);
    let mut left_force = 0.0;
    for i in 0..=n {
        let right_force = if i < n {
            scale_force = fmax(scale_force, force0[i].abs());
            force0[i] + visc[i] * (v[i + 1] - v[i])
        } else {
            0.0
        };
        let x = v[i];
        let (cp, cm) = (cap_plus[i], cap_minus[i]);
        scale = fmax(scale, fmax(cp, cm));
        // the force the wall must supply for balance: F_i - F_(i-1) - drag v
        let lambda = right_force - left_force - drag[i] * x;
        lambda_out[i] = lambda;
        let r = if x > 0.0 {
            (lambda - cp).abs()
        } else if x < 0.0 {
            (lambda + cm).abs()
        } else {
            fmax(fmax(lambda - cp, -cm - lambda), 0.0)
        };
        resid = fmax(resid, r);
        let t = if FACE {
            if x > 0.0 {
                f64::INFINITY
            } else if x < 0.0 {
                f64::NEG_INFINITY
            } else {
                lambda
            }
        } else {
            lambda + c_scale * diag0[i] * x
        };
        // the code and its row's right-hand side from the one compare chain (dispatching
        // again on the stored code cost instructions on the default run; callgrind)
        let (code, row) = if t > cp {
            (NodeState::Forward, lambda - cp)
        } else if t < -cm {
            (NodeState::Backward, lambda + cm)
        } else {
            (NodeState::Stuck, -x)
        };
        changed |= code as i8 != active[i] as i8;
        active[i] = code;
        rhs[i] = row;
        left_force = right_force;
    }
    let scale = fmax(fmax(scale, scale_force), f64::MIN_POSITIVE);
    (changed, resid / scale)
}

/// max(a, b) in one instruction for the running maxima of the passes below (f64::max also
/// orders NaNs, which costs several and chains them; the velocities' finiteness is checked by
/// [`solve_active`]).
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// phi_i(x) = cap+ max(x, 0) + cap- max(-x, 0), the friction part of a node's potential.
#[inline(always)]
fn phi(cp: f64, cm: f64, x: f64) -> f64 {
    if x > 0.0 { cp * x } else { -cm * x }
}

/// phi_i' along +t at x moving with rate d (the right derivative of t -> phi_i(x + t d)).
#[inline(always)]
fn phi_slope(cp: f64, cm: f64, x: f64, d: f64) -> f64 {
    let forward = if x != 0.0 { x > 0.0 } else { d > 0.0 };
    if forward { cp * d } else { -cm * d }
}

/// phi_i(x + d) - phi_i(x) without cancellation when x and x + d have the same sign.
#[inline(always)]
fn phi_change(cp: f64, cm: f64, x: f64, d: f64) -> f64 {
    let y = x + d;
    if x > 0.0 && y > 0.0 {
        cp * d
    } else if x < 0.0 && y < 0.0 {
        -cm * d
    } else {
        phi(cp, cm, y) - phi(cp, cm, x)
    }
}

/// Psi along the line v + t d, t >= 0: Psi(v + t d) - Psi(v) = A t^2 / 2 + sum_i
/// [phi_i(v_i + t d_i) - phi_i(v_i) - t lambda_i d_i], with A = d.H d > 0 (for d != 0) and
/// lambda = -g(v) from the classification pass at v. Returns A.
fn line_curvature(c: &Coefficients, d: &[f64]) -> f64 {
    let n = c.force0.len();
    let (visc, drag) = (&c.visc[..n], &c.node_drag[..=n]);
    let d = &d[..=n];
    let (mut a_visc, mut a_drag) = (0.0, 0.0);
    for i in 0..=n {
        if i < n {
            let dd = d[i + 1] - d[i];
            a_visc += visc[i] * dd * dd;
        }
        a_drag += drag[i] * d[i] * d[i];
    }
    a_visc + a_drag
}

/// The change of Psi of a full step d from v, and the magnitude of its terms (for the round-off
/// slack of the descent test), in one pass with the curvature d.H d of [`line_curvature`].
fn full_step_change(c: &Coefficients, v: &[f64], d: &[f64], lambda: &[f64]) -> (f64, f64) {
    let n = c.force0.len();
    let (visc, drag) = (&c.visc[..n], &c.node_drag[..=n]);
    let (cap_plus, cap_minus) = (&c.capacity_plus[..=n], &c.capacity_minus[..=n]);
    let (v, d, lambda) = (&v[..=n], &d[..=n], &lambda[..=n]);
    // independent accumulators: one chain of additions each, not two
    let (mut a_visc, mut a_drag) = (0.0, 0.0);
    let (mut change, mut size_phi, mut size_work) = (0.0, 0.0, 0.0);
    for i in 0..=n {
        if i < n {
            let dd = d[i + 1] - d[i];
            a_visc += visc[i] * dd * dd;
        }
        a_drag += drag[i] * d[i] * d[i];
        let dphi = phi_change(cap_plus[i], cap_minus[i], v[i], d[i]);
        let work = lambda[i] * d[i];
        change += dphi - work;
        size_phi += dphi.abs();
        size_work += work.abs();
    }
    let a = a_visc + a_drag;
    (change + 0.5 * a, size_phi + size_work + 0.5 * a)
}

/// Exact minimisation of the convex, piecewise quadratic t -> Psi(v + t d) over t >= 0, applied
/// to v: its derivative A t + B + sum_i d_i phi_i'(v_i + t d_i) is non-decreasing, with jumps
/// |d_i| (cap+_i + cap-_i) where node i crosses zero; the nodes' crossings are sorted and the
/// derivative's zero found in one pass. A node whose crossing is the minimiser is set at rest
/// exactly. Returns the step length, or None when d is not a descent direction (derivative
/// >= 0 at t = 0+: no decrease along d).
fn exact_line_search(
    c: &Coefficients,
    v: &mut [f64],
    d: &[f64],
    lambda: &[f64],
    breaks: &mut [(f64, u32)],
) -> Option<f64> {
    let n = c.force0.len();
    let (cap_plus, cap_minus) = (&c.capacity_plus[..=n], &c.capacity_minus[..=n]);
    let (v, d, lambda) = (&mut v[..=n], &d[..=n], &lambda[..=n]);
    let a = line_curvature(c, d);
    let mut slope = 0.0;
    let mut count = 0;
    for i in 0..=n {
        let (x, di) = (v[i], d[i]);
        slope += phi_slope(cap_plus[i], cap_minus[i], x, di) - lambda[i] * di;
        if x != 0.0 && di != 0.0 && (x > 0.0) != (di > 0.0) {
            breaks[count] = (-x / di, i as u32);
            count += 1;
        }
    }
    if !(slope < 0.0 && a > 0.0) {
        return None;
    }
    let breaks = &mut breaks[..count];
    breaks.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
    // walk the segments: on (t_k-1, t_k) the derivative is a t + slope
    let mut t_star = f64::NAN;
    let mut at_break = None;
    for (k, &(tk, i)) in breaks.iter().enumerate() {
        let root = -slope / a;
        if root <= tk {
            t_star = root;
            break;
        }
        let i = i as usize;
        slope += d[i].abs() * (cap_plus[i] + cap_minus[i]);
        if a * tk + slope >= 0.0 {
            t_star = tk;
            at_break = Some(k);
            break;
        }
    }
    if t_star.is_nan() {
        t_star = -slope / a;
    }
    if !(t_star.is_finite() && t_star > 0.0) {
        return None;
    }
    for i in 0..=n {
        v[i] += t_star * d[i];
    }
    if let Some(k) = at_break {
        // the node(s) crossing zero at the minimiser stop there exactly
        for &(tk, i) in &breaks[k..] {
            if tk > t_star {
                break;
            }
            v[i as usize] = 0.0;
        }
    }
    Some(t_star)
}

/// The wall force node `j` at rest must supply when its left neighbour moves at `vl` and its
/// right neighbour at `vr` (docs/model.md §7): F_j - F_(j-1) with F_e = force0_e + visc_e dv_e.
#[inline(always)]
fn rest_force(c: &Coefficients, j: usize, vl: f64, vr: f64) -> f64 {
    let n = c.force0.len();
    let right = if j < n {
        c.force0[j] + c.visc[j] * vr
    } else {
        0.0
    };
    let left = if j > 0 {
        c.force0[j - 1] + c.visc[j - 1] * vl
    } else {
        0.0
    };
    right - left
}

/// The active-set system's right-hand side of a node classified `code` (docs/friction.md):
/// the residual lambda -+ cap of its sliding equation, or -v for a node held at rest: for the
/// front walk and the reversal placement (the classification writes it in its compare chain).
#[inline(always)]
fn row_rhs(code: NodeState, lambda: f64, cap_plus: f64, cap_minus: f64, v: f64) -> f64 {
    // a compare chain: callgrind counted more instructions for a match on the enum here
    if code == NodeState::Forward {
        lambda - cap_plus
    } else if code == NodeState::Backward {
        lambda + cap_minus
    } else {
        -v
    }
}

/// The release of a node at rest whose wall force would be `lambda`: Forward or Backward when it
/// exceeds a capacity, Stuck otherwise.
#[inline(always)]
fn release_code(lambda: f64, cp: f64, cm: f64) -> NodeState {
    let margin = WALK_MARGIN * (cp + cm);
    if lambda > cp + margin {
        NodeState::Forward
    } else if lambda < -cm - margin {
        NodeState::Backward
    } else {
        NodeState::Stuck
    }
}

/// Front walking (docs/friction.md): move every stick/slip front of the classification `active`
/// as far as the force balance of its sliding block asks, in two O(N) passes. The wall forces
/// of nodes inside a stuck block do not depend on the velocities (their elements carry only
/// their elastic force), so the active-set iteration alone moves a front by one node per
/// iteration, and the front moves by many nodes between two velocity solves at large N. Here
/// the forward pass eliminates each sliding block downward (Thomas, on the velocity equations
/// H v = -b - s cap of its nodes); at a block's last node, with the stuck node after it held at
/// rest, the elimination gives that last node's velocity exactly, hence the wall force the next
/// node must supply; if that exceeds its capacity the node is released and the block extended
/// by one row, O(1). The backward pass does the same upward. Velocities beyond a stuck node are
/// taken from v. Only the classification changes (and, for a released node, its row of the
/// right-hand side `rhs`: the residual lambda_i -+ cap of the sliding equation, `lambda` the
/// wall forces at v); the iteration verifies it like any other.
fn walk_fronts(
    c: &Coefficients,
    v: &[f64],
    active: &mut [NodeState],
    rhs: &mut [f64],
    lambda: &[f64],
) -> bool {
    let down = walk_pass::<true>(c, v, active, rhs, lambda);
    let up = walk_pass::<false>(c, v, active, rhs, lambda);
    down || up
}

/// One pass of [`walk_fronts`]: rows 0..=n downward (`DOWN`), else n..=0 upward. "Previous"
/// and "next" are in the pass's direction; the element between row i and the previous row is
/// i - 1 downward and i upward. (A const parameter, so that each direction compiles to its own
/// loop.)
fn walk_pass<const DOWN: bool>(
    c: &Coefficients,
    v: &[f64],
    active: &mut [NodeState],
    rhs: &mut [f64],
    lambda: &[f64],
) -> bool {
    let down = DOWN;
    let mut any = false;
    let n = c.force0.len();
    let (force0, visc) = (&c.force0[..n], &c.visc[..n]);
    let (cap_plus, cap_minus, diag0) = (
        &c.capacity_plus[..=n],
        &c.capacity_minus[..=n],
        &c.diag0[..=n],
    );
    let (v, active, rhs, lambda) = (&v[..=n], &mut active[..=n], &mut rhs[..=n], &lambda[..=n]);
    // a sliding row's right-hand side with the elements' elastic forces alone (v = 0)
    let elastic_rhs = |i: usize, code: NodeState| {
        let f = if i < n { force0[i] } else { 0.0 } - if i > 0 { force0[i - 1] } else { 0.0 };
        row_rhs(code, f, cap_plus[i], cap_minus[i], 0.0)
    };
    let (mut dp, mut yp, mut prev_sliding) = (0.0, 0.0, false);
    let (mut walked, mut walked_rhs) = (None, 0.0);
    for k in 0..=n {
        let i = if down { k } else { n - k };
        let code = active[i];
        if code == NodeState::Stuck {
            prev_sliding = false;
            continue;
        }
        let (mut d, mut y) = (diag0[i], elastic_rhs(i, code));
        if prev_sliding {
            let e = if down { i - 1 } else { i };
            let m = visc[e] / dp;
            d -= visc[e] * m;
            y += m * yp;
        }
        (dp, yp, prev_sliding) = (d, y, true);
        // the next row in the pass's direction, if it is at rest: a front
        let at_end = if down { i == n } else { i == 0 };
        if at_end {
            continue;
        }
        let j = if down { i + 1 } else { i - 1 };
        if active[j] != NodeState::Stuck {
            continue;
        }
        let vi = y / d;
        if walked == Some(i) && vi * code.sign() <= 0.0 {
            // released by the walk but it would move against its friction: at rest after
            // all, and this front stops here
            active[i] = NodeState::Stuck;
            rhs[i] = walked_rhs;
            prev_sliding = false;
            continue;
        }
        // rest_force takes the neighbours' velocities as (-v_left, v_right); the one beyond j
        // is v's
        let (vl, vr) = if down {
            (-vi, if j < n { v[j + 1] } else { 0.0 })
        } else {
            (if j > 0 { -v[j - 1] } else { 0.0 }, vi)
        };
        let code = release_code(rest_force(c, j, vl, vr), cap_plus[j], cap_minus[j]);
        if code != NodeState::Stuck {
            walked = Some(j);
            any = true;
            walked_rhs = rhs[j];
            active[j] = code;
            rhs[j] = row_rhs(code, lambda[j], cap_plus[j], cap_minus[j], v[j]);
        }
    }
    any
}

/// The classification with no node at rest and one reversal (backward then forward, or the
/// reverse) leaves the chain's rigid translation to the lubrication drag alone: its step slides
/// the whole chain at the net friction over the total drag (docs/friction.md). At the solution
/// the wall forces sum to -drag sum v (free ends: the element forces telescope), about zero, so
/// the node at rest where the motion reverses carries the net friction of the others. This
/// places the reversal at the node r where that balance fits its capacities, -(sum of the
/// others' sliding friction) in [-cap-_r, cap+_r], by one prefix-sum scan, and proposes that
/// classification (a proposal only: the iteration verifies it). Returns whether it changed
/// anything.
fn place_reversal(
    c: &Coefficients,
    v: &[f64],
    active: &mut [NodeState],
    rhs: &mut [f64],
    lambda: &[f64],
) -> bool {
    let n = c.force0.len();
    let (cap_plus, cap_minus) = (&c.capacity_plus[..=n], &c.capacity_minus[..=n]);
    let (v, active, rhs, lambda) = (&v[..=n], &mut active[..=n], &mut rhs[..=n], &lambda[..=n]);
    let (first, last) = (active[0], active[n]);
    if first == NodeState::Stuck || last == NodeState::Stuck || first == last {
        return false;
    }
    let mut reversals = 0;
    for i in 0..n {
        if active[i] == NodeState::Stuck {
            return false;
        }
        reversals += usize::from(active[i] != active[i + 1]);
    }
    if reversals != 1 {
        return false;
    }
    // the sliding friction s cap of node i on the side of the first or the last code
    let force = |code: NodeState, i: usize| {
        if code == NodeState::Forward {
            cap_plus[i]
        } else {
            -cap_minus[i]
        }
    };
    // before: nodes < r with the first code; after: nodes > r with the last code
    let mut after: f64 = (1..=n).map(|i| force(last, i)).sum();
    let mut before = 0.0;
    let mut found = None;
    for r in 0..=n {
        let others = before + after;
        if -others <= cap_plus[r] && -others >= -cap_minus[r] {
            found = Some(r);
            break;
        }
        before += force(first, r);
        if r < n {
            after -= force(last, r + 1);
        }
    }
    let Some(r) = found else {
        return false;
    };
    for i in 0..=n {
        let code = if i < r {
            first
        } else if i > r {
            last
        } else {
            NodeState::Stuck
        };
        if code != active[i] {
            active[i] = code;
            rhs[i] = row_rhs(code, lambda[i], cap_plus[i], cap_minus[i], v[i]);
        }
    }
    true
}

/// Solve the active-set Newton system in place: `x` holds the right-hand side from
/// [`classify`] and receives the step d. Rows of sliding nodes are those of H (diagonal
/// diag0_i, off-diagonals -visc), rows of stuck nodes identity rows (d_i = -v_i). Thomas
/// without pivoting (see the module comment), twisted like the regularised law's Newton
/// direction (`velocity::newton_direction`): rows 0..m are eliminated downward and rows n..m
/// upward in one interleaved loop, so two independent chains of divisions run at once, and
/// the back substitution runs outward from the middle row m; `inv` keeps the reciprocal
/// pivots. Returns max |d_i|, or None on a zero or non-finite pivot.
fn solve_active(
    c: &Coefficients,
    active: &[NodeState],
    x: &mut [f64],
    inv: &mut [f64],
) -> Option<f64> {
    let n = c.force0.len();
    let visc = &c.visc[..n];
    let diag0 = &c.diag0[..=n];
    let (active, x, inv) = (&active[..=n], &mut x[..=n], &mut inv[..=n]);
    // row i: lower entry -visc_(i-1), upper -visc_i when sliding; identity row when stuck
    let sliding = |i: usize| active[i] != NodeState::Stuck;
    let lower = |i: usize| {
        if i > 0 && sliding(i) {
            visc[i - 1]
        } else {
            0.0
        }
    };
    let upper = |i: usize| if i < n && sliding(i) { visc[i] } else { 0.0 };
    let diag = |i: usize| if sliding(i) { diag0[i] } else { 1.0 };
    let m = n / 2;
    // top chain: rows 0..m downward; the state is row i - 1's reciprocal pivot, eliminated
    // right-hand side and upper entry (magnitudes: the matrix's off-diagonals are -visc)
    let (mut inv_top, mut y_top, mut up_top) = (0.0, 0.0, 0.0);
    // bottom chain: rows n..m+1 upward; row j + 1's reciprocal pivot, right-hand side, lower
    let (mut inv_bot, mut y_bot, mut lo_bot) = (0.0, 0.0, 0.0);
    for k in 0..m {
        let i = k;
        let f = lower(i) * inv_top;
        y_top = x[i] + f * y_top;
        inv_top = 1.0 / (diag(i) - f * up_top);
        up_top = upper(i);
        inv[i] = inv_top;
        x[i] = y_top;
        let j = n - k;
        let f = upper(j) * inv_bot;
        y_bot = x[j] + f * y_bot;
        inv_bot = 1.0 / (diag(j) - f * lo_bot);
        lo_bot = lower(j);
        inv[j] = inv_bot;
        x[j] = y_bot;
    }
    if n - m > m {
        // the bottom chain's extra row m + 1
        let j = m + 1;
        let f = upper(j) * inv_bot;
        y_bot = x[j] + f * y_bot;
        inv_bot = 1.0 / (diag(j) - f * lo_bot);
        lo_bot = lower(j);
        inv[j] = inv_bot;
        x[j] = y_bot;
    }
    // the middle row takes both neighbours' eliminations
    let (mut d_mid, mut y_mid) = (diag(m), x[m]);
    if m > 0 {
        let f = lower(m) * inv_top;
        d_mid -= f * up_top;
        y_mid += f * y_top;
    }
    if m < n {
        let f = upper(m) * inv_bot;
        d_mid -= f * lo_bot;
        y_mid += f * y_bot;
    }
    let mid = y_mid / d_mid;
    inv[m] = 1.0 / d_mid;
    x[m] = mid;
    let mut dmax = mid.abs();
    // a zero or non-finite pivot anywhere shows in this sum (f64::max would drop a NaN)
    let mut sum = mid;
    // back substitution outward: d_i = (y_i + visc_i d_(i+1)) / pivot_i above the middle,
    // d_j = (y_j + visc_(j-1) d_(j-1)) / pivot_j below it (zero couplings for stuck rows)
    let (mut up, mut down) = (mid, mid);
    for k in 1..=m {
        let i = m - k;
        up = (x[i] + upper(i) * up) * inv[i];
        x[i] = up;
        dmax = fmax(dmax, up.abs());
        let j = m + k;
        down = (x[j] + lower(j) * down) * inv[j];
        x[j] = down;
        dmax = fmax(dmax, down.abs());
        sum += up + down;
    }
    if n - m > m {
        let j = n;
        down = (x[j] + lower(j) * down) * inv[j];
        x[j] = down;
        dmax = fmax(dmax, down.abs());
        sum += down;
    }
    (dmax.is_finite() && sum.is_finite()).then_some(dmax)
}

impl Crawler {
    /// The globalised active-set iteration from ws.v (see the module comment); the coefficients
    /// are in ws.coef. Iterations counted: linear solves.
    pub(super) fn coulomb(&self, ws: &mut Workspace) -> Result<usize, VelocityError> {
        let p = self.params.coulomb;
        match self.coulomb_from_warm_start(ws, p.predictor_after) {
            Err(VelocityError::NoConvergence(k)) if k == p.predictor_after => {
                // unsettled: restart from the regularised minimiser, lowering its v_eps tenfold
                // while the iteration from there still does not settle (see CoulombParameters)
                let mut total = k;
                let mut out = Err(VelocityError::NoConvergence(k));
                for level in 0..p.predictor_levels {
                    let v_eps = p.predictor_v_eps * 0.1f64.powi(level as i32);
                    let wall = crate::friction::WallLaw {
                        stick: crate::friction::Stick::Regularised { v_eps },
                        ..self.physics.wall
                    };
                    total += self.newton_with(&wall, ws)?;
                    let creep = p.predictor_creep * v_eps;
                    let saved = &mut ws.trial;
                    saved.copy_from_slice(&ws.v);
                    for x in ws.v.iter_mut() {
                        if x.abs() <= creep {
                            *x = 0.0;
                        }
                    }
                    let budget = if level + 1 == p.predictor_levels {
                        p.max_iterations
                    } else {
                        p.predictor_budget
                    };
                    out = self.coulomb_from_warm_start(ws, budget);
                    match out {
                        Ok(k) => {
                            out = Ok(total + k);
                            break;
                        }
                        Err(VelocityError::NoConvergence(k)) => {
                            total += k;
                            // the next level continues from this level's regularised minimiser
                            ws.v.copy_from_slice(&ws.trial);
                        }
                        Err(e) => return Err(e),
                    }
                }
                out
            }
            r => r,
        }
    }

    /// The globalised active-set iteration from ws.v, at most `max_iterations` linear solves.
    fn coulomb_from_warm_start(
        &self,
        ws: &mut Workspace,
        max_iterations: usize,
    ) -> Result<usize, VelocityError> {
        let p = &self.params.coulomb;
        let c = &ws.coef;
        let (v, d, lambda) = (&mut ws.v, &mut ws.step, &mut ws.grad);
        let (active, inv, breaks) = (&mut ws.active, &mut ws.work, &mut ws.breaks);
        // (v, lambda, active, rhs in d) are kept consistent at the top of every iteration,
        // except that the front proposals may have changed `active` (and its rows of d)
        classify::<false>(c, v, active, d, lambda, p.c_scale);
        // front proposals in the first `p.fronts` iterations only: from there on the plain
        // globalised iteration, which cannot cycle (module comment)
        let propose =
            |it: usize, v: &[f64], active: &mut [NodeState], d: &mut [f64], lambda: &[f64]| {
                it < p.fronts
                    && (walk_fronts(c, v, active, d, lambda)
                        | place_reversal(c, v, active, d, lambda))
            };
        let mut proposed = propose(0, v, active, d, lambda);
        for it in 0..max_iterations {
            let Some(dmax) = solve_active(c, active, d, inv) else {
                return Err(VelocityError::Singular);
            };
            let (change, size) = full_step_change(c, v, d, lambda);
            let descends = change <= p.descent_slack * size;
            if !descends && proposed {
                // the proposed fronts overshot: the plain active-set step instead
                classify::<false>(c, v, active, d, lambda, p.c_scale);
                proposed = false;
                continue;
            }
            if descends {
                // the full active-set step descends: take it
                let mut vmax = 0.0f64;
                for (x, dx) in v.iter_mut().zip(d.iter()) {
                    *x += dx;
                    vmax = fmax(vmax, x.abs());
                }
                let (changed, resid) = classify::<false>(c, v, active, d, lambda, p.c_scale);
                // done when the classification reproduces itself (the conditions hold
                // exactly), or, for a node exactly at its capacity flipping between two sets,
                // when the residual is at round-off and the step was already a refinement
                if !changed || (resid <= p.residual_tol && dmax <= p.step_tol * vmax) {
                    return Ok(it + 1);
                }
                proposed = propose(it + 1, v, active, d, lambda);
                continue;
            }
            // the full step raises Psi: a projected search along the active-set direction, then
            // along the primal active-set directions of the face of v, releasing every node at
            // rest loaded beyond capacity, none, or only the most violated one; each with the
            // exact minimisation of Psi along the line as the last resort (module comment)
            let mut moved = None;
            for release in [Release::Pdas, Release::All, Release::None, Release::Worst] {
                if release != Release::Pdas {
                    classify::<true>(c, v, active, d, lambda, p.c_scale);
                }
                if release == Release::None || release == Release::Worst {
                    let mut worst = (0.0f64, usize::MAX);
                    if release == Release::Worst {
                        for (i, &x) in v.iter().enumerate() {
                            if x == 0.0 && active[i] != NodeState::Stuck {
                                let (cp, cm) = (c.capacity_plus[i], c.capacity_minus[i]);
                                let excess = (lambda[i] - cp).max(-cm - lambda[i]) / (cp + cm);
                                if excess > worst.0 {
                                    worst = (excess, i);
                                }
                            }
                        }
                    }
                    for (i, &x) in v.iter().enumerate() {
                        if x == 0.0 && i != worst.1 {
                            active[i] = NodeState::Stuck;
                            d[i] = 0.0;
                        }
                    }
                }
                let dmax = if release == Release::Pdas {
                    dmax
                } else {
                    match solve_active(c, active, d, inv) {
                        Some(m) => m,
                        None => return Err(VelocityError::Singular),
                    }
                };
                moved = exact_line_search(c, v, d, lambda, breaks).map(|t| t * dmax);
                if moved.is_some() {
                    break;
                }
            }
            let (_, resid) = classify::<false>(c, v, active, d, lambda, p.c_scale);
            let vmax = v.iter().fold(0.0f64, |m, x| fmax(m, x.abs()));
            match moved {
                Some(step) if resid <= p.residual_tol && step <= p.step_tol * vmax => {
                    return Ok(it + 1);
                }
                Some(_) => {}
                None => {
                    // no direction descends: v is optimal up to round-off, or the solve is stuck
                    return if resid <= p.residual_tol.sqrt() {
                        Ok(it + 1)
                    } else {
                        Err(VelocityError::NoConvergence(it + 1))
                    };
                }
            }
        }
        Err(VelocityError::NoConvergence(max_iterations))
    }

    /// The optimality residual of velocities v for the exact law, relative to the largest
    /// element force or node capacity: the largest violation of the conditions of the module
    /// comment (sliding nodes: force balance with the sliding friction; nodes at rest: the
    /// force the wall must supply within [-cap-, cap+]). No v_eps enters, and at a solution the
    /// classification, hence the residual, does not depend on the complementarity constant, so
    /// the default's is used. `scratch` and `lambda` receive the step's right-hand side and the
    /// wall forces.
    pub fn coulomb_residual(
        c: &Coefficients,
        v: &[f64],
        active: &mut [NodeState],
        scratch: &mut [f64],
        lambda: &mut [f64],
    ) -> f64 {
        classify::<false>(c, v, active, scratch, lambda, COULOMB.c_scale).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two-ended Thomas sweep of [`solve_active`] solves the active-set system (sliding
    /// rows those of H, stuck rows identity rows) for every classification of chains of 1 to 7
    /// elements (odd and even node counts: the middle row and the bottom chain's extra row), to
    /// round-off: the system is diagonally dominant (the drag), so its condition number is
    /// below max diag / min drag = 10 here, and 1e-13 of the largest term leaves room for it.
    #[test]
    fn solve_active_solves_the_active_set_system() {
        for n in 1..=7usize {
            let mut c = Coefficients::new(n);
            for e in 0..n {
                c.visc[e] = 1.0 + 0.37 * e as f64 + 0.11 * (e * e % 5) as f64;
            }
            for i in 0..=n {
                c.node_drag[i] = 0.5 + 0.05 * i as f64;
                let left = if i > 0 { c.visc[i - 1] } else { 0.0 };
                let right = if i < n { c.visc[i] } else { 0.0 };
                c.diag0[i] = left + right + c.node_drag[i];
            }
            let rhs: Vec<f64> = (0..=n).map(|i| (1.3 * i as f64 + 0.7).sin()).collect();
            for pattern in 0u32..(1 << (n + 1)) {
                let active: Vec<NodeState> = (0..=n)
                    .map(|i| {
                        if pattern >> i & 1 == 1 {
                            NodeState::Stuck
                        } else {
                            NodeState::Forward
                        }
                    })
                    .collect();
                let mut x = rhs.clone();
                let mut inv = vec![0.0; n + 1];
                let dmax = solve_active(&c, &active, &mut x, &mut inv).expect("regular system");
                let largest = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(
                    dmax.is_finite() && dmax == largest,
                    "n = {n}, pattern {pattern:b}"
                );
                for i in 0..=n {
                    let row = if active[i] == NodeState::Stuck {
                        x[i]
                    } else {
                        let lower = if i > 0 { c.visc[i - 1] * x[i - 1] } else { 0.0 };
                        let upper = if i < n { c.visc[i] * x[i + 1] } else { 0.0 };
                        c.diag0[i] * x[i] - lower - upper
                    };
                    let scale = c.diag0[i] * largest + 1.0;
                    assert!(
                        (row - rhs[i]).abs() <= 1e-13 * scale,
                        "n = {n}, pattern {pattern:b}, row {i}: {row} against {}",
                        rhs[i]
                    );
                }
            }
        }
    }
}
