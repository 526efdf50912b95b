//! What the characteristic matrix `M(i w) = i w (E + H(i w)) - A(i w)` of an input-output
//! system does at high frequency (`docs/theory.md` 17.9): how fast `sigma_min(M)` grows, and
//! so which function `G(i w)` approaches and how fast. The H-infinity norm's certificate beyond
//! its last sampled frequency rests on it.

use super::maximise::{Sample, lipschitz_bound, maximise};
use super::system::{Delayed, IoSystem, frobenius_up, frobenius_up_c};
use crate::interval::rounding::{add_up, down, gamma, mul_up, up};
use crate::model::SystemError;
use ndarray::Array2;

/// How `E` splits the state (checked once, by [`IoSystem::structure`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Structure {
    /// `E = I` and no neutral term.
    Retarded,
    /// `E` invertible (proved), or neutral terms: `E + H(i w)` has to stay invertible.
    Proper,
    /// A singular `E` that is `[E11 0; 0 0]` up to a permutation of its rows and of its
    /// columns, `E11` invertible (proved): `rows` are the algebraic equations (`E`'s zero
    /// rows), `cols` the algebraic variables (its zero columns).
    Algebraic {
        /// The zero rows of `E`.
        rows: Vec<usize>,
        /// The zero columns of `E`.
        cols: Vec<usize>,
    },
}

/// A proved bound of `sup_{|w| >= v} ||G(i w) - G_inf(i w)||` beyond each `v`, `G_inf` the
/// function `G` approaches (`D(i w)` unless `E` is singular):
/// `numerator / (v growth - offset)` where the denominator is positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tail {
    /// `sigma_min` of the characteristic matrix (or of its Schur complement) grows at least
    /// like `|w| growth - offset`.
    pub growth: f64,
    /// See `growth`.
    pub offset: f64,
    /// `||C~|| ||B~||`, the products of the norms around the resolvent.
    pub numerator: f64,
}

impl Tail {
    /// The bound beyond `v` (`None` where the denominator is not proved positive).
    pub fn gap(&self, v: f64) -> Option<f64> {
        let grown = if self.growth.to_bits() == 1f64.to_bits() {
            v
        } else {
            down(v * self.growth)
        };
        let d = down(grown - self.offset);
        (d > 0.0).then(|| up(self.numerator / d))
    }

    /// A frequency beyond which the bound is at most `eps` (at least `1 + offset`).
    pub fn beyond(&self, eps: f64) -> f64 {
        let x = add_up(add_up(self.offset, 1.0), up(self.numerator / eps));
        if self.growth.to_bits() == 1f64.to_bits() {
            x
        } else {
            up(x / self.growth)
        }
    }
}

/// The high-frequency behaviour of a system.
#[derive(Debug, Clone)]
pub enum HighFrequency {
    /// `G -> D`, the gap bounded by the tail.
    Proper {
        /// The gap.
        tail: Tail,
        /// Whether `E + sum_k H_k e^{i theta_k}` is proved invertible for every phase (always
        /// without neutral terms): with the nominal stability, the difference operator is then
        /// strongly stable and the strong norm is the feedthrough's; otherwise small changes of
        /// the neutral delays may destabilise the loop and no strong bound is claimed.
        strongly_stable: bool,
    },
    /// `G -> G_a`, the algebraic part's transfer function `C2 (-A22)^{-1} B2 + D` (a system
    /// whose `E` is zero), the gap bounded by the tail.
    Algebraic {
        /// `G_a` as a system.
        asymptote: Box<IoSystem>,
        /// The gap.
        tail: Tail,
        /// A proved lower bound of `inf over all phases of sigma_min(A22)` (the delays free),
        /// for the strong norm; `<= 0` when not proved positive.
        strong_delta: f64,
    },
}

fn smallest_singular_value(m: &faer::Mat<num_complex::Complex64>) -> f64 {
    m.singular_values()
        .ok()
        .and_then(|s| s.last().copied())
        .unwrap_or(0.0)
}

/// `X(i w)` of a list of real matrices as one complex matrix (for the SVD of one sample).
fn real_complex(x: &Array2<f64>) -> faer::Mat<num_complex::Complex64> {
    faer::Mat::from_fn(x.nrows(), x.ncols(), |i, j| {
        num_complex::Complex64::new(x[[i, j]], 0.0)
    })
}

/// A proved lower bound of `sigma_min(x)` of a real matrix (`<= 0` when not proved positive).
fn sigma_min_lower(x: &Array2<f64>) -> f64 {
    let n = x.nrows().max(x.ncols());
    smallest_singular_value(&real_complex(x)) - mul_up(gamma(64 * n), frobenius_up(x))
}

/// A proved lower bound of `inf_w sigma_min(X(i w))` for a square delayed matrix (`<= 0` when
/// not proved positive): exact at 0 when nothing is delayed; over one period when the delays
/// are multiples of one base (branch and bound, `sigma_min` changing at most `||X'||` per unit
/// of `w`, to 1e-6 relative); else `sigma_min(X_0) - sum ||X_k||` (`X_0` the undelayed sum),
/// which holds for every phase of the delayed terms.
pub(super) fn inf_sigma_min(x: &Delayed, n: usize) -> f64 {
    if !x.is_delayed() {
        let (m, err) = x.at(0.0, n, n);
        let s = smallest_singular_value(&m);
        return s - add_up(err, mul_up(gamma(64 * n), frobenius_up_c(&m)));
    }
    let delays: Vec<f64> = x.terms.iter().map(|t| t.0).filter(|&h| h > 0.0).collect();
    match crate::roots::commensurate::common_base(&delays) {
        Some((base, _)) => {
            let sample = |w: f64| {
                let (m, err) = x.at(w, n, n);
                Sample {
                    value: -smallest_singular_value(&m),
                    error: add_up(err, mul_up(gamma(64 * n), frobenius_up_c(&m))),
                    aux: 0.0,
                }
            };
            let m = maximise(
                0.0,
                2.0 * std::f64::consts::PI / base,
                64,
                1e-6,
                0.0,
                200_000,
                &sample,
                &|a, b| Some(lipschitz_bound(a, b, x.slope)),
            );
            -m.upper
        }
        None => strong_sigma_min(x, n),
    }
}

/// `sigma_min(X_0) - sum_k ||X_k||` over the delayed terms: a lower bound of `sigma_min` for
/// every phase of them.
fn strong_sigma_min(x: &Delayed, n: usize) -> f64 {
    let mut x0 = Array2::<f64>::zeros((n, n));
    let mut rest = 0.0;
    for (h, m) in &x.terms {
        if *h == 0.0 {
            x0 += m;
        } else {
            rest = add_up(rest, frobenius_up(m));
        }
    }
    let s = sigma_min_lower(&x0);
    s - up(rest + mul_up(f64::EPSILON, frobenius_up(&x0) * x.terms.len() as f64))
}

/// The rows `rows` and columns `cols` of every term.
fn block(x: &Delayed, rows: &[usize], cols: &[usize]) -> Delayed {
    Delayed::new(
        x.terms
            .iter()
            .map(|(h, m)| {
                (
                    *h,
                    Array2::from_shape_fn((rows.len(), cols.len()), |(i, j)| m[[rows[i], cols[j]]]),
                )
            })
            .collect(),
    )
}

fn complement(idx: &[usize], n: usize) -> Vec<usize> {
    (0..n).filter(|i| !idx.contains(i)).collect()
}

impl IoSystem {
    /// Whether `E = I` and there is no neutral term.
    pub fn is_retarded(&self) -> bool {
        self.e.is_none() && self.h.terms.is_empty()
    }

    /// How `E` splits the state: [`Structure::Retarded`], [`Structure::Proper`] (`E`
    /// proved invertible, neutral terms allowed) or [`Structure::Algebraic`] (a singular `E`
    /// with its algebraic equations as zero rows and its algebraic variables as as many zero
    /// columns, the rest proved invertible; no neutral term). Any other singular `E` is refused:
    /// its high-frequency behaviour is not bounded here.
    pub fn structure(&self) -> Result<Structure, SystemError> {
        let Some(e) = &self.e else {
            return Ok(if self.h.terms.is_empty() {
                Structure::Retarded
            } else {
                Structure::Proper
            });
        };
        let n = self.n;
        let rows: Vec<usize> = (0..n)
            .filter(|&i| (0..n).all(|j| e[[i, j]] == 0.0))
            .collect();
        let cols: Vec<usize> = (0..n)
            .filter(|&j| (0..n).all(|i| e[[i, j]] == 0.0))
            .collect();
        if rows.is_empty() && cols.is_empty() && sigma_min_lower(e) > 0.0 {
            return Ok(Structure::Proper);
        }
        let refuse = |why: &str| {
            Err(SystemError::Pencil(format!(
                "{why}: a singular E must be [E11 0; 0 0] up to permutations (its zero rows the algebraic equations, as many zero columns the algebraic variables, E11 invertible)"
            )))
        };
        if rows.len() != cols.len() || rows.is_empty() {
            return refuse(&format!(
                "E has {} zero rows and {} zero columns and is not proved invertible",
                rows.len(),
                cols.len()
            ));
        }
        if rows.len() == n {
            return refuse("E = 0 (no differential equation)");
        }
        let (r1, c1) = (complement(&rows, n), complement(&cols, n));
        let e11 = Array2::from_shape_fn((r1.len(), c1.len()), |(i, j)| e[[r1[i], c1[j]]]);
        if sigma_min_lower(&e11) <= 0.0 {
            return refuse("E11 (E without its zero rows and columns) is not proved invertible");
        }
        if !self.h.terms.is_empty() {
            return Err(SystemError::Pencil(
                "neutral terms H with a singular E are not supported (give the algebraic equations without H)".into(),
            ));
        }
        Ok(Structure::Algebraic { rows, cols })
    }

    /// The high-frequency bound of the system (`docs/theory.md` 17.9), or why there is none:
    /// `E + H(i w)` (or the algebraic block `A22(i w)`) not proved invertible at every
    /// frequency.
    pub fn high_frequency(&self) -> Result<HighFrequency, String> {
        let cb = mul_up(self.c.norm, self.b.norm);
        match self.structure().map_err(|e| e.to_string())? {
            Structure::Retarded => Ok(HighFrequency::Proper {
                tail: Tail {
                    growth: 1.0,
                    offset: self.a.norm,
                    numerator: cb,
                },
                strongly_stable: true,
            }),
            Structure::Proper => {
                let n = self.n;
                let mut terms = vec![(0.0, self.e.clone().unwrap_or_else(|| Array2::eye(n)))];
                terms.extend(self.h.terms.iter().cloned());
                let pencil = Delayed::new(terms);
                let delta = inf_sigma_min(&pencil, n);
                if delta <= 0.0 {
                    return Err(format!(
                        "inf_w sigma_min(E + H(i w)) is not proved positive (lower bound {delta:.3e}): the difference operator may have roots on or near the imaginary axis"
                    ));
                }
                // one phase per neutral delay: the bound that holds for all of them
                let strongly_stable = self.h.terms.is_empty() || strong_sigma_min(&pencil, n) > 0.0;
                Ok(HighFrequency::Proper {
                    tail: Tail {
                        growth: delta,
                        offset: self.a.norm,
                        numerator: cb,
                    },
                    strongly_stable,
                })
            }
            Structure::Algebraic { rows, cols } => self.algebraic(&rows, &cols),
        }
    }

    /// The Schur complement on the algebraic block (`docs/theory.md` 17.9): with `N = -A22`,
    /// `G = C2 N^{-1} B2 + D + (C1 - C2 N^{-1} R) S^{-1} (B1 - Q N^{-1} B2)`, `S = i w E11 -
    /// A11 - A12 A22^{-1} A21`, so `||G - G_a|| <= (||C1|| + ||C2|| ||A21|| / d)(||B1|| +
    /// ||A12|| ||B2|| / d) / (|w| sigma_min(E11) - ||A11|| - ||A12|| ||A21|| / d)`, `d` a lower
    /// bound of `inf_w sigma_min(A22(i w))`.
    fn algebraic(&self, rows: &[usize], cols: &[usize]) -> Result<HighFrequency, String> {
        let n = self.n;
        let e = self.e.as_ref().expect("an algebraic structure has E");
        let (r1, c1) = (complement(rows, n), complement(cols, n));
        let all_in: Vec<usize> = (0..self.m).collect();
        let all_out: Vec<usize> = (0..self.p).collect();
        let a22 = block(&self.a, rows, cols);
        let k = rows.len();
        let delta = inf_sigma_min(&a22, k);
        if delta <= 0.0 {
            return Err(format!(
                "inf_w sigma_min(A22(i w)) of the algebraic block is not proved positive (lower bound {delta:.3e})"
            ));
        }
        let norm = |x: &Delayed| x.norm;
        let (a11, a12, a21) = (
            norm(&block(&self.a, &r1, &c1)),
            norm(&block(&self.a, &r1, cols)),
            norm(&block(&self.a, rows, &c1)),
        );
        let (b1, b2) = (
            norm(&block(&self.b, &r1, &all_in)),
            norm(&block(&self.b, rows, &all_in)),
        );
        let (c1n, c2) = (
            norm(&block(&self.c, &all_out, &c1)),
            norm(&block(&self.c, &all_out, cols)),
        );
        let e11 = Array2::from_shape_fn((r1.len(), c1.len()), |(i, j)| e[[r1[i], c1[j]]]);
        let over = |x: f64| up(x / delta);
        let tail = Tail {
            growth: sigma_min_lower(&e11),
            offset: add_up(a11, over(mul_up(a12, a21))),
            numerator: mul_up(add_up(c1n, over(mul_up(c2, a21))), {
                add_up(b1, over(mul_up(a12, b2)))
            }),
        };
        let asymptote = IoSystem {
            n: k,
            m: self.m,
            p: self.p,
            e: Some(Array2::zeros((k, k))),
            h: Delayed::new(Vec::new()),
            a: a22.clone(),
            b: block(&self.b, rows, &all_in),
            c: block(&self.c, &all_out, cols),
            d: self.d.clone(),
        };
        Ok(HighFrequency::Algebraic {
            asymptote: Box::new(asymptote),
            tail,
            strong_delta: strong_sigma_min(&a22, k),
        })
    }
}
