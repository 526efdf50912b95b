//! Identification of the plant `m x'' + c x' + k x = u` from experiments (`docs/theory.md` section 11):
//! static stiffness from step tests, the frequency response from a sine sweep, peak picking
//! (the paper's method) and a constrained weighted least-squares fit of `1/H(i w)` (clarabel),
//! and the validation of a model against a measurement; [`identify`] runs them in order.

mod fit;
mod frf;
mod pipeline;
mod stiffness;
mod synthetic;
mod time_domain;
mod validate;

pub use fit::{Fit, FitSettings, fit};
pub use frf::{
    FrfPoint, FrfSettings, MAX_FRF_POINTS, PeakPick, frequency_response, frequency_response_of,
    peak_pick,
};
pub use pipeline::{Identification, IdentifySettings, SweepIdentification, identify};
pub use stiffness::{StepLevel, Stiffness, static_stiffness};
pub use synthetic::{measured, synthetic, synthetic_held};
pub use time_domain::{
    InputHold, RecordFit, TimeDomainFit, TimeDomainSettings, TimeDomainStatus, sampling_period,
    time_domain_fit, time_domain_fit_of,
};
pub use validate::{Validation, validate, validate_held};

use crate::check::ParameterError;
use serde::{Deserialize, Serialize};

/// Why an identification step cannot proceed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// A scalar setting broke its bound.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The synthetic experiment could not be simulated.
    #[error(transparent)]
    Simulate(#[from] crate::simulate::SimulateError),
    /// Columns of different lengths.
    #[error("columns t, u, x have different lengths ({t}, {u}, {x})")]
    Lengths {
        /// Samples of t.
        t: usize,
        /// Samples of u.
        u: usize,
        /// Samples of x.
        x: usize,
    },
    /// Too few samples or records for the estimate.
    #[error("{what}: need at least {need}, got {got}")]
    TooFew {
        /// What is counted.
        what: &'static str,
        /// The minimum.
        need: usize,
        /// What was given.
        got: usize,
    },
    /// A value that is NaN or infinite.
    #[error("sample {index}: {column} = {value} is not a finite number")]
    NotFinite {
        /// 0-based sample index.
        index: usize,
        /// The column.
        column: &'static str,
        /// The value.
        value: f64,
    },
    /// Time that does not increase.
    #[error("sample {index}: time {t} s does not increase (previous {previous} s)")]
    NotMonotone {
        /// 0-based sample index.
        index: usize,
        /// Its time.
        t: f64,
        /// The previous time.
        previous: f64,
    },
    /// The frequency response has no interior peak, or a half-power point is outside the band.
    #[error("peak picking: {0}")]
    Peak(String),
    /// The least-squares problem is singular or the solver failed.
    #[error("least-squares fit: {0}")]
    Fit(String),
}

/// Samples `(t, u, x)` of one experiment: time in s, force in N, displacement in m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Time, strictly increasing, s.
    pub t: Vec<f64>,
    /// Input force, N.
    pub u: Vec<f64>,
    /// Displacement, m.
    pub x: Vec<f64>,
}

impl Record {
    /// A record, checked: equal lengths, at least 3 samples, finite values, increasing time.
    pub fn new(t: Vec<f64>, u: Vec<f64>, x: Vec<f64>) -> Result<Self, IdentifyError> {
        if t.len() != u.len() || t.len() != x.len() {
            return Err(IdentifyError::Lengths {
                t: t.len(),
                u: u.len(),
                x: x.len(),
            });
        }
        if t.len() < 3 {
            return Err(IdentifyError::TooFew {
                what: "samples",
                need: 3,
                got: t.len(),
            });
        }
        for (index, ((&ti, &ui), &xi)) in t.iter().zip(&u).zip(&x).enumerate() {
            for (column, value) in [("t", ti), ("u", ui), ("x", xi)] {
                if !value.is_finite() {
                    return Err(IdentifyError::NotFinite {
                        index,
                        column,
                        value,
                    });
                }
            }
            if index > 0 && ti <= t[index - 1] {
                return Err(IdentifyError::NotMonotone {
                    index,
                    t: ti,
                    previous: t[index - 1],
                });
            }
        }
        Ok(Self { t, u, x })
    }

    fn tail(&self, fraction: f64) -> std::ops::Range<usize> {
        let n = self.t.len();
        let t0 = self.t[n - 1] - fraction * (self.t[n - 1] - self.t[0]);
        let start = self.t.partition_point(|&t| t < t0).min(n - 1);
        start..n
    }
}
