//! The linear sampled loop as a transition matrix on its delay line, and its eigenvalues (faer):
//! the designed pair as the implementation has it (`docs/theory.md` 9.2).

use super::controller::{SampledLoop, VelocityEstimate};
use crate::design::Design;
use crate::linalg::discretize;
use crate::model::Tds;
use crate::simulate::SimulateError;
use ndarray::{Array1, Array2};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// The linear closed loop's transition matrix, on the state
/// `[x_k, v_k, x_{k-1}..x_{k-N}, vf_{k-1}..vf_{k-N}, u_{k-1}..u_{k-latency}]`
/// (with exact velocity the `vf` part holds `v_{k-1}..v_{k-N}` and `x_{k-1}` is kept for
/// uniformity).
pub fn transition_matrix(design: &Design, lp: &SampledLoop) -> Array2<f64> {
    let n = lp.delay_samples;
    let lat = lp.latency;
    let dim = 2 + n + n + lat;
    let Tds { a0: a, b, .. } = Tds::plant(&design.plant);
    let (phi, gamma) = discretize(&a, &b, lp.period);
    let t = lp.period;
    let alpha = lp.alpha();
    let ix = |j: usize| 2 + (j - 1); // x_{k-j}, j = 1..=n
    let ivf = |j: usize| 2 + n + (j - 1); // vf_{k-j}
    let iu = |j: usize| 2 + 2 * n + (j - 1); // u_{k-j}
    // vf_k as a row over the state
    let mut vf = Array1::<f64>::zeros(dim);
    match lp.velocity {
        VelocityEstimate::Exact => vf[1] = 1.0,
        _ => {
            vf[0] += (1.0 - alpha) / t;
            vf[ix(1)] -= (1.0 - alpha) / t;
            vf[ivf(1)] += alpha;
        }
    }
    // u_k = -g1 x_{k-N} - g2 vf_{k-N} - kd vf_k
    let mut u = -design.kd * &vf;
    u[ix(n)] -= design.g1;
    u[ivf(n)] -= design.g2;
    // the input applied over this period: u_k, or u_{k-latency}
    let mut applied = Array1::<f64>::zeros(dim);
    if lat == 0 {
        applied.assign(&u);
    } else {
        applied[iu(lat)] = 1.0;
    }
    let mut m = Array2::<f64>::zeros((dim, dim));
    for r in 0..2 {
        for c in 0..2 {
            m[[r, c]] += phi[[r, c]];
        }
        for c in 0..dim {
            m[[r, c]] += gamma[r] * applied[c];
        }
    }
    // shifts: x_{k+1-1} = x_k, x_{k+1-j} = x_{k-(j-1)}
    m[[ix(1), 0]] = 1.0;
    for j in 2..=n {
        m[[ix(j), ix(j - 1)]] = 1.0;
    }
    for c in 0..dim {
        m[[ivf(1), c]] = vf[c];
    }
    for j in 2..=n {
        m[[ivf(j), ivf(j - 1)]] = 1.0;
    }
    if lat > 0 {
        for c in 0..dim {
            m[[iu(1), c]] = u[c];
        }
        for j in 2..=lat {
            m[[iu(j), iu(j - 1)]] = 1.0;
        }
    }
    m
}

/// The sampled loop's eigenvalue that corresponds to the designed pair, as continuous rates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampledPair {
    /// The eigenvalue `z` nearest `e^{i wd T}`.
    pub z: Complex64,
    /// `ln|z| / T`: the growth rate the implementation gives the DR's oscillation, 1/s.
    pub growth_rate: f64,
    /// `arg(z) / T`, rad/s.
    pub omega: f64,
    /// The largest `ln|z| / T` over all eigenvalues.
    pub max_growth_rate: f64,
}

/// The eigenvalues of the linear sampled loop (faer), and the designed pair among them.
pub fn sampled_pair(design: &Design, lp: &SampledLoop) -> Result<SampledPair, SimulateError> {
    lp.validate()?;
    designed_eigenvalue(&transition_matrix(design, lp), design.wd, lp.period)
}

/// The eigenvalues of a sampled loop's transition matrix `m` (faer, dense) at the period
/// `period`, and the one nearest `e^{i wd T}`: the designed pair as the implementation has it.
pub fn designed_eigenvalue(
    m: &Array2<f64>,
    wd: f64,
    period: f64,
) -> Result<SampledPair, SimulateError> {
    let dim = m.nrows();
    let fm = faer::Mat::<f64>::from_fn(dim, dim, |i, j| m[[i, j]]);
    let eig = fm.eigenvalues().map_err(|_| SimulateError::Eigenvalues)?;
    let t = period;
    let target = Complex64::from_polar(1.0, wd * t);
    let z = eig
        .iter()
        .map(|e| Complex64::new(e.re, e.im))
        .min_by(|a, b| (a - target).norm().total_cmp(&(b - target).norm()))
        .ok_or(SimulateError::Eigenvalues)?;
    let max_growth_rate = eig
        .iter()
        .map(|e| Complex64::new(e.re, e.im).norm().ln() / t)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(SampledPair {
        z,
        growth_rate: z.norm().ln() / t,
        omega: z.arg().abs() / t,
        max_growth_rate,
    })
}
