//! The zero-level curves of `Re q` and `Im q`, as QPmR draws them.

use super::function::Characteristic;
use super::geometry::Rect;
use super::grid;
use super::{Region, RootError};
use serde::{Deserialize, Serialize};

/// The zero-level curves of `Re q` and `Im q` over a region, as QPmR draws them: their
/// intersections are the roots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ZeroLevels {
    /// Segments `[re0, im0, re1, im1]` of `Re q = 0`.
    pub re: Vec<[f64; 4]>,
    /// Segments of `Im q = 0`.
    pub im: Vec<[f64; 4]>,
    /// The grid step used.
    pub step: f64,
}

/// The zero-level curves of `q` over `region` on a grid of step `step` (for figures: the roots
/// themselves come from [`find_roots`], which refines and certifies them).
pub fn zero_levels<F: Characteristic + ?Sized>(
    q: &F,
    region: &Region,
    step: f64,
) -> Result<ZeroLevels, RootError> {
    region.validate()?;
    crate::check::positive("step", step)?;
    let rect = Rect {
        re_min: region.re_min,
        re_max: region.re_max,
        im_min: region.im_min,
        im_max: region.im_max,
    };
    let g = grid::Grid::map(q, &rect, step, true);
    let (re, im) = g.zero_segments();
    Ok(ZeroLevels { re, im, step })
}
