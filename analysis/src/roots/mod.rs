//! Characteristic roots of quasipolynomials in a rectangle, verified by the argument principle.
//!
//! The method is QPmR's (Vyhlidal and Zitek, IEEE TAC 2009), made stronger:
//! 1. the number of roots in the (slightly enlarged) region is counted first, by the argument
//!    principle with certified steps (module `argument`);
//! 2. `q` is mapped on a grid, the zero-level curves of `Re q` are traced by marching squares and
//!    the points where `Im q` changes sign along them are the root estimates (module `grid`);
//! 3. each estimate is refined by Newton's method with the analytic derivative; an estimate that
//!    moves more than two grid steps or does not converge is re-mapped locally on a finer grid;
//!    clusters (multiple roots) are counted in a small square and refined as one root of that
//!    multiplicity (module `newton`);
//! 4. if the roots found do not add up to the count, the region is subdivided into cells, each
//!    cell is counted, and only the cells whose count is not matched are re-mapped with half the
//!    grid step, a bounded number of times.
//!
//! For real coefficients and a region with `im_min = 0` (or symmetric about the real axis),
//! only the upper half is mapped: the count is taken on the region mirrored about the axis,
//! from the upper half of its contour, so real roots are interior points and not lost on an edge.
//!
//! ```
//! use analysis::quasipoly::Quasipolynomial;
//! use analysis::roots::{Region, RootSettings, Status, find_roots};
//! // s + e^{-s}: the Lambert-W roots; the first is W_0(-1) = -0.3181 + 1.3372 i
//! let q = Quasipolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap();
//! let region = Region::new(-10.0, 2.0, 0.0, 30.0).unwrap();
//! let report = find_roots(&q, &region, &RootSettings::default()).unwrap();
//! assert_eq!(report.status, Status::Verified);
//! assert_eq!(report.count, 5);
//! assert!((report.roots[0].re + 0.318_131_505_204_764).abs() < 1e-12);
//! ```

mod argument;
mod bound;
mod collocation;
pub(crate) mod commensurate;
mod determinant;
mod finder;
mod function;
mod geometry;
mod grid;
mod levels;
pub(crate) mod lu;
mod matrix;
mod modal;
mod newton;
mod problem;
mod proof;
mod quasipolynomial;
mod report;
mod rightmost;
mod search;
mod second_order;
mod second_order_bound;
mod spectrum;
mod strong;
mod summary;

pub use determinant::Determinant;
pub use finder::{find_roots, find_roots_near};
pub(crate) use function::ratio;
pub use function::{Characteristic, RootMeasures};
pub use geometry::Nodes;
pub use levels::{ZeroLevels, zero_levels};
pub use matrix::{MatrixFacts, MatrixSystem};
pub use problem::{Region, RootSettings, grid_step_heuristic};
pub use proof::{Claim, Proof, SavedError, SavedResult, SavedRoot, prove, prove_saved};
pub use report::{Counters, Root, RootReport, Status};
pub use rightmost::{DecayMargin, Rightmost, decay_margin, region_above, rightmost, roots_above};
pub use search::{Search, Searched, search};
pub use second_order::{MAX_SUPPORT, ModalError, SecondOrder};
pub use spectrum::{ON_AXIS, Spectrum, rhp_count, spectrum_above};
pub use strong::{StrongStability, Verdict, strong_stability};
pub use summary::RootsSummary;

use crate::check::ParameterError;

/// Why a root computation cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RootError {
    /// A region bound is NaN or infinite, or a setting is out of range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// `min >= max` on an axis.
    #[error("region has no area: {axis}_min = {min} is not below {axis}_max = {max}")]
    EmptyRegion {
        /// `re` or `im`.
        axis: &'static str,
        /// The lower bound given.
        min: f64,
        /// The upper bound given.
        max: f64,
    },
    /// The grid would have more nodes than allowed.
    #[error(
        "the grid would have {nodes} nodes (step {step}), more than the limit {limit}: use a larger grid step or a smaller region",
        nodes = crate::check::Short(*nodes),
        step = crate::check::Short(*step)
    )]
    GridTooLarge {
        /// Nodes the grid would need (a float: it may exceed any integer).
        nodes: f64,
        /// The step that was asked for or proposed.
        step: f64,
        /// `RootSettings::max_grid_nodes`.
        limit: usize,
    },
    /// Stopped by [`crate::interrupt::request`] before it finished: no result.
    #[error("interrupted")]
    Interrupted,
    /// No region can hold every root with `Re s >= sigma`.
    #[error("no finite region holds every root with Re s >= {sigma}: {why}", sigma = crate::check::Short(*sigma))]
    Unbounded {
        /// The floor asked for.
        sigma: f64,
        /// Why (advanced type, or a neutral strip reaching `sigma`).
        why: String,
    },
}

impl RootError {
    /// A region the analysis derived (not one the user gave) that cannot be mapped: too many
    /// grid nodes, bounds outside the representable range, or no finite region. A design
    /// reports such a branch `not_certified` and still certifies the others.
    pub fn is_unmappable_region(&self) -> bool {
        matches!(
            self,
            RootError::GridTooLarge { .. } | RootError::Parameter(_) | RootError::Unbounded { .. }
        )
    }
}
