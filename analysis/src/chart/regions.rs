//! The regions the curves cut the box into, each with a certified count, and the check that
//! counts and crossing directions agree (`docs/theory.md` section 15.5).
//!
//! The box is rasterised (`n x n` cells); every cell a curve passes through is marked, and the
//! unmarked cells fall into connected pieces (4-neighbours): the regions. Each region is
//! represented by its cell farthest from every curve and the box's edge, where the right-half-plane count is
//! certified by the argument principle. Across every curve segment the count must change by
//! the roots crossing (2 for a pair, 1 at `s = 0`) in the direction `grad Re s` points, and not
//! at all where a root only touches the axis.

use super::family::Family;
use super::line::instance;
use super::trace::{CurveKind, Frame};
use super::{ChartError, Curve};
use crate::roots::{RootSettings, Status, rhp_count};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// One region: a connected piece of the box between curves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChartRegion {
    /// Its number, in raster order.
    pub region: usize,
    /// The interior point the count is taken at (the cell farthest from every curve and the edge).
    pub x: f64,
    /// The interior point's `y`.
    pub y: f64,
    /// Raster cells in the region (its size).
    pub cells: usize,
    /// Roots in the open right half-plane at the interior point (conjugates counted).
    pub rhp_count: usize,
    /// The count's status: only `verified` is a proof.
    pub status: Status,
}

/// A curve across which the counts do not change as its crossing direction says.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Disagreement {
    /// The curve.
    pub curve: usize,
    /// The region on the side `grad Re s` points away from, and the one it points into.
    pub regions: [usize; 2],
    /// The change of count the crossing predicts (into minus away).
    pub predicted: i64,
    /// The change the certified counts show.
    pub counted: i64,
}

/// A point inside a region whose certified count differs from the region's: a curve the
/// search missed (a closed one between its lines) runs between the two points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnevenRegion {
    /// The region.
    pub region: usize,
    /// The point.
    pub x: f64,
    /// The point's `y`.
    pub y: f64,
    /// Its count, which differs from the region's.
    pub rhp_count: usize,
}

/// Sample points per axis besides each region's own: the cell at the centre of every block of
/// an `8 x 8` partition of the raster, where it lies in a region at least two cells from a
/// curve.
const SAMPLES: usize = 8;

const NONE: i32 = -1;
const SEVERAL: i32 = -2;

/// The raster: per cell, the curve through it (`NONE`, an index, or `SEVERAL`).
struct Raster {
    n: usize,
    curve: Vec<i32>,
}

impl Raster {
    fn cell(&self, x: f64, y: f64) -> Option<usize> {
        let n = self.n as f64;
        if !(0.0..=1.0).contains(&x) || !(0.0..=1.0).contains(&y) {
            return None;
        }
        let i = ((x * n) as usize).min(self.n - 1);
        let j = ((y * n) as usize).min(self.n - 1);
        Some(j * self.n + i)
    }

    /// The cell and its (up to 8) neighbours.
    fn around(&self, cell: usize) -> impl Iterator<Item = usize> + '_ {
        let n = self.n as i64;
        let (i, j) = ((cell % self.n) as i64, (cell / self.n) as i64);
        (-1..=1)
            .flat_map(move |dj| (-1..=1).map(move |di| (i + di, j + dj)))
            .filter(move |&(a, b)| a >= 0 && b >= 0 && a < n && b < n)
            .map(move |(a, b)| (b * n + a) as usize)
    }

    fn mark(curves: &[Curve], frame: &Frame, n: usize) -> Self {
        let mut r = Raster {
            n,
            curve: vec![NONE; n * n],
        };
        for (id, c) in curves.iter().enumerate() {
            let u: Vec<[f64; 3]> = c
                .points
                .iter()
                .map(|p| frame.unit([p.w, p.x, p.y]))
                .collect();
            for s in u.windows(2) {
                let len = (s[1][1] - s[0][1]).hypot(s[1][2] - s[0][2]);
                let steps = (len * n as f64 * 4.0).ceil().max(1.0) as usize;
                for k in 0..=steps {
                    let f = k as f64 / steps as f64;
                    let x = s[0][1] + f * (s[1][1] - s[0][1]);
                    let y = s[0][2] + f * (s[1][2] - s[0][2]);
                    if let Some(cell) = r.cell(x, y) {
                        let v = &mut r.curve[cell];
                        *v = match *v {
                            NONE => id as i32,
                            old if old == id as i32 => old,
                            _ => SEVERAL,
                        };
                    }
                }
            }
        }
        r
    }
}

/// What [`regions`] finds.
pub(crate) struct Regions {
    /// The regions with their counts.
    pub regions: Vec<ChartRegion>,
    /// The raster's cells: the region of each, `None` on a curve or in a piece too small to
    /// count.
    pub cells: Vec<Option<usize>>,
    /// Curves across which the counts do not change as predicted.
    pub disagreements: Vec<Disagreement>,
    /// Sample points whose count differs from their region's.
    pub uneven: Vec<UnevenRegion>,
    /// Whether every count, the regions' and the samples', is verified.
    pub verified: bool,
}

/// The regions of the box and the disagreements between their counts and the curves.
pub(crate) fn regions<F: Family>(
    family: &F,
    frame: &Frame,
    curves: &[Curve],
    n: usize,
    roots: &RootSettings,
) -> Result<Regions, ChartError> {
    let raster = Raster::mark(curves, frame, n);
    // connected pieces of unmarked cells
    let mut piece = vec![usize::MAX; n * n];
    let mut sizes = Vec::new();
    for start in 0..n * n {
        if raster.curve[start] != NONE || piece[start] != usize::MAX {
            continue;
        }
        let id = sizes.len();
        let mut size = 0;
        let mut queue = VecDeque::from([start]);
        piece[start] = id;
        while let Some(c) = queue.pop_front() {
            size += 1;
            let (i, j) = (c % n, c / n);
            let mut next = Vec::with_capacity(4);
            if i > 0 {
                next.push(c - 1);
            }
            if i + 1 < n {
                next.push(c + 1);
            }
            if j > 0 {
                next.push(c - n);
            }
            if j + 1 < n {
                next.push(c + n);
            }
            for d in next {
                if raster.curve[d] == NONE && piece[d] == usize::MAX {
                    piece[d] = id;
                    queue.push_back(d);
                }
            }
        }
        sizes.push(size);
    }
    // distance (in cells, 8-neighbour) to the nearest marked cell
    let mut distance = vec![usize::MAX; n * n];
    let mut queue: VecDeque<usize> = (0..n * n).filter(|&c| raster.curve[c] != NONE).collect();
    for &c in &queue {
        distance[c] = 0;
    }
    // the box's edge counts as a boundary too: a region's point is away from both
    let edge = |c: usize| {
        let (i, j) = (c % n, c / n);
        i.min(j).min(n - 1 - i).min(n - 1 - j) + 1
    };
    if queue.is_empty() {
        for (c, d) in distance.iter_mut().enumerate() {
            *d = edge(c);
        }
    }
    while let Some(c) = queue.pop_front() {
        let (i, j) = ((c % n) as i64, (c / n) as i64);
        for (di, dj) in [
            (-1, -1),
            (-1, 0),
            (-1, 1),
            (0, -1),
            (0, 1),
            (1, -1),
            (1, 0),
            (1, 1),
        ] {
            let (a, b) = (i + di, j + dj);
            if a >= 0 && b >= 0 && (a as usize) < n && (b as usize) < n {
                let d = b as usize * n + a as usize;
                if distance[d] == usize::MAX {
                    distance[d] = distance[c] + 1;
                    queue.push_back(d);
                }
            }
        }
    }
    for (c, d) in distance.iter_mut().enumerate() {
        *d = (*d).min(edge(c));
    }
    // each piece of at least 3 cells: its deepest cell (the first in raster order on ties)
    let mut deepest: Vec<Option<usize>> = vec![None; sizes.len()];
    for c in 0..n * n {
        let p = piece[c];
        if p != usize::MAX && deepest[p].is_none_or(|d| distance[c] > distance[d]) {
            deepest[p] = Some(c);
        }
    }
    let kept: Vec<(usize, usize)> = (0..sizes.len())
        .filter(|&p| sizes[p] >= 3)
        .filter_map(|p| deepest[p].map(|c| (p, c)))
        .collect();
    let centre = |c: usize| -> (f64, f64) {
        let (i, j) = (c % n, c / n);
        let x = frame.x[0] + (i as f64 + 0.5) / n as f64 * (frame.x[1] - frame.x[0]);
        let y = frame.y[0] + (j as f64 + 0.5) / n as f64 * (frame.y[1] - frame.y[0]);
        (x, y)
    };
    let counted: Vec<ChartRegion> = kept
        .par_iter()
        .enumerate()
        .map(|(region, &(p, c))| {
            let (x, y) = centre(c);
            let (rhp_count, status) = rhp_count(&instance(family, &[x, y])?, roots)?;
            Ok(ChartRegion {
                region,
                x,
                y,
                cells: sizes[p],
                rhp_count,
                status,
            })
        })
        .collect::<Result<_, ChartError>>()?;
    let mut index = vec![None; sizes.len()];
    for (k, &(p, _)) in kept.iter().enumerate() {
        index[p] = Some(k);
    }
    let region_of = |cell: usize| -> Option<usize> {
        let p = piece[cell];
        if p == usize::MAX { None } else { index[p] }
    };
    // the check across every segment: away from other curves only
    let mut disagreements: Vec<Disagreement> = Vec::new();
    for (id, c) in curves.iter().enumerate() {
        let roots_crossing = match c.kind {
            CurveKind::Pair => 2,
            CurveKind::Real => 1,
        };
        for s in c.points.windows(2) {
            let (a, b) = (
                frame.unit([s[0].w, s[0].x, s[0].y]),
                frame.unit([s[1].w, s[1].x, s[1].y]),
            );
            let (dx, dy) = (b[1] - a[1], b[2] - a[2]);
            let len = dx.hypot(dy);
            if len == 0.0 {
                continue;
            }
            let normal = (-dy / len, dx / len);
            // grad Re s in the unit square across the segment, at both ends: a segment where it
            // changes sign (the crossing's direction turns, where curves meet) is not checked
            let across = |p: &super::CurvePoint| -> Option<f64> {
                let gx = p.dre_dx * (frame.x[1] - frame.x[0]);
                let gy = p.dre_dy * (frame.y[1] - frame.y[0]);
                let a = gx * normal.0 + gy * normal.1;
                (a.is_finite() && a.abs() > 1e-6 * gx.hypot(gy)).then_some(a)
            };
            let along = match (across(&s[0]), across(&s[1])) {
                (Some(a), Some(b)) if (a > 0.0) == (b > 0.0) => a,
                _ => continue,
            };
            let mid = (0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2]));
            let side = |sign: f64| -> Option<usize> {
                for cells in [2.5, 4.0, 6.0] {
                    let d = sign * cells / n as f64;
                    let (x, y) = (mid.0 + d * normal.0, mid.1 + d * normal.1);
                    // the path from the curve may pass no other curve: no cell of it or
                    // beside it marked by one (two sampled lines crossing at a slant can share
                    // no cell, only touch corners)
                    let clear = (0..=8).all(|k| {
                        let f = k as f64 / 8.0;
                        raster
                            .cell(mid.0 + f * d * normal.0, mid.1 + f * d * normal.1)
                            .is_none_or(|cell| {
                                raster.around(cell).all(|c| {
                                    let v = raster.curve[c];
                                    v == NONE || v == id as i32
                                })
                            })
                    });
                    if !clear {
                        return None;
                    }
                    if let Some(cell) = raster.cell(x, y) {
                        if raster.curve[cell] == NONE {
                            return region_of(cell);
                        }
                    } else {
                        return None;
                    }
                }
                None
            };
            let (Some(plus), Some(minus)) = (side(1.0), side(-1.0)) else {
                continue;
            };
            if plus == minus {
                continue;
            }
            // into: the side grad Re s points to
            let (away, into) = if along > 0.0 {
                (minus, plus)
            } else {
                (plus, minus)
            };
            let predicted = roots_crossing;
            let count = |r: usize| counted[r].rhp_count as i64;
            let change = count(into) - count(away);
            let seen = disagreements
                .iter()
                .any(|d| d.curve == id && d.regions == [away, into]);
            if change != predicted && !seen {
                disagreements.push(Disagreement {
                    curve: id,
                    regions: [away, into],
                    predicted,
                    counted: change,
                });
            }
        }
    }
    // more points of each region: a count that differs from the region's reveals a curve
    // missed inside it
    let samples: Vec<(usize, usize)> = (0..SAMPLES * SAMPLES)
        .filter_map(|k| {
            let (bi, bj) = (k % SAMPLES, k / SAMPLES);
            let i = ((2 * bi + 1) * n / (2 * SAMPLES)).min(n - 1);
            let j = ((2 * bj + 1) * n / (2 * SAMPLES)).min(n - 1);
            let c = j * n + i;
            let r = region_of(c)?;
            (distance[c] >= 2 && kept[r].1 != c).then_some((r, c))
        })
        .collect();
    let sampled: Vec<(usize, usize, (usize, Status))> = samples
        .par_iter()
        .map(|&(r, c)| {
            let (x, y) = centre(c);
            Ok((r, c, rhp_count(&instance(family, &[x, y])?, roots)?))
        })
        .collect::<Result<_, ChartError>>()?;
    let verified = counted.iter().all(|r| r.status == Status::Verified)
        && sampled.iter().all(|s| s.2.1 == Status::Verified);
    let uneven = sampled
        .iter()
        .filter(|&&(r, _, (count, _))| count != counted[r].rhp_count)
        .map(|&(region, c, (rhp_count, _))| {
            let (x, y) = centre(c);
            UnevenRegion {
                region,
                x,
                y,
                rhp_count,
            }
        })
        .collect();
    let cells = (0..n * n).map(region_of).collect();
    Ok(Regions {
        regions: counted,
        cells,
        disagreements,
        uneven,
        verified,
    })
}
