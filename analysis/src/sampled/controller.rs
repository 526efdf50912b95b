//! The controller as implemented: sampling period, delay in samples, velocity estimate,
//! encoder resolution and latency, with their limits.

use crate::check::{Range, within};
use crate::design::Design;
use crate::simulate::SimulateError;
use serde::{Deserialize, Serialize};

/// The largest sampled loop whose eigenvalues are computed: dimension `2 + 2 N + latency`
/// at most 2000 (dense eigenvalues take about a second there).
pub const MAX_LOOP_DIMENSION: usize = 2000;

/// How the controller estimates velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum VelocityEstimate {
    /// Backward difference of the measured position, then a first-order low-pass filter.
    Filtered {
        /// Cut-off frequency `fc`, Hz.
        cutoff_hz: f64,
    },
    /// The plain backward difference (`alpha = 0`).
    Difference,
    /// The exact velocity (for comparison: no estimation error).
    Exact,
}

impl VelocityEstimate {
    /// The filter's `alpha = tau / (tau + T)` at the period `period`, `tau = 1 / (2 pi fc)`; 0
    /// for the difference and the exact velocity.
    pub fn alpha(&self, period: f64) -> f64 {
        match *self {
            VelocityEstimate::Filtered { cutoff_hz } => {
                let tau = 1.0 / (2.0 * std::f64::consts::PI * cutoff_hz);
                tau / (tau + period)
            }
            _ => 0.0,
        }
    }
}

/// The sampled-data implementation of the DR law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampledLoop {
    /// Sampling period `T`, s.
    pub period: f64,
    /// The delay in samples, `N = h / T`.
    pub delay_samples: usize,
    /// Velocity estimation.
    pub velocity: VelocityEstimate,
    /// Encoder resolution in m (`None`: exact measurement). Quantisation makes the loop
    /// non-linear: it is simulated, not analysed by eigenvalues.
    pub quantum: Option<f64>,
    /// Extra samples of computation latency (0 or more): `u_k` is applied from sample `k + latency`.
    pub latency: usize,
}

impl SampledLoop {
    /// The implementation of `design` at period `period`: `N = round(h / T)`, which must be
    /// exact to 1e-9.
    pub fn for_design(
        design: &Design,
        period: f64,
        velocity: VelocityEstimate,
    ) -> Result<Self, SimulateError> {
        within("T", period, Range { lo: 1e-7, hi: 1.0 })?;
        let n = (design.h / period).round();
        if (design.h / period - n).abs() > 1e-9 * n.max(1.0) || n < 1.0 {
            return Err(SimulateError::StepDoesNotDivideDelay {
                tau: design.h,
                dt: period,
            });
        }
        Ok(Self {
            period,
            delay_samples: n as usize,
            velocity,
            quantum: None,
            latency: 0,
        })
    }

    /// Checks the implementation against its documented limits: `T` in `[1e-7, 1]` s, the
    /// loop's dimension `2 + 2 N + latency` at most [`MAX_LOOP_DIMENSION`] (its eigenvalues are
    /// computed densely), a filter cut-off in `[1e-3, 1e9]` Hz, an encoder resolution in
    /// `[1e-12, 1]` m.
    pub fn validate(&self) -> Result<(), SimulateError> {
        within("T", self.period, Range { lo: 1e-7, hi: 1.0 })?;
        let dim = self
            .delay_samples
            .checked_mul(2)
            .and_then(|d| d.checked_add(2))
            .and_then(|d| d.checked_add(self.latency))
            .unwrap_or(usize::MAX);
        if dim > MAX_LOOP_DIMENSION {
            return Err(SimulateError::TooLarge {
                what: "the sampled loop's dimension 2 + 2 h/T + latency",
                value: dim,
                limit: MAX_LOOP_DIMENSION,
                hint: "lower the sampling rate or the latency",
            });
        }
        if let VelocityEstimate::Filtered { cutoff_hz } = self.velocity {
            within("cutoff_hz", cutoff_hz, Range { lo: 1e-3, hi: 1e9 })?;
        }
        if let Some(q) = self.quantum {
            within("quantum", q, Range { lo: 1e-12, hi: 1.0 })?;
        }
        Ok(())
    }

    /// The filter's `alpha = tau / (tau + T)`, `tau = 1 / (2 pi fc)`; 0 for the difference and
    /// the exact velocity.
    pub(crate) fn alpha(&self) -> f64 {
        self.velocity.alpha(self.period)
    }
}
