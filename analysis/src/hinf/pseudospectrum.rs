//! The pseudospectral abscissa (`docs/theory.md` 17.8): with weights `w_i` on the terms `A_i`,
//! the epsilon-pseudospectrum is the set of `s` that some perturbation `||dA_i|| <= eps w_i`
//! makes a root, `sigma_min(M(s)) <= eps W(Re s)`, `W(x) = sum_i w_i e^{-x h_i}` (Michiels,
//! Green and Wagenknecht), and its abscissa is the rightmost real part in it: how far right
//! the roots can move under such perturbations. `f(x) = min_w sigma_min(M(x + i w)) / W(x)`
//! (the distance to instability is `f(0)`) is evaluated with proved bounds on vertical lines,
//! and the abscissa bracketed: a line where `f <= eps` is proved holds a point of the set, and
//! an interval `[a, b]` is proved free of it by `sigma_min(M(x + i w)) >= sigma_min(M(a + i w)) -
//! L (x - a)`, `L = 1 + sum_i h_i ||A_i|| e^{-a h_i}`, and `W(x) <= W(a)`.

use super::norm::{HinfError, HinfSettings, HinfStatus, check_weights, retarded_only, stability};
use super::sigma_min::min_sigma;
use super::system::{IoSystem, frobenius_up};
use crate::interval::rounding::{U, add_up, down, mul_up, up};
use crate::quasipoly::decay_up;
use crate::record::Verdict;
use serde::{Deserialize, Serialize};

/// The bracket's relative width at which the abscissa is `verified`.
pub const ABSCISSA_TOLERANCE: f64 = 1e-8;

/// The inner minimisations' first, coarse tolerance: most lines are decided by it.
const COARSE: f64 = 1e-3;

/// Their finer tolerance, where the coarse one does not decide (then `rtol` itself): a
/// Lipschitz bound on a minimum's smooth bottom needs pieces of width `rtol sigma / L`, so each
/// step down costs much and is taken only near the abscissa.
const FINE: f64 = 1e-7;

/// The epsilon-pseudospectral abscissa of a system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PseudospectralAbscissa {
    /// The perturbation size `eps`.
    pub epsilon: f64,
    /// A real part proved to hold a point of the pseudospectrum: the abscissa is at least this.
    pub abscissa: f64,
    /// The imaginary part of that point (`>= 0`; its conjugate is in the set too).
    pub frequency: f64,
    /// Proved: no point of the pseudospectrum has a larger real part.
    pub upper: f64,
    /// The unperturbed spectral abscissa (the stability check's).
    pub spectral_abscissa: Option<f64>,
    /// Frequencies sampled, over all vertical lines.
    pub evaluations: usize,
    /// `verified` when `upper - abscissa <= ABSCISSA_TOLERANCE max(1, |abscissa|)` (the
    /// minimisations along each line to `rtol`); `bounded` when the
    /// budget ended first (both ends still proved); `not_certified` when the stability check
    /// was not verified.
    pub status: HinfStatus,
}

/// The epsilon-pseudospectral abscissa of `sys` for weights on its `A` terms (`None`: all 1),
/// `eps` in `[1e-12, 1e6]` (`docs/theory.md` 17.8). Tolerance: the bracket `[abscissa, upper]`
/// is proved; `verified` when its width is at most [`ABSCISSA_TOLERANCE`]` max(1, |abscissa|)`.
pub fn pseudospectral_abscissa(
    sys: &IoSystem,
    epsilon: f64,
    weights: Option<&[f64]>,
    settings: &HinfSettings,
) -> Result<PseudospectralAbscissa, HinfError> {
    settings.validate()?;
    crate::check::within(
        "epsilon",
        epsilon,
        crate::check::Range { lo: 1e-12, hi: 1e6 },
    )?;
    retarded_only(sys, "the pseudospectral abscissa")?;
    let weights = check_weights(sys, weights)?;
    let stab = stability(sys, settings)?;
    let verified = stab.status.is(Verdict::Verified);
    let sa = stab.spectral_abscissa.unwrap_or(-1.0);
    let delays: Vec<f64> = sys.a.terms.iter().map(|t| t.0).collect();
    // W(x) from above and below, and the x-Lipschitz constant L(x), each rounded outward
    let weight = |x: f64, upward: bool| {
        weights.iter().zip(&delays).fold(0.0, |acc, (w, h)| {
            let e = if upward {
                decay_up(*h, x)
            } else if *h == 0.0 {
                1.0
            } else {
                down(down((-x * h).exp()) * (1.0 - 16.0 * f64::EPSILON - 2.0 * U * (x * h).abs()))
            };
            if upward {
                add_up(acc, mul_up(*w, e))
            } else {
                down(acc + down(w * e))
            }
        })
    };
    let lipschitz = |x: f64| {
        sys.a.terms.iter().fold(1.0, |acc, (h, a)| {
            add_up(acc, mul_up(mul_up(*h, frobenius_up(a)), decay_up(*h, x)))
        })
    };
    // right of x_big nothing: sigma_min >= x - sum ||A_i|| > eps sum w_i >= eps W(x), x >= 0
    let total = weights.iter().fold(0.0, |acc, w| add_up(acc, *w));
    let x_big = up(add_up(sys.a.norm, mul_up(epsilon, total)).max(0.0) + 1.0);
    let tol = |x: f64| ABSCISSA_TOLERANCE * x.abs().max(1.0);
    let mut evaluations = 0;
    // a line is decided by the coarse bounds where it is far from the threshold, else refined:
    // `include` when `hi <= eps W` proves a point, `exclude` when `lo` clears the threshold by
    // the slope over the interval to the right
    let mut probe = |x: f64, right: f64| {
        let include = |hi: f64| hi <= epsilon * weight(x, false);
        let exclude =
            |lo: f64| down(lo - mul_up(lipschitz(x), up(right - x))) > epsilon * weight(x, true);
        let mut last = (false, false, 0.0);
        for rtol in [COARSE, FINE, settings.rtol] {
            let m = min_sigma(sys, x, rtol.max(settings.rtol), settings.max_evaluations);
            evaluations += m.evaluations;
            last = (include(-m.lower), exclude((-m.upper).max(0.0)), m.at);
            if last.0 || last.1 {
                break;
            }
        }
        last
    };
    // the rightmost root is in the set (sigma_min = 0 there) when its line proves it
    let mut lower: Option<(f64, f64)> = None;
    if let (true, _, at0) = probe(sa, sa) {
        lower = Some((sa, at0));
    }
    let mut hi = x_big;
    let floor = sa - 1.0;
    let mut width = (hi - sa).max(1.0) / 8.0;
    for _ in 0..400 {
        if let Some((l, _)) = lower
            && hi - l <= tol(l)
        {
            break;
        }
        let from = lower.map_or(floor, |(l, _)| l);
        let a = (hi - width).max(from);
        if width < tol(a) / 4.0 || a >= hi {
            break;
        }
        match probe(a, hi) {
            (true, _, at) => {
                lower = Some((a, at));
                width = 0.5 * (hi - a);
            }
            (_, true, _) => {
                hi = a;
                width *= 2.0;
            }
            _ => width *= 0.5,
        }
    }
    // no line proved to meet the set (eps below the rounding at the root): nothing is claimed
    let status = match lower {
        _ if !verified || lower.is_none() => HinfStatus::NotCertified,
        Some((l, _)) if hi - l <= tol(l) => HinfStatus::Verified,
        _ => HinfStatus::Bounded,
    };
    let (abscissa, frequency) = lower.unwrap_or((sa, 0.0));
    Ok(PseudospectralAbscissa {
        epsilon,
        abscissa,
        frequency,
        upper: hi,
        spectral_abscissa: stab.spectral_abscissa,
        evaluations,
        status,
    })
}
