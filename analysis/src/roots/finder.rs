//! The finder: count, map, refine, and re-map only the cells whose count is not matched.

use super::argument::{TooClose, count_roots};
use super::function::Characteristic;
use super::geometry::Rect;
use super::grid::Grid;
use super::newton;
use super::newton::{NewtonEnd, cluster, newton, newton_real};
use super::problem::grid_nodes;
use super::proof::overlapping_pairs;
use super::{
    Counters, Region, Root, RootError, RootReport, RootSettings, Status, grid_step_heuristic,
};
use crate::quasipoly::modulus;
use num_complex::Complex64;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// A root found so far: the upper-half representative when mirrored.
#[derive(Debug, Clone, Copy)]
struct Found {
    s: Complex64,
    multiplicity: usize,
    /// Half-side of the square counted around a cluster (0 for a simple root).
    radius: f64,
    /// A certified enclosure: every root counted lies within it of `s` (for a cluster the
    /// largest distance to a point of its square; 0 for a simple root not yet enclosed, whose
    /// enclosure is computed at the end).
    enclosure: f64,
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

/// An imaginary part as an ordered key (total order; roots are finite).
#[derive(Debug, Clone, Copy, PartialEq)]
struct ImKey(f64);

impl Eq for ImKey {}

impl PartialOrd for ImKey {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for ImKey {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// The state of one computation.
struct Finder<'a, F: ?Sized> {
    q: &'a F,
    /// Indices of `found` by imaginary part, for the duplicate check.
    by_im: BTreeMap<ImKey, Vec<usize>>,
    /// Indices of the clusters in `found`.
    clusters: Vec<usize>,
    settings: &'a RootSettings,
    mirrored: bool,
    /// Every root recorded; an entry inside a later cluster has multiplicity 0.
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

impl<F: Characteristic + ?Sized> Finder<'_, F> {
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
        self.clusters
            .iter()
            .any(|&i| self.found[i].covers(z, self.mirrored))
    }

    /// The index of a recorded root within `1e-9 max(1, |s|)` of `s` (of its conjugate when
    /// mirrored and below the axis).
    fn known(&self, s: Complex64) -> Option<usize> {
        let s = if self.mirrored && s.im < 0.0 {
            s.conj()
        } else {
            s
        };
        let tol = 1e-9 * modulus(s).max(1.0);
        self.by_im
            .range(ImKey(s.im - tol)..=ImKey(s.im + tol))
            .flat_map(|(_, v)| v.iter().copied())
            .find(|&i| self.found[i].multiplicity > 0 && modulus(self.found[i].s - s) <= tol)
    }

    /// Adds a root unless it is already known; a cluster replaces the roots inside it.
    fn add(&mut self, mut s: Complex64, multiplicity: usize, radius: f64, mut enclosure: f64) {
        if self.mirrored && s.im < 0.0 {
            s = s.conj();
        }
        // A simple root whose enclosure meets the real axis (Newton's imaginary part in
        // rounding noise): the disc about the real point `Re s` holding exactly one root and
        // reaching `s` holds `s` and its mirror image, so they are one real root. Counted as
        // non-real it would be counted twice and its real neighbour missed with a matching
        // count; where the real disc cannot be proved, the final enclosure check refuses it.
        if self.mirrored && radius == 0.0 && s.im > 0.0 && s.im <= enclosure {
            let real = Complex64::new(s.re, 0.0);
            if let Some(rho) = self.q.enclosure(real).filter(|&rho| rho >= s.im) {
                s = real;
                enclosure = rho;
            }
        }
        if self.in_cluster(s) {
            return;
        }
        // a root already known
        if let Some(i) = self.known(s) {
            let f = &mut self.found[i];
            f.multiplicity = f.multiplicity.max(multiplicity);
            return;
        }
        let new = Found {
            s,
            multiplicity,
            radius,
            enclosure,
        };
        let index = self.found.len();
        if radius > 0.0 {
            // the roots inside the cluster's square are its own: they no longer count
            let mirrored = self.mirrored;
            for f in self.found.iter_mut().filter(|f| new.covers(f.s, mirrored)) {
                f.multiplicity = 0;
            }
            self.clusters.push(index);
        }
        self.found.push(new);
        self.by_im.entry(ImKey(s.im)).or_default().push(index);
    }

    /// Maps a cell, refines its estimates, and records the roots. The estimates whose Newton
    /// run did not converge are re-mapped locally only while the cell still lacks roots
    /// (`count`, with `mirrored` as the cell's): around a structure's crowded modes most of
    /// them lie near roots that other estimates have already found.
    fn map_cell(&mut self, rect: &Rect, step: f64, mirrored: bool, count: usize) {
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
        let mut deferred = Vec::new();
        for (e, run) in estimates.into_iter().zip(runs) {
            if crate::interrupt::requested() {
                return;
            }
            if run.end == NewtonEnd::Converged {
                self.refine_from(e, run, step, 0);
            } else {
                deferred.push((e, run));
            }
        }
        for (e, run) in deferred {
            if self.found_in(rect, mirrored) >= count || crate::interrupt::requested() {
                break;
            }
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
                self.add(c.centre, c.multiplicity, c.radius, c.enclosure);
            } else {
                // one root: the square that counted it is its enclosure
                self.add(c.centre, 1, 0.0, c.enclosure);
            }
        }
    }

    /// Records a converged Newton result after checking it: residual at rounding level,
    /// real-axis polishing, then a certified enclosure of a simple root
    /// ([`Characteristic::enclosure`]); where none can be proved the root may be multiple and
    /// is counted as a cluster. A root already recorded costs nothing more: estimates that
    /// converge to it are dropped before any check.
    fn accept(&mut self, s: Complex64, step: f64) {
        if self.in_cluster(s) || self.known(s).is_some() {
            return;
        }
        let residual = self.q.root_measures(s).relative_residual;
        if residual.is_nan() || residual > 1e-8 {
            return; // Newton's step was small but this is no root
        }
        let size = modulus(s).max(1.0);
        let mut s = s;
        if self.mirrored && s.im.abs() <= 1e-8 * size {
            if let Some((x, k)) = newton_real(self.q, s.re, self.settings.newton, 1e-6 * size) {
                self.counters.newton_iterations += k;
                s = Complex64::new(x, 0.0);
                if self.known(s).is_some() {
                    return;
                }
            }
        }
        // The enclosure proves the root simple, whatever its condition number (which grows
        // with the dimension and the units of a matrix system's state); where it cannot, the
        // roots around s are counted.
        match self.q.enclosure(s) {
            Some(rho) => self.add(s, 1, 0.0, rho),
            None => self.try_cluster(s, step),
        }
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
pub fn find_roots<F: Characteristic + ?Sized>(
    q: &F,
    region: &Region,
    settings: &RootSettings,
) -> Result<RootReport, RootError> {
    find_roots_near(q, region, settings, &[])
}

/// [`find_roots`] with guesses, e.g. the roots of a neighbouring point of a parameter map:
/// Newton's method is run from each guess first, and if the roots found add up to the
/// argument-principle count the grid is never mapped. The count certifies the result exactly
/// as in [`find_roots`]; guesses only save work.
///
/// The steps, each its own function below: refuse a region too large to map; certify the
/// count on a contour just outside the region; continue from the guesses and the function's
/// candidates; map, count and refine the cells still short of roots; enclose the roots kept
/// and decide the status.
pub fn find_roots_near<F: Characteristic + ?Sized>(
    q: &F,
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
        by_im: BTreeMap::new(),
        clusters: Vec::new(),
        counters: Counters::default(),
    };
    check_coarsest_grid(q, &upper, mirrored, settings)?;
    let verified = finder.verification_contour(&upper);
    interrupted()?;
    let (vrect, winding) = match verified {
        Ok(v) => v,
        Err(failure) => return Ok(finder.uncounted(region, failure)),
    };
    finder.counters.winding = winding;
    let (w, h) = (vrect.width(), vrect.height());
    let area_height = if mirrored { 2.0 * h } else { h };
    let step = settings
        .grid_step
        .unwrap_or_else(|| grid_step_heuristic(q, w, area_height, winding));
    if winding > 0 {
        finder.continue_from(
            &continuation_starts(q, guesses, &vrect, mirrored),
            w.max(h),
            step,
        );
    }
    let unresolved = finder.map_and_refine(&vrect, winding, step)?;
    interrupted()?;
    let found_total = finder.found_in(&vrect, mirrored);
    let (kept, radii) = finder.enclosed(&upper, &vrect);
    interrupted()?;
    let unenclosed = radii.iter().filter(|r| r.is_none()).count();
    let status = if !(unresolved.is_empty() && found_total == winding) {
        Status::CountMismatch {
            expected: winding,
            found: found_total,
        }
    } else if unenclosed > 0 {
        Status::Unenclosed { roots: unenclosed }
    } else if let Some(reason) = q.proof_gap() {
        Status::NotConverged { reason }
    } else {
        Status::Verified
    };
    let mut roots: Vec<Root> = kept
        .iter()
        .zip(&radii)
        .map(|(f, radius)| make_root(q, f.s, f.multiplicity, *radius, false))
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
            .map(|r| make_root(q, r.s().conj(), r.multiplicity, r.radius, !symmetric))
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
        neutral_strip: q.neutral_strip(),
        exact_chains: q.exact_chains(),
        counters: finder.counters,
    })
}

/// `Err(Interrupted)` once [`crate::interrupt::request`] has been called.
fn interrupted() -> Result<(), RootError> {
    if crate::interrupt::requested() {
        Err(RootError::Interrupted)
    } else {
        Ok(())
    }
}

/// The grid cannot be coarser than the heuristic without its count term: refuse a region
/// that could not be mapped before spending anything on its contour.
fn check_coarsest_grid<F: Characteristic + ?Sized>(
    q: &F,
    upper: &Region,
    mirrored: bool,
    settings: &RootSettings,
) -> Result<(), RootError> {
    let (w, h) = (upper.re_max - upper.re_min, upper.im_max - upper.im_min);
    let coarsest = settings
        .grid_step
        .unwrap_or_else(|| grid_step_heuristic(q, w, if mirrored { 2.0 * h } else { h }, 0));
    let nodes = ((w / coarsest).ceil() + 3.0) * ((h / coarsest).ceil() + 3.0);
    if nodes > settings.max_grid_nodes as f64 {
        return Err(RootError::GridTooLarge {
            nodes,
            step: coarsest,
            limit: settings.max_grid_nodes,
        });
    }
    Ok(())
}

/// The Newton starts of the continuation: the guesses, then the function's own candidates
/// (each, or its conjugate, inside the verification rectangle; candidates come with
/// `Im >= 0` and real coefficients make the conjugate one too), then those it offers for the
/// rectangle (upper half only when mirrored).
fn continuation_starts<F: Characteristic + ?Sized>(
    q: &F,
    guesses: &[Complex64],
    vrect: &Rect,
    mirrored: bool,
) -> Vec<Complex64> {
    let inside = |z: Complex64| {
        z.re >= vrect.re_min && z.re <= vrect.re_max && z.im >= vrect.im_min && z.im <= vrect.im_max
    };
    guesses
        .iter()
        .copied()
        .chain(
            q.candidates()
                .iter()
                .filter_map(|&z| [z, z.conj()].into_iter().find(|&c| inside(c))),
        )
        .chain(
            q.candidates_in([vrect.re_min, vrect.re_max], [vrect.im_min, vrect.im_max])
                .into_iter()
                .filter(|z| !mirrored || z.im >= 0.0),
        )
        .collect()
}

impl<F: Characteristic + ?Sized> Finder<'_, F> {
    /// The certified count on the verification rectangle: the region enlarged by a hair so
    /// that roots on its edges are interior, ten times more (up to six times) while the contour
    /// passes too close to a root; the last failure when none could be certified.
    fn verification_contour(&mut self, upper: &Region) -> Result<(Rect, usize), Option<TooClose>> {
        let size = upper.re_max - upper.re_min + upper.im_max - upper.im_min;
        let mut margin = 1e-6 * size;
        let mut failure = None;
        for _ in 0..6 {
            let rect = Rect {
                re_min: upper.re_min - margin,
                re_max: upper.re_max + margin,
                im_min: if self.mirrored {
                    0.0
                } else {
                    upper.im_min - margin
                },
                im_max: upper.im_max + margin,
            };
            match self.count(&rect, self.mirrored) {
                Ok(n) => return Ok((rect, n)),
                Err(e) => {
                    failure = Some(e);
                    if e.budget {
                        break; // a larger margin will not make the contour cheaper
                    }
                    margin *= 10.0;
                }
            }
        }
        Err(failure)
    }

    /// The report of a region whose count could not be certified: no roots, not converged,
    /// with the reason.
    fn uncounted(self, region: &Region, failure: Option<TooClose>) -> RootReport {
        let reason = match failure {
            Some(TooClose { at, budget: true }) => format!(
                "argument principle: the step budget ran out near {at} (a very long contour or a multiple root's rounding noise on it)"
            ),
            Some(TooClose { at, .. }) => {
                format!(
                    "argument principle: the certified steps collapsed near {at} (a root on or beside the contour, or the function's own rounding there, e.g. far left where the delayed terms dwarf the rest); move or shrink the region"
                )
            }
            None => "argument principle: no contour was tried".to_string(),
        };
        RootReport {
            status: Status::NotConverged { reason },
            roots: Vec::new(),
            count: 0,
            region: *region,
            verification_region: *region,
            mirrored: self.mirrored,
            grid_step: f64::NAN,
            kind: self.q.kind(),
            neutral_strip: self.q.neutral_strip(),
            exact_chains: self.q.exact_chains(),
            counters: self.counters,
        }
    }

    /// Continuation: Newton from `starts` (parallel when 16 or more); their roots may complete
    /// the count already. The runs are pure and taken in order, so the outcome does not depend
    /// on the thread count.
    fn continue_from(&mut self, starts: &[Complex64], scale: f64, step: f64) {
        if starts.is_empty() {
            return;
        }
        let (q, settings) = (self.q, self.settings);
        let run =
            |&g: &Complex64| newton(q, g, settings.newton, settings.max_newton_iterations, scale);
        let runs: Vec<_> = if settings.parallel && starts.len() >= 16 {
            starts.par_iter().map(run).collect()
        } else {
            starts.iter().map(run).collect()
        };
        for run in runs {
            self.counters.newton_iterations += run.iterations;
            if run.end == NewtonEnd::Converged {
                self.accept(run.s, step);
            }
        }
    }

    /// Maps, counts and refines the cells of `vrect` whose count is not matched by the roots
    /// found, deepest first in a fixed order (deterministic); the cells left unmatched at the
    /// refinement limit, or that cannot be split.
    fn map_and_refine(
        &mut self,
        vrect: &Rect,
        winding: usize,
        step: f64,
    ) -> Result<Vec<Cell>, RootError> {
        let mut unresolved = Vec::new();
        if winding == 0 || self.found_in(vrect, self.mirrored) == winding {
            return Ok(unresolved);
        }
        // the grid's size is checked only where it is needed: the candidates may have found
        // every root without one
        let nodes = grid_nodes(vrect.width(), vrect.height(), step);
        if nodes > self.settings.max_grid_nodes as f64 {
            return Err(RootError::GridTooLarge {
                nodes,
                step,
                limit: self.settings.max_grid_nodes,
            });
        }
        let mut queue = vec![Cell {
            rect: *vrect,
            mirrored: self.mirrored,
            count: winding,
            step,
            depth: 0,
        }];
        let mut first = true;
        while let Some(cell) = queue.pop() {
            interrupted()?;
            if !first {
                self.counters.refinements += 1;
            }
            first = false;
            self.map_cell(&cell.rect, cell.step, cell.mirrored, cell.count);
            if self.found_in(&cell.rect, cell.mirrored) == cell.count {
                continue;
            }
            if cell.depth >= self.settings.max_refinements {
                unresolved.push(cell);
                continue;
            }
            match self.split(&cell) {
                Some(children) => {
                    for child in children.into_iter().rev() {
                        if self.found_in(&child.rect, child.mirrored) != child.count {
                            queue.push(child);
                        }
                    }
                }
                None => unresolved.push(cell),
            }
        }
        // A cell can be left unmatched only if its roots were found from a neighbour's
        // estimate after it was mapped: recount those against the final list.
        unresolved.retain(|c| self.found_in(&c.rect, c.mirrored) != c.count);
        Ok(unresolved)
    }

    /// The roots kept and their enclosure radii (`None`: not enclosed). Kept: the roots found
    /// in the verification rectangle whose centre lies in the region or whose enclosure
    /// reaches it (a root on the region's edge, an exact multiple root there whose computed
    /// centre is off by the square root of the rounding, belongs to the region; one whose
    /// enclosure stays outside provably does not). Enclosures are computed in parallel when
    /// many; a non-real root whose disc meets the real axis, and discs that overlap, lose theirs.
    fn enclosed(&self, upper: &Region, vrect: &Rect) -> (Vec<Found>, Vec<Option<f64>>) {
        let (q, settings) = (self.q, self.settings);
        let vregion = Region {
            re_min: vrect.re_min,
            re_max: vrect.re_max,
            im_min: vrect.im_min,
            im_max: vrect.im_max,
        };
        let candidates: Vec<Found> = self
            .found
            .iter()
            .filter(|f| f.multiplicity > 0 && vregion.contains(f.s))
            .copied()
            .collect();
        let enclose = |f: &Found| {
            if f.multiplicity > 1 || f.enclosure > 0.0 {
                Some(f.enclosure)
            } else {
                q.enclosure(f.s)
            }
        };
        let candidate_radii: Vec<Option<f64>> = if settings.parallel && candidates.len() >= 16 {
            candidates.par_iter().map(enclose).collect()
        } else {
            candidates.iter().map(enclose).collect()
        };
        let (kept, mut radii): (Vec<Found>, Vec<Option<f64>>) = candidates
            .into_iter()
            .zip(candidate_radii)
            .filter(|(f, radius)| {
                upper.contains(f.s) || upper.distance(f.s) <= radius.unwrap_or(0.0)
            })
            .unzip();
        if self.mirrored {
            // A non-real root whose enclosure meets the real axis may be one real root counted
            // twice with its mirror image: it is two roots only if the square on the axis that
            // holds both discs counts two; otherwise no enclosure, not verified.
            for (f, radius) in kept.iter().zip(radii.iter_mut()) {
                let Some(r) = *radius else { continue };
                if f.s.im > 0.0 && f.s.im <= r {
                    let h = 1.01 * (r + f.s.im);
                    let square = Rect {
                        re_min: f.s.re - h,
                        re_max: f.s.re + h,
                        im_min: -h,
                        im_max: h,
                    };
                    let pair = count_roots(q, &square, false, false).is_ok_and(|c| c.roots == 2);
                    if !pair {
                        *radius = None;
                    }
                }
            }
        }
        // enclosures that overlap are not proved to hold distinct roots: neither is enclosed
        let enclosed: Vec<usize> = (0..kept.len()).filter(|&i| radii[i].is_some()).collect();
        let discs: Vec<(Complex64, f64)> = enclosed
            .iter()
            .map(|&i| (kept[i].s, radii[i].unwrap_or(0.0)))
            .collect();
        for (a, b) in overlapping_pairs(&discs) {
            radii[enclosed[a]] = None;
            radii[enclosed[b]] = None;
        }
        (kept, radii)
    }
}

fn make_root<F: Characteristic + ?Sized>(
    q: &F,
    s: Complex64,
    multiplicity: usize,
    radius: Option<f64>,
    conjugate: bool,
) -> Root {
    let m = q.root_measures(s);
    Root {
        re: s.re,
        im: s.im,
        multiplicity,
        residual: m.residual,
        relative_residual: m.relative_residual,
        condition: (multiplicity == 1).then_some(m.condition),
        radius,
        conjugate,
    }
}

/// Rightmost first, then by imaginary part, descending.
fn sort_roots(roots: &mut [Root]) {
    roots.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
}
