//! Identification of the plant `m x'' + c x' + k x = u` from experiments (`docs/theory.md` section 11):
//! static stiffness from step tests, the frequency response from a sine sweep, peak picking
//! (the paper's method) and a constrained weighted least-squares fit of `1/H(i w)` (clarabel),
//! and the validation of a model against a measurement.

use crate::check::{ParameterError, positive};
use crate::plant::Plant;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Why an identification step cannot proceed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// A scalar setting broke its bound.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The synthetic experiment could not be simulated.
    #[error(transparent)]
    Simulate(#[from] crate::simulate::SimulateError),
    /// Columns of different lengths.
    #[error("columns t, u, x have different lengths ({t}, {u}, {x})")]
    Lengths {
        /// Samples of t.
        t: usize,
        /// Samples of u.
        u: usize,
        /// Samples of x.
        x: usize,
    },
    /// Too few samples or records for the estimate.
    #[error("{what}: need at least {need}, got {got}")]
    TooFew {
        /// What is counted.
        what: &'static str,
        /// The minimum.
        need: usize,
        /// What was given.
        got: usize,
    },
    /// A value that is NaN or infinite.
    #[error("sample {index}: {column} = {value} is not a finite number")]
    NotFinite {
        /// 0-based sample index.
        index: usize,
        /// The column.
        column: &'static str,
        /// The value.
        value: f64,
    },
    /// Time that does not increase.
    #[error("sample {index}: time {t} s does not increase (previous {previous} s)")]
    NotMonotone {
        /// 0-based sample index.
        index: usize,
        /// Its time.
        t: f64,
        /// The previous time.
        previous: f64,
    },
    /// The frequency response has no interior peak, or a half-power point is outside the band.
    #[error("peak picking: {0}")]
    Peak(String),
    /// The least-squares problem is singular or the solver failed.
    #[error("least-squares fit: {0}")]
    Fit(String),
}

/// Samples `(t, u, x)` of one experiment: time in s, force in N, displacement in m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Time, strictly increasing, s.
    pub t: Vec<f64>,
    /// Input force, N.
    pub u: Vec<f64>,
    /// Displacement, m.
    pub x: Vec<f64>,
}

impl Record {
    /// A record, checked: equal lengths, at least 3 samples, finite values, increasing time.
    pub fn new(t: Vec<f64>, u: Vec<f64>, x: Vec<f64>) -> Result<Self, IdentifyError> {
        if t.len() != u.len() || t.len() != x.len() {
            return Err(IdentifyError::Lengths {
                t: t.len(),
                u: u.len(),
                x: x.len(),
            });
        }
        if t.len() < 3 {
            return Err(IdentifyError::TooFew {
                what: "samples",
                need: 3,
                got: t.len(),
            });
        }
        for (index, ((&ti, &ui), &xi)) in t.iter().zip(&u).zip(&x).enumerate() {
            for (column, value) in [("t", ti), ("u", ui), ("x", xi)] {
                if !value.is_finite() {
                    return Err(IdentifyError::NotFinite {
                        index,
                        column,
                        value,
                    });
                }
            }
            if index > 0 && ti <= t[index - 1] {
                return Err(IdentifyError::NotMonotone {
                    index,
                    t: ti,
                    previous: t[index - 1],
                });
            }
        }
        Ok(Self { t, u, x })
    }

    fn tail(&self, fraction: f64) -> std::ops::Range<usize> {
        let n = self.t.len();
        let t0 = self.t[n - 1] - fraction * (self.t[n - 1] - self.t[0]);
        let start = self.t.partition_point(|&t| t < t0).min(n - 1);
        start..n
    }
}

/// One step test's steady state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepLevel {
    /// Mean force over the settled window, N.
    pub force: f64,
    /// Mean displacement over the settled window, m.
    pub displacement: f64,
    /// Standard deviation of the displacement over the window, m.
    pub spread: f64,
}

/// Static stiffness from step tests.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stiffness {
    /// `k` minimising `sum (F_i - k x_i)^2` over the steady states (a line through the origin:
    /// records start at rest at `x = 0`), N/m.
    pub k: f64,
    /// Its standard error, N/m (`None` with a single step).
    pub std_error: Option<f64>,
    /// The steady states used.
    pub levels: Vec<StepLevel>,
}

/// `k` by least squares over the steady states of step tests: the means of `u` and `x` over the
/// last `settle_fraction` of each record's duration.
pub fn static_stiffness(
    records: &[Record],
    settle_fraction: f64,
) -> Result<Stiffness, IdentifyError> {
    positive("settle_fraction", settle_fraction)?;
    if records.is_empty() {
        return Err(IdentifyError::TooFew {
            what: "step records",
            need: 1,
            got: 0,
        });
    }
    let levels: Vec<StepLevel> = records
        .iter()
        .map(|r| {
            let w = r.tail(settle_fraction.min(1.0));
            let n = w.len() as f64;
            let force = r.u[w.clone()].iter().sum::<f64>() / n;
            let displacement = r.x[w.clone()].iter().sum::<f64>() / n;
            let spread = (r.x[w]
                .iter()
                .map(|x| (x - displacement).powi(2))
                .sum::<f64>()
                / n)
                .sqrt();
            StepLevel {
                force,
                displacement,
                spread,
            }
        })
        .collect();
    let sxx: f64 = levels.iter().map(|l| l.displacement.powi(2)).sum();
    if sxx == 0.0 {
        return Err(IdentifyError::Fit(
            "every step record has zero steady displacement".into(),
        ));
    }
    let k = levels.iter().map(|l| l.force * l.displacement).sum::<f64>() / sxx;
    let std_error = (levels.len() > 1).then(|| {
        let rss: f64 = levels
            .iter()
            .map(|l| (l.force - k * l.displacement).powi(2))
            .sum();
        (rss / (levels.len() - 1) as f64 / sxx).sqrt()
    });
    Ok(Stiffness {
        k,
        std_error,
        levels,
    })
}

/// Settings of [`frequency_response`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrfSettings {
    /// The band evaluated, Hz (the paper's sweep: 0.1 to 6 Hz).
    pub band_hz: [f64; 2],
    /// Frequencies, equally spaced over the band.
    pub points: usize,
}

impl Default for FrfSettings {
    fn default() -> Self {
        Self {
            band_hz: [0.1, 6.0],
            points: 600,
        }
    }
}

/// One frequency of a measured frequency response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrfPoint {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// `H(i omega) = X / U`, m/N.
    pub h: Complex64,
}

/// The Fourier transform `sum_n w_n y_n e^{-i omega t_n}` (trapezoid weights `w_n`).
fn transform(t: &[f64], y: &[f64], omega: f64) -> Complex64 {
    let n = t.len();
    let weight = |i: usize| match i {
        0 => 0.5 * (t[1] - t[0]),
        _ if i == n - 1 => 0.5 * (t[n - 1] - t[n - 2]),
        _ => 0.5 * (t[i + 1] - t[i - 1]),
    };
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let uniform = t
        .windows(2)
        .all(|p| ((p[1] - p[0]) - dt).abs() <= 1e-9 * dt);
    let mut sum = Complex64::new(0.0, 0.0);
    if uniform {
        // e^{-i omega t_n} by rotation, renormalised every 1024 steps against drift
        let step = Complex64::from_polar(1.0, -omega * dt);
        let mut z = Complex64::from_polar(1.0, -omega * t[0]);
        for (i, &yi) in y.iter().enumerate() {
            if i % 1024 == 0 {
                z = Complex64::from_polar(1.0, -omega * t[i]);
            }
            sum += weight(i) * yi * z;
            z *= step;
        }
    } else {
        for (i, (&ti, &yi)) in t.iter().zip(y).enumerate() {
            sum += weight(i) * yi * Complex64::from_polar(1.0, -omega * ti);
        }
    }
    sum
}

/// The frequency response of a sine-sweep record, `H(i w) = X(w) / U(w)` with the Fourier
/// transforms of the whole record. Exact (to the quadrature of the transforms, spectrally
/// accurate for smooth signals) when the record starts and ends at rest, as a tapered sweep
/// followed by a few decay times of rest gives; a record cut while the plant still moves biases
/// the estimate, most at the band's ends.
pub fn frequency_response(
    r: &Record,
    settings: &FrfSettings,
) -> Result<Vec<FrfPoint>, IdentifyError> {
    let [lo, hi] = settings.band_hz;
    positive("band_hz[0]", lo)?;
    positive("band_hz[1] - band_hz[0]", hi - lo)?;
    if settings.points < 3 {
        return Err(IdentifyError::TooFew {
            what: "frequencies",
            need: 3,
            got: settings.points,
        });
    }
    use rayon::prelude::*;
    Ok((0..settings.points)
        .into_par_iter()
        .map(|i| {
            let f = lo + (hi - lo) * i as f64 / (settings.points - 1) as f64;
            let omega = 2.0 * std::f64::consts::PI * f;
            FrfPoint {
                omega,
                h: transform(&r.t, &r.x, omega) / transform(&r.t, &r.u, omega),
            }
        })
        .collect())
}

/// The paper's peak picking.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PeakPick {
    /// Frequency of the largest `|H|` (parabola through three points), rad/s.
    pub omega_peak: f64,
    /// `|H|` there, m/N.
    pub peak: f64,
    /// The half-power frequencies (`|H| = peak / sqrt 2`, linear interpolation), rad/s.
    pub half_power: [f64; 2],
    /// `zeta = (w2 - w1) / (2 w_peak)`.
    pub zeta: f64,
    /// `wn = w_peak / sqrt(1 - 2 zeta^2)` (the displacement response peaks below `wn`), rad/s.
    pub wn: f64,
    /// The plant with the given `k`: `m = k / wn^2`, `c = 2 zeta m wn`.
    pub plant: Plant,
}

/// Peak picking on a measured frequency response, with `k` from the step tests.
pub fn peak_pick(frf: &[FrfPoint], k: f64) -> Result<PeakPick, IdentifyError> {
    positive("k", k)?;
    if frf.len() < 3 {
        return Err(IdentifyError::TooFew {
            what: "frequencies",
            need: 3,
            got: frf.len(),
        });
    }
    let mag: Vec<f64> = frf.iter().map(|p| p.h.norm()).collect();
    let w: Vec<f64> = frf.iter().map(|p| p.omega).collect();
    let i = mag
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i)
        .expect("non-empty");
    if i == 0 || i == mag.len() - 1 {
        return Err(IdentifyError::Peak(format!(
            "the largest |H| is at the band's edge ({:.4} rad/s): widen the band",
            w[i]
        )));
    }
    // vertex of the parabola through the three points around the largest sample
    let (x0, x1, x2) = (w[i - 1], w[i], w[i + 1]);
    let (y0, y1, y2) = (mag[i - 1], mag[i], mag[i + 1]);
    let d0 = (y1 - y0) / (x1 - x0);
    let d1 = (y2 - y1) / (x2 - x1);
    let a = (d1 - d0) / (x2 - x0);
    // Newton form y = y0 + d0 (x - x0) + a (x - x0)(x - x1): vertex where y' = 0
    let omega_peak = if a < 0.0 {
        (0.5 * (x0 + x1) - d0 / (2.0 * a)).clamp(x0, x2)
    } else {
        x1
    };
    let peak = y0 + d0 * (omega_peak - x0) + a * (omega_peak - x0) * (omega_peak - x1);
    let level = peak / std::f64::consts::SQRT_2;
    let cross = |range: &mut dyn Iterator<Item = usize>| -> Option<f64> {
        for j in range {
            let (ja, jb) = (j, j + 1);
            let (ma, mb) = (mag[ja], mag[jb]);
            if (ma - level) * (mb - level) <= 0.0 && (mb - ma).abs() > 0.0 {
                return Some(w[ja] + (level - ma) * (w[jb] - w[ja]) / (mb - ma));
            }
        }
        None
    };
    let left = cross(&mut (0..i).rev()).ok_or_else(|| {
        IdentifyError::Peak("the lower half-power point is below the band".into())
    })?;
    let right = cross(&mut (i..mag.len() - 1)).ok_or_else(|| {
        IdentifyError::Peak("the upper half-power point is above the band".into())
    })?;
    let zeta = (right - left) / (2.0 * omega_peak);
    let wn = omega_peak / (1.0 - 2.0 * zeta * zeta).max(f64::MIN_POSITIVE).sqrt();
    let m = k / (wn * wn);
    Ok(PeakPick {
        omega_peak,
        peak,
        half_power: [left, right],
        zeta,
        wn,
        plant: Plant {
            m,
            c: 2.0 * zeta * m * wn,
            k,
        },
    })
}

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

/// How well a model reproduces a measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    /// `100 (1 - |x - x_model| / |x - mean x|)`, %.
    pub fit_percent: f64,
    /// The model's response at the record's samples, m.
    pub simulated: Vec<f64>,
}

/// Simulates `plant` from rest under the record's input (linear between samples: exact
/// first-order-hold discretisation per step) and compares with the measured displacement.
pub fn validate(plant: &Plant, r: &Record) -> Result<Validation, IdentifyError> {
    use ndarray::{Array2, array};
    plant.validate()?;
    let Plant { m, c, k } = *plant;
    let mut cache: Option<(f64, Array2<f64>)> = None;
    let mut z = [0.0f64; 2];
    let mut sim = Vec::with_capacity(r.t.len());
    sim.push(0.0);
    for i in 0..r.t.len() - 1 {
        let dt = r.t[i + 1] - r.t[i];
        let e = match &cache {
            Some((h, e)) if (*h - dt).abs() <= 1e-12 * dt => e.clone(),
            _ => {
                // exp of [[A, B, 0], [0, 0, 1/T], [0, 0, 0]] T: Phi, Gamma0 and Gamma1 blocks
                let big = array![
                    [0.0, dt, 0.0, 0.0],
                    [-k / m * dt, -c / m * dt, dt / m, 0.0],
                    [0.0, 0.0, 0.0, 1.0],
                    [0.0, 0.0, 0.0, 0.0]
                ];
                let e = crate::linalg::expm(&big);
                cache = Some((dt, e.clone()));
                e
            }
        };
        let (u0, du) = (r.u[i], r.u[i + 1] - r.u[i]);
        let next = [
            e[[0, 0]] * z[0] + e[[0, 1]] * z[1] + e[[0, 2]] * u0 + e[[0, 3]] * du,
            e[[1, 0]] * z[0] + e[[1, 1]] * z[1] + e[[1, 2]] * u0 + e[[1, 3]] * du,
        ];
        z = next;
        sim.push(z[0]);
    }
    let mean = r.x.iter().sum::<f64>() / r.x.len() as f64;
    let err: f64 = r.x.iter().zip(&sim).map(|(a, b)| (a - b).powi(2)).sum();
    let var: f64 = r.x.iter().map(|a| (a - mean).powi(2)).sum();
    Ok(Validation {
        fit_percent: 100.0 * (1.0 - (err / var).sqrt()),
        simulated: sim,
    })
}

/// A synthetic experiment: the plant driven by `input` from rest, sampled every `period` s up
/// to `t_end` (RK4 with 10 steps per sample: 1e-12 relative for the paper's plant at 1 kHz).
pub fn synthetic(
    plant: &Plant,
    input: crate::simulate::Signal,
    period: f64,
    t_end: f64,
) -> Result<Record, IdentifyError> {
    use crate::simulate::{Phase, SimSettings, simulate};
    plant.validate()?;
    let Plant { m, c, k } = *plant;
    let phases = [Phase {
        until: t_end,
        a0: ndarray::array![[0.0, 1.0], [-k / m, -c / m]],
        delayed: Vec::new(),
        b: ndarray::array![0.0, 1.0 / m],
        input,
    }];
    let settings = SimSettings {
        dt: period / 10.0,
        stride: 10,
        ..SimSettings::default()
    };
    let traj = simulate(&phases, &settings)?;
    let u = traj.t.iter().map(|&t| input.at(t)).collect();
    let x = traj.component(0);
    Record::new(traj.t, u, x)
}

/// Measurement errors of a synthetic experiment: Gaussian noise of standard deviation `sd` (m)
/// on the displacement, then encoder quantisation to multiples of `quantum` (m; 0: none); the
/// ChaCha8 stream of `seed`.
pub fn measured(r: &Record, sd: f64, quantum: f64, seed: u64) -> Record {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let x =
        r.x.iter()
            .map(|&x| {
                let z: f64 = StandardNormal.sample(&mut rng);
                let y = x + sd * z;
                if quantum > 0.0 {
                    quantum * (y / quantum).round()
                } else {
                    y
                }
            })
            .collect();
    Record {
        t: r.t.clone(),
        u: r.u.clone(),
        x,
    }
}
