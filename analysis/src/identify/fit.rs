//! The constrained least-squares fit of `1/H(i w) = k - m w^2 + i c w` (`docs/theory.md` (25)).

use super::{FrfPoint, IdentifyError};
use crate::plant::Plant;
use serde::{Deserialize, Serialize};

/// Settings of [`fit`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitSettings {
    /// Fix `k` (from the step tests) instead of fitting it.
    pub fixed_k: Option<f64>,
    /// Weight each frequency by `|H|^2` (default): the residual is then `|1 - H model|`,
    /// the relative error of `H`, which an additive error of constant size on `H` makes
    /// equally noisy at every frequency. `false`: unweighted residuals of `1/H`.
    pub weight_by_magnitude: bool,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            fixed_k: None,
            weight_by_magnitude: true,
        }
    }
}

/// The least-squares fit of `1/H(i w) = k - m w^2 + i c w`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    /// The fitted plant.
    pub plant: Plant,
    /// Standard errors of `m`, `c`, `k` (`None` for a fixed `k` or a parameter on its bound).
    pub std_errors: [Option<f64>; 3],
    /// Which of `m, c, k >= 0` are active (the parameter is 0).
    pub at_bound: [bool; 3],
    /// The weighted residual's root mean square (relative error of `H` with magnitude weights).
    pub residual_rms: f64,
    /// The clarabel status (`Solved` or why not).
    pub solver_status: String,
}

/// Solves the small symmetric positive definite system `n x = r` (Cholesky).
fn solve_spd(n: &[[f64; 3]; 3], r: &[f64; 3], free: &[usize]) -> Option<Vec<f64>> {
    use faer::linalg::solvers::Solve;
    let d = free.len();
    let a = faer::Mat::<f64>::from_fn(d, d, |i, j| n[free[i]][free[j]]);
    let b = faer::Mat::<f64>::from_fn(d, 1, |i, _| r[free[i]]);
    let llt = a.llt(faer::Side::Lower).ok()?;
    let x = llt.solve(&b);
    Some((0..d).map(|i| x[(i, 0)]).collect())
}

fn inverse_diagonal(n: &[[f64; 3]; 3], free: &[usize]) -> Option<Vec<f64>> {
    (0..free.len())
        .map(|i| {
            let mut e = [0.0; 3];
            e[free[i]] = 1.0;
            solve_spd(n, &e, free).map(|x| x[i])
        })
        .collect()
}

/// Constrained weighted least squares for `(m, c, k) >= 0`: a QP solved by clarabel (columns
/// scaled to unit norm, tolerances 1e-10), then polished on the active set it finds by an exact
/// Cholesky solve of the free parameters' normal equations, so that an interior solution is the
/// least-squares solution to rounding. Standard errors are `sqrt(s^2 (A^T W A)^{-1}_ii)` over the
/// free parameters, `s^2` the weighted residual sum of squares over `2 n - p`.
pub fn fit(frf: &[FrfPoint], settings: &FitSettings) -> Result<Fit, IdentifyError> {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{
        DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    };
    if let Some(k) = settings.fixed_k {
        crate::check::nonnegative("fixed k", k)?;
    }
    let p = if settings.fixed_k.is_some() { 2 } else { 3 };
    if 2 * frf.len() <= p {
        return Err(IdentifyError::TooFew {
            what: "frequencies",
            need: p / 2 + 1,
            got: frf.len(),
        });
    }
    // rows (Re, Im) of A theta = b for theta = (m, c, k), each scaled by sqrt(weight)
    let mut rows: Vec<([f64; 3], f64)> = Vec::with_capacity(2 * frf.len());
    for pt in frf {
        let inv = 1.0 / pt.h;
        let s = if settings.weight_by_magnitude {
            pt.h.norm()
        } else {
            1.0
        };
        let w2 = pt.omega * pt.omega;
        let kfix = settings.fixed_k.unwrap_or(0.0);
        rows.push(([-w2 * s, 0.0, s], (inv.re - kfix) * s));
        rows.push(([0.0, pt.omega * s, 0.0], inv.im * s));
    }
    if rows
        .iter()
        .any(|(a, b)| !b.is_finite() || a.iter().any(|x| !x.is_finite()))
    {
        return Err(IdentifyError::Fit(
            "the frequency response has a zero or a non-finite value".into(),
        ));
    }
    let cols: Vec<usize> = (0..p).collect();
    let mut n = [[0.0; 3]; 3];
    let mut r = [0.0; 3];
    for (a, b) in &rows {
        for i in 0..p {
            r[i] += a[i] * b;
            for j in 0..p {
                n[i][j] += a[i] * a[j];
            }
        }
    }
    let scale: Vec<f64> = cols.iter().map(|&i| n[i][i].sqrt()).collect();
    if scale.iter().any(|&s| s == 0.0 || !s.is_finite()) {
        return Err(IdentifyError::Fit(
            "a parameter does not enter the data (zero column)".into(),
        ));
    }
    // the scaled QP: min 1/2 phi^T Ns phi - rs^T phi, phi_i = theta_i scale_i >= 0
    let upper: Vec<Vec<f64>> = (0..p)
        .map(|i| {
            (0..p)
                .map(|j| {
                    if j >= i {
                        n[i][j] / (scale[i] * scale[j])
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let pm = CscMatrix::from(&upper);
    let q: Vec<f64> = (0..p).map(|i| -r[i] / scale[i]).collect();
    let neg_identity: Vec<Vec<f64>> = (0..p)
        .map(|i| (0..p).map(|j| if i == j { -1.0 } else { 0.0 }).collect())
        .collect();
    let am = CscMatrix::from(&neg_identity);
    let bv = vec![0.0; p];
    let cones = [NonnegativeConeT(p)];
    let opts = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .map_err(|e| IdentifyError::Fit(format!("solver settings: {e}")))?;
    let mut solver = DefaultSolver::new(&pm, &q, &am, &bv, &cones, opts)
        .map_err(|e| IdentifyError::Fit(format!("solver set-up: {e:?}")))?;
    solver.solve();
    let status = solver.solution.status;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Err(IdentifyError::Fit(format!("clarabel: {status:?}")));
    }
    let phi = solver.solution.x.clone();
    // polish: parameters at their bound (phi below 1e-7 of the largest) stay 0, the rest solve
    // the normal equations exactly
    let big = phi.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    let free: Vec<usize> = (0..p).filter(|&i| phi[i] > 1e-7 * big).collect();
    let mut theta = [0.0; 3];
    if !free.is_empty() {
        let x = solve_spd(&n, &r, &free)
            .ok_or_else(|| IdentifyError::Fit("singular normal equations".into()))?;
        for (xi, &i) in x.iter().zip(&free) {
            theta[i] = *xi;
        }
    }
    if theta.iter().any(|&t| t < 0.0) {
        // the polished point left the feasible set: keep clarabel's
        for i in 0..p {
            theta[i] = (phi[i] / scale[i]).max(0.0);
        }
    }
    let rss: f64 = rows
        .iter()
        .map(|(a, b)| (a[0] * theta[0] + a[1] * theta[1] + a[2] * theta[2] - b).powi(2))
        .sum();
    let dof = (rows.len() - free.len()).max(1) as f64;
    let s2 = rss / dof;
    let diag = inverse_diagonal(&n, &free).unwrap_or_default();
    let mut std_errors = [None; 3];
    for (d, &i) in diag.iter().zip(&free) {
        std_errors[i] = Some((s2 * d).max(0.0).sqrt());
    }
    let mut at_bound = [false; 3];
    for (i, b) in at_bound.iter_mut().enumerate().take(p) {
        *b = !free.contains(&i);
    }
    let k = settings.fixed_k.unwrap_or(theta[2]);
    Ok(Fit {
        plant: Plant {
            m: theta[0],
            c: theta[1],
            k,
        },
        std_errors,
        at_bound,
        residual_rms: (rss / rows.len() as f64).sqrt(),
        solver_status: format!("{status:?}"),
    })
}
