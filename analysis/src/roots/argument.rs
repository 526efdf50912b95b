//! The argument principle on rectangles, with steps that provably do not skip a turn.
//!
//! Along a straight contour piece, each step from a point `s` is certified by the function
//! ([`Characteristic::certified_step`]): `q` has no zero on the step and its argument changes
//! by less than `asin(THETA) < pi/2` (for a quasipolynomial from Taylor's theorem with a
//! majorant of `|q''|`, for a determinant from a perturbation bound on the characteristic
//! matrix; `docs/theory.md` (15)). So between two samples `q` crosses at most one axis of the
//! complex plane, and the winding number is the net number of quadrant changes divided by 4 (by 2 for
//! the mirrored half contour, whose ends are real): an integer count with no angle summed and
//! nothing rounded.

use super::function::Characteristic;
use super::geometry::Rect;
use crate::quasipoly::modulus;
use num_complex::Complex64;
use rayon::prelude::*;

/// Evaluations allowed on one contour piece, plus `BUDGET_PER_RADIAN` per radian of the
/// longest delay's phase along it: far above what a certifiable piece needs (a few dozen); a
/// contour in the rounding noise of a multiple root would otherwise creep on with vanishing
/// steps.
const BUDGET: usize = 20_000;
const BUDGET_PER_RADIAN: f64 = 1_000.0;

/// The count could not be certified: the contour passes too close to a root (or through the
/// rounding noise of a multiple one), or the step budget ran out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TooClose {
    /// Where the certified step collapsed.
    pub at: Complex64,
    /// Whether the step budget ran out (rather than a step collapsing near a root).
    pub budget: bool,
}

/// A certified root count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Count {
    /// Number of roots inside, with multiplicity (for a mirrored count: of the rectangle and its
    /// mirror image together).
    pub roots: usize,
    /// Evaluations of `q` (with `q'`) spent.
    pub evaluations: usize,
}

/// Roots inside `rect` (open), by the winding number of `q` along its boundary.
///
/// With `mirrored`, `rect.im_min` must be 0 and `q` real on the real axis: the count is then of
/// the rectangle united with its mirror image `[re_min, re_max] x [-im_max, im_max]`, from the
/// upper half of the contour only (`q(conj s) = conj q(s)` makes the lower half contribute the
/// same change of argument).
pub(crate) fn count_roots<F: Characteristic + ?Sized>(
    q: &F,
    rect: &Rect,
    mirrored: bool,
    parallel: bool,
) -> Result<Count, TooClose> {
    count_with(q, rect, mirrored, parallel, false)
}

/// [`count_roots`] on a small rectangle around a cluster, with the function's fine steps
/// ([`Characteristic::fine_step`]), which stay long where a multiple root makes `q` and its
/// low derivatives small.
pub(crate) fn count_roots_fine<F: Characteristic + ?Sized>(
    q: &F,
    rect: &Rect,
) -> Result<Count, TooClose> {
    count_with(q, rect, false, false, true)
}

fn count_with<F: Characteristic + ?Sized>(
    q: &F,
    rect: &Rect,
    mirrored: bool,
    parallel: bool,
    fine: bool,
) -> Result<Count, TooClose> {
    let c = |re, im| Complex64::new(re, im);
    let Rect {
        re_min,
        re_max,
        im_min,
        im_max,
    } = *rect;
    let (path, quarter_turns) = if mirrored {
        (
            vec![
                c(re_max, 0.0),
                c(re_max, im_max),
                c(re_min, im_max),
                c(re_min, 0.0),
            ],
            2,
        )
    } else {
        (
            vec![
                c(re_min, im_min),
                c(re_max, im_min),
                c(re_max, im_max),
                c(re_min, im_max),
                c(re_min, im_min),
            ],
            4,
        )
    };
    let (quadrant_changes, evaluations) = quadrant_changes(q, &path, parallel, fine)?;
    // the zeros of f that the counted function does not show (none for most functions)
    let full_im = if mirrored {
        [-im_max, im_max]
    } else {
        [im_min, im_max]
    };
    let offset = q.winding_offset([re_min, re_max], full_im);
    // a closed contour winds 4 quadrants per root; the mirrored half, between real values, 2
    let roots = quadrant_changes / quarter_turns + offset;
    if quadrant_changes % quarter_turns != 0 || roots < 0 {
        return Err(TooClose {
            at: path[0],
            budget: false,
        });
    }
    Ok(Count {
        roots: roots as usize,
        evaluations,
    })
}

/// The quadrant of `z`: 0 for `re > 0, im >= 0`, then counter-clockwise (each quadrant holds its
/// counter-clockwise bounding half-axis, so real values sit at the start of quadrant 0 or 2).
fn quadrant(z: Complex64) -> i64 {
    match (z.re > 0.0, z.im > 0.0, z.re < 0.0, z.im < 0.0) {
        (true, _, _, false) => 0,
        (false, true, _, _) => 1,
        (_, false, true, _) => 2,
        _ => 3,
    }
}

/// Net quadrant changes (+1 counter-clockwise) between consecutive values.
fn step_quadrants(from: Complex64, to: Complex64) -> i64 {
    match (quadrant(to) - quadrant(from)).rem_euclid(4) {
        0 => 0,
        1 => 1,
        3 => -1,
        // two quadrants in one step cannot happen for a certified step
        _ => i64::MIN / 4,
    }
}

/// The net quadrant changes of `q` along a polyline, with certified steps.
///
/// Each segment is cut into pieces of about four radians of the longest delay's phase
/// (`tau_max |dz| / 4`, at most 16 per segment), which are stepped independently and in
/// parallel (for `parallel` and at least 16 pieces); the cut depends only on the path, so the
/// sum is the same for any thread count.
fn quadrant_changes<F: Characteristic + ?Sized>(
    q: &F,
    path: &[Complex64],
    parallel: bool,
    fine: bool,
) -> Result<(i64, usize), TooClose> {
    let length: f64 = path.windows(2).map(|w| modulus(w[1] - w[0])).sum();
    let max_delay = q.max_delay();
    let mut pieces = Vec::new();
    for w in path.windows(2) {
        let n = ((max_delay * modulus(w[1] - w[0]) / 4.0).ceil() as usize).clamp(1, 16);
        for i in 0..n {
            let a = w[0] + (w[1] - w[0]) * (i as f64 / n as f64);
            let b = if i + 1 == n {
                w[1]
            } else {
                w[0] + (w[1] - w[0]) * ((i + 1) as f64 / n as f64)
            };
            pieces.push((a, b));
        }
    }
    // pieces are a few dozen evaluations each: only long contours are worth the threads
    let results: Vec<Result<(i64, usize), TooClose>> = if parallel && pieces.len() >= 16 {
        pieces
            .par_iter()
            .map(|&(a, b)| piece_arg_change(q, a, b, length, fine))
            .collect()
    } else {
        pieces
            .iter()
            .map(|&(a, b)| piece_arg_change(q, a, b, length, fine))
            .collect()
    };
    let mut total = 0;
    let mut evaluations = 0;
    for r in results {
        let (change, n) = r?;
        total += change;
        evaluations += n;
    }
    Ok((total, evaluations))
}

/// The net quadrant changes of `q` along the segment from `z0` to `z1`, with certified steps
/// ([`Characteristic::certified_step`]); `length` is the whole contour's (the scale of the
/// smallest step allowed).
fn piece_arg_change<F: Characteristic + ?Sized>(
    q: &F,
    z0: Complex64,
    z1: Complex64,
    length: f64,
    fine: bool,
) -> Result<(i64, usize), TooClose> {
    let step = |s: Complex64, max: f64| {
        if fine {
            q.fine_step(s, max)
        } else {
            q.certified_step(s, max)
        }
    };
    let max_delay = q.max_delay().max(f64::MIN_POSITIVE);
    let len = modulus(z1 - z0);
    let dir = (z1 - z0) / len;
    let (mut v, mut delta) = step(z0, len);
    let mut evaluations = 1;
    let mut total = 0;
    let budget = BUDGET + (BUDGET_PER_RADIAN * max_delay * len).min(1e9) as usize;
    let mut t = 0.0;
    while t < len {
        let s = z0 + dir * t;
        let remaining = len - t;
        let Some(h) = delta else {
            return Err(TooClose {
                at: s,
                budget: false,
            });
        };
        let h = h.min(remaining);
        // an interrupt ends the contour as a spent budget would; the finder then reports
        // `RootError::Interrupted`, never this count
        let stop = crate::interrupt::requested();
        if h <= 1e-13 * length || evaluations >= budget || stop {
            return Err(TooClose {
                at: s,
                budget: evaluations >= budget,
            });
        }
        let (next, t_next) = if h >= remaining {
            (z1, len)
        } else {
            (s + dir * h, t + h)
        };
        let (v2, delta2) = step(next, len - t_next);
        evaluations += 1;
        total += step_quadrants(v, v2);
        v = v2;
        delta = delta2;
        t = t_next;
    }
    // the last value is only trusted with its own certificate (its quadrant counted above)
    if delta.is_none() {
        return Err(TooClose {
            at: z1,
            budget: false,
        });
    }
    Ok((total, evaluations))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quasipoly::Quasipolynomial;

    fn rect(re_min: f64, re_max: f64, im_min: f64, im_max: f64) -> Rect {
        Rect {
            re_min,
            re_max,
            im_min,
            im_max,
        }
    }

    #[test]
    fn counts_polynomial_roots() {
        // (s - 1)(s + 2)(s^2 + 1) = s^4 + s^3 - s^2 + s - 2
        let q = Quasipolynomial::new(vec![0.0], vec![vec![-2.0, 1.0, -1.0, 1.0, 1.0]]).unwrap();
        assert_eq!(
            count_roots(&q, &rect(-3.0, 3.0, -3.0, 3.0), false, false)
                .unwrap()
                .roots,
            4
        );
        assert_eq!(
            count_roots(&q, &rect(0.5, 3.0, -3.0, 3.0), false, false)
                .unwrap()
                .roots,
            1
        );
        assert_eq!(
            count_roots(&q, &rect(-3.0, 3.0, 0.5, 3.0), false, false)
                .unwrap()
                .roots,
            1
        );
        // mirrored: i and -i, 1 and -2 all inside [-3, 3] x [-3, 3]
        assert_eq!(
            count_roots(&q, &rect(-3.0, 3.0, 0.0, 3.0), true, false)
                .unwrap()
                .roots,
            4
        );
        assert_eq!(
            count_roots(&q, &rect(-0.5, 3.0, 0.0, 3.0), true, false)
                .unwrap()
                .roots,
            3
        );
    }

    #[test]
    fn counts_lambert_roots_of_s_plus_exp() {
        // s + e^{-s}: 5 roots with Im >= 0 in [-10, 2] x [0, 30] (roots.json), none real
        let q = Quasipolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap();
        let n = count_roots(&q, &rect(-10.0, 2.0, 0.0, 30.0), true, false).unwrap();
        assert_eq!(n.roots, 10);
    }

    #[test]
    fn refuses_a_contour_through_a_root() {
        let q = Quasipolynomial::new(vec![0.0], vec![vec![-1.0, 1.0]]).unwrap(); // s - 1
        assert!(count_roots(&q, &rect(1.0, 2.0, -1.0, 1.0), false, false).is_err());
    }
}
