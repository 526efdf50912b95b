//! Newton refinement of root estimates, real-axis polishing, and clusters (multiple roots).

use super::argument::{count_roots, count_roots_fine};
use super::function::Characteristic;
use super::geometry::Rect;
use crate::quasipoly::modulus;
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
pub(crate) fn newton<F: Characteristic + ?Sized>(
    q: &F,
    s0: Complex64,
    tol: Tolerance,
    max_iterations: usize,
    max_move: f64,
) -> NewtonRun {
    let mut s = s0;
    for k in 1..=max_iterations {
        // an interrupted run stops here too (the finder then returns no result)
        if crate::interrupt::requested() {
            break;
        }
        let Some(ds) = q.newton_step(s) else {
            break;
        };
        if modulus(ds) == 0.0 {
            return NewtonRun {
                s,
                end: NewtonEnd::Converged,
                iterations: k,
            };
        }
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
pub(crate) fn newton_real<F: Characteristic + ?Sized>(
    q: &F,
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

/// A cluster of roots: `multiplicity` roots (with multiplicity) in the square of half-side
/// `radius` around `centre`, `centre` being their mean.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cluster {
    pub centre: Complex64,
    /// Half-side of the square the cluster was counted in (its membership test).
    pub radius: f64,
    /// A certified enclosure: every root of the cluster lies within it of `centre` (the
    /// half-diagonal of the smallest square around `centre` found to count `multiplicity`).
    pub enclosure: f64,
    pub multiplicity: usize,
    pub evaluations: usize,
}

/// Counts the roots around `s`, where Newton stalled or found an ill-conditioned root.
///
/// Near an `m`-fold root, `q` is below its rounding error in a disk of radius about
/// `(eps scale m! / |q^(m)|)^(1/m)`: the `m` roots of the floating-point `q` scatter there and no
/// method can separate them. So the square of half-side `rho` is grown from `rho0` (by 4) until
/// its count is certified, then taken 4 times larger, which holds the whole scatter; its count
/// is the multiplicity. The centre is the mean of the roots inside, from the trapezoidal rule
/// for `(1/2 pi i) \oint z q'(z)/q(z) dz` on the circle of half the square, which converges exponentially
/// and, unlike Newton's method, is not degraded by the multiplicity. With `on_axis` (real
/// coefficients and a square that would cross the real axis) the square is centred on the axis,
/// where the mean of a conjugate-symmetric cluster is real. `None` if no square up to `rho_max`
/// can be certified.
pub(crate) fn cluster<F: Characteristic + ?Sized>(
    q: &F,
    s: Complex64,
    rho0: f64,
    rho_max: f64,
    real_coefficients: bool,
) -> Option<Cluster> {
    let mut rho = rho0;
    let mut evaluations = 0;
    let centre_for = |rho: f64| {
        if real_coefficients && s.im.abs() < rho {
            Complex64::new(s.re, 0.0)
        } else {
            s
        }
    };
    let square = |c: Complex64, rho: f64| Rect {
        re_min: c.re - rho,
        re_max: c.re + rho,
        im_min: c.im - rho,
        im_max: c.im + rho,
    };
    while rho <= rho_max {
        let first = count_roots(q, &square(centre_for(rho), rho), false, false);
        let Ok(first) = first else {
            rho *= 4.0;
            continue;
        };
        evaluations += first.evaluations;
        // the scatter of a multiple root fits in a square 4 times larger
        let (c, rho, m) = {
            let wide = (4.0 * rho).min(rho_max.max(rho));
            let c = centre_for(wide);
            match count_roots(q, &square(c, wide), false, false) {
                Ok(n) => {
                    evaluations += n.evaluations;
                    (c, wide, n.roots)
                }
                Err(_) => (centre_for(rho), rho, first.roots),
            }
        };
        if m == 0 {
            return None;
        }
        let (c_tight, rho_tight) = (c, rho);
        // The mean is limited by the rounding of q on the circle relative to |q| there, which
        // grows like rho^m: take the largest square (up to rho_max) that holds no other root.
        let (mut c, mut rho) = (c, rho);
        for _ in 0..4 {
            let wide = 4.0 * rho;
            if wide > rho_max {
                break;
            }
            let cw = centre_for(wide);
            match count_roots(q, &square(cw, wide), false, false) {
                Ok(n) if n.roots == m => {
                    evaluations += n.evaluations;
                    (c, rho) = (cw, wide);
                }
                _ => break,
            }
        }
        // mean of the roots by the trapezoidal rule on a circle of half the square: a root
        // outside the square is then at least twice the radius away, and the rule's error
        // falls like 2^-n (on the inscribed circle it could fall like 0.9^n only)
        let n = 16 * m + 32;
        let r = 0.5 * rho;
        let mut sum = Complex64::new(0.0, 0.0);
        let mut count = Complex64::new(0.0, 0.0);
        for k in 0..n {
            let w = Complex64::from_polar(r, 2.0 * std::f64::consts::PI * k as f64 / n as f64);
            let z = c + w;
            let (v, dv) = q.eval_with_derivative(z);
            let f = dv / v * w; // dz = i w dtheta
            sum += z * f;
            count += f;
        }
        evaluations += n;
        let nf = n as f64;
        let (sum, count) = (sum / nf, count / nf);
        if (count.re - m as f64).abs() > 0.1 || count.im.abs() > 0.1 {
            return None; // the rule is not resolved: no trustworthy mean
        }
        let mut centre = sum / m as f64;
        if c.im == 0.0 {
            centre.im = 0.0; // conjugate-symmetric cluster on the axis
        }
        // the enclosure: the farthest corner of the first square that counted m roots, then
        // squares around the mean halved while they still count m (down to the scatter)
        let far = Complex64::new(
            (centre.re - c_tight.re).abs() + rho_tight,
            (centre.im - c_tight.im).abs() + rho_tight,
        );
        let mut enclosure = far.norm();
        let mut half = enclosure;
        for _ in 0..16 {
            half /= 2.0;
            match count_roots_fine(q, &square(centre, half)) {
                Ok(n) if n.roots == m => {
                    evaluations += n.evaluations;
                    enclosure = half * std::f64::consts::SQRT_2;
                }
                _ => break,
            }
        }
        return Some(Cluster {
            centre,
            radius: rho,
            enclosure,
            multiplicity: m,
            evaluations,
        });
    }
    None
}
