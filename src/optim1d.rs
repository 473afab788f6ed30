//! One-dimensional root finding and maximisation on a bracket: Brent's root finder and the one
//! maximiser used by the quasi-static optimum c* ([`crate::compare::optimum`]) and by
//! `optimize`'s one-variable refinement ([`crate::optimize`]).
//!
//! The maximiser [`maximise`] takes its step rule as a parameter, because its two users differ
//! in what they start from and must keep their results:
//! * [`Rule::Golden`]: golden-section search on a bracket, two interior points, for a
//!   unimodal function known only by its bracket (the c* refinement); a failed (NaN)
//!   evaluation never wins; runs until the bracket is below `tol`.
//! * [`Rule::Brent`]: Brent's method (parabolic interpolation safeguarded by golden-section
//!   steps) from an interior point whose value is known (the best grid point of `optimize`);
//!   stops when the bracket is below 2 `tol` or after `max_evals` evaluations.
//!
//! Both call a fallible function (`Result<f64, E>`; the quasi-static one cannot fail) and
//! return the same [`Maximum`].

/// Root of `f` in [a, b] by Brent's method (inverse quadratic interpolation safeguarded by
/// bisection), to an absolute tolerance `tol` in x. Requires f(a) and f(b) of opposite signs
/// (or one of them zero); returns None otherwise or if f is not finite.
pub fn brent_root(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> Option<f64> {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if !(fa.is_finite() && fb.is_finite()) || fa * fb > 0.0 {
        return None;
    }
    if fa == 0.0 {
        return Some(a);
    }
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..200 {
        if fb * fc > 0.0 {
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, b, c) = (b, c, b);
            (fa, fb, fc) = (fb, fc, fb);
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol1 || fb == 0.0 {
            return Some(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // interpolation: secant if two points, inverse quadratic if three
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let (qa, r) = (fa / fc, fb / fc);
                (
                    s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0)),
                    (qa - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol1 { d } else { tol1.copysign(m) };
        fb = f(b);
        if !fb.is_finite() {
            return None;
        }
    }
    Some(b)
}

/// The step rule of [`maximise`] (see the module comment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// Golden-section search on the bracket, until it is shorter than `tol`.
    Golden,
    /// Brent's parabolic steps from the interior point `x0` of known value `f0`, at most
    /// `max_evals` evaluations, until the bracket is below 2 `tol` (or 1e-12 |x| if larger).
    Brent { x0: f64, f0: f64, max_evals: usize },
}

/// The maximum found: the point, its value and the evaluations of f spent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Maximum {
    pub x: f64,
    pub value: f64,
    pub evaluations: usize,
}

/// Maximiser of `f` on the bracket [a, b] to the absolute tolerance `tol` in x by the step
/// rule `rule`; an error of `f` ends the search and is returned.
pub fn maximise<E>(
    f: impl FnMut(f64) -> Result<f64, E>,
    a: f64,
    b: f64,
    tol: f64,
    rule: Rule,
) -> Result<Maximum, E> {
    match rule {
        Rule::Golden => golden(f, a, b, tol),
        Rule::Brent { x0, f0, max_evals } => brent(f, a, b, x0, f0, tol, max_evals),
    }
}

fn golden<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    a: f64,
    b: f64,
    tol: f64,
) -> Result<Maximum, E> {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x1 = b - INV_PHI * (b - a);
    let mut x2 = a + INV_PHI * (b - a);
    // a failed (NaN) evaluation never wins
    let mut g = |x: f64| -> Result<f64, E> {
        let v = f(x)?;
        Ok(if v.is_nan() { f64::NEG_INFINITY } else { v })
    };
    let (mut f1, mut f2) = (g(x1)?, g(x2)?);
    let mut evaluations = 2;
    while b - a > tol {
        if f1 >= f2 {
            b = x2;
            (x2, f2) = (x1, f1);
            x1 = b - INV_PHI * (b - a);
            f1 = g(x1)?;
        } else {
            a = x1;
            (x1, f1) = (x2, f2);
            x2 = a + INV_PHI * (b - a);
            f2 = g(x2)?;
        }
        evaluations += 1;
    }
    let (x, value) = if f2 > f1 { (x2, f2) } else { (x1, f1) };
    Ok(Maximum {
        x,
        value,
        evaluations,
    })
}

fn brent<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    mut a: f64,
    mut b: f64,
    x0: f64,
    fx0: f64,
    tol: f64,
    max_evals: usize,
) -> Result<Maximum, E> {
    const CGOLD: f64 = 0.381_966_011_250_105;
    // minimise g = −f
    let (mut x, mut w, mut v) = (x0, x0, x0);
    let (mut fxv, mut fw, mut fv) = (-fx0, -fx0, -fx0);
    let (mut d, mut e): (f64, f64) = (0.0, 0.0);
    let mut evaluations = 0;
    for _ in 0..max_evals {
        let xm = 0.5 * (a + b);
        let tol1 = tol.max(1e-12 * x.abs());
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fxv - fv);
            let mut q = (x - v) * (fxv - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let etemp = e;
            e = d;
            if p.abs() < (0.5 * q * etemp).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = -f(u)?;
        evaluations += 1;
        if fu <= fxv {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fxv);
            (x, fxv) = (u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    Ok(Maximum {
        x,
        value: -fxv,
        evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    #[test]
    fn brent_finds_roots() {
        let r = brent_root(|x| x * x - 2.0, 0.0, 2.0, 1e-14).unwrap();
        assert!((r - 2f64.sqrt()).abs() < 1e-13);
        let r = brent_root(|x| (x - 0.3).powi(3), 0.0, 1.0, 1e-12).unwrap();
        assert!((r - 0.3).abs() < 1e-4);
        assert!(brent_root(|x| x * x + 1.0, -1.0, 1.0, 1e-12).is_none());
    }

    #[test]
    fn golden_finds_maximum() {
        let m = maximise(
            |x| Ok::<_, Infallible>(-(x - 0.42).powi(2)),
            0.05,
            1.0,
            1e-6,
            Rule::Golden,
        )
        .unwrap();
        assert!((m.x - 0.42).abs() < 1e-6 && m.value <= 0.0);
        assert!(m.evaluations < 40);
    }

    #[test]
    fn brent_finds_a_parabola_vertex_in_few_evaluations() {
        let mut n = 0;
        let m = maximise(
            |x| {
                n += 1;
                Ok::<_, Infallible>(1.0 - (x - 0.37).powi(2))
            },
            0.0,
            1.0,
            1e-6,
            Rule::Brent {
                x0: 0.5,
                f0: 1.0 - 0.13f64.powi(2),
                max_evals: 50,
            },
        )
        .unwrap();
        assert!((m.x - 0.37).abs() < 1e-5, "{}", m.x);
        assert!((m.value - 1.0).abs() < 1e-9);
        assert!(n < 12, "{n} evaluations");
        assert_eq!(m.evaluations, n);
    }

    #[test]
    fn an_error_of_f_ends_the_search() {
        let mut calls = 0;
        let r = maximise(
            |x| {
                calls += 1;
                if calls == 3 { Err(x) } else { Ok(-x * x) }
            },
            -1.0,
            1.0,
            1e-9,
            Rule::Golden,
        );
        assert!(r.is_err() && calls == 3);
    }
}
