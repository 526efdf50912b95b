//! The implementation explained by lags: the zero-order hold, the backward difference, the
//! filter and the latency as delays of a continuous loop at the designed frequency.

use super::controller::{SampledLoop, VelocityEstimate};
use crate::design::Design;
use crate::plant::Plant;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// The implementation's extra lags at the designed frequency, as delays.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EquivalentDelay {
    /// On every channel: the zero-order hold's `T/2` plus the latency, s.
    pub position: f64,
    /// On the velocity channels (`g2`, `kd`): `position`, plus `T/2` of the backward difference,
    /// plus the filter's phase lag `atan(wd tau) / wd`, s.
    pub velocity: f64,
}

/// The continuous loop that explains the implementation by lags: the designed root of
/// `Q(s) = m s^2 + c s + k + e^{-s d} [g1 e^{-s h} + s V(s) (kd + g2 e^{-s h})]`, `d = T/2 +`
/// latency, `V(s) = e^{-s T/2} / (1 + tau s)` (filtered difference; `tau = 1/(2 pi fc)`),
/// `e^{-s T/2}` (plain difference) or `1` (exact velocity).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EquivalentLoop {
    /// The lags as delays at `wd`.
    pub delays: EquivalentDelay,
    /// The root of the lagged loop near `i wd`.
    pub root: Complex64,
    /// Newton's method reached `|ds| <= 1e-13 wd` within 50 iterations.
    pub converged: bool,
}

impl SampledLoop {
    fn filter_tau(&self) -> Option<f64> {
        match self.velocity {
            VelocityEstimate::Filtered { cutoff_hz } => {
                Some(1.0 / (2.0 * std::f64::consts::PI * cutoff_hz))
            }
            _ => None,
        }
    }

    /// The lags of this implementation at frequency `w`, as delays (see [`EquivalentDelay`]).
    pub fn equivalent_delays(&self, w: f64) -> EquivalentDelay {
        let t = self.period;
        let position = t / 2.0 + self.latency as f64 * t;
        let velocity = match self.velocity {
            VelocityEstimate::Exact => position,
            VelocityEstimate::Difference => position + t / 2.0,
            VelocityEstimate::Filtered { .. } => {
                let tau = self.filter_tau().expect("filtered");
                position + t / 2.0 + (w * tau).atan() / w
            }
        };
        EquivalentDelay { position, velocity }
    }
}

/// The designed root of the lagged continuous loop of [`EquivalentLoop`]: Newton's method from
/// `i wd` with a central-difference derivative (step `1e-6 wd`; the root is then accurate to
/// about 1e-10 relative, enough to explain a growth rate, not to certify one).
pub fn equivalent_loop(design: &Design, lp: &SampledLoop) -> EquivalentLoop {
    let Plant { m, c, k } = design.plant;
    let (t, wd) = (lp.period, design.wd);
    let d = t / 2.0 + lp.latency as f64 * t;
    let tau = lp.filter_tau();
    let v = |s: Complex64| match lp.velocity {
        VelocityEstimate::Exact => Complex64::new(1.0, 0.0),
        VelocityEstimate::Difference => (-s * t / 2.0).exp(),
        VelocityEstimate::Filtered { .. } => {
            (-s * t / 2.0).exp() / (1.0 + tau.expect("filtered") * s)
        }
    };
    let q = |s: Complex64| {
        let e = (-s * design.h).exp();
        m * s * s
            + c * s
            + k
            + (-s * d).exp() * (design.g1 * e + s * v(s) * (design.kd + design.g2 * e))
    };
    let mut s = Complex64::new(0.0, wd);
    let eps = 1e-6 * wd;
    let mut converged = false;
    for _ in 0..50 {
        let dq = (q(s + eps) - q(s - eps)) / (2.0 * eps);
        let ds = q(s) / dq;
        s -= ds;
        if !s.re.is_finite() || !s.im.is_finite() {
            break;
        }
        if ds.norm() <= 1e-13 * wd {
            converged = true;
            break;
        }
    }
    EquivalentLoop {
        delays: lp.equivalent_delays(wd),
        root: s,
        converged,
    }
}
