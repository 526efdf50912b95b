//! Quasipolynomials `q(s) = sum_j P_j(s) e^{-tau_j s}` (`docs/theory.md` section 2).
//!
//! A [`Quasipolynomial`] is validated once, at construction, and is then immutable: its terms
//! are sorted by delay, duplicate delays are merged, trailing zero coefficients are trimmed and
//! zero terms dropped. Evaluation of `q` and of its analytic derivative `q'` costs one complex
//! exponential per delay and one Horner pass per term.

use crate::interval::Ball;
use crate::interval::rounding::{
    TINY, U, add_up, down, exp_m1_up, exp_up, gamma, inflate, modulus_up, mul_add_up, mul_up, up,
};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;

/// Why a quasipolynomial could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QuasipolyError {
    /// The number of delays and of coefficient rows differ.
    #[error("{delays} delays but {rows} coefficient rows: give one row of coefficients per delay")]
    LengthMismatch {
        /// Number of delays given.
        delays: usize,
        /// Number of coefficient rows given.
        rows: usize,
    },
    /// A delay is negative, NaN or infinite.
    #[error("delay {index} is {value}: delays must be finite, >= 0 and <= 1e6", value = crate::check::Short(*value))]
    InvalidDelay {
        /// Position of the delay in the input.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A coefficient is NaN or infinite.
    #[error("coefficient of s^{power} in row {row} is {value}: coefficients must be finite with |c| <= 1e100", value = crate::check::Short(*value))]
    NonFiniteCoefficient {
        /// Row (delay index) of the coefficient in the input.
        row: usize,
        /// Power of `s` it multiplies.
        power: usize,
        /// The offending value.
        value: f64,
    },
    /// More terms or a higher degree than the root finder takes.
    #[error("{what} = {value}: at most {limit}")]
    TooLarge {
        /// `terms` or `degree`.
        what: &'static str,
        /// The size given.
        value: usize,
        /// The limit.
        limit: usize,
    },
    /// Every coefficient is zero (after merging duplicate delays): `q` has no isolated roots.
    #[error("the quasipolynomial is identically zero")]
    IdenticallyZero,
    /// Coefficients known to within radii do not decide the function's structure.
    #[error("coefficient radii: {0}")]
    Radii(&'static str),
}

/// One term `P(s) e^{-delay s}` with `P(s) = sum_k coefs[k] s^k`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Term {
    /// Delay `tau >= 0`, in seconds (or the time unit of the problem).
    pub delay: f64,
    /// Ascending coefficients of `P`; the last one is nonzero.
    pub coefs: Vec<f64>,
}

impl Term {
    /// Degree of `P`.
    pub fn degree(&self) -> usize {
        self.coefs.len() - 1
    }

    /// Leading coefficient of `P`.
    pub fn leading(&self) -> f64 {
        self.coefs[self.coefs.len() - 1]
    }
}

/// Type of a quasipolynomial, from the degree of its principal term (the one with the smallest
/// delay, normally the delay-free term) against the degrees of the delayed terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Every delayed term has a lower degree than the principal one: for any `sigma` only
    /// finitely many roots have `Re s >= sigma`.
    Retarded,
    /// Some delayed term has the principal degree: root chains approach vertical asymptotes
    /// given by the [`DifferenceOperator`].
    Neutral,
    /// Some delayed term has a higher degree than the principal one: root chains go to
    /// `Re s -> +infinity`.
    Advanced,
}

/// The neutral difference operator `D(s) = sum_j c_j e^{-delta_j s}`, built from the leading
/// coefficients of the terms of principal degree `n`, normalised so that `c_0 = 1` at
/// `delta_0 = 0` (delays measured from the principal term's delay). The roots of a neutral `q`
/// with large `|s|` approach the roots of `D`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DifferenceOperator {
    /// Relative delays `delta_j >= 0`, ascending, starting with 0.
    pub delays: Vec<f64>,
    /// Coefficients `c_j`, `c_0 = 1`.
    pub coefs: Vec<f64>,
    /// Radii of the `c_j` where the coefficients are known to within radii
    /// ([`Quasipolynomial::with_radii`]; empty: exact), rounded up.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub radii: Vec<f64>,
}

impl DifferenceOperator {
    /// `gamma(r) = sum_{j >= 1} |c_j| e^{-r delta_j}`: below 1 exactly right of the strong
    /// abscissa `C_D` (`gamma(C_D) = 1`); `gamma(0) < 1` is strong stability of the operator.
    pub fn gamma(&self, r: f64) -> f64 {
        self.delays[1..]
            .iter()
            .enumerate()
            .map(|(j, &d)| self.magnitude(j + 1) * (-r * d).exp())
            .sum()
    }

    /// An upper bound of `|c_j|` (`|c_j|` itself when exact).
    pub fn magnitude(&self, j: usize) -> f64 {
        match self.radii.get(j) {
            Some(&r) => add_up(self.coefs[j].abs(), r),
            None => self.coefs[j].abs(),
        }
    }
}

/// Coefficient layout of a quasipolynomial file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Layout {
    /// Each row lists `P_j`'s coefficients in ascending powers of `s` (drtk's layout).
    #[default]
    Ascending,
    /// QPmR's MATLAB layout: each row in descending powers, rows zero-padded on the left to the
    /// common length.
    Qpmr,
}

/// The serialised form of a quasipolynomial:
/// `{"delays": [0.0, 0.012], "coefs": [[191.08, 13.823, 1.0], [31.545, -13.633]]}`.
///
/// `coefs[j]` are the coefficients of the polynomial multiplying `e^{-delays[j] s}`, in the
/// [`Layout`] given when converting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuasipolySpec {
    /// Delays, one per row of `coefs`.
    pub delays: Vec<f64>,
    /// Coefficient rows.
    pub coefs: Vec<Vec<f64>>,
}

impl QuasipolySpec {
    /// Validates and converts, reading `coefs` in the given layout.
    ///
    /// ```
    /// use analysis::quasipoly::{Layout, QuasipolySpec};
    /// // s + e^{-s}, pasted from QPmR (descending powers)
    /// let spec = QuasipolySpec { delays: vec![0.0, 1.0], coefs: vec![vec![1.0, 0.0], vec![0.0, 1.0]] };
    /// let q = spec.to_quasipolynomial(Layout::Qpmr).unwrap();
    /// assert_eq!(q.terms()[0].coefs, vec![0.0, 1.0]);
    /// ```
    pub fn to_quasipolynomial(&self, layout: Layout) -> Result<Quasipolynomial, QuasipolyError> {
        let rows = match layout {
            Layout::Ascending => self.coefs.clone(),
            Layout::Qpmr => self
                .coefs
                .iter()
                .map(|row| row.iter().rev().copied().collect())
                .collect(),
        };
        Quasipolynomial::new(self.delays.clone(), rows)
    }
}

/// A validated quasipolynomial `q(s) = sum_j P_j(s) e^{-tau_j s}` with real coefficients.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quasipolynomial {
    terms: Vec<Term>,
    /// `radii[j][k]` bounds how far the true coefficient of `s^k e^{-tau_j s}` may be from
    /// `terms[j].coefs[k]` (`None`: the coefficients are exact). Every certificate holds for
    /// every function within the radii ([`Quasipolynomial::with_radii`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    radii: Option<Vec<Vec<f64>>>,
    /// `|c| + r` for every coefficient, rounded up: what the majorants and bounds use.
    #[serde(skip)]
    magnitudes: Vec<Vec<f64>>,
}

impl Quasipolynomial {
    /// Builds `q` from delays and rows of ascending coefficients (`coefs[j][k]` multiplies
    /// `s^k e^{-delays[j] s}`).
    ///
    /// Rows of equal delay are added; trailing zeros are trimmed and zero rows dropped; terms are
    /// sorted by delay. Errors: mismatched lengths, a delay that is negative or not finite, a
    /// coefficient that is not finite, or a `q` that is identically zero.
    ///
    /// ```
    /// use analysis::quasipoly::{Kind, Quasipolynomial};
    /// let q = Quasipolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap(); // s + e^{-s}
    /// assert_eq!(q.kind(), Kind::Retarded);
    /// assert!(q.eval(analysis::Complex64::new(0.0, 0.0)).norm() > 0.99);
    /// ```
    pub fn new(delays: Vec<f64>, coefs: Vec<Vec<f64>>) -> Result<Self, QuasipolyError> {
        if delays.len() != coefs.len() {
            return Err(QuasipolyError::LengthMismatch {
                delays: delays.len(),
                rows: coefs.len(),
            });
        }
        // sizes the evaluation and the certified steps stay cheap and finite for
        const MAX_TERMS: usize = 1000;
        const MAX_DEGREE: usize = 1000;
        if delays.len() > MAX_TERMS {
            return Err(QuasipolyError::TooLarge {
                what: "terms",
                value: delays.len(),
                limit: MAX_TERMS,
            });
        }
        if let Some(c) = coefs.iter().find(|c| c.len() > MAX_DEGREE + 1) {
            return Err(QuasipolyError::TooLarge {
                what: "degree",
                value: c.len() - 1,
                limit: MAX_DEGREE,
            });
        }
        for (index, &value) in delays.iter().enumerate() {
            if !value.is_finite() || !(0.0..=1e6).contains(&value) {
                return Err(QuasipolyError::InvalidDelay { index, value });
            }
        }
        for (row, c) in coefs.iter().enumerate() {
            if let Some((power, &value)) = c
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && v.abs() <= 1e100))
            {
                return Err(QuasipolyError::NonFiniteCoefficient { row, power, value });
            }
        }
        let mut rows: Vec<(f64, Vec<f64>)> = delays
            .into_iter()
            // -0.0 and 0.0 are the same delay
            .map(|d| if d == 0.0 { 0.0 } else { d })
            .zip(coefs)
            .collect();
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut terms: Vec<Term> = Vec::with_capacity(rows.len());
        for (delay, c) in rows {
            match terms.last_mut() {
                // Duplicate delays are exactly equal numbers: merge their polynomials.
                Some(last) if last.delay.total_cmp(&delay) == Ordering::Equal => {
                    if last.coefs.len() < c.len() {
                        last.coefs.resize(c.len(), 0.0);
                    }
                    for (acc, v) in last.coefs.iter_mut().zip(&c) {
                        *acc += v;
                    }
                }
                _ => terms.push(Term { delay, coefs: c }),
            }
        }
        for t in &mut terms {
            while t.coefs.last().is_some_and(|&v| v == 0.0) {
                t.coefs.pop();
            }
        }
        terms.retain(|t| !t.coefs.is_empty());
        if terms.is_empty() {
            return Err(QuasipolyError::IdenticallyZero);
        }
        let magnitudes = terms
            .iter()
            .map(|t| t.coefs.iter().map(|c| c.abs()).collect())
            .collect();
        Ok(Self {
            terms,
            radii: None,
            magnitudes,
        })
    }

    /// `q` with coefficients known to within radii (`radii[j][k] >= 0` beside `coefs[j][k]`):
    /// every enclosure, count and bound the root finder proves for it holds for every
    /// quasipolynomial whose coefficients lie within the radii (`docs/theory.md` 16.9), such as
    /// the exact expansion of a determinant computed in floating point.
    ///
    /// The delays must be distinct. A trailing zero coefficient with a positive radius is
    /// refused (the degree would be undecided), as is a principal leading coefficient within its
    /// radius of zero. All radii zero give the exact `q` of [`new`](Self::new).
    pub fn with_radii(
        delays: Vec<f64>,
        coefs: Vec<Vec<f64>>,
        radii: Vec<Vec<f64>>,
    ) -> Result<Self, QuasipolyError> {
        if radii.len() != coefs.len() || radii.iter().zip(&coefs).any(|(r, c)| r.len() != c.len()) {
            return Err(QuasipolyError::Radii("one radius per coefficient"));
        }
        if radii
            .iter()
            .flatten()
            .any(|r| !(r.is_finite() && *r >= 0.0))
        {
            return Err(QuasipolyError::Radii("radii must be finite and >= 0"));
        }
        // -0.0 and 0.0 are one delay
        let mut sorted: Vec<f64> = delays.iter().map(|&d| d + 0.0).collect();
        sorted.sort_by(f64::total_cmp);
        if sorted.windows(2).any(|w| w[0].total_cmp(&w[1]).is_eq()) {
            return Err(QuasipolyError::Radii("the delays must be distinct"));
        }
        // trailing coefficients: zero with a zero radius is no coefficient at all
        let mut rows: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
        for ((d, mut c), mut r) in delays.iter().copied().zip(coefs).zip(radii) {
            while c.last().is_some_and(|&v| v == 0.0) {
                if r.last().is_some_and(|&x| x > 0.0) {
                    return Err(QuasipolyError::Radii(
                        "a leading coefficient is zero only to within its radius: the degree is not decided",
                    ));
                }
                c.pop();
                r.pop();
            }
            if !c.is_empty() {
                rows.push((d, c, r));
            }
        }
        let exact = rows.iter().all(|(_, _, r)| r.iter().all(|&x| x == 0.0));
        let (d, c): (Vec<f64>, Vec<Vec<f64>>) =
            rows.iter().map(|(d, c, _)| (*d, c.clone())).unzip();
        let mut q = Self::new(d, c)?;
        if exact {
            return Ok(q);
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        let radii: Vec<Vec<f64>> = rows.into_iter().map(|(_, _, r)| r).collect();
        let (lead, lead_radius) = (q.terms[0].leading(), radii[0][q.terms[0].degree()]);
        if lead.abs() <= lead_radius {
            return Err(QuasipolyError::Radii(
                "the principal leading coefficient is zero to within its radius",
            ));
        }
        q.magnitudes = q
            .terms
            .iter()
            .zip(&radii)
            .map(|(t, r)| {
                t.coefs
                    .iter()
                    .zip(r)
                    .map(|(c, r)| add_up(c.abs(), *r))
                    .collect()
            })
            .collect();
        q.radii = Some(radii);
        Ok(q)
    }

    /// The coefficients' radii (`None`: exact).
    pub fn radii(&self) -> Option<&[Vec<f64>]> {
        self.radii.as_deref()
    }

    /// Whether the coefficients are exact (no radii).
    pub fn is_exact(&self) -> bool {
        self.radii.is_none()
    }

    /// `|c| + r` for every coefficient, rounded up (`|c|` when exact), term by term.
    pub(crate) fn magnitudes(&self) -> &[Vec<f64>] {
        &self.magnitudes
    }

    /// A lower bound of the principal term's leading coefficient's modulus.
    pub(crate) fn leading_lower(&self) -> f64 {
        let t = &self.terms[0];
        match &self.radii {
            Some(r) => down(t.leading().abs() - r[0][t.degree()]),
            None => t.leading().abs(),
        }
    }

    /// The terms, sorted by delay, each with a nonzero leading coefficient.
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// The delays, ascending.
    pub fn delays(&self) -> Vec<f64> {
        self.terms.iter().map(|t| t.delay).collect()
    }

    /// The largest delay.
    pub fn max_delay(&self) -> f64 {
        self.terms[self.terms.len() - 1].delay
    }

    /// Degree of the principal term (the one with the smallest delay).
    pub fn degree(&self) -> usize {
        self.terms[0].degree()
    }

    /// Retarded, neutral or advanced; see [`Kind`].
    pub fn kind(&self) -> Kind {
        let n = self.degree();
        match self.terms[1..].iter().map(Term::degree).max() {
            Some(m) if m > n => Kind::Advanced,
            Some(m) if m == n => Kind::Neutral,
            _ => Kind::Retarded,
        }
    }

    /// The neutral difference operator, for a neutral quasipolynomial (`None` otherwise).
    pub fn difference_operator(&self) -> Option<DifferenceOperator> {
        if self.kind() != Kind::Neutral {
            return None;
        }
        let n = self.degree();
        let principal = &self.terms[0];
        let (delays, coefs) = self
            .terms
            .iter()
            .filter(|t| t.degree() == n)
            .map(|t| (t.delay - principal.delay, t.leading() / principal.leading()))
            .unzip();
        // |c_j| <= (|l_j| + r_j) / (|l_0| - r_0): the radius is that bound less |c_j|, up
        let radii = match &self.radii {
            None => Vec::new(),
            Some(r) => {
                let low = self.leading_lower();
                self.terms
                    .iter()
                    .zip(r)
                    .filter(|(t, _)| t.degree() == n)
                    .map(|(t, r)| {
                        let upper = up(add_up(t.leading().abs(), r[n]) / low);
                        up(upper - down(t.leading().abs() / principal.leading().abs()))
                    })
                    .collect()
            }
        };
        Some(DifferenceOperator {
            delays,
            coefs,
            radii,
        })
    }

    /// The serialisable form, ascending layout.
    pub fn to_spec(&self) -> QuasipolySpec {
        QuasipolySpec {
            delays: self.delays(),
            coefs: self.terms.iter().map(|t| t.coefs.clone()).collect(),
        }
    }

    /// `q(s)`.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        self.terms
            .iter()
            .map(|t| horner(&t.coefs, s) * delay_factor(t.delay, s))
            .sum()
    }

    /// `q(s)` and the analytic derivative
    /// `q'(s) = sum_j (P_j'(s) - tau_j P_j(s)) e^{-tau_j s}`.
    pub fn eval_with_derivative(&self, s: Complex64) -> (Complex64, Complex64) {
        let mut q = Complex64::new(0.0, 0.0);
        let mut dq = Complex64::new(0.0, 0.0);
        for t in &self.terms {
            let (p, dp) = horner_with_derivative(&t.coefs, s);
            let e = delay_factor(t.delay, s);
            q += p * e;
            dq += (dp - p * t.delay) * e;
        }
        (q, dq)
    }

    /// Enclosures of `q(s)` and `q'(s)` at the exact point `s`: the values of
    /// [`eval_with_derivative`](Self::eval_with_derivative) with radii from the a-priori bound
    /// of Horner's rule in complex arithmetic (`docs/theory.md` 16.2): every monomial of the
    /// computed value is the exact one times at most `N = 4 len + 8 + T` roundings (a complex
    /// product counting three), so the error is at most `gamma(N)` times the sum of the
    /// monomials' moduli `sum_j |P_j|(|s|) e^{-tau_j Re s}`, plus the delay factors' own error
    /// and an allowance for underflow. The same numbers as [`Ball`] arithmetic would give, at a
    /// fraction of its cost.
    pub fn eval_enclosed(&self, s: Complex64) -> (Ball, Ball) {
        let r = modulus_up(s.re, s.im);
        let mut q = Complex64::new(0.0, 0.0);
        let mut dq = Complex64::new(0.0, 0.0);
        // sums of the monomials' moduli (value, derivative), the delay factors' relative
        // error, the longest coefficient list, the sum of the decay bounds
        let (mut scale, mut dscale, mut eta, mut len, mut decays) = (0.0, 0.0, 0.0f64, 0, 0.0);
        // the coefficients' own radii (theory 16.9): sum_j |R_j|(|s|) |e^{-tau_j s}|, and for the
        // derivative sum_j (|R_j'|(|s|) + tau_j |R_j|(|s|)) |e^{-tau_j s}|, rounded up
        let (mut spread, mut dspread) = (0.0f64, 0.0f64);
        for (j, t) in self.terms.iter().enumerate() {
            let (mut p, mut dp) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
            let (mut pa, mut dpa) = (0.0f64, 0.0f64);
            for &c in t.coefs.iter().rev() {
                dp = dp * s + p;
                p = p * s + c;
                dpa = dpa * r + pa;
                pa = pa * r + c.abs();
            }
            len = len.max(t.coefs.len());
            let tau = t.delay;
            let (e, decay) = if tau == 0.0 {
                (Complex64::new(1.0, 0.0), 1.0)
            } else {
                let z = -tau * s;
                // e^z from libm (12 eps, theory 16.1) and the exponent's own rounding, which
                // also separates |e^{-tau s}| from the computed e^{Re z}
                let (e, modulus) = Ball::exp_with_modulus(z);
                let rounding = exp_m1_up(mul_up(U, add_up(z.re.abs(), z.im.abs())));
                eta = eta.max(add_up(
                    13.0 * f64::EPSILON,
                    mul_up(rounding, 1.0 + 13.0 * f64::EPSILON),
                ));
                (e.mid, mul_up(modulus, add_up(1.0, rounding)))
            };
            if let Some(radii) = &self.radii {
                let (mut pr, mut dpr) = (0.0f64, 0.0f64);
                for &x in radii[j].iter().rev() {
                    dpr = add_up(mul_up(dpr, r), pr);
                    pr = add_up(mul_up(pr, r), x);
                }
                spread = add_up(spread, mul_up(pr, decay));
                dspread = add_up(dspread, mul_up(add_up(dpr, mul_up(tau, pr)), decay));
            }
            q += p * e;
            dq += (dp - p * tau) * e;
            scale += pa * decay;
            dscale += (dpa + tau * pa) * decay;
            decays += decay;
        }
        let terms = self.terms.len();
        let g = gamma(4 * len + 8 + terms);
        let rel = add_up(g, mul_up(eta, 1.0 + g));
        // the sums of moduli went through at most 2 len + 3 + T roundings of their own
        let n = 2 * len + 3 + terms;
        // an underflowed operation adds at most TINY, carried by later products with s
        let underflow = mul_up(
            mul_up((8 * len * terms) as f64 * TINY, r.max(1.0).powi(len as i32)),
            up(decays),
        );
        let radius = |sum: f64| add_up(mul_up(rel, inflate(sum, n)), underflow);
        // exact coefficients add nothing (and no rounding step)
        let widen = |r: f64, by: f64| if by > 0.0 { add_up(r, by) } else { r };
        (
            Ball {
                mid: q,
                rad: widen(radius(scale), spread),
            },
            Ball {
                mid: dq,
                rad: widen(radius(dscale), dspread),
            },
        )
    }

    /// `q` at every point of `points`, written into `out` (which must have the same length).
    ///
    /// # Panics
    /// If `points` and `out` differ in length (a programming error).
    pub fn eval_into(&self, points: &[Complex64], out: &mut [Complex64]) {
        assert_eq!(points.len(), out.len(), "eval_into: length mismatch");
        for (o, &s) in out.iter_mut().zip(points) {
            *o = self.eval(s);
        }
    }

    /// `q` at every point of `points`.
    pub fn eval_many(&self, points: &[Complex64]) -> Vec<Complex64> {
        points.iter().map(|&s| self.eval(s)).collect()
    }

    /// `M2 >= max |q''(z)|` over the closed disk `|z - s| <= radius`, from
    /// `|q''| <= sum_j (|P_j''|(r) + 2 tau_j |P_j'|(r) + tau_j^2 |P_j|(r)) e^{-tau_j (Re s - radius)}`,
    /// `r = |s| + radius`, where `|P|(r) = sum_k |p_k| r^k`; every operation rounded upward
    /// (`docs/theory.md` 16.2), so the bound holds for the exact `q`.
    ///
    /// The argument principle uses it to certify that `q` has no zero on a contour step.
    pub fn second_derivative_majorant(&self, s: Complex64, radius: f64) -> f64 {
        let r = add_up(modulus_up(s.re, s.im), radius);
        let re_low = down(s.re - radius);
        let (mut m2, mut len, mut decays) = (0.0, 0, 0.0);
        for (t, magnitudes) in self.terms.iter().zip(&self.magnitudes) {
            // |P|, |P'|, |P''| at r in one Horner pass (|c| + radius: theory 16.9)
            let (mut p, mut dp, mut ddp) = (0.0f64, 0.0f64, 0.0f64);
            for &c in magnitudes.iter().rev() {
                ddp = ddp * r + 2.0 * dp;
                dp = dp * r + p;
                p = p * r + c;
            }
            let tau = t.delay;
            let decay = decay_up(tau, re_low);
            m2 += (ddp + tau * (tau * p + 2.0 * dp)) * decay;
            len = len.max(t.coefs.len());
            decays += decay;
        }
        // non-negative sums of products: each went through at most 2 len + 5 + T roundings
        // (theory 16.2), and an underflow adds at most TINY times the later factors
        let terms = self.terms.len();
        let underflow = mul_up(
            mul_up((8 * len * terms) as f64 * TINY, r.max(1.0).powi(len as i32)),
            up(decays),
        );
        add_up(inflate(m2, 2 * len + 5 + terms), underflow)
    }

    /// Enclosures of the Taylor coefficients `q^(k)(s) / k!`, `k < order`: [`taylor`](Self::taylor)
    /// on discs.
    pub fn taylor_enclosed(&self, s: Complex64, order: usize) -> Vec<Ball> {
        let z = Ball::point(s);
        let mut out = vec![Ball::zero(); order];
        for (j, t) in self.terms.iter().enumerate() {
            // P^(i)(s) / i! for i < order: repeated synthetic division by (z - s); each
            // coefficient a disc of its radius (theory 16.9)
            let mut c: Vec<Ball> = t
                .coefs
                .iter()
                .enumerate()
                .map(|(k, &x)| Ball {
                    rad: self.radii.as_ref().map_or(0.0, |r| r[j][k]),
                    ..Ball::real(x)
                })
                .collect();
            let mut p = Vec::with_capacity(order);
            for _ in 0..order {
                let mut acc = Ball::zero();
                let mut quotient = vec![Ball::zero(); c.len().saturating_sub(1)];
                for k in (0..c.len()).rev() {
                    acc = acc * z + c[k];
                    if k > 0 {
                        quotient[k - 1] = acc;
                    }
                }
                p.push(acc);
                c = quotient;
            }
            let e = Ball::delay_factor(t.delay, s);
            for (k, o) in out.iter_mut().enumerate() {
                let mut sum = Ball::zero();
                // (-tau)^(k-i) / (k-i)!, enclosed: the divisions round
                let mut w = Ball::real(1.0);
                for i in (0..=k).rev() {
                    sum = sum + p[i] * w;
                    w = w.scale(-t.delay).divide_by((k - i + 1) as f64);
                }
                *o = *o + e * sum;
            }
        }
        out
    }

    /// A majorant of `|q^(order)(z)| / order!` on the disk `|z - s| <= radius`:
    /// `sum_j e^{-tau_j (Re s - radius)} sum_i |P_j^(i)|(r) / i! tau_j^(order-i) / (order-i)!`,
    /// `r = |s| + radius`, with `|P^(i)|(r) / i! = sum_k |p_k| C(k, i) r^(k-i)`.
    pub fn derivative_majorant(&self, s: Complex64, radius: f64, order: usize) -> f64 {
        let r = add_up(modulus_up(s.re, s.im), radius);
        let re_low = down(s.re - radius);
        let mut total = 0.0;
        for (t, magnitudes) in self.terms.iter().zip(&self.magnitudes) {
            let mut sum = 0.0;
            let mut w = 1.0; // tau^(order-i) / (order-i)!, from i = order down
            for i in (0..=order).rev() {
                // |P^(i)|(r) / i!
                let mut pi = 0.0;
                let mut binom = 1.0; // C(k, i) for k = i, i+1, ...
                let mut power = 1.0;
                for (k, &c) in magnitudes.iter().enumerate().skip(i) {
                    if k > i {
                        binom = mul_up(binom, up(k as f64 / (k - i) as f64));
                        power = mul_up(power, r);
                    }
                    pi = add_up(pi, mul_up(c, mul_up(binom, power)));
                }
                sum = mul_add_up(pi, w, sum);
                w = mul_up(w, up(t.delay / (order - i + 1) as f64));
            }
            total = mul_add_up(decay_up(t.delay, re_low), sum, total);
        }
        total
    }

    /// The size of the terms of `q'` at `s`:
    /// `sum_j (|P_j'|(|s|) + tau_j |P_j|(|s|)) |e^{-tau_j s}|`, with `|P|(r) = sum_k |p_k| r^k`:
    /// the scale of the rounding error of the derivative from
    /// [`eval_with_derivative`](Self::eval_with_derivative).
    pub fn derivative_scale(&self, s: Complex64) -> f64 {
        let r = s.norm();
        self.terms
            .iter()
            .map(|t| {
                let (mut p, mut dp) = (0.0f64, 0.0f64);
                for &c in t.coefs.iter().rev() {
                    dp = dp * r + p;
                    p = p * r + c.abs();
                }
                (dp + t.delay * p) * (-t.delay * s.re).exp()
            })
            .sum()
    }

    /// The size of the terms at `s`: `sum_j sum_k |p_jk| |s|^k |e^{-tau_j s}|`.
    ///
    /// Rounding errors of [`eval`](Self::eval) are a small multiple of machine epsilon times
    /// this, so `|q(s)| / term_scale(s)` is the relative residual that says whether `s` is a
    /// root to working precision.
    pub fn term_scale(&self, s: Complex64) -> f64 {
        let r = s.norm();
        self.terms
            .iter()
            .map(|t| {
                let p = t.coefs.iter().rev().fold(0.0, |acc, c| acc * r + c.abs());
                p * (-t.delay * s.re).exp()
            })
            .sum()
    }
}

/// `|z|` without `hypot`'s cost; falls back to it where the squares would under- or overflow.
#[inline]
pub(crate) fn modulus(z: Complex64) -> f64 {
    let n2 = z.re * z.re + z.im * z.im;
    if n2.is_normal() {
        n2.sqrt()
    } else {
        z.re.hypot(z.im)
    }
}

/// `e^{-tau s}`, exactly 1 for the delay-free term.
fn delay_factor(tau: f64, s: Complex64) -> Complex64 {
    if tau == 0.0 {
        Complex64::new(1.0, 0.0)
    } else {
        (-tau * s).exp()
    }
}

/// An upper bound of `|e^{-tau z}| = e^{-tau Re z}` over `Re z >= re_low`: exactly 1 without a
/// delay, else the exponent rounded up.
pub(crate) fn decay_up(tau: f64, re_low: f64) -> f64 {
    if tau == 0.0 {
        1.0
    } else {
        exp_up(up(-tau * re_low))
    }
}

/// `P(s)` by Horner's rule, ascending coefficients.
fn horner(coefs: &[f64], s: Complex64) -> Complex64 {
    coefs
        .iter()
        .rev()
        .fold(Complex64::new(0.0, 0.0), |acc, &c| acc * s + c)
}

/// `P(s)` and `P'(s)` in one Horner pass.
fn horner_with_derivative(coefs: &[f64], s: Complex64) -> (Complex64, Complex64) {
    let mut p = Complex64::new(0.0, 0.0);
    let mut dp = Complex64::new(0.0, 0.0);
    for &c in coefs.iter().rev() {
        dp = dp * s + p;
        p = p * s + c;
    }
    (p, dp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taylor_coefficients_and_majorants_agree_with_the_values() {
        let q = Quasipolynomial::new(
            vec![0.0, 0.7, 1.3],
            vec![vec![1.0, -2.0, 0.5, 1.0], vec![0.3, 2.0], vec![-1.5]],
        )
        .unwrap();
        let s = Complex64::new(-0.4, 2.3);
        let (v, dv) = q.eval_enclosed(s);
        let a = q.taylor_enclosed(s, 6);
        // two enclosures of the same exact value intersect, and both are tight
        assert!((a[0].mid - v.mid).norm() <= a[0].rad + v.rad);
        assert!((a[1].mid - dv.mid).norm() <= a[1].rad + dv.rad);
        assert!(a[0].rad.max(v.rad) <= 1e-14 * q.term_scale(s));
        assert!(a[1].rad.max(dv.rad) <= 1e-14 * q.derivative_scale(s));
        // the Taylor polynomial reproduces q near s to the order's accuracy
        let w = Complex64::new(1e-2, -2e-2);
        let t: Complex64 = a
            .iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |acc, c| acc * w + c.mid);
        assert!(
            (t - q.eval(s + w)).norm() <= q.derivative_majorant(s, w.norm(), 6) * w.norm().powi(6)
        );
        assert!(
            (q.derivative_majorant(s, 0.0, 0) - q.term_scale(s)).abs() <= 1e-14 * q.term_scale(s)
        );
    }

    fn c(re: f64, im: f64) -> Complex64 {
        Complex64::new(re, im)
    }

    #[test]
    fn merges_sorts_and_trims() {
        let q = Quasipolynomial::new(
            vec![1.0, 0.0, 1.0, 2.0],
            vec![
                vec![1.0, 2.0],
                vec![3.0, 0.0, 1.0, 0.0],
                vec![1.0, -2.0],
                vec![0.0, 0.0],
            ],
        )
        .unwrap();
        assert_eq!(q.delays(), vec![0.0, 1.0]);
        assert_eq!(q.terms()[0].coefs, vec![3.0, 0.0, 1.0]);
        assert_eq!(q.terms()[1].coefs, vec![2.0]);
        assert_eq!(q.kind(), Kind::Retarded);
    }

    #[test]
    fn rejects_bad_input() {
        assert_eq!(
            Quasipolynomial::new(vec![0.0], vec![]),
            Err(QuasipolyError::LengthMismatch { delays: 1, rows: 0 })
        );
        assert!(matches!(
            Quasipolynomial::new(vec![0.0, -1.0], vec![vec![1.0], vec![1.0]]),
            Err(QuasipolyError::InvalidDelay { index: 1, .. })
        ));
        assert!(matches!(
            Quasipolynomial::new(vec![f64::NAN], vec![vec![1.0]]),
            Err(QuasipolyError::InvalidDelay { index: 0, .. })
        ));
        assert!(matches!(
            Quasipolynomial::new(vec![0.0], vec![vec![1.0, f64::INFINITY]]),
            Err(QuasipolyError::NonFiniteCoefficient {
                row: 0,
                power: 1,
                ..
            })
        ));
        assert_eq!(
            Quasipolynomial::new(vec![0.5, 0.5], vec![vec![1.0, 2.0], vec![-1.0, -2.0]]),
            Err(QuasipolyError::IdenticallyZero)
        );
        assert_eq!(
            Quasipolynomial::new(vec![], vec![]),
            Err(QuasipolyError::IdenticallyZero)
        );
    }

    #[test]
    fn classifies_neutral_with_its_difference_operator() {
        // s + 0.5 s e^{-s} + e^{-2 s}: neutral, D(s) = 1 + 0.5 e^{-s}
        let q = Quasipolynomial::new(
            vec![0.0, 1.0, 2.0],
            vec![vec![0.0, 2.0], vec![0.0, 1.0], vec![1.0]],
        )
        .unwrap();
        assert_eq!(q.kind(), Kind::Neutral);
        let d = q.difference_operator().unwrap();
        assert_eq!(d.delays, vec![0.0, 1.0]);
        assert_eq!(d.coefs, vec![1.0, 0.5]);
        // delayed term of higher degree: advanced
        let adv = Quasipolynomial::new(vec![0.0, 1.0], vec![vec![1.0], vec![0.0, 1.0]]).unwrap();
        assert_eq!(adv.kind(), Kind::Advanced);
        assert_eq!(adv.difference_operator(), None);
    }

    #[test]
    fn evaluates_s_plus_exp_at_lambert_w_root() {
        // s + e^{-s} = 0 at s = W_0(-1) = -0.31813150520476413 + 1.3372357014306895 i
        let q = Quasipolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap();
        let s = c(-0.318_131_505_204_764_1, 1.337_235_701_430_689_4);
        let (v, dv) = q.eval_with_derivative(s);
        assert!(v.norm() < 4.0 * f64::EPSILON * q.term_scale(s), "{v}");
        // q'(s) = 1 - e^{-s} = 1 + s at a root
        assert!((dv - (1.0 + s)).norm() < 1e-15);
    }

    #[test]
    fn qpmr_layout_reverses_rows() {
        let spec = QuasipolySpec {
            delays: vec![0.0, 0.012],
            coefs: vec![vec![1.0, 13.8, 191.0], vec![0.0, -13.6, 31.5]],
        };
        let q = spec.to_quasipolynomial(Layout::Qpmr).unwrap();
        assert_eq!(q.terms()[0].coefs, vec![191.0, 13.8, 1.0]);
        assert_eq!(q.terms()[1].coefs, vec![31.5, -13.6]);
        assert_eq!(
            q.to_spec().to_quasipolynomial(Layout::Ascending).unwrap(),
            q
        );
    }
}
