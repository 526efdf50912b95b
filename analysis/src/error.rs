//! The aggregate of every module's error, for callers that combine several analyses.
//!
//! No module of the crate imports this file: each returns its own error type, and this enum
//! only gathers them (with `From` conversions) for a caller such as the command line.

use crate::admissible::AdmissibleError;
use crate::boundary::BoundaryError;
use crate::check::ParameterError;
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
    /// An admissible map cannot start.
    #[error(transparent)]
    Admissible(#[from] AdmissibleError),
}
