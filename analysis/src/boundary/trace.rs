//! Tracing dGamma and the further D-subdivision curves as polygons, and membership in Gamma.

use super::{BoundaryError, BoundaryPoint, DrFamily, sinc};
use crate::check::{ParameterError, Range, at_most, positive, within};
use crate::quasipoly::modulus;
use num_complex::Complex64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Settings of [`DrFamily::trace`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TraceSettings {
    /// Largest turning angle between consecutive chords, rad (default: 0.02).
    pub max_turn: f64,
    /// Longest chord, as a fraction of the curve's extent (default: 0.005).
    pub max_chord: f64,
    /// Uniform samples in w before refinement, per branch (default: 64).
    pub initial_samples: usize,
    /// Vertices allowed per branch (default: 200000).
    pub max_vertices: usize,
    /// Further D-subdivision branches beyond w_hat, each over an interval of `2 pi / h`
    /// (default: 0).
    pub branches: usize,
}

/// The most further branches traced (each up to the vertex cap): a full chart of a stiff
/// family needs tens; 1000 branches at the default cap are 2e8 vertices, about 6 GB.
pub const MAX_BRANCHES: usize = 1000;

/// The most vertices per branch.
pub const MAX_VERTICES: usize = 10_000_000;

impl TraceSettings {
    /// Checks the refinement criteria (`max_turn` in (0, pi], `max_chord` in (0, 1]) and the
    /// sizes (`initial_samples` in [2, `MAX_VERTICES`], `max_vertices <=` [`MAX_VERTICES`],
    /// `branches <=` [`MAX_BRANCHES`]) before anything is allocated.
    pub fn validate(&self) -> Result<(), ParameterError> {
        positive("max_turn", self.max_turn)?;
        within("max_turn", self.max_turn, Range { lo: 0.0, hi: PI })?;
        positive("max_chord", self.max_chord)?;
        within("max_chord", self.max_chord, Range { lo: 0.0, hi: 1.0 })?;
        within(
            "initial_samples",
            self.initial_samples as f64,
            Range {
                lo: 2.0,
                hi: MAX_VERTICES as f64,
            },
        )?;
        at_most(
            "max_vertices",
            self.max_vertices,
            MAX_VERTICES,
            "vertices per branch",
        )?;
        at_most(
            "branches",
            self.branches,
            MAX_BRANCHES,
            "each branch is traced to the vertex cap",
        )?;
        Ok(())
    }
}

impl Default for TraceSettings {
    fn default() -> Self {
        Self {
            max_turn: 0.02,
            max_chord: 0.005,
            initial_samples: 64,
            max_vertices: 200_000,
            branches: 0,
        }
    }
}

/// A vertex of a traced curve: the point `(b1(w), b2(w))` at which `q` has the pair `+-i w`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Vertex {
    /// Frequency, rad/s.
    pub w: f64,
    /// `b1(w)`, 1/s^2.
    pub b1: f64,
    /// `b2(w)`, 1/s.
    pub b2: f64,
    /// On which side of the curve (oriented by increasing `w`) the pair `+-i w` is in the right
    /// half-plane: `1` left, `-1` right, `0` where the crossing is not transversal (`w = 0`).
    pub rhp_side: i8,
}

/// How the adaptive sampling of a branch ended.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TraceStatus {
    /// Every interval met the turning-angle and chord criteria (or reached the width floor).
    #[default]
    Resolved,
    /// `max_vertices` stopped the refinement: some intervals are coarser than asked.
    VertexCap,
}

impl std::fmt::Display for TraceStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TraceStatus::Resolved => "resolved",
            TraceStatus::VertexCap => "vertex_cap",
        })
    }
}

/// A D-subdivision curve: crossing it moves `crossing_roots` roots across the imaginary axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// 0 for dGamma's curve part, `k >= 1` for the branch over
    /// `[w_hat + (k-1) 2 pi / h, w_hat + k 2 pi / h]`.
    pub index: usize,
    /// The frequency interval.
    pub w_range: [f64; 2],
    /// Number of roots that cross the imaginary axis there (2: the pair `+-i w`).
    pub crossing_roots: usize,
    /// The vertices, by increasing `w`.
    pub vertices: Vec<Vertex>,
    /// Whether the sampling met its criteria or hit the vertex cap.
    #[serde(default)]
    pub status: TraceStatus,
}

/// dGamma as an ordered polygon, with the further D-subdivision curves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Boundary {
    /// The family traced.
    pub family: DrFamily,
    /// The end frequency (7).
    pub w_hat: f64,
    /// The curve part of dGamma, `w` from 0 to `w_hat`: it runs from `(-a^2, b2(0))` to
    /// `(-a^2, b2(w_hat))`; the closing segment on `b1 = -a^2` joins its ends. Together they
    /// are the polygon of Gamma.
    pub curve: Branch,
    /// The line `b1 = -a^2`, where a real root crosses at `s = 0` (one root).
    pub line_b1: f64,
    /// On which side of the line `b1 = -a^2` the root at `s = 0` is in the right half-plane,
    /// at the closing segment's midpoint: `1` for `b1 < -a^2`, `-1` for `b1 > -a^2`.
    pub line_rhp_side: i8,
    /// Further D-subdivision branches (as many as [`TraceSettings::branches`]).
    pub branches: Vec<Branch>,
}

impl Boundary {
    /// Whether `p` is inside Gamma's polygon (even-odd rule on the curve and its closing
    /// segment). Points within the chord deviation of the boundary may be misjudged; the
    /// root count of [`DrFamily::rhp_count`] decides those.
    pub fn contains(&self, p: BoundaryPoint) -> bool {
        let v = &self.curve.vertices;
        let mut inside = false;
        let mut j = v.len() - 1;
        for i in 0..v.len() {
            let (xi, yi, xj, yj) = (v[i].b1, v[i].b2, v[j].b1, v[j].b2);
            if (yi > p.b2) != (yj > p.b2) && p.b1 < (xj - xi) * (p.b2 - yi) / (yj - yi) + xi {
                inside = !inside;
            }
            j = i;
        }
        inside
    }

    /// Distance from `p` to the polygon of Gamma (curve and closing segment).
    pub fn distance(&self, p: BoundaryPoint) -> f64 {
        let v = &self.curve.vertices;
        let seg = |a: &Vertex, b: &Vertex| {
            let (dx, dy) = (b.b1 - a.b1, b.b2 - a.b2);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 {
                (((p.b1 - a.b1) * dx + (p.b2 - a.b2) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p.b1 - a.b1 - t * dx).hypot(p.b2 - a.b2 - t * dy)
        };
        let closing = seg(&v[v.len() - 1], &v[0]);
        v.windows(2)
            .map(|w| seg(&w[0], &w[1]))
            .fold(closing, f64::min)
    }
}

/// Traces many families at once, in parallel; the results come back in the input order.
///
/// ```
/// use analysis::boundary::{DrFamily, TraceSettings, trace_many};
/// let fams: Vec<DrFamily> = [0.006, 0.012].iter().map(|&h| DrFamily::new(13.8, 1.0, h).unwrap()).collect();
/// let out = trace_many(&fams, &TraceSettings::default());
/// assert!(out[1].as_ref().unwrap().w_hat < out[0].as_ref().unwrap().w_hat);
/// ```
pub fn trace_many(
    families: &[DrFamily],
    settings: &TraceSettings,
) -> Vec<Result<Boundary, BoundaryError>> {
    families.par_iter().map(|f| f.trace(settings)).collect()
}

impl Boundary {
    /// `VertexCap` if any branch hit the vertex cap, else `Resolved`.
    pub fn status(&self) -> TraceStatus {
        std::iter::once(&self.curve)
            .chain(&self.branches)
            .map(|b| b.status)
            .find(|&s| s == TraceStatus::VertexCap)
            .unwrap_or_default()
    }
}

impl DrFamily {
    /// Traces dGamma (`docs/theory.md` section 3) and, on request, further D-subdivision branches.
    ///
    /// The curve is sampled adaptively: an interval of `w` is bisected while the turning angle
    /// between its two half-chords exceeds `max_turn` or its chord exceeds `max_chord` times the
    /// curve's extent. Each vertex carries the side on which the pair `+-i w` lies in the right
    /// half-plane, from the first-order motion of the root, `ds = -(db1 + s db2) e^{-h s} / q'(s)`
    /// for a step `db` along the left normal.
    pub fn trace(&self, settings: &TraceSettings) -> Result<Boundary, BoundaryError> {
        settings.validate()?;
        let w_hat = self.end_frequency()?.w_hat;
        let period = 2.0 * PI / self.h;
        let curve = self.trace_branch(0, [0.0, w_hat], settings);
        let branches = (1..=settings.branches)
            .into_par_iter()
            .map(|k| {
                let lo = w_hat + (k - 1) as f64 * period;
                self.trace_branch(k, [lo, lo + period], settings)
            })
            .collect();
        // the line b1 = -a^2: q(0) = 0, q'(0) = d a + b2 - h b1 at the segment's midpoint
        let b2_mid = 0.5 * (curve.vertices[0].b2 + curve.vertices[curve.vertices.len() - 1].b2);
        let a2 = self.a * self.a;
        let dq0 = self.d * self.a + b2_mid + self.h * a2;
        // ds = -db1 / q'(0): the root enters the right half-plane for db1 of sign -q'(0)
        let line_rhp_side = if dq0 > 0.0 { 1 } else { -1 };
        Ok(Boundary {
            family: *self,
            w_hat,
            curve,
            line_b1: -a2,
            line_rhp_side,
            branches,
        })
    }

    fn trace_branch(&self, index: usize, w_range: [f64; 2], settings: &TraceSettings) -> Branch {
        let [w0, w1] = w_range;
        let n0 = settings.initial_samples;
        let ws: Vec<f64> = (0..=n0)
            .map(|i| w0 + (w1 - w0) * i as f64 / n0 as f64)
            .collect();
        let pts: Vec<BoundaryPoint> = ws.iter().map(|&w| self.point(w)).collect();
        let (lo1, hi1, lo2, hi2) = pts.iter().fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), p| (a.min(p.b1), b.max(p.b1), c.min(p.b2), d.max(p.b2)),
        );
        let extent = (hi1 - lo1).hypot(hi2 - lo2).max(f64::MIN_POSITIVE);
        let max_chord = settings.max_chord * extent;
        let min_width = 1e-12 * (w1 - w0).abs().max(1.0);
        let mut out = vec![(ws[0], pts[0])];
        let mut capped = false;
        for i in 0..n0 {
            // depth-first bisection of [ws[i], ws[i+1]], emitting vertices in order
            let mut stack = vec![(ws[i], pts[i], ws[i + 1], pts[i + 1])];
            while let Some((wa, pa, wb, pb)) = stack.pop() {
                let wm = 0.5 * (wa + wb);
                let pm = self.point(wm);
                let (u1, u2) = (
                    (pm.b1 - pa.b1, pm.b2 - pa.b2),
                    (pb.b1 - pm.b1, pb.b2 - pm.b2),
                );
                let turn = (u1.0 * u2.1 - u1.1 * u2.0)
                    .atan2(u1.0 * u2.0 + u1.1 * u2.1)
                    .abs();
                let chord = (pb.b1 - pa.b1).hypot(pb.b2 - pa.b2);
                let coarse = (turn > settings.max_turn || chord > max_chord) && wb - wa > min_width;
                let room = out.len() + stack.len() < settings.max_vertices;
                capped |= coarse && !room;
                if coarse && room {
                    stack.push((wm, pm, wb, pb));
                    stack.push((wa, pa, wm, pm));
                } else {
                    out.push((wb, pb));
                }
            }
        }
        let vertices = out
            .into_iter()
            .map(|(w, p)| Vertex {
                w,
                b1: p.b1,
                b2: p.b2,
                rhp_side: self.rhp_side(w),
            })
            .collect();
        Branch {
            index,
            w_range,
            crossing_roots: 2,
            vertices,
            status: if capped {
                TraceStatus::VertexCap
            } else {
                TraceStatus::Resolved
            },
        }
    }

    /// The side of the curve at `w` on which the pair `+-i w` is in the right half-plane.
    fn rhp_side(&self, w: f64) -> i8 {
        if w <= 0.0 {
            return 0;
        }
        let Self { a, d, h } = *self;
        let x = w * h;
        let (sin, cos) = x.sin_cos();
        // tangent (b1'(w), b2'(w)) of the curve (9)
        let db1 = a * d * sin + a * d * x * cos + 2.0 * w * cos - (w * w - a * a) * h * sin;
        let dsinc = if x.abs() < 1e-4 {
            -x / 3.0
        } else {
            (x * cos - sin) / (x * x)
        };
        let db2 = 2.0 * w * h * sinc(x) + (w * w - a * a) * h * h * dsinc + a * d * h * sin;
        // step along the left normal (-b2', b1')
        let (n1, n2) = (-db2, db1);
        let s = Complex64::new(0.0, w);
        let p = self.point(w);
        let q = self.quasipolynomial(p);
        let (_, dq) = q.eval_with_derivative(s);
        let ds = -(n1 + s * n2) * (-h * s).exp() / dq;
        if modulus(ds) == 0.0 || !ds.re.is_finite() {
            0
        } else if ds.re > 0.0 {
            1
        } else {
            -1
        }
    }
}
