//! Systems with inputs and outputs in TDS-CONTROL's layout (`docs/theory.md` 17.1):
//! `E x'(t) + sum_k H_k x'(t - hH_k) = sum_i A_i x(t - hA_i) + sum_j B_j u(t - hB_j)`,
//! `y(t) = sum_k C_k x(t - hC_k) + sum_l D_l u(t - hD_l)` (`E` the identity unless given,
//! possibly singular: a delay-differential-algebraic system; `H_k` neutral terms), and their
//! transfer function `G(s) = C(s) M(s)^{-1} B(s) + D(s)`, `M(s) = s (E + H(s)) - A(s)`,
//! evaluated with a bound on its error.

use crate::interval::rounding::{U, add_up, gamma, inflate, mul_up};
use crate::model::{Descriptor, MAX_STATES, MAX_TERMS, Rows, SystemError, Tds};
use faer::Mat;
use faer::linalg::solvers::Solve;
use ndarray::{Array1, Array2};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// The most inputs or outputs.
pub const MAX_CHANNELS: usize = 100;

/// The file form: every list optional but `A`/`hA` with the state (absent: a system without
/// states, `G = D`), `B`/`hB`, `C`/`hC`; a list of matrices has its list of delays (absent:
/// every delay 0). `E` (absent: the identity) and the neutral `H`/`hH` belong to the state.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IoSpec {
    /// `A_i`, each `n x n`.
    #[serde(rename = "A", default)]
    pub a: Vec<Rows>,
    /// Their delays.
    #[serde(rename = "hA", default)]
    pub ha: Option<Vec<f64>>,
    /// `B_j`, each `n x m`.
    #[serde(rename = "B", default)]
    pub b: Vec<Rows>,
    /// Their delays.
    #[serde(rename = "hB", default)]
    pub hb: Option<Vec<f64>>,
    /// `C_k`, each `p x n`.
    #[serde(rename = "C", default)]
    pub c: Vec<Rows>,
    /// Their delays.
    #[serde(rename = "hC", default)]
    pub hc: Option<Vec<f64>>,
    /// `D_l`, each `p x m`.
    #[serde(rename = "D", default)]
    pub d: Vec<Rows>,
    /// Their delays.
    #[serde(rename = "hD", default)]
    pub hd: Option<Vec<f64>>,
    /// `E`, `n x n` (absent: the identity); a singular `E` makes a delay-differential-algebraic
    /// system (`docs/theory.md` 17.1).
    #[serde(rename = "E", default, skip_serializing_if = "Option::is_none")]
    pub e: Option<Rows>,
    /// `H_k` of the neutral terms `sum_k H_k x'(t - hH_k)` on the left, each `n x n`.
    #[serde(rename = "H", default, skip_serializing_if = "Vec::is_empty")]
    pub h: Vec<Rows>,
    /// Their delays (each `> 0`).
    #[serde(rename = "hH", default, skip_serializing_if = "Option::is_none")]
    pub hh: Option<Vec<f64>>,
}

/// Delayed matrices `sum_k X_k e^{-s h_k}`.
#[derive(Debug, Clone, PartialEq)]
pub struct Delayed {
    /// `(h_k, X_k)`.
    pub terms: Vec<(f64, Array2<f64>)>,
    /// `sum_k ||X_k||_2`, rounded up (Frobenius norms): a bound of `||X(i w)||` for every `w`.
    pub norm: f64,
    /// `sum_k h_k ||X_k||_2`, rounded up: a bound of `||X'(i w)||` (derivative in `w`).
    pub slope: f64,
    /// `sum_k h_k^2 ||X_k||_2`, rounded up: a bound of `||X''(i w)||`.
    pub curvature: f64,
}

impl Delayed {
    /// The terms `(h_k, X_k)` with their norm, slope and curvature bounds (rounded up).
    pub fn new(terms: Vec<(f64, Array2<f64>)>) -> Self {
        let norms: Vec<f64> = terms.iter().map(|(_, x)| frobenius_up(x)).collect();
        let norm = norms.iter().fold(0.0, |acc, &x| add_up(acc, x));
        let slope = terms
            .iter()
            .zip(&norms)
            .fold(0.0, |acc, ((h, _), &x)| add_up(acc, mul_up(*h, x)));
        let curvature = terms.iter().zip(&norms).fold(0.0, |acc, ((h, _), &x)| {
            add_up(acc, mul_up(mul_up(*h, *h), x))
        });
        Self {
            terms,
            norm,
            slope,
            curvature,
        }
    }

    /// `X(i w)` and a bound on its entries' rounding in Frobenius norm: each `e^{-i w h}`
    /// from libm (within 12 eps) and its exponent's rounding `u |w h|`, one product and one
    /// sum per term.
    pub fn at(&self, w: f64, rows: usize, cols: usize) -> (Mat<Complex64>, f64) {
        let mut out = Mat::<Complex64>::zeros(rows, cols);
        let mut err = 0.0;
        for (h, x) in &self.terms {
            let e = if *h == 0.0 {
                Complex64::new(1.0, 0.0)
            } else {
                Complex64::from_polar(1.0, -w * h)
            };
            // an undelayed term's factor is exactly 1: only the sums round
            let eta = if *h == 0.0 {
                0.0
            } else {
                16.0 * f64::EPSILON + 2.0 * U * (w * h).abs()
            };
            err = add_up(err, mul_up(frobenius_up(x), eta + 2.0 * U));
            for i in 0..rows {
                for j in 0..cols {
                    out[(i, j)] += e * x[[i, j]];
                }
            }
        }
        (out, inflate(err, 2 * self.terms.len() + 2))
    }

    /// Whether there is any delayed term (a nonzero delay).
    pub fn is_delayed(&self) -> bool {
        self.terms.iter().any(|(h, _)| *h > 0.0)
    }
}

/// A checked input-output system.
#[derive(Debug, Clone, PartialEq)]
pub struct IoSystem {
    /// States.
    pub n: usize,
    /// Inputs.
    pub m: usize,
    /// Outputs.
    pub p: usize,
    /// `E` (`None`: the identity).
    pub e: Option<Array2<f64>>,
    /// The neutral terms `H(s) = sum_k H_k e^{-s hH_k}` (empty for a retarded system).
    pub h: Delayed,
    /// `A(s)`.
    pub a: Delayed,
    /// `B(s)`.
    pub b: Delayed,
    /// `C(s)`.
    pub c: Delayed,
    /// `D(s)`.
    pub d: Delayed,
}

/// Powers of two `d_i` that balance the rows and columns of `sum_k |X_k|` (Osborne's iteration
/// as LAPACK's `gebal` does it): `D^-1 X D` has comparable off-diagonal row and column sums.
/// Scaling by powers of two is exact, so a system scaled by them has the same transfer
/// function, bit for bit in its data.
pub(super) fn balance<'a>(terms: impl Iterator<Item = &'a Array2<f64>>, n: usize) -> Vec<f64> {
    let mut sum = Array2::<f64>::zeros((n, n));
    for x in terms {
        sum.zip_mut_with(x, |s, v| *s += v.abs());
    }
    let mut d = vec![1.0f64; n];
    for _ in 0..32 {
        let mut changed = false;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                // (D^-1 X D)_{ji} = x_ji d_i / d_j and (D^-1 X D)_{ij} = x_ij d_j / d_i
                c += sum[[j, i]] * d[i] / d[j];
                r += sum[[i, j]] * d[j] / d[i];
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            // scaling state i by f multiplies its column sum by f and divides its row sum
            let (s0, mut f) = (c + r, 1.0f64);
            while c < r / 2.0 && f < 2f64.powi(60) {
                f *= 2.0;
                c *= 2.0;
                r /= 2.0;
            }
            while c / 2.0 >= r && f > 2f64.powi(-60) {
                f /= 2.0;
                c /= 2.0;
                r *= 2.0;
            }
            if c + r < 0.95 * s0 {
                d[i] *= f;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    d
}

/// `||x||_F`, rounded up.
pub(super) fn frobenius_up(x: &Array2<f64>) -> f64 {
    inflate(x.iter().map(|v| v * v).sum::<f64>().sqrt(), x.len() + 2)
}

fn value(field: String, value: f64, bound: &'static str) -> SystemError {
    SystemError::Value {
        field,
        value,
        bound,
    }
}

/// The matrices of one list with their delays, each `rows x cols` (`rows` or `cols` `None`:
/// taken from the first matrix).
fn list(
    name: &'static str,
    delays: &'static str,
    mats: &[Rows],
    hs: &Option<Vec<f64>>,
    rows: &mut Option<usize>,
    cols: &mut Option<usize>,
) -> Result<Vec<(f64, Array2<f64>)>, SystemError> {
    let hs = hs.clone().unwrap_or_else(|| vec![0.0; mats.len()]);
    if hs.len() != mats.len() {
        return Err(SystemError::Lengths {
            matrices: name,
            m: mats.len(),
            delays,
            d: hs.len(),
        });
    }
    if mats.len() > MAX_TERMS {
        return Err(SystemError::TooLarge {
            what: name,
            got: mats.len(),
            limit: MAX_TERMS,
        });
    }
    let mut out = Vec::with_capacity(mats.len());
    for (k, (x, &h)) in mats.iter().zip(&hs).enumerate() {
        let field = format!("{name}[{k}]");
        if !(h.is_finite() && (0.0..=1e6).contains(&h)) {
            return Err(value(format!("{delays}[{k}]"), h, "must be in [0, 1e6]"));
        }
        let r = x.len();
        let c = x.first().map_or(0, Vec::len);
        let (want_r, want_c) = (*rows.get_or_insert(r), *cols.get_or_insert(c));
        if r != want_r || x.iter().any(|row| row.len() != want_c) {
            return Err(SystemError::Shape {
                field,
                n: want_r,
                got: format!("{r} rows of lengths {:?} (expected {want_c} columns)", {
                    x.iter().map(Vec::len).collect::<Vec<_>>()
                }),
            });
        }
        for row in x {
            for &v in row {
                if !(v.is_finite() && v.abs() <= 1e100) {
                    return Err(value(
                        field.clone(),
                        v,
                        "entries must be finite, |x| <= 1e100",
                    ));
                }
            }
        }
        out.push((h, Array2::from_shape_fn((r, c), |(i, j)| x[i][j])));
    }
    Ok(out)
}

impl IoSpec {
    /// The state equation as a system file (`A`, `hA`, `H`, `hH`, `E`; inputs and outputs
    /// dropped): what `roots --tds` and `stability --tds` root for an input-output file.
    pub fn state_equation(&self) -> crate::model::SystemSpec {
        crate::model::SystemSpec {
            a: (!self.a.is_empty()).then(|| self.a.clone()),
            ha: self.ha.clone(),
            h: (!self.h.is_empty()).then(|| self.h.clone()),
            hh: self.hh.clone(),
            e: self.e.clone(),
            ..crate::model::SystemSpec::default()
        }
    }

    /// The checked system: every matrix of its list's size (`A` `n x n`, `B` `n x m`, `C`
    /// `p x n`, `D` `p x m`), delays in `[0, 1e6]`, entries finite, at most
    /// [`crate::model::MAX_STATES`] states, [`MAX_CHANNELS`] inputs and outputs and
    /// [`crate::model::MAX_TERMS`] terms per list; at least one input and one output.
    pub fn to_system(&self) -> Result<IoSystem, SystemError> {
        let (mut n, mut m, mut p) = (None, None, None);
        if self.a.is_empty() && (!self.b.is_empty() || !self.c.is_empty()) {
            return Err(SystemError::Layout(
                "B or C without A (a system without states is G = D)",
            ));
        }
        let mut n2 = None;
        let a = list("A", "hA", &self.a, &self.ha, &mut n, &mut n2)?;
        if n != n2 {
            return Err(SystemError::Shape {
                field: "A[0]".into(),
                n: n.unwrap_or(0),
                got: format!("{} columns", n2.unwrap_or(0)),
            });
        }
        let states = n.unwrap_or(0);
        if states > MAX_STATES {
            return Err(SystemError::TooLarge {
                what: "states",
                got: states,
                limit: MAX_STATES,
            });
        }
        if !self.a.is_empty() && states == 0 {
            return Err(SystemError::Empty { field: "A[0]" });
        }
        let (e, h) = self.state_terms(states)?;
        let mut nb = (!self.a.is_empty()).then_some(states);
        let b = list("B", "hB", &self.b, &self.hb, &mut nb, &mut m)?;
        let mut nc = (!self.a.is_empty()).then_some(states);
        let c = list("C", "hC", &self.c, &self.hc, &mut p, &mut nc)?;
        let d = list("D", "hD", &self.d, &self.hd, &mut p, &mut m)?;
        if !self.a.is_empty() && (b.is_empty() || c.is_empty()) && d.is_empty() {
            return Err(SystemError::Layout(
                "A without B and C, or D (no input-output map)",
            ));
        }
        let (m, p) = (m.unwrap_or(0), p.unwrap_or(0));
        if m == 0 || p == 0 {
            return Err(SystemError::Layout(
                "no input or no output (empty B, C and D)",
            ));
        }
        for (what, got) in [("inputs", m), ("outputs", p)] {
            if got > MAX_CHANNELS {
                return Err(SystemError::TooLarge {
                    what,
                    got,
                    limit: MAX_CHANNELS,
                });
            }
        }
        let sys = IoSystem {
            n: states,
            m,
            p,
            e,
            h: Delayed::new(h),
            a: Delayed::new(a),
            b: Delayed::new(b),
            c: Delayed::new(c),
            d: Delayed::new(d),
        };
        sys.structure()?;
        if let Some(e) = &sys.e {
            Descriptor {
                e: e.clone(),
                terms: sys.tds(),
            }
            .validate()?;
        }
        Ok(sys)
    }

    /// `E` (`None` for the identity) and the neutral terms, checked against the `states`.
    #[allow(clippy::type_complexity)]
    fn state_terms(
        &self,
        states: usize,
    ) -> Result<(Option<Array2<f64>>, Vec<(f64, Array2<f64>)>), SystemError> {
        if self.a.is_empty() && (self.e.is_some() || !self.h.is_empty()) {
            return Err(SystemError::Pencil("E or H without A".into()));
        }
        let (mut r, mut c) = (Some(states), Some(states));
        let e = match &self.e {
            Some(rows) => {
                let e = list("E", "E", std::slice::from_ref(rows), &None, &mut r, &mut c)?;
                let e = e.into_iter().next().expect("one matrix").1;
                (e != Array2::<f64>::eye(states)).then_some(e)
            }
            None => None,
        };
        let h = list("H", "hH", &self.h, &self.hh, &mut r, &mut c)?;
        if let Some(k) = h.iter().position(|t| t.0 <= 0.0) {
            return Err(value(
                format!("hH[{k}]"),
                h[k].0,
                "must be > 0 (a neutral term's delay)",
            ));
        }
        Ok((e, h))
    }
}

/// `G(i w)` with its error and what the bounds between samples need.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// The computed `G(i w)` (`p x m`).
    pub g: Mat<Complex64>,
    /// `||G(i w) - g||_2 <= g_error`.
    pub g_error: f64,
    /// A lower bound of `sigma_min(i w I - A(i w))` (`+inf` without states); `<= 0` when
    /// it could not be proved positive.
    pub sigma_min: f64,
    /// The computed `sigma_min` of the characteristic matrix (an estimate).
    pub sigma_min_estimate: f64,
}

impl IoSystem {
    /// The input-output system of a time-delay system's force input (`tds.b`, the `input` of
    /// a mechanical file) to the states `outputs` (for the mechanical form `(q, q')`, index `k
    /// < dofs` is the displacement `q_k`: the receptance). Neutral terms (acceleration
    /// feedback) are kept as `H`. The state is scaled by powers of two ([`balance`]): the same
    /// `G` exactly, and a first-order mechanical form whose `||A||` is no longer `||M^-1 K||`
    /// against 1, which made `sigma_min(M(i w))` tiny up to `w ~ ||A||` and the certificate
    /// slow.
    pub fn from_tds(tds: &Tds, outputs: &[usize]) -> Result<Self, SystemError> {
        let n = tds.dimension();
        if tds.b.iter().all(|&x| x == 0.0) {
            return Err(SystemError::Layout(
                "no input: give the force's distribution as `input` (length dofs)",
            ));
        }
        if outputs.is_empty() || outputs.len() > MAX_CHANNELS {
            return Err(SystemError::TooLarge {
                what: "outputs",
                got: outputs.len(),
                limit: MAX_CHANNELS,
            });
        }
        if let Some(&k) = outputs.iter().find(|&&k| k >= n) {
            return Err(value(
                "output".into(),
                k as f64,
                "must be a state index below the system's dimension",
            ));
        }
        let mut a = vec![(0.0, tds.a0.clone())];
        a.extend(tds.delayed.iter().cloned());
        let d = balance(a.iter().chain(&tds.neutral).map(|t| &t.1), n);
        let similar =
            |x: &Array2<f64>| Array2::from_shape_fn((n, n), |(i, j)| x[[i, j]] * d[j] / d[i]);
        let a: Vec<(f64, Array2<f64>)> = a.iter().map(|(h, x)| (*h, similar(x))).collect();
        let h: Vec<(f64, Array2<f64>)> =
            tds.neutral.iter().map(|(g, x)| (*g, similar(x))).collect();
        let b = Array2::from_shape_fn((n, 1), |(i, _)| tds.b[i] / d[i]);
        let c = Array2::from_shape_fn(
            (outputs.len(), n),
            |(r, j)| {
                if outputs[r] == j { d[j] } else { 0.0 }
            },
        );
        Ok(IoSystem {
            n,
            m: 1,
            p: outputs.len(),
            e: None,
            h: Delayed::new(h),
            a: Delayed::new(a),
            b: Delayed::new(vec![(0.0, b)]),
            c: Delayed::new(vec![(0.0, c)]),
            d: Delayed::new(Vec::new()),
        })
    }

    /// The state equation as a time-delay system (for its roots; `E` apart).
    pub fn tds(&self) -> Tds {
        let n = self.n;
        let mut a0 = Array2::zeros((n, n));
        let mut delayed: Vec<(f64, Array2<f64>)> = Vec::new();
        for (h, x) in &self.a.terms {
            if *h == 0.0 {
                a0 += x;
            } else if let Some(t) = delayed.iter_mut().find(|t| t.0.to_bits() == h.to_bits()) {
                t.1 = &t.1 + x;
            } else {
                delayed.push((*h, x.clone()));
            }
        }
        let mut neutral: Vec<(f64, Array2<f64>)> = Vec::new();
        for (h, x) in &self.h.terms {
            match neutral.iter_mut().find(|t| t.0.to_bits() == h.to_bits()) {
                Some(t) => t.1 = &t.1 + x,
                None => neutral.push((*h, x.clone())),
            }
        }
        Tds {
            a0,
            delayed,
            neutral,
            b: Array1::zeros(n),
        }
    }

    /// `M(i w) = i w (E + H(i w)) - A(i w)` and its entries' rounding (Frobenius).
    pub fn characteristic(&self, w: f64) -> (Mat<Complex64>, f64) {
        if !self.is_retarded() {
            return self.pencil_at(w);
        }
        let (mut mat, err) = self.a.at(w, self.n, self.n);
        for i in 0..self.n {
            for j in 0..self.n {
                mat[(i, j)] = -mat[(i, j)];
            }
            mat[(i, i)] += Complex64::new(0.0, w);
        }
        (
            mat,
            add_up(err, mul_up(U, w.abs() * (self.n as f64).sqrt())),
        )
    }

    /// [`characteristic`](Self::characteristic) with `E` or `H`: `K = E + H(i w)` (one sum
    /// per entry), `i w K` (two real products per entry), less `A(i w)` (one sum).
    fn pencil_at(&self, w: f64) -> (Mat<Complex64>, f64) {
        let n = self.n;
        let (a, a_err) = self.a.at(w, n, n);
        let (mut k, h_err) = self.h.at(w, n, n);
        for i in 0..n {
            match &self.e {
                Some(e) => {
                    for j in 0..n {
                        k[(i, j)] += e[[i, j]];
                    }
                }
                None => k[(i, i)] += 1.0,
            }
        }
        let k_fro = frobenius_up_c(&k);
        let iw = Complex64::new(0.0, w);
        let mat = Mat::<Complex64>::from_fn(n, n, |i, j| iw * k[(i, j)] - a[(i, j)]);
        let wk = mul_up(w.abs(), add_up(h_err, mul_up(3.0 * U, k_fro)));
        let err = add_up(add_up(a_err, wk), mul_up(U, frobenius_up_c(&mat)));
        (mat, inflate(err, 4))
    }

    /// `G(i w)` by an LU solve, its error from the residual: with `X^` the computed
    /// `M^{-1} B`, `||X - X^|| <= ||B - M X^|| / sigma_min(M)`, every norm Frobenius and
    /// rounded up, the SVD's `sigma_min` lowered by its backward error `gamma(64 n) ||M||_F`
    /// and by the entries' rounding (`docs/theory.md` 17.2).
    pub fn eval(&self, w: f64) -> Evaluation {
        let (p, m, n) = (self.p, self.m, self.n);
        let (d, d_err) = self.d.at(w, p, m);
        if n == 0 {
            return Evaluation {
                g: d,
                g_error: d_err,
                sigma_min: f64::INFINITY,
                sigma_min_estimate: f64::INFINITY,
            };
        }
        let (mat, m_err) = self.characteristic(w);
        let (b, b_err) = self.b.at(w, n, m);
        let (c, c_err) = self.c.at(w, p, n);
        let fro = frobenius_up_c;
        let m_fro = fro(&mat);
        let estimate = mat
            .singular_values()
            .ok()
            .and_then(|s| s.last().copied())
            .unwrap_or(0.0);
        let sigma_min = estimate - mul_up(gamma(64 * n), m_fro) - m_err;
        let x = mat.partial_piv_lu().solve(&b);
        let residual = &b - &mat * &x;
        let x_fro = fro(&x);
        // the residual's own rounding, componentwise: gamma(2 n + 4) (|M| |X^| + |B|) (complex
        // products and sums: two real roundings per complex operation)
        let moduli = |a: &Mat<Complex64>| {
            Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| {
                crate::interval::rounding::modulus_up(a[(i, j)].re, a[(i, j)].im)
            })
        };
        let products = &moduli(&mat) * &moduli(&x) + &moduli(&b);
        let products_fro = inflate(
            (0..n)
                .flat_map(|i| (0..m).map(move |j| (i, j)))
                .map(|(i, j)| products[(i, j)] * products[(i, j)])
                .sum::<f64>()
                .sqrt(),
            2 * n * m + n + 4,
        );
        let res = add_up(
            add_up(fro(&residual), mul_up(gamma(2 * n + 4), products_fro)),
            add_up(mul_up(m_err, x_fro), b_err),
        );
        let x_err = if sigma_min > 0.0 {
            up_div(res, sigma_min)
        } else {
            f64::INFINITY
        };
        let g = &c * &x + &d;
        let g_error = add_up(
            add_up(
                mul_up(self.c.norm, x_err),
                mul_up(c_err, add_up(x_fro, x_err)),
            ),
            add_up(
                mul_up(gamma(n + 2), add_up(mul_up(fro(&c), x_fro), fro(&d))),
                d_err,
            ),
        );
        Evaluation {
            g,
            g_error,
            sigma_min,
            sigma_min_estimate: estimate,
        }
    }

    /// A bound of `||G'(i w)||` (derivative in `w`) over an interval of `|w| <= v` where
    /// `||M(i w)^{-1}|| <= rho`: `C' R B + C R M' R B + C R B' + D'` with `||M'||` bounded by
    /// [`resolvent_slope`](Self::resolvent_slope).
    pub fn slope(&self, rho: f64, v: f64) -> f64 {
        if self.n == 0 {
            return self.d.slope;
        }
        let ms = self.resolvent_slope(v);
        let (b, c) = (&self.b, &self.c);
        let terms = [
            mul_up(mul_up(c.slope, rho), b.norm),
            mul_up(mul_up(mul_up(c.norm, rho), mul_up(rho, ms)), b.norm),
            mul_up(mul_up(c.norm, rho), b.slope),
            self.d.slope,
        ];
        terms.iter().fold(0.0, |acc, &t| add_up(acc, t))
    }

    /// A bound of `||G''(i w)||` over an interval where `||R|| <= rho` (`R = M^{-1}`): the
    /// product rule on `C R B + D` with `||R'|| <= rho^2 ||M'||`, `||R''|| <= 2 rho^3
    /// ||M'||^2 + rho^2 ||M''||` and `||M''|| <= sum_i hA_i^2 ||A_i||` (retarded; with neutral
    /// terms `M'' = 2 i H' + i w H'' - A''` adds `2 sum_k hH_k ||H_k|| + v sum_k hH_k^2 ||H_k||`),
    /// on an interval of `|w| <= v`.
    pub fn curvature(&self, rho: f64, v: f64) -> f64 {
        if self.n == 0 {
            return self.d.curvature;
        }
        let m1 = self.resolvent_slope(v);
        let m2 = if self.h.terms.is_empty() {
            self.a.curvature
        } else {
            add_up(
                self.a.curvature,
                add_up(mul_up(2.0, self.h.slope), mul_up(v, self.h.curvature)),
            )
        };
        let r1 = mul_up(mul_up(rho, rho), m1);
        let r2 = add_up(
            mul_up(2.0, mul_up(mul_up(r1, rho), m1)),
            mul_up(mul_up(rho, rho), m2),
        );
        let (b, c) = (&self.b, &self.c);
        let terms = [
            mul_up(mul_up(c.curvature, rho), b.norm),
            mul_up(2.0, mul_up(mul_up(c.slope, r1), b.norm)),
            mul_up(2.0, mul_up(mul_up(c.slope, rho), b.slope)),
            mul_up(mul_up(c.norm, r2), b.norm),
            mul_up(2.0, mul_up(mul_up(c.norm, r1), b.slope)),
            mul_up(mul_up(c.norm, rho), b.curvature),
            self.d.curvature,
        ];
        terms.iter().fold(0.0, |acc, &t| add_up(acc, t))
    }

    /// A bound of `||M'(i w)||` for `|w| <= v`, the characteristic matrix's derivative in `w`
    /// (also how fast `sigma_min(M(i w))` can change): `1 + sum_i hA_i ||A_i||` for a retarded
    /// system; with `E` and `H`, `M' = i (E + H) + i w H' - A'` gives `||E|| + sum_k ||H_k|| + v
    /// sum_k hH_k ||H_k|| + sum_i hA_i ||A_i||`.
    pub fn resolvent_slope(&self, v: f64) -> f64 {
        if self.is_retarded() {
            return add_up(1.0, self.a.slope);
        }
        let e = self.e.as_ref().map_or(1.0, frobenius_up);
        add_up(
            add_up(e, self.h.norm),
            add_up(mul_up(v.abs(), self.h.slope), self.a.slope),
        )
    }
}

fn up_div(a: f64, b: f64) -> f64 {
    crate::interval::rounding::up(a / b)
}

/// The largest singular value of `g` and a bound on its rounding (the SVD's backward error
/// `gamma(64 max(p, m)) ||g||_F`).
pub fn sigma_max(g: &Mat<Complex64>) -> (f64, f64) {
    let (r, c) = (g.nrows(), g.ncols());
    if r == 1 && c == 1 {
        let z = g[(0, 0)];
        return (z.norm(), mul_up(2.0 * U, z.norm()));
    }
    let fro = frobenius_up_c(g);
    let top = g
        .singular_values()
        .ok()
        .and_then(|s| s.first().copied())
        .unwrap_or(fro);
    (top, mul_up(gamma(64 * r.max(c)), fro))
}

/// The Frobenius norm of a complex matrix, rounded up (a bound of its spectral norm).
pub(crate) fn frobenius_up_c(x: &Mat<Complex64>) -> f64 {
    let s: f64 = (0..x.nrows())
        .flat_map(|i| (0..x.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| x[(i, j)].norm_sqr())
        .sum();
    inflate(s.sqrt(), x.nrows() * x.ncols() + 2)
}
