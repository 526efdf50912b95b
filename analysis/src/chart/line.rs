//! Crossings along one line of parameter space: every `(w, t)` with `f(i w; p(t)) = 0`, `w` in
//! `(0, w_max]`, `t` in `[lo, hi]`, and every `t` with `f(0; p(t)) = 0` (`docs/theory.md`
//! section 15.2).
//!
//! The map `(w, t) -> f(i w; p(t))` is sampled on a grid fine enough for its phase (at most a
//! twelfth of a turn between neighbours, measured along probe lines); a cell where the
//! piecewise-linear interpolation of `Re` and `Im` (two triangles) vanishes holds a candidate,
//! refined by Newton's method in the two real unknowns to machine precision. The grid can miss a pair of zeros closer than a cell: the chart and
//! the margin detect that afterwards, when certified root counts disagree with the crossings.

use super::ChartError;
use super::family::{Family, unit};
use crate::roots::Characteristic;
use num_complex::Complex64;
use rayon::prelude::*;

/// The points `p(t)`: `base` with coordinate `axis` replaced by `t`, for `t` in `[lo, hi]`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Line {
    pub base: Vec<f64>,
    pub axis: usize,
    pub lo: f64,
    pub hi: f64,
}

impl Line {
    pub fn at(&self, t: f64) -> Vec<f64> {
        let mut p = self.base.clone();
        p[self.axis] = t;
        p
    }

    fn node(&self, j: usize, nt: usize) -> f64 {
        if j + 1 == nt {
            self.hi
        } else {
            self.lo + (self.hi - self.lo) * j as f64 / (nt - 1) as f64
        }
    }
}

/// The zeros found on a line.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct LineZeros {
    /// `(w, t)` with `f(i w; p(t)) = 0`, `w > 0`, sorted by `t` then `w`.
    pub complex: Vec<[f64; 2]>,
    /// `t` with `f(0; p(t)) = 0`, ascending.
    pub real: Vec<f64>,
    /// Instances evaluated.
    pub evaluations: usize,
}

/// The instance at `p`, or the error naming the point.
pub(crate) fn instance<F: Family>(family: &F, p: &[f64]) -> Result<F::System, ChartError> {
    if crate::interrupt::requested() {
        return Err(ChartError::Interrupted);
    }
    family.at(p).map_err(|why| ChartError::Instance {
        at: p.to_vec(),
        why,
    })
}

/// The instance at `p` where it exists; outside the range searched (`inside` false) a point
/// without a valid system is `None` (an iteration that stepped out), inside it is an error.
pub(crate) fn instance_if<F: Family>(
    family: &F,
    p: &[f64],
    inside: bool,
) -> Result<Option<F::System>, ChartError> {
    match instance(family, p) {
        Ok(s) => Ok(Some(s)),
        Err(ChartError::Instance { .. }) if !inside => Ok(None),
        Err(e) => Err(e),
    }
}

/// Central differences step `h` at `t` in `[lo, hi]`: the two points, kept inside the range
/// (one-sided at its ends), and their distance.
pub(crate) fn difference_points(t: f64, h: f64, lo: f64, hi: f64) -> (f64, f64, f64) {
    let (a, b) = if t + h > hi {
        (t - h, t)
    } else if t - h < lo {
        (t, t + h)
    } else {
        (t - h, t + h)
    };
    (a, b, b - a)
}

/// The function whose zeros are crossings at `w > 0`: `(Re u, Im u (w + w0) / w)` with `u` the
/// unit value; the factor removes the trivial zero of `Im u` on `w = 0` (real coefficients)
/// so that Newton's method is not drawn to it.
pub(crate) fn crossing_value<S: Characteristic>(system: &S, w: f64, w0: f64) -> [f64; 2] {
    let u = unit(system, Complex64::new(0.0, w));
    [u.re, u.im * (w + w0) / w]
}

/// Grid sizes `(nw, nt)` from the phase of `f` along probe lines: a twelfth of a turn per
/// step, at least 24 nodes per axis (their product is checked by the callers); a probe with
/// more than 4 + 1/64 of its steps over a quarter turn is refined, and one of 32,768 points that still
/// has them is [`ChartError::Unresolved`], never an aliased count.
pub(crate) fn resolution<F: Family>(
    family: &F,
    line: &Line,
    w_max: f64,
) -> Result<(usize, usize), ChartError> {
    // probes of 512 steps, refined while more than a few steps (4 and 1/64 of them) turn the
    // phase by over a quarter turn (an aliased probe has them everywhere; a zero near the
    // probe line, as at a crossing, gives one or two at any resolution); 2^15 steps at most
    const PROBES: [usize; 4] = [513, 2049, 8193, 32769];
    const JUMPS: usize = 4;
    let turns = |values: &[Complex64]| -> Option<f64> {
        let steps: Vec<f64> = values
            .windows(2)
            .filter(|p| p[0].norm() > 0.0 && p[1].norm() > 0.0)
            .map(|p| (p[1] / p[0]).arg().abs())
            .collect();
        let jumps = steps
            .iter()
            .filter(|&&a| a > std::f64::consts::FRAC_PI_2)
            .count();
        (jumps <= JUMPS + steps.len() / 64)
            .then(|| steps.iter().sum::<f64>() / std::f64::consts::TAU)
    };
    let unresolved = |along| ChartError::Unresolved { along };
    // a twelfth of a turn per grid step
    let size = |turns: f64| (12.0 * turns).ceil() as usize + 24;
    // along w at three points of the line
    let mut nw = 24;
    for t in [line.lo, 0.5 * (line.lo + line.hi), line.hi] {
        let system = instance(family, &line.at(t))?;
        let mut found = None;
        for probe in PROBES {
            let values: Vec<Complex64> = (1..=probe)
                .map(|i| {
                    unit(
                        &system,
                        Complex64::new(0.0, w_max * i as f64 / probe as f64),
                    )
                })
                .collect();
            if let Some(t) = turns(&values) {
                found = Some(t);
                break;
            }
        }
        nw = nw.max(size(found.ok_or_else(|| unresolved("w"))?));
    }
    // along t at three frequencies
    let mut nt = 24;
    let mut resolved = false;
    for probe in PROBES {
        let systems: Vec<F::System> = (0..probe)
            .map(|j| instance(family, &line.at(line.node(j, probe))))
            .collect::<Result<_, _>>()?;
        let mut counted = Vec::new();
        for w in [0.25 * w_max, 0.5 * w_max, w_max] {
            let values: Vec<Complex64> = systems
                .iter()
                .map(|s| unit(s, Complex64::new(0.0, w)))
                .collect();
            counted.push(turns(&values));
        }
        if counted.iter().all(Option::is_some) {
            nt = counted.into_iter().flatten().map(size).fold(nt, usize::max);
            resolved = true;
            break;
        }
    }
    if !resolved {
        return Err(unresolved("the parameter"));
    }
    Ok((nw, nt))
}

/// Every crossing on `line` found on an `nw x nt` grid, refined to machine precision.
pub(crate) fn line_zeros<F: Family>(
    family: &F,
    line: &Line,
    w_max: f64,
    (nw, nt): (usize, usize),
) -> Result<LineZeros, ChartError> {
    let w0 = 0.125 * w_max;
    let ws: Vec<f64> = (1..=nw).map(|i| w_max * i as f64 / nw as f64).collect();
    // one instance per t node: its values along w and at s = 0
    let columns: Vec<(Vec<[f64; 2]>, f64)> = (0..nt)
        .into_par_iter()
        .map(|j| {
            let system = instance(family, &line.at(line.node(j, nt)))?;
            let values = ws.iter().map(|&w| crossing_value(&system, w, w0)).collect();
            Ok((values, unit(&system, Complex64::new(0.0, 0.0)).re))
        })
        .collect::<Result<_, ChartError>>()?;
    let mut evaluations = nt;
    // candidate cells: the piecewise-linear model of the two components (two triangles per
    // cell) vanishes in the cell or within a quarter cell of it. A corner sign test alone
    // accepts every cell that the two zero lines pass, which along nearly parallel zero lines
    // (a delay's phase turning with w t) is dozens of cells per crossing.
    let mut candidates = Vec::new();
    for j in 0..nt - 1 {
        for i in 0..nw - 1 {
            let (t0, t1) = (line.node(j, nt), line.node(j + 1, nt));
            let (c00, c10, c01, c11) = (
                columns[j].0[i],
                columns[j].0[i + 1],
                columns[j + 1].0[i],
                columns[j + 1].0[i + 1],
            );
            let lower = linear_zero(c00, c10, c01);
            let upper = linear_zero(c11, c01, c10).map(|(a, b)| (1.0 - a, 1.0 - b));
            if let Some((a, b)) = lower.or(upper) {
                let (a, b) = (a.clamp(0.0, 1.0), b.clamp(0.0, 1.0));
                candidates.push([ws[i] + a * (ws[i + 1] - ws[i]), t0 + b * (t1 - t0)]);
            }
        }
    }
    let refined: Vec<Option<[f64; 2]>> = candidates
        .par_iter()
        .map(|&[w, t]| refine_crossing(family, line, w_max, w, t))
        .collect::<Result<_, ChartError>>()?;
    evaluations += candidates.len() * 60;
    let mut complex: Vec<[f64; 2]> = Vec::new();
    let range = line.hi - line.lo;
    for z in refined.into_iter().flatten() {
        let new = complex
            .iter()
            .all(|c| (c[0] - z[0]).abs() > 1e-9 * w_max || (c[1] - z[1]).abs() > 1e-9 * range);
        if new {
            complex.push(z);
        }
    }
    complex.sort_by(|a, b| a[1].total_cmp(&b[1]).then(a[0].total_cmp(&b[0])));
    // real roots at s = 0: sign changes of f(0) along t, bisected
    let g0: Vec<f64> = columns.iter().map(|c| c.1).collect();
    let mut real = Vec::new();
    if g0.iter().any(|&g| g != 0.0) {
        for j in 0..nt - 1 {
            let (a, b) = (line.node(j, nt), line.node(j + 1, nt));
            if g0[j] == 0.0 {
                real.push(a);
            } else if g0[j] * g0[j + 1] < 0.0 {
                real.push(bisect_real(family, line, a, b, g0[j])?);
                evaluations += 64;
            }
        }
        if g0[nt - 1] == 0.0 {
            real.push(line.hi);
        }
    }
    Ok(LineZeros {
        complex,
        real,
        evaluations,
    })
}

/// The zero `(a, b)` of the linear interpolation `g0 + a (g1 - g0) + b (g2 - g0)` when it lies
/// in the triangle `a, b >= 0, a + b <= 1` widened by a quarter of its legs.
fn linear_zero(g0: [f64; 2], g1: [f64; 2], g2: [f64; 2]) -> Option<(f64, f64)> {
    const MARGIN: f64 = 0.25;
    let (u, v) = (
        [g1[0] - g0[0], g1[1] - g0[1]],
        [g2[0] - g0[0], g2[1] - g0[1]],
    );
    let det = u[0] * v[1] - u[1] * v[0];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let a = (-g0[0] * v[1] + g0[1] * v[0]) / det;
    let b = (-u[0] * g0[1] + u[1] * g0[0]) / det;
    (a >= -MARGIN && b >= -MARGIN && a + b <= 1.0 + MARGIN).then_some((a, b))
}

/// `t` in `[a, b]` with `f(0; p(t)) = 0`, by bisection to the last bit (`ga` the sign at `a`).
fn bisect_real<F: Family>(
    family: &F,
    line: &Line,
    mut a: f64,
    mut b: f64,
    ga: f64,
) -> Result<f64, ChartError> {
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let g = unit(&instance(family, &line.at(m))?, Complex64::new(0.0, 0.0)).re;
        if g == 0.0 {
            return Ok(m);
        }
        if (g < 0.0) == (ga < 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    Ok(0.5 * (a + b))
}

/// Newton's method on `crossing_value` in `(w, t)` from `(w, t)`, with central differences for
/// the Jacobian and a halving line search: the converged crossing inside the line's range and
/// `(0, w_max]`, or `None`.
pub(crate) fn refine_crossing<F: Family>(
    family: &F,
    line: &Line,
    w_max: f64,
    w: f64,
    t: f64,
) -> Result<Option<[f64; 2]>, ChartError> {
    let w0 = 0.125 * w_max;
    let range = line.hi - line.lo;
    // building a system is the dear part (a matrix system's norms and ranks): each parameter
    // value is built once and evaluated at every frequency it is needed at.
    // None: a point outside the line's range without a valid system
    let system = |t: f64| instance_if(family, &line.at(t), (line.lo..=line.hi).contains(&t));
    let (hw, ht) = (1e-7 * w_max, 1e-7 * range);
    let (mut w, mut t) = (w, t);
    let Some(mut current) = system(t)? else {
        return Ok(None);
    };
    let mut g = crossing_value(&current, w, w0);
    for _ in 0..40 {
        if g == [0.0, 0.0] {
            break;
        }
        let (ta, tb, dt) = if (line.lo..=line.hi).contains(&t) {
            difference_points(t, ht, line.lo, line.hi)
        } else {
            (t - ht, t + ht, 2.0 * ht)
        };
        let (Some(sb), Some(sa)) = (system(tb)?, system(ta)?) else {
            return Ok(None);
        };
        let (gw1, gw0) = (
            crossing_value(&current, w + hw, w0),
            crossing_value(&current, w - hw, w0),
        );
        let (gt1, gt0) = (crossing_value(&sb, w, w0), crossing_value(&sa, w, w0));
        let j = [
            [(gw1[0] - gw0[0]) / (2.0 * hw), (gt1[0] - gt0[0]) / dt],
            [(gw1[1] - gw0[1]) / (2.0 * hw), (gt1[1] - gt0[1]) / dt],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det == 0.0 || !det.is_finite() {
            return Ok(None);
        }
        let dw = -(j[1][1] * g[0] - j[0][1] * g[1]) / det;
        let dt = -(-j[1][0] * g[0] + j[0][0] * g[1]) / det;
        let norm = |g: [f64; 2]| g[0].hypot(g[1]);
        let mut lambda = 1.0;
        let mut next = None;
        for _ in 0..12 {
            let (wn, tn) = (w + lambda * dw, t + lambda * dt);
            if wn > 0.0
                && let Some(sn) = system(tn)?
            {
                let gn = crossing_value(&sn, wn, w0);
                if norm(gn) < norm(g) || norm(gn) == 0.0 {
                    next = Some((wn, tn, gn, sn));
                    break;
                }
            }
            lambda *= 0.5;
        }
        let Some((wn, tn, gn, sn)) = next else {
            // no decrease: converged to the rounding floor, or stuck
            break;
        };
        let small = (wn - w).abs() <= 4.0 * f64::EPSILON * wn.max(1e-3 * w_max)
            && (tn - t).abs() <= 4.0 * f64::EPSILON * tn.abs().max(range);
        (w, t, g, current) = (wn, tn, gn, sn);
        if small {
            break;
        }
        if (t - line.lo) < -range || (t - line.hi) > range || w > 2.0 * w_max {
            return Ok(None);
        }
    }
    // converged: a relative residual at the rounding level of the terms
    let converged = g[0].hypot(g[1]) <= 1e-10;
    let inside = t >= line.lo - 1e-12 * range && t <= line.hi + 1e-12 * range;
    let positive = w > 1e-9 * w_max && w <= w_max;
    Ok((converged && inside && positive).then_some([w, t.clamp(line.lo, line.hi)]))
}
