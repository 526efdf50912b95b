//! The determinant through the delay-free modes, for grid maps (`docs/theory.md` 12.6).
//!
//! Where the delayed terms touch few rows `R` (`p` of them) and columns `C` (`q`) of the state,
//! `Delta(s) = sum_j A_j e^{-s tau_j} - s sum_k H_k e^{-s g_k} = E_R D(s) E_C^T` with a `p x q`
//! block `D(s)`, and
//!
//! ```text
//! det M(s) = det(s I - A0) det(I_p - D(s) G(s)),   G(s) = E_C^T (s I - A0)^{-1} E_R
//!          = prod_i (s - lambda_i) det(I_p - D(s) sum_i c_i r_i^T / (s - lambda_i))
//! ```
//!
//! from one eigendecomposition `A0 = V diag(lambda) V^{-1}` (`c_i`: the rows `C` of the `i`-th
//! eigenvector, `r_i`: the columns `R` of the `i`-th row of `V^{-1}`). A node then costs `n p q`
//! multiplications instead of an `n^3` factorisation. Only the map uses it: a grid needs the
//! signs of `Re f` and `Im f`, which the positive factor `|prod (s - lambda_i)|` does not change,
//! so the map returns `f / |det(s I - A0)|` (no overflow whatever `n`). Newton's method, the
//! contour steps and the enclosures keep the factorisation of `M(s)` itself: nothing certified
//! rests on the modes, and a decomposition that does not reproduce the factorised determinant
//! at probe points is not used.

use super::lu::{Dense, Lu};
use faer::Mat;
use faer::linalg::solvers::Solve;
use num_complex::Complex64;

/// The modal form of the delay-free part and the rows and columns the delays touch.
#[derive(Debug, Clone)]
pub(super) struct Modal {
    /// The eigenvalues of `A0`.
    lambda: Vec<Complex64>,
    /// `c_i`, row-major `n x q`.
    c: Vec<Complex64>,
    /// `r_i`, row-major `n x p`.
    r: Vec<Complex64>,
    /// The rows `R`, then the columns `C`, of the state touched by the delayed terms.
    pub(super) rows: Vec<usize>,
    pub(super) cols: Vec<usize>,
}

/// The modal form is worth it when the delayed block is this much smaller than the state.
const MAX_BLOCK_FRACTION: usize = 4;

impl Modal {
    /// The modal form of the balanced `a0` (row-major `n x n`) for delayed terms touching
    /// `rows` and `cols`; `None` when the block is not small against `n` or the eigenvectors
    /// are not usable (non-finite, or numerically singular).
    pub(super) fn new(a0: &[f64], n: usize, rows: Vec<usize>, cols: Vec<usize>) -> Option<Self> {
        let (p, q) = (rows.len(), cols.len());
        if n < 8 || p == 0 || q == 0 || p * q * MAX_BLOCK_FRACTION > n {
            return None;
        }
        let a = Mat::<f64>::from_fn(n, n, |i, j| a0[i * n + j]);
        let evd = a.eigen().ok()?;
        let (v, s) = (evd.U(), evd.S());
        let lambda: Vec<Complex64> = (0..n).map(|i| s.column_vector()[i]).collect();
        let vm = Mat::<Complex64>::from_fn(n, n, |i, j| v[(i, j)]);
        let er = Mat::<Complex64>::from_fn(n, p, |i, k| {
            Complex64::new(if i == rows[k] { 1.0 } else { 0.0 }, 0.0)
        });
        let x = vm.partial_piv_lu().solve(&er);
        let c: Vec<Complex64> = (0..n)
            .flat_map(|i| cols.iter().map(move |&j| (i, j)))
            .map(|(i, j)| vm[(j, i)])
            .collect();
        let r: Vec<Complex64> = (0..n)
            .flat_map(|i| (0..p).map(move |k| (i, k)))
            .map(|(i, k)| x[(i, k)])
            .collect();
        let finite = |v: &[Complex64]| v.iter().all(|z| z.is_finite());
        (finite(&lambda) && finite(&c) && finite(&r)).then_some(Self {
            lambda,
            c,
            r,
            rows,
            cols,
        })
    }

    /// The resolvent's block at `s`: `G = sum_i c_i r_i^T / (s - lambda_i)` (row-major
    /// `q x p`), with `derivative` also `G' = -sum_i c_i r_i^T / (s - lambda_i)^2`, the phase of
    /// `det(s I - A0) = prod (s - lambda_i)` and `sum_i 1 / (s - lambda_i)`; `None` at an
    /// eigenvalue.
    fn resolvent(&self, s: Complex64, derivative: bool) -> Option<Resolvent> {
        let (p, q) = (self.rows.len(), self.cols.len());
        let zero = Complex64::new(0.0, 0.0);
        let mut out = Resolvent {
            g: vec![zero; q * p],
            dg: vec![zero; if derivative { q * p } else { 0 }],
            phase: Complex64::new(1.0, 0.0),
            trace: zero,
        };
        for (i, &l) in self.lambda.iter().enumerate() {
            let z = s - l;
            let size = z.norm();
            if size == 0.0 {
                return None;
            }
            out.phase *= z / size;
            // renormalise the phase now and then: rounding in a long product of unit numbers
            if i % 64 == 63 {
                out.phase /= out.phase.norm();
            }
            let w = 1.0 / z;
            out.trace += w;
            let ci = &self.c[i * q..(i + 1) * q];
            let ri = &self.r[i * p..(i + 1) * p];
            for (a, &cv) in ci.iter().enumerate() {
                let cw = cv * w;
                for (b, &rv) in ri.iter().enumerate() {
                    out.g[a * p + b] += cw * rv;
                    if derivative {
                        out.dg[a * p + b] -= cw * w * rv;
                    }
                }
            }
        }
        Some(out)
    }

    /// `I_p - D X` for a `q x p` block `X` (row-major `p x p`).
    fn identity_minus(&self, d: &[Complex64], x: &[Complex64]) -> Dense {
        let (p, q) = (self.rows.len(), self.cols.len());
        let mut m = Dense::zeros(p, p);
        for a in 0..p {
            m[(a, a)] = Complex64::new(1.0, 0.0);
            for b in 0..p {
                for k in 0..q {
                    m[(a, b)] -= d[a * q + k] * x[k * p + b];
                }
            }
        }
        m
    }

    /// `f'(s) / f(s)` for `f = det M` with the delayed block `d = D(s)` and its derivative
    /// `dd = D'(s)`: `sum_i 1 / (s - lambda_i) + tr(N^{-1} N')` with `N = I_p - D G`,
    /// `N' = -(D' G + D G')`; `None` at an eigenvalue or where `N` is singular.
    pub(super) fn log_derivative(
        &self,
        s: Complex64,
        d: &[Complex64],
        dd: &[Complex64],
    ) -> Option<Complex64> {
        let p = self.rows.len();
        let r = self.resolvent(s, true)?;
        let n = self.identity_minus(d, &r.g);
        // -N' = D' G + D G' = 2 I - (I - D' G) - (I - D G')
        let (a, b) = (self.identity_minus(dd, &r.g), self.identity_minus(d, &r.dg));
        let mut minus_dn = Dense::zeros(p, p);
        for i in 0..p {
            for j in 0..p {
                let unit = if i == j { 2.0 } else { 0.0 };
                minus_dn[(i, j)] = Complex64::new(unit, 0.0) - a[(i, j)] - b[(i, j)];
            }
        }
        let x = Lu::new(n).solve(minus_dn);
        let trace: Complex64 = (0..p).map(|a| x[(a, a)]).sum();
        let out = r.trace - trace;
        out.is_finite().then_some(out)
    }

    /// `det M(s) / |det(s I - A0)|` for the delayed block `d = D(s)` (row-major `p x q`).
    pub(super) fn scaled_value(&self, s: Complex64, d: &[Complex64]) -> Complex64 {
        match self.resolvent(s, false) {
            Some(r) => r.phase * Lu::new(self.identity_minus(d, &r.g)).det(),
            None => Complex64::new(f64::NAN, f64::NAN),
        }
    }
}

/// [`Modal::resolvent`]'s parts.
struct Resolvent {
    g: Vec<Complex64>,
    dg: Vec<Complex64>,
    phase: Complex64,
    /// `sum_i 1 / (s - lambda_i) = tr (s I - A0)^{-1}`.
    trace: Complex64,
}
