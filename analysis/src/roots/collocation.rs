//! Newton's starting points for a dense matrix system from a spectral discretisation of its
//! infinitesimal generator (`docs/theory.md` 12.8), the method of TRACE-DDE and TDS-CONTROL.
//!
//! The delay equation acts on histories `phi` on `[-tau, 0]`; its generator is `phi -> phi'`
//! with the equation as the condition at `0`. Collocating `phi` at `N + 1` Chebyshev points
//! turns it into an `n (N + 1)` square matrix whose eigenvalues approximate the characteristic
//! roots, those with `|s| tau` small against `N` to many digits. Only work depends on them: the
//! finder refines each by Newton on `det M(s)` and the argument principle certifies the count.

use num_complex::Complex64;

/// The largest discretised generator whose eigenvalues are computed (`n (N + 1)`): dense
/// eigenvalues cost `~10 dim^3` operations (faer: 0.1 s at 448 on 2 cores), against the grid's
/// factorisation per node that they replace; 1,200 serve 200 dense states in a 1 x 1 region.
pub(super) const MAX_DIMENSION: usize = 1_600;

/// Collocation points for roots up to modulus `radius`: `N = ceil(radius tau / 2) + 3`.
/// Chebyshev interpolation resolves `e^{s theta}` on `[-tau, 0]` once `N` exceeds about half
/// of `|s| tau`; on a random 32-state system with delays 1 and 2 (`|s| tau` up to 16.5),
/// `N = 12` already puts every root of the region within 0.3 of an eigenvalue, close enough
/// for Newton, and `N = 16` within 1e-2.
pub(super) fn points_for(radius: f64, tau: f64) -> usize {
    let n = (0.5 * radius * tau).ceil() + 3.0;
    if n.is_finite() && n < 1e6 {
        n as usize
    } else {
        usize::MAX
    }
}

/// Whether the eigenvalues are worth computing instead of a grid of `nodes` factorisations
/// of `M(s)`: the dense eigenvalues cost about as much as `6 (N + 1)^3` such factorisations
/// (both scale with `n^3`; measured on the random systems of `scripts/bench_matrix.py`: at 16
/// states, `N = 13` and 8,190 nodes, the grid was faster, 45 against 55 ms; at 32 states and
/// 31,248 nodes the eigenvalues, 313 against 456 ms).
pub(super) fn pays(points: usize, nodes: f64) -> bool {
    let p = (points + 1) as f64;
    6.0 * p * p * p < nodes
}

/// One term of the system as the generator sees it: `delay`, the row-major `n x n` entries, and
/// whether it multiplies the delayed derivative (`H_k`, entering as `-H_k phi'(-delay)`) or the
/// delayed state (`A_j`, entering as `A_j phi(-delay)`).
pub(super) struct GeneratorTerm<'a> {
    pub delay: f64,
    pub entries: &'a [f64],
    pub derivative: bool,
}

/// The eigenvalues of the generator of `x'(t) + sum_k H_k x'(t - g_k) = sum_j A_j x(t - tau_j)`
/// (delays in `[0, tau]`, `tau > 0` the longest) collocated at `points + 1` Chebyshev points;
/// `None` when the dimension exceeds [`MAX_DIMENSION`] or the eigenvalues do not converge.
pub(super) fn generator_eigenvalues(
    n: usize,
    terms: &[GeneratorTerm<'_>],
    tau: f64,
    points: usize,
) -> Option<Vec<Complex64>> {
    let big_n = points.max(2);
    let dim = n.checked_mul(big_n + 1)?;
    if dim > MAX_DIMENSION || !(tau > 0.0 && tau.is_finite()) {
        return None;
    }
    let x: Vec<f64> = (0..=big_n)
        .map(|k| (std::f64::consts::PI * k as f64 / big_n as f64).cos())
        .collect();
    let d = differentiation(&x, 2.0 / tau);
    let mut g = faer::Mat::<f64>::zeros(dim, dim);
    // block rows 1..N: phi'(theta_i) = sum_m D_im phi(theta_m)
    for i in 1..=big_n {
        for (m, &dim_) in d[i].iter().enumerate() {
            if dim_ != 0.0 {
                for r in 0..n {
                    g[(i * n + r, m * n + r)] = dim_;
                }
            }
        }
    }
    // block row 0: the equation at theta = 0
    for t in terms {
        // theta = -delay is x = 1 - 2 delay / tau on [-1, 1]
        let at = interpolation_row(&x, 1.0 - 2.0 * t.delay / tau);
        let weights: Vec<f64> = if t.derivative {
            (0..=big_n)
                .map(|m| -(0..=big_n).map(|k| at[k] * d[k][m]).sum::<f64>())
                .collect()
        } else {
            at
        };
        for (m, &w) in weights.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            for r in 0..n {
                for c in 0..n {
                    let a = t.entries[r * n + c];
                    if a != 0.0 {
                        g[(r, m * n + c)] += w * a;
                    }
                }
            }
        }
    }
    let eig = g.eigenvalues().ok()?;
    let out: Vec<Complex64> = eig.iter().map(|e| Complex64::new(e.re, e.im)).collect();
    out.iter().all(|z| z.is_finite()).then_some(out)
}

/// The Chebyshev differentiation matrix on the points `x_k = cos(k pi / N)` (Trefethen,
/// *Spectral Methods in MATLAB*, ch. 6), times `scale`; diagonal entries as the negative row
/// sums, which differentiates constants exactly.
fn differentiation(x: &[f64], scale: f64) -> Vec<Vec<f64>> {
    let big_n = x.len() - 1;
    let c = |k: usize| {
        let end = if k == 0 || k == big_n { 2.0 } else { 1.0 };
        if k % 2 == 0 { end } else { -end }
    };
    let mut d = vec![vec![0.0; big_n + 1]; big_n + 1];
    for i in 0..=big_n {
        let mut sum = 0.0;
        for j in 0..=big_n {
            if i != j {
                let v = c(i) / c(j) / (x[i] - x[j]);
                d[i][j] = v * scale;
                sum += v;
            }
        }
        d[i][i] = -sum * scale;
    }
    d
}

/// The Lagrange basis on the Chebyshev points evaluated at `at` (barycentric form, weights
/// `(-1)^k`, halved at both ends): the row that interpolates a history at `at`.
fn interpolation_row(x: &[f64], at: f64) -> Vec<f64> {
    let big_n = x.len() - 1;
    let mut row = vec![0.0; big_n + 1];
    if let Some(k) = x.iter().position(|&xk| (xk - at).abs() <= 1e-15) {
        row[k] = 1.0;
        return row;
    }
    let mut sum = 0.0;
    for (k, &xk) in x.iter().enumerate() {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let w = if k == 0 || k == big_n {
            0.5 * sign
        } else {
            sign
        };
        row[k] = w / (at - xk);
        sum += row[k];
    }
    for r in &mut row {
        *r /= sum;
    }
    row
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(delay: f64, entries: &[f64]) -> GeneratorTerm<'_> {
        GeneratorTerm {
            delay,
            entries,
            derivative: false,
        }
    }

    /// `x' = -x(t - 1)`: the roots of `s + e^{-s}`, the Lambert-W branches; the first pair is
    /// `W_0(-1) = -0.318131505204764 +- 1.337235701430689 i`.
    #[test]
    fn the_generator_of_a_scalar_delay_equation_has_the_lambert_roots() {
        let one = [-1.0];
        let terms = [state(1.0, &one)];
        let eig = generator_eigenvalues(1, &terms, 1.0, 20).unwrap();
        let target = Complex64::new(-0.318_131_505_204_764, 1.337_235_701_430_689);
        let best = eig
            .iter()
            .map(|z| (z - target).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-10, "nearest eigenvalue {best:e} away");
    }

    /// Delay-free terms give the matrix's own eigenvalues: `x' = A0 x` with `A0 = [[0, 1],
    /// [-4, 0]]` has `+-2 i`.
    #[test]
    fn undelayed_terms_give_the_matrix_eigenvalues() {
        let a0 = [0.0, 1.0, -4.0, 0.0];
        let small = [0.0; 4];
        let terms = [state(0.0, &a0), state(0.5, &small)];
        let eig = generator_eigenvalues(2, &terms, 0.5, 8).unwrap();
        let near = |t: Complex64| eig.iter().any(|z| (z - t).norm() < 1e-10);
        assert!(near(Complex64::new(0.0, 2.0)) && near(Complex64::new(0.0, -2.0)));
    }

    /// A neutral scalar `x' + h x'(t - 1) = -a x`: `s (1 + h e^{-s}) + a`, whose roots for
    /// large `|s|` approach the chain `Re s = ln|h|`; for `h = 0.5, a = 1` the real root of
    /// `s (1 + 0.5 e^{-s}) + 1 = 0` near `-0.77` (checked by the residual).
    #[test]
    fn a_neutral_term_enters_through_the_derivative() {
        let a0 = [-1.0];
        let h = [0.5];
        let terms = [
            state(0.0, &a0),
            GeneratorTerm {
                delay: 1.0,
                entries: &h,
                derivative: true,
            },
        ];
        let eig = generator_eigenvalues(1, &terms, 1.0, 24).unwrap();
        let f = |s: Complex64| s * (1.0 + 0.5 * (-s).exp()) + 1.0;
        let real = eig
            .iter()
            .filter(|z| z.im.abs() < 1e-9 && z.re.abs() < 2.0)
            .map(|z| f(*z).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(real < 1e-8, "residual {real:e}");
    }
}
