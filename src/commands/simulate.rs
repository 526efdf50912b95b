//! `drtk simulate`: the paper's experiments, ideal (continuous-time) simulation, as CSV.

use crate::config::Config;
use crate::report::sig;
use analysis::design::{Design, DesignInput, design};
use analysis::plant::Plant;
use analysis::simulate::{
    AbsorberSetup, Oscillation, SimSettings, absorber_experiment, oscillation, primary_alone,
    sdof_experiment, simulate,
};
use anyhow::{Context, anyhow};
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The scenarios of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Scenario {
    /// Experiment 1: 5 N step on [0, 3) s, then the DR law (columns t, x, v, f, u).
    Sdof,
    /// Experiment 2: 4 sin(w t) N on the primary, DR absorber from 5 s (t, xp, vp, xa, va, f, u).
    Absorber,
    /// Experiment 2 with the passive absorber throughout (u = 0).
    Passive,
    /// The primary alone under the same force (t, x, v, f).
    Primary,
}

/// `drtk simulate` flags.
#[derive(Debug, Clone, Args)]
pub struct SimulateCommand {
    /// Which experiment.
    #[arg(value_enum)]
    scenario: Scenario,
    /// Parameter file (default: the built-in data/paper.toml).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// DR frequency wd (sdof) or forcing frequency w (absorber, passive, primary), rad/s
    /// (default: the first wd of the parameter file).
    #[arg(long)]
    wd: Option<f64>,
    /// Delay h, s (default: the parameter file's).
    #[arg(long)]
    h: Option<f64>,
    /// Step force (sdof) or force amplitude (the others), N.
    #[arg(long)]
    force: Option<f64>,
    /// Switch-on time of the DR law, s.
    #[arg(long)]
    t_on: Option<f64>,
    /// End time, s.
    #[arg(long)]
    t_end: Option<f64>,
    /// Integration step, s (must divide h and the switch time).
    #[arg(long, default_value_t = 1e-4)]
    dt: f64,
    /// Output every STRIDE steps.
    #[arg(long, default_value_t = 10)]
    stride: usize,
    /// Integration scheme: rk4 (the reference's) or exponential (faster, for larger steps).
    #[arg(long, value_enum, default_value = "rk4")]
    method: SchemeArg,
    /// Output CSV (default: out/<scenario>.csv).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Simulate the experiment as implemented: sampled controller with ZOH (sdof only).
    #[arg(long)]
    sampled: bool,
    /// Sampling period T in s (default: the parameter file's, 1 ms); must divide h.
    #[arg(long, requires = "sampled")]
    period: Option<f64>,
    /// Velocity estimate of the sampled controller.
    #[arg(long, value_enum, default_value = "filtered", requires = "sampled")]
    velocity: Velocity,
    /// Cut-off of the velocity filter, Hz (default: the parameter file's, 100 Hz).
    #[arg(long, requires = "sampled")]
    cutoff_hz: Option<f64>,
    /// Encoder resolution in m (quantised position measurement).
    #[arg(long, requires = "sampled")]
    quantum: Option<f64>,
    /// Extra samples of computation latency.
    #[arg(long, default_value_t = 0, requires = "sampled")]
    latency: usize,
}

/// Integration schemes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SchemeArg {
    /// Classical Runge-Kutta, order 4.
    Rk4,
    /// Exponential integration with Hermite interpolation of the delayed states.
    Exponential,
}

/// Velocity estimates of the sampled controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Velocity {
    /// Backward difference and a first-order low-pass filter (the paper's).
    Filtered,
    /// The plain backward difference.
    Difference,
    /// The exact velocity (for comparison).
    Exact,
}

/// A finished run: the CSV columns and a summary.
pub struct Run {
    /// Column names.
    pub columns: Vec<&'static str>,
    /// Rows.
    pub rows: Vec<Vec<f64>>,
    /// The oscillation of the main displacement over the last 40 % of the run.
    pub oscillation: Option<Oscillation>,
}

/// The inputs of a scenario after defaults.
pub struct Inputs {
    /// The absorber / SDOF plant (Table I).
    pub plant: Plant,
    /// The primary (Table II).
    pub primary: Plant,
    /// Delay, s.
    pub h: f64,
    /// Frequency, rad/s.
    pub wd: f64,
    /// Force (step or amplitude), N.
    pub force: f64,
    /// Switch-on time, s.
    pub t_on: f64,
    /// End time, s.
    pub t_end: f64,
}

impl Inputs {
    /// The inputs of a scenario for a design's plant, delay and frequency.
    pub fn for_design(d: &Design, primary: Plant, force: f64, t_on: f64, t_end: f64) -> Self {
        Self {
            plant: d.plant,
            primary,
            h: d.h,
            wd: d.wd,
            force,
            t_on,
            t_end,
        }
    }
}

impl SimulateCommand {
    fn inputs(&self) -> anyhow::Result<Inputs> {
        let config = match &self.config {
            Some(p) => Config::load(p)?,
            None => Config::paper(),
        };
        let plant = config.plant.ok_or_else(|| anyhow!("missing [plant]"))?;
        let primary = config.primary.ok_or_else(|| anyhow!("missing [primary]"))?;
        let dc = config.design.unwrap_or_default();
        let e = config
            .experiment
            .ok_or_else(|| anyhow!("missing [experiment]"))?;
        let first_wd = dc.wd.map(|w| w.values()[0]);
        let sdof = self.scenario == Scenario::Sdof;
        Ok(Inputs {
            plant,
            primary,
            h: self.h.or(dc.h).ok_or_else(|| anyhow!("missing --h"))?,
            wd: self
                .wd
                .or(first_wd)
                .ok_or_else(|| anyhow!("missing --wd"))?,
            force: self.force.unwrap_or(if sdof {
                e.sdof.step_force
            } else {
                e.absorber.force_amplitude
            }),
            t_on: self.t_on.unwrap_or(if sdof {
                e.sdof.switch_on
            } else {
                e.absorber.switch_on
            }),
            t_end: self.t_end.unwrap_or(if sdof {
                e.sdof.duration
            } else {
                e.absorber.duration
            }),
        })
    }
}

/// Runs one scenario.
pub fn run_scenario(
    scenario: Scenario,
    inp: &Inputs,
    settings: &SimSettings,
) -> anyhow::Result<Run> {
    let d: Design = design(&inp.plant, &DesignInput::new(inp.h, inp.wd))
        .with_context(|| format!("design for wd = {}", inp.wd))?;
    let phases = match scenario {
        Scenario::Sdof => sdof_experiment(&d, inp.force, inp.t_on, inp.t_end),
        Scenario::Absorber | Scenario::Passive => absorber_experiment(
            &d,
            &AbsorberSetup {
                primary: inp.primary,
                force: inp.force,
                omega: inp.wd,
                t_on: (scenario == Scenario::Absorber).then_some(inp.t_on),
                t_end: inp.t_end,
            },
        ),
        Scenario::Primary => primary_alone(&inp.primary, inp.force, inp.wd, inp.t_end),
    };
    let traj = simulate(&phases, settings)?;
    let step = settings.dt * settings.stride as f64;
    let lag = (d.h / step).round() as usize;
    let exact_lag = ((d.h / step) - lag as f64).abs() < 1e-9;
    // the control force from the stored samples (the law acts on the DR's own displacement)
    let (xi, vi) = match scenario {
        Scenario::Sdof | Scenario::Primary => (0, 1),
        _ => (2, 3),
    };
    let control = |i: usize, t: f64| -> f64 {
        let on = matches!(scenario, Scenario::Sdof | Scenario::Absorber) && t >= inp.t_on - 1e-12;
        if !on || !exact_lag {
            return if on { f64::NAN } else { 0.0 };
        }
        let (xd, vd) = if i >= lag {
            (traj.y[i - lag][xi], traj.y[i - lag][vi])
        } else {
            (0.0, 0.0)
        };
        -d.g1 * xd - d.g2 * vd - d.kd * traj.y[i][vi]
    };
    let force = |t: f64| match scenario {
        Scenario::Sdof => {
            if t < inp.t_on {
                inp.force
            } else {
                0.0
            }
        }
        _ => inp.force * (inp.wd * t).sin(),
    };
    let (columns, rows): (Vec<&'static str>, Vec<Vec<f64>>) = match scenario {
        Scenario::Sdof => (
            vec!["t", "x", "v", "f", "u"],
            traj.t
                .iter()
                .enumerate()
                .map(|(i, &t)| vec![t, traj.y[i][0], traj.y[i][1], force(t), control(i, t)])
                .collect(),
        ),
        Scenario::Absorber | Scenario::Passive => (
            vec!["t", "xp", "vp", "xa", "va", "f", "u"],
            traj.t
                .iter()
                .enumerate()
                .map(|(i, &t)| {
                    let y = &traj.y[i];
                    vec![t, y[0], y[1], y[2], y[3], force(t), control(i, t)]
                })
                .collect(),
        ),
        Scenario::Primary => (
            vec!["t", "x", "v", "f"],
            traj.t
                .iter()
                .enumerate()
                .map(|(i, &t)| vec![t, traj.y[i][0], traj.y[i][1], force(t)])
                .collect(),
        ),
    };
    let x0 = traj.component(0);
    let oscillation = oscillation(&traj.t, &x0, 0.6 * inp.t_end, inp.t_end);
    Ok(Run {
        columns,
        rows,
        oscillation,
    })
}

/// Writes a run as CSV.
pub fn write_run(path: &Path, run: &Run) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut w =
        csv::Writer::from_path(path).with_context(|| format!("cannot write {}", path.display()))?;
    w.write_record(&run.columns)?;
    for r in &run.rows {
        w.write_record(r.iter().map(|v| v.to_string()))?;
    }
    w.flush()
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The sampled-data run of experiment 1: CSV `t, x, v, u` and the loop's eigen-analysis.
fn run_sampled(cmd: &SimulateCommand, inp: &Inputs) -> anyhow::Result<()> {
    use analysis::simulate::{SampledLoop, VelocityEstimate, sampled_pair, simulate_sampled};
    if cmd.scenario != Scenario::Sdof {
        anyhow::bail!("--sampled is implemented for the sdof scenario only");
    }
    let d = design(&inp.plant, &DesignInput::new(inp.h, inp.wd))?;
    let config = match &cmd.config {
        Some(p) => Config::load(p)?,
        None => Config::paper(),
    };
    let period = cmd
        .period
        .or(config.experiment.as_ref().map(|e| e.sampling_period))
        .ok_or_else(|| anyhow!("missing --period"))?;
    let cutoff_hz = cmd
        .cutoff_hz
        .or(config.experiment.as_ref().map(|e| e.velocity_cutoff_hz))
        .ok_or_else(|| anyhow!("missing --cutoff-hz"))?;
    let velocity = match cmd.velocity {
        Velocity::Filtered => VelocityEstimate::Filtered { cutoff_hz },
        Velocity::Difference => VelocityEstimate::Difference,
        Velocity::Exact => VelocityEstimate::Exact,
    };
    let mut lp = SampledLoop::for_design(&d, period, velocity)?;
    lp.quantum = cmd.quantum;
    lp.latency = cmd.latency;
    let pair = sampled_pair(&d, &lp)?;
    let traj = simulate_sampled(&d, &lp, inp.force, inp.t_on, inp.t_end)?;
    let run = Run {
        columns: vec!["t", "x", "v", "u"],
        rows: traj
            .t
            .iter()
            .zip(&traj.y)
            .map(|(t, y)| vec![*t, y[0], y[1], y[2]])
            .collect(),
        oscillation: oscillation(&traj.t, &traj.component(0), 0.6 * inp.t_end, inp.t_end),
    };
    let path = cmd
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/sdof_sampled.csv"));
    write_run(&path, &run)?;
    println!(
        "sampled loop (T = {} s, N = {}, {:?}{}): the designed pair grows at sigma = ln|z|/T = {} per s, turning at {} rad/s (largest growth over all eigenvalues {} per s)",
        lp.period,
        lp.delay_samples,
        velocity,
        if lp.latency > 0 {
            format!(", latency {}", lp.latency)
        } else {
            String::new()
        },
        sig(pair.growth_rate, 4),
        sig(pair.omega, 8),
        sig(pair.max_growth_rate, 4)
    );
    if let Some(o) = run.oscillation {
        println!(
            "simulated over the last 40 %: peak {} m, frequency {} rad/s, envelope growth {} per s",
            sig(o.amplitude, 8),
            sig(o.omega, 8),
            sig(o.growth_rate, 4)
        );
    }
    println!("written: {}", path.display());
    Ok(())
}

/// Runs `drtk simulate`.
pub fn run(cmd: &SimulateCommand) -> anyhow::Result<()> {
    let inp = cmd.inputs()?;
    if cmd.sampled {
        return run_sampled(cmd, &inp);
    }
    let settings = SimSettings {
        dt: cmd.dt,
        stride: cmd.stride,
        method: match cmd.method {
            SchemeArg::Rk4 => analysis::simulate::Method::Rk4,
            SchemeArg::Exponential => analysis::simulate::Method::Exponential,
        },
    };
    let r = run_scenario(cmd.scenario, &inp, &settings)?;
    let name = format!("{:?}", cmd.scenario).to_lowercase();
    let path = cmd
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/{name}.csv")));
    write_run(&path, &r)?;
    match r.oscillation {
        Some(o) => println!(
            "{name}: {} samples; over the last 40 %: peak {} m, frequency {} rad/s, envelope growth {} per s",
            r.rows.len(),
            sig(o.amplitude, 10),
            sig(o.omega, 10),
            sig(o.growth_rate, 3)
        ),
        None => println!(
            "{name}: {} samples; no oscillation in the last 40 %",
            r.rows.len()
        ),
    }
    println!("written: {}", path.display());
    Ok(())
}
