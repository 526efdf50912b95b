//! Scalar root finding on a bracket (Brent's method), used where a sign change is certified.

use crate::tolerance::Tolerance;

/// A zero of a continuous function located inside a shrinking sign-change bracket.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BracketedRoot {
    /// The best point: the bracket end with the smaller `|f|`.
    pub root: f64,
    /// Final bracket `[lo, hi]`, containing a sign change (or an exact zero).
    pub bracket: [f64; 2],
    /// Function evaluations spent.
    pub evaluations: usize,
}

/// Brent's method (inverse quadratic interpolation, secant and bisection): finds a zero of `f`
/// in `[a, b]` given `fa = f(a)`, `fb = f(b)` of opposite signs (or one of them zero).
///
/// Stops when the bracket is narrower than `2 (tol.abs + tol.rel |x|)` (with `tol.rel` at least
/// machine epsilon) or an exact zero is hit. Bisection steps guarantee convergence; the
/// iteration cap (400) is far above what a bracket of doubles can need.
pub(crate) fn brent(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    tol: Tolerance,
) -> BracketedRoot {
    debug_assert!(fa * fb <= 0.0, "brent: no sign change on the bracket");
    let rel = tol.rel.max(f64::EPSILON);
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    let mut evaluations = 0;
    for _ in 0..400 {
        if (fb > 0.0) == (fc > 0.0) && fb != 0.0 && fc != 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 0.5 * (tol.abs + rel * b.abs());
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            break;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if (a - c).abs() <= 0.0 {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
        evaluations += 1;
    }
    BracketedRoot {
        root: b,
        bracket: [b.min(c), b.max(c)],
        evaluations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_cos_fixed_point_to_machine_precision() {
        let f = |x: f64| x.cos() - x;
        let r = brent(f, 0.0, 1.0, f(0.0), f(1.0), Tolerance::default());
        // Dottie number
        assert!((r.root - 0.739_085_133_215_160_6).abs() <= 2e-16);
        assert!(r.evaluations < 20);
        assert!(r.bracket[0] <= r.root && r.root <= r.bracket[1]);
    }

    #[test]
    fn handles_a_root_at_the_bracket_end() {
        let f = |x: f64| x - 2.0;
        let r = brent(f, 0.0, 2.0, f(0.0), f(2.0), Tolerance::default());
        assert!(r.root.to_bits() == 2.0f64.to_bits());
    }
}
