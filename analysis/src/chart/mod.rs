//! Stability charts in any two parameters and delay margins along one (`docs/theory.md`
//! section 15).
//!
//! A [`Family`] gives the system at each parameter point. [`chart`] traces every curve in a
//! box of two parameters where a root crosses the imaginary axis (a pair `+-i w` or a real root
//! at `s = 0`), with `w` along the curve and the gradient of the crossing root's real part,
//! cuts the box into regions, certifies each region's right-half-plane count by the argument
//! principle at an interior point and checks that the counts change across every curve as its
//! direction says. [`delay_margin`] does the same along one parameter exactly: every crossing
//! value to machine precision, the stability intervals and the first loss of stability.
//!
//! How crossings are found (module `line`): on lines of the box, the zeros of
//! `(w, t) -> f(i w; p(t))` from a grid resolved to a twelfth of a phase turn, refined by
//! Newton's method. The curves through them are followed by continuation (module `trace`).
//! Neither step alone proves that nothing was missed; the certified counts check it: a missed
//! curve between two regions shows as a disagreement across a curve, one inside a region (a
//! closed curve between the search lines) as an uneven count among the region's sample
//! points, a missed crossing on a margin's line as a count that the crossings do not predict.
//! The search is then refined, and what remains is reported (`inconsistent`), never passed as
//! verified. A missed pair of curves whose effects cancel (two crossings in opposite
//! directions between the same two counted points) is not detectable by counts.
//!
//! ```
//! use analysis::chart::{MarginSettings, MarginStatus, delay_margin};
//! use analysis::quasipoly::Quasipolynomial;
//! // x' = -x - 2 x(t - tau): q(s) = s + 1 + 2 e^{-tau s}; margin 2 pi / (3 sqrt 3)
//! let family = |p: &[f64]| {
//!     Quasipolynomial::new(vec![0.0, p[0]], vec![vec![1.0, 1.0], vec![2.0]]).map_err(|e| e.to_string())
//! };
//! let settings = MarginSettings { up_to: 5.0, ..MarginSettings::default() };
//! let m = delay_margin(&family, &settings).unwrap();
//! assert_eq!(m.status, MarginStatus::Verified);
//! let exact = 2.0 * std::f64::consts::PI / (3.0 * 3f64.sqrt());
//! assert!((m.margin.unwrap() - exact).abs() < 1e-12 * exact);
//! ```

mod family;
mod line;
mod margin;
mod regions;
mod trace;

pub use family::Family;
pub use margin::{
    Crossing, DelayMargin, Direction, EndCount, Interval, MAX_CROSSINGS, MarginSettings,
    MarginStatus, delay_margin,
};
pub use regions::{ChartRegion, Disagreement, UnevenRegion};
pub use trace::{CurveEnd, CurveKind};

use crate::check::{ParameterError, Short};
use crate::roots::{Characteristic, RootError, RootSettings};
use line::{Line, instance, line_zeros, resolution};
use margin::{check_grid, root_derivative};
use serde::{Deserialize, Serialize};
use trace::{Frame, Traced, distance_to, trace};

/// Why a chart or a margin cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChartError {
    /// A setting out of range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// An axis or range with `lo >= hi`.
    #[error("{name}: the range [{lo}, {hi}] is empty (lo must be below hi)", lo = Short(*lo), hi = Short(*hi))]
    EmptyRange {
        /// The axis or setting.
        name: String,
        /// Its lower end.
        lo: f64,
        /// Its upper end.
        hi: f64,
    },
    /// A value outside the range it must lie in.
    #[error("{name} = {value}: must be in [{lo}, {hi}]", value = Short(*value), lo = Short(*lo), hi = Short(*hi))]
    Outside {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The range's lower end.
        lo: f64,
        /// Its upper end.
        hi: f64,
    },
    /// The family has no valid system at a point of the range.
    #[error("no valid system at {at}: {why}", at = point(at))]
    Instance {
        /// The parameter values.
        at: Vec<f64>,
        /// Why.
        why: String,
    },
    /// No bound on the crossing frequencies (a neutral system whose chains reach the axis).
    #[error("no bound on the crossing frequencies at {at}: give w_max", at = point(at))]
    NoFrequencyBound {
        /// The parameter values.
        at: Vec<f64>,
    },
    /// The characteristic function's phase turns faster than the finest probe resolves (more
    /// than 4 + 1/64 of 32,768 steps over a quarter turn): the grid would alias.
    #[error(
        "the phase of f(i w) turns faster along {along} than 32768 probe points resolve: a smaller range or w_max"
    )]
    Unresolved {
        /// `w` or the line's parameter.
        along: &'static str,
    },
    /// The work asked for exceeds a limit.
    #[error("{what}: {value} is more than the limit {limit}", value = Short(*value), limit = Short(*limit))]
    TooLarge {
        /// What is counted.
        what: &'static str,
        /// How many.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// A certified count could not start.
    #[error(transparent)]
    Root(#[from] RootError),
    /// Stopped by [`crate::interrupt::request`].
    #[error("interrupted")]
    Interrupted,
}

fn point(p: &[f64]) -> String {
    let v: Vec<String> = p.iter().map(|x| Short(*x).to_string()).collect();
    format!("({})", v.join(", "))
}

/// The largest `|s|` of a root with `Re s >= 0` over `points` (the modulus bound of the root
/// finder at each), 1 % wider.
pub(crate) fn frequency_bound<F: Family>(
    family: &F,
    points: &[Vec<f64>],
) -> Result<f64, ChartError> {
    let mut w = 0.0f64;
    for p in points {
        let system = instance(family, p)?;
        let r = system
            .modulus_bound(0.0)
            .ok_or_else(|| ChartError::NoFrequencyBound { at: p.clone() })?;
        w = w.max(r);
    }
    Ok((1.01 * w).max(1e-6))
}

/// One axis of a chart: a named parameter and its range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The parameter's name (as the family's input names it).
    pub name: String,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Axis {
    /// Finite ends with `lo < hi`.
    pub fn validate(&self) -> Result<(), ChartError> {
        if !self.lo.is_finite() || !self.hi.is_finite() || self.lo >= self.hi {
            return Err(ChartError::EmptyRange {
                name: self.name.clone(),
                lo: self.lo,
                hi: self.hi,
            });
        }
        Ok(())
    }
}

/// Settings of [`chart`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChartSettings {
    /// Largest crossing frequency, rad per time unit; `None`: the root finder's bound on `|s|`
    /// for `Re s >= 0` at the box's corners and centre (valid throughout for delays and for
    /// parameters entering as plain values, whose bound grows with their modulus).
    pub w_max: Option<f64>,
    /// Lines per axis inside the box searched for crossings, besides its four edges (a closed
    /// curve between two lines is found only by the count check).
    pub lines: usize,
    /// Raster cells per axis for the regions.
    pub raster: usize,
    /// Times lines and grids are doubled when counts and curves disagree.
    pub refinements: usize,
    /// Settings of the certified counts.
    pub roots: RootSettings,
}

impl Default for ChartSettings {
    fn default() -> Self {
        Self {
            w_max: None,
            lines: 6,
            raster: 240,
            refinements: 1,
            roots: RootSettings {
                parallel: false,
                ..RootSettings::default()
            },
        }
    }
}

impl ChartSettings {
    /// `lines <= 200`, `raster` in `[16, 2000]`, `refinements <= 4`, `w_max` a frequency.
    pub fn validate(&self) -> Result<(), ChartError> {
        use crate::check::{at_most, within};
        if let Some(w) = self.w_max {
            within("w_max", w, crate::check::FREQUENCY)?;
        }
        at_most("lines", self.lines, 200, "each is a grid of crossings")?;
        at_most("raster", self.raster, 2000, "cells per axis")?;
        if self.raster < 16 {
            return Err(ChartError::Outside {
                name: "raster",
                value: self.raster as f64,
                lo: 16.0,
                hi: 2000.0,
            });
        }
        at_most("refinements", self.refinements, 4, "each doubles the lines")?;
        self.roots.validate()?;
        Ok(())
    }
}

/// A point of a crossing curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// The crossing root is `i w` (`0` on a real-root curve).
    pub w: f64,
    /// The first parameter.
    pub x: f64,
    /// The second parameter.
    pub y: f64,
    /// `Re ds/dx` of the crossing root (implicit differentiation).
    pub dre_dx: f64,
    /// `Re ds/dy`.
    pub dre_dy: f64,
}

impl CurvePoint {
    /// The sign of `Re ds/dx`: `+1` when growing `x` pushes the root into the right
    /// half-plane, `-1` when out of it, `0` when `x` alone does not move it across.
    pub fn direction(&self) -> i8 {
        let g = self.dre_dx.hypot(self.dre_dy);
        if self.dre_dx.abs() <= 1e-9 * g || g == 0.0 {
            0
        } else if self.dre_dx > 0.0 {
            1
        } else {
            -1
        }
    }
}

/// A crossing curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// A pair `+-i w` or a real root at 0.
    pub kind: CurveKind,
    /// The points, each a converged zero (relative residual <= 1e-13 of the terms' size in
    /// practice); consecutive points at most 1 % of the box (and `w_max`) apart.
    pub points: Vec<CurvePoint>,
    /// How each end was reached.
    pub ends: [CurveEnd; 2],
}

/// Whether a chart (or a margin, [`MarginStatus`]) is proved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChartStatus {
    /// Every count verified, and the counts agree with every curve's (crossing's) direction.
    Verified,
    /// Some count is not verified.
    NotCertified,
    /// Verified counts disagree with the curves or crossings after refining: one is missing
    /// (a closed curve between the search lines, two crossings closer than the grid) or a
    /// count is wrong.
    Inconsistent,
}

impl ChartStatus {
    /// From whether every count is verified and whether the counts agree with the crossings.
    pub fn of(verified: bool, consistent: bool) -> Self {
        match (verified, consistent) {
            (false, _) => Self::NotCertified,
            (true, false) => Self::Inconsistent,
            (true, true) => Self::Verified,
        }
    }

    /// The record name (as serialised).
    pub fn name(self) -> &'static str {
        match self {
            Self::Verified => "verified",
            Self::NotCertified => "not_certified",
            Self::Inconsistent => "inconsistent",
        }
    }
}

/// A stability chart in two parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Chart {
    /// The first parameter's axis.
    pub x: Axis,
    /// The second's.
    pub y: Axis,
    /// Every crossing curve found.
    pub curves: Vec<Curve>,
    /// The regions with their certified counts.
    pub regions: Vec<ChartRegion>,
    /// Curves across which the counts do not change as predicted.
    pub disagreements: Vec<Disagreement>,
    /// Points inside regions (an `8 x 8` sample of the box) whose counts differ from their
    /// region's: a curve missed there.
    pub uneven: Vec<UnevenRegion>,
    /// Largest crossing frequency searched.
    pub w_max: f64,
    /// Search lines per axis inside the box (after refinements).
    pub lines: usize,
    /// Raster cells per axis.
    pub raster: usize,
    /// The region of each raster cell, row by row from `(x.lo, y.lo)` (`None` on a curve);
    /// not serialised (the figure's file has it).
    #[serde(skip)]
    pub cells: Vec<Option<usize>>,
    /// Whether the chart is proved.
    pub status: ChartStatus,
}

impl Chart {
    /// The region holding `(x, y)` (the raster cell's), `None` outside the box or on a curve.
    pub fn region_at(&self, x: f64, y: f64) -> Option<&ChartRegion> {
        let n = self.raster;
        let u = (x - self.x.lo) / (self.x.hi - self.x.lo);
        let v = (y - self.y.lo) / (self.y.hi - self.y.lo);
        if !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&v) {
            return None;
        }
        let i = ((u * n as f64) as usize).min(n - 1);
        let j = ((v * n as f64) as usize).min(n - 1);
        self.cells
            .get(j * n + i)
            .copied()
            .flatten()
            .map(|r| &self.regions[r])
    }
}

/// The stability chart of `family` over `x` times `y`.
///
/// Tolerance: every curve point solves the crossing equations to a relative residual of about
/// 1e-13 of the terms' size (so well-conditioned points are exact to ~1e-12); consecutive
/// points are at most 1 % of the box apart; regions narrower than a raster cell are not
/// separated. The counts are certified by the argument principle.
pub fn chart<F: Family>(
    family: &F,
    x: &Axis,
    y: &Axis,
    settings: &ChartSettings,
) -> Result<Chart, ChartError> {
    x.validate()?;
    y.validate()?;
    settings.validate()?;
    let corners: Vec<Vec<f64>> = [
        [x.lo, y.lo],
        [x.hi, y.lo],
        [x.lo, y.hi],
        [x.hi, y.hi],
        [0.5 * (x.lo + x.hi), 0.5 * (y.lo + y.hi)],
    ]
    .iter()
    .map(|p| p.to_vec())
    .collect();
    let w_max = match settings.w_max {
        Some(w) => w,
        None => frequency_bound(family, &corners)?,
    };
    let frame = Frame {
        w_max,
        x: [x.lo, x.hi],
        y: [y.lo, y.hi],
    };
    let mut lines = settings.lines;
    let mut attempt = 0;
    loop {
        let curves = curves(family, &frame, lines)?;
        let found = regions::regions(family, &frame, &curves, settings.raster, &settings.roots)?;
        let consistent = found.disagreements.is_empty() && found.uneven.is_empty();
        if found.verified && !consistent && attempt < settings.refinements {
            attempt += 1;
            lines = 2 * lines + 1;
            continue;
        }
        let regions::Regions {
            regions,
            cells,
            disagreements,
            uneven,
            verified,
        } = found;
        let status = ChartStatus::of(verified, consistent);
        return Ok(Chart {
            x: x.clone(),
            y: y.clone(),
            curves,
            regions,
            disagreements,
            uneven,
            w_max,
            lines,
            raster: settings.raster,
            cells,
            status,
        });
    }
}

/// Every curve through the crossings on the box's edges and `lines` interior lines per axis.
fn curves<F: Family>(family: &F, frame: &Frame, lines: usize) -> Result<Vec<Curve>, ChartError> {
    let [xlo, xhi] = frame.x;
    let [ylo, yhi] = frame.y;
    let fraction = |k: usize| k as f64 / (lines + 1) as f64;
    // lines along x (fixed y), then along y (fixed x): edges first
    let mut search: Vec<Line> = Vec::new();
    let fixed_y: Vec<f64> = [ylo, yhi]
        .into_iter()
        .chain((1..=lines).map(|k| ylo + fraction(k) * (yhi - ylo)))
        .collect();
    let fixed_x: Vec<f64> = [xlo, xhi]
        .into_iter()
        .chain((1..=lines).map(|k| xlo + fraction(k) * (xhi - xlo)))
        .collect();
    for &v in &fixed_y {
        search.push(Line {
            base: vec![xlo, v],
            axis: 0,
            lo: xlo,
            hi: xhi,
        });
    }
    for &v in &fixed_x {
        search.push(Line {
            base: vec![v, ylo],
            axis: 1,
            lo: ylo,
            hi: yhi,
        });
    }
    // seeds in the unit cube, pairs then real roots, in line order
    let mut pairs: Vec<[f64; 3]> = Vec::new();
    let mut reals: Vec<[f64; 3]> = Vec::new();
    for l in &search {
        let grid = resolution(family, l, frame.w_max)?;
        check_grid(grid)?;
        let zeros = line_zeros(family, l, frame.w_max, grid)?;
        let point = |w: f64, t: f64| -> [f64; 3] {
            let p = l.at(t);
            frame.unit([w, p[0], p[1]])
        };
        pairs.extend(zeros.complex.iter().map(|&[w, t]| point(w, t)));
        reals.extend(zeros.real.iter().map(|&t| point(0.0, t)));
    }
    let mut traced: Vec<Traced> = Vec::new();
    const MAX_CURVES: usize = 2000;
    for (kind, seeds) in [(CurveKind::Pair, &pairs), (CurveKind::Real, &reals)] {
        for &seed in seeds {
            let known = traced
                .iter()
                .filter(|c| c.kind == kind)
                .any(|c| distance_to(&c.points, seed) < 1e-3);
            if known {
                continue;
            }
            if traced.len() >= MAX_CURVES {
                return Err(ChartError::TooLarge {
                    what: "crossing curves in the box (a smaller box)",
                    value: (traced.len() + 1) as f64,
                    limit: MAX_CURVES as f64,
                });
            }
            if let Some(c) = trace(family, frame, kind, seed)? {
                traced.push(c);
            }
        }
    }
    traced
        .iter()
        .map(|c| curve_with_gradients(family, frame, c))
        .collect()
}

/// The traced curve in the parameters' units, with `grad Re s` at every point.
fn curve_with_gradients<F: Family>(
    family: &F,
    frame: &Frame,
    c: &Traced,
) -> Result<Curve, ChartError> {
    use rayon::prelude::*;
    let points = c
        .points
        .par_iter()
        .map(|&u| {
            let [w, x, y] = frame.point(u);
            let w = if c.kind == CurveKind::Real { 0.0 } else { w };
            let along = |axis: usize, lo: f64, hi: f64| Line {
                base: vec![x, y],
                axis,
                lo,
                hi,
            };
            let t = [x, y];
            let dx = root_derivative(family, &along(0, frame.x[0], frame.x[1]), w, t[0])?;
            let dy = root_derivative(family, &along(1, frame.y[0], frame.y[1]), w, t[1])?;
            Ok(CurvePoint {
                w,
                x,
                y,
                dre_dx: dx.re,
                dre_dy: dy.re,
            })
        })
        .collect::<Result<Vec<_>, ChartError>>()?;
    Ok(Curve {
        kind: c.kind,
        points,
        ends: c.ends,
    })
}

/// Every crossing on the line `axis` of the chart's box through `at` (the other coordinate
/// fixed): `(w, t)` pairs to machine precision, for checking curves against reference points.
pub fn crossings_on_line<F: Family>(
    family: &F,
    at: [f64; 2],
    axis: usize,
    range: [f64; 2],
    w_max: f64,
) -> Result<Vec<[f64; 2]>, ChartError> {
    let line = Line {
        base: at.to_vec(),
        axis: axis.min(1),
        lo: range[0],
        hi: range[1],
    };
    let grid = resolution(family, &line, w_max)?;
    check_grid(grid)?;
    Ok(line_zeros(family, &line, w_max, grid)?.complex)
}
