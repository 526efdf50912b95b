//! Second-order structures through their undamped modes (`docs/theory.md` 12.7).
//!
//! A structure `Q(s) = P(s) + E_U B(s) E_U^T`, `P(s) = M s^2 + C s + K`, whose feedback block
//! `B(s) = sum_j e^{-s tau_j} (P_j + s V_j)` touches only the `k` degrees of freedom `U`, and
//! `Phi` the computed `M`-orthonormal eigenvectors of `(K, M)`. The exact product
//! `Phi^T P(s) Phi = D(s) + E(s)` splits into the modal quadratics
//! `d_i(s) = m_i (s - r_i+) (s - r_i-)` and a remainder (the off-diagonal entries, which vanish
//! for proportional damping, the rounding of the computed products and the residuals of the
//! computed roots), bounded row by row: `sum_j |E_ij(s)| <= |s|^2 mu_i + |s| gamma_i + kappa_i`.
//!
//! 1. Where `q = ||D^{-1} E||_inf < 1` along a contour, `det P` has as many zeros inside it as
//!    `prod d_i` (`D + t E` stays invertible on it for `t` in `[0, 1]`): the modal roots
//!    inside, counted exactly ([`Characteristic::winding_offset`]).
//! 2. `det Q = det P det G`, `G(s) = I_k + H(s) B(s)`, `H = E_U^T P^{-1} E_U
//!    = Phi_U (D + E)^{-1} Phi_U^T`, so the zeros of `det Q` inside are those of `det P` plus
//!    the winding number of `g = det G`, which the contour follows.
//! 3. `H` is evaluated from the modal sum `H_a = sum_i phi_i phi_i^T / d_i(s)` (`n k^2`
//!    operations, no factorisation), `|H - H_a|` bounded through `q`; a contour step from `s0`
//!    is certified on a disk where `2 (|g - g_a| + rounding) + sup |g_a - g_a(s0)| <= THETA
//!    |g_a(s0)|`, so the computed values and the true `g` stay in one disk that excludes 0.
//!
//! The cost of a step does not grow with the structure beyond the `n` terms of the sum: a
//! chain of 1,000 masses costs one symmetric eigendecomposition (0.2 s) and a few dozen
//! microseconds per evaluation, where the first-order determinant factorises 2,000 states.

use super::determinant::{delay_factor_error, representable};
use super::function::{Characteristic, RootMeasures, THETA, ratio};
use super::lu::{Dense, Lu};
use crate::interval::rounding::{add_up, down, gamma, modulus_down};
use crate::model::SecondOrderSystem;
use crate::quasipoly::{Kind, Quasipolynomial, modulus};
use faer::{Mat, Side};
use ndarray::Array2;
use num_complex::Complex64;

/// The most degrees of freedom the feedback terms may touch (`k`): the counted function is a
/// `k x k` determinant whose bounds grow like its `k`-th power.
pub const MAX_SUPPORT: usize = 8;

/// The largest relative size of the damping's non-modal part (`gamma_i` against the modes'
/// damping scale) for the path to apply: proportional damping leaves rounding (about `1e-14`
/// on the chains); a damper between two masses of a chain makes it `O(1)`, and such a system
/// goes to the first-order determinant (or is written with that damper as a feedback term of
/// delay 0).
const MAX_COUPLING: f64 = 1e-6;

/// Why the modal path does not apply to a system.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// Acceleration feedback makes the characteristic function neutral.
    #[error("acceleration feedback (a neutral system)")]
    Neutral,
    /// Feedback touches too many degrees of freedom.
    #[error("feedback touches {0} degrees of freedom, more than {MAX_SUPPORT}")]
    Support(usize),
    /// The damping does not diagonalise with the undamped modes.
    #[error(
        "the damping is not proportional (its off-modal part is {coupling:.1e} of the modal damping, above {MAX_COUPLING:.0e})"
    )]
    Coupled {
        /// `max gamma_i` over the modal damping scale.
        coupling: f64,
    },
    /// `M`, `C` or `K` is not exactly symmetric.
    #[error("{0} is not exactly symmetric")]
    NotSymmetric(&'static str),
    /// The eigendecomposition failed or gave non-finite numbers.
    #[error("the symmetric eigendecomposition of (K, M) failed")]
    Eigen,
}

/// One delay's feedback block on the support `U`, `k x k` row-major.
#[derive(Debug, Clone)]
struct Term {
    delay: f64,
    p: Vec<f64>,
    v: Vec<f64>,
    /// Frobenius norms of `p` and `v`.
    p_norm: f64,
    v_norm: f64,
}

/// Bounds on a disk `|s - s0| <= delta` (module docs, item 3).
struct DiskBounds {
    /// `sup ||H_a||_F`.
    h: f64,
    /// `sup ||H_a'||_F`.
    dh: f64,
    /// `sup ||H - H_a||_F`, the modal remainder.
    e_h: f64,
    /// `sup ||B||_F` and `sup ||B'||_F`.
    b: f64,
    db: f64,
}

/// The characteristic function of a second-order structure in modal form; see the module
/// docs. Build with [`SecondOrder::new`]; the finder uses it as any [`Characteristic`].
#[derive(Debug, Clone)]
pub struct SecondOrder {
    /// Degrees of freedom.
    n: usize,
    /// The support's size `k`.
    k: usize,
    /// `m_i`.
    mass: Vec<f64>,
    /// `r_i+`, `r_i-` at `2 i`, `2 i + 1` (a complex pair as exact conjugates).
    roots: Vec<Complex64>,
    /// The remainder's row bounds `mu_i`, `gamma_i`, `kappa_i`.
    mu: Vec<f64>,
    gamma: Vec<f64>,
    kappa: Vec<f64>,
    /// `Phi[U_a, i]` at `i k + a`.
    phi: Vec<f64>,
    /// `sum_i |Phi[U_a, i]|`.
    phi_l1: Vec<f64>,
    terms: Vec<Term>,
    candidates: Vec<Complex64>,
}

/// `(a + x)^k - a^k` for `a, x >= 0`, without cancellation for small `x`.
fn power_increment(a: f64, x: f64, k: usize) -> f64 {
    if k == 0 {
        return 0.0;
    }
    a.powi(k as i32) * ((k as f64) * (x / a).ln_1p()).exp_m1()
}

/// Row sums of `|Phi|^T |X| |Phi|`: the componentwise rounding bound of the computed
/// `Phi^T X Phi` (times `gamma_2n`), from matrix-vector products only.
fn rounding_rows(abs_phi: &Mat<f64>, x: &Mat<f64>, w: &[f64]) -> Vec<f64> {
    let n = w.len();
    let t: Vec<f64> = (0..n)
        .map(|r| (0..n).map(|c| x[(r, c)].abs() * w[c]).sum())
        .collect();
    (0..n)
        .map(|i| (0..n).map(|r| abs_phi[(r, i)] * t[r]).sum())
        .collect()
}

/// The two roots of `m s^2 + c s + k` (a complex pair as exact conjugates, `+` first).
fn quadratic_roots(m: f64, c: f64, k: f64) -> [Complex64; 2] {
    let disc = c * c - 4.0 * m * k;
    if disc < 0.0 {
        let r = Complex64::new(-c / (2.0 * m), (-disc).sqrt() / (2.0 * m));
        [r, r.conj()]
    } else {
        // the larger root from the formula, the other from the product (no cancellation)
        let sign = if c >= 0.0 { 1.0 } else { -1.0 };
        let q = -0.5 * (c + sign * disc.sqrt());
        let small = if q == 0.0 { 0.0 } else { k / q };
        [Complex64::new(q / m, 0.0), Complex64::new(small, 0.0)]
    }
}

impl SecondOrder {
    /// The modal form of `sys` (module docs), or why it does not apply.
    pub fn new(sys: &SecondOrderSystem) -> Result<Self, ModalError> {
        let n = sys.dofs();
        if sys.feedback.iter().any(|f| f.acceleration.is_some()) {
            return Err(ModalError::Neutral);
        }
        let mut touched = vec![false; n];
        for f in &sys.feedback {
            for m in [&f.position, &f.velocity].into_iter().flatten() {
                for ((i, j), &x) in m.indexed_iter() {
                    if x != 0.0 {
                        touched[i] = true;
                        touched[j] = true;
                    }
                }
            }
        }
        let support: Vec<usize> = (0..n).filter(|&i| touched[i]).collect();
        let k = support.len();
        if k > MAX_SUPPORT {
            return Err(ModalError::Support(k));
        }
        // the bounds of the remainder are row sums of a symmetric majorant (theory 12.7)
        #[allow(clippy::float_cmp)]
        for (name, a) in [("M", &sys.m), ("C", &sys.c), ("K", &sys.k)] {
            if a.indexed_iter().any(|((i, j), &x)| x != a[[j, i]]) {
                return Err(ModalError::NotSymmetric(name));
            }
        }
        let mat = |a: &Array2<f64>| Mat::<f64>::from_fn(n, n, |i, j| a[[i, j]]);
        let (mm, cm, km) = (mat(&sys.m), mat(&sys.c), mat(&sys.k));
        // Z with Z^T M Z = I: exact scaling for a diagonal M, else from M's eigenvectors
        let diagonal = sys.m.indexed_iter().all(|((i, j), &x)| i == j || x == 0.0);
        let z = if diagonal {
            Mat::<f64>::from_fn(n, n, |i, j| {
                if i == j {
                    1.0 / sys.m[[i, i]].sqrt()
                } else {
                    0.0
                }
            })
        } else {
            let e = mm
                .self_adjoint_eigen(Side::Lower)
                .map_err(|_| ModalError::Eigen)?;
            let l: Vec<f64> = (0..n).map(|i| e.S().column_vector()[i]).collect();
            if l.iter().any(|&x| x.is_nan() || x <= 0.0) {
                return Err(ModalError::Eigen);
            }
            let w = e.U();
            Mat::<f64>::from_fn(n, n, |i, j| w[(i, j)] / l[j].sqrt())
        };
        let a = z.transpose() * (&km * &z);
        let a = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
        let evd = a
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| ModalError::Eigen)?;
        let phi = &z * evd.U();
        if !(0..n).all(|j| (0..n).all(|i| phi[(i, j)].is_finite())) {
            return Err(ModalError::Eigen);
        }
        let modal = |x: &Mat<f64>| phi.transpose() * (x * &phi);
        let (mt, ct, kt) = (modal(&mm), modal(&cm), modal(&km));
        // |fl(Phi^T fl(X Phi)) - Phi^T X Phi| <= gamma_2n |Phi|^T |X| |Phi| (any summation order)
        let eps = f64::EPSILON;
        let gamma_2n = (2 * n + 8) as f64 * eps * 1.01;
        let abs_phi = Mat::<f64>::from_fn(n, n, |i, j| phi[(i, j)].abs());
        let w: Vec<f64> = (0..n)
            .map(|r| (0..n).map(|c| abs_phi[(r, c)]).sum())
            .collect();
        let sum_inflation = 1.0 + 2.0 * n as f64 * eps;
        let rows = |x: &Mat<f64>, xt: &Mat<f64>| -> Vec<f64> {
            let r = rounding_rows(&abs_phi, x, &w);
            (0..n)
                .map(|i| {
                    // the larger of the two computed entries: a symmetric majorant of |E|
                    let off: f64 = (0..n)
                        .filter(|&j| j != i)
                        .map(|j| xt[(i, j)].abs().max(xt[(j, i)].abs()))
                        .sum();
                    (off + gamma_2n * r[i]) * sum_inflation
                })
                .collect()
        };
        let mu = rows(&mm, &mt);
        let mut gamma = rows(&cm, &ct);
        let mut kappa = rows(&km, &kt);
        let mut mass = Vec::with_capacity(n);
        let mut roots = Vec::with_capacity(2 * n);
        let mut damping_scale = 0.0f64;
        for i in 0..n {
            let (m, c, kk) = (mt[(i, i)], ct[(i, i)], kt[(i, i)]);
            if m.is_nan() || m <= 0.0 || !c.is_finite() || !kk.is_finite() {
                return Err(ModalError::Eigen);
            }
            let [rp, rm] = quadratic_roots(m, c, kk);
            // m s^2 + c s + k - m (s - r+)(s - r-) = s (c + m (r+ + r-)) + (k - m r+ r-)
            let (sum, product) = (rp + rm, rp * rm);
            gamma[i] += (c + m * sum.re).abs()
                + m * sum.im.abs()
                + 8.0 * eps * (c.abs() + m * modulus(sum));
            kappa[i] += (kk - m * product.re).abs()
                + m * product.im.abs()
                + 8.0 * eps * (kk.abs() + m * modulus(product));
            damping_scale = damping_scale.max(c.abs() + 2.0 * (m * kk.abs()).sqrt());
            mass.push(m);
            roots.push(rp);
            roots.push(rm);
        }
        let coupling =
            gamma.iter().fold(0.0f64, |a, &x| a.max(x)) / damping_scale.max(f64::MIN_POSITIVE);
        let mass_coupling = (0..n).fold(0.0f64, |a, i| a.max(mu[i] / mass[i]));
        let worst = coupling.max(mass_coupling);
        if worst.is_nan() || worst > MAX_COUPLING {
            return Err(ModalError::Coupled { coupling: worst });
        }
        let mut phi_u = Vec::with_capacity(n * k);
        for i in 0..n {
            for &u in &support {
                phi_u.push(phi[(u, i)]);
            }
        }
        let phi_l1: Vec<f64> = (0..k)
            .map(|a| (0..n).map(|i| phi_u[i * k + a].abs()).sum::<f64>() * sum_inflation)
            .collect();
        let mut terms: Vec<Term> = Vec::new();
        for f in &sys.feedback {
            let block = |m: &Option<Array2<f64>>| -> Vec<f64> {
                let mut out = vec![0.0; k * k];
                if let Some(m) = m {
                    for (a, &i) in support.iter().enumerate() {
                        for (b, &j) in support.iter().enumerate() {
                            out[a * k + b] = m[[i, j]];
                        }
                    }
                }
                out
            };
            let (p, v) = (block(&f.position), block(&f.velocity));
            // equal delays are the same number written twice: merged
            #[allow(clippy::float_cmp)]
            match terms.iter_mut().find(|t| t.delay == f.delay) {
                Some(t) => {
                    t.p.iter_mut().zip(&p).for_each(|(x, y)| *x += y);
                    t.v.iter_mut().zip(&v).for_each(|(x, y)| *x += y);
                }
                None => terms.push(Term {
                    delay: f.delay,
                    p,
                    v,
                    p_norm: 0.0,
                    v_norm: 0.0,
                }),
            }
        }
        let frobenius = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>().sqrt() * (1.0 + 4.0 * eps);
        for t in &mut terms {
            t.p_norm = frobenius(&t.p);
            t.v_norm = frobenius(&t.v);
        }
        // Newton starts from the modes and from midway between neighbouring ones: feedback on
        // an end mass moves the low modes by about their spacing, and between two poles of `g`
        // on the axis lies one of its zeros (an interlacing, as for a rank-one update)
        let mut upper: Vec<Complex64> = roots.iter().copied().filter(|r| r.im >= 0.0).collect();
        upper.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
        let mut candidates = upper.clone();
        candidates.extend(upper.windows(2).map(|w| 0.5 * (w[0] + w[1])));
        Ok(Self {
            n,
            k,
            mass,
            roots,
            mu,
            gamma,
            kappa,
            phi: phi_u,
            phi_l1,
            terms,
            candidates,
        })
    }

    /// The fixed point of `s = r - c B(s) / (1 + h_r(s) B(s))` from the modal root `r` of
    /// mode `i` (see [`Characteristic::candidates_in`]), `k = 1`; `None` if it does not settle.
    fn pole_root(&self, i: usize, r: Complex64, other: Complex64) -> Option<Complex64> {
        let c = Complex64::new(self.phi[i] * self.phi[i], 0.0) / (self.mass[i] * (r - other));
        let mut s = r;
        for _ in 0..30 {
            // on the pole itself the rest of the sum is its limit, taken a hair away
            let probe = if s == r {
                r + Complex64::new(0.0, 1e-9 * modulus(r).max(1.0))
            } else {
                s
            };
            let rest = self.resolvent(probe).0[0] - c / (probe - r);
            let b = self.block(s).0[0];
            let next = r - c * b / (1.0 + rest * b);
            if !next.is_finite() {
                return None;
            }
            let done = modulus(next - s) <= 1e-12 * modulus(s).max(1.0);
            s = next;
            if done {
                break;
            }
        }
        Some(s)
    }

    /// `s^2 + mu B(s)` for `k = 1` (see [`Characteristic::candidates_in`]).
    fn far_field(&self) -> Option<Quasipolynomial> {
        if self.k != 1 || self.terms.is_empty() {
            return None;
        }
        let mu: f64 = (0..self.n)
            .map(|i| self.phi[i] * self.phi[i] / self.mass[i])
            .sum();
        let mut delays = vec![0.0];
        let mut coefs = vec![vec![0.0, 0.0, 1.0]];
        for t in &self.terms {
            delays.push(t.delay);
            coefs.push(vec![mu * t.p[0], mu * t.v[0]]);
        }
        Quasipolynomial::new(delays, coefs).ok()
    }

    /// Degrees of freedom (the first-order state has `2 n`).
    pub fn dofs(&self) -> usize {
        self.n
    }

    /// `f = prod d_i g_a`, `f'` (the modulus moved into range) and `g_a` itself.
    fn evaluate(&self, s: Complex64) -> (Complex64, Complex64, Complex64) {
        let (ld, ln, phase) = self.modal_product(s);
        let (g, dg) = self.g(s);
        if modulus(g) == 0.0 {
            return (Complex64::new(0.0, 0.0), dg, g);
        }
        let t = ld + ratio(dg, g);
        let (v, _) = representable(phase * g / modulus(g), ln + modulus(g).ln(), t.norm().ln());
        (v, v * t, g)
    }

    /// `H_a(s)` and `H_a'(s)`, `k x k` row-major.
    fn resolvent(&self, s: Complex64) -> (Vec<Complex64>, Vec<Complex64>) {
        let k = self.k;
        let mut h = vec![Complex64::new(0.0, 0.0); k * k];
        let mut dh = h.clone();
        let one = Complex64::new(1.0, 0.0);
        for i in 0..self.n {
            let (a, b) = (s - self.roots[2 * i], s - self.roots[2 * i + 1]);
            let inv = ratio(one, a * b * self.mass[i]);
            let dinv = -inv * (ratio(one, a) + ratio(one, b));
            let phi = &self.phi[i * k..(i + 1) * k];
            for x in 0..k {
                for y in 0..k {
                    let w = phi[x] * phi[y];
                    h[x * k + y] += inv * w;
                    dh[x * k + y] += dinv * w;
                }
            }
        }
        (h, dh)
    }

    /// `B(s)` and `B'(s)`, `k x k` row-major.
    fn block(&self, s: Complex64) -> (Vec<Complex64>, Vec<Complex64>) {
        let k = self.k;
        let mut b = vec![Complex64::new(0.0, 0.0); k * k];
        let mut db = b.clone();
        for t in &self.terms {
            let e = (-s * t.delay).exp();
            for x in 0..k * k {
                let pv = t.p[x] + s * t.v[x];
                b[x] += e * pv;
                db[x] += e * (t.v[x] - pv * t.delay);
            }
        }
        (b, db)
    }

    /// `g_a(s) = det(I + H_a B)` and `g_a'(s)`.
    fn g(&self, s: Complex64) -> (Complex64, Complex64) {
        let k = self.k;
        if k == 0 {
            return (Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.0));
        }
        let (h, dh) = self.resolvent(s);
        let (b, db) = self.block(s);
        let mut g = Dense::zeros(k, k);
        let mut dg = Dense::zeros(k, k);
        for x in 0..k {
            for y in 0..k {
                let mut v = if x == y {
                    Complex64::new(1.0, 0.0)
                } else {
                    Complex64::new(0.0, 0.0)
                };
                let mut dv = Complex64::new(0.0, 0.0);
                for z in 0..k {
                    v += h[x * k + z] * b[z * k + y];
                    dv += dh[x * k + z] * b[z * k + y] + h[x * k + z] * db[z * k + y];
                }
                g[(x, y)] = v;
                dg[(x, y)] = dv;
            }
        }
        let lu = Lu::new(g);
        let det = lu.det();
        if modulus(det) == 0.0 {
            return (det, Complex64::new(0.0, 0.0));
        }
        let x = lu.solve(dg);
        let trace: Complex64 = (0..k).map(|i| x[(i, i)]).sum();
        (det, det * trace)
    }

    /// `sum_i 1 / (s - r_i)` over every modal root (the log-derivative of `prod d_i`),
    /// `sum ln |d_i(s)|` and the unit phase of `prod d_i(s)`.
    fn modal_product(&self, s: Complex64) -> (Complex64, f64, Complex64) {
        let one = Complex64::new(1.0, 0.0);
        let mut log_derivative = Complex64::new(0.0, 0.0);
        let mut ln = 0.0;
        let mut phase = one;
        for i in 0..self.n {
            let (a, b) = (s - self.roots[2 * i], s - self.roots[2 * i + 1]);
            log_derivative += ratio(one, a) + ratio(one, b);
            let d = a * b;
            let dn = modulus(d);
            ln += (dn * self.mass[i]).ln();
            if dn > 0.0 {
                phase *= d / dn;
                phase /= modulus(phase);
            }
        }
        (log_derivative, ln, phase)
    }

    /// The size of `g`'s terms at `s`: `(1 + ||H_abs|| ||B_abs||)^k`, `H_abs` the modal sum of
    /// absolute values (the rounding scale of `g`).
    fn g_scale(&self, s: Complex64) -> f64 {
        let k = self.k;
        let mut abs = vec![0.0; k * k];
        for i in 0..self.n {
            let d = modulus((s - self.roots[2 * i]) * (s - self.roots[2 * i + 1])) * self.mass[i];
            let phi = &self.phi[i * k..(i + 1) * k];
            for x in 0..k {
                for y in 0..k {
                    abs[x * k + y] += (phi[x] * phi[y]).abs() / d;
                }
            }
        }
        let h = abs.iter().map(|v| v * v).sum::<f64>().sqrt();
        let b: f64 = self
            .terms
            .iter()
            .map(|t| (-s.re * t.delay).exp() * (t.p_norm + modulus(s) * t.v_norm))
            .sum();
        (1.0 + h * b).powi(k as i32)
    }

    /// The bounds of the module docs on the disk `|s - s0| <= delta`; `None` where the disk
    /// reaches a modal root or the scaled remainder `t > 1/2`.
    ///
    /// With `|D|^{1/2}` split off both sides, `D + E = |D|^{1/2} (U + X) |D|^{1/2}` (`U`
    /// diagonal unitary, `X = |D|^{-1/2} E |D|^{-1/2}` symmetric), `||X||_2 <= ||X||_inf <= t =
    /// max_i eps_i / sqrt(|d_i| d_min)` (the row sums of a symmetric majorant of `|X|` bound its
    /// column sums too); so `D + s E` stays invertible (item 1) and
    /// `|u^T ((D + E)^{-1} - D^{-1}) v| <= ||u~|| ||v~|| t / (1 - t)`, `u~_i = u_i / sqrt(|d_i|)`,
    /// whose squares are the diagonal of the absolute modal sum.
    fn disk_bounds(&self, s0: Complex64, delta: f64) -> Option<DiskBounds> {
        let k = self.k;
        let smax = modulus(s0) + delta;
        let mut sums = vec![0.0; k * k];
        let mut dsums = vec![0.0; k * k];
        let mut low = Vec::with_capacity(self.n);
        let mut d_min = f64::INFINITY;
        for i in 0..self.n {
            let da = modulus(s0 - self.roots[2 * i]) - delta;
            let db = modulus(s0 - self.roots[2 * i + 1]) - delta;
            if !(da > 0.0 && db > 0.0) {
                return None;
            }
            let l = self.mass[i] * da * db;
            low.push(l);
            d_min = d_min.min(l);
            let phi = &self.phi[i * k..(i + 1) * k];
            let slope = 1.0 / da + 1.0 / db;
            for x in 0..k {
                for y in 0..k {
                    let w = (phi[x] * phi[y]).abs() / l;
                    sums[x * k + y] += w;
                    dsums[x * k + y] += w * slope;
                }
            }
        }
        let t = (0..self.n)
            .map(|i| {
                let e = smax * smax * self.mu[i] + smax * self.gamma[i] + self.kappa[i];
                e / (low[i] * d_min).sqrt()
            })
            .fold(0.0f64, f64::max)
            * (1.0 + 4.0 * f64::EPSILON);
        if t.is_nan() || t > 0.5 {
            return None;
        }
        let inflation = 1.0 + 2.0 * self.n as f64 * f64::EPSILON;
        let frobenius = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt() * inflation;
        let factor = t / (1.0 - t);
        let e_h = (0..k)
            .flat_map(|a| (0..k).map(move |b| (a, b)))
            .map(|(a, b)| sums[a * k + a] * sums[b * k + b] * factor * factor)
            .sum::<f64>()
            .sqrt()
            * inflation;
        let re_low = s0.re - delta;
        let (mut b, mut db) = (0.0, 0.0);
        for t in &self.terms {
            let e = (-re_low * t.delay).exp();
            b += e * (t.p_norm + smax * t.v_norm);
            db += e * (t.delay * (t.p_norm + smax * t.v_norm) + t.v_norm);
        }
        Some(DiskBounds {
            h: frobenius(&sums),
            dh: frobenius(&dsums),
            e_h,
            b: b * inflation,
            db: db * inflation,
        })
    }

    /// Whether a step of `delta` from `s0`, where the computed `g_a` is `v`, is certified.
    ///
    /// The exact `g(s0)` is within `err` of `v`: the step holds when `err <= |v| / 8` (the
    /// sample's quadrant is then within `asin(1/8)` of the exact value's, theory 16.3) and the
    /// exact change on the disk, at most `2 err + variation`, stays below `THETA (|v| - err)`.
    fn step_holds(&self, s0: Complex64, v: Complex64, delta: f64) -> bool {
        let size = modulus_down(v.re, v.im);
        self.disk_errors(s0, delta).is_some_and(|(err, variation)| {
            8.0 * err <= size && add_up(2.0 * err, variation) <= THETA * down(size - err)
        })
    }

    /// On the disk `|s - s0| <= delta`: a bound on `|g - computed g_a|` (the modal remainder
    /// and the rounding) and on `|g_a(s) - g_a(s0)|`.
    fn disk_errors(&self, s0: Complex64, delta: f64) -> Option<(f64, f64)> {
        let d = self.disk_bounds(s0, delta)?;
        let (k, eps) = (self.k, f64::EPSILON);
        // the rounding of the computed H_a (n terms of a few operations each) and of B
        let e_hr = (self.n + 16) as f64 * eps * d.h;
        let longest = self.terms.iter().fold(0.0f64, |a, t| a.max(t.delay));
        let e_br = (16.0 * (self.terms.len() + 2) as f64 * eps
            + delay_factor_error(
                longest,
                Complex64::new(s0.re.abs() + delta, s0.im.abs() + delta),
            ))
            * d.b;
        let e_hb = (d.e_h + e_hr) * (d.b + e_br) + d.h * e_br;
        let a = 1.0 + d.h * d.b;
        // |det(A + X) - det A| <= (||A|| + ||X||)^k - ||A||^k, with X also holding the k x k
        // LU's backward error, gamma(12 k + 24) (||G||_F + ||L||_F ||U||_F) (theory 16.4):
        // partial pivoting keeps |l_ij| <= 1 and |u_ij| <= 2^{k-1} max |g_ij|, so
        // ||L||_F ||U||_F <= k^2 2^{k-1} ||G||_F, ||G||_F <= sqrt(k) ||G||_2; and the product
        // of U's diagonal rounds 3k times
        let growth = 1.0 + (k * k) as f64 * 2f64.powi(k as i32 - 1);
        let lu_backward = gamma(12 * k + 24) * growth * (k as f64).sqrt() * a;
        let err = power_increment(a, e_hb + lu_backward, k)
            + gamma(3 * k) * (a + e_hb + lu_backward).powi(k as i32);
        let variation = power_increment(a, delta * (d.dh * d.b + d.h * d.db), k);
        Some((err, variation))
    }
}

impl Characteristic for SecondOrder {
    /// `f = prod d_i(s) g_a(s)` (the determinant of `Q` up to the constant `det(Phi)^2`) and
    /// `f'`, the modulus moved into the floating-point range as the determinant's is.
    fn eval_with_derivative(&self, s: Complex64) -> (Complex64, Complex64) {
        let (v, dv, _) = self.evaluate(s);
        (v, dv)
    }

    fn value(&self, s: Complex64) -> Complex64 {
        let (_, ln, phase) = self.modal_product(s);
        let (g, _) = self.g(s);
        if modulus(g) == 0.0 {
            return g;
        }
        representable(phase * g / modulus(g), ln + modulus(g).ln(), 0.0).0
    }

    fn newton_step(&self, s: Complex64) -> Option<Complex64> {
        let (g, dg) = self.g(s);
        if modulus(g) == 0.0 {
            return Some(Complex64::new(0.0, 0.0));
        }
        let (ld, _, _) = self.modal_product(s);
        let step = ratio(Complex64::new(1.0, 0.0), ld + ratio(dg, g));
        step.is_finite().then_some(step)
    }

    /// `prod |d_i(s)|` times `g`'s term size ([`SecondOrder::g_scale`]), moved by the same
    /// factor as the value.
    fn term_scale(&self, s: Complex64) -> f64 {
        let (_, ln, phase) = self.modal_product(s);
        let (g, _) = self.g(s);
        let scale = self.g_scale(s).ln();
        if modulus(g) == 0.0 {
            return representable(phase, ln + scale, 0.0).1.exp();
        }
        let (_, a) = representable(phase, ln + modulus(g).ln(), 0.0);
        (a - modulus(g).ln() + scale).exp()
    }

    /// The relative residual `|g_a| / g_scale` and the condition, from logarithms (no product
    /// of `2 n` factors is formed).
    fn root_measures(&self, s: Complex64) -> RootMeasures {
        let (v, dv, g) = self.evaluate(s);
        let relative = modulus(g) / self.g_scale(s);
        let t = if modulus(v) > 0.0 {
            modulus(ratio(dv, v))
        } else {
            f64::INFINITY
        };
        RootMeasures {
            residual: modulus(v),
            relative_residual: relative,
            condition: (1.0 / (relative * t * modulus(s).max(1.0))).min(f64::MAX),
        }
    }

    /// The expanded delay `k max tau_j`.
    fn max_delay(&self) -> f64 {
        self.k as f64 * self.terms.iter().fold(0.0f64, |a, t| a.max(t.delay))
    }

    /// Half the expanded delay, as for a retarded determinant.
    fn grid_delay(&self) -> f64 {
        0.5 * self.max_delay()
    }

    fn kind(&self) -> Kind {
        Kind::Retarded
    }

    fn neutral_strip(&self) -> Option<[f64; 2]> {
        None
    }

    /// For `|s| = R >= 2 max |r_i|` and `Re s >= sigma`, `Phi^T Q(s) Phi = D (I + D^{-1} (E +
    /// Phi^T E_U B E_U^T Phi))` with the bracket's correction below 1 in the row-sum norm
    /// once `4 (R^2 mu_i + R gamma_i + kappa_i + l_i beta(R) L) / (m_i R^2) < 1` for every
    /// mode (`l_i = sum_a |phi_ia|`, `L = sum_b ||Phi_Ub||_1`, `beta` the feedback's size),
    /// which decreases with `R`: no root has `|s| >= R`.
    fn modulus_bound(&self, sigma: f64) -> Option<f64> {
        let k = self.k;
        let big_l: f64 = self.phi_l1.iter().sum();
        let (b0, b1) = self.terms.iter().fold((0.0, 0.0), |(x, y), t| {
            let e = (-sigma * t.delay).exp();
            (x + e * t.p_norm, y + e * t.v_norm)
        });
        let excess = |r: f64| -> f64 {
            (0..self.n)
                .map(|i| {
                    let l: f64 = self.phi[i * k..(i + 1) * k].iter().map(|x| x.abs()).sum();
                    let num = r * r * self.mu[i]
                        + r * self.gamma[i]
                        + self.kappa[i]
                        + l * (b0 + r * b1) * big_l;
                    4.0 * num / (self.mass[i] * r * r)
                })
                .fold(0.0f64, f64::max)
                * (1.0 + 1e-9)
        };
        let r_max = self.roots.iter().fold(0.0f64, |a, r| a.max(modulus(*r)));
        // in units of the smallest radius the bound holds from, 2 max |r_i|
        let r0 = (2.0 * r_max).max(1e-3);
        if excess(r0) < 1.0 {
            return Some(r0);
        }
        let (_, hi) = super::bound::bisect_decreasing(&|x: f64| excess(r0 * x.max(1.0)) - 1.0)?;
        // strictly past the sign change (the function decreases)
        Some(r0 * hi.max(1.0) * (1.0 + 1e-12))
    }

    /// The largest `delta <= max` (halving from the linear estimate) with the disk bound of
    /// the module docs; `None` where `|g_a|` does not exceed its own error bounds.
    fn certified_step(&self, s: Complex64, max: f64) -> (Complex64, Option<f64>) {
        let (v, dv) = self.g(s);
        if !(v.is_finite() && dv.is_finite()) || modulus(v) == 0.0 {
            return (v, None);
        }
        let mut delta = (THETA * modulus(v) / modulus(dv).max(f64::MIN_POSITIVE)).min(max);
        for _ in 0..60 {
            if self.step_holds(s, v, delta) {
                return (v, Some(delta));
            }
            delta *= 0.5;
        }
        (v, None)
    }

    fn candidates(&self) -> &[Complex64] {
        &self.candidates
    }

    /// The argument principle on a square around `s` whose half-side lets `|g_a|` on its
    /// boundary (about `|g_a'|` times it) clear the error bounds eight times over: the modal
    /// remainder decides how closely a root beside a mode can be placed. `None` unless the
    /// square counts exactly one root.
    fn enclosure(&self, s: Complex64) -> Option<f64> {
        let (v, dv) = self.g(s);
        let slope = modulus(dv);
        if !(slope > 0.0 && slope.is_finite() && v.is_finite()) {
            return None;
        }
        let size = modulus(s).max(1.0);
        let mut half = 1e-10 * size;
        for _ in 0..8 {
            let (err, _) = self.disk_errors(s, 2.0 * half)?;
            let needed = 8.0 * (err + modulus(v)) / slope;
            if needed <= half {
                break;
            }
            half = needed.min(1e3 * half);
        }
        for _ in 0..3 {
            let square = super::geometry::Rect {
                re_min: s.re - half,
                re_max: s.re + half,
                im_min: s.im - half,
                im_max: s.im + half,
            };
            match super::argument::count_roots(self, &square, false, false) {
                Ok(c) if c.roots == 1 => return Some(half * std::f64::consts::SQRT_2),
                Ok(_) => return None,
                Err(_) => half *= 10.0,
            }
        }
        None
    }

    /// For one touched degree of freedom, the roots of the far field `s^2 + mu B(s)` in the
    /// rectangle (`mu = (M^{-1})_UU`: beyond the modes `H(s) ~ mu / s^2`): where the delayed
    /// terms, not the modes, place roots (the chains of a retarded loop), Newton starts near
    /// them instead of on a grid that the crowded modes alias.
    ///
    /// And from each mode near the rectangle, the root its pole turns into: Newton's method
    /// cannot start on a pole of `f'/f`, and from a nearby point it often lands on a
    /// neighbouring mode's root, so the mode's own term is kept apart (`k = 1`):
    /// `s = r - c B(s) / (1 + h_r(s) B(s))`, `c` the residue of `H_a` at `r` and `h_r` the
    /// rest of the sum, iterated from `r`.
    fn candidates_in(&self, re: [f64; 2], im: [f64; 2]) -> Vec<Complex64> {
        let mut out = Vec::new();
        if self.k == 1 {
            let margin = 0.05 * ((re[1] - re[0]) + (im[1] - im[0]));
            let near = |r: &Complex64| {
                r.re > re[0] - margin
                    && r.re < re[1] + margin
                    && r.im > im[0] - margin
                    && r.im < im[1] + margin
            };
            for i in 0..self.n {
                let (r, other) = (self.roots[2 * i], self.roots[2 * i + 1]);
                if near(&r) && modulus(r - other) > 0.0 {
                    if let Some(s) = self.pole_root(i, r, other) {
                        out.push(s);
                    }
                }
            }
        }
        let Some(q) = self.far_field() else {
            return out;
        };
        let Ok(region) = super::Region::new(re[0], re[1], im[0], im[1]) else {
            return out;
        };
        let settings = super::RootSettings {
            parallel: false,
            ..super::RootSettings::default()
        };
        if let Ok(r) = super::find_roots(&q, &region, &settings) {
            out.extend(r.roots.iter().map(|x| Complex64::new(x.re, x.im)));
        }
        out
    }

    /// The modal roots strictly inside the rectangle: the zeros of `det P` the counted `g`
    /// does not show (module docs, item 1).
    fn winding_offset(&self, re: [f64; 2], im: [f64; 2]) -> i64 {
        self.roots
            .iter()
            .filter(|r| r.re > re[0] && r.re < re[1] && r.im > im[0] && r.im < im[1])
            .count() as i64
    }
}
