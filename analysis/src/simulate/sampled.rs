//! The experiment as implemented: the controller at a sampling period `T` with a zero-order
//! hold, velocity estimated from the measured position, the delay as `N = h / T` samples
//! (`docs/theory.md` section 9 and the paper's 1 kHz set-up).
//!
//! ```text
//! xm_k = q round(x_k / q)                                   (optional encoder quantisation)
//! vf_k = alpha vf_{k-1} + (1 - alpha) (xm_k - xm_{k-1}) / T,  alpha = tau / (tau + T),
//!        tau = 1 / (2 pi fc)                                (or alpha = 0, or vf_k = v_k)
//! u_k  = -g1 xm_{k-N} - g2 vf_{k-N} - kd vf_k               (optionally applied one sample later)
//! z_{k+1} = Phi z_k + Gamma (u_k + f_k)                     (exact discretisation, ZOH)
//! ```
//!
//! Without quantisation the loop is linear: its discrete-time eigenvalues `z` (faer) give an
//! equivalent continuous growth rate `sigma = ln|z| / T` and frequency `arg(z) / T`, so the
//! detuning of the DR by the implementation shows at once.

use super::{SimulateError, Trajectory};
use crate::check::{Range, within};
use crate::design::Design;
use crate::linalg::discretize;
use crate::model::Tds;
use crate::plant::Plant;
use ndarray::{Array1, Array2};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// The largest sampled loop whose eigenvalues are computed: dimension `2 + 2 N + latency`
/// at most 2000 (dense eigenvalues take about a second there).
pub const MAX_LOOP_DIMENSION: usize = 2000;

/// How the controller estimates velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum VelocityEstimate {
    /// Backward difference of the measured position, then a first-order low-pass filter.
    Filtered {
        /// Cut-off frequency `fc`, Hz.
        cutoff_hz: f64,
    },
    /// The plain backward difference (`alpha = 0`).
    Difference,
    /// The exact velocity (for comparison: no estimation error).
    Exact,
}

impl VelocityEstimate {
    /// The filter's `alpha = tau / (tau + T)` at the period `period`, `tau = 1 / (2 pi fc)`; 0
    /// for the difference and the exact velocity.
    pub fn alpha(&self, period: f64) -> f64 {
        match *self {
            VelocityEstimate::Filtered { cutoff_hz } => {
                let tau = 1.0 / (2.0 * std::f64::consts::PI * cutoff_hz);
                tau / (tau + period)
            }
            _ => 0.0,
        }
    }
}

/// The sampled-data implementation of the DR law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampledLoop {
    /// Sampling period `T`, s.
    pub period: f64,
    /// The delay in samples, `N = h / T`.
    pub delay_samples: usize,
    /// Velocity estimation.
    pub velocity: VelocityEstimate,
    /// Encoder resolution in m (`None`: exact measurement). Quantisation makes the loop
    /// non-linear: it is simulated, not analysed by eigenvalues.
    pub quantum: Option<f64>,
    /// Extra samples of computation latency (0 or more): `u_k` is applied from sample `k + latency`.
    pub latency: usize,
}

impl SampledLoop {
    /// The implementation of `design` at period `period`: `N = round(h / T)`, which must be
    /// exact to 1e-9.
    pub fn for_design(
        design: &Design,
        period: f64,
        velocity: VelocityEstimate,
    ) -> Result<Self, SimulateError> {
        within("T", period, Range { lo: 1e-7, hi: 1.0 })?;
        let n = (design.h / period).round();
        if (design.h / period - n).abs() > 1e-9 * n.max(1.0) || n < 1.0 {
            return Err(SimulateError::StepDoesNotDivideDelay {
                tau: design.h,
                dt: period,
            });
        }
        Ok(Self {
            period,
            delay_samples: n as usize,
            velocity,
            quantum: None,
            latency: 0,
        })
    }

    /// Checks the implementation against its documented limits: `T` in `[1e-7, 1]` s, the
    /// loop's dimension `2 + 2 N + latency` at most [`MAX_LOOP_DIMENSION`] (its eigenvalues are
    /// computed densely), a filter cut-off in `[1e-3, 1e9]` Hz, an encoder resolution in
    /// `[1e-12, 1]` m.
    pub fn validate(&self) -> Result<(), SimulateError> {
        within("T", self.period, Range { lo: 1e-7, hi: 1.0 })?;
        let dim = self
            .delay_samples
            .checked_mul(2)
            .and_then(|d| d.checked_add(2))
            .and_then(|d| d.checked_add(self.latency))
            .unwrap_or(usize::MAX);
        if dim > MAX_LOOP_DIMENSION {
            return Err(SimulateError::TooLarge {
                what: "the sampled loop's dimension 2 + 2 h/T + latency",
                value: dim,
                limit: MAX_LOOP_DIMENSION,
                hint: "lower the sampling rate or the latency",
            });
        }
        if let VelocityEstimate::Filtered { cutoff_hz } = self.velocity {
            within("cutoff_hz", cutoff_hz, Range { lo: 1e-3, hi: 1e9 })?;
        }
        if let Some(q) = self.quantum {
            within("quantum", q, Range { lo: 1e-12, hi: 1.0 })?;
        }
        Ok(())
    }

    /// The filter's `alpha = tau / (tau + T)`, `tau = 1 / (2 pi fc)`; 0 for the difference and
    /// the exact velocity.
    pub(crate) fn alpha(&self) -> f64 {
        self.velocity.alpha(self.period)
    }
}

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

/// Experiment 1 as implemented: the step force on `[0, t_on)`, the sampled DR law from
/// `t_on` (its delay line and filter running from `t = 0`), to `t_end`. Samples `(x, v, u)`.
pub fn simulate_sampled(
    design: &Design,
    lp: &SampledLoop,
    step_force: f64,
    t_on: f64,
    t_end: f64,
) -> Result<Trajectory, SimulateError> {
    lp.validate()?;
    let t = lp.period;
    crate::check::magnitude_within("force", step_force, crate::check::FORCE)?;
    crate::check::within("t_on", t_on, Range { lo: 0.0, hi: 1e9 })?;
    crate::check::finite("t_end", t_end)?;
    if t_end < t_on {
        return Err(SimulateError::OutOfOrder {
            what: "t_end",
            t: t_end,
            before: t_on,
            hint: "the end time must be after the switch-on",
        });
    }
    if t_end / t > super::MAX_STEPS as f64 {
        return Err(SimulateError::TooLarge {
            what: "samples (t_end / T)",
            value: (t_end / t).min(usize::MAX as f64) as usize,
            limit: super::MAX_STEPS,
            hint: "shorten t_end",
        });
    }
    let quantum = lp.quantum;
    Ok(run_sampled(
        design,
        lp,
        step_force,
        t_on,
        t_end,
        |x: f64| quantum.map_or(x, |q| q * (x / q).round()),
    ))
}

/// [`simulate_sampled`] after its checks, with the position measured as `measure(x)` at each
/// sample (called once per sample, in order).
pub(crate) fn run_sampled(
    design: &Design,
    lp: &SampledLoop,
    step_force: f64,
    t_on: f64,
    t_end: f64,
    mut measure: impl FnMut(f64) -> f64,
) -> Trajectory {
    let t = lp.period;
    let Tds { a0: a, b, .. } = Tds::plant(&design.plant);
    let (phi, gamma) = discretize(&a, &b, t);
    let steps = (t_end / t).round() as usize;
    let on = (t_on / t).round() as usize;
    let n = lp.delay_samples;
    let alpha = lp.alpha();
    let mut z = [0.0f64, 0.0];
    let mut xm_hist = vec![0.0; steps + 1];
    let mut vf_hist = vec![0.0; steps + 1];
    let mut u_hist = vec![0.0; steps + 1];
    let mut out = Trajectory {
        t: Vec::with_capacity(steps + 1),
        y: Vec::with_capacity(steps + 1),
        dt: t,
    };
    for k in 0..=steps {
        let xm = measure(z[0]);
        let vf = match lp.velocity {
            VelocityEstimate::Exact => z[1],
            _ if k == 0 => 0.0,
            _ => alpha * vf_hist[k - 1] + (1.0 - alpha) * (xm - xm_hist[k - 1]) / t,
        };
        xm_hist[k] = xm;
        vf_hist[k] = vf;
        let u = if k >= on {
            let (xd, vd) = if k >= n {
                (xm_hist[k - n], vf_hist[k - n])
            } else {
                (0.0, 0.0)
            };
            -design.g1 * xd - design.g2 * vd - design.kd * vf
        } else {
            0.0
        };
        u_hist[k] = u;
        out.t.push(k as f64 * t);
        out.y.push(vec![z[0], z[1], u]);
        if k == steps {
            break;
        }
        let applied = if k >= lp.latency {
            u_hist[k - lp.latency]
        } else {
            0.0
        };
        let force = if k < on { step_force } else { 0.0 } + applied;
        let next = [
            phi[[0, 0]] * z[0] + phi[[0, 1]] * z[1] + gamma[0] * force,
            phi[[1, 0]] * z[0] + phi[[1, 1]] * z[1] + gamma[1] * force,
        ];
        z = next;
    }
    out
}

/// How a compensation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CompensationStatus {
    /// Growth rate within 1e-10 per s of 0 and frequency within 1e-8 rad/s of `wd`.
    Converged,
    /// Newton's method stopped short of that tolerance.
    NotConverged,
}

impl std::fmt::Display for CompensationStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CompensationStatus::Converged => "converged",
            CompensationStatus::NotConverged => "not_converged",
        })
    }
}

/// Gains chosen for the sampled loop itself, so that the implemented oscillation is exactly
/// sustained at `wd`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Compensated {
    /// Compensated `g1`, N/m.
    pub g1: f64,
    /// Compensated `g2`, N s/m.
    pub g2: f64,
    /// The sampled pair with the design's gains.
    pub before: SampledPair,
    /// The sampled pair with the compensated gains.
    pub after: SampledPair,
    /// Newton iterations on the gains (0 when Newton on the polynomial failed: the design's
    /// gains are then reported, not converged).
    pub iterations: usize,
    /// Whether the growth rate is within 1e-10 per s of 0 and the frequency within 1e-8 rad/s
    /// of `wd`.
    pub converged: bool,
    /// The same as a status.
    pub status: CompensationStatus,
}

/// Compensates `design` for its implementation `lp`: Newton's method on `(g1, g2)` on the
/// loop's characteristic polynomial in factored form
/// ([`crate::simulate::compensate_z`], `docs/theory.md` 9.4), for the root near
/// `e^{i wd T}` to be exactly `e^{i wd T}` (growth rate 0, frequency `wd`). The polynomial keeps
/// its accuracy at any rate where the loop matrix's eigenvalues lose it with `N = h / T`: the
/// compensated pair's growth rate is below 1e-10 per s from 500 Hz to 20 kHz (tested). `after`
/// reports that root (`max_growth_rate` over the loop matrix's eigenvalues). Converged means a
/// growth rate below 1e-10 per s and a frequency error below 1e-8 rad/s in magnitude.
pub fn compensate(design: &Design, lp: &SampledLoop) -> Result<Compensated, SimulateError> {
    lp.validate()?;
    let t = lp.period;
    let before = sampled_pair(design, lp)?;
    let (g1, g2, z, iterations) =
        crate::simulate::compensate_z(design, lp).unwrap_or((design.g1, design.g2, before.z, 0));
    let compensated = Design {
        g1,
        g2,
        ..design.clone()
    };
    let eigen = sampled_pair(&compensated, lp)?;
    let after = SampledPair {
        z,
        growth_rate: z.norm().ln() / t,
        omega: z.arg().abs() / t,
        max_growth_rate: eigen.max_growth_rate.max(z.norm().ln() / t),
    };
    let converged = after.growth_rate.abs() <= 1e-10 && (after.omega - design.wd).abs() <= 1e-8;
    Ok(Compensated {
        g1,
        g2,
        before,
        after,
        iterations,
        converged,
        status: if converged {
            CompensationStatus::Converged
        } else {
            CompensationStatus::NotConverged
        },
    })
}

/// The implementation's extra lags at the designed frequency, as delays.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EquivalentDelay {
    /// On every channel: the zero-order hold's `T/2` plus the latency, s.
    pub position: f64,
    /// On the velocity channels (`g2`, `kd`): `position`, plus `T/2` of the backward difference,
    /// plus the filter's phase lag `atan(wd tau) / wd`, s.
    pub velocity: f64,
}

/// The continuous loop that explains the implementation by lags: the designed root of
/// `Q(s) = m s^2 + c s + k + e^{-s d} [g1 e^{-s h} + s V(s) (kd + g2 e^{-s h})]`, `d = T/2 +`
/// latency, `V(s) = e^{-s T/2} / (1 + tau s)` (filtered difference; `tau = 1/(2 pi fc)`),
/// `e^{-s T/2}` (plain difference) or `1` (exact velocity).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EquivalentLoop {
    /// The lags as delays at `wd`.
    pub delays: EquivalentDelay,
    /// The root of the lagged loop near `i wd`.
    pub root: Complex64,
    /// Newton's method reached `|ds| <= 1e-13 wd` within 50 iterations.
    pub converged: bool,
}

impl SampledLoop {
    fn filter_tau(&self) -> Option<f64> {
        match self.velocity {
            VelocityEstimate::Filtered { cutoff_hz } => {
                Some(1.0 / (2.0 * std::f64::consts::PI * cutoff_hz))
            }
            _ => None,
        }
    }

    /// The lags of this implementation at frequency `w`, as delays (see [`EquivalentDelay`]).
    pub fn equivalent_delays(&self, w: f64) -> EquivalentDelay {
        let t = self.period;
        let position = t / 2.0 + self.latency as f64 * t;
        let velocity = match self.velocity {
            VelocityEstimate::Exact => position,
            VelocityEstimate::Difference => position + t / 2.0,
            VelocityEstimate::Filtered { .. } => {
                let tau = self.filter_tau().expect("filtered");
                position + t / 2.0 + (w * tau).atan() / w
            }
        };
        EquivalentDelay { position, velocity }
    }
}

/// The designed root of the lagged continuous loop of [`EquivalentLoop`]: Newton's method from
/// `i wd` with a central-difference derivative (step `1e-6 wd`; the root is then accurate to
/// about 1e-10 relative, enough to explain a growth rate, not to certify one).
pub fn equivalent_loop(design: &Design, lp: &SampledLoop) -> EquivalentLoop {
    let Plant { m, c, k } = design.plant;
    let (t, wd) = (lp.period, design.wd);
    let d = t / 2.0 + lp.latency as f64 * t;
    let tau = lp.filter_tau();
    let v = |s: Complex64| match lp.velocity {
        VelocityEstimate::Exact => Complex64::new(1.0, 0.0),
        VelocityEstimate::Difference => (-s * t / 2.0).exp(),
        VelocityEstimate::Filtered { .. } => {
            (-s * t / 2.0).exp() / (1.0 + tau.expect("filtered") * s)
        }
    };
    let q = |s: Complex64| {
        let e = (-s * design.h).exp();
        m * s * s
            + c * s
            + k
            + (-s * d).exp() * (design.g1 * e + s * v(s) * (design.kd + design.g2 * e))
    };
    let mut s = Complex64::new(0.0, wd);
    let eps = 1e-6 * wd;
    let mut converged = false;
    for _ in 0..50 {
        let dq = (q(s + eps) - q(s - eps)) / (2.0 * eps);
        let ds = q(s) / dq;
        s -= ds;
        if !s.re.is_finite() || !s.im.is_finite() {
            break;
        }
        if ds.norm() <= 1e-13 * wd {
            converged = true;
            break;
        }
    }
    EquivalentLoop {
        delays: lp.equivalent_delays(wd),
        root: s,
        converged,
    }
}
