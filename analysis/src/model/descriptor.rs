//! Delay-differential-algebraic (descriptor) systems, in TDS-CONTROL's sign as [`Tds`]:
//! `E x'(t) + sum_k H_k x'(t - g_k) = A0 x(t) + sum_j A_j x(t - tau_j)` with a singular `E`
//! (`docs/theory.md` 12.9), a plant-controller interconnection written as it is built, without
//! eliminating the algebraic equations by hand.
//!
//! Their roots are the zeros of `det M(s)`, `M(s) = s E + s sum_k H_k e^{-s g_k} - A0 - sum_j
//! A_j e^{-s tau_j}`. For the sizes such files have, the determinant is expanded into a
//! quasipolynomial: every entry is a polynomial in `s` and in `z_i = e^{-s h_i}` (the distinct
//! delays), kept under exact integer keys, and the Laplace expansion over column subsets
//! multiplies and adds their coefficients in ball arithmetic whose rounding is exact where the
//! operation was (error-free transformations), so integer and dyadic data expand exactly and
//! other data carry proved radii ([`Quasipolynomial::with_radii`], theory 16.9). A monomial
//! `z^k` is the delay `sum_i k_i h_i`; where that sum is not exact in floating point the
//! expansion says so ([`Expansion::inexact_delay`]) and no count is claimed as proved.

use super::{SystemError, Tds};
use crate::interval::rounding::up;
use crate::quasipoly::{QuasipolyError, Quasipolynomial};
use ndarray::Array2;
use std::collections::BTreeMap;

/// The most states of a descriptor system (its determinant is expanded: `n 2^n` products).
pub const MAX_DESCRIPTOR_STATES: usize = 10;

/// The most distinct delays of a descriptor system.
pub const MAX_DESCRIPTOR_DELAYS: usize = 4;

/// A descriptor system: `E` and the terms of a [`Tds`] (`A0`, `(tau_j, A_j)`, `(g_k, H_k)`).
#[derive(Debug, Clone, PartialEq)]
pub struct Descriptor {
    /// `E`, `n x n`, possibly singular.
    pub e: Array2<f64>,
    /// The terms on the right-hand side (its input `b` is unused).
    pub terms: Tds,
}

/// The characteristic quasipolynomial of a descriptor system, with what its certificate covers.
#[derive(Debug, Clone, PartialEq)]
pub struct Expansion {
    /// `det M(s)`, coefficients with proved radii where the expansion rounded.
    pub quasipolynomial: Quasipolynomial,
    /// A monomial's delay `sum_i k_i h_i` that floating point does not represent exactly (the
    /// first one): the roots are those of the quasipolynomial with that delay rounded, not
    /// proved for the system.
    pub inexact_delay: Option<f64>,
}

/// Why a descriptor system cannot be expanded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DescriptorError {
    /// The file's matrices.
    #[error(transparent)]
    System(#[from] SystemError),
    /// `det M(s)` is identically zero (a singular pencil), or its coefficients do not decide its
    /// degree.
    #[error("det(s E - A(s)): {0}")]
    Determinant(#[from] QuasipolyError),
}

/// `a + b` for `a, b >= 0`, rounded up only where the sum rounded (two-sum): zero radii stay
/// zero, so exact data expand exactly.
fn sum_up(a: f64, b: f64) -> f64 {
    let s = a + b;
    let bb = s - a;
    if (a - (s - bb)) + (b - bb) == 0.0 {
        s
    } else {
        up(s)
    }
}

/// `a b` for `a, b >= 0`, rounded up only where the product rounded (an fma).
fn product_up(a: f64, b: f64) -> f64 {
    let p = a * b;
    if a.mul_add(b, -p) == 0.0 && (p != 0.0 || a == 0.0 || b == 0.0) {
        p
    } else {
        up(p)
    }
}

/// A coefficient and a proved bound on its distance to the exact value.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ball1 {
    mid: f64,
    rad: f64,
}

impl Ball1 {
    fn exact(x: f64) -> Self {
        Self { mid: x, rad: 0.0 }
    }

    /// `a b`, the product's rounding error exact (an fma) and added only when not zero.
    fn mul(self, o: Self) -> Self {
        let p = self.mid * o.mid;
        let err = self.mid.mul_add(o.mid, -p).abs();
        // below the normal range the fma's residual is itself rounded: allow a subnormal step
        let underflow = p == 0.0 && self.mid != 0.0 && o.mid != 0.0;
        let tiny = if underflow || p != 0.0 && p.abs() < 1e-290 {
            f64::MIN_POSITIVE
        } else {
            0.0
        };
        let spread = sum_up(
            sum_up(
                product_up(self.rad, o.mid.abs()),
                product_up(o.rad, self.mid.abs()),
            ),
            product_up(self.rad, o.rad),
        );
        Self {
            mid: p,
            rad: sum_up(sum_up(spread, err), tiny),
        }
    }

    /// `a + b`, the sum's rounding error exact (two-sum).
    fn add(self, o: Self) -> Self {
        let s = self.mid + o.mid;
        let bb = s - self.mid;
        let err = ((self.mid - (s - bb)) + (o.mid - bb)).abs();
        Self {
            mid: s,
            rad: sum_up(sum_up(self.rad, o.rad), err),
        }
    }

    fn neg(self) -> Self {
        Self {
            mid: -self.mid,
            rad: self.rad,
        }
    }
}

/// A monomial `s^p z_1^{k_1} ... z_d^{k_d}`: `p` in the low 4 bits, `k_i` 4 bits each above.
type Key = u32;

/// A polynomial in `s` and the `z_i`, its terms in key order (deterministic sums).
type Poly = BTreeMap<Key, Ball1>;

fn key_power(k: Key) -> usize {
    (k & 0xf) as usize
}

fn key_exponent(k: Key, i: usize) -> usize {
    ((k >> (4 * (i + 1))) & 0xf) as usize
}

fn product(a: &Poly, b: &Poly) -> Poly {
    let mut out = Poly::new();
    for (&ka, &ca) in a {
        for (&kb, &cb) in b {
            // the 4-bit fields cannot carry: degrees and exponents stay <= n <= 10
            let c = ca.mul(cb);
            out.entry(ka + kb)
                .and_modify(|x| *x = x.add(c))
                .or_insert(c);
        }
    }
    out
}

fn add_into(acc: &mut Poly, p: &Poly, negate: bool) {
    for (&k, &c) in p {
        let c = if negate { c.neg() } else { c };
        acc.entry(k).and_modify(|x| *x = x.add(c)).or_insert(c);
    }
}

/// The delay `sum_i k_i h_i` of a monomial's key, summed in order, and whether every sum was
/// exact (two-sum).
fn delay_of(key: Key, delays: &[f64]) -> (f64, bool) {
    let (mut tau, mut exact) = (0.0f64, true);
    for (i, &h) in delays.iter().enumerate() {
        for _ in 0..key_exponent(key, i) {
            let s = tau + h;
            let bb = s - tau;
            exact &= (tau - (s - bb)) + (h - bb) == 0.0;
            tau = s;
        }
    }
    (tau, exact)
}

impl Descriptor {
    /// Checks the sizes: at most [`MAX_DESCRIPTOR_STATES`] states, `E` square of the system's
    /// size, at most [`MAX_DESCRIPTOR_DELAYS`] distinct delays.
    pub fn validate(&self) -> Result<(), SystemError> {
        let n = self.terms.dimension();
        if n > MAX_DESCRIPTOR_STATES {
            return Err(SystemError::TooLarge {
                what: "states of a descriptor system (E)",
                got: n,
                limit: MAX_DESCRIPTOR_STATES,
            });
        }
        if self.e.dim() != (n, n) {
            return Err(SystemError::Shape {
                field: "E".into(),
                n,
                got: format!("{} x {}", self.e.nrows(), self.e.ncols()),
            });
        }
        let delays = self.delays();
        if delays.len() > MAX_DESCRIPTOR_DELAYS {
            return Err(SystemError::TooLarge {
                what: "distinct delays of a descriptor system",
                got: delays.len(),
                limit: MAX_DESCRIPTOR_DELAYS,
            });
        }
        Ok(())
    }

    /// The distinct delays, ascending.
    fn delays(&self) -> Vec<f64> {
        let mut d: Vec<f64> = self
            .terms
            .delayed
            .iter()
            .chain(&self.terms.neutral)
            .map(|(h, _)| *h)
            .collect();
        d.sort_by(f64::total_cmp);
        d.dedup();
        d
    }

    /// `det M(s)` expanded (validated first): the quasipolynomial with its coefficients' radii,
    /// and whether every monomial's delay is exact.
    pub fn characteristic(&self) -> Result<Expansion, DescriptorError> {
        self.validate()?;
        let n = self.terms.dimension();
        let delays = self.delays();
        let z = |h: f64| -> Key {
            let i = delays
                .iter()
                .position(|d| d.to_bits() == h.to_bits())
                .expect("a listed delay");
            1 << (4 * (i + 1))
        };
        // the entries of M(s)
        let mut m: Vec<Vec<Poly>> = vec![vec![Poly::new(); n]; n];
        let mut put = |i: usize, j: usize, key: Key, x: f64| {
            if x != 0.0 {
                let c = Ball1::exact(x);
                m[i][j]
                    .entry(key)
                    .and_modify(|v| *v = v.add(c))
                    .or_insert(c);
            }
        };
        for i in 0..n {
            for j in 0..n {
                put(i, j, 1, self.e[[i, j]]);
                put(i, j, 0, -self.terms.a0[[i, j]]);
                for (h, a) in &self.terms.delayed {
                    put(i, j, z(*h), -a[[i, j]]);
                }
                for (g, hm) in &self.terms.neutral {
                    put(i, j, z(*g) + 1, hm[[i, j]]);
                }
            }
        }
        // Laplace expansion along the rows, memoised on the set of columns left: det of rows
        // r.. and columns `cols` (|cols| = n - r)
        let full: u32 = (1 << n) - 1;
        let mut memo: BTreeMap<u32, Poly> = BTreeMap::new();
        memo.insert(0, Poly::from([(0, Ball1::exact(1.0))]));
        for size in 1..=n {
            let row = n - size;
            for cols in (1..=full).filter(|c| c.count_ones() as usize == size) {
                let mut acc = Poly::new();
                for (position, j) in (0..n).filter(|&j| cols & (1 << j) != 0).enumerate() {
                    if m[row][j].is_empty() {
                        continue;
                    }
                    let minor = &memo[&(cols & !(1 << j))];
                    if minor.is_empty() {
                        continue;
                    }
                    add_into(&mut acc, &product(&m[row][j], minor), position % 2 == 1);
                }
                memo.insert(cols, acc);
            }
        }
        let det = &memo[&full];
        // group by delay: the monomial's delay sum_i k_i h_i, each sum checked exact; distinct
        // exponent vectors can round to one delay, and merge there
        let mut inexact_delay = None;
        let mut merged: BTreeMap<u64, (f64, Vec<Ball1>)> = BTreeMap::new();
        for (&k, &c) in det {
            let (tau, exact) = delay_of(k, &delays);
            if !exact && inexact_delay.is_none() {
                inexact_delay = Some(tau);
            }
            let e = merged
                .entry(tau.to_bits())
                .or_insert_with(|| (tau, Vec::new()));
            let p = key_power(k);
            if e.1.len() <= p {
                e.1.resize(p + 1, Ball1::exact(0.0));
            }
            e.1[p] = e.1[p].add(c);
        }
        let (mut d, mut c, mut r) = (Vec::new(), Vec::new(), Vec::new());
        for (tau, balls) in merged.into_values() {
            d.push(tau);
            c.push(balls.iter().map(|b| b.mid).collect());
            r.push(balls.iter().map(|b| b.rad).collect());
        }
        Ok(Expansion {
            quasipolynomial: Quasipolynomial::with_radii(d, c, r)?,
            inexact_delay,
        })
    }
}
