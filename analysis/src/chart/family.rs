//! Families of systems in real parameters: what a chart or a delay margin asks of its input
//! (`docs/theory.md` section 15.1).

use crate::roots::Characteristic;
use num_complex::Complex64;

/// A system that depends on real parameters (delays, gains, coefficients, matrix entries):
/// its characteristic function at each parameter point.
///
/// The chart and the margin evaluate only `f(i w)` and `f(0)` of each instance and count its
/// right-half-plane roots, so any [`Characteristic`] serves: a quasipolynomial, or the
/// determinant of a matrix system's characteristic matrix.
pub trait Family: Sync {
    /// The characteristic function of one instance.
    type System: Characteristic;

    /// The instance at the parameter values `p` (one per axis), or one line saying why that
    /// point has no valid system (a negative delay, a singular mass matrix).
    fn at(&self, p: &[f64]) -> Result<Self::System, String>;
}

/// Any closure from parameter values to a system is a family.
impl<S: Characteristic, F: Fn(&[f64]) -> Result<S, String> + Sync> Family for F {
    type System = S;
    fn at(&self, p: &[f64]) -> Result<S, String> {
        self(p)
    }
}

/// `f(s) / term_scale(s)`: the characteristic function in units of its terms' size, so that
/// values at different frequencies and parameters compare (the zeros are unchanged: the
/// scale is positive). Zero where every term vanishes (a structural root).
pub(crate) fn unit<S: Characteristic + ?Sized>(system: &S, s: Complex64) -> Complex64 {
    let scale = system.term_scale(s);
    let v = system.value(s);
    if scale > 0.0 && scale.is_finite() {
        v / scale
    } else {
        Complex64::new(0.0, 0.0)
    }
}
