//! What the finder needs of a characteristic function: values and derivative, the size of the
//! terms (the rounding scale), a certified contour step, bounds on where roots can lie, and a
//! grid map. Two functions implement it: a scalar [`Quasipolynomial`] and the determinant of
//! a matrix system's characteristic matrix ([`super::Determinant`]); the scalar one is in
//! `quasipolynomial.rs`, beside `determinant.rs`.

use super::geometry::{Nodes, map_by};
use crate::interval::Ball;
use crate::interval::rounding::{down, modulus_down};
use crate::quasipoly::{Kind, modulus};
use ndarray::Array2;
use num_complex::Complex64;

/// Relative size of the certified disk: `|f(s + w) - f(s)| <= THETA |f(s)|`, or for a
/// determinant `|arg f(s + w) / f(s)| <= asin(THETA)`. Any value below 1 keeps 0 out of the
/// disk and the change of argument below `asin(THETA)` (1.12 rad here, below the quarter turn
/// that quadrant counting needs).
pub(crate) const THETA: f64 = 0.9;

/// `a / b` without forming `|b|^2`: both are scaled by the larger part of `b` first
/// (num_complex's division squares `b`, which overflows to NaN beyond about `1e154`; values
/// of high-degree or strongly delayed functions get there).
pub(crate) fn ratio(a: Complex64, b: Complex64) -> Complex64 {
    let k = b.re.abs().max(b.im.abs());
    (a / k) / (b / k)
}

/// How well a point solves `f(s) = 0` ([`Characteristic::root_measures`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootMeasures {
    /// `|f(s)|`.
    pub residual: f64,
    /// `|f(s)| / term_scale(s)`: about machine epsilon at a root to working precision.
    pub relative_residual: f64,
    /// `term_scale / (|f'(s)| max(1, |s|))`, at most `f64::MAX`.
    pub condition: f64,
}

/// An analytic characteristic function `f` whose zeros are the roots sought, real on the real
/// axis (real coefficients or real matrices).
pub trait Characteristic: Sync {
    /// `f(s)` and `f'(s)`.
    fn eval_with_derivative(&self, s: Complex64) -> (Complex64, Complex64);

    /// `f(s)` alone (for grids); by default from [`eval_with_derivative`](Self::eval_with_derivative).
    fn value(&self, s: Complex64) -> Complex64 {
        self.eval_with_derivative(s).0
    }

    /// Newton's correction `f(s) / f'(s)`: `Some(0)` at an exact zero, `None` where `f'`
    /// vanishes or a value is not finite; by default from
    /// [`eval_with_derivative`](Self::eval_with_derivative). It only moves estimates: a root is
    /// accepted on [`root_measures`](Self::root_measures) and [`enclosure`](Self::enclosure).
    fn newton_step(&self, s: Complex64) -> Option<Complex64> {
        let (v, dv) = self.eval_with_derivative(s);
        if modulus(v) == 0.0 {
            Some(Complex64::new(0.0, 0.0))
        } else if modulus(dv) == 0.0 || !dv.is_finite() || !v.is_finite() {
            None
        } else {
            Some(ratio(v, dv))
        }
    }

    /// The size of the terms at `s`: rounding errors of `f(s)` are a small multiple of machine
    /// epsilon times this, so `|f(s)| / term_scale(s)` says whether `s` is a root to working
    /// precision.
    fn term_scale(&self, s: Complex64) -> f64;

    /// How well `s` solves `f(s) = 0`: the residual, the relative residual `|f| / term_scale`
    /// and the condition `term_scale / (|f'| max(1, |s|))`, all finite (the report's numbers);
    /// by default from [`eval_with_derivative`](Self::eval_with_derivative) and
    /// [`term_scale`](Self::term_scale).
    fn root_measures(&self, s: Complex64) -> RootMeasures {
        let (v, dv) = self.eval_with_derivative(s);
        let scale = self.term_scale(s);
        RootMeasures {
            residual: modulus(v),
            relative_residual: modulus(v) / scale,
            condition: (scale / (modulus(dv) * modulus(s).max(1.0))).min(f64::MAX),
        }
    }

    /// The longest delay (0 without delays): the scale of the phase's variation.
    fn max_delay(&self) -> f64;

    /// The delay whose phase the grid step (16) resolves; by default
    /// [`max_delay`](Self::max_delay).
    fn grid_delay(&self) -> f64 {
        self.max_delay()
    }

    /// Retarded, neutral or advanced.
    fn kind(&self) -> Kind;

    /// For a neutral `f`: the strip `[alpha, beta]` of real parts where its root chains
    /// accumulate.
    fn neutral_strip(&self) -> Option<[f64; 2]>;

    /// Why a certificate on this function would not be a proof for the system it stands for
    /// (an expansion with a rounded delay); `None` by default. The finder then reports
    /// `not_converged` with this reason instead of `verified`.
    fn proof_gap(&self) -> Option<String> {
        None
    }

    /// For a neutral `f` whose neutral delays are commensurate: the real parts of the lines
    /// its chains approach for the exact delays (`docs/theory.md` 16.8); `None` by default.
    fn exact_chains(&self) -> Option<Vec<f64>> {
        None
    }

    /// For a neutral `f` whose strip is not known exactly (several neutral delays of a matrix
    /// system): an upper bound of the strong abscissa `C_D` of its difference operator; `None`
    /// by default (the strip's right end is `C_D` where it is known).
    fn strong_abscissa_bound(&self) -> Option<f64> {
        None
    }

    /// `R(sigma)`: every root with `Re s >= sigma` has `|s| <= R(sigma)`; `None` when no such
    /// bound exists.
    fn modulus_bound(&self, sigma: f64) -> Option<f64>;

    /// `f(s)` and a certified step from `s`: a `delta <= max` such that for every `|w| <= delta`,
    /// `f(s + w) != 0` and the argument of `f(s + w) / f(s)` stays within `asin(THETA)` of 0
    /// (`docs/theory.md` (15)); `None` when `|f(s)|` is not above its rounding error.
    fn certified_step(&self, s: Complex64, max: f64) -> (Complex64, Option<f64>);

    /// Starting points for Newton's method that are likely near roots, tried before any grid
    /// is mapped (for a matrix system the eigenvalues of the delay-free matrices, near which a
    /// structure's lightly coupled modes sit); by default none. Only work depends on them:
    /// the count certifies the result.
    fn candidates(&self) -> &[Complex64] {
        &[]
    }

    /// Starting points for Newton's method in a rectangle `re x im`, computed for it (a
    /// structure's far-field roots, module `second_order`); by default none. As with
    /// [`candidates`](Self::candidates), only work depends on them.
    fn candidates_in(&self, re: [f64; 2], im: [f64; 2]) -> Vec<Complex64> {
        let _ = (re, im);
        Vec::new()
    }

    /// A certified step for contours close around a cluster (the same guarantee as
    /// [`certified_step`](Self::certified_step)), which may cost more per step; by default the
    /// same step.
    fn fine_step(&self, s: Complex64, max: f64) -> (Complex64, Option<f64>) {
        self.certified_step(s, max)
    }

    /// Zeros minus poles inside the open rectangle `re x im` that the values of
    /// [`certified_step`](Self::certified_step) do not show; 0 by default. A function may
    /// follow on contours only a factor `g` of `f` whose cofactor's zeros are known exactly
    /// (module `second_order`: the modal roots, `docs/theory.md` 12.7); a count is then the
    /// winding number of `g` plus this.
    fn winding_offset(&self, re: [f64; 2], im: [f64; 2]) -> i64 {
        let _ = (re, im);
        0
    }

    /// `(Re f, Im f)` on the nodes, `ny x nx`; by default point by point, rows in parallel for
    /// large grids (the same values for any thread count).
    fn map_grid(&self, nodes: &Nodes, parallel: bool) -> (Array2<f64>, Array2<f64>) {
        map_by(nodes, parallel, |s| self.value(s))
    }

    /// A certified enclosure of the simple root near `s`: a radius `rho` such that the disk of
    /// radius `rho` around `s` holds exactly one root; `None` where none can be proved (a
    /// multiple root, a cluster), which the finder then counts on a square.
    fn enclosure(&self, s: Complex64) -> Option<f64>;
}

/// A lower bound of the exact `|f(s)|` from its enclosure `v`, where the enclosure is tight
/// enough for the quadrant count: its radius at most `|v.mid| / 8`, so the exact value's
/// argument is within `asin(1/8) = 0.125` rad of the midpoint's and a certified step's
/// `asin(THETA) = 1.120` plus both ends' `0.125` stays below the quarter turn (1.571)
/// (`docs/theory.md` 16.3); `None` otherwise.
pub(crate) fn certified_modulus(v: &Ball) -> Option<f64> {
    let m = modulus_down(v.mid.re, v.mid.im);
    (v.is_finite() && 8.0 * v.rad <= m && m > 0.0).then(|| down(m - v.rad))
}

/// A step `delta` from a closed form, moved below the few roundings of its evaluation
/// (relative `16 eps`): the bound it solves is increasing in `delta` and at least linear, so a
/// relative shortening keeps it below its target.
pub(crate) fn below_rounding(delta: f64) -> f64 {
    down(delta * (1.0 - 16.0 * f64::EPSILON)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where `|b|^2` overflows, the scaled division still gives the quotient.
    #[test]
    fn ratio_does_not_overflow_where_division_does() {
        let (a, b) = (Complex64::new(1e200, 0.0), Complex64::new(1e200, 1e200));
        assert!(!(a / b).is_finite());
        let r = ratio(a, b);
        assert!((r - Complex64::new(0.5, -0.5)).norm() < 1e-15, "{r}");
        let (c, d) = (Complex64::new(3.0, 4.0), Complex64::new(1.0, -2.0));
        assert!((ratio(c, d) - c / d).norm() < 1e-15);
    }
}
