//! The difference operator of a neutral quasipolynomial whose neutral delays are commensurate
//! (`docs/theory.md` 16.8): exact chains and a bound on `|D|` right of them.
//!
//! When every delay of the principal-degree terms is an integer multiple `n_j h` of one base
//! `h` (measured from the principal term), the scaled difference operator is a polynomial in
//! `w = e^{-h s}`: `D(s) = sum_j a_j e^{-n_j h s} = P(w)`, `a_j` the terms' leading
//! coefficients. Its zeros are the lines `Re s = -ln|w_k| / h` over the roots `w_k` of `P`:
//! the chains of the exact delays lie on those lines, not anywhere in the strip of
//! [`super::bound::neutral_strip`], which bounds them for every perturbation of the delays.
//! Right of the rightmost line, `|w| <= rho = e^{-h sigma} < min |w_k|`, and
//! `|P(w)| >= |a_N| prod_k (|w_k| - rho)`: the root finder's bound on `|s|` (17) then holds
//! down to the chains of the exact delays. The roots `w_k` come with the Gerschgorin discs of
//! [`crate::aberth`], whose values are enclosed, so the bound is a proof.

use crate::aberth::{AberthStatus, MonicPolynomial, aberth, circle_start};
use crate::interval::Ball;
use crate::interval::rounding::{down, exp_up, modulus_down, up};
use crate::quasipoly::{Kind, Quasipolynomial};
use num_complex::Complex64;

/// The most multiples of the base a commensurate operator may span (the polynomial's degree).
const MAX_POWER: usize = 64;

/// `P(w) = sum_k p_k w^k` with exact coefficients, known by its enclosed values.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Commensurate {
    /// The base delay `h`.
    pub base: f64,
    /// `p_k`, ascending, `p_0 != 0` (the principal term), the last nonzero.
    coefs: Vec<f64>,
    /// Discs holding every root `w_k` (one per root, each a cluster of one).
    discs: Vec<(Complex64, f64)>,
}

impl Commensurate {
    /// The commensurate form of `q`'s difference operator, if `q` is neutral, its principal
    /// terms' delays are exact integer multiples of one base (the smallest relative delay
    /// divided by 1 to 8), the multiples at most [`MAX_POWER`], each multiple carried by one
    /// term, and the roots of `P` separated into discs (else `None`: the strip's bound is used).
    pub fn of(q: &Quasipolynomial) -> Option<Self> {
        // exact chains need exact coefficients (theory 16.9)
        if q.kind() != Kind::Neutral || !q.is_exact() {
            return None;
        }
        let n = q.degree();
        let terms = q.terms();
        let tau0 = terms[0].delay;
        // the relative delays, which must be exact differences
        let principal: Vec<(f64, f64)> = terms
            .iter()
            .filter(|t| t.degree() == n)
            .map(|t| exact_difference(t.delay, tau0).map(|d| (d, t.leading())))
            .collect::<Option<_>>()?;
        let delays: Vec<f64> = principal.iter().map(|p| p.0).collect();
        let (base, multiples) = common_base(&delays)?;
        let mut coefs = vec![0.0; MAX_POWER + 1];
        for (&m, &(_, a)) in multiples.iter().zip(&principal) {
            let slot = &mut coefs[m];
            if *slot != 0.0 {
                return None;
            }
            *slot = a;
        }
        while coefs.last() == Some(&0.0) {
            coefs.pop();
        }
        Self::with_roots(base, coefs)
    }

    /// The polynomial with its root discs, when Aberth's iteration encloses them separately.
    fn with_roots(base: f64, coefs: Vec<f64>) -> Option<Self> {
        let degree = coefs.len() - 1;
        let monic = Monic { coefs: &coefs };
        // Cauchy's bound on the roots' moduli sets the starting circle's radius
        let lead = coefs[degree].abs();
        let radius = coefs[..degree]
            .iter()
            .map(|c| c.abs() / lead)
            .fold(0.0, f64::max)
            + 1.0;
        let found = aberth(&monic, &circle_start(degree, 0.5 * radius));
        if found.status != AberthStatus::Enclosed || found.discs.iter().any(|d| d.cluster != 1) {
            return None;
        }
        let discs: Vec<(Complex64, f64)> = found.discs.iter().map(|d| (d.z, d.radius)).collect();
        // every root away from 0 (P(0) = p_0 != 0)
        if discs
            .iter()
            .any(|(z, r)| modulus_down(z.re, z.im) <= *r || !r.is_finite())
        {
            return None;
        }
        Some(Self { base, coefs, discs })
    }

    /// The real parts `-ln|w_k| / h` of the chains of the exact delays, ascending (each to
    /// the disc's radius relative).
    pub fn chain_abscissas(&self) -> Vec<f64> {
        let mut c: Vec<f64> = self
            .discs
            .iter()
            .map(|(z, _)| -z.norm().ln() / self.base)
            .collect();
        c.sort_by(f64::total_cmp);
        c.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs().max(1.0));
        c
    }

    /// A lower bound of `|D(s)| = |sum_j a_j e^{-n_j h s}|` over `Re s >= sigma`, positive right
    /// of every chain (`None` on or left of the rightmost one, or where the bound is lost to
    /// rounding).
    pub fn lower_bound(&self, sigma: f64) -> Option<f64> {
        // |w| <= rho = e^{-h sigma}, rounded up
        let rho = exp_up(up(-sigma * self.base).max(down(-sigma * self.base)));
        let mut bound = self.coefs[self.coefs.len() - 1].abs();
        for (z, r) in &self.discs {
            let gap = down(down(modulus_down(z.re, z.im) - r) - rho);
            if gap <= 0.0 {
                return None;
            }
            bound = down(bound * gap);
        }
        (bound > 0.0 && bound.is_finite()).then_some(bound)
    }
}

/// A base `h` of which every delay of `delays` (`>= 0`, one positive at least) is an exact
/// integer multiple `n_j h`, `n_j <= 64`, with the multiples: `h` is the smallest positive delay
/// divided by 1 to 8, each product checked by a fused multiply-add (zero only for an exact
/// product). `None` when there is none.
pub(crate) fn common_base(delays: &[f64]) -> Option<(f64, Vec<usize>)> {
    let smallest = delays
        .iter()
        .copied()
        .filter(|&d| d > 0.0)
        .fold(f64::INFINITY, f64::min);
    if !smallest.is_finite() {
        return None;
    }
    (1..=8).find_map(|k| {
        let base = smallest / k as f64;
        if (k as f64).mul_add(base, -smallest) != 0.0 {
            return None;
        }
        delays
            .iter()
            .map(|&delta| {
                let m = (delta / base).round();
                ((0.0..=MAX_POWER as f64).contains(&m) && m.mul_add(base, -delta) == 0.0)
                    .then_some(m as usize)
            })
            .collect::<Option<Vec<usize>>>()
            .map(|multiples| (base, multiples))
    })
}

/// `a - b` when the floating-point difference is exact (its rounding error, by Knuth's
/// TwoSum, is zero).
fn exact_difference(a: f64, b: f64) -> Option<f64> {
    let d = a - b;
    let bv = d - a;
    let av = d - bv;
    let err = (a - av) + (-b - bv);
    (err == 0.0 && d.is_finite()).then_some(d)
}

/// `P / p_N` as a monic polynomial, its values enclosed.
struct Monic<'a> {
    coefs: &'a [f64],
}

impl MonicPolynomial for Monic<'_> {
    fn degree(&self) -> usize {
        self.coefs.len() - 1
    }

    fn eval(&self, z: Complex64) -> (Complex64, Complex64) {
        let lead = self.coefs[self.coefs.len() - 1];
        let (mut v, mut d) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
        for &c in self.coefs.iter().rev() {
            d = d * z + v;
            v = v * z + c;
        }
        (v / lead, d / lead)
    }

    /// Horner's rule on discs, then the division by the exact leading coefficient.
    fn eval_bounded(&self, z: Complex64) -> (Complex64, Complex64, f64) {
        let lead = self.coefs[self.coefs.len() - 1];
        let point = Ball::point(z);
        let mut v = Ball::zero();
        for &c in self.coefs.iter().rev() {
            v = v * point + Ball::real(c);
        }
        let v = v.divide_by(lead);
        (v.mid, self.eval(z).1, v.rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// TDS-CONTROL's example 2.6 with tau2 = 2: `D = 1 - 0.75 e^{-s} + 0.5 e^{-2s}`, roots
    /// `w = 0.75 +- i sqrt(1.4375)` of modulus `sqrt 2`: both chains on `Re s = -ln(2) / 2`.
    #[test]
    fn example_2_6_has_its_chains_on_one_line() {
        let q = Quasipolynomial::new(
            vec![0.0, 1.0, 2.0],
            vec![vec![-0.25, 1.0], vec![1.0 / 3.0, -0.75], vec![0.0, 0.5]],
        )
        .unwrap();
        let c = Commensurate::of(&q).unwrap();
        assert_eq!(c.base.to_bits(), 1f64.to_bits());
        let chains = c.chain_abscissas();
        assert_eq!(chains.len(), 1, "{chains:?}");
        assert!((chains[0] + 0.5 * 2f64.ln()).abs() <= 1e-14);
        // |D| >= 0.5 (sqrt 2 - e^{-sigma})^2 right of the line, none on it
        let sigma: f64 = -0.3;
        let exact = 0.5 * (2f64.sqrt() - (-sigma).exp()).powi(2);
        let b = c.lower_bound(sigma).unwrap();
        assert!(b <= exact && b >= exact * (1.0 - 1e-12), "{b} vs {exact}");
        assert!(c.lower_bound(-0.35).is_none());
    }

    /// Delays 0.5 and 0.75 share the base 0.25; 0.1 and 0.3 have none that is exact in
    /// floating point (3 x 0.1 != 0.3), so the strip's bound is used.
    #[test]
    fn bases_are_exact_multiples_only() {
        let q = Quasipolynomial::new(
            vec![0.0, 0.5, 0.75],
            vec![vec![1.0, 1.0], vec![0.0, 0.2], vec![0.0, 0.1]],
        )
        .unwrap();
        assert_eq!(
            Commensurate::of(&q).unwrap().base.to_bits(),
            0.25f64.to_bits()
        );
        let q = Quasipolynomial::new(
            vec![0.0, 0.1, 0.3],
            vec![vec![1.0, 1.0], vec![0.0, 0.2], vec![0.0, 0.1]],
        )
        .unwrap();
        assert!(Commensurate::of(&q).is_none());
    }
}
