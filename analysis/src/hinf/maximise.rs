//! The maximum of a function of one real variable over an interval, with a certificate that
//! nothing higher exists (`docs/theory.md` 17.3): branch and bound on sampled values with
//! proved errors and proved bounds on the variation between samples.

use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A sample: the computed value and a bound on its error.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// The computed value.
    pub value: f64,
    /// `|f(w) - value| <= error`.
    pub error: f64,
    /// What the variation bound needs of the sample (e.g. a resolvent bound), else 0.
    pub aux: f64,
}

/// How a maximisation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaxStatus {
    /// The proved upper bound is within the tolerance of the best value found.
    Verified,
    /// The evaluation budget ran out first: `upper` is still a proved bound.
    Bounded,
}

/// The result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Maximum {
    /// Where the best value was found.
    pub at: f64,
    /// The best computed value.
    pub value: f64,
    /// A proved lower bound of the maximum (`value` less its error).
    pub lower: f64,
    /// A proved upper bound of the maximum over the interval.
    pub upper: f64,
    /// Samples taken.
    pub evaluations: usize,
    /// Whether `upper <= value (1 + rtol) + atol`.
    pub status: MaxStatus,
}

impl Maximum {
    /// The maximum over the union of this maximisation's interval and `other`'s: the higher
    /// value with where it was found, the higher proved lower bound and upper bound, verified
    /// only if both are.
    pub fn combined(self, other: Maximum) -> Maximum {
        let best = if other.value > self.value {
            other
        } else {
            self
        };
        Maximum {
            lower: self.lower.max(other.lower),
            upper: self.upper.max(other.upper),
            evaluations: self.evaluations + other.evaluations,
            status: if self.status == MaxStatus::Verified && other.status == MaxStatus::Verified {
                MaxStatus::Verified
            } else {
                MaxStatus::Bounded
            },
            ..best
        }
    }
}

struct Piece {
    upper: f64,
    lo: (f64, Sample),
    hi: (f64, Sample),
}

impl PartialEq for Piece {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Piece {
    fn cmp(&self, other: &Self) -> Ordering {
        // the highest bound first; ties by position, so the order is deterministic
        self.upper
            .total_cmp(&other.upper)
            .then(other.lo.0.total_cmp(&self.lo.0))
    }
}

/// A proved upper bound of `f` on a piece from its end samples (`None`: none, split it).
pub type PieceBound<'a> = dyn Fn(&(f64, Sample), &(f64, Sample)) -> Option<f64> + 'a;

/// The maximum of `f` over `[lo, hi]`, split first into `pieces` equal intervals whose ends
/// are sampled.
///
/// `f(w)` gives a [`Sample`]; `bound(a, b)` a proved upper bound of `f` on the piece between
/// the samples `a` and `b` (`None` when it cannot: the piece is split), e.g. Piyavskii's
/// `(f_a + f_b) / 2 + L (b - a) / 2` for a Lipschitz constant `L`, or `max(f_a, f_b) + M2
/// (b - a)^2 / 8` when every function whose supremum `f` is has second derivative at most
/// `M2`. The highest piece is split at its middle (one new sample) until its bound is within
/// `value (1 + rtol) + atol` of the best value or `max_evaluations` samples were taken.
/// Tolerance: the returned `upper` is proved; `value` is a sampled value, within
/// `rtol value + atol` of the true maximum when `Verified`.
#[allow(clippy::too_many_arguments)]
pub fn maximise(
    lo: f64,
    hi: f64,
    pieces: usize,
    rtol: f64,
    atol: f64,
    max_evaluations: usize,
    f: &dyn Fn(f64) -> Sample,
    bound: &PieceBound,
) -> Maximum {
    let mut best = Maximum {
        at: lo,
        value: f64::NEG_INFINITY,
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        evaluations: 0,
        status: MaxStatus::Bounded,
    };
    let sample = |w: f64, best: &mut Maximum| {
        let s = f(w);
        best.evaluations += 1;
        if s.value > best.value && s.value.is_finite() {
            best.value = s.value;
            best.at = w;
            best.lower = s.value - s.error;
        }
        (w, s)
    };
    let piece = |a: (f64, Sample), b: (f64, Sample)| {
        let finite = |s: &Sample| s.value.is_finite() && s.error.is_finite();
        let upper = match bound(&a, &b) {
            Some(v) if finite(&a.1) && finite(&b.1) && !v.is_nan() => v,
            _ => f64::INFINITY,
        };
        Piece {
            upper,
            lo: a,
            hi: b,
        }
    };
    let n = pieces.max(1);
    let ends: Vec<(f64, Sample)> = (0..=n)
        .map(|k| {
            let w = if k == n {
                hi
            } else {
                lo + (hi - lo) * (k as f64 / n as f64)
            };
            sample(w, &mut best)
        })
        .collect();
    let mut heap: BinaryHeap<Piece> = ends.windows(2).map(|e| piece(e[0], e[1])).collect();
    while let Some(top) = heap.pop() {
        let goal = best.value + rtol * best.value.abs() + atol;
        if top.upper <= goal {
            best.upper = top.upper.max(best.value);
            best.status = MaxStatus::Verified;
            return best;
        }
        let c = 0.5 * (top.lo.0 + top.hi.0);
        if best.evaluations >= max_evaluations || c <= top.lo.0 || c >= top.hi.0 {
            best.upper = top.upper;
            return best;
        }
        let mid = sample(c, &mut best);
        heap.push(piece(top.lo, mid));
        heap.push(piece(mid, top.hi));
    }
    best.upper = best.value;
    best.status = MaxStatus::Verified;
    best
}

/// Piyavskii's bound on a piece for a Lipschitz constant `lipschitz`:
/// `(f_a + f_b) / 2 + L (b - a) / 2`, the samples' errors included, rounded up.
pub fn lipschitz_bound(a: &(f64, Sample), b: &(f64, Sample), lipschitz: f64) -> f64 {
    use crate::interval::rounding::{add_up, mul_up, up};
    let fa = add_up(a.1.value, a.1.error);
    let fb = add_up(b.1.value, b.1.error);
    add_up(
        up(0.5 * add_up(fa, fb)),
        mul_up(lipschitz, up(0.5 * up(b.0 - a.0))),
    )
}

/// The upper bound `max(f_a, f_b) + M2 (b - a)^2 / 8` of a piece for a supremum of functions
/// whose second derivatives are at most `curvature` (`sigma_max(G) = sup_{u, x} Re(u* G x)`),
/// rounded up.
pub fn curvature_bound(a: &(f64, Sample), b: &(f64, Sample), curvature: f64) -> f64 {
    use crate::interval::rounding::{add_up, mul_up, up};
    let fa = add_up(a.1.value, a.1.error);
    let fb = add_up(b.1.value, b.1.error);
    let width = up(b.0 - a.0);
    add_up(
        fa.max(fb),
        mul_up(curvature, up(mul_up(width, width) / 8.0)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `sin` on `[0, 3]`: the maximum 1 at `pi / 2`, `|sin'| <= 1`.
    #[test]
    fn the_maximum_of_sine_is_one_at_half_pi() {
        let m = maximise(
            0.0,
            3.0,
            8,
            1e-10,
            0.0,
            1_000_000,
            &|w| Sample {
                value: w.sin(),
                error: 1e-16,
                aux: 0.0,
            },
            &|a, b| Some(lipschitz_bound(a, b, 1.0)),
        );
        assert_eq!(m.status, MaxStatus::Verified);
        assert!((m.value - 1.0).abs() <= 1e-10 && m.upper >= 1.0 && m.upper <= 1.0 + 2e-10);
        assert!(
            (m.at - std::f64::consts::FRAC_PI_2).abs() <= 2e-5,
            "{}",
            m.at
        );
    }
}
