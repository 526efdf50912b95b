//! Enclosures of simple roots of `det M(s)` from the bordered function (`docs/theory.md` 12.5).
//!
//! Near a simple root `s0`, bordering `M(s0)` with approximate left and right null vectors
//! `y`, `x` gives a well-conditioned matrix `B(z) = [[M(z), y], [x^H, 0]]`, and by Cramer's
//! rule `g(z) = (B(z)^{-1})_{n+1, n+1} = det M(z) / det B(z)`. On a disk where `B(z)` stays
//! invertible (`||B(s0)^{-1}|| sup ||M(z) - M(s0)|| < 1`) the roots of `det M` are those of the
//! scalar `g`, and Rouche's theorem against `g`'s linear part proves exactly one there:
//! with `K = B(s0)^{-1}`, `u = K e`, `l = e^T K`, `E(z) = M(z) - M(s0)`,
//!
//! ```text
//! |g(z) - g(s0) - g'(s0) (z - s0)| <= ||l|| ||u|| (mu2 rho^2 / 2 + ||K|| eps^2 / (1 - ||K|| eps))
//! ```
//!
//! (`eps = sup ||E||`, `mu2 = sup ||M''||` on the disk; the Neumann series of `(B0 + E)^{-1}`),
//! which must stay below `|g'(s0)| rho - |g(s0)|`. Unlike a count on a small square, the cost is
//! three factorisations whatever the conditioning, and the radius is scale-invariant: `g'(s0)
//! = -l^T M'(s0) u` is the eigenvalue derivative `y^H M' x` of the normalised null vectors.

use super::Determinant;
use crate::interval::rounding::{add_up, down, gamma, inflate, mul_up, up};
use crate::quasipoly::modulus;
use crate::roots::lu::{Dense, Lu};
use num_complex::Complex64;

/// Relative rounding allowed on the bordered inverse before the enclosure is refused.
const MAX_ROUNDING: f64 = 1e-3;

/// A radius `rho` such that the disk of radius `rho` around `s0` holds exactly one root of
/// `det M`; `None` when the bounds cannot show it (a multiple root, a cluster, or rounding).
pub(super) fn simple_root_radius(det: &Determinant, s0: Complex64) -> Option<f64> {
    let n = det.dimension();
    let (m0, m1) = det.characteristic(s0, true);
    if !m0.data.iter().chain(&m1.data).all(|z| z.is_finite()) {
        return None;
    }
    let x = null_vector(&m0, false)?;
    let y = null_vector(&m0, true)?;
    // B0 = [[M0, y], [x^H, 0]]
    let mut b = Dense::zeros(n + 1, n + 1);
    for i in 0..n {
        for j in 0..n {
            b[(i, j)] = m0[(i, j)];
        }
        b[(i, n)] = y[i];
        b[(n, i)] = x[i].conj();
    }
    let b_norm = inflate(frobenius(&b), 2 * (n + 1) * (n + 1));
    let mut identity = Dense::zeros(n + 1, n + 1);
    for i in 0..=n {
        identity[(i, i)] = Complex64::new(1.0, 0.0);
    }
    let lu = Lu::new(b);
    let k = lu.solve(identity);
    if !k.data.iter().all(|z| z.is_finite()) {
        return None;
    }
    let k_norm = inflate(frobenius(&k), 2 * (n + 1) * (n + 1));
    // the computed inverse: each column solves B0 + Delta with ||Delta||_F <= eps_F (the LU's
    // and the solves' backward error and the entries' rounding, theory 16.4), so ||K - K^||_F
    // <= r ||K^||_F with r = kappa / (1 - kappa), kappa = eps_F ||K^||_F
    let (m_rounding, m1_rounding) = det.matrix_rounding(s0);
    let eps_f = add_up(
        mul_up(
            gamma(12 * (n + 1) + 24),
            add_up(b_norm, inflate(lu.factor_norms(), 2 * n + 4)),
        ),
        m_rounding,
    );
    let kappa = mul_up(eps_f, k_norm);
    if kappa.is_nan() || kappa >= 0.5 {
        return None;
    }
    let dk = mul_up(up(kappa / down(1.0 - kappa)), k_norm);
    if dk.is_nan() || dk > MAX_ROUNDING * k_norm {
        return None;
    }
    let u: Vec<Complex64> = (0..=n).map(|i| k[(i, n)]).collect();
    let l: Vec<Complex64> = (0..=n).map(|j| k[(n, j)]).collect();
    let g0 = k[(n, n)];
    // g'(s0) = -l^T B'(s0) u, B' = [[M', 0], [0, 0]]
    let mut g1 = Complex64::new(0.0, 0.0);
    for i in 0..n {
        let mut row = Complex64::new(0.0, 0.0);
        for j in 0..n {
            row += m1[(i, j)] * u[j];
        }
        g1 -= l[i] * row;
    }
    let norm = |v: &[Complex64]| v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    let (u_norm, l_norm, k_up) = (norm(&u) + dk, norm(&l) + dk, k_norm + dk);
    let m1_norm = add_up(inflate(frobenius(&m1), 2 * n * n), m1_rounding);
    // errors of the computed g(s0) and g'(s0): the entries of K are off by at most dk, M' by
    // its rounding, and the product l^T M' u adds its own (n terms per row)
    let e0 = dk;
    let e1 = m1_norm * (dk * (u_norm + l_norm) + 4.0 * n as f64 * f64::EPSILON * u_norm * l_norm)
        + m1_rounding * u_norm * l_norm;
    let slope = modulus(g1) - e1;
    if slope.is_nan() || slope <= 0.0 {
        return None;
    }
    let value = modulus(g0) + e0;
    let mut rho = 2.0 * value / slope;
    if rho == 0.0 {
        rho = 4.0 * f64::EPSILON * modulus(s0).max(f64::MIN_POSITIVE);
    }
    for _ in 0..6 {
        let (eps, mu2) = det.increment_bounds(s0, rho);
        let ke = k_up * eps;
        if ke < 0.5 {
            let remainder =
                l_norm * u_norm * (0.5 * mu2 * rho * rho + k_up * eps * eps / (1.0 - ke));
            if remainder + value < slope * rho {
                return Some(rho);
            }
        }
        rho *= 4.0;
    }
    None
}

/// A unit approximate null vector of `m` (of `m^H` with `adjoint`): two steps of inverse
/// iteration from a fixed start, which a nearly singular `m` turns into its null direction.
/// The matrix is shifted by `1e-14 ||m||_F (1 + i)` first, so that an exactly singular one
/// (at an exact root) still factorises; the shift is far below the gap to the next singular
/// value of a simple root, and only the start of the bordering depends on it.
fn null_vector(m: &Dense, adjoint: bool) -> Option<Vec<Complex64>> {
    let n = m.rows;
    let shift = Complex64::new(1.0, 1.0) * (1e-14 * frobenius(m)).max(f64::MIN_POSITIVE);
    let mut a = Dense::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = if adjoint { m[(j, i)].conj() } else { m[(i, j)] };
        }
        a[(i, i)] += shift;
    }
    let lu = Lu::new(a);
    let mut v = Dense::zeros(n, 1);
    for i in 0..n {
        // a start with no special direction
        v[(i, 0)] = Complex64::new(1.0 + 0.1 * i as f64, 0.37 * ((i * 7) % 5) as f64);
    }
    for _ in 0..2 {
        v = lu.solve(v);
        let size = frobenius(&v);
        if !(size.is_finite() && size > 0.0) {
            return None;
        }
        for z in &mut v.data {
            *z /= size;
        }
    }
    Some(v.data)
}

fn frobenius(m: &Dense) -> f64 {
    m.data.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
}
