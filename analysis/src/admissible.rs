//! The admissible space of DR designs: for a plant and grids over `h`, `zeta_bar` (through
//! `kd`) and `wd`, what Theorem 1 says and what the roots say.
//!
//! Each point gets the conditions of Theorem 1 with their margins, `w_hat`, the gains, and the
//! truth, computed: every root with `Re s >= floor` (a region that provably holds them, see
//! [`crate::roots::region_above`]), hence the number of roots in the open right half-plane,
//! whether `+-i wd` are simple roots, and the decay margin. A point is a DR when the count is
//! verified, no root is in the right half-plane, the pair is simple, and every other root found
//! is in the open left half-plane. The map thereby answers where a DR exists below the theorem
//! (`zeta_bar < 0.5`) and whether the theorem is ever wrong.
//!
//! Along the `wd` axis the roots move continuously, so each point starts Newton's method from
//! the previous point's roots and maps a grid only when the argument-principle count is not
//! met that way ([`crate::roots::find_roots_near`]).

use crate::boundary::DrFamily;
use crate::check::{DELAY, FREQUENCY, GAIN, ParameterError, RATIO, Range, positive, within};
use crate::design::theorem1;
use crate::plant::Plant;
use crate::record::{RecordStatus, Verdict};
use crate::roots::{Root, RootError, RootSettings, Status, spectrum_above};
use num_complex::Complex64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Why a map (or one of its points) cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AdmissibleError {
    /// A grid value or setting broke its bound.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// A root computation could not start.
    #[error(transparent)]
    Roots(#[from] RootError),
    /// The boundary of a family could not be computed.
    #[error(transparent)]
    Boundary(#[from] crate::boundary::BoundaryError),
    /// The sampled implementation asked for cannot exist.
    #[error(transparent)]
    Sampled(#[from] crate::simulate::SimulateError),
}

/// Settings of a map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MapSettings {
    /// The lowest floor is `-floor_factor / h` (1/s): the search for the decay margin stops
    /// there (default: 5; the paper's decay margin is -288 1/s = -3.5 / h).
    pub floor_factor: f64,
    /// Frequency band `[lo, hi]` in rad/s that `wd` must lie in (default: none; the paper's
    /// platform: `[0, 50.26]`).
    pub band: Option<[f64; 2]>,
    /// Largest `|g1|` in N/m (default: none).
    pub max_g1: Option<f64>,
    /// Largest `|g2|` in N s/m (default: none).
    pub max_g2: Option<f64>,
    /// Root-finder settings.
    pub roots: RootSettings,
}

impl Default for MapSettings {
    fn default() -> Self {
        Self {
            floor_factor: 5.0,
            band: None,
            max_g1: None,
            max_g2: None,
            // the map runs its lines in parallel; each point stays on its thread
            roots: RootSettings {
                conjugates: false,
                parallel: false,
                ..RootSettings::default()
            },
        }
    }
}

impl MapSettings {
    /// Checks `floor_factor` in `(0, 1e3]`, a band with `0 <= lo < hi <= 1e6` rad/s, and gain
    /// limits finite and `>= 0`.
    pub fn validate(&self) -> Result<(), AdmissibleError> {
        positive("floor_factor", self.floor_factor)?;
        within(
            "floor_factor",
            self.floor_factor,
            Range { lo: 0.0, hi: 1e3 },
        )?;
        if let Some([lo, hi]) = self.band {
            within("band lo", lo, Range { lo: 0.0, hi: 1e6 })?;
            within("band hi", hi, Range { lo, hi: 1e6 })?;
        }
        if let Some(g) = self.max_g1 {
            within("max_g1", g, GAIN)?;
        }
        if let Some(g) = self.max_g2 {
            within("max_g2", g, GAIN)?;
        }
        self.roots.validate()?;
        Ok(())
    }
}

/// One design point of the map. Field names are the CSV columns of `drtk map`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapPoint {
    /// Delay, s.
    pub h: f64,
    /// Closed-loop damping ratio.
    pub zeta_bar: f64,
    /// Designed frequency, rad/s.
    pub wd: f64,
    /// Virtual damping `kd = 2 (zeta_bar - zeta) m wn`, N s/m.
    pub kd: f64,
    /// `d = 2 zeta_bar`.
    pub d: f64,
    /// Margin of `d >= 1`.
    pub margin_d: f64,
    /// Margin of `d <= 3 pi / (2 a h)`.
    pub margin_upper: f64,
    /// Margin of `d > (sqrt(2)+1)^2 a h`.
    pub margin_lower: f64,
    /// Whether Theorem 1 applies to `(a, d, h)`.
    pub theorem_applies: bool,
    /// End frequency (7), when it exists.
    pub w_hat: Option<f64>,
    /// Whether `wd < w_hat` (the theorem's frequency range).
    pub wd_below_w_hat: bool,
    /// `b1(wd)`, 1/s^2.
    pub b1: f64,
    /// `b2(wd)`, 1/s.
    pub b2: f64,
    /// `g1 = m b1`, N/m.
    pub g1: f64,
    /// `g2 = m b2`, N s/m.
    pub g2: f64,
    /// Whether `wd` is inside the band (true when no band is set).
    pub in_band: bool,
    /// Whether the gains respect the limits (true when none are set).
    pub gains_ok: bool,
    /// Roots in the open right half-plane (conjugates counted, with multiplicity; a root within
    /// [`ON_AXIS`] of the axis is on it).
    pub rhp_count: usize,
    /// Whether `i wd` is a root (within `1e-6 max(1, wd)`) and simple.
    pub pair_simple: bool,
    /// Real part of the root found at `i wd` (how exactly the pair sits on the axis).
    pub pair_re: Option<f64>,
    /// Largest real part of the other roots; `None` if none is above the lowest floor.
    pub decay_margin: Option<f64>,
    /// The certified floor: every root with `Re s >= floor` was found. It is lowered from near
    /// the previous point's decay margin (or from `-0.5 / h`) in steps of `2 / h` until a root
    /// other than the pair is found, down to `-floor_factor / h`.
    pub floor: f64,
    /// `verified`, `count_mismatch` or `not_converged`, or `invalid: <why>` for a point that
    /// could not be evaluated (e.g. a `zeta_bar` below the plant's own damping).
    pub status: RecordStatus,
    /// A delayed resonator: verified, no right-half-plane root, the pair simple, and every other
    /// root found in the open left half-plane.
    pub is_dr: bool,
    /// Theorem 1 applies and `wd < w_hat`, but the point is not a DR (the theorem would be
    /// wrong, or the computation could not verify it).
    pub contradicts_theorem: bool,
    /// Roots found with `Re s >= floor` (upper half-plane and real).
    pub roots_found: usize,
    /// Grid nodes mapped for this point (0 when continuation sufficed).
    pub grid_nodes: usize,
    /// Evaluations of `q` on argument-principle contours for this point.
    pub contour_evaluations: usize,
}

impl DrFamily {
    /// Roots of (5) for `(b1, b2)` in the open right half-plane (certified count; see
    /// [`spectrum_above`]), and the status that certifies it. A point on the boundary has a
    /// root on the imaginary axis, counted as not in the right half-plane.
    pub fn rhp_count(
        &self,
        p: crate::boundary::BoundaryPoint,
        settings: &RootSettings,
    ) -> Result<(usize, Status), AdmissibleError> {
        // b = g / m within the gains' and masses' bounds: |b| <= 1e12 / 1e-9
        let bound = crate::check::Range { lo: 0.0, hi: 1e21 };
        crate::check::magnitude_within("b1", p.b1, bound)?;
        crate::check::magnitude_within("b2", p.b2, bound)?;
        let sp = spectrum_above(&self.quasipolynomial(p), 0.0, settings, &[])?;
        Ok((sp.rhp_count, sp.status))
    }
}

/// What a neighbouring point of a map passes on: its roots (Newton's starting points), its
/// decay margin (where to start the floor), and Theorem 1's end frequency of its line.
#[derive(Debug, Clone, PartialEq)]
pub struct Neighbour {
    /// Its roots with `Re s >= floor`.
    pub roots: Vec<Complex64>,
    /// Its decay margin.
    pub decay_margin: Option<f64>,
    /// Its certified floor.
    pub floor: f64,
    /// `w_hat` of its family `(a, d, h)`: it does not depend on `wd`, so the points of a
    /// `wd` line share it (a quarter of a point's work when computed for each).
    pub end_frequency: Option<(DrFamily, Option<f64>)>,
}

/// Evaluates one design point for `plant` at `(h, zeta_bar, wd)`, starting from a neighbouring
/// point's roots and decay margin where given. Returns the point and what it passes on.
///
/// The floor starts a quarter of `1/h` below the neighbour's decay margin (at the neighbour's
/// floor if it found no other root, at `-0.5 / h` without a neighbour) and is lowered in steps of `2 / h` until the certified region above it holds a root other
/// than the designed pair, or it reaches `-floor_factor / h`. The region's size grows like
/// `e^{h |floor|}`, so starting near the answer is what keeps a point cheap.
///
/// Errors only for invalid inputs (`h`, `wd` not positive and finite, an invalid plant or
/// settings); a point that cannot be designed (`zeta_bar` below the plant's damping, which would
/// need `kd < 0`) is returned with status `invalid: ...`.
pub fn evaluate_point(
    plant: &Plant,
    h: f64,
    zeta_bar: f64,
    wd: f64,
    settings: &MapSettings,
    neighbour: Option<&Neighbour>,
) -> Result<(MapPoint, Neighbour), AdmissibleError> {
    plant.validate()?;
    within("h", h, DELAY)?;
    within("wd", wd, FREQUENCY)?;
    within("zeta_bar", zeta_bar, RATIO)?;
    settings.validate()?;
    let (a, zeta) = (plant.wn(), plant.zeta());
    let d = 2.0 * zeta_bar;
    let kd = plant.virtual_damping_for(zeta_bar);
    let adm = theorem1(a, d, h);
    let family = DrFamily { a, d, h };
    let w_hat = match neighbour.and_then(|n| n.end_frequency) {
        Some((f, w_hat)) if same_family(&f, &family) => w_hat,
        _ => family.end_frequency().ok().map(|e| e.w_hat),
    };
    let p = family.point(wd);
    let (g1, g2) = (plant.m * p.b1, plant.m * p.b2);
    let lowest = -settings.floor_factor / h;
    let mut point = MapPoint {
        h,
        zeta_bar,
        wd,
        kd,
        d,
        margin_d: adm.conditions[0].margin,
        margin_upper: adm.conditions[1].margin,
        margin_lower: adm.conditions[2].margin,
        theorem_applies: adm.applies,
        w_hat,
        wd_below_w_hat: w_hat.is_some_and(|w| wd < w),
        b1: p.b1,
        b2: p.b2,
        g1,
        g2,
        in_band: settings.band.is_none_or(|[lo, hi]| lo <= wd && wd <= hi),
        gains_ok: settings.max_g1.is_none_or(|m| g1.abs() <= m)
            && settings.max_g2.is_none_or(|m| g2.abs() <= m),
        rhp_count: 0,
        pair_simple: false,
        pair_re: None,
        decay_margin: None,
        floor: lowest,
        status: RecordStatus::new(Verdict::NotConverged),
        is_dr: false,
        contradicts_theorem: false,
        roots_found: 0,
        grid_nodes: 0,
        contour_evaluations: 0,
    };
    if d <= 0.0 || kd < 0.0 {
        point.status = if d <= 0.0 {
            RecordStatus::invalid("zeta_bar must be > 0")
        } else {
            RecordStatus::invalid(format!("zeta_bar < zeta = {zeta} would need kd < 0"))
        };
        return Ok((
            point,
            Neighbour {
                roots: Vec::new(),
                decay_margin: None,
                floor: -0.5 / h,
                end_frequency: Some((family, w_hat)),
            },
        ));
    }
    let q = family.quasipolynomial(p);
    let target = Complex64::new(0.0, wd);
    let near = |r: &Root| modulus_dist(r.s(), target) <= 1e-6 * wd.max(1.0);
    let start = match neighbour {
        Some(Neighbour {
            decay_margin: Some(m),
            ..
        }) => m.min(0.0) - 0.25 / h,
        Some(n) => n.floor,
        None => -0.5 / h,
    };
    let mut floor = start.max(lowest);
    let mut guesses: &[Complex64] = neighbour.map_or(&[], |n| &n.roots);
    let mut found: Vec<Complex64>;
    let sp = loop {
        let sp = spectrum_above(&q, floor, &settings.roots, guesses)?;
        point.grid_nodes += sp.grid_nodes;
        point.contour_evaluations += sp.contour_evaluations;
        let others = sp.roots.iter().any(|r| !near(r));
        if others || floor <= lowest || sp.status != Status::Verified {
            break sp;
        }
        found = sp.roots.iter().map(|r| r.s()).collect();
        guesses = &found;
        floor = (floor - 2.0 / h).max(lowest);
    };
    let pair = sp.roots.iter().find(|r| near(r));
    point.floor = floor;
    point.pair_simple = pair.is_some_and(|r| r.multiplicity == 1);
    point.pair_re = pair.map(|r| r.re);
    point.decay_margin = sp
        .roots
        .iter()
        .filter(|r| !near(r))
        .map(|r| r.re)
        .reduce(f64::max);
    point.rhp_count = sp.rhp_count;
    point.status = RecordStatus::from(&sp.status);
    point.roots_found = sp.roots.len();
    point.is_dr = sp.status == Status::Verified
        && sp.rhp_count == 0
        && point.pair_simple
        && point.decay_margin.is_none_or(|m| m < 0.0);
    point.contradicts_theorem = point.theorem_applies && point.wd_below_w_hat && !point.is_dr;
    let next = Neighbour {
        roots: sp.roots.iter().map(|r| r.s()).collect(),
        decay_margin: point.decay_margin,
        floor,
        end_frequency: Some((family, w_hat)),
    };
    Ok((point, next))
}

/// Whether two families are the same to the bit (so that a passed-on `w_hat` is this one's).
fn same_family(x: &DrFamily, y: &DrFamily) -> bool {
    x.a.to_bits() == y.a.to_bits()
        && x.d.to_bits() == y.d.to_bits()
        && x.h.to_bits() == y.h.to_bits()
}

fn modulus_dist(a: Complex64, b: Complex64) -> f64 {
    crate::quasipoly::modulus(a - b)
}

/// The axes of a map: every combination, `wd` innermost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapGrid {
    /// Delays, s.
    pub h: Vec<f64>,
    /// Closed-loop damping ratios.
    pub zeta_bar: Vec<f64>,
    /// Design frequencies, rad/s.
    pub wd: Vec<f64>,
}

/// The most points a map may have (streamed by [`map_streamed`]: memory does not grow with it;
/// at about 1.2e5 points/s on two cores, 1e8 points take about 14 minutes).
pub const MAX_MAP_POINTS: usize = 100_000_000;

/// The most points [`map`] returns in memory (a few hundred bytes each: about 0.3 GB, and
/// several times that as JSON in the Python package); larger maps go through
/// [`map_streamed`] (`drtk map`) or `drtk sweep`.
pub const MAX_COLLECTED_POINTS: usize = 1_000_000;

/// Points evaluated between two calls of a streamed map's sink (whole `wd` lines): what the
/// map holds in memory, and how often a caller can report progress or stop it (about 0.2 s
/// of work on two cores).
const BATCH_POINTS: usize = 16_384;

impl MapGrid {
    /// Number of points (`usize::MAX` if the product overflows).
    pub fn len(&self) -> usize {
        self.h
            .len()
            .checked_mul(self.zeta_bar.len())
            .and_then(|n| n.checked_mul(self.wd.len()))
            .unwrap_or(usize::MAX)
    }

    /// Whether the grid has no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Checks every axis non-empty with every value in its bounds (`h` in [`DELAY`], `wd` in
    /// [`FREQUENCY`], `zeta_bar` in [`RATIO`]) and at most [`MAX_MAP_POINTS`] points, so that
    /// a map that starts also finishes (no bad value halfway through a streamed file).
    pub fn validate(&self) -> Result<(), AdmissibleError> {
        for (name, length, axis, range) in [
            ("h", "h axis length", &self.h, DELAY),
            ("zeta_bar", "zeta_bar axis length", &self.zeta_bar, RATIO),
            ("wd", "wd axis length", &self.wd, FREQUENCY),
        ] {
            if axis.is_empty() {
                return Err(ParameterError::NotPositive {
                    name: length,
                    value: 0.0,
                }
                .into());
            }
            for &v in axis {
                within(name, v, range)?;
            }
        }
        crate::check::at_most(
            "map points",
            self.len(),
            MAX_MAP_POINTS,
            "split the study with `drtk sweep`",
        )?;
        Ok(())
    }
}

/// How a streamed map ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Streamed {
    /// Every point was evaluated and passed to the sink.
    Complete,
    /// The sink asked to stop (an interrupt, a failed write); the points passed so far are in
    /// grid order.
    Stopped,
}

/// Evaluates every point of `grid` ([`evaluate_point`]), lines of `wd` in parallel, each line
/// with continuation, and passes them to `sink` in grid order (`h` outermost, `wd` innermost)
/// in batches of whole lines: memory is one batch's, whatever the grid's size. The points are
/// the same for any thread count and batch size (a line's result depends only on its own
/// points). Inputs are checked before the first point ([`MapGrid::validate`],
/// [`MapSettings::validate`], the plant), so a map that starts runs to its end unless the sink
/// returns [`std::ops::ControlFlow::Break`].
pub fn map_streamed(
    plant: &Plant,
    grid: &MapGrid,
    settings: &MapSettings,
    mut sink: impl FnMut(&[MapPoint]) -> std::ops::ControlFlow<()>,
) -> Result<Streamed, AdmissibleError> {
    plant.validate()?;
    settings.validate()?;
    grid.validate()?;
    let per_line = grid.wd.len();
    let lines_per_batch = (BATCH_POINTS / per_line).max(1);
    let lines = grid
        .h
        .iter()
        .flat_map(|&h| grid.zeta_bar.iter().map(move |&z| (h, z)));
    let mut batch: Vec<(f64, f64)> = Vec::with_capacity(lines_per_batch);
    let mut lines = lines.peekable();
    while lines.peek().is_some() {
        batch.clear();
        batch.extend(lines.by_ref().take(lines_per_batch));
        let results: Vec<Result<Vec<MapPoint>, AdmissibleError>> = batch
            .par_iter()
            .map(|&(h, zeta_bar)| {
                let mut neighbour: Option<Neighbour> = None;
                grid.wd
                    .iter()
                    .map(|&wd| {
                        let (point, next) =
                            evaluate_point(plant, h, zeta_bar, wd, settings, neighbour.as_ref())?;
                        neighbour = Some(next);
                        Ok(point)
                    })
                    .collect()
            })
            .collect();
        let mut points = Vec::with_capacity(batch.len() * per_line);
        for r in results {
            points.extend(r?);
        }
        if sink(&points).is_break() {
            return Ok(Streamed::Stopped);
        }
    }
    Ok(Streamed::Complete)
}

/// Every point of `grid` in memory, in grid order ([`map_streamed`]); at most
/// [`MAX_COLLECTED_POINTS`] points.
pub fn map(
    plant: &Plant,
    grid: &MapGrid,
    settings: &MapSettings,
) -> Result<Vec<MapPoint>, AdmissibleError> {
    grid.validate()?;
    crate::check::at_most(
        "map points held in memory",
        grid.len(),
        MAX_COLLECTED_POINTS,
        "stream larger maps with `drtk map` or `drtk sweep`",
    )?;
    let mut out = Vec::with_capacity(grid.len());
    map_streamed(plant, grid, settings, |points| {
        out.extend_from_slice(points);
        std::ops::ControlFlow::Continue(())
    })?;
    Ok(out)
}

/// The sampled controller's verdict on every point of a map (`docs/theory.md` 9.5), in
/// parallel and in order: each point's design (its `h`, `wd`, `kd`, Theorem 1 or not)
/// implemented as `spec`, which is checked first ([`crate::sampled::SampledSpec::validate`]).
/// Points the map could not evaluate are `invalid: not a design`.
pub fn sampled_map(
    plant: &Plant,
    points: &[MapPoint],
    spec: &crate::sampled::SampledSpec,
) -> Result<Vec<crate::sampled::SampledPoint>, AdmissibleError> {
    use crate::design::{DesignInput, VirtualDamping, design};
    use crate::sampled::{SampledPoint, evaluate_sampled};
    plant.validate()?;
    spec.validate()?;
    Ok(points
        .par_iter()
        .map(|p| {
            if p.status.is(Verdict::Invalid) {
                return SampledPoint::invalid("not a design");
            }
            let input = DesignInput {
                h: p.h,
                wd: p.wd,
                virtual_damping: VirtualDamping::Given(p.kd),
                allow_outside_theorem: true,
            };
            match design(plant, &input) {
                Ok(d) => evaluate_sampled(&d, spec),
                Err(e) => SampledPoint::invalid(e),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_design_is_a_dr_with_its_decay_margin() {
        let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
        let (p, _) =
            evaluate_point(&plant, 0.012, 0.5, 13.823, &MapSettings::default(), None).unwrap();
        assert!(
            p.theorem_applies && p.is_dr && !p.contradicts_theorem,
            "{p:?}"
        );
        assert_eq!(p.rhp_count, 0);
        assert!((p.decay_margin.unwrap() + 287.999_260_798_262).abs() < 1e-9);
        assert!((p.kd - 23.229_921_768_588_53).abs() < 1e-9);
    }

    #[test]
    fn zeta_bar_below_the_plant_is_invalid_not_an_error() {
        let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
        let (p, _) =
            evaluate_point(&plant, 0.012, 0.01, 13.823, &MapSettings::default(), None).unwrap();
        assert!(p.status.is(Verdict::Invalid), "{}", p.status);
        assert!(!p.is_dr);
    }
}
