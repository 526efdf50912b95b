//! Checks of scalar inputs, shared by every module: finite, positive, non-negative.
//!
//! A leaf: it imports nothing of the crate, so every module can use it without a circle.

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
