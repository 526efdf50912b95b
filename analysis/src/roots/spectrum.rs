//! The certified spectrum above a floor: every root with `Re s >= floor`, and how many lie in
//! the open right half-plane. Maps, sensitivity and Monte Carlo all count roots this way.

use super::argument::count_roots;
use super::function::Characteristic;
use super::geometry::Rect;
use super::{Root, RootError, RootSettings, Status, find_roots_near, region_above};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// A root with `|Re s| <= ON_AXIS max(1, |s|)` is taken to be on the imaginary axis, not in
/// the right half-plane: far above the rounding of a root computed to ~1e-16 relative
/// (condition numbers of the DR's roots are O(1)), far below any physical growth rate.
pub const ON_AXIS: f64 = 1e-12;

/// Every root with `Re s >= floor` of `q`, with the right-half-plane count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spectrum {
    /// The floor.
    pub floor: f64,
    /// The roots with `Re s >= floor`, upper half-plane and real, rightmost first.
    pub roots: Vec<Root>,
    /// Roots with `Re s > ON_AXIS max(1, |s|)`, conjugates counted, with multiplicity.
    pub rhp_count: usize,
    /// The root finder's status (only `Verified` certifies the count).
    pub status: Status,
    /// Grid nodes mapped.
    pub grid_nodes: usize,
    /// Evaluations on argument-principle contours.
    pub contour_evaluations: usize,
}

/// The roots of `q` with `Re s >= floor` (retarded `q`), from guesses where given.
pub fn spectrum_above<F: Characteristic + ?Sized>(
    q: &F,
    floor: f64,
    settings: &RootSettings,
    guesses: &[Complex64],
) -> Result<Spectrum, RootError> {
    let region = region_above(q, floor)?;
    let settings = RootSettings {
        conjugates: false,
        ..settings.clone()
    };
    let report = find_roots_near(q, &region, &settings, guesses)?;
    let roots: Vec<Root> = report
        .roots
        .iter()
        .filter(|r| r.re >= floor)
        .copied()
        .collect();
    // a root within rounding of the axis (the designed pair: |Re s| ~ 1e-16 |s|) is on it
    let rhp_count = roots
        .iter()
        .filter(|r| r.re > ON_AXIS * r.s().norm().max(1.0))
        .map(|r| {
            if r.im > 0.0 {
                2 * r.multiplicity
            } else {
                r.multiplicity
            }
        })
        .sum();
    Ok(Spectrum {
        floor,
        roots,
        rhp_count,
        status: report.status,
        grid_nodes: report.counters.grid_nodes,
        contour_evaluations: report.counters.contour_evaluations,
    })
}

/// The number of roots of `q` in the open right half-plane (conjugates counted, with
/// multiplicity) and its status: the argument principle on the boundary of the region that
/// holds every root with `Re s >= 0` (cheaper than finding them), or, where a root lies on or
/// within rounding of the imaginary axis and the count cannot be certified there,
/// [`spectrum_above`]'s count, which places such a root on the axis (`ON_AXIS`).
pub fn rhp_count<F: Characteristic + ?Sized>(
    q: &F,
    settings: &RootSettings,
) -> Result<(usize, Status), RootError> {
    let region = region_above(q, 0.0)?;
    let rect = Rect {
        re_min: 0.0,
        re_max: region.re_max,
        im_min: 0.0,
        im_max: region.im_max,
    };
    match count_roots(q, &rect, true, settings.parallel) {
        Ok(count) => Ok((count.roots, Status::Verified)),
        Err(_) => {
            let spectrum = spectrum_above(q, 0.0, settings, &[])?;
            Ok((spectrum.rhp_count, spectrum.status))
        }
    }
}
