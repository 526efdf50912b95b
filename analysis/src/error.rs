//! The crate's error type and the checks of scalar parameters shared by every module.

use crate::boundary::BoundaryError;
use crate::design::DesignError;
use crate::identify::IdentifyError;
use crate::quasipoly::QuasipolyError;
use crate::roots::RootError;
use crate::sensitivity::SensitivityError;
use crate::simulate::SimulateError;

/// Every error of the analysis crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A scalar input broke its bound.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// A quasipolynomial could not be built.
    #[error(transparent)]
    Quasipoly(#[from] QuasipolyError),
    /// The boundary of the stability region could not be computed.
    #[error(transparent)]
    Boundary(#[from] BoundaryError),
    /// A design request is outside what the tuning algorithm supports.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// A root computation cannot start (invalid region or settings).
    #[error(transparent)]
    Roots(#[from] RootError),
    /// A simulation cannot start (step not dividing a delay, bad sizes).
    #[error(transparent)]
    Simulate(#[from] SimulateError),
    /// A sensitivity study cannot start (unknown parameter).
    #[error(transparent)]
    Sensitivity(#[from] SensitivityError),
    /// An identification step cannot proceed (bad record, no peak, failed fit).
    #[error(transparent)]
    Identify(#[from] IdentifyError),
}

/// A scalar parameter that is not finite or breaks its sign bound; names the parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParameterError {
    /// NaN or infinite.
    #[error("{name} = {value}: must be a finite number")]
    NotFinite {
        /// Parameter name as the user writes it (`m`, `h`, `wd`, ...).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Must be > 0.
    #[error("{name} = {value}: must be > 0")]
    NotPositive {
        /// Parameter name.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Must be >= 0.
    #[error("{name} = {value}: must be >= 0")]
    Negative {
        /// Parameter name.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
}

/// `value` must be finite and > 0.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, ParameterError> {
    if !value.is_finite() {
        Err(ParameterError::NotFinite { name, value })
    } else if value <= 0.0 {
        Err(ParameterError::NotPositive { name, value })
    } else {
        Ok(value)
    }
}

/// `value` must be finite and >= 0.
pub(crate) fn nonnegative(name: &'static str, value: f64) -> Result<f64, ParameterError> {
    if !value.is_finite() {
        Err(ParameterError::NotFinite { name, value })
    } else if value < 0.0 {
        Err(ParameterError::Negative { name, value })
    } else {
        Ok(value)
    }
}

/// `value` must be finite (any sign).
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, ParameterError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParameterError::NotFinite { name, value })
    }
}
