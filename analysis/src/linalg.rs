//! Dense linear-algebra helpers shared by simulation, the sampled model and identification:
//! the matrix exponential and the exact zero-order-hold discretisation (`docs/theory.md`
//! section 9.1).

use ndarray::{Array1, Array2};

/// `e^{M}` by scaling and squaring with a Taylor polynomial of degree 18 (for `|M|_1 <= 1/2`
/// after scaling its truncation error is below 1e-22 relative).
pub fn expm(m: &Array2<f64>) -> Array2<f64> {
    let n = m.nrows();
    let norm = (0..n)
        .map(|j| (0..n).map(|i| m[[i, j]].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let squarings = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let a = m / 2f64.powi(squarings);
    let mut result = Array2::<f64>::eye(n);
    let mut term = Array2::<f64>::eye(n);
    for k in 1..=18 {
        term = term.dot(&a) / k as f64;
        result += &term;
    }
    for _ in 0..squarings {
        result = result.dot(&result);
    }
    result
}

/// Exact discretisation of `z' = A z + b u` with `u` held over a period: `(Phi, Gamma)` from
/// the exponential of `[[A, b], [0, 0]] T`.
pub fn discretize(a: &Array2<f64>, b: &Array1<f64>, period: f64) -> (Array2<f64>, Array1<f64>) {
    let n = a.nrows();
    let mut m = Array2::<f64>::zeros((n + 1, n + 1));
    for i in 0..n {
        for j in 0..n {
            m[[i, j]] = a[[i, j]] * period;
        }
        m[[i, n]] = b[i] * period;
    }
    let e = expm(&m);
    let phi = e.slice(ndarray::s![..n, ..n]).to_owned();
    let gamma = e.slice(ndarray::s![..n, n]).to_owned();
    (phi, gamma)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn expm_of_a_rotation_generator() {
        let m = array![[0.0, -2.0], [2.0, 0.0]];
        let e = expm(&m);
        assert!((e[[0, 0]] - 2f64.cos()).abs() < 1e-15 && (e[[1, 0]] - 2f64.sin()).abs() < 1e-15);
    }

    #[test]
    fn discretisation_of_an_integrator_chain() {
        // x'' = u: Phi = [[1, T], [0, 1]], Gamma = [T^2/2, T]
        let (phi, gamma) = discretize(&array![[0.0, 1.0], [0.0, 0.0]], &array![0.0, 1.0], 0.1);
        assert!((phi[[0, 1]] - 0.1).abs() < 1e-16 && (gamma[0] - 0.005).abs() < 1e-17);
    }
}
