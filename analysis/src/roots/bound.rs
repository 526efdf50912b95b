//! Regions that provably hold every root with `Re s >= sigma` (retarded quasipolynomials), and
//! the strip of the neutral root chains.
//!
//! Write `q(s) = e^{-tau_0 s} (P_0(s) + sum_{j>=1} P_j(s) e^{-(tau_j - tau_0) s})` with `P_0` of
//! degree `n` and leading coefficient `p_n`. If `Re s >= sigma` then
//! `|e^{-(tau_j - tau_0) s}| <= e^{-(tau_j - tau_0) sigma}`, so at a root
//! `|p_n| |s|^n gamma <= sum_k B_k |s|^k` with `B_k` the sums of `|coefficients|` of degree `k` below
//! `n` (weighted by those exponentials) and `gamma = 1` for a retarded `q` (for a neutral one,
//! `gamma = 1 - sum |c_j| e^{-delta_j sigma}` from the difference operator, positive right of
//! the neutral strip; for commensurate neutral delays the larger of that and the exact
//! operator's bound of [`super::commensurate`], positive right of the exact chains). The unique
//! positive root `R` of `|p_n| gamma r^n = sum_k B_k r^k` bounds `|s|`.

use crate::interval::rounding::{add_up, down, exp_up, inflate, mul_up, up};
use crate::quasipoly::{Kind, Quasipolynomial};

/// `R(sigma)`: every root with `Re s >= sigma` has `|s| <= R(sigma)`; `None` if no such bound
/// exists (an advanced `q`, or a neutral one with `sigma` inside or left of its strip).
pub(crate) fn modulus_bound(q: &Quasipolynomial, sigma: f64) -> Option<f64> {
    let terms = q.terms();
    let n = q.degree();
    let tau0 = terms[0].delay;
    // upper bounds of the weights e^{-(tau - tau0) sigma} (the difference rounds once: both
    // of its neighbours are tried), theory 16.2
    let weight = |tau: f64| {
        let d = tau - tau0;
        exp_up(up((-down(d) * sigma).max(-up(d) * sigma)))
    };
    let kind = q.kind();
    if kind == Kind::Advanced {
        return None;
    }
    // with coefficient radii: the leading coefficient's lower bound, the others' upper
    // bounds (theory 16.9)
    let lead = q.leading_lower();
    // for commensurate neutral delays, |D| is bounded below down to the exact chains
    let exact = super::commensurate::Commensurate::of(q).and_then(|c| c.lower_bound(sigma));
    let gamma = match kind {
        Kind::Neutral => {
            let d = q.difference_operator()?;
            // |c_j| (a quotient, one rounding) and its weight, summed upward
            let sum = d.delays[1..]
                .iter()
                .enumerate()
                .map(|(j, &delta)| inflate(d.magnitude(j + 1), 1) * exp_up(up(-delta * sigma)))
                .sum::<f64>();
            down(1.0 - inflate(sum, 2 * d.delays.len() + 2))
        }
        _ => 1.0,
    };
    let lead_gamma = down(lead * gamma.max(0.0)).max(exact.unwrap_or(0.0));
    if lead_gamma <= 0.0 || !lead_gamma.is_finite() {
        return None;
    }
    // B_k for k < n, rounded up
    let mut b = vec![0.0; n];
    for (t, magnitudes) in terms.iter().zip(q.magnitudes()) {
        let w = weight(t.delay);
        for (k, c) in magnitudes.iter().enumerate().take(n) {
            b[k] += c * w;
        }
    }
    let b: Vec<f64> = b.iter().map(|&x| inflate(x, 2 * terms.len() + 2)).collect();
    if n == 0 {
        // a nonzero constant principal term dominates: there is a root only if gamma fails
        return Some(0.0);
    }
    let f =
        |r: f64| lead_gamma * r.powi(n as i32) - b.iter().rev().fold(0.0, |acc, bk| acc * r + bk);
    // Cauchy's bound brackets the root: r = max(1, sum B_k / (|p_n| gamma))
    let hi0 = (b.iter().sum::<f64>() / lead_gamma).max(1.0);
    if !hi0.is_finite() {
        return None;
    }
    let (mut lo, mut hi) = (0.0, hi0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    // The bound must hold for the exact R: |p_n| gamma - sum_k B_k r^{k - n} increases with r,
    // so a proved positive value at r proves no root beyond it. Proved with directed rounding,
    // from the bisection's end, moved out until it holds.
    let holds = |r: f64| {
        let mut power = 1.0; // r^{k - n}, k from n - 1 down, rounded up
        let mut sum = 0.0;
        let inv = up(1.0 / r);
        for bk in b.iter().rev() {
            power = mul_up(power, inv);
            sum = add_up(sum, mul_up(*bk, power));
        }
        sum < lead_gamma
    };
    let mut r = up(hi * (1.0 + 1e-12));
    for _ in 0..60 {
        if holds(r) {
            return Some(r);
        }
        r = up(r * (1.0 + 1e-9));
    }
    None
}

/// The strip `[alpha, beta]` of real parts in which the root chains of a neutral `q`
/// accumulate: the zeros of the difference operator `D(s) = 1 + sum_j c_j e^{-delta_j s}` have
/// `alpha <= Re s <= beta`, where `beta` solves `sum_j |c_j| e^{-delta_j x} = 1` and `alpha` solves
/// `|c_J| e^{-delta_J x} = 1 + sum_{j<J} |c_j| e^{-delta_j x}` for the largest delay `delta_J`.
/// `None` for a quasipolynomial that is not neutral.
pub(crate) fn neutral_strip(q: &Quasipolynomial) -> Option<[f64; 2]> {
    let d = q.difference_operator()?;
    // upper bounds of |c_j| (with coefficient radii, theory 16.9)
    let pairs: Vec<(f64, f64)> = d.delays[1..]
        .iter()
        .enumerate()
        .map(|(j, &delta)| (delta, d.magnitude(j + 1)))
        .filter(|&(_, c)| c > 0.0)
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let right = |x: f64| {
        pairs
            .iter()
            .map(|&(dl, c)| c * (-dl * x).exp())
            .sum::<f64>()
            - 1.0
    };
    // the largest delay's coefficient from below: |c_J| - r_J
    let (dj, cj) = pairs[pairs.len() - 1];
    let cj = match d.radii.last() {
        Some(&r) => down(d.coefs[d.coefs.len() - 1].abs() - r).max(0.0),
        None => cj,
    };
    let left = |x: f64| {
        cj * (-dj * x).exp()
            - 1.0
            - pairs[..pairs.len() - 1]
                .iter()
                .map(|&(dl, c)| c * (-dl * x).exp())
                .sum::<f64>()
    };
    // both functions are monotone decreasing in x (left: after dividing by e^{-dj x}); bisect
    let solve = bisect_decreasing;
    let (_, beta) = solve(&right)?;
    let (alpha, _) = solve(&left)?;
    Some([alpha, beta])
}

/// The sign change `[lo, hi]` (to rounding) of a decreasing function, by bisection from
/// `[-1, 1]` widened by doubling up to `1e12`; `None` if it has none there.
pub(crate) fn bisect_decreasing(f: &dyn Fn(f64) -> f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (-1.0, 1.0);
    while f(lo) <= 0.0 {
        lo *= 2.0;
        if lo < -1e12 {
            return None;
        }
    }
    while f(hi) > 0.0 {
        hi *= 2.0;
        if hi > 1e12 {
            return None;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    #[test]
    fn dr_bound_holds_its_roots() {
        // roots.json: the DR at wd = 13.823 has a root at -288 + 336 i
        let q = Quasipolynomial::new(
            vec![0.0, 0.012],
            vec![
                vec![191.080_064_481_461_6, 13.823_171_288_870_784, 1.0],
                vec![31.545_385_253_198_823, -13.633_492_274_905_626],
            ],
        )
        .unwrap();
        let r = modulus_bound(&q, -300.0).unwrap();
        let root = Complex64::new(-287.999_260_798_262, 335.899_789_325_182_2);
        assert!(root.norm() <= r && r < 1000.0, "R = {r}");
        assert!(modulus_bound(&q, 0.0).unwrap() >= 13.823);
    }

    #[test]
    fn neutral_strip_of_a_single_delay_is_a_line() {
        // s + 0.5 s e^{-s} + 1: D = 1 + 0.5 e^{-s}, zeros on Re s = ln(0.5)
        let q = Quasipolynomial::new(vec![0.0, 1.0], vec![vec![1.0, 1.0], vec![0.0, 0.5]]).unwrap();
        let [a, b] = neutral_strip(&q).unwrap();
        assert!((a - 0.5f64.ln()).abs() < 1e-9 && (b - 0.5f64.ln()).abs() < 1e-9);
        assert!(modulus_bound(&q, -1.0).is_none());
        assert!(modulus_bound(&q, 0.0).is_some());
    }
}
