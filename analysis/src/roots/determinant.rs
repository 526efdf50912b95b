//! The characteristic function of a matrix system, `f(s) = det M(s)` with
//! `M(s) = s (I + sum_k H_k e^{-s g_k}) - A0 - sum_j A_j e^{-s tau_j}` (`docs/theory.md` (26)),
//! evaluated without expansion: an LU factorisation with partial pivoting (module `lu`) gives
//! the determinant, and the
//! same factors give `f'(s) = f(s) tr(M(s)^{-1} M'(s))` for Newton's method and `||M(s)^{-1}||`
//! for the certified contour steps ((27)).
//!
//! Every matrix is stored balanced, `D^{-1} A D` with one diagonal `D` of powers of two for the
//! whole system ([`balance`]): an exact similarity, so `det M(s)` is the same number, while the
//! norms that size the certified steps and enclosures no longer depend on the units of the
//! state (a mechanical system's velocities in m/s or in units of `sqrt(k/m)`).

mod bordered;

use super::bound;
use super::collocation::{self, GeneratorTerm};
use super::function::{Characteristic, RootMeasures, THETA, ratio};
use super::geometry::{Nodes, map_by};
use super::lu::{Dense, Lu, log_product};
use super::modal::Modal;
use super::problem::{grid_nodes, grid_step_heuristic};
use super::second_order_bound::SecondOrderBound;
use crate::interval::rounding::{
    U, add_up, down, exp_m1_up, exp_up, gamma, inflate, modulus_up, mul_up, up,
};
use crate::model::{SecondOrderSystem, Tds};
use crate::quasipoly::{Kind, modulus};
use faer::Mat;
use ndarray::Array2;
use num_complex::Complex64;

/// A term `e^{-s delay} matrix`, stored balanced, with its spectral norms.
#[derive(Debug, Clone)]
pub(super) struct Term {
    pub(super) delay: f64,
    /// Row-major entries of the balanced matrix `D^{-1} matrix D` ([`balance`]).
    pub(super) entries: Vec<f64>,
    /// `||D^{-1} matrix D||_2`, the norm of `entries`.
    pub(super) norm: f64,
    /// `||matrix||_2` as given (a second bound on the roots: the smaller of the two holds).
    plain: f64,
    /// The nonzero entries of `entries` as `(row, column, value)`, row by row: structures
    /// and actuators give sparse matrices, and `M(s)` is assembled from these alone.
    nonzeros: Vec<(usize, usize, f64)>,
    /// `sum_j |entries_ij|` per row `i`.
    row_abs: Vec<f64>,
    /// The columns with a nonzero entry, ascending.
    cols: Vec<usize>,
    /// The matrix's rank: `e^{-s delay}` appears in `det M(s)` to at most this power.
    rank: usize,
    /// Whether this is an `H_k` (the term `s e^{-s g_k} H_k` of a neutral system).
    neutral: bool,
}

/// `det M(s)` of a matrix system, a [`Characteristic`] for the root finder.
#[derive(Debug, Clone)]
pub struct Determinant {
    n: usize,
    /// `A0` and the `A_j` (undelayed first, delay 0).
    a: Vec<Term>,
    /// The `H_k` of a neutral system.
    h: Vec<Term>,
    /// Supremum of the real parts of the difference operator's roots, bounded from the norms
    /// (neutral systems).
    strong_bound: Option<f64>,
    /// The exact strip for one neutral delay (from the eigenvalues of `H`).
    strip: Option<[f64; 2]>,
    /// The longest single delay (at least `f64::MIN_POSITIVE`).
    longest: f64,
    /// The longest delay of the expanded determinant ([`Characteristic::max_delay`]).
    expanded: f64,
    /// The delay-free modes, where the delayed terms touch few rows and columns (grid maps).
    modal: Option<Modal>,
    /// The eigenvalues of `A0` and of `A0 + sum_j A_j` (delays 0) in the closed upper
    /// half-plane: Newton's starting points ([`Characteristic::candidates`]).
    candidates: Vec<Complex64>,
    /// For a mechanical system, the bound on `|s|` from its second-order form (28b).
    second_order: Option<SecondOrderBound>,
}

/// An upper bound on `|e^{-w t} - 1 + w t|` for `|w t| <= x`: `e^x - 1 - x`, taken as `x^2 e^x
/// / 2` for small `x`, where the subtraction would cancel (the series `sum_k x^k / k!` from `k =
/// 2` is at most `x^2 / 2` times `e^x`).
fn second_order_rest(x: f64) -> f64 {
    if x < 0.1 {
        0.5 * x * x * x.exp()
    } else {
        x.exp_m1() - x
    }
}

/// The largest singular value and the numerical rank (singular values above `1e-12` of the
/// largest) of `m`, from one SVD; if the SVD does not converge, the Frobenius norm (which
/// bounds the spectral norm) and full rank.
///
/// The norm is an upper bound for the certificates (theory 16.4): the SVD's largest value
/// enlarged by `gamma(64 max(r, c))` (its backward error), never above the Frobenius norm
/// rounded up.
fn norm_and_rank(m: &Array2<f64>) -> (f64, usize) {
    let (r, c) = m.dim();
    let frobenius = inflate(m.iter().map(|x| x * x).sum::<f64>().sqrt(), r * c + 2);
    let fm = Mat::<f64>::from_fn(r, c, |i, j| m[[i, j]]);
    match fm.singular_values() {
        Ok(sv) => {
            let top = sv.first().copied().unwrap_or(0.0);
            (
                mul_up(top, 1.0 + gamma(64 * r.max(c))).min(frobenius),
                sv.iter().filter(|&&x| x > 1e-12 * top && x > 0.0).count(),
            )
        }
        Err(_) => (frobenius, r.min(c)),
    }
}

/// A term with its balanced entries `D^{-1} m D`, both spectral norms and its rank.
fn term(delay: f64, m: &Array2<f64>, d: &[f64]) -> Term {
    let (plain, rank) = norm_and_rank(m);
    let scaled = Array2::from_shape_fn(m.dim(), |(i, j)| m[[i, j]] * d[j] / d[i]);
    let nonzeros = scaled
        .indexed_iter()
        .filter(|(_, x)| **x != 0.0)
        .map(|((i, j), &x)| (i, j, x))
        .collect();
    let row_abs = scaled
        .rows()
        .into_iter()
        .map(|r| r.iter().map(|x| x.abs()).sum())
        .collect();
    let cols = (0..scaled.ncols())
        .filter(|&j| scaled.column(j).iter().any(|&x| x != 0.0))
        .collect();
    Term {
        delay,
        entries: scaled.iter().copied().collect(),
        norm: norm_and_rank(&scaled).0,
        plain,
        nonzeros,
        row_abs,
        cols,
        rank,
        neutral: false,
    }
}

/// Whether scaling by `d` keeps every entry exact: powers of two change only the exponent,
/// unless a product overflows or falls into the subnormal range.
fn exact_scaling(mats: &[&Array2<f64>], d: &[f64]) -> bool {
    mats.iter().all(|m| {
        m.indexed_iter().all(|((i, j), &x)| {
            let y = x * d[j] / d[i];
            x == 0.0 || (y.is_finite() && y.abs() >= f64::MIN_POSITIVE)
        })
    })
}

/// A diagonal similarity `D` (powers of two, so exact) that balances the row and column sums
/// of `sum |A_j| + sum |H_k|` (Osborne's iteration, as LAPACK's `gebal`). The characteristic
/// matrix's determinant is invariant under `X -> D^{-1} X D`, so the norms of the balanced
/// terms bound the roots as well, and much tighter for a mechanical system: `[[0, I], [-M^-1 K,
/// -M^-1 C]]` has norm `~k/m`, its balanced form `~sqrt(k/m)`, the size of its roots.
fn balance(mats: &[&Array2<f64>], n: usize) -> Vec<f64> {
    let mut s = vec![0.0; n * n];
    for m in mats {
        for i in 0..n {
            for j in 0..n {
                s[i * n + j] += m[[i, j]].abs();
            }
        }
    }
    let mut d = vec![1.0f64; n];
    for _ in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let (mut row, mut col) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                row += s[i * n + j] * d[j] / d[i];
                col += s[j * n + i] * d[i] / d[j];
            }
            if row == 0.0 || col == 0.0 || !row.is_finite() || !col.is_finite() {
                continue;
            }
            // scale d_i by the power of two f nearest sqrt(row / col): columns times f, rows
            // divided by f
            let power = (0.5 * (row / col).log2()).round();
            let f = power.exp2();
            if power.abs() >= 1.0 && (col * f + row / f) < 0.95 * (col + row) {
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

/// The eigenvalues with `Im >= 0` of `A0` and, for a retarded system with delays, of
/// `A0 + sum_j A_j` (every delay 0): the roots of a structure whose delayed terms are weak or
/// short sit near them. Empty if an eigenvalue solver fails (they only save work).
fn delay_free_eigenvalues(tds: &Tds) -> Vec<Complex64> {
    let n = tds.dimension();
    let mut sets = vec![tds.a0.clone()];
    if tds.neutral.is_empty() && !tds.delayed.is_empty() {
        let mut sum = tds.a0.clone();
        for (_, m) in &tds.delayed {
            sum += m;
        }
        sets.push(sum);
    }
    let mut out = Vec::new();
    for m in sets {
        let fm = Mat::<f64>::from_fn(n, n, |i, j| m[[i, j]]);
        if let Ok(values) = fm.eigenvalues() {
            out.extend(values.into_iter().filter(|z| z.im >= 0.0 && z.is_finite()));
        }
    }
    out
}

/// `det M(s)` in log form and the factors it came from ([`Determinant::log_value`]).
struct LogValue {
    phase: Complex64,
    /// `ln |det M(s)|`.
    ln_det: f64,
    /// `ln |det D^{-1} M(s)|`, the relative residual's logarithm.
    ln_scaled: f64,
    lu: Lu,
    /// `D^{-1} M'(s)` (empty unless asked for).
    dm: Dense,
    /// The row sizes `D`.
    d: Vec<f64>,
}

impl LogValue {
    /// `tr(M^{-1} M'(s))` from the factors.
    fn log_derivative(self) -> Complex64 {
        let x = self.lu.solve(self.dm);
        (0..x.rows).map(|i| x[(i, i)]).sum()
    }
}

/// Whether a modal Newton correction is large enough to take as it is: the last steps, which
/// decide where the iteration stops, come from the factorisation.
fn modal_step_is_coarse(step: Complex64, s: Complex64) -> bool {
    step.norm() > 1e-6 * s.norm().max(1.0)
}

/// The largest `|ln|v||` a value is given with: `det M(s)` of a few dozen states leaves the
/// floating-point range (a product of `n` row sizes), while the argument principle and the
/// grid read only phases and signs, and Newton's method only the ratio `f / f'`. `e^300` keeps
/// the squares that complex division forms (`|f'|^2` in `f / f'`) finite.
const LN_RANGE: f64 = 300.0;

/// `phase e^{a}` with `a = ln |det M|` moved into `[-LN_RANGE, LN_RANGE]`, and `a + ln |t|` too
/// where a derivative `f' = f t` comes with it; 0 for a singular matrix.
pub(super) fn representable(phase: Complex64, ln_det: f64, ln_t: f64) -> (Complex64, f64) {
    if ln_det == f64::NEG_INFINITY {
        return (Complex64::new(0.0, 0.0), 0.0);
    }
    let a = ln_det
        .min(LN_RANGE - ln_t.max(0.0))
        .max(-LN_RANGE - ln_t.min(0.0))
        .clamp(-LN_RANGE, LN_RANGE);
    (phase * a.exp(), a)
}

/// The root of the decreasing `x -> sum c e^{-d x} - 1`, if it has one (rounded up).
fn solve_decreasing(pairs: &[(f64, f64)]) -> Option<f64> {
    bound::bisect_decreasing(&|x: f64| {
        pairs.iter().map(|&(d, c)| c * (-d * x).exp()).sum::<f64>() - 1.0
    })
    .map(|(_, hi)| hi)
}

impl Determinant {
    /// The characteristic function of `tds` (its input `b` plays no part).
    pub fn new(tds: &Tds) -> Self {
        let n = tds.dimension();
        let all: Vec<&Array2<f64>> = std::iter::once(&tds.a0)
            .chain(tds.delayed.iter().map(|(_, m)| m))
            .chain(tds.neutral.iter().map(|(_, m)| m))
            .collect();
        let mut scale = balance(&all, n);
        if !exact_scaling(&all, &scale) {
            scale = vec![1.0; n];
        }
        let mut a = vec![term(0.0, &tds.a0, &scale)];
        a.extend(tds.delayed.iter().map(|(d, m)| term(*d, m, &scale)));
        let h: Vec<Term> = tds
            .neutral
            .iter()
            .filter(|(_, m)| m.iter().any(|&x| x != 0.0))
            .map(|(d, m)| Term {
                neutral: true,
                ..term(*d, m, &scale)
            })
            .collect();
        // either set of norms bounds the strong abscissa; the smaller root is the better bound
        let strong_bound = if h.is_empty() {
            None
        } else {
            let plain: Vec<(f64, f64)> = h.iter().map(|t| (t.delay, t.plain)).collect();
            let balanced: Vec<(f64, f64)> = h.iter().map(|t| (t.delay, t.norm)).collect();
            match (solve_decreasing(&plain), solve_decreasing(&balanced)) {
                (Some(x), Some(y)) => Some(x.min(y)),
                (x, y) => x.or(y),
            }
        };
        // one neutral delay g: det(I + H e^{-s g}) = 0 iff e^{-s g} = -1/mu, mu an eigenvalue
        // of H, so the chains sit at Re s = ln|mu| / g
        let strip = match tds.neutral.as_slice() {
            [(g, m)] if !h.is_empty() => {
                let fm = Mat::<f64>::from_fn(n, n, |i, j| m[[i, j]]);
                fm.eigenvalues().ok().and_then(|mu| {
                    let re: Vec<f64> = mu
                        .iter()
                        .map(|z| modulus(*z))
                        .filter(|&r| r > 0.0)
                        .map(|r| r.ln() / g)
                        .collect();
                    let lo = re.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = re.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    (lo.is_finite() && hi.is_finite()).then_some([lo, hi])
                })
            }
            _ => None,
        };
        let longest = a
            .iter()
            .chain(&h)
            .map(|t| t.delay)
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let expanded = a[1..]
            .iter()
            .chain(&h)
            .map(|t| t.rank as f64 * t.delay)
            .sum();
        // the balancing is exact (`exact_scaling`): the balanced terms touch the same rows
        // and columns
        let modal = Modal::new(
            &a[0].entries,
            n,
            tds.delayed_support(true),
            tds.delayed_support(false),
        );
        let candidates = delay_free_eigenvalues(tds);
        Self {
            n,
            a,
            h,
            strong_bound,
            strip,
            longest,
            expanded,
            modal,
            candidates,
            second_order: None,
        }
    }

    /// The same determinant, with the bound on `|s|` of the mechanical system `sys` it was
    /// built from (theory (28b)): `--above` and the rightmost roots then search `|s| <=
    /// min(R_28, R_28b)`, much less where delayed position terms dominate.
    pub fn with_second_order(mut self, sys: &SecondOrderSystem) -> Self {
        self.second_order = SecondOrderBound::new(sys);
        self
    }

    /// Which evaluation maps grids: `modal` (the delay-free modes and the delayed block,
    /// theory 12.6) or `lu` (a factorisation per node).
    pub fn grid_method(&self) -> &'static str {
        if self.modal.is_some() { "modal" } else { "lu" }
    }

    /// The delayed block `D(s)` on the modal form's rows and columns (row-major `p x q`):
    /// `sum_j A_j e^{-s tau_j} - s sum_k H_k e^{-s g_k}` restricted to them.
    fn delayed_block(&self, modal: &Modal, s: Complex64) -> Vec<Complex64> {
        self.block_with(modal, |t| {
            let e = (-t.delay * s).exp();
            if t.neutral { -s * e } else { e }
        })
    }

    /// `D'(s)`, the derivative of [`Self::delayed_block`]: `-tau_j e^{-s tau_j}` per delayed
    /// term, `-(1 - s g_k) e^{-s g_k}` per neutral one.
    fn delayed_block_derivative(&self, modal: &Modal, s: Complex64) -> Vec<Complex64> {
        self.block_with(modal, |t| {
            let e = (-t.delay * s).exp();
            if t.neutral {
                -(1.0 - s * t.delay) * e
            } else {
                -t.delay * e
            }
        })
    }

    /// `sum_terms weight(term) entries` on the modal form's rows and columns.
    fn block_with(&self, modal: &Modal, weight: impl Fn(&Term) -> Complex64) -> Vec<Complex64> {
        let n = self.n;
        let (rows, cols) = (&modal.rows, &modal.cols);
        let mut d = vec![Complex64::new(0.0, 0.0); rows.len() * cols.len()];
        for t in self.a[1..].iter().chain(&self.h) {
            let e = weight(t);
            for (a, &i) in rows.iter().enumerate() {
                for (b, &j) in cols.iter().enumerate() {
                    let x = t.entries[i * n + j];
                    if x != 0.0 {
                        d[a * cols.len() + b] += e * x;
                    }
                }
            }
        }
        d
    }

    /// Whether the modal form reproduces the phase of the factorised determinant to `1e-6` at
    /// three nodes of a grid (its modulus differs by the positive factor it leaves out).
    fn modal_agrees(&self, modal: &Modal, nodes: &Nodes) -> bool {
        let probes = [
            nodes.at(0, 0),
            nodes.at(nodes.ny / 2, nodes.nx / 2),
            nodes.at(nodes.ny - 1, nodes.nx - 1),
        ];
        probes.iter().all(|&s| {
            let exact = self.value(s);
            let fast = modal.scaled_value(s, &self.delayed_block(modal, s));
            let (ne, nf) = (exact.norm(), fast.norm());
            ne.is_finite()
                && ne > 0.0
                && nf.is_finite()
                && nf > 0.0
                && (exact / ne - fast / nf).norm() <= 1e-6
        })
    }

    /// The path (`determinant-modal` or `determinant-lu`) and the dimension, for reports.
    pub fn facts(&self) -> super::MatrixFacts {
        super::MatrixFacts {
            method: if self.modal.is_some() {
                "determinant-modal"
            } else {
                "determinant-lu"
            },
            dimension: self.n,
            strong_abscissa_bound: self.strong_bound,
        }
    }

    /// The state dimension.
    pub fn dimension(&self) -> usize {
        self.n
    }

    /// For a neutral system, an upper bound on the strong spectral abscissa of its difference
    /// operator `I + sum_k H_k e^{-s g_k}`: the root `c` of `sum_k ||H_k||_2 e^{-g_k c} = 1`.
    /// Right of it the operator is invertible for any delays, so at most finitely many roots
    /// lie right of any line `Re s = sigma > c`.
    pub fn strong_abscissa_bound(&self) -> Option<f64> {
        self.strong_bound
    }

    /// `det M(s)` as `(phase, ln |det M(s)|, ln |det D^{-1} M(s)|)` from a factorisation of
    /// the row-scaled matrix, with the factorisation, `D^{-1} M'(s)` (if asked for) and `D`.
    fn log_value(&self, s: Complex64, derivative: bool) -> LogValue {
        let (m, dm, d) = self.matrices(s, derivative);
        let lu = Lu::new(m);
        let (phase, ln_scaled) = lu.log_det();
        let (_, ln_rows) = log_product(
            Complex64::new(1.0, 0.0),
            d.iter().map(|&x| Complex64::new(x, 0.0)),
        );
        LogValue {
            phase,
            ln_det: ln_scaled + ln_rows,
            ln_scaled,
            lu,
            dm,
            d,
        }
    }

    /// `D^{-1} M(s)` and `D^{-1} M'(s)` with `D` the row sizes ([`Self::row_sizes`]), and `D`.
    /// The row scaling leaves `M^{-1} M'` and the argument of the determinant unchanged
    /// (`det M = det(D^{-1} M) prod D_i`, `D_i > 0`), and makes the rounding of the LU
    /// factorisation depend on the row-scaled condition number, which stays moderate where
    /// one delayed term dominates a row by many orders of magnitude.
    fn matrices(&self, s: Complex64, derivative: bool) -> (Dense, Dense, Vec<f64>) {
        let n = self.n;
        let (mut m, mut dm) = self.characteristic(s, derivative);
        let d = self.row_sizes(s);
        for (i, &di) in d.iter().enumerate() {
            let inv = 1.0 / di;
            for j in 0..n {
                m[(i, j)] *= inv;
                if derivative {
                    dm[(i, j)] *= inv;
                }
            }
        }
        (m, dm, d)
    }

    /// `M(s)` of the balanced system and, with `derivative`, `M'(s)` (else an empty matrix).
    pub(super) fn characteristic(&self, s: Complex64, derivative: bool) -> (Dense, Dense) {
        let n = self.n;
        let mut m = Dense::zeros(n, n);
        let mut dm = Dense::zeros(if derivative { n } else { 0 }, n);
        for i in 0..n {
            m[(i, i)] = s;
            if derivative {
                dm[(i, i)] = Complex64::new(1.0, 0.0);
            }
        }
        for t in &self.a {
            let e = if t.delay == 0.0 {
                Complex64::new(1.0, 0.0)
            } else {
                (-t.delay * s).exp()
            };
            for &(i, j, x) in &t.nonzeros {
                m[(i, j)] -= e * x;
                if derivative && t.delay != 0.0 {
                    dm[(i, j)] += e * (t.delay * x);
                }
            }
        }
        for t in &self.h {
            let e = (-t.delay * s).exp();
            // d/ds (s e^{-s g}) = e^{-s g} (1 - s g)
            let de = e * (1.0 - s * t.delay);
            let se = s * e;
            for &(i, j, x) in &t.nonzeros {
                m[(i, j)] += se * x;
                if derivative {
                    dm[(i, j)] += de * x;
                }
            }
        }
        (m, dm)
    }

    /// Bounds on the disk `|z - s| <= radius` (spectral norms, from the terms' norms):
    /// `sup ||M(z) - M(s)||` and `sup ||M''(z)||` (`docs/theory.md` 12.5).
    pub(super) fn increment_bounds(&self, s: Complex64, radius: f64) -> (f64, f64) {
        let r = modulus_up(s.re, s.im);
        let mut increment = radius;
        let mut second = 0.0;
        for t in &self.a[1..] {
            let e = exp_up(up(-t.delay * s.re));
            increment += t.norm * e * exp_m1_up(up(t.delay * radius));
            second += t.norm * t.delay * t.delay * e * exp_up(up(t.delay * radius));
        }
        for t in &self.h {
            let g = t.delay;
            let e = exp_up(up(-g * s.re));
            let far = e * exp_up(up(g * radius));
            // z e^{-z g} - s e^{-s g} = (z - s) e^{-z g} + s (e^{-z g} - e^{-s g})
            increment += t.norm * (r * e * exp_m1_up(up(g * radius)) + radius * far);
            // (z e^{-z g})'' = e^{-z g} (g^2 z - 2 g)
            second += t.norm * far * (g * g * (r + radius) + 2.0 * g);
        }
        // sums of products of upper bounds, each through at most 8 + T roundings
        let count = 8 + self.a.len() + self.h.len();
        (inflate(increment, count), inflate(second, count))
    }

    /// Bounds on the rounding of the computed `M(s)` and `M'(s)` of
    /// [`characteristic`](Self::characteristic) in the Frobenius norm (theory 16.4): each entry
    /// is a sum of at most `T` terms with the delay factors' error, so it is off by at most
    /// `(eta + gamma(T + 3))` times the sum of its terms' moduli, whose Frobenius norm the row
    /// sizes bound (for `M'`: `sqrt(n)` plus the terms' Frobenius norms times their weights).
    pub(super) fn matrix_rounding(&self, s: Complex64) -> (f64, f64) {
        let terms = self.a.len() + 2 * self.h.len() + 1;
        let rel = add_up(delay_factor_error(self.longest, s), gamma(terms + 3));
        let rows = self.row_sizes(s);
        let m = inflate(rows.iter().map(|x| x * x).sum::<f64>().sqrt(), self.n + 2);
        let r = modulus_up(s.re, s.im);
        let mut dm = (self.n as f64).sqrt();
        for t in self.a[1..].iter().chain(&self.h) {
            let weight = if t.neutral {
                1.0 + r * t.delay
            } else {
                t.delay
            };
            let frobenius = t.nonzeros.iter().map(|x| x.2 * x.2).sum::<f64>().sqrt();
            dm += weight * exp_up(up(-t.delay * s.re)) * frobenius;
        }
        let dm = inflate(dm, 4 * (self.n * self.n + terms));
        (mul_up(rel, m), mul_up(rel, dm))
    }

    /// `sum_j |M_ij|` term by term: the row sizes of `M(s)`, whose product bounds `|det M|`
    /// (Hadamard) and scales its rounding.
    fn row_sizes(&self, s: Complex64) -> Vec<f64> {
        self.row_majorants(s, 0.0)
    }

    /// Majorants of the row sizes of `M(z)` on the disk `|z - s| <= radius`: `|z| <= |s| +
    /// radius`, `|e^{-tau z}| <= e^{-tau (Re s - radius)}`.
    fn row_majorants(&self, s: Complex64, radius: f64) -> Vec<f64> {
        let n = self.n;
        let r = add_up(modulus_up(s.re, s.im), radius);
        let x = down(s.re - radius);
        let mut rows = vec![r; n];
        for t in &self.a {
            let w = if t.delay == 0.0 {
                1.0
            } else {
                exp_up(up(-t.delay * x))
            };
            for (row, a) in rows.iter_mut().zip(&t.row_abs) {
                *row += w * a;
            }
        }
        for t in &self.h {
            let w = mul_up(r, exp_up(up(-t.delay * x)));
            for (row, a) in rows.iter_mut().zip(&t.row_abs) {
                *row += w * a;
            }
        }
        // sums of T products of non-negative numbers (the row sums |entries| themselves
        // rounded n times): upper bounds after the roundings are counted (theory 16.2)
        let count = 2 * (self.a.len() + self.h.len()) + n + 2;
        rows.into_iter().map(|v| inflate(v, count)).collect()
    }
}

/// The first certificate's step (theory 12.2) and, from the same solves, what the second needs:
/// `tr(M^{-1} M'(s))`, a bound on `||M^{-1} M'(s)||_F`, and the LU's relative rounding.
struct FirstStep {
    step: f64,
    log_derivative: Complex64,
    y_norm: f64,
    rounding: f64,
}

/// The largest `delta <= max` with `rho(delta) <= THETA`, to 1 %: `rho` increasing and convex,
/// above its linear part `slope delta`, whose root bounds the step from above.
fn largest_step(rho: impl Fn(f64) -> f64, slope: f64, max: f64) -> f64 {
    // rho is evaluated in floating point from upper bounds: a relative 1e-10 below THETA
    // covers the rounding of its few hundred operations (theory 16.4)
    let theta = THETA * (1.0 - 1e-10);
    let upper = (theta / slope).min(max);
    if rho(upper) <= theta {
        return upper;
    }
    let (mut lo, mut hi) = (0.0, upper);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if rho(mid) <= theta {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-2 * hi {
            break;
        }
    }
    lo
}

/// The relative error `r` of the computed inverse and solves, `||X - X^||_F <= r ||X^||_F`
/// for `X^ = M~^{-1} B` computed (theory 16.4): with `kappa = eps_F ||M~^{-1}^||_F`, `eps_F` the
/// backward error ([`Determinant::backward_error`]), `r = kappa / (1 - kappa)`. `None` where
/// `kappa >= 1/2` or where the backward error could move the computed determinant's phase by
/// more than 0.05 rad (`(pi / 2) sqrt(n) r`, plus the product's `2 gamma(3n)`), a small part of
/// the quarter turn's slack over `asin(THETA)`.
fn lu_rounding(n: usize, inv_scaled: f64, backward: f64) -> Option<f64> {
    let kappa = mul_up(backward, inv_scaled);
    if kappa.is_nan() || kappa >= 0.5 {
        return None;
    }
    let r = up(kappa / down(1.0 - kappa));
    let phase = add_up(
        mul_up(up(std::f64::consts::FRAC_PI_2 * (n as f64).sqrt()), r),
        2.0 * gamma(3 * n),
    );
    (phase <= 0.05).then_some(r)
}

/// The relative error of the computed `e^{-tau s}` for `tau <= longest`: libm's (12 eps, theory
/// 16.1) and the exponent's rounding, `e^{u |tau s|_1} - 1`.
pub(super) fn delay_factor_error(longest: f64, s: Complex64) -> f64 {
    let exponent = mul_up(U, mul_up(longest, add_up(s.re.abs(), s.im.abs())));
    add_up(
        13.0 * f64::EPSILON,
        mul_up(exp_m1_up(exponent), 1.0 + 13.0 * f64::EPSILON),
    )
}

impl Determinant {
    /// `eps_F`, bounding `||Delta||_F` for each backward perturbation of the computed `M~(s)`
    /// that the certificates meet (theory 16.4): the rounding of its entries (`sqrt(n)` rows of
    /// l1 norm at most 1, each entry a sum of `T` terms with the delay factors' error) and the
    /// backward errors of the factorisation and of every solve, `gamma(12 n + 24) (||M~||_F +
    /// ||L||_F ||U||_F)` (Higham's Theorems 9.3, 9.4 with the complex-arithmetic constants of
    /// section 3.6, taken six times over for partitioned kernels).
    fn backward_error(&self, s: Complex64, lu: &Lu) -> f64 {
        let n = self.n;
        let sqrt_n = up(1.01 * (n as f64).sqrt());
        let terms = self.a.len() + 2 * self.h.len() + 1;
        let eta = delay_factor_error(self.longest, s);
        let entries = mul_up(sqrt_n, add_up(eta, gamma(terms + 3)));
        let factors = mul_up(
            gamma(12 * n + 24),
            add_up(sqrt_n, inflate(lu.factor_norms(), 2 * n + 2)),
        );
        add_up(entries, factors)
    }

    /// The blockwise bound (27b): solves with the identity and the nonzero columns of each
    /// delayed term, `||X(w)||_* <= sqrt(n) delta ||M^{-1}||_F + sum_j sqrt(r_j) ||Z_j||_F
    /// (e^{delta tau_j} - 1) + sum_k sqrt(r'_k) ||W_k||_F (|s| (e^{delta g_k} - 1) + delta
    /// e^{delta g_k})`.
    fn blockwise_step(&self, s: Complex64, lu: &Lu, d: &[f64], max: f64) -> Option<FirstStep> {
        let n = self.n;
        // Right-hand sides: I, whose solution is the scaled inverse M~^{-1} (and M^{-1} =
        // M~^{-1} D^{-1} column by column), then D^{-1} A_j e^{-s tau_j} and D^{-1} H_k
        // e^{-s g_k} on their nonzero columns only (the others solve to zero).
        let delayed = &self.a[1..];
        let blocks = 1 + delayed.len() + self.h.len();
        let terms: Vec<&Term> = delayed.iter().chain(self.h.iter()).collect();
        let mut offsets = vec![n];
        for t in &terms {
            offsets.push(offsets.last().copied().unwrap_or(n) + t.cols.len());
        }
        let mut rhs = Dense::zeros(n, offsets[terms.len()]);
        for i in 0..n {
            rhs[(i, i)] = Complex64::new(1.0, 0.0);
        }
        // ||B_b||_F of each block, for its rounding
        let mut rhs_norms = Vec::with_capacity(terms.len());
        for (t, &off) in terms.iter().zip(&offsets) {
            let e = (-t.delay * s).exp();
            let mut sum = 0.0;
            for &(i, j, x) in &t.nonzeros {
                let c = t.cols.binary_search(&j).unwrap_or(0);
                let v = e * (x / d[i]);
                rhs[(i, off + c)] = v;
                sum += v.norm_sqr();
            }
            rhs_norms.push(sum.sqrt() * 1.01);
        }
        let x = lu.solve(rhs);
        // norms[0] = ||M^{-1}||_F, then the delayed blocks, then ||M~^{-1}||_F
        let mut norms = vec![0.0; blocks + 1];
        for i in 0..n {
            for j in 0..n {
                let v = x[(i, j)].norm_sqr();
                norms[0] += v / (d[j] * d[j]);
                norms[blocks] += v;
            }
        }
        norms[0] = norms[0].sqrt();
        norms[blocks] = norms[blocks].sqrt();
        for (b, (t, &off)) in terms.iter().zip(&offsets).enumerate() {
            norms[b + 1] = x.block_norm(off, t.cols.len());
        }
        if norms.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let rounding = lu_rounding(n, norms[blocks], self.backward_error(s, lu))?;
        // the norms' own rounding: sums of at most n (n + columns) squares, and a root
        let up = 1.0 + rounding + 4.0 * (n * (n + offsets[terms.len()])) as f64 * f64::EPSILON;
        // the right-hand sides' rounding (the delay factor and one product and quotient),
        // carried through ||M~^{-1}||_2 <= ||M~^{-1}||_F (1 + r)
        let eta = add_up(delay_factor_error(self.longest, s), gamma(3));
        let inv_up = norms[blocks] * up;
        for (b, sizes) in rhs_norms.iter().enumerate() {
            norms[b + 1] += inv_up * eta * sizes;
        }
        // nuclear weights of the blocks: sqrt(n) for M^{-1}, sqrt(rank) for a delayed term
        let inv_norm = (n as f64).sqrt() * norms[0] * up;
        let weighted: Vec<f64> = terms
            .iter()
            .zip(&norms[1..blocks])
            // the column support bounds the rank exactly (the numerical rank might not)
            .map(|(t, z)| (t.cols.len().max(1) as f64).sqrt() * z * up)
            .collect();
        let r = modulus(s);
        let rho = |delta: f64| {
            let mut v = delta * inv_norm;
            for (t, z) in delayed.iter().zip(&weighted) {
                v += z * (delta * t.delay).exp_m1();
            }
            for (t, w) in self.h.iter().zip(&weighted[delayed.len()..]) {
                v += w * (r * (delta * t.delay).exp_m1() + delta * (delta * t.delay).exp());
            }
            v
        };
        let slope = inv_norm
            + delayed
                .iter()
                .zip(&weighted)
                .map(|(t, z)| z * t.delay)
                .sum::<f64>()
            + self
                .h
                .iter()
                .zip(&weighted[delayed.len()..])
                .map(|(t, w)| w * (r * t.delay + 1.0))
                .sum::<f64>();
        // tr(M^{-1} M') = tr M^{-1} + sum_j tau_j tr Z_j + sum_k (1 - s g_k) tr W_k, each
        // block's trace on its own columns
        let trace = |b: usize| {
            let (t, off) = (terms[b], offsets[b]);
            t.cols
                .iter()
                .enumerate()
                .map(|(c, &j)| x[(j, off + c)])
                .sum::<Complex64>()
        };
        let mut log_derivative: Complex64 = (0..n).map(|i| x[(i, i)] / d[i]).sum();
        for (j, t) in delayed.iter().enumerate() {
            log_derivative += trace(j) * t.delay;
        }
        for (k, t) in self.h.iter().enumerate() {
            log_derivative += trace(delayed.len() + k) * (1.0 - s * t.delay);
        }
        let y_norm = norms[0]
            + delayed
                .iter()
                .zip(&norms[1..])
                .map(|(t, z)| t.delay * z)
                .sum::<f64>()
            + self
                .h
                .iter()
                .zip(&norms[1 + delayed.len()..])
                .map(|(t, w)| w * (1.0 + r * t.delay))
                .sum::<f64>();
        Some(FirstStep {
            step: largest_step(rho, slope, max),
            log_derivative,
            y_norm,
            rounding,
        })
    }

    /// The first-order bound (27), for dense delayed terms: solves with the identity and
    /// `D^{-1} M'(s)`, `||X(w)||_* <= sqrt(n) delta ||M^{-1} M'(s)||_F + sum_j ||M^{-1}||_F
    /// ||A_j e^{-s tau_j}||_F c(delta tau_j) + sum_k ||M^{-1}||_F ||H_k e^{-s g_k}||_F (|s|
    /// c(delta g_k) + delta (e^{delta g_k} - 1))`, `c(x) = e^x - 1 - x`: the first-order part
    /// keeps the cancellation between the blocks, and the rest is of second order.
    fn first_order_step(&self, s: Complex64, lu: &Lu, d: &[f64], max: f64) -> Option<FirstStep> {
        let n = self.n;
        let delayed = &self.a[1..];
        let mut rhs = Dense::zeros(n, 2 * n);
        for i in 0..n {
            rhs[(i, i)] = Complex64::new(1.0, 0.0);
            rhs[(i, n + i)] = Complex64::new(1.0 / d[i], 0.0);
        }
        // D^{-1} M'(s) into the second block; ||D^{-1} A_j e^{-s tau_j}||_F and ||D^{-1} H_k
        // e^{-s g_k}||_F for the rests
        let mut sizes = Vec::with_capacity(delayed.len() + self.h.len());
        // a bound on ||D^{-1} M'(s)||_F, for the rounding of the right-hand side
        let mut rhs_size = 0.0;
        for t in delayed.iter().chain(&self.h) {
            let e = (-t.delay * s).exp();
            let weight = if t.neutral {
                e * (1.0 - s * t.delay)
            } else {
                e * t.delay
            };
            let mut sum = 0.0;
            for &(i, j, x) in &t.nonzeros {
                let v = x / d[i];
                rhs[(i, n + j)] += weight * v;
                sum += v * v;
            }
            let size = sum.sqrt() * modulus(e);
            rhs_size += size * modulus(weight / e);
            sizes.push(size * (1.0 + delay_factor_error(self.longest, s)));
        }
        // the identity block's part of D^{-1} M'(s): ||D^{-1}||_F
        rhs_size += d.iter().map(|x| 1.0 / (x * x)).sum::<f64>().sqrt();
        let x = lu.solve(rhs);
        // ||M~^{-1}||_F and ||M^{-1} M'||_F
        let mut inv_scaled = 0.0;
        for i in 0..n {
            for j in 0..n {
                inv_scaled += x[(i, j)].norm_sqr();
            }
        }
        let inv_scaled = inv_scaled.sqrt();
        let y_norm = x.block_norm(n, n);
        if !(inv_scaled.is_finite() && y_norm.is_finite()) {
            return None;
        }
        let rounding = lu_rounding(n, inv_scaled, self.backward_error(s, lu))?;
        // the norms' own rounding (sums of 2 n^2 squares and a root)
        let up = 1.0 + rounding + 8.0 * (n * n) as f64 * f64::EPSILON;
        // the right-hand side's rounding (delay factors, weights, sums of the terms),
        // through ||M~^{-1}||_2 <= ||M~^{-1}||_F (1 + r)
        let eta = add_up(
            delay_factor_error(self.longest, s),
            gamma(2 * (self.a.len() + self.h.len()) + 6),
        );
        let y_norm = y_norm + inv_scaled * up * eta * rhs_size * 1.01;
        // ||Y||_* <= sqrt(n) ||Y||_F, and ||M~^{-1} B||_* <= ||M~^{-1}||_F ||B||_F (Hoelder)
        let slope = (n as f64).sqrt() * y_norm * up;
        let rests: Vec<f64> = sizes.iter().map(|z| inv_scaled * z * up).collect();
        let r = modulus(s);
        let rho = |delta: f64| {
            let mut v = delta * slope;
            for (t, z) in delayed.iter().zip(&rests) {
                v += z * second_order_rest(delta * t.delay);
            }
            for (t, w) in self.h.iter().zip(&rests[delayed.len()..]) {
                let x = delta * t.delay;
                v += w * (r * second_order_rest(x) + delta * x.exp_m1());
            }
            v
        };
        Some(FirstStep {
            step: largest_step(rho, slope, max),
            log_derivative: (0..n).map(|i| x[(i, n + i)]).sum(),
            y_norm,
            rounding,
        })
    }
}

impl Characteristic for Determinant {
    /// `det M(s)` and `f'(s) = f(s) tr(M^{-1} M')` with the exact phase and ratio, their
    /// modulus moved into the floating-point range where it leaves it (`LN_RANGE`).
    fn eval_with_derivative(&self, s: Complex64) -> (Complex64, Complex64) {
        let lv = self.log_value(s, true);
        let (phase, ln_det) = (lv.phase, lv.ln_det);
        let trace = lv.log_derivative();
        let (v, _) = representable(phase, ln_det, trace.norm().ln());
        (v, v * trace)
    }

    /// `prod_i d_i(s)` (the row sizes), moved by the same factor as the value
    /// ([`Characteristic::value`]) where that leaves the floating-point range.
    fn term_scale(&self, s: Complex64) -> f64 {
        let lv = self.log_value(s, false);
        let (_, a) = representable(lv.phase, lv.ln_det, 0.0);
        (a - lv.ln_scaled).exp()
    }

    /// From the log form: the relative residual `|det D^{-1} M|` and the condition
    /// `1 / (|det D^{-1} M| |tr(M^{-1} M')| max(1, |s|))`, neither formed from numbers that
    /// can overflow; the residual is `|det M|` where representable (else moved as the value).
    fn root_measures(&self, s: Complex64) -> RootMeasures {
        let lv = self.log_value(s, true);
        let (phase, ln_det, ln_scaled) = (lv.phase, lv.ln_det, lv.ln_scaled);
        let trace = lv.log_derivative();
        let (v, _) = representable(phase, ln_det, 0.0);
        let ln_condition = -(ln_scaled + trace.norm().ln()) - modulus(s).max(1.0).ln();
        RootMeasures {
            residual: v.norm(),
            relative_residual: ln_scaled.exp(),
            condition: ln_condition.exp().min(f64::MAX),
        }
    }

    /// The largest delay of the expanded determinant, `sum_j rank(A_j) tau_j + sum_k rank(H_k)
    /// g_k` (the determinant is linear in each row, so `e^{-s tau_j}` enters at most
    /// `rank(A_j)` times): the scale of its phase's variation, which sets the grid step.
    fn max_delay(&self) -> f64 {
        self.expanded
    }

    /// For a retarded system half the expanded delay: the grid samples its phase twice per
    /// turn. The expanded delay bounds the fastest exponential of `det M`, which reaches full
    /// weight only where every delayed term dominates its rows at once; on the random series of
    /// `scripts/bench_matrix.py` (4 to 32 states, two full-rank delays) two samples per turn
    /// needed no refinement, and four mapped four times the nodes. A neutral system's terms
    /// `s H_k e^{-s g_k}` weigh as much as `s` all along its chains: the whole expanded delay
    /// (on `neutral2.json` half of it cost a refinement and twice the contour evaluations).
    fn grid_delay(&self) -> f64 {
        if self.h.is_empty() {
            0.5 * self.expanded
        } else {
            self.expanded
        }
    }

    fn kind(&self) -> Kind {
        if self.h.is_empty() {
            Kind::Retarded
        } else {
            Kind::Neutral
        }
    }

    fn neutral_strip(&self) -> Option<[f64; 2]> {
        self.strip
    }

    fn strong_abscissa_bound(&self) -> Option<f64> {
        self.strong_bound
    }

    /// At a root `M(s) x = 0`: `s (I + sum H_k e^{-s g_k}) x = (sum A_j e^{-s tau_j}) x`, so
    /// `|s| (1 - sum ||H_k|| e^{-g_k sigma}) <= sum ||A_j|| e^{-tau_j sigma}` for `Re s >= sigma`
    /// (28); for a mechanical system also its second-order bound (28b); the smallest holds.
    fn modulus_bound(&self, sigma: f64) -> Option<f64> {
        // the same bound for M(s) and for its balanced similar D^-1 M(s) D: the smaller holds
        let bound = |norm: fn(&Term) -> f64| -> Option<f64> {
            // upper bounds of the sums, a lower bound of gamma (theory 16.2)
            let weight = |t: &Term| mul_up(norm(t), exp_up(up(-t.delay * sigma)));
            let count = self.a.len() + self.h.len() + 2;
            let h = inflate(self.h.iter().map(weight).sum::<f64>(), count);
            let gamma = down(1.0 - h);
            if gamma <= 0.0 || !gamma.is_finite() {
                return None;
            }
            let a = inflate(self.a.iter().map(weight).sum::<f64>(), count);
            let r = up(a / gamma);
            r.is_finite().then_some(r)
        };
        let mechanical = self.second_order.as_ref().and_then(|b| b.radius(sigma));
        [bound(|t| t.plain), bound(|t| t.norm), mechanical]
            .into_iter()
            .flatten()
            .reduce(f64::min)
    }

    /// A certified step from `s` (`docs/theory.md` 12.2): the exact increment
    /// `X(w) = M(s)^{-1} (M(s + w) - M(s))` has `f(s + w) / f(s) = det(I + X) = prod (1 +
    /// lambda_i)`, and by Weyl's inequality `sum |lambda_i| <= ||X||_*` (the nuclear norm); a
    /// bound `rho(delta) <= THETA < 1` on it keeps every factor away from 0 and the argument
    /// within `asin(rho)` (asin(x)/x increases). Two bounds, chosen by the delayed terms'
    /// columns: blockwise (27b) where they touch few (an actuator, a DR: `Z_j = M^{-1} A_j
    /// e^{-s tau_j}` of rank `r_j` costs `r_j` solves and weighs `sqrt(r_j)`), and by the
    /// first-order part `w M^{-1} M'(s)` with a second-order rest (27) where they are dense (`2
    /// n` solves whatever the number of delays). The computed norms are inflated by the
    /// relative error of the computed solves, which the backward error of the factorisation of
    /// the row-scaled `M~ = D^{-1} M` bounds (theory 16.4). Where the step stays short of a quarter radian
    /// of the longest delay, the scalar step (15) on `f` itself may be longer (the second
    /// certificate); the longer one is taken.
    fn certified_step(&self, s: Complex64, max: f64) -> (Complex64, Option<f64>) {
        let n = self.n;
        let LogValue {
            phase,
            ln_det,
            ln_scaled,
            lu,
            d,
            ..
        } = self.log_value(s, false);
        let (det, _) = representable(phase, ln_det, 0.0);
        if !(det.is_finite() && ln_scaled.is_finite()) {
            return (det, None);
        }
        let columns: usize = self.a[1..]
            .iter()
            .chain(&self.h)
            .map(|t| t.cols.len())
            .sum();
        let first = if 2 * columns < n {
            self.blockwise_step(s, &lu, &d, max)
        } else {
            self.first_order_step(s, &lu, &d, max)
        };
        let Some(FirstStep {
            step: perturbation,
            log_derivative,
            y_norm,
            rounding,
        }) = first
        else {
            return (det, None);
        };
        let tau = self.longest;
        // a quarter radian of the longest delay's phase is as long as the contour needs: no
        // second certificate then
        if perturbation >= max || perturbation * tau >= 0.25 {
            return (det, Some(perturbation.min(max)));
        }
        // The second certificate (theory 12.2): the scalar step (15) on f itself, with
        // f'(s) = f(s) tr(M^{-1} M'(s)) from the same solves and |f''| bounded by Cauchy's
        // estimate on a circle of radius R, where Hadamard's inequality bounds |f|.
        // Relative rounding of the determinant, (1 + r)^n - 1, and of the log-derivative; the
        // bounds below are all divided by |f(s)|, so no magnitude leaves the floating-point
        // range whatever n.
        // |det(I + X) - 1| <= e^{||X||_*} - 1 and ||X||_* <= sqrt(n) r <= n r (theory 16.4)
        let rel = exp_m1_up(mul_up(n as f64, rounding));
        let dv = (modulus(log_derivative) + n as f64 * rounding * y_norm) * (1.0 + rel);
        let margin = THETA * (1.0 - 2.0 * rel);
        let mut best = perturbation;
        for big in [0.5, 1.0, 2.0, 4.0] {
            let radius = big / tau;
            // Hadamard's bound over |f(s)|: prod_i (majorant_i / d_i) / |det D^{-1} M(s)|
            let ln_hadamard: f64 = self
                .row_majorants(s, radius)
                .iter()
                .zip(&d)
                .map(|(m, di)| (m / di).ln())
                .sum::<f64>()
                - ln_scaled;
            // |f''| <= 2 R max|f| / (R - rho)^3 on the disk rho = R / 2
            // the logarithms' rounding, absolute in the exponent: 4 eps per unit of its terms
            let ln_error =
                4.0 * f64::EPSILON * (ln_hadamard.abs() + 2.0 * ln_scaled.abs() + n as f64);
            let m2 = 16.0 * exp_up(ln_hadamard + ln_error) / (radius * radius)
                * (1.0 + 4.0 * f64::EPSILON);
            if !m2.is_finite() || margin <= 0.0 {
                continue;
            }
            let delta =
                (2.0 * margin / (dv + (dv * dv + 2.0 * m2 * margin).sqrt())).min(0.5 * radius);
            best = best.max(delta);
        }
        (det, Some(best.min(max)))
    }

    fn candidates(&self) -> &[Complex64] {
        &self.candidates
    }

    /// The eigenvalues of the collocated generator in the rectangle (enlarged by a tenth of
    /// its size), theory 12.8: for a system whose delayed terms are dense, where the grid
    /// would factorise `M(s)` at every node with the step of the expanded delay. None where
    /// the delay-free modes map the grid (`grid_method` `modal`), for a delay-free system
    /// (whose roots are `candidates`), or where the discretisation would exceed
    /// `collocation::MAX_DIMENSION`, or where the grid is cheaper (`collocation::pays`).
    fn candidates_in(&self, re: [f64; 2], im: [f64; 2]) -> Vec<Complex64> {
        if self.modal.is_some() || self.a.len() + self.h.len() < 2 {
            return Vec::new();
        }
        // the grid this replaces: at least the nodes of the heuristic's step for one root
        let (width, height) = (re[1] - re[0], im[1] - im[0]);
        let step = grid_step_heuristic(self, width, height, 1);
        let nodes = grid_nodes(width, height, step);
        let margin = 0.1 * width.max(height);
        let (re, im) = (
            [re[0] - margin, re[1] + margin],
            [im[0] - margin, im[1] + margin],
        );
        let radius = re
            .iter()
            .flat_map(|&x| im.iter().map(move |&y| x.hypot(y)))
            .fold(0.0, f64::max);
        let points = collocation::points_for(radius, self.longest);
        if !collocation::pays(points, nodes) {
            return Vec::new();
        }
        let terms: Vec<GeneratorTerm<'_>> = self
            .a
            .iter()
            .chain(&self.h)
            .map(|t| GeneratorTerm {
                delay: t.delay,
                entries: &t.entries,
                derivative: t.neutral,
            })
            .collect();
        collocation::generator_eigenvalues(self.n, &terms, self.longest, points)
            .unwrap_or_default()
            .into_iter()
            .filter(|z| z.re >= re[0] && z.re <= re[1] && z.im >= im[0] && z.im <= im[1])
            .collect()
    }

    /// From the modal form (theory 12.6) while the correction is large, `n p q` operations;
    /// near convergence (a correction below `1e-6 max(1, |s|)`) from the factorisation, so
    /// that the iterate Newton's method stops at solves `det M(s) = 0` itself.
    fn newton_step(&self, s: Complex64) -> Option<Complex64> {
        if let Some(modal) = &self.modal {
            let d = self.delayed_block(modal, s);
            let dd = self.delayed_block_derivative(modal, s);
            if let Some(ld) = modal.log_derivative(s, &d, &dd) {
                let step = ratio(Complex64::new(1.0, 0.0), ld);
                if step.is_finite() && modal_step_is_coarse(step, s) {
                    return Some(step);
                }
            }
        }
        let lv = self.log_value(s, true);
        if lv.ln_det == f64::NEG_INFINITY {
            return Some(Complex64::new(0.0, 0.0));
        }
        let step = ratio(Complex64::new(1.0, 0.0), lv.log_derivative());
        step.is_finite().then_some(step)
    }

    /// Rouche's theorem on the bordered function (module `bordered`, theory 12.5): a few
    /// factorisations, whatever the root's conditioning; `None` for a multiple root or a
    /// cluster, which the finder then counts on a square.
    fn enclosure(&self, s: Complex64) -> Option<f64> {
        bordered::simple_root_radius(self, s)
    }

    /// From the modal form where it applies and agrees with the factorisation at probe
    /// nodes (signs are all a map needs), else a factorisation per node.
    fn map_grid(&self, nodes: &Nodes, parallel: bool) -> (Array2<f64>, Array2<f64>) {
        match &self.modal {
            Some(modal) if self.modal_agrees(modal, nodes) => map_by(nodes, parallel, |s| {
                modal.scaled_value(s, &self.delayed_block(modal, s))
            }),
            _ => map_by(nodes, parallel, |s| self.value(s)),
        }
    }

    /// The determinant alone: the factorisation without the solves.
    fn value(&self, s: Complex64) -> Complex64 {
        let lv = self.log_value(s, false);
        representable(lv.phase, lv.ln_det, 0.0).0
    }
}
