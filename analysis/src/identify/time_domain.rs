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
pub(super) struct Sampled {
    phi: [[f64; 2]; 2],
    g0: [f64; 2],
    g1: [f64; 2],
}

/// The exact discretisation under the hold, from one exponential of the augmented matrix
/// `[[A T, B T, 0], [0, 0, 1], [0, 0, 0]]` (its top blocks are `e^{A T}`,
/// `int_0^T e^{A s} ds B` and `int_0^T e^{A s} (T - s) / T ds B`).
pub(super) fn sampled(p: &Plant, period: f64, hold: InputHold) -> Sampled {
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
pub(super) fn response(s: &Sampled, u: &[f64], x0: f64, v0: f64, out: &mut Vec<f64>) {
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

/// The most Gauss-Newton iterations (each simulates every record once per parameter).
pub const MAX_ITERATIONS: usize = 10_000;

impl TimeDomainSettings {
    /// Checks `tolerance` finite and > 0 and `max_iterations` in [1, [`MAX_ITERATIONS`]].
    pub fn validate(&self) -> Result<(), crate::check::ParameterError> {
        positive("tolerance", self.tolerance)?;
        positive("max_iterations", self.max_iterations as f64)?;
        crate::check::at_most(
            "max_iterations",
            self.max_iterations,
            MAX_ITERATIONS,
            "Gauss-Newton iterations; the fit converges in tens",
        )?;
        Ok(())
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

/// One record's part of a time-domain fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordFit {
    /// The record's estimated initial displacement and velocity (m, m/s).
    pub initial_state: [f64; 2],
    /// The rms of its displacement residuals, m.
    pub residual_rms: f64,
    /// The largest residual's magnitude, m.
    pub residual_max: f64,
    /// `100 (1 - |x - x_model| / |x - mean x|)` on this record, %.
    pub fit_percent: f64,
}

/// The time-domain estimate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeDomainFit {
    /// The identified plant.
    pub plant: Plant,
    /// Standard errors of m, c, k (kg, N s/m, N/m).
    pub std_errors: [f64; 3],
    /// The first record's estimated initial displacement and velocity (m, m/s).
    pub initial_state: [f64; 2],
    /// The rms of the displacement residuals over all records, m.
    pub residual_rms: f64,
    /// Each record's initial state, residuals and validation fit, in order.
    pub records: Vec<RecordFit>,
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
    time_domain_fit_of(std::slice::from_ref(record), start, settings)
}

/// The output-error fit of one plant to several records at once (each uniformly sampled, at
/// its own period), each with its own initial state: parameters `(ln m, ln c, ln k)` and
/// `(x0, v0)` per record, the residuals of all records in one least-squares problem.
pub fn time_domain_fit_of(
    records: &[Record],
    start: &Plant,
    settings: &TimeDomainSettings,
) -> Result<TimeDomainFit, IdentifyError> {
    start.validate()?;
    settings.validate()?;
    if records.is_empty() {
        return Err(IdentifyError::TooFew {
            what: "records for the time-domain fit",
            need: 1,
            got: 0,
        });
    }
    let periods: Vec<f64> = records
        .iter()
        .map(sampling_period)
        .collect::<Result<_, _>>()?;
    let n: usize = records.iter().map(|r| r.x.len()).sum();
    let p = 3 + 2 * records.len();
    if records.iter().any(|r| r.x.len() < 10) {
        return Err(IdentifyError::TooFew {
            what: "samples per record for the time-domain fit",
            need: 10,
            got: records.iter().map(|r| r.x.len()).min().unwrap_or(0),
        });
    }
    // parameters: ln m, ln c, ln k (ln c of a tiny floor when c = 0), then x0, v0 per record
    let mut theta = vec![
        start.m.ln(),
        start.c.max(1e-9 * start.m * start.wn()).ln(),
        start.k.ln(),
    ];
    for r in records {
        theta.extend([r.x[0], 0.0]);
    }
    let plant_of = |t: &[f64]| Plant {
        m: t[0].exp(),
        c: t[1].exp(),
        k: t[2].exp(),
    };
    let mut buf = Vec::new();
    let mut residuals = |t: &[f64], out: &mut Vec<f64>| -> f64 {
        let plant = plant_of(t);
        out.clear();
        for (i, (r, &period)) in records.iter().zip(&periods).enumerate() {
            let s = sampled(&plant, period, settings.hold);
            response(&s, &r.u, t[3 + 2 * i], t[4 + 2 * i], &mut buf);
            out.extend(buf.iter().zip(&r.x).map(|(y, x)| y - x));
        }
        out.iter().map(|r| r * r).sum()
    };
    // parameter scales for the finite differences and the step test
    let mut scale = vec![1.0; p];
    for (i, r) in records.iter().enumerate() {
        let x_scale = r.x.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-12);
        scale[3 + 2 * i] = x_scale;
        scale[4 + 2 * i] = x_scale * start.wn();
    }
    let mut r0 = Vec::with_capacity(n);
    let mut cost = residuals(&theta, &mut r0);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut status = TimeDomainStatus::IterationCap;
    let mut jac = vec![vec![0.0; n]; p];
    let mut trial_r = Vec::with_capacity(n);
    let (mut rp, mut rm) = (Vec::with_capacity(n), Vec::with_capacity(n));
    while iterations < settings.max_iterations {
        iterations += 1;
        // Jacobian by central differences (the initial-state columns are exact: linear)
        for j in 0..p {
            let h = 1e-6 * scale[j];
            let (mut tp, mut tm) = (theta.clone(), theta.clone());
            tp[j] += h;
            tm[j] -= h;
            residuals(&tp, &mut rp);
            residuals(&tm, &mut rm);
            for (o, (a, b)) in jac[j].iter_mut().zip(rp.iter().zip(&rm)) {
                *o = (a - b) / (2.0 * h);
            }
        }
        // normal equations of the scaled problem (columns scaled to unit norm)
        let norms: Vec<f64> = jac
            .iter()
            .map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300))
            .collect();
        let jtj = gram(&jac, Some(&norms));
        let jtr: Vec<f64> = (0..p)
            .map(|a| jac[a].iter().zip(&r0).map(|(x, y)| x * y).sum::<f64>() / norms[a])
            .collect();
        let mut improved = false;
        for _ in 0..20 {
            let mut m = jtj.clone();
            for a in 0..p {
                m[(a, a)] *= 1.0 + lambda;
            }
            let Some(d) = solve(&m, &jtr) else {
                lambda *= 10.0;
                continue;
            };
            let trial: Vec<f64> = (0..p).map(|a| theta[a] - d[a] / norms[a]).collect();
            let c = residuals(&trial, &mut trial_r);
            if c.is_finite() && c <= cost {
                let small =
                    (0..p).all(|a| (d[a] / norms[a]).abs() <= settings.tolerance * scale[a]);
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
    let sigma2 = cost / (n as f64 - p as f64).max(1.0);
    let jtj = gram(&jac, None);
    let values = [plant.m, plant.c, plant.k];
    let mut std_errors = [f64::NAN; 3];
    for (a, se) in std_errors.iter_mut().enumerate() {
        let mut e = vec![0.0; p];
        e[a] = 1.0;
        *se = solve(&jtj, &e).map_or(f64::NAN, |col| {
            (sigma2 * col[a]).max(0.0).sqrt() * values[a]
        });
    }
    if std_errors.iter().any(|s| !s.is_finite()) {
        return Err(IdentifyError::Fit(
            "the time-domain problem is singular: the record does not excite the plant".into(),
        ));
    }
    // each record's residuals (r0 holds them at the solution, record after record)
    let mut offset = 0;
    let per_record = records
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let res = &r0[offset..offset + r.x.len()];
            offset += r.x.len();
            let mean = r.x.iter().sum::<f64>() / r.x.len() as f64;
            let var: f64 = r.x.iter().map(|x| (x - mean).powi(2)).sum();
            let err: f64 = res.iter().map(|e| e * e).sum();
            RecordFit {
                initial_state: [theta[3 + 2 * i], theta[4 + 2 * i]],
                residual_rms: (err / res.len() as f64).sqrt(),
                residual_max: res.iter().fold(0.0f64, |a, e| a.max(e.abs())),
                fit_percent: 100.0 * (1.0 - (err / var.max(f64::MIN_POSITIVE)).sqrt()),
            }
        })
        .collect();
    Ok(TimeDomainFit {
        plant,
        std_errors,
        initial_state: [theta[3], theta[4]],
        residual_rms: (cost / n as f64).sqrt(),
        records: per_record,
        hold: settings.hold,
        iterations,
        status,
    })
}

/// `J^T J` of the columns `jac`, each scaled by `1 / norms` when given.
fn gram(jac: &[Vec<f64>], norms: Option<&[f64]>) -> faer::Mat<f64> {
    let p = jac.len();
    faer::Mat::<f64>::from_fn(p, p, |a, b| {
        let dot = jac[a].iter().zip(&jac[b]).map(|(x, y)| x * y).sum::<f64>();
        norms.map_or(dot, |s| dot / (s[a] * s[b]))
    })
}

/// Solves `a x = b` (faer's LU); `None` if the solution is not finite (singular).
fn solve(a: &faer::Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    use faer::linalg::solvers::Solve;
    let rhs = faer::Mat::<f64>::from_fn(b.len(), 1, |i, _| b[i]);
    let x = a.partial_piv_lu().solve(&rhs);
    let out: Vec<f64> = (0..b.len()).map(|i| x[(i, 0)]).collect();
    out.iter().all(|v| v.is_finite()).then_some(out)
}
