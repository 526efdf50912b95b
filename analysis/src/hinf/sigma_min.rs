//! `min_w sigma_min(M(x + i w))` along a vertical line, with proved bounds (`docs/theory.md`
//! 17.4, 17.8): the distance to instability's minimisation (`x = 0`) and the pseudospectral
//! abscissa's on every line.

use super::maximise::{Maximum, Sample, curvature_bound, lipschitz_bound, maximise};
use super::system::{Delayed, IoSystem, frobenius_up, frobenius_up_c};
use crate::interval::rounding::{U, add_up, gamma, mul_up, up};
use ndarray::Array2;

/// The terms of `M(x + i w)` as the characteristic matrix `i w I - A_x(i w)` of the shifted
/// system `A_x`: `A0 - x I` and `A_i e^{-x h_i}`, with a bound on what forming them rounded.
fn shifted(sys: &IoSystem, x: f64) -> (IoSystem, f64) {
    if x == 0.0 {
        return (sys.clone(), 0.0);
    }
    let n = sys.n;
    let mut terms: Vec<(f64, Array2<f64>)> = Vec::with_capacity(sys.a.terms.len() + 1);
    let mut err = 0.0;
    let mut shifted_diagonal = false;
    for (h, a) in &sys.a.terms {
        if *h == 0.0 && !shifted_diagonal {
            let mut m = a.clone();
            for i in 0..n {
                m[[i, i]] -= x;
            }
            err = add_up(err, mul_up(U, frobenius_up(&m)));
            terms.push((0.0, m));
            shifted_diagonal = true;
        } else if *h == 0.0 {
            terms.push((0.0, a.clone()));
        } else {
            // e^{-x h} from libm (12 eps) and its exponent's rounding, then one product
            let c = (-x * h).exp();
            let eta = 13.0 * f64::EPSILON + 2.0 * U * (x * h).abs();
            let m = a.mapv(|v| v * c);
            err = add_up(err, mul_up(up(eta + U), frobenius_up(&m)));
            terms.push((*h, m));
        }
    }
    if !shifted_diagonal {
        terms.push((0.0, Array2::from_diag_elem(n, -x)));
    }
    let sys_x = IoSystem {
        a: Delayed::new(terms),
        ..sys.clone()
    };
    (sys_x, err)
}

/// The maximum of `-sigma_min(M(x + i w))` over `w >= 0` to `rtol` (`docs/theory.md` 17.4,
/// 17.8): its `upper` and `lower` are proved bounds of `-min_w sigma_min`, `lower` attained at
/// `at`.
pub(super) fn min_sigma(sys: &IoSystem, x: f64, rtol: f64, max_evaluations: usize) -> Maximum {
    let (sys_x, shift_err) = shifted(sys, x);
    let n = sys.n;
    let sample = |w: f64| {
        let (mat, err) = sys_x.characteristic(w);
        let fro = frobenius_up_c(&mat);
        let s = mat
            .singular_values()
            .ok()
            .and_then(|v| v.last().copied())
            .unwrap_or(0.0);
        Sample {
            value: -s,
            error: add_up(add_up(err, mul_up(gamma(64 * n), fro)), shift_err),
            aux: 0.0,
        }
    };
    // sigma_min(i w I - A_x) >= w - ||A_x||: beyond ||A_x|| + sigma(0) + 1 the minimum is not
    let at0 = -sample(0.0).value;
    let w_max = add_up(add_up(sys_x.a.norm, at0), 1.0);
    let longest = sys_x.a.terms.iter().map(|t| t.0).fold(0.0, f64::max);
    let pieces = ((w_max * longest / 0.5).ceil() as usize).clamp(64, 100_000);
    // on a piece, sigma_min >= -(Piyavskii's bound of -sigma_min); where that is positive,
    // sigma_min = inf_u |M u| is an infimum of functions with second derivative at most
    // ||M'||^2 / sigma + ||M''|| (|M u| = sqrt(q): (sqrt q)'' <= q'' / (2 sqrt q)), so its chord
    // less that curvature bounds it from below: quadratic, not linear, in the piece's width
    let (slope, curvature) = (sys_x.resolvent_slope(0.0), sys_x.a.curvature);
    let bound = |a: &(f64, Sample), b: &(f64, Sample)| {
        let lip = lipschitz_bound(a, b, slope);
        let sigma_low = -lip;
        if sigma_low > 0.0 {
            let k = add_up(up(mul_up(slope, slope) / sigma_low), curvature);
            Some(curvature_bound(a, b, k).min(lip))
        } else {
            Some(lip)
        }
    };
    maximise(
        0.0,
        w_max,
        pieces,
        rtol,
        0.0,
        max_evaluations,
        &sample,
        &bound,
    )
}
