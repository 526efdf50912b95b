//! The time-domain estimator (`docs/theory.md` section 11.2): an output-error fit of the
//! exact sampled plant under the rig's input hold. A DAC holds the force over each sample
//! (zero-order hold), so the sampled plant is exactly `y_{k+1} = Phi y_k + Gamma0 u_k
//! (+ Gamma1 u_{k+1})` with `Phi = e^{A T}`: simulating that recursion is exact for any record
//! length, from any initial state (estimated with m, c, k), ended at rest or mid-sweep.
//! Gauss-Newton with Levenberg-Marquardt damping on `(ln m, ln c, ln k, x0, v0)`, started from
//! a given plant (the frequency-domain fit); the standard errors are those of the linearised
//! least-squares problem at the solution, `sigma^2 (J^T J)^{-1}`.

use super::{IdentifyError, Record};
use crate::check::positive;
use crate::linalg::expm;
use crate::plant::Plant;
use ndarray::Array2;
use serde::{Deserialize, Serialize};

/// How the force samples act on the plant between sampling instants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InputHold {
    /// Held constant over each sample (a DAC's zero-order hold): the default.
    #[default]
    Zoh,
    /// Linear between samples (first-order hold).
    Foh,
    /// A continuous force that was only sampled: the time-domain model interpolates it
    /// linearly (as `Foh`), the best a record of samples allows.
    Continuous,
}

impl std::str::FromStr for InputHold {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "zoh" => Ok(Self::Zoh),
            "foh" => Ok(Self::Foh),
            "continuous" => Ok(Self::Continuous),
            other => Err(format!(
                "input hold '{other}': expected zoh, foh or continuous"
            )),
        }
    }
}

/// The sampled plant: `y_{k+1} = phi y_k + g0 u_k + g1 u_{k+1}`, `y = (x, v)`.
#[derive(Debug, Clone, Copy)]
struct Sampled {
    phi: [[f64; 2]; 2],
    g0: [f64; 2],
    g1: [f64; 2],
}

/// The exact discretisation under the hold, from one exponential of the augmented matrix
/// `[[A T, B T, 0], [0, 0, 1], [0, 0, 0]]` (its top blocks are `e^{A T}`,
/// `int_0^T e^{A s} ds B` and `int_0^T e^{A s} (T - s) / T ds B`).
fn sampled(p: &Plant, period: f64, hold: InputHold) -> Sampled {
    let (m, c, k) = (p.m, p.c, p.k);
    let mut aug = Array2::<f64>::zeros((4, 4));
    aug[[0, 1]] = period;
    aug[[1, 0]] = -k / m * period;
    aug[[1, 1]] = -c / m * period;
    aug[[1, 2]] = period / m;
    aug[[2, 3]] = 1.0;
    let e = expm(&aug);
    let phi = [[e[[0, 0]], e[[0, 1]]], [e[[1, 0]], e[[1, 1]]]];
    let zoh = [e[[0, 2]], e[[1, 2]]];
    match hold {
        InputHold::Zoh => Sampled {
            phi,
            g0: zoh,
            g1: [0.0, 0.0],
        },
        InputHold::Foh | InputHold::Continuous => {
            // u(t_k + s) = u_k + (u_{k+1} - u_k) s / T: the ramp's response is the block (0, 3)
            let ramp = [e[[0, 3]], e[[1, 3]]];
            Sampled {
                phi,
                g0: [zoh[0] - ramp[0], zoh[1] - ramp[1]],
                g1: ramp,
            }
        }
    }
}

/// The simulated displacement at the samples, from `y_0 = (x0, v0)`.
fn response(s: &Sampled, u: &[f64], x0: f64, v0: f64, out: &mut Vec<f64>) {
    out.clear();
    let (mut x, mut v) = (x0, v0);
    out.push(x);
    for w in u.windows(2) {
        let xn = s.phi[0][0] * x + s.phi[0][1] * v + s.g0[0] * w[0] + s.g1[0] * w[1];
        let vn = s.phi[1][0] * x + s.phi[1][1] * v + s.g0[1] * w[0] + s.g1[1] * w[1];
        (x, v) = (xn, vn);
        out.push(x);
    }
}

/// Settings of [`time_domain_fit`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeDomainSettings {
    /// The input hold (default: zero-order hold).
    pub hold: InputHold,
    /// Stop when every parameter's relative step is below this (default 1e-12).
    pub tolerance: f64,
    /// Gauss-Newton iterations allowed (default 100).
    pub max_iterations: usize,
}

impl Default for TimeDomainSettings {
    fn default() -> Self {
        Self {
            hold: InputHold::Zoh,
            tolerance: 1e-12,
            max_iterations: 100,
        }
    }
}

/// How the time-domain fit ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeDomainStatus {
    /// The steps fell below the tolerance.
    Converged,
    /// The iteration cap was reached; the estimate is the best found.
    IterationCap,
}

/// The time-domain estimate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeDomainFit {
    /// The identified plant.
    pub plant: Plant,
    /// Standard errors of m, c, k (kg, N s/m, N/m).
    pub std_errors: [f64; 3],
    /// The estimated initial displacement and velocity (m, m/s).
    pub initial_state: [f64; 2],
    /// The rms of the displacement residuals, m.
    pub residual_rms: f64,
    /// The hold assumed.
    pub hold: InputHold,
    /// Gauss-Newton iterations used.
    pub iterations: usize,
    /// How the iteration ended.
    pub status: TimeDomainStatus,
}

/// The sampling period of a uniformly sampled record (to `1e-9` relative), or an error.
pub fn sampling_period(r: &Record) -> Result<f64, IdentifyError> {
    let n = r.t.len();
    let period = (r.t[n - 1] - r.t[0]) / (n - 1) as f64;
    for (i, w) in r.t.windows(2).enumerate() {
        if ((w[1] - w[0]) - period).abs() > 1e-6 * period {
            return Err(IdentifyError::Fit(format!(
                "the time-domain fit needs uniform sampling: sample {} is {} s after the previous one, the mean step is {} s",
                i + 1,
                w[1] - w[0],
                period
            )));
        }
    }
    Ok(period)
}

/// The output-error fit of `m x'' + c x' + k x = u` to `record` under the hold, from `start`.
pub fn time_domain_fit(
    record: &Record,
    start: &Plant,
    settings: &TimeDomainSettings,
) -> Result<TimeDomainFit, IdentifyError> {
    start.validate()?;
    positive("tolerance", settings.tolerance)?;
    let period = sampling_period(record)?;
    let n = record.x.len();
    if n < 10 {
        return Err(IdentifyError::TooFew {
            what: "samples for the time-domain fit",
            need: 10,
            got: n,
        });
    }
    // parameters: ln m, ln c, ln k, x0, v0 (ln c of a tiny floor when c = 0)
    let mut theta = [
        start.m.ln(),
        start.c.max(1e-9 * start.m * start.wn()).ln(),
        start.k.ln(),
        record.x[0],
        0.0,
    ];
    let plant_of = |t: &[f64; 5]| Plant {
        m: t[0].exp(),
        c: t[1].exp(),
        k: t[2].exp(),
    };
    let mut buf = Vec::with_capacity(n);
    let mut residuals = |t: &[f64; 5], out: &mut Vec<f64>| -> f64 {
        let s = sampled(&plant_of(t), period, settings.hold);
        response(&s, &record.u, t[3], t[4], &mut buf);
        out.clear();
        out.extend(buf.iter().zip(&record.x).map(|(y, x)| y - x));
        out.iter().map(|r| r * r).sum()
    };
    // parameter scales for the finite differences and the step test
    let x_scale = record
        .x
        .iter()
        .fold(0.0f64, |a, x| a.max(x.abs()))
        .max(1e-12);
    let scale = [1.0, 1.0, 1.0, x_scale, x_scale * start.wn()];
    let mut r0 = Vec::with_capacity(n);
    let mut cost = residuals(&theta, &mut r0);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut status = TimeDomainStatus::IterationCap;
    let mut jac = vec![vec![0.0; n]; 5];
    let mut trial_r = Vec::with_capacity(n);
    while iterations < settings.max_iterations {
        iterations += 1;
        // Jacobian by central differences (the initial-state columns are exact: linear)
        for j in 0..5 {
            let h = 1e-6 * scale[j];
            let (mut tp, mut tm) = (theta, theta);
            tp[j] += h;
            tm[j] -= h;
            let mut rp = Vec::with_capacity(n);
            let mut rm = Vec::with_capacity(n);
            residuals(&tp, &mut rp);
            residuals(&tm, &mut rm);
            for (o, (a, b)) in jac[j].iter_mut().zip(rp.iter().zip(&rm)) {
                *o = (a - b) / (2.0 * h);
            }
        }
        // normal equations of the scaled problem (5 x 5, columns scaled to unit norm)
        let norms: Vec<f64> = jac
            .iter()
            .map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300))
            .collect();
        let mut jtj = [[0.0; 5]; 5];
        let mut jtr = [0.0; 5];
        for a in 0..5 {
            for b in 0..5 {
                jtj[a][b] = jac[a].iter().zip(&jac[b]).map(|(x, y)| x * y).sum::<f64>()
                    / (norms[a] * norms[b]);
            }
            jtr[a] = jac[a].iter().zip(&r0).map(|(x, y)| x * y).sum::<f64>() / norms[a];
        }
        let mut improved = false;
        for _ in 0..20 {
            let mut m = jtj;
            for (a, row) in m.iter_mut().enumerate() {
                row[a] *= 1.0 + lambda;
            }
            let Some(d) = solve5(m, jtr) else {
                lambda *= 10.0;
                continue;
            };
            let mut trial = theta;
            for a in 0..5 {
                trial[a] -= d[a] / norms[a];
            }
            let c = residuals(&trial, &mut trial_r);
            if c.is_finite() && c <= cost {
                let small =
                    (0..5).all(|a| (d[a] / norms[a]).abs() <= settings.tolerance * scale[a]);
                theta = trial;
                cost = c;
                std::mem::swap(&mut r0, &mut trial_r);
                lambda = (lambda / 10.0).max(1e-12);
                improved = true;
                if small {
                    status = TimeDomainStatus::Converged;
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved || status == TimeDomainStatus::Converged {
            // no step lowers the cost any more: at the minimum to rounding
            status = TimeDomainStatus::Converged;
            break;
        }
    }
    let plant = plant_of(&theta);
    plant.validate()?;
    // standard errors: sigma^2 (J^T J)^{-1} in (ln m, ln c, ln k), times the parameter
    let sigma2 = cost / (n as f64 - 5.0);
    let mut jtj = [[0.0; 5]; 5];
    for a in 0..5 {
        for b in 0..5 {
            jtj[a][b] = jac[a].iter().zip(&jac[b]).map(|(x, y)| x * y).sum::<f64>();
        }
    }
    let values = [plant.m, plant.c, plant.k];
    let mut std_errors = [f64::NAN; 3];
    for (a, se) in std_errors.iter_mut().enumerate() {
        let mut e = [0.0; 5];
        e[a] = 1.0;
        *se = solve5(jtj, e).map_or(f64::NAN, |col| {
            (sigma2 * col[a]).max(0.0).sqrt() * values[a]
        });
    }
    if std_errors.iter().any(|s| !s.is_finite()) {
        return Err(IdentifyError::Fit(
            "the time-domain problem is singular: the record does not excite the plant".into(),
        ));
    }
    Ok(TimeDomainFit {
        plant,
        std_errors,
        initial_state: [theta[3], theta[4]],
        residual_rms: (cost / n as f64).sqrt(),
        hold: settings.hold,
        iterations,
        status,
    })
}

/// Solves a 5 x 5 system (faer's LU); `None` if the solution is not finite (singular).
fn solve5(a: [[f64; 5]; 5], b: [f64; 5]) -> Option<[f64; 5]> {
    use faer::linalg::solvers::Solve;
    let m = faer::Mat::<f64>::from_fn(5, 5, |i, j| a[i][j]);
    let rhs = faer::Mat::<f64>::from_fn(5, 1, |i, _| b[i]);
    let x = m.partial_piv_lu().solve(&rhs);
    let out = [x[(0, 0)], x[(1, 0)], x[(2, 0)], x[(3, 0)], x[(4, 0)]];
    out.iter().all(|v| v.is_finite()).then_some(out)
}
