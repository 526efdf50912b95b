//! Crossing curves by pseudo-arclength continuation (`docs/theory.md` section 15.4).
//!
//! A pair `+-i w` on the axis at `(x, y)` is a zero of two real equations in three unknowns
//! `(w, x, y)`: a curve. It is followed in coordinates scaled to the unit cube (`w / w_max`
//! and the box's axes) with a predictor along the tangent (the cross product of the two
//! equations' gradients) and a minimum-norm Newton corrector. A step is accepted only when the
//! corrector converged, landed within 0.3 steps of the prediction and turned the tangent by at
//! most 0.3 rad; otherwise it is halved. Two curves closer than that are told apart by `w`, so
//! a step cannot jump between them unnoticed. A curve ends on the box's faces (landed on them
//! exactly), at `w = 0` (where it meets a real-root curve), when it closes, or when the step
//! falls below 1e-6 (reported). Real-root crossings `f(0; x, y) = 0` are curves of the same
//! kind with `w = 0` fixed.

use super::ChartError;
use super::family::{Family, unit};
use super::line::{crossing_value, difference_points, instance_if};
use crate::roots::Characteristic;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// The box and frequency range, for the map between `(w, x, y)` and the unit cube.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    pub w_max: f64,
    pub x: [f64; 2],
    pub y: [f64; 2],
}

impl Frame {
    pub fn point(&self, u: [f64; 3]) -> [f64; 3] {
        [
            u[0] * self.w_max,
            self.x[0] + u[1] * (self.x[1] - self.x[0]),
            self.y[0] + u[2] * (self.y[1] - self.y[0]),
        ]
    }

    pub fn unit(&self, p: [f64; 3]) -> [f64; 3] {
        [
            p[0] / self.w_max,
            (p[1] - self.x[0]) / (self.x[1] - self.x[0]),
            (p[2] - self.y[0]) / (self.y[1] - self.y[0]),
        ]
    }
}

/// Which roots are on the axis along a curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CurveKind {
    /// A pair `+-i w`, `w > 0`.
    Pair,
    /// A real root at `s = 0`.
    Real,
}

/// How a curve ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurveEnd {
    /// On a face of the box (landed on it).
    Boundary,
    /// At `w -> 0`, on a real-root curve.
    ZeroFrequency,
    /// At `w = w_max` (only with a `w_max` below the bound).
    FrequencyLimit,
    /// A closed curve.
    Closed,
    /// The step fell below 1e-6 of the box (a singular point: curves meeting).
    Stalled,
    /// 20,000 points.
    Budget,
}

/// The two equations of a curve at `u` (unit cube); `None` outside the box where the family
/// has no valid system (an iteration that stepped out).
pub(crate) fn residual<F: Family>(
    family: &F,
    frame: &Frame,
    kind: CurveKind,
    u: [f64; 3],
) -> Result<Option<[f64; 2]>, ChartError> {
    let [w, x, y] = frame.point(u);
    let inside = (0.0..=1.0).contains(&u[1]) && (0.0..=1.0).contains(&u[2]);
    let Some(system) = instance_if(family, &[x, y], inside)? else {
        return Ok(None);
    };
    Ok(Some(equations(&system, frame, kind, w, u[0])))
}

/// The two equations of a curve for the system at one parameter point, at frequency `w`
/// (`u0` its unit-cube coordinate).
fn equations<S: Characteristic>(
    system: &S,
    frame: &Frame,
    kind: CurveKind,
    w: f64,
    u0: f64,
) -> [f64; 2] {
    match kind {
        CurveKind::Pair => crossing_value(system, w, 0.125 * frame.w_max),
        CurveKind::Real => [unit(system, Complex64::new(0.0, 0.0)).re, u0],
    }
}

type Jacobian = [[f64; 3]; 2];

/// Central differences of the equations (one-sided at the box's faces, so that a point in
/// the box is differenced from points in it).
fn jacobian<F: Family>(
    family: &F,
    frame: &Frame,
    kind: CurveKind,
    u: [f64; 3],
) -> Result<Option<Jacobian>, ChartError> {
    const H: f64 = 1e-7;
    let mut j = [[0.0; 3]; 2];
    if kind == CurveKind::Real {
        j[1][0] = 1.0;
    } else {
        // the frequency column from one system: building it is the dear part
        let [_, x, y] = frame.point(u);
        let inside = (0.0..=1.0).contains(&u[1]) && (0.0..=1.0).contains(&u[2]);
        let Some(system) = instance_if(family, &[x, y], inside)? else {
            return Ok(None);
        };
        let ga = equations(&system, frame, kind, (u[0] + H) * frame.w_max, u[0] + H);
        let gb = equations(&system, frame, kind, (u[0] - H) * frame.w_max, u[0] - H);
        for r in 0..2 {
            j[r][0] = (ga[r] - gb[r]) / (2.0 * H);
        }
    }
    for k in 1..3 {
        let (lo, hi) = if (0.0..=1.0).contains(&u[k]) {
            (0.0, 1.0)
        } else {
            (f64::NEG_INFINITY, f64::INFINITY)
        };
        let (ta, tb, d) = difference_points(u[k], H, lo, hi);
        let (mut a, mut b) = (u, u);
        a[k] = tb;
        b[k] = ta;
        let (Some(ga), Some(gb)) = (
            residual(family, frame, kind, a)?,
            residual(family, frame, kind, b)?,
        ) else {
            return Ok(None);
        };
        for r in 0..2 {
            j[r][k] = (ga[r] - gb[r]) / d;
        }
    }
    Ok(Some(j))
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn axpy(u: [f64; 3], h: f64, t: [f64; 3]) -> [f64; 3] {
    [u[0] + h * t[0], u[1] + h * t[1], u[2] + h * t[2]]
}

/// The unit tangent `grad G1 x grad G2`, or `None` where the gradients are parallel.
fn tangent(j: &Jacobian) -> Option<[f64; 3]> {
    let t = cross(j[0], j[1]);
    let n = norm(t);
    (n > 0.0 && n.is_finite()).then(|| [t[0] / n, t[1] / n, t[2] / n])
}

/// Minimum-norm Newton correction `-J^T (J J^T)^-1 G`.
fn correction(j: &Jacobian, g: [f64; 2]) -> Option<[f64; 3]> {
    let a = dot(j[0], j[0]);
    let b = dot(j[0], j[1]);
    let d = dot(j[1], j[1]);
    let det = a * d - b * b;
    if det <= 0.0 || !det.is_finite() {
        return None;
    }
    let l0 = (d * g[0] - b * g[1]) / det;
    let l1 = (-b * g[0] + a * g[1]) / det;
    Some([
        -(j[0][0] * l0 + j[1][0] * l1),
        -(j[0][1] * l0 + j[1][1] * l1),
        -(j[0][2] * l0 + j[1][2] * l1),
    ])
}

/// A corrected point: Newton from `u` (Jacobian refreshed every third step), converged when
/// the correction is below 1e-13 of the cube; with the number of steps taken.
pub(crate) fn correct<F: Family>(
    family: &F,
    frame: &Frame,
    kind: CurveKind,
    u: [f64; 3],
) -> Result<Option<([f64; 3], usize, Jacobian)>, ChartError> {
    let mut u = u;
    let Some(mut j) = jacobian(family, frame, kind, u)? else {
        return Ok(None);
    };
    let mut last = f64::INFINITY;
    for k in 0..12 {
        let Some(g) = residual(family, frame, kind, u)? else {
            return Ok(None);
        };
        let Some(d) = correction(&j, g) else {
            return Ok(None);
        };
        let size = norm(d);
        if !size.is_finite() || (k > 1 && size > 0.5 * last) && size > 1e-12 {
            return Ok(None);
        }
        u = axpy(u, 1.0, d);
        if size <= 1e-13 {
            return Ok(jacobian(family, frame, kind, u)?.map(|j| (u, k + 1, j)));
        }
        last = size;
        if k % 3 == 2 {
            let Some(next) = jacobian(family, frame, kind, u)? else {
                return Ok(None);
            };
            j = next;
        }
    }
    Ok(None)
}

/// The point where the curve through `inside` (in the cube) and `outside` (beyond face
/// `(axis, value)`) meets the face: Newton on the two equations with `u[axis] = value`.
fn land<F: Family>(
    family: &F,
    frame: &Frame,
    kind: CurveKind,
    inside: [f64; 3],
    outside: [f64; 3],
    (axis, value): (usize, f64),
) -> Result<Option<[f64; 3]>, ChartError> {
    let f = (value - inside[axis]) / (outside[axis] - inside[axis]);
    let mut u = axpy(
        inside,
        f,
        [
            outside[0] - inside[0],
            outside[1] - inside[1],
            outside[2] - inside[2],
        ],
    );
    u[axis] = value;
    for _ in 0..30 {
        let (Some(g), Some(j)) = (
            residual(family, frame, kind, u)?,
            jacobian(family, frame, kind, u)?,
        ) else {
            return Ok(None);
        };
        // the two free coordinates
        let free: Vec<usize> = (0..3).filter(|&k| k != axis).collect();
        let (a, b) = (free[0], free[1]);
        let det = j[0][a] * j[1][b] - j[0][b] * j[1][a];
        if det == 0.0 || !det.is_finite() {
            return Ok(None);
        }
        let da = -(j[1][b] * g[0] - j[0][b] * g[1]) / det;
        let db = -(-j[1][a] * g[0] + j[0][a] * g[1]) / det;
        u[a] += da;
        u[b] += db;
        if da.hypot(db) <= 1e-13 {
            return Ok(Some(u));
        }
    }
    Ok(None)
}

/// A traced curve in the unit cube, with how each end was reached.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Traced {
    pub kind: CurveKind,
    pub points: Vec<[f64; 3]>,
    pub ends: [CurveEnd; 2],
}

/// The face the step from `u` to `v` leaves the cube through (the first one crossed), for a
/// pair curve also `w = 0` (kept at `1e-9` of `w_max`, where the pair meets the real axis).
fn exit(kind: CurveKind, v: [f64; 3]) -> Option<((usize, f64), CurveEnd)> {
    const W_FLOOR: f64 = 1e-9;
    if v[1] < 0.0 {
        return Some(((1, 0.0), CurveEnd::Boundary));
    }
    if v[1] > 1.0 {
        return Some(((1, 1.0), CurveEnd::Boundary));
    }
    if v[2] < 0.0 {
        return Some(((2, 0.0), CurveEnd::Boundary));
    }
    if v[2] > 1.0 {
        return Some(((2, 1.0), CurveEnd::Boundary));
    }
    if kind == CurveKind::Pair {
        if v[0] < W_FLOOR {
            return Some(((0, W_FLOOR), CurveEnd::ZeroFrequency));
        }
        if v[0] > 1.0 {
            return Some(((0, 1.0), CurveEnd::FrequencyLimit));
        }
    }
    None
}

/// Follows the curve through `seed` (a corrected point) both ways.
pub(crate) fn trace<F: Family>(
    family: &F,
    frame: &Frame,
    kind: CurveKind,
    seed: [f64; 3],
) -> Result<Option<Traced>, ChartError> {
    const H_MAX: f64 = 0.01;
    const H_MIN: f64 = 1e-6;
    const BUDGET: usize = 20_000;
    let Some((start, _, j0)) = correct(family, frame, kind, seed)? else {
        return Ok(None);
    };
    let Some(t0) = tangent(&j0) else {
        return Ok(None);
    };
    let mut halves: Vec<Vec<[f64; 3]>> = Vec::new();
    let mut ends = [CurveEnd::Boundary; 2];
    for (side, sign) in [1.0, -1.0].into_iter().enumerate() {
        let mut points = vec![start];
        let mut u = start;
        let mut t = [sign * t0[0], sign * t0[1], sign * t0[2]];
        let mut h = 0.2 * H_MAX;
        let mut travelled = 0.0;
        let end = loop {
            if points.len() >= BUDGET {
                break CurveEnd::Budget;
            }
            if h < H_MIN {
                break CurveEnd::Stalled;
            }
            let predicted = axpy(u, h, t);
            let Some((v, steps, j)) = correct(family, frame, kind, predicted)? else {
                h *= 0.5;
                continue;
            };
            let Some(mut tn) = tangent(&j) else {
                h *= 0.5;
                continue;
            };
            if dot(tn, t) < 0.0 {
                tn = [-tn[0], -tn[1], -tn[2]];
            }
            let moved = norm([v[0] - u[0], v[1] - u[1], v[2] - u[2]]);
            let off = norm([
                v[0] - predicted[0],
                v[1] - predicted[1],
                v[2] - predicted[2],
            ]);
            if off > 0.3 * h || dot(tn, t) < 0.3f64.cos() || moved < 0.5 * h {
                h *= 0.5;
                continue;
            }
            if let Some((face, why)) = exit(kind, v) {
                if let Some(l) = land(family, frame, kind, u, v, face)? {
                    points.push(l);
                }
                break why;
            }
            travelled += moved;
            // back at the start: a closed curve
            if side == 0
                && travelled > 4.0 * H_MAX
                && norm([v[0] - start[0], v[1] - start[1], v[2] - start[2]]) < 1.5 * h
            {
                points.push(start);
                break CurveEnd::Closed;
            }
            points.push(v);
            u = v;
            t = tn;
            if steps <= 2 {
                h = (1.5 * h).min(H_MAX);
            }
        };
        ends[side] = end;
        halves.push(points);
        if end == CurveEnd::Closed {
            ends[1] = CurveEnd::Closed;
            break;
        }
    }
    let mut points: Vec<[f64; 3]> = Vec::new();
    if let Some(back) = halves.get(1) {
        points.extend(back.iter().rev());
        points.pop(); // the start, again below
    }
    points.extend(&halves[0]);
    Ok(Some(Traced {
        kind,
        points,
        ends: [ends[1], ends[0]],
    }))
}

/// The distance from `u` to the polyline `points` (all in the unit cube).
pub(crate) fn distance_to(points: &[[f64; 3]], u: [f64; 3]) -> f64 {
    let mut best = f64::INFINITY;
    for p in points.windows(2) {
        let d = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
        let r = [u[0] - p[0][0], u[1] - p[0][1], u[2] - p[0][2]];
        let len2 = dot(d, d);
        let f = if len2 > 0.0 {
            (dot(r, d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min(norm(axpy(r, -f, d)));
    }
    if points.len() == 1 {
        best = norm([
            u[0] - points[0][0],
            u[1] - points[0][1],
            u[2] - points[0][2],
        ]);
    }
    best
}
