//! Newton refinement of root estimates, real-axis polishing, and clusters (multiple roots).

use super::argument::{Rect, count_roots};
use crate::quasipoly::{Quasipolynomial, modulus};
use crate::tolerance::Tolerance;
use num_complex::Complex64;

/// How a Newton iteration ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum NewtonEnd {
    /// `|ds| <= abs + rel |s|`.
    Converged,
    /// The iterate left the disk of radius `max_move` around the start.
    MovedAway,
    /// The iteration cap was reached (typical of a multiple root, where Newton is linear and
    /// ends in rounding noise), or `q'` vanished.
    NotConverged,
}

/// Result of one Newton run.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NewtonRun {
    pub s: Complex64,
    pub end: NewtonEnd,
    pub iterations: usize,
}

/// Newton's method `s <- s - q(s)/q'(s)` from `s0`, stopping when `|ds| <= tol.abs + tol.rel |s|`.
pub(crate) fn newton(
    q: &Quasipolynomial,
    s0: Complex64,
    tol: Tolerance,
    max_iterations: usize,
    max_move: f64,
) -> NewtonRun {
    let mut s = s0;
    for k in 1..=max_iterations {
        let (v, dv) = q.eval_with_derivative(s);
        if modulus(v) == 0.0 {
            return NewtonRun {
                s,
                end: NewtonEnd::Converged,
                iterations: k,
            };
        }
        if modulus(dv) == 0.0 || !dv.is_finite() || !v.is_finite() {
            break;
        }
        let ds = v / dv;
        s -= ds;
        if modulus(s - s0) > max_move || !s.is_finite() {
            return NewtonRun {
                s,
                end: NewtonEnd::MovedAway,
                iterations: k,
            };
        }
        if tol.accepts(modulus(ds), modulus(s)) {
            return NewtonRun {
                s,
                end: NewtonEnd::Converged,
                iterations: k,
            };
        }
    }
    NewtonRun {
        s,
        end: NewtonEnd::NotConverged,
        iterations: max_iterations,
    }
}

/// Newton on the real axis (where `q` is real), from `x0`; `None` unless it converges within
/// `max_move` of `x0`.
pub(crate) fn newton_real(
    q: &Quasipolynomial,
    x0: f64,
    tol: Tolerance,
    max_move: f64,
) -> Option<(f64, usize)> {
    let mut x = x0;
    for k in 1..=60 {
        let (v, dv) = q.eval_with_derivative(Complex64::new(x, 0.0));
        if v.re == 0.0 {
            return Some((x, k));
        }
        if dv.re == 0.0 {
            return None;
        }
        let dx = v.re / dv.re;
        x -= dx;
        if (x - x0).abs() > max_move || !x.is_finite() {
            return None;
        }
        if tol.accepts(dx, x) {
            return Some((x, k));
        }
    }
    None
}

/// A cluster of roots: `multiplicity` roots (with multiplicity) in a small square around
/// `centre`, `centre` being their mean.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cluster {
    pub centre: Complex64,
    pub multiplicity: usize,
    pub evaluations: usize,
}

/// Looks for a cluster around `s`: the number of roots in squares of half-side `rho`, growing
/// from `rho0` until `q` on the square is resolved above rounding, and their mean from the
/// trapezoidal rule for `(1/2 pi i) \oint z q'(z)/q(z) dz` on the inscribed circle; the mean is
/// then polished by Newton's method for a root of known multiplicity `m`, `s <- s - m q/q'`,
/// which converges quadratically to an exact `m`-fold root. `None` if no square up to `rho_max`
/// can be certified.
pub(crate) fn cluster(
    q: &Quasipolynomial,
    s: Complex64,
    rho0: f64,
    rho_max: f64,
) -> Option<Cluster> {
    let mut rho = rho0;
    let mut evaluations = 0;
    while rho <= rho_max {
        let rect = Rect {
            re_min: s.re - rho,
            re_max: s.re + rho,
            im_min: s.im - rho,
            im_max: s.im + rho,
        };
        match count_roots(q, &rect, false) {
            Ok(c) if c.roots >= 1 => {
                evaluations += c.evaluations;
                let m = c.roots;
                // mean of the roots by the trapezoidal rule on the inscribed circle
                let n = 16 * m + 32;
                let r = 0.9 * rho;
                let mut sum = Complex64::new(0.0, 0.0);
                let mut count = Complex64::new(0.0, 0.0);
                for k in 0..n {
                    let w =
                        Complex64::from_polar(r, 2.0 * std::f64::consts::PI * k as f64 / n as f64);
                    let z = s + w;
                    let (v, dv) = q.eval_with_derivative(z);
                    let f = dv / v * w; // dz = i w dtheta
                    sum += z * f;
                    count += f;
                }
                evaluations += n;
                let nf = n as f64;
                let (sum, count) = (sum / nf, count / nf);
                if (count.re - m as f64).abs() > 0.1 || count.im.abs() > 0.1 {
                    // the circle is not resolved well enough: grow the square
                    rho *= 4.0;
                    continue;
                }
                let mut centre = sum / m as f64;
                // polish for an m-fold root while it reduces |q|
                let mf = m as f64;
                let mut best = modulus(q.eval(centre));
                for _ in 0..8 {
                    let (v, dv) = q.eval_with_derivative(centre);
                    evaluations += 1;
                    if modulus(dv) == 0.0 {
                        break;
                    }
                    let next = centre - v / dv * mf;
                    let val = modulus(q.eval(next));
                    evaluations += 1;
                    if val.partial_cmp(&best) != Some(std::cmp::Ordering::Less)
                        || modulus(next - centre) > 0.5 * rho
                    {
                        break;
                    }
                    best = val;
                    centre = next;
                }
                return Some(Cluster {
                    centre,
                    multiplicity: m,
                    evaluations,
                });
            }
            Ok(_) | Err(_) => rho *= 4.0,
        }
    }
    None
}
