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
mod grid;
mod newton;

use crate::error::{ParameterError, finite, positive};
use crate::quasipoly::{Kind, Quasipolynomial, modulus};
use crate::tolerance::Tolerance;
use argument::{Rect, TooClose, count_roots};
use grid::Grid;
use newton::{NewtonEnd, cluster, newton, newton_real};
use num_complex::Complex64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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
        "the grid would have {nodes} nodes (step {step}), more than the limit {limit}: use a larger grid step or a smaller region"
    )]
    GridTooLarge {
        /// Nodes the grid would need.
        nodes: usize,
        /// The step that was asked for or proposed.
        step: f64,
        /// `RootSettings::max_grid_nodes`.
        limit: usize,
    },
    /// No region can hold every root with `Re s >= sigma`.
    #[error("no finite region holds every root with Re s >= {sigma}: {why}")]
    Unbounded {
        /// The floor asked for.
        sigma: f64,
        /// Why (advanced type, or a neutral strip reaching `sigma`).
        why: String,
    },
}

/// A rectangle `[re_min, re_max] x [im_min, im_max]` of the complex plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Lower bound of `Re s`.
    pub re_min: f64,
    /// Upper bound of `Re s`.
    pub re_max: f64,
    /// Lower bound of `Im s`.
    pub im_min: f64,
    /// Upper bound of `Im s`.
    pub im_max: f64,
}

impl Region {
    /// A validated region: finite bounds, `re_min < re_max`, `im_min < im_max`.
    ///
    /// ```
    /// let r = analysis::roots::Region::new(-300.0, 10.0, 0.0, 1000.0).unwrap();
    /// assert!(analysis::roots::Region::new(1.0, 1.0, 0.0, 1.0).is_err());
    /// # let _ = r;
    /// ```
    pub fn new(re_min: f64, re_max: f64, im_min: f64, im_max: f64) -> Result<Self, RootError> {
        let r = Self {
            re_min,
            re_max,
            im_min,
            im_max,
        };
        r.validate()?;
        Ok(r)
    }

    /// Checks finite bounds and a positive area.
    pub fn validate(&self) -> Result<(), RootError> {
        finite("re_min", self.re_min)?;
        finite("re_max", self.re_max)?;
        finite("im_min", self.im_min)?;
        finite("im_max", self.im_max)?;
        if self.re_min >= self.re_max {
            return Err(RootError::EmptyRegion {
                axis: "re",
                min: self.re_min,
                max: self.re_max,
            });
        }
        if self.im_min >= self.im_max {
            return Err(RootError::EmptyRegion {
                axis: "im",
                min: self.im_min,
                max: self.im_max,
            });
        }
        Ok(())
    }

    /// Whether `s` lies in the closed region, with a relative slack of `1e-12` for points
    /// computed on its edge.
    pub fn contains(&self, s: Complex64) -> bool {
        let slack = 1e-12 * (1.0 + modulus(s));
        s.re >= self.re_min - slack
            && s.re <= self.re_max + slack
            && s.im >= self.im_min - slack
            && s.im <= self.im_max + slack
    }
}

/// Settings of [`find_roots`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RootSettings {
    /// Grid step in the unit of `s` (default: `None`, chosen by [`grid_step_heuristic`]).
    pub grid_step: Option<f64>,
    /// Newton's stopping rule `|ds| <= abs + rel |s|` (default: abs 1e-14, rel 1e-14).
    pub newton: Tolerance,
    /// Newton iterations per estimate (default: 60).
    pub max_newton_iterations: usize,
    /// Times a cell whose count is not matched is subdivided and re-mapped with half the step
    /// (default: 8).
    pub max_refinements: usize,
    /// Largest grid allowed, in nodes (default: 2e7, i.e. 320 MB of values).
    pub max_grid_nodes: usize,
    /// For a region with `im_min = 0`, also list the conjugates of the non-real roots (marked
    /// `conjugate`); default: true.
    pub conjugates: bool,
    /// Use rayon inside one computation (large grids, many estimates, long contours); default:
    /// true. Callers that run many small computations in parallel themselves (maps, sweeps)
    /// turn it off: nested fine-grained tasks cost more than they save.
    pub parallel: bool,
}

impl Default for RootSettings {
    fn default() -> Self {
        Self {
            grid_step: None,
            newton: Tolerance::new(1e-14, 1e-14),
            max_newton_iterations: 60,
            max_refinements: 8,
            max_grid_nodes: 20_000_000,
            conjugates: true,
            parallel: true,
        }
    }
}

impl RootSettings {
    /// Checks a positive, finite grid step (if given) and nonnegative tolerances.
    pub fn validate(&self) -> Result<(), RootError> {
        if let Some(step) = self.grid_step {
            positive("grid_step", step)?;
        }
        crate::error::nonnegative("newton.abs", self.newton.abs)?;
        crate::error::nonnegative("newton.rel", self.newton.rel)?;
        Ok(())
    }
}

/// One root.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Root {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// Multiplicity (the size of the cluster counted around it).
    pub multiplicity: usize,
    /// `|q(s)|` at the reported root.
    pub residual: f64,
    /// `|q(s)|` divided by the size of the terms at `s` ([`Quasipolynomial::term_scale`]):
    /// about machine epsilon for a root to working precision.
    pub relative_residual: f64,
    /// Relative condition number of a simple root, `term_scale / (|q'(s)| max(1, |s|))`: its
    /// relative error is about this times machine epsilon. `None` for a multiple root.
    pub condition: Option<f64>,
    /// Whether this is the mirror image of a root of the region, added for real coefficients
    /// (it lies outside a region with `im_min = 0`).
    pub conjugate: bool,
}

impl Root {
    /// The root as a complex number.
    pub fn s(&self) -> Complex64 {
        Complex64::new(self.re, self.im)
    }
}

/// How a root computation ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Status {
    /// Every root of the region was found: the multiplicities add up to the argument-principle
    /// count.
    Verified,
    /// After every refinement the roots found do not add up to the count. Both numbers are of
    /// the verification region (for a mirrored computation: with the mirror images).
    CountMismatch {
        /// Argument-principle count.
        expected: usize,
        /// Roots found, with multiplicity.
        found: usize,
    },
    /// The count itself could not be certified (the contour could not be kept off the roots).
    NotConverged {
        /// What failed, and where.
        reason: String,
    },
}

/// Work counters, for tests, benchmarks and sweeps.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Counters {
    /// Grid nodes evaluated (all grids).
    pub grid_nodes: usize,
    /// Root estimates taken from the grids.
    pub estimates: usize,
    /// Newton iterations (all runs).
    pub newton_iterations: usize,
    /// Evaluations spent on argument-principle contours.
    pub contour_evaluations: usize,
    /// Cells re-mapped with a finer grid after a count mismatch.
    pub refinements: usize,
    /// Estimates re-mapped locally because Newton moved away or did not converge.
    pub local_refinements: usize,
    /// Clusters (multiple roots) resolved.
    pub clusters: usize,
    /// The argument-principle count of the verification region (with mirror images).
    pub winding: usize,
}

/// The roots of a quasipolynomial in a region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RootReport {
    /// How the computation ended; only `Verified` guarantees that no root was missed.
    pub status: Status,
    /// The roots in the region, rightmost first (then by imaginary part, descending); with
    /// conjugates appended where [`RootSettings::conjugates`] asks for them.
    pub roots: Vec<Root>,
    /// Number of roots in the region, with multiplicity (real roots once), excluding added
    /// conjugates; certified by the argument principle when `status` is `Verified`.
    pub count: usize,
    /// The region asked for.
    pub region: Region,
    /// The region whose count was certified (the region slightly enlarged so that roots on
    /// its edges are interior; mirrored about the real axis when `mirrored`).
    pub verification_region: Region,
    /// Whether the upper half was computed and mirrored (real coefficients, `im_min = 0` or a
    /// symmetric region).
    pub mirrored: bool,
    /// The grid step of the first mapping.
    pub grid_step: f64,
    /// Type of the quasipolynomial.
    pub kind: Kind,
    /// For a neutral quasipolynomial: the strip `[alpha, beta]` of real parts in which its root
    /// chains accumulate (from the difference operator). A region crossing it holds roots
    /// whose number grows without bound with `im_max`.
    pub neutral_strip: Option<[f64; 2]>,
    /// Work counters.
    pub counters: Counters,
}

/// The documented grid-step heuristic for a region expected to hold `count` roots:
///
/// `step = min( pi / (2 tau_max),  0.5 sqrt(area / count),  min(width, height) / 4 )`
///
/// The first term samples the phase of the longest delay four times per turn (QPmR uses
/// `pi / (10 tau_max)`; the count check and local refinement make a coarser start safe: on the
/// reference cases `pi / (2 tau_max)` needs no refinement, `pi / tau_max` does); the second is half the mean
/// distance between the roots the region holds, known from the argument principle before any
/// mapping; the third keeps a few cells across the region. `area` is of the mirrored region
/// when the count includes mirror images.
pub fn grid_step_heuristic(q: &Quasipolynomial, width: f64, height: f64, count: usize) -> f64 {
    let delay_term = if q.max_delay() > 0.0 {
        PI / (2.0 * q.max_delay())
    } else {
        f64::INFINITY
    };
    let spacing = 0.5 * (width * height / count.max(1) as f64).sqrt();
    delay_term.min(spacing).min(0.25 * width.min(height))
}

/// The name of a status: `verified`, `count_mismatch` or `not_converged`.
pub fn status_name(s: &Status) -> &'static str {
    match s {
        Status::Verified => "verified",
        Status::CountMismatch { .. } => "count_mismatch",
        Status::NotConverged { .. } => "not_converged",
    }
}

/// A root found so far: the upper-half representative when mirrored.
#[derive(Debug, Clone, Copy)]
struct Found {
    s: Complex64,
    multiplicity: usize,
    /// Half-side of the square counted around a cluster (0 for a simple root).
    radius: f64,
}

impl Found {
    /// Whether `z` (or, mirrored, its conjugate) lies in this cluster's square.
    fn covers(&self, z: Complex64, mirrored: bool) -> bool {
        let inside = |z: Complex64| {
            (z.re - self.s.re).abs() <= self.radius && (z.im - self.s.im).abs() <= self.radius
        };
        self.radius > 0.0 && (inside(z) || (mirrored && inside(z.conj())))
    }
}

/// The state of one computation.
struct Finder<'a> {
    q: &'a Quasipolynomial,
    settings: &'a RootSettings,
    mirrored: bool,
    found: Vec<Found>,
    counters: Counters,
}

/// Subdivision cell: a rectangle, its certified count, the grid step to map it with, its depth.
struct Cell {
    rect: Rect,
    mirrored: bool,
    count: usize,
    step: f64,
    depth: usize,
}

impl Finder<'_> {
    /// Roots found inside `rect` (half-open on the upper and right edges, so that cells of a
    /// subdivision share none), with mirror images when `mirrored`.
    fn found_in(&self, rect: &Rect, mirrored: bool) -> usize {
        self.found
            .iter()
            .filter(|f| {
                f.s.re >= rect.re_min
                    && f.s.re < rect.re_max
                    && f.s.im < rect.im_max
                    && (f.s.im >= rect.im_min || (mirrored && f.s.im >= 0.0))
            })
            .map(|f| {
                if mirrored && f.s.im > 0.0 {
                    2 * f.multiplicity
                } else {
                    f.multiplicity
                }
            })
            .sum()
    }

    /// Certified count of a cell, counting its evaluations.
    fn count(&mut self, rect: &Rect, mirrored: bool) -> Result<usize, TooClose> {
        let c = count_roots(self.q, rect, mirrored, self.settings.parallel)?;
        self.counters.contour_evaluations += c.evaluations;
        Ok(c.roots)
    }

    /// Whether `z` lies in a cluster already counted.
    fn in_cluster(&self, z: Complex64) -> bool {
        self.found.iter().any(|f| f.covers(z, self.mirrored))
    }

    /// Adds a root unless it is already known; a cluster replaces the roots inside it.
    fn add(&mut self, mut s: Complex64, multiplicity: usize, radius: f64) {
        if self.mirrored && s.im < 0.0 {
            s = s.conj();
        }
        if self.in_cluster(s) {
            return;
        }
        let tol = 1e-9 * modulus(s).max(1.0);
        if let Some(f) = self.found.iter_mut().find(|f| modulus(f.s - s) <= tol) {
            f.multiplicity = f.multiplicity.max(multiplicity);
            return;
        }
        let new = Found {
            s,
            multiplicity,
            radius,
        };
        let mirrored = self.mirrored;
        self.found.retain(|f| !new.covers(f.s, mirrored));
        self.found.push(new);
    }

    /// Maps a cell, refines its estimates, and records the roots.
    fn map_cell(&mut self, rect: &Rect, step: f64) {
        let grid = Grid::map(self.q, rect, step, self.settings.parallel);
        self.counters.grid_nodes += grid.nodes();
        let estimates = grid.estimates(self.settings.parallel);
        self.counters.estimates += estimates.len();
        // Newton from every estimate in parallel (pure), then the results are taken in the
        // estimates' order, so the outcome does not depend on the thread count.
        let (q, tol, iterations) = (
            self.q,
            self.settings.newton,
            self.settings.max_newton_iterations,
        );
        let runs: Vec<_> = if self.settings.parallel && estimates.len() >= 16 {
            estimates
                .par_iter()
                .map(|&e| newton(q, e, tol, iterations, 2.0 * step))
                .collect()
        } else {
            estimates
                .iter()
                .map(|&e| newton(q, e, tol, iterations, 2.0 * step))
                .collect()
        };
        for (e, run) in estimates.into_iter().zip(runs) {
            self.refine_from(e, run, step, 0);
        }
    }

    /// Newton from an estimate; local re-mapping when it moves away or does not converge.
    fn refine_estimate(&mut self, e: Complex64, step: f64, level: usize) {
        if self.in_cluster(e) {
            return;
        }
        let run = newton(
            self.q,
            e,
            self.settings.newton,
            self.settings.max_newton_iterations,
            2.0 * step,
        );
        self.refine_from(e, run, step, level);
    }

    /// Takes the Newton run from estimate `e` (of a grid with this step) further.
    fn refine_from(&mut self, e: Complex64, run: newton::NewtonRun, step: f64, level: usize) {
        if self.in_cluster(e) {
            return;
        }
        let tol = self.settings.newton;
        self.counters.newton_iterations += run.iterations;
        match run.end {
            NewtonEnd::Converged => self.accept(run.s, step),
            NewtonEnd::MovedAway | NewtonEnd::NotConverged if level < 2 => {
                self.counters.local_refinements += 1;
                let local = Rect {
                    re_min: e.re - 2.0 * step,
                    re_max: e.re + 2.0 * step,
                    im_min: e.im - 2.0 * step,
                    im_max: e.im + 2.0 * step,
                };
                let fine = step / 4.0;
                let grid = Grid::map(self.q, &local, fine, self.settings.parallel);
                self.counters.grid_nodes += grid.nodes();
                let estimates = grid.estimates(self.settings.parallel);
                self.counters.estimates += estimates.len();
                let before = self.found.len();
                for e2 in estimates {
                    self.refine_estimate(e2, fine, level + 1);
                }
                if self.found.len() == before && run.end == NewtonEnd::NotConverged {
                    self.try_cluster(run.s, step);
                }
            }
            NewtonEnd::NotConverged => self.try_cluster(run.s, step),
            NewtonEnd::MovedAway => {
                // an unrestricted run may still land on a root: accepting a verified root is
                // never wrong, and completeness is the count's business
                let free = newton(
                    self.q,
                    e,
                    tol,
                    self.settings.max_newton_iterations,
                    f64::INFINITY,
                );
                self.counters.newton_iterations += free.iterations;
                if free.end == NewtonEnd::Converged {
                    self.accept(free.s, step);
                }
            }
        }
    }

    /// Counts the roots around a point where Newton stalled (a multiple root in rounding
    /// noise) and records them as one root with multiplicity.
    fn try_cluster(&mut self, s: Complex64, step: f64) {
        if self.in_cluster(s) {
            return;
        }
        let scale = modulus(s).max(1.0);
        // real coefficients: a cluster near the axis is centred on it
        // the square may grow well beyond the grid step: it stops growing when another root
        // would enter it
        let rho_max = 16.0 * step + 0.1 * scale;
        if let Some(c) = cluster(self.q, s, 1e-6 * scale, rho_max, true) {
            self.counters.contour_evaluations += c.evaluations;
            self.counters.clusters += 1;
            if c.multiplicity > 1 {
                self.add(c.centre, c.multiplicity, c.radius);
            } else {
                self.add(c.centre, 1, 0.0);
            }
        }
    }

    /// Records a converged Newton result after checking it: residual at rounding level,
    /// real-axis polishing, and a multiplicity check for ill-conditioned roots.
    fn accept(&mut self, s: Complex64, step: f64) {
        if self.in_cluster(s) {
            return;
        }
        let (v, dv) = self.q.eval_with_derivative(s);
        let scale = self.q.term_scale(s);
        if modulus(v) > 1e-8 * scale {
            return; // Newton's step was small but this is no root
        }
        let size = modulus(s).max(1.0);
        let mut s = s;
        if self.mirrored && s.im.abs() <= 1e-8 * size {
            if let Some((x, k)) = newton_real(self.q, s.re, self.settings.newton, 1e-6 * size) {
                self.counters.newton_iterations += k;
                s = Complex64::new(x, 0.0);
            }
        }
        // an ill-conditioned root may be multiple: count around it
        let condition = scale / (modulus(dv) * size);
        // (NaN, from a vanishing derivative, counts as ill-conditioned)
        if condition.partial_cmp(&1e7) != Some(std::cmp::Ordering::Less) {
            self.try_cluster(s, step);
            return;
        }
        self.add(s, 1, 0.0);
    }

    /// Splits a cell into sub-cells of at most about 64 x 64 nodes of its step (at least two),
    /// each with its certified count; retries with shifted cut lines when a cut passes through
    /// a root. `None` if no cut could be certified.
    fn split(&mut self, cell: &Cell) -> Option<Vec<Cell>> {
        let r = cell.rect;
        let mut kx = (r.width() / (64.0 * cell.step)).ceil().max(1.0) as usize;
        let mut ky = (r.height() / (64.0 * cell.step)).ceil().max(1.0) as usize;
        if kx * ky == 1 {
            if r.width() >= r.height() {
                kx = 2;
            } else {
                ky = 2;
            }
        }
        'attempt: for attempt in 0..6 {
            // cut positions, shifted off the middle on retries (irrational-looking fractions)
            let shift = [0.0, 0.137, -0.211, 0.293, -0.317, 0.389][attempt];
            let cuts = |k: usize, lo: f64, hi: f64| -> Vec<f64> {
                let w = (hi - lo) / k as f64;
                let mut v: Vec<f64> = (0..=k)
                    .map(|i| {
                        if i == 0 || i == k {
                            lo + w * i as f64
                        } else {
                            lo + w * (i as f64 + shift)
                        }
                    })
                    .collect();
                v[k] = hi;
                v
            };
            let xs = cuts(kx, r.re_min, r.re_max);
            let ys = cuts(ky, r.im_min, r.im_max);
            let mut cells = Vec::with_capacity(kx * ky);
            let mut total = 0;
            for j in 0..ky {
                for i in 0..kx {
                    let rect = Rect {
                        re_min: xs[i],
                        re_max: xs[i + 1],
                        im_min: ys[j],
                        im_max: ys[j + 1],
                    };
                    let mirrored = cell.mirrored && j == 0;
                    let Ok(count) = self.count(&rect, mirrored) else {
                        continue 'attempt;
                    };
                    total += if cell.mirrored && j > 0 {
                        2 * count
                    } else {
                        count
                    };
                    cells.push(Cell {
                        rect,
                        mirrored,
                        count,
                        step: cell.step / 2.0,
                        depth: cell.depth + 1,
                    });
                }
            }
            if total == cell.count {
                return Some(cells);
            }
        }
        None
    }
}

/// The roots of `q` in `region`, verified by the argument principle; see the module docs.
///
/// Errors only for input that makes the work meaningless (invalid region or settings, a grid
/// beyond `max_grid_nodes`); a computation that ran returns a report whose `status` says
/// whether it is complete.
pub fn find_roots(
    q: &Quasipolynomial,
    region: &Region,
    settings: &RootSettings,
) -> Result<RootReport, RootError> {
    find_roots_near(q, region, settings, &[])
}

/// [`find_roots`] with guesses, e.g. the roots of a neighbouring point of a parameter map:
/// Newton's method is run from each guess first, and if the roots found add up to the
/// argument-principle count the grid is never mapped. The count certifies the result exactly
/// as in [`find_roots`]; guesses only save work.
pub fn find_roots_near(
    q: &Quasipolynomial,
    region: &Region,
    settings: &RootSettings,
    guesses: &[Complex64],
) -> Result<RootReport, RootError> {
    region.validate()?;
    settings.validate()?;
    // Coefficients are real: mirror when the region is the upper half of a symmetric one.
    let symmetric = region.im_min < 0.0 && (region.im_min + region.im_max).abs() <= 0.0;
    let mirrored = region.im_min == 0.0 || symmetric;
    let upper = Region {
        im_min: if mirrored { 0.0 } else { region.im_min },
        ..*region
    };
    let mut finder = Finder {
        q,
        settings,
        mirrored,
        found: Vec::new(),
        counters: Counters::default(),
    };

    // The grid cannot be coarser than the heuristic without its count term: refuse a region
    // that could not be mapped before spending anything on its contour.
    {
        let (w, h) = (upper.re_max - upper.re_min, upper.im_max - upper.im_min);
        let coarsest = settings
            .grid_step
            .unwrap_or_else(|| grid_step_heuristic(q, w, if mirrored { 2.0 * h } else { h }, 0));
        let nodes = ((w / coarsest).ceil() + 3.0) * ((h / coarsest).ceil() + 3.0);
        if nodes > settings.max_grid_nodes as f64 {
            return Err(RootError::GridTooLarge {
                nodes: nodes.min(usize::MAX as f64) as usize,
                step: coarsest,
                limit: settings.max_grid_nodes,
            });
        }
    }

    // The verification region: enlarged by a hair so roots on the edges are interior, more if
    // the contour passes too close to a root.
    let size = upper.re_max - upper.re_min + upper.im_max - upper.im_min;
    let mut margin = 1e-6 * size;
    let mut verified = None;
    let mut failure = None;
    for _ in 0..6 {
        let rect = Rect {
            re_min: upper.re_min - margin,
            re_max: upper.re_max + margin,
            im_min: if mirrored { 0.0 } else { upper.im_min - margin },
            im_max: upper.im_max + margin,
        };
        match finder.count(&rect, mirrored) {
            Ok(n) => {
                verified = Some((rect, n));
                break;
            }
            Err(e) => {
                failure = Some(e);
                if e.budget {
                    break; // a larger margin will not make the contour cheaper
                }
                margin *= 10.0;
            }
        }
    }
    let neutral_strip = bound::neutral_strip(q);
    let Some((vrect, winding)) = verified else {
        let reason = match failure {
            Some(TooClose { at, budget: true }) => format!(
                "argument principle: the step budget ran out near {at} (a very long contour or a multiple root's rounding noise on it)"
            ),
            Some(TooClose { at, .. }) => {
                format!("argument principle: the contour cannot be kept off a root near {at}")
            }
            None => "argument principle: no contour was tried".to_string(),
        };
        return Ok(RootReport {
            status: Status::NotConverged { reason },
            roots: Vec::new(),
            count: 0,
            region: *region,
            verification_region: *region,
            mirrored,
            grid_step: f64::NAN,
            kind: q.kind(),
            neutral_strip,
            counters: finder.counters,
        });
    };
    finder.counters.winding = winding;
    let (w, h) = (vrect.width(), vrect.height());
    let area_height = if mirrored { 2.0 * h } else { h };
    let step = settings
        .grid_step
        .unwrap_or_else(|| grid_step_heuristic(q, w, area_height, winding));
    let nodes = ((w / step).ceil() + 3.0) * ((h / step).ceil() + 3.0);
    if nodes > settings.max_grid_nodes as f64 {
        return Err(RootError::GridTooLarge {
            nodes: nodes.min(usize::MAX as f64) as usize,
            step,
            limit: settings.max_grid_nodes,
        });
    }

    // Continuation: Newton from the guesses; their roots may complete the count already.
    if winding > 0 && !guesses.is_empty() {
        let scale = w.max(h);
        for &g in guesses {
            let run = newton(q, g, settings.newton, settings.max_newton_iterations, scale);
            finder.counters.newton_iterations += run.iterations;
            if run.end == NewtonEnd::Converged {
                finder.accept(run.s, step);
            }
        }
    }

    // Map, count, and refine the cells whose count is not matched.
    let mut unresolved = Vec::new();
    if winding > 0 && finder.found_in(&vrect, mirrored) != winding {
        let mut queue = vec![Cell {
            rect: vrect,
            mirrored,
            count: winding,
            step,
            depth: 0,
        }];
        let mut first = true;
        while let Some(cell) = queue.pop() {
            if !first {
                finder.counters.refinements += 1;
            }
            first = false;
            finder.map_cell(&cell.rect, cell.step);
            if finder.found_in(&cell.rect, cell.mirrored) == cell.count {
                continue;
            }
            if cell.depth >= settings.max_refinements {
                unresolved.push(cell);
                continue;
            }
            match finder.split(&cell) {
                Some(children) => {
                    // deepest-first in a fixed order: deterministic
                    for child in children.into_iter().rev() {
                        if finder.found_in(&child.rect, child.mirrored) != child.count {
                            queue.push(child);
                        }
                    }
                }
                None => unresolved.push(cell),
            }
        }
    }
    // A cell can be left unmatched only if its roots were found from a neighbour's estimate
    // after it was mapped: recount those against the final list.
    unresolved.retain(|c| finder.found_in(&c.rect, c.mirrored) != c.count);

    let found_total = finder.found_in(&vrect, mirrored);
    let status = if unresolved.is_empty() && found_total == winding {
        Status::Verified
    } else {
        Status::CountMismatch {
            expected: winding,
            found: found_total,
        }
    };
    let mut roots: Vec<Root> = finder
        .found
        .iter()
        .filter(|f| upper.contains(f.s))
        .map(|f| make_root(q, f.s, f.multiplicity, false))
        .collect();
    sort_roots(&mut roots);
    let count = roots.iter().map(|r| r.multiplicity).sum::<usize>()
        + if symmetric {
            roots
                .iter()
                .filter(|r| r.im > 0.0)
                .map(|r| r.multiplicity)
                .sum::<usize>()
        } else {
            0
        };
    if mirrored && (symmetric || settings.conjugates) {
        let images: Vec<Root> = roots
            .iter()
            .filter(|r| r.im > 0.0)
            .map(|r| make_root(q, r.s().conj(), r.multiplicity, !symmetric))
            .collect();
        roots.extend(images);
    }
    Ok(RootReport {
        status,
        roots,
        count,
        region: *region,
        verification_region: Region {
            re_min: vrect.re_min,
            re_max: vrect.re_max,
            im_min: if mirrored {
                -vrect.im_max
            } else {
                vrect.im_min
            },
            im_max: vrect.im_max,
        },
        mirrored,
        grid_step: step,
        kind: q.kind(),
        neutral_strip,
        counters: finder.counters,
    })
}

fn make_root(q: &Quasipolynomial, s: Complex64, multiplicity: usize, conjugate: bool) -> Root {
    let (v, dv) = q.eval_with_derivative(s);
    let scale = q.term_scale(s);
    Root {
        re: s.re,
        im: s.im,
        multiplicity,
        residual: modulus(v),
        relative_residual: modulus(v) / scale,
        condition: (multiplicity == 1).then(|| scale / (modulus(dv) * modulus(s).max(1.0))),
        conjugate,
    }
}

/// Rightmost first, then by imaginary part, descending.
fn sort_roots(roots: &mut [Root]) {
    roots.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
}

/// A region that provably holds every root of a retarded `q` (or a neutral one right of its
/// strip) with `Re s >= sigma`: `[sigma, R] x [0, R]` with `R = R(sigma)` the modulus bound of
/// the module `bound` (each root has `|s| <= R`, hence `Re s <= R`).
pub fn region_above(q: &Quasipolynomial, sigma: f64) -> Result<Region, RootError> {
    finite("sigma", sigma)?;
    let why = || match q.kind() {
        Kind::Advanced => "the quasipolynomial is of advanced type".to_string(),
        _ => format!(
            "a neutral quasipolynomial has infinitely many roots right of any sigma left of its strip {:?}",
            bound::neutral_strip(q).unwrap_or([f64::NAN; 2])
        ),
    };
    let r =
        bound::modulus_bound(q, sigma).ok_or_else(|| RootError::Unbounded { sigma, why: why() })?;
    // a region with positive area even when no root can lie right of sigma
    let r = r.max(sigma.abs()).max(1.0);
    Region::new(sigma, r.max(sigma + 1.0), 0.0, r)
}

/// The rightmost roots with a certificate of completeness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rightmost {
    /// Largest real part of a root (spectral abscissa), when some root was found.
    pub abscissa: Option<f64>,
    /// Every root with `Re s >= sigma` (upper half and real), rightmost first.
    pub roots: Vec<Root>,
    /// The floor: all roots with `Re s >= sigma` are in `roots` when `status` is `Verified`.
    pub sigma: f64,
    /// The last computation (its status certifies the result).
    pub report: RootReport,
}

/// The roots of `q` with `Re s >= sigma`, for a `sigma` lowered from `sigma_start` until `accept`
/// is satisfied by the roots found or `sigma` reaches `sigma_min`. `|sigma|` doubles while
/// below `2 / tau_max`, then grows by `2 / tau_max` per stage.
/// Each stage maps the region of [`region_above`], which holds every root with `Re s >= sigma`,
/// so the result is complete when its report is `Verified`.
pub fn roots_above(
    q: &Quasipolynomial,
    sigma_start: f64,
    sigma_min: f64,
    settings: &RootSettings,
    accept: impl Fn(&[Root]) -> bool,
) -> Result<Rightmost, RootError> {
    finite("sigma_start", sigma_start)?;
    finite("sigma_min", sigma_min)?;
    let settings = RootSettings {
        conjugates: false,
        ..settings.clone()
    };
    let mut sigma = sigma_start;
    loop {
        let region = region_above(q, sigma)?;
        let report = find_roots(q, &region, &settings)?;
        let roots: Vec<Root> = report
            .roots
            .iter()
            .filter(|r| r.re >= sigma)
            .copied()
            .collect();
        let done = accept(&roots) || report.status != Status::Verified;
        if done || sigma <= sigma_min {
            return Ok(Rightmost {
                abscissa: roots.first().map(|r| r.re),
                roots,
                sigma,
                report,
            });
        }
        // R(sigma) grows like e^{tau_max |sigma|}: double |sigma| while that is cheap, then
        // step by 2 / tau_max, so the region grows by at most e^2 in size per stage
        let max_step = 2.0 / q.max_delay().max(f64::MIN_POSITIVE);
        sigma = (sigma - (sigma.abs() + 1.0).min(max_step)).max(sigma_min);
    }
}

/// The spectral abscissa (largest real part of a root) of a retarded `q`, with the rightmost
/// roots: `sigma` is lowered from `-1` until some root is found, down to `sigma_min`.
pub fn rightmost(
    q: &Quasipolynomial,
    sigma_min: f64,
    settings: &RootSettings,
) -> Result<Rightmost, RootError> {
    roots_above(q, -1.0, sigma_min, settings, |roots| !roots.is_empty())
}

/// The decay margin of a design with the pair `+-i wd` on the axis: the largest real part of
/// the other roots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecayMargin {
    /// The largest real part of the roots other than the designed pair (`None` if none was
    /// found above `sigma_min`).
    pub margin: Option<f64>,
    /// The root found at `i wd` (its real part shows how exactly the pair sits on the axis).
    pub designed: Option<Root>,
    /// The other roots with `Re s >= sigma`, rightmost first.
    pub others: Vec<Root>,
    /// The computation behind it (its status certifies completeness).
    pub rightmost: Rightmost,
}

/// The decay margin of `q` around the designed pair `+-i wd`: roots with `Re s >= sigma` for a
/// lowered `sigma` until a root other than `i wd` (farther than `1e-6 max(1, wd)`) is found.
pub fn decay_margin(
    q: &Quasipolynomial,
    wd: f64,
    sigma_min: f64,
    settings: &RootSettings,
) -> Result<DecayMargin, RootError> {
    finite("wd", wd)?;
    let target = Complex64::new(0.0, wd);
    let near = move |r: &Root| (r.s() - target).norm() <= 1e-6 * wd.abs().max(1.0);
    let rightmost = roots_above(q, -1.0, sigma_min, settings, |roots| {
        roots.iter().any(|r| !near(r))
    })?;
    let designed = rightmost.roots.iter().find(|r| near(r)).copied();
    let others: Vec<Root> = rightmost
        .roots
        .iter()
        .filter(|r| !near(r))
        .copied()
        .collect();
    Ok(DecayMargin {
        margin: others.first().map(|r| r.re),
        designed,
        others,
        rightmost,
    })
}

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
pub fn zero_levels(
    q: &Quasipolynomial,
    region: &Region,
    step: f64,
) -> Result<ZeroLevels, RootError> {
    region.validate()?;
    crate::error::positive("step", step)?;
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
