//! A root report as `drtk roots --json` and the Python package write it: one serde view, so
//! both give the same object for the same problem.

use super::{Counters, MatrixFacts, Region, Root, RootReport, Status};
use crate::record::RecordStatus;
use serde::Serialize;

/// The fields of `drtk roots --json` (and `drtk.roots(...).raw`), in their order.
#[derive(Debug, Clone, Serialize)]
pub struct RootsSummary<'a> {
    /// `verified`, `count_mismatch`, `not_converged` or `unenclosed`.
    pub status: RecordStatus,
    /// The argument principle's count, when the roots found do not add up to it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expected: Option<usize>,
    /// The roots found, then.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub found: Option<usize>,
    /// Why the search did not converge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<&'a str>,
    /// The roots, conjugates included.
    pub roots: &'a [Root],
    /// Their number with multiplicity.
    pub count: usize,
    /// The region searched.
    pub region: Region,
    /// The enlarged region the count was taken on.
    pub verification_region: Region,
    /// Retarded or neutral.
    pub kind: crate::quasipoly::Kind,
    /// Neutral systems: the strip the asymptotic chains lie in.
    pub neutral_strip: Option<[f64; 2]>,
    /// Commensurate neutral delays: the real parts of the exact delays' chains.
    pub exact_chains: Option<Vec<f64>>,
    /// Which evaluation path ran: `quasipolynomial` (a scalar function), `determinant-lu`
    /// (a matrix system, every value from a factorisation of `M(s)`), `determinant-modal`
    /// (grid maps from the delay-free modes and the delayed block, `docs/theory.md` 12.6;
    /// Newton, the counts and the enclosures from the factorisation) or `second-order-modal`
    /// (a mechanical file through its undamped modes, every value and certificate from the
    /// modal form with its remainder bounded, theory 12.7).
    pub method: &'static str,
    /// Matrix systems: the state dimension.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dimension: Option<usize>,
    /// Neutral matrix systems: an upper bound on the strong spectral abscissa of the
    /// difference operator (right of it, finitely many roots right of any vertical line).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strong_abscissa_bound: Option<f64>,
    /// The mapping grid's step.
    pub grid_step: f64,
    /// Work done.
    pub counters: Counters,
    /// Every root with `Re s >= complete_above` was found (rightmost and design modes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub complete_above: Option<f64>,
    /// The largest real part (rightmost mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spectral_abscissa: Option<f64>,
    /// The largest real part of the roots other than the designed pair (design mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decay_margin: Option<f64>,
    /// The designed root (design mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub designed_root: Option<Root>,
    /// SHA-256 of the input file, so that `drtk check` re-proves the result against the input
    /// it came from and no other.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub input_sha256: Option<String>,
}

impl<'a> RootsSummary<'a> {
    /// The view of `report` (with the matrix system's fields when `matrix` is given); the
    /// mode's fields (`complete_above`, ...) are left for the caller.
    pub fn new(report: &'a RootReport, matrix: Option<MatrixFacts>) -> Self {
        let (expected, found, reason) = match &report.status {
            Status::CountMismatch { expected, found } => (Some(*expected), Some(*found), None),
            Status::NotConverged { reason } => (None, None, Some(reason.as_str())),
            Status::Verified | Status::Unenclosed { .. } => (None, None, None),
        };
        Self {
            status: RecordStatus::from(&report.status),
            expected,
            found,
            reason,
            roots: &report.roots,
            count: report.count,
            region: report.region,
            verification_region: report.verification_region,
            kind: report.kind,
            neutral_strip: report.neutral_strip,
            exact_chains: report.exact_chains.clone(),
            method: matrix.map_or("quasipolynomial", |m| m.method),
            dimension: matrix.map(|m| m.dimension),
            strong_abscissa_bound: matrix.and_then(|m| m.strong_abscissa_bound),
            grid_step: report.grid_step,
            counters: report.counters,
            complete_above: None,
            spectral_abscissa: None,
            decay_margin: None,
            designed_root: None,
            input_sha256: None,
        }
    }
}
