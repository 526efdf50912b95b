//! The sampled experiment in time: the plant's exact zero-order-hold discretisation stepped
//! sample by sample with the controller's delay line, filter and optional quantisation.

use super::controller::{SampledLoop, VelocityEstimate};
use crate::check::Range;
use crate::design::Design;
use crate::linalg::discretize;
use crate::model::Tds;
use crate::simulate::{Experiment, ExperimentRun, MAX_STEPS, Scenario, SimulateError, Trajectory};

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
    if t_end / t > MAX_STEPS as f64 {
        return Err(SimulateError::TooLarge {
            what: "samples (t_end / T)",
            value: (t_end / t).min(usize::MAX as f64) as usize,
            limit: MAX_STEPS,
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

/// Experiment 1 as implemented, as a run with the columns `t, x, v, u` (the control force as
/// the controller computed it) and the oscillation of `x` over
/// [`crate::simulate::summary_window`]. Only the sdof scenario has a sampled model.
pub fn sampled_experiment(
    design: &Design,
    lp: &SampledLoop,
    experiment: &Experiment,
) -> Result<ExperimentRun, SimulateError> {
    experiment.validate()?;
    if experiment.scenario != Scenario::Sdof {
        return Err(SimulateError::NotSampled {
            scenario: experiment.scenario.name(),
        });
    }
    let traj = simulate_sampled(
        design,
        lp,
        experiment.force,
        experiment.t_on,
        experiment.t_end,
    )?;
    let rows = traj
        .t
        .iter()
        .zip(&traj.y)
        .map(|(&t, y)| vec![t, y[0], y[1], y[2]])
        .collect();
    ExperimentRun::measured(
        &["t", "x", "v", "u"],
        rows,
        true,
        experiment.t_on,
        experiment.t_end,
    )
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
