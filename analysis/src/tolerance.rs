//! The one tolerance type of the toolkit.

use serde::{Deserialize, Serialize};

/// An absolute and a relative bound: two numbers are close if they are within either.
///
/// Iterations stop when their step satisfies `|ds| <= abs + rel * |s|`; see [`Tolerance::accepts`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerance {
    /// Absolute bound, in the unit of the quantity compared (default: 0).
    pub abs: f64,
    /// Relative bound, dimensionless (default: 4 machine epsilons, about 8.9e-16).
    pub rel: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Self {
            abs: 0.0,
            rel: 4.0 * f64::EPSILON,
        }
    }
}

impl Tolerance {
    /// A tolerance with both bounds given.
    ///
    /// ```
    /// use analysis::tolerance::Tolerance;
    /// let tol = Tolerance::new(1e-12, 1e-10);
    /// assert!(tol.is_close(1.0, 1.0 + 5e-11));
    /// ```
    pub fn new(abs: f64, rel: f64) -> Self {
        Self { abs, rel }
    }

    /// Whether a step `step` taken at a point of size `scale` is small enough:
    /// `|step| <= abs + rel * |scale|`.
    pub fn accepts(&self, step: f64, scale: f64) -> bool {
        step.abs() <= self.abs + self.rel * scale.abs()
    }

    /// Whether `a` and `b` are close: `|a - b| <= abs + rel * max(|a|, |b|)`.
    pub fn is_close(&self, a: f64, b: f64) -> bool {
        self.accepts(a - b, a.abs().max(b.abs()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn close_within_either_bound() {
        let tol = Tolerance::new(1e-3, 1e-6);
        assert!(tol.is_close(0.0, 9e-4));
        assert!(!tol.is_close(0.0, 2e-3));
        assert!(tol.is_close(1e6, 1e6 + 0.5));
        assert!(!tol.is_close(1e6, 1e6 + 2.0));
    }
}
