//! The acceleration and distributed laws as a sampled controller implements them
//! (`docs/theory.md` section 14.4): a zero-order hold on the force, delays rounded to whole
//! samples, an accelerometer read just before each update, the velocity estimated as for the
//! paper's law; the linear loop's transition matrix and the eigenvalue of the designed pair.

use super::{Law, LawError, LawSpec};
use crate::Complex64;
use crate::check::{Range, at_most, within};
use crate::linalg::discretize;
use crate::model::Tds;
use crate::plant::Plant;
use crate::sampled::VelocityEstimate;
use crate::simulate::SimulateError;
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

/// How the law is implemented.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LawSampling {
    /// Sampling period `T`, s (1e-7 to 1).
    pub period: f64,
    /// The velocity estimate of the distributed law (the acceleration law reads an
    /// accelerometer).
    pub velocity: VelocityEstimate,
    /// Extra samples of computation latency.
    pub latency: usize,
}

/// The implemented loop's designed pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LawSampledPair {
    /// The eigenvalue nearest `e^{i wd T}`.
    pub z: Complex64,
    /// `ln|z| / T`: the growth the implementation gives the designed oscillation, 1/s.
    pub growth_rate: f64,
    /// `arg z / T`, rad/s.
    pub omega: f64,
    /// The largest `ln|z| / T` of all eigenvalues, 1/s.
    pub max_growth_rate: f64,
    /// The delay in samples, `N = round(tau / T)`.
    pub delay_samples: usize,
    /// The window in samples, `M = round(T_w / T)` (distributed law).
    pub window_samples: Option<usize>,
    /// The loop's dimension.
    pub dimension: usize,
}

/// The force applied over the coming period as a row over the state: `u_k` itself, or the
/// register holding `u_{k-L}` (at index `iu(L)`).
fn applied_row(u: &Array1<f64>, lat: usize, iu: impl Fn(usize) -> usize) -> Array1<f64> {
    if lat == 0 {
        u.clone()
    } else {
        let mut e = Array1::zeros(u.len());
        e[iu(lat)] = 1.0;
        e
    }
}

/// Samples of `x` periods, rounded (at least `min`).
fn samples(x: f64, period: f64, min: usize) -> usize {
    ((x / period).round() as usize).max(min)
}

/// The transition matrix of the implemented loop and its delay and window in samples.
///
/// Acceleration law, state `[x_k, v_k, a_{k-1}..a_{k-N}, u_{k-1}..u_{k-L-1}]`: the
/// accelerometer reads `a_k = (u_{k-1-L} - c v_k - k x_k) / m` (the force held over the last
/// period), the law `u_k = g a_{k-N}`, `N >= 1`. Distributed law, state `[x_k, v_k, x_{k-1},
/// vf_{k-1}..vf_{k-N-M}, u_{k-1}..u_{k-L}]`: `u_k = (g / T_w)(vf_{k-N} - vf_{k-N-M})`. The plant
/// advances by its exact ZOH discretisation under `u_{k-L}`.
pub fn law_transition_matrix(
    plant: &Plant,
    law: &Law,
    sampling: &LawSampling,
) -> Result<(Array2<f64>, usize, Option<usize>), LawError> {
    law.validate()?;
    within("T", sampling.period, Range { lo: 1e-7, hi: 1.0 })?;
    let t = sampling.period;
    let lat = sampling.latency;
    let Tds { a0, b, .. } = Tds::plant(plant);
    let (phi, gamma) = discretize(&a0, &b, t);
    let Plant { m, c, k } = *plant;
    let limit = |dim: usize| {
        at_most(
            "sampled loop dimension",
            dim,
            crate::sampled::MAX_LOOP_DIMENSION,
            "its eigenvalues are computed densely: a coarser period or a shorter delay",
        )
    };
    // the plant rows under the applied input (a row over the state)
    let advance = |mat: &mut Array2<f64>, applied: &Array1<f64>| {
        for r in 0..2 {
            for cc in 0..2 {
                mat[[r, cc]] += phi[[r, cc]];
            }
            for (cc, &v) in applied.iter().enumerate() {
                mat[[r, cc]] += gamma[r] * v;
            }
        }
    };
    match law.spec {
        LawSpec::Acceleration => {
            let n = samples(law.tau, t, 1);
            let dim = limit(2 + n + lat + 1)?;
            let ia = |j: usize| 2 + (j - 1);
            let iu = |j: usize| 2 + n + (j - 1);
            let mut a = Array1::<f64>::zeros(dim);
            a[0] = -k / m;
            a[1] = -c / m;
            a[iu(lat + 1)] = 1.0 / m;
            let mut u = Array1::<f64>::zeros(dim);
            u[ia(n)] = law.g;
            let applied = applied_row(&u, lat, iu);
            let mut mat = Array2::<f64>::zeros((dim, dim));
            advance(&mut mat, &applied);
            mat.row_mut(ia(1)).assign(&a);
            for j in 2..=n {
                mat[[ia(j), ia(j - 1)]] = 1.0;
            }
            mat.row_mut(iu(1)).assign(&u);
            for j in 2..=lat + 1 {
                mat[[iu(j), iu(j - 1)]] = 1.0;
            }
            Ok((mat, n, None))
        }
        LawSpec::Distributed { window } => {
            let n = samples(law.tau, t, 1);
            let w = samples(window, t, 1);
            let dim = limit(3 + n + w + lat)?;
            let ivf = |j: usize| 3 + (j - 1);
            let iu = |j: usize| 3 + n + w + (j - 1);
            let mut vf = Array1::<f64>::zeros(dim);
            match sampling.velocity {
                VelocityEstimate::Exact => vf[1] = 1.0,
                VelocityEstimate::Difference => {
                    vf[0] = 1.0 / t;
                    vf[2] = -1.0 / t;
                }
                VelocityEstimate::Filtered { cutoff_hz } => {
                    within("cutoff_hz", cutoff_hz, Range { lo: 1e-3, hi: 1e9 })?;
                    let alpha = sampling.velocity.alpha(t);
                    vf[0] = (1.0 - alpha) / t;
                    vf[2] = -(1.0 - alpha) / t;
                    vf[ivf(1)] += alpha;
                }
            }
            let scale = law.g / window;
            let mut u = Array1::<f64>::zeros(dim);
            u[ivf(n)] += scale;
            u[ivf(n + w)] -= scale;
            let applied = applied_row(&u, lat, iu);
            let mut mat = Array2::<f64>::zeros((dim, dim));
            advance(&mut mat, &applied);
            mat[[2, 0]] = 1.0;
            mat.row_mut(ivf(1)).assign(&vf);
            for j in 2..=n + w {
                mat[[ivf(j), ivf(j - 1)]] = 1.0;
            }
            if lat > 0 {
                mat.row_mut(iu(1)).assign(&u);
                for j in 2..=lat {
                    mat[[iu(j), iu(j - 1)]] = 1.0;
                }
            }
            Ok((mat, n, Some(w)))
        }
    }
}

/// The implemented loop's eigenvalues (faer) and the designed pair among them.
///
/// ```
/// use analysis::laws::{LawSampling, LawSpec, sampled_law_pair, tune};
/// use analysis::plant::Plant;
/// use analysis::sampled::VelocityEstimate;
/// let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
/// let law = tune(&plant, LawSpec::Acceleration, 16.537, 1).unwrap()[0];
/// let s = LawSampling { period: 1e-3, velocity: VelocityEstimate::Exact, latency: 0 };
/// let p = sampled_law_pair(&plant, &law, 16.537, &s).unwrap();
/// assert_eq!(p.delay_samples, 16);
/// assert!((p.omega - 16.537).abs() < 0.1);
/// ```
pub fn sampled_law_pair(
    plant: &Plant,
    law: &Law,
    wd: f64,
    sampling: &LawSampling,
) -> Result<LawSampledPair, LawError> {
    let (mat, delay_samples, window_samples) = law_transition_matrix(plant, law, sampling)?;
    let p = crate::sampled::designed_eigenvalue(&mat, wd, sampling.period)
        .map_err(LawError::Sampled)?;
    Ok(LawSampledPair {
        z: p.z,
        growth_rate: p.growth_rate,
        omega: p.omega,
        max_growth_rate: p.max_growth_rate,
        delay_samples,
        window_samples,
        dimension: mat.nrows(),
    })
}

/// Experiment 1 as the sampled controller runs it with this law: the step force `step_force`
/// on `[0, t_on)`, the law from `t_on` (its registers filled from `t = 0`), to `t_end`; the
/// plant advanced exactly over each period under the held force. Samples `(x, v, u)` at every
/// period. The same loop as [`law_transition_matrix`], written as a recursion on the signals.
pub fn simulate_sampled_law(
    plant: &Plant,
    law: &Law,
    sampling: &LawSampling,
    step_force: f64,
    t_on: f64,
    t_end: f64,
) -> Result<crate::simulate::Trajectory, LawError> {
    law.validate()?;
    plant.validate()?;
    within("T", sampling.period, Range { lo: 1e-7, hi: 1.0 })?;
    crate::check::magnitude_within("force", step_force, crate::check::FORCE)?;
    within("t_on", t_on, Range { lo: 0.0, hi: 1e9 })?;
    within("t_end", t_end, Range { lo: 0.0, hi: 1e9 })?;
    let t = sampling.period;
    let steps_f = (t_end / t).round();
    if steps_f > crate::simulate::MAX_OUTPUT_ROWS as f64 {
        return Err(LawError::Sampled(SimulateError::TooLarge {
            what: "samples (t_end / T)",
            value: steps_f.min(usize::MAX as f64) as usize,
            limit: crate::simulate::MAX_OUTPUT_ROWS,
            hint: "shorten t_end or lengthen the period",
        }));
    }
    let steps = steps_f as usize;
    let on = (t_on / t).round() as usize;
    let Tds { a0, b, .. } = Tds::plant(plant);
    let (phi, gamma) = discretize(&a0, &b, t);
    let Plant { m, c, k } = *plant;
    let n = samples(law.tau, t, 1);
    let lat = sampling.latency;
    let (w, scale, alpha) = match law.spec {
        LawSpec::Distributed { window } => {
            if let VelocityEstimate::Filtered { cutoff_hz } = sampling.velocity {
                within("cutoff_hz", cutoff_hz, Range { lo: 1e-3, hi: 1e9 })?;
            }
            let alpha = sampling.velocity.alpha(t);
            (samples(window, t, 1), law.g / window, alpha)
        }
        LawSpec::Acceleration => (0, 0.0, 0.0),
    };
    // the measured signal (acceleration, or the velocity estimate) and the law's output, per
    // sample
    let mut signal = vec![0.0; steps + 1];
    let mut u = vec![0.0; steps + 1];
    let (mut x, mut v) = (0.0f64, 0.0f64);
    let (mut x_prev, mut held) = (0.0f64, 0.0f64);
    let mut out = crate::simulate::Trajectory {
        t: Vec::with_capacity(steps + 1),
        y: Vec::with_capacity(steps + 1),
        dt: t,
    };
    for i in 0..=steps {
        if i % 65_536 == 0 && crate::interrupt::requested() {
            return Err(LawError::Sampled(SimulateError::Interrupted));
        }
        signal[i] = match law.spec {
            // the accelerometer just before the update: the force held over the last period
            LawSpec::Acceleration => (held - c * v - k * x) / m,
            LawSpec::Distributed { .. } => match sampling.velocity {
                VelocityEstimate::Exact => v,
                _ if i == 0 => 0.0,
                _ => alpha * signal[i - 1] + (1.0 - alpha) * (x - x_prev) / t,
            },
        };
        let past = |j: usize| if i >= j { signal[i - j] } else { 0.0 };
        u[i] = if i >= on {
            match law.spec {
                LawSpec::Acceleration => law.g * past(n),
                LawSpec::Distributed { .. } => scale * (past(n) - past(n + w)),
            }
        } else {
            0.0
        };
        out.t.push(i as f64 * t);
        out.y.push(vec![x, v, u[i]]);
        crate::simulate::finite_sample(i as f64 * t, &[x, v, u[i]]).map_err(LawError::Sampled)?;
        if i == steps {
            break;
        }
        let applied = if i >= lat { u[i - lat] } else { 0.0 };
        let force = if i < on { step_force } else { 0.0 };
        held = applied + force;
        x_prev = x;
        (x, v) = (
            phi[[0, 0]] * x + phi[[0, 1]] * v + gamma[0] * held,
            phi[[1, 0]] * x + phi[[1, 1]] * v + gamma[1] * held,
        );
    }
    Ok(out)
}
