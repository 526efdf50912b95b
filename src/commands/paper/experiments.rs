//! The paper's experiments, simulated (ideal and as implemented at 1 kHz), for `drtk paper`.

use crate::config::Config;
use crate::report::sig;
use crate::tables::write_run;
use analysis::design::Design;
use analysis::plant::Plant;
use analysis::roots::{Region, RootSettings, Status, find_roots};
use analysis::simulate::{
    Experiment, ExperimentRun, Scenario, SimSettings, amplitude, run_experiment,
};
use anyhow::anyhow;
use std::path::Path;

/// A computed value with the id of its row in `paper_numbers.toml`.
pub(super) type Value = (&'static str, f64);

/// The paper's experiments, simulated (ideal, continuous time): CSV files in `dir`, the
/// numbers compared in the table, and one summary line per run: experiment 1 (ideal and
/// sampled), experiment 2, the implementation at 1 kHz, the sensitivities and the coupled
/// loop's rightmost root, each its own step.
pub(super) fn paper_experiments(
    config: &Config,
    designs: &[Design],
    dir: &Path,
) -> anyhow::Result<(Vec<Value>, Vec<String>)> {
    let e = config
        .experiment
        .as_ref()
        .ok_or_else(|| anyhow!("missing [experiment]"))?;
    let primary = config
        .primary
        .ok_or_else(|| anyhow!("missing [primary] (Table II)"))?;
    let (mut values, mut lines) = (Vec::new(), Vec::new());
    experiment1(e, primary, designs, dir, &mut values, &mut lines)?;
    experiment2(e, primary, designs, dir, &mut values, &mut lines)?;
    as_implemented(e, designs, &mut lines)?;
    for d in designs {
        let parts: Vec<String> = analysis::sensitivity::root_sensitivities(d)
            .iter()
            .map(|r| format!("{} {}", r.parameter, sig(r.d_re_per_percent, 2)))
            .collect();
        lines.push(format!(
            "sensitivity, wd = {}: growth per +1 % error (1/s): {}",
            d.wd,
            parts.join(", ")
        ));
    }
    coupled_root(&designs[0], primary, &mut values, &mut lines)?;
    Ok((values, lines))
}

/// Experiment 1 of every design, ideal and as implemented (1 kHz, difference and low-pass
/// velocity): the CSV files, the sustained oscillation and, for the first design, the state at
/// the switch-on.
fn experiment1(
    e: &crate::config::Experiment,
    primary: Plant,
    designs: &[Design],
    dir: &Path,
    values: &mut Vec<Value>,
    lines: &mut Vec<String>,
) -> anyhow::Result<()> {
    let settings = SimSettings::default();
    for (i, d) in designs.iter().enumerate() {
        let sdof = Experiment {
            scenario: Scenario::Sdof,
            force: e.sdof.step_force,
            t_on: e.sdof.switch_on,
            t_end: e.sdof.duration,
            primary: Some(primary),
        };
        let run = run_experiment(d, &sdof, &settings)?;
        write_run(&dir.join(format!("experiment1_wd{}.csv", d.wd)), &run)?;
        // the same experiment as implemented: 1 kHz, difference and low-pass velocity
        {
            use analysis::sampled::{SampledLoop, VelocityEstimate, sampled_experiment};
            let lp = SampledLoop::for_design(
                d,
                e.sampling_period,
                VelocityEstimate::Filtered {
                    cutoff_hz: e.velocity_cutoff_hz,
                },
            )?;
            let sampled = sampled_experiment(d, &lp, &sdof)?;
            write_run(
                &dir.join(format!("experiment1_wd{}_sampled.csv", d.wd)),
                &sampled,
            )?;
        }
        let o = run
            .oscillation
            .ok_or_else(|| anyhow!("experiment 1: no oscillation"))?;
        lines.push(format!(
            "experiment 1, wd = {}: sustained peak {} m at {} rad/s, envelope growth {} per s",
            d.wd,
            sig(o.amplitude, 10),
            sig(o.omega, 10),
            sig(o.growth_rate, 2)
        ));
        if i == 0 {
            let at = |t0: f64, c: usize| {
                run.rows
                    .iter()
                    .find(|r| (r[0] - t0).abs() < 1e-9)
                    .map_or(f64::NAN, |r| r[c])
            };
            values.push(("exp1_x_switch_on", at(e.sdof.switch_on, 1)));
            values.push(("exp1_v_switch_on", at(e.sdof.switch_on, 2)));
            values.push(("exp1_amplitude", o.amplitude));
        }
    }
    Ok(())
}

/// Experiment 2 at both forcing frequencies, the DR absorber tuned to each (the references are
/// for the first): the primary alone, the passive absorber and the DR.
fn experiment2(
    e: &crate::config::Experiment,
    primary: Plant,
    designs: &[Design],
    dir: &Path,
    values: &mut Vec<Value>,
    lines: &mut Vec<String>,
) -> anyhow::Result<()> {
    let settings = SimSettings::default();
    let column = |run: &ExperimentRun, c: usize| -> (Vec<f64>, Vec<f64>) {
        (
            run.rows.iter().map(|r| r[0]).collect(),
            run.rows.iter().map(|r| r[c]).collect(),
        )
    };
    for (i, d) in designs.iter().enumerate() {
        let absorber = |scenario| Experiment {
            scenario,
            force: e.absorber.force_amplitude,
            t_on: e.absorber.switch_on,
            t_end: e.absorber.duration,
            primary: Some(primary),
        };
        let mut passive_window = f64::NAN;
        for (scenario, name) in [
            (Scenario::Primary, "primary_alone"),
            (Scenario::Passive, "passive"),
            (Scenario::Absorber, "dr"),
        ] {
            let run = run_experiment(d, &absorber(scenario), &settings)?;
            write_run(&dir.join(format!("experiment2_w{}_{name}.csv", d.wd)), &run)?;
            let (t, x) = column(&run, 1);
            match scenario {
                Scenario::Primary => {
                    let o = run
                        .oscillation
                        .ok_or_else(|| anyhow!("primary alone: no oscillation"))?;
                    if i == 0 {
                        values.push(("exp2_primary_alone", o.amplitude));
                    }
                }
                Scenario::Passive => {
                    passive_window = amplitude(&t, &x, 4.0, 5.0);
                    if i == 0 {
                        values.push(("exp2_passive_window", passive_window));
                    }
                }
                _ => {
                    let late = amplitude(&t, &x, 19.0, 20.0);
                    if i == 0 {
                        values.push(("exp2_dr_window", late));
                    }
                    lines.push(format!(
                        "experiment 2, w = {}: primary amplitude {} m (passive, 4 to 5 s) -> {} m (DR, 19 to 20 s)",
                        d.wd,
                        sig(passive_window, 6),
                        sig(late, 6)
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The experiment as implemented: 1 kHz, ZOH, delay as samples, three velocity estimates; the
/// compensated gains, the implementation's limits and the encoder's effect.
fn as_implemented(
    e: &crate::config::Experiment,
    designs: &[Design],
    lines: &mut Vec<String>,
) -> anyhow::Result<()> {
    {
        use analysis::sampled::{SampledLoop, VelocityEstimate, sampled_pair};
        for d in designs {
            let mut parts = Vec::new();
            let filtered = format!("difference + {} Hz low-pass", e.velocity_cutoff_hz);
            for (name, v) in [
                ("exact velocity", VelocityEstimate::Exact),
                ("backward difference", VelocityEstimate::Difference),
                (
                    filtered.as_str(),
                    VelocityEstimate::Filtered {
                        cutoff_hz: e.velocity_cutoff_hz,
                    },
                ),
            ] {
                let lp = SampledLoop::for_design(d, e.sampling_period, v)?;
                let p = sampled_pair(d, &lp)?;
                parts.push(format!("{name} {} per s", sig(p.growth_rate, 3)));
            }
            lines.push(format!(
                "as implemented at {} Hz, wd = {}: the pair grows at {}",
                1.0 / e.sampling_period,
                d.wd,
                parts.join(", ")
            ));
            let lp = SampledLoop::for_design(
                d,
                e.sampling_period,
                VelocityEstimate::Filtered {
                    cutoff_hz: e.velocity_cutoff_hz,
                },
            )?;
            let c = analysis::sampled::compensate(d, &lp)?;
            lines.push(format!(
                "  compensated for it: g1 = {} N/m, g2 = {} N s/m (design {}, {}): growth {} -> {} per s{}",
                sig(c.g1, 8),
                sig(c.g2, 8),
                sig(d.g1, 8),
                sig(d.g2, 8),
                sig(c.before.growth_rate, 3),
                sig(c.after.growth_rate, 2),
                if c.converged { "" } else { " (NOT CONVERGED)" }
            ));
            let v = VelocityEstimate::Filtered {
                cutoff_hz: e.velocity_cutoff_hz,
            };
            let lim = analysis::sampled::sampled_limits(d, v, 1.0 / e.sampling_period, 400);
            let show = |x: Option<usize>| x.map_or("none".to_string(), |n| n.to_string());
            lines.push(format!(
                "  limits with that filter: compensable from N = {} samples per delay ({} Hz) up; at {} Hz it tolerates a latency of {}{} samples",
                show(lim.min_samples),
                lim.min_rate_hz.map_or("-".into(), |f| sig(f, 5)),
                lim.fs,
                if lim.max_latency == Some(lim.max_latency_searched) { "at least " } else { "" },
                show(lim.max_latency)
            ));
            // the encoder's effect on the sustained oscillation, compensated gains
            let compensated = analysis::design::Design {
                g1: c.g1,
                g2: c.g2,
                ..d.clone()
            };
            let study = analysis::sampled::EncoderStudy {
                quantum: e.encoder_resolution,
                seeds: 64,
                step_force: e.sdof.step_force,
                t_on: e.sdof.switch_on,
                t_end: e.sdof.duration,
                ..analysis::sampled::EncoderStudy::default()
            };
            let s = analysis::sampled::encoder_spread(&compensated, &lp, &study)?;
            lines.push(format!(
                "  with a {:e} m encoder ({} offsets, compensated gains): amplitude over the last {} s {} mm, linear prediction {} mm; spread {} mm ({} of it), range {} to {} mm",
                e.encoder_resolution,
                study.seeds,
                study.window,
                sig(s.mean * 1e3, 7),
                sig(s.linear_amplitude * 1e3, 7),
                sig(s.std * 1e3, 2),
                sig(s.relative_spread, 2),
                sig(s.min * 1e3, 7),
                sig(s.max * 1e3, 7)
            ));
        }
    }
    Ok(())
}

/// The coupled loop's rightmost root of experiment 2 (the first design on the primary),
/// certified in `[-1, 1] x [0, 40]`.
fn coupled_root(
    d: &Design,
    primary: Plant,
    values: &mut Vec<Value>,
    lines: &mut Vec<String>,
) -> anyhow::Result<()> {
    let q = d.on_primary(primary)?.characteristic()?;
    let region = Region::new(-1.0, 1.0, 0.0, 40.0)?;
    let report = find_roots(&q, &region, &RootSettings::default())?;
    let first = report
        .roots
        .iter()
        .find(|r| !r.conjugate)
        .filter(|_| report.status == Status::Verified)
        .ok_or_else(|| anyhow!("the coupled loop's rightmost root was not verified"))?;
    values.push(("exp2_coupled_root_re", first.re));
    values.push(("exp2_coupled_root_im", first.im));
    lines.push(format!(
        "experiment 2, w = {}: the coupled loop's rightmost root {} + {} i (certified in [-1, 1] x [0, 40])",
        d.wd,
        sig(first.re, 10),
        sig(first.im, 10)
    ));
    Ok(())
}
