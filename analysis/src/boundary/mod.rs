//! The boundary dGamma of the stability region Gamma in the `(b1, b2)` plane (`docs/theory.md` section 3).
//!
//! For the normalised family `q(s) = s^2 + d a s + a^2 + (b1 + b2 s) e^{-h s}` (5), the points
//! `(b1, b2)` at which `q(i w) = 0` form the curve (9)
//!
//! ```text
//! b1(w) = a d w sin(w h) + (w^2 - a^2) cos(w h)
//! b2(w) = [(w^2 - a^2) sin(w h) - a d w cos(w h)] / w,     b2(0) = -a (d + a h)
//! ```
//!
//! and the curve returns to the line `b1 = -a^2` (where `q(0) = 0`) at `w_hat`, the first
//! solution of (7) in `(0, pi/h)`.

mod trace;

pub use trace::{Boundary, Branch, TraceSettings, TraceStatus, Vertex, trace_many};

use crate::check::{DELAY, FREQUENCY, ParameterError, RATIO, Range, positive, within};
use crate::quasipoly::Quasipolynomial;
use crate::scalar::brent;
use crate::tolerance::Tolerance;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Why the boundary could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BoundaryError {
    /// A parameter of the family broke its bound.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// (7) has no solution in `(0, pi/h)`: the curve never returns to `b1 = -a^2` there.
    #[error(
        "equation (7) has no solution w_hat in (0, pi/h) = (0, {w_max}) for a = {a}, d = {d}, h = {h}: the boundary curve does not return to b1 = -a^2 (a h >= pi/sqrt(2) is outside Theorem 1)"
    )]
    NoEndFrequency {
        /// `a` of (5).
        a: f64,
        /// `d` of (5).
        d: f64,
        /// Delay `h`.
        h: f64,
        /// `pi / h`.
        w_max: f64,
    },
}

/// The normalised DR family (5) with parameters `a, d, h > 0`; `b1, b2` are left free.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DrFamily {
    /// `a = wn`, rad/s.
    pub a: f64,
    /// `d = 2 zeta_bar`, dimensionless.
    pub d: f64,
    /// Delay `h`, s.
    pub h: f64,
}

/// A point `(b1, b2)` of the parameter plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoundaryPoint {
    /// `b1 = g1/m`, 1/s^2.
    pub b1: f64,
    /// `b2 = g2/m`, 1/s.
    pub b2: f64,
}

/// The end frequency `w_hat` of the boundary curve, with the bracket that certifies it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EndFrequency {
    /// `w_hat` in rad/s.
    pub w_hat: f64,
    /// A bracket `[lo, hi]` (rad/s) on which (7) changes sign; its width is the accuracy
    /// (a few ulps of `w_hat`).
    pub bracket: [f64; 2],
    /// Evaluations of (7) spent: the certified scan plus Brent's iterations.
    pub evaluations: usize,
}

impl DrFamily {
    /// A validated family: `a, d, h` finite and > 0.
    ///
    /// ```
    /// use analysis::boundary::DrFamily;
    /// let fam = DrFamily::new(13.823171288870784, 1.0, 0.012).unwrap();
    /// let end = fam.end_frequency().unwrap();
    /// assert!((end.w_hat - 139.99793).abs() < 1e-5);
    /// ```
    pub fn new(a: f64, d: f64, h: f64) -> Result<Self, ParameterError> {
        let f = Self { a, d, h };
        f.validate()?;
        Ok(f)
    }

    /// Checks `a, d, h` finite and > 0.
    pub fn validate(&self) -> Result<(), ParameterError> {
        positive("a", self.a)?;
        within("a", self.a, FREQUENCY)?;
        positive("d", self.d)?;
        within("d", self.d, RATIO)?;
        within("h", self.h, DELAY)?;
        // a h beyond 1e6 rad puts w_hat's bracket below the resolution of the sine
        within("a h", self.a * self.h, Range { lo: 0.0, hi: 1e6 })?;
        Ok(())
    }

    /// The boundary curve (9) at frequency `w >= 0`, including the limit `w -> 0`.
    ///
    /// Written with `sinc(x) = sin(x)/x` so that no case is singular:
    /// `b2(w) = (w^2 - a^2) h sinc(w h) - a d cos(w h)`.
    pub fn point(&self, w: f64) -> BoundaryPoint {
        let Self { a, d, h } = *self;
        let (sin, cos) = (w * h).sin_cos();
        let w2a2 = w * w - a * a;
        BoundaryPoint {
            b1: a * d * w * sin + w2a2 * cos,
            b2: w2a2 * h * sinc(w * h) - a * d * cos,
        }
    }

    /// `q(s)` of (5) for the given `(b1, b2)`.
    pub fn quasipolynomial(&self, p: BoundaryPoint) -> Quasipolynomial {
        let Self { a, d, h } = *self;
        Quasipolynomial::new(
            vec![0.0, h],
            vec![vec![a * a, d * a, 1.0], vec![p.b1, p.b2]],
        )
        .expect("a validated DR family has finite, nonzero coefficients")
    }

    /// `w_hat`: the first frequency in `(0, pi/h]` at which the curve returns to `b1 = -a^2`,
    /// i.e. the first zero of (7).
    ///
    /// Method that cannot miss it: with `x = w h`, (7) divided by `w` reads
    /// `H(x) = a d h sinc(x) + cos(x) + (a h)^2 / 2 sinc(x/2)^2 = 0`, `H(0) = 1 + a d h + (a h)^2/2 > 0`.
    /// `H` is Lipschitz with constant `L = a d h / 2 + 1 + (a h)^2 / 4` (as `|sinc'| < 1/2`),
    /// so an interval whose end values satisfy `H0 + H1 > L (x1 - x0)` has no zero; intervals
    /// that fail the test are bisected, left first, so the first sign change is found. Brent's
    /// method then refines it to a bracket of a few ulps (tolerance: 4 machine epsilons
    /// relative). Errors if `H` has no zero in `(0, pi]`.
    pub fn end_frequency(&self) -> Result<EndFrequency, BoundaryError> {
        self.validate()?;
        let Self { a, d, h } = *self;
        let alpha = a * h;
        let beta = a * d * h;
        let big_h = |x: f64| {
            let s = sinc(0.5 * x);
            beta * sinc(x) + x.cos() + 0.5 * alpha * alpha * s * s
        };
        let lipschitz = 0.5 * beta + 1.0 + 0.25 * alpha * alpha;
        let mut evaluations = 0;
        let mut eval = |x: f64| {
            evaluations += 1;
            big_h(x)
        };
        let bracket = first_sign_change(&mut eval, PI, lipschitz);
        let Some((x0, x1, h0, h1)) = bracket else {
            return Err(BoundaryError::NoEndFrequency {
                a,
                d,
                h,
                w_max: PI / h,
            });
        };
        let r = brent(&mut eval, x0, x1, h0, h1, Tolerance::default());
        Ok(EndFrequency {
            w_hat: r.root / h,
            bracket: [r.bracket[0] / h, r.bracket[1] / h],
            evaluations: evaluations + r.evaluations,
        })
    }
}

/// The first sign change of `f` on `(0, x_max]`, given `f(0) > 0` and a Lipschitz constant:
/// `(x0, x1, f(x0), f(x1))` with `f(x0) > 0 >= f(x1)`. An interval narrower than `1e-13 x_max`
/// that can be certified neither way holds a touching zero (a double root): it is returned as a
/// degenerate bracket at its lower end point.
fn first_sign_change(
    f: &mut impl FnMut(f64) -> f64,
    x_max: f64,
    lipschitz: f64,
) -> Option<(f64, f64, f64, f64)> {
    const PIECES: usize = 64;
    let min_width = 1e-13 * x_max;
    // Stack of intervals still to examine, the leftmost on top.
    let mut stack: Vec<(f64, f64, f64, f64)> = Vec::with_capacity(PIECES + 64);
    let xs: Vec<f64> = (0..=PIECES)
        .map(|i| x_max * i as f64 / PIECES as f64)
        .collect();
    let fs: Vec<f64> = xs.iter().map(|&x| f(x)).collect();
    for i in (0..PIECES).rev() {
        stack.push((xs[i], xs[i + 1], fs[i], fs[i + 1]));
    }
    while let Some((x0, x1, f0, f1)) = stack.pop() {
        if f0 + f1 > lipschitz * (x1 - x0) {
            continue; // certified positive on [x0, x1]
        }
        if x1 - x0 <= min_width {
            return Some(if f1 <= 0.0 {
                (x0, x1, f0, f1)
            } else {
                (x0, x0, 0.0, 0.0)
            });
        }
        let xm = 0.5 * (x0 + x1);
        let fm = f(xm);
        stack.push((xm, x1, fm, f1));
        stack.push((x0, xm, f0, fm));
    }
    None
}

/// `sin(x)/x`, with its Taylor series near 0.
pub(crate) fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    const A: f64 = 13.823_171_288_870_784;

    #[test]
    fn boundary_points_are_imaginary_axis_roots() {
        let fam = DrFamily::new(A, 1.0, 0.012).unwrap();
        for &w in &[0.5, 13.823, 16.537, 100.0, 139.0] {
            let q = fam.quasipolynomial(fam.point(w));
            let s = Complex64::new(0.0, w);
            assert!(q.eval(s).norm() <= 1e-14 * q.term_scale(s));
        }
    }

    #[test]
    fn limit_at_zero_frequency() {
        let fam = DrFamily::new(A, 1.0, 0.012).unwrap();
        let p0 = fam.point(0.0);
        assert!((p0.b2 - (-A * (1.0 + A * 0.012))).abs() < 1e-13);
        assert!((p0.b1 + A * A).abs() < 1e-12);
        let p = fam.point(1e-7);
        assert!((p.b2 - p0.b2).abs() < 1e-9);
    }

    #[test]
    fn no_end_frequency_for_long_delays() {
        // a h = 3 > pi/sqrt(2): H(pi) > 0 and H stays positive
        let fam = DrFamily::new(1.0, 1.0, 3.0).unwrap();
        assert!(matches!(
            fam.end_frequency(),
            Err(BoundaryError::NoEndFrequency { .. })
        ));
    }

    #[test]
    fn sinc_series_matches_direct_formula_at_the_switch() {
        // below the switch the series is used; its truncation error x^4/120 is ~1e-18 there
        let x = 0.999_999e-4;
        assert!((sinc(x) - x.sin() / x).abs() <= 2.0 * f64::EPSILON);
        assert!((sinc(0.0) - 1.0).abs() <= 0.0);
    }
}
