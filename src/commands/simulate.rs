//! `drtk simulate`: the paper's experiments, ideal (continuous-time) simulation, as CSV.

use crate::config::Config;
use crate::config::LawArg;
use crate::inputs::DesignArgs;
use crate::report::sig;
use analysis::design::Design;
use analysis::laws::LawDesign;
use analysis::plant::Plant;
use analysis::simulate::{Experiment, ExperimentRun, Scenario, SimSettings, run_experiment};
use anyhow::anyhow;
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The scenarios of the paper ([`Scenario`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ScenarioArg {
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
    /// Which experiment (not with --tds).
    #[arg(value_enum, required_unless_present = "tds")]
    scenario: Option<ScenarioArg>,
    /// Simulate a matrix time-delay system file, retarded or neutral (as for `drtk roots
    /// --tds`), from a constant history instead of an experiment (columns t, x1, ..., xn; a
    /// neutral delay must be a whole number of --dt steps, the others need only be one step).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["scenario", "sampled"], requires_all = ["history", "t_end"])]
    tds: Option<PathBuf>,
    /// The history of --tds: `const:x1,x2,...` (the state for t <= 0).
    #[arg(
        long,
        value_name = "const:X1,X2,...",
        requires = "tds",
        allow_hyphen_values = true
    )]
    history: Option<String>,
    /// The design simulated: plant, delay, frequency (the DR's wd, and the forcing frequency of
    /// the absorber scenarios), virtual damping; flags over `--config` (default: the built-in
    /// data/paper.toml, its first wd).
    #[command(flatten)]
    design: DesignArgs,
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
    /// With --quantum: also run experiment 1 with N encoder offsets (an incremental encoder
    /// zeroed at an unknown point between two edges, docs/theory.md 9.7) and report the
    /// sustained amplitude's spread over them beside the linear loop's (1 to 10000).
    #[arg(long, value_name = "N", requires = "quantum")]
    seeds: Option<usize>,
    /// The first offset's seed (run i uses seed + i).
    #[arg(long, default_value_t = 1, requires = "seeds")]
    seed: u64,
    /// Position noise before the encoder counts it, m (with --seeds).
    #[arg(long, default_value_t = 0.0, requires = "seeds")]
    noise: f64,
    /// Print the summary as one JSON object (the design simulated, the settings, the
    /// oscillation, the status) instead of text.
    #[arg(long)]
    json: bool,
    /// The DR law (sdof): position-velocity (the paper's, default), acceleration or
    /// distributed (with --window), designed at wd as `drtk design --law` does (overrides
    /// [design] law).
    #[arg(long, value_enum)]
    law: Option<crate::config::LawArg>,
    /// The distributed law's averaging window T, s (overrides [design] window).
    #[arg(long, allow_negative_numbers = true)]
    window: Option<f64>,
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

/// The inputs of a scenario after defaults: the design itself, never re-derived.
pub struct Inputs {
    /// The design simulated (its plant is the SDOF plant, or the absorber).
    pub design: Design,
    /// The primary (Table II), for the absorber scenarios.
    pub primary: Option<Plant>,
    /// Force (step or amplitude), N.
    pub force: f64,
    /// Switch-on time, s.
    pub t_on: f64,
    /// End time, s.
    pub t_end: f64,
}

impl Inputs {
    /// The experiment `scenario` with these inputs.
    pub fn experiment(&self, scenario: Scenario) -> Experiment {
        Experiment {
            scenario,
            force: self.force,
            t_on: self.t_on,
            t_end: self.t_end,
            primary: self.primary,
        }
    }
}

impl SimulateCommand {
    /// The sampled controller's period and velocity estimate: the flags over the parameter
    /// file's `[experiment]`.
    fn controller(
        &self,
        config: &Config,
    ) -> anyhow::Result<(f64, analysis::sampled::VelocityEstimate)> {
        use analysis::sampled::VelocityEstimate;
        let period = self
            .period
            .or(config.experiment.as_ref().map(|e| e.sampling_period))
            .ok_or_else(|| anyhow!("missing --period"))?;
        let cutoff_hz = self
            .cutoff_hz
            .or(config.experiment.as_ref().map(|e| e.velocity_cutoff_hz))
            .ok_or_else(|| anyhow!("missing --cutoff-hz"))?;
        Ok((
            period,
            match self.velocity {
                Velocity::Filtered => VelocityEstimate::Filtered { cutoff_hz },
                Velocity::Difference => VelocityEstimate::Difference,
                Velocity::Exact => VelocityEstimate::Exact,
            },
        ))
    }

    /// The integration settings of the flags.
    fn integration(&self) -> SimSettings {
        SimSettings {
            dt: self.dt,
            stride: self.stride,
            method: match self.method {
                SchemeArg::Rk4 => analysis::simulate::Method::Rk4,
                SchemeArg::Exponential => analysis::simulate::Method::Exponential,
            },
        }
    }

    /// The experiment (present unless `--tds`, which clap enforces).
    fn scenario(&self) -> Scenario {
        match self.scenario.unwrap_or(ScenarioArg::Sdof) {
            ScenarioArg::Sdof => Scenario::Sdof,
            ScenarioArg::Absorber => Scenario::Absorber,
            ScenarioArg::Passive => Scenario::Passive,
            ScenarioArg::Primary => Scenario::Primary,
        }
    }

    fn inputs(&self) -> anyhow::Result<(Config, Inputs)> {
        let config = self.design.config_or(Config::paper)?;
        let designs = self.design.designs_in(&config)?;
        let d = designs
            .into_iter()
            .next()
            .ok_or_else(|| anyhow!("no design frequency: [design] wd is empty"))?;
        let e = config
            .experiment
            .as_ref()
            .ok_or_else(|| anyhow!("missing [experiment]"))?;
        let sdof = self.scenario() == Scenario::Sdof;
        use analysis::check::{FORCE, Range, magnitude_within, within};
        if let Some(f) = self.force {
            magnitude_within("force", f, FORCE)?;
        }
        if let Some(t) = self.t_on {
            within("t-on", t, Range { lo: 0.0, hi: 1e9 })?;
        }
        if let Some(t) = self.t_end {
            within("t-end", t, Range { lo: 0.0, hi: 1e9 })?;
        }
        if let Some(q) = self.quantum {
            within("quantum", q, Range { lo: 1e-12, hi: 1.0 })?;
        }
        let inputs = Inputs {
            design: d,
            primary: config.primary,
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
        };
        Ok((config, inputs))
    }
}

/// How a simulation ended, for its summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// The main displacement oscillates over the summary window (three peaks or more).
    Oscillating,
    /// Fewer than three peaks over the summary window: no oscillation to measure.
    NoOscillation,
}

/// The summary `drtk simulate --json` prints: what was simulated and what came out.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    scenario: Scenario,
    /// The design simulated, every field (g1, g2, kd, h, wd, the plant, ...).
    design: &'a Design,
    /// The primary of the absorber scenarios.
    primary: Option<Plant>,
    force: f64,
    t_on: f64,
    t_end: f64,
    /// Integration settings (ideal runs).
    integration: Option<SimSettings>,
    /// The sampled implementation (`--sampled` runs).
    sampled: Option<analysis::sampled::SampledLoop>,
    /// The sampled loop's designed pair (`--sampled` runs without quantisation).
    sampled_pair: Option<analysis::sampled::SampledPair>,
    /// The encoder study (`--seeds`): the amplitude over the last `window` s per offset.
    encoder: Option<analysis::sampled::EncoderSpread>,
    #[serde(flatten)]
    outcome: Outcome,
}

/// What a run gave, in every summary: its size, the oscillation over the window, the file.
#[derive(Debug, Serialize)]
struct Outcome {
    samples: usize,
    /// The window `[from, to]` (s) of the numbers below: the last 40 % of the run, starting
    /// no earlier than the switch-on ([`summary_window`]).
    window: [f64; 2],
    /// Peak of the main displacement over `window`, m.
    peak_amplitude: Option<f64>,
    /// Its frequency, rad/s.
    frequency: Option<f64>,
    /// Its envelope growth rate, 1/s.
    envelope_growth_rate: Option<f64>,
    status: RunStatus,
    written: String,
}

impl Outcome {
    fn of(run: &ExperimentRun, path: &Path) -> Self {
        let o = run.oscillation;
        Self {
            samples: run.rows.len(),
            window: run.window,
            peak_amplitude: o.map(|o| o.amplitude),
            frequency: o.map(|o| o.omega),
            envelope_growth_rate: o.map(|o| o.growth_rate),
            status: if o.is_some() {
                RunStatus::Oscillating
            } else {
                RunStatus::NoOscillation
            },
            written: path.display().to_string(),
        }
    }
}

impl<'a> Summary<'a> {
    fn new(cmd: &SimulateCommand, inp: &'a Inputs, run: &ExperimentRun, path: &Path) -> Self {
        Self {
            scenario: cmd.scenario(),
            design: &inp.design,
            primary: if cmd.scenario() == Scenario::Sdof {
                None
            } else {
                inp.primary
            },
            force: inp.force,
            t_on: inp.t_on,
            t_end: inp.t_end,
            integration: None,
            sampled: None,
            sampled_pair: None,
            encoder: None,
            outcome: Outcome::of(run, path),
        }
    }
}

/// The sampled-data run of experiment 1: CSV `t, x, v, u` and the loop's eigen-analysis.
fn run_sampled(cmd: &SimulateCommand, config: &Config, inp: &Inputs) -> anyhow::Result<()> {
    use analysis::sampled::{SampledLoop, sampled_experiment, sampled_pair};
    let d = &inp.design;
    let (period, velocity) = cmd.controller(config)?;
    let mut lp = SampledLoop::for_design(d, period, velocity)?;
    lp.quantum = cmd.quantum;
    lp.latency = cmd.latency;
    let pair = sampled_pair(d, &lp)?;
    let run = sampled_experiment(d, &lp, &inp.experiment(cmd.scenario()))?;
    let encoder = match (cmd.seeds, cmd.quantum) {
        (Some(seeds), Some(quantum)) => {
            let study = analysis::sampled::EncoderStudy {
                quantum,
                noise: cmd.noise,
                seeds,
                seed: cmd.seed,
                step_force: inp.force,
                t_on: inp.t_on,
                t_end: inp.t_end,
                window: (0.4 * (inp.t_end - inp.t_on)).min(2.0),
            };
            Some((
                study.window,
                analysis::sampled::encoder_spread(d, &lp, &study)?,
            ))
        }
        _ => None,
    };
    let path = cmd
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/sdof_sampled.csv"));
    crate::tables::write_run(&path, &run)?;
    if cmd.json {
        let summary = Summary {
            sampled: Some(lp),
            sampled_pair: Some(pair),
            encoder: encoder.map(|(_, s)| s),
            ..Summary::new(cmd, inp, &run, &path)
        };
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(());
    }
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
            "simulated over [{}, {}] s (the last 40 %, after the switch-on): peak {} m, frequency {} rad/s, envelope growth {} per s",
            sig(run.window[0], 6),
            sig(run.window[1], 6),
            sig(o.amplitude, 8),
            sig(o.omega, 8),
            sig(o.growth_rate, 4)
        );
    }
    if let Some((window, e)) = encoder {
        println!(
            "with the encoder, {} offsets: amplitude over the last {} s {} m (std {}, {} of the linear loop's {} m), range {} to {} m",
            e.amplitudes.len(),
            sig(window, 3),
            sig(e.mean, 8),
            sig(e.std, 2),
            sig(e.relative_spread, 2),
            sig(e.linear_amplitude, 8),
            sig(e.min, 8),
            sig(e.max, 8)
        );
    }
    println!("written: {}", path.display());
    Ok(())
}

/// The history of `--history const:x1,x2,...`, checked against the dimension.
fn parse_history(text: &str, n: usize) -> anyhow::Result<Vec<f64>> {
    let values = text
        .strip_prefix("const:")
        .ok_or_else(|| anyhow!("--history '{text}': expected const:x1,x2,..."))?;
    let x: Vec<f64> = values
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow!("--history '{text}': expected const:x1,x2,... with numbers"))?;
    if x.len() != n {
        anyhow::bail!(
            "--history has {} values but the system has {n} states",
            x.len()
        );
    }
    for (i, &v) in x.iter().enumerate() {
        analysis::check::magnitude_within(
            "history",
            v,
            analysis::check::Range { lo: 0.0, hi: 1e100 },
        )
        .map_err(|e| anyhow!("--history value {}: {e}", i + 1))?;
    }
    Ok(x)
}

/// What `drtk simulate sdof --law acceleration|distributed --json` prints.
#[derive(Debug, Serialize)]
struct LawSummary<'a> {
    /// The design simulated (the chosen branch's law, every branch's verdict).
    design: &'a LawDesign,
    force: f64,
    /// Switch-on and end, on the step grid, s.
    t_on: f64,
    t_end: f64,
    /// Integration settings (ideal runs).
    integration: Option<SimSettings>,
    /// The implementation (`--sampled` runs).
    sampled: Option<analysis::laws::LawSampling>,
    /// The implemented loop's designed eigenvalue (`--sampled` runs).
    sampled_pair: Option<analysis::laws::LawSampledPair>,
    #[serde(flatten)]
    outcome: Outcome,
}

/// `drtk simulate sdof --law acceleration|distributed`: experiment 1 with that law, designed
/// at the first wd (docs/theory.md section 14), columns t, x, v, f. The step is `--dt`, or
/// for the acceleration law the nearest below it that divides its (neutral) delay; the switch
/// and the end are put on that step grid.
fn run_law(cmd: &SimulateCommand, config: &Config, law: LawArg) -> anyhow::Result<()> {
    use analysis::laws::{LawSampling, design_law, sampled_law_experiment, sampled_law_pair};
    use analysis::roots::RootSettings;
    let absorber = match cmd.scenario() {
        Scenario::Sdof => false,
        Scenario::Absorber if !cmd.sampled => true,
        Scenario::Absorber => anyhow::bail!(
            "--sampled simulates experiment 1 (sdof): the absorber scenario runs ideal"
        ),
        other => anyhow::bail!(
            "--law {}: the {other} scenario has no law (it is passive); give sdof or absorber",
            law.name()
        ),
    };
    if cmd.quantum.is_some() {
        anyhow::bail!("--quantum (the encoder) belongs to the position-velocity law's sampled run");
    }
    let a = &cmd.design;
    let spec = a.law_spec(config, law, cmd.window)?;
    let file = config.design.clone().unwrap_or_default();
    let plant = a.plant_in(config)?;
    let wd = a.frequencies_in(config)?[0];
    let branches = file
        .branches
        .unwrap_or(analysis::absorption::DEFAULT_BRANCHES);
    let d = design_law(&plant, spec, wd, branches, &RootSettings::default())?;
    let e = config
        .experiment
        .as_ref()
        .ok_or_else(|| anyhow!("missing [experiment]"))?;
    use analysis::check::{FORCE, Range, magnitude_within, within};
    let (force, t_on, t_end) = if absorber {
        (
            e.absorber.force_amplitude,
            e.absorber.switch_on,
            e.absorber.duration,
        )
    } else {
        (e.sdof.step_force, e.sdof.switch_on, e.sdof.duration)
    };
    let force = magnitude_within("force", cmd.force.unwrap_or(force), FORCE)?;
    let t_on = within("t-on", cmd.t_on.unwrap_or(t_on), Range { lo: 0.0, hi: 1e9 })?;
    let t_end = within(
        "t-end",
        cmd.t_end.unwrap_or(t_end),
        Range { lo: 0.0, hi: 1e9 },
    )?;
    let experiment = Experiment {
        scenario: if absorber {
            Scenario::Absorber
        } else {
            Scenario::Sdof
        },
        force,
        t_on,
        t_end,
        primary: config.primary,
    };
    let mut settings = cmd.integration();
    let (run, sampled) = if cmd.sampled {
        // the controller's period and velocity estimate, as for the paper's law
        let (period, velocity) = cmd.controller(config)?;
        let sampling = LawSampling {
            period,
            velocity,
            latency: cmd.latency,
        };
        let pair = sampled_law_pair(&plant, &d.law, wd, &sampling)?;
        let run = sampled_law_experiment(&plant, &d.law, &sampling, &experiment)?;
        (run, Some((sampling, pair)))
    } else {
        // the law tuned on the absorber (the [plant]) at wd, the primary forced at wd
        if absorber && config.primary.is_none() {
            anyhow::bail!("missing [primary] (Table II) in the parameter file");
        }
        let run = d.law.run_experiment(&plant, wd, &experiment, &settings)?;
        // the step the run took (the summary reports it)
        settings.dt = d.law.simulation_step(settings.dt);
        (run, None)
    };
    let (t_on, t_end) = (run.t_on, run.t_end);
    let path = cmd.out.clone().unwrap_or_else(|| {
        let scenario = if absorber { "absorber" } else { "sdof" };
        PathBuf::from(format!("out/{scenario}_{}.csv", law.name()))
    });
    crate::tables::write_run(&path, &run)?;
    let o = run.oscillation;
    if cmd.json {
        let summary = LawSummary {
            design: &d,
            force,
            t_on,
            t_end,
            integration: sampled.is_none().then_some(settings),
            sampled: sampled.map(|(s, _)| s),
            sampled_pair: sampled.map(|(_, p)| p),
            outcome: Outcome::of(&run, &path),
        };
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(());
    }
    println!(
        "{} with the {} law (g = {}, tau = {} s, design {}), {}",
        if absorber {
            "absorber (the primary's displacement below)"
        } else {
            "sdof"
        },
        law.name(),
        sig(d.law.g, 10),
        sig(d.law.tau, 10),
        d.status.name(),
        match sampled {
            Some((s, p)) => format!(
                "sampled at {} Hz ({} samples of delay): the implemented pair grows at {} per s",
                sig(1.0 / s.period, 6),
                p.delay_samples,
                sig(p.growth_rate, 3)
            ),
            None => format!("dt = {} s", sig(settings.dt, 8)),
        }
    );
    match o {
        Some(o) => println!(
            "{} samples; over [{}, {}] s: peak {} m, frequency {} rad/s, envelope growth {} per s",
            run.rows.len(),
            sig(run.window[0], 6),
            sig(run.window[1], 6),
            sig(o.amplitude, 10),
            sig(o.omega, 10),
            sig(o.growth_rate, 3)
        ),
        None => println!(
            "{} samples; no oscillation over [{}, {}] s",
            run.rows.len(),
            sig(run.window[0], 6),
            sig(run.window[1], 6)
        ),
    }
    println!("written: {}", path.display());
    Ok(())
}

/// `drtk simulate --tds`: a retarded or neutral matrix system from a constant history (its
/// derivative zero before t = 0).
fn run_tds(cmd: &SimulateCommand, path: &Path) -> anyhow::Result<()> {
    use analysis::simulate::{Phase, Signal, simulate_from};
    let tds = crate::io::read_system(path)?;
    let n = tds.dimension();
    let x0 = parse_history(cmd.history.as_deref().unwrap_or_default(), n)?;
    let t_end = cmd.t_end.unwrap_or_default();
    analysis::check::within("t-end", t_end, analysis::check::Range { lo: 0.0, hi: 1e9 })?;
    let settings = cmd.integration();
    let phase = Phase::of(tds, t_end, Signal::Zero);
    let history = |_t: f64| (x0.clone(), vec![0.0; n]);
    let traj = simulate_from(&[phase], &history, &settings)?;
    let columns: Vec<String> = std::iter::once("t".to_string())
        .chain((1..=n).map(|i| format!("x{i}")))
        .collect();
    let mut w = crate::output::csv_writer();
    w.write_record(&columns)?;
    // every sample is finite: simulate_from stops at the first that is not (Diverged)
    for (t, y) in traj.t.iter().zip(&traj.y) {
        w.write_record(std::iter::once(t).chain(y.iter()).map(|v| v.to_string()))?;
    }
    let out = cmd
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/tds.csv"));
    crate::output::finish_csv(&out, w)?;
    println!("{}: {} samples of {n} states", path.display(), traj.t.len());
    println!("written: {}", out.display());
    Ok(())
}

/// Runs `drtk simulate`.
pub fn run(cmd: &SimulateCommand) -> anyhow::Result<()> {
    if let Some(path) = &cmd.tds {
        return run_tds(cmd, path);
    }
    let config = cmd.design.config_or(Config::paper)?;
    let file_law = config.design.as_ref().and_then(|d| d.law);
    match cmd.law.or(file_law) {
        Some(law @ (LawArg::Acceleration | LawArg::Distributed)) => {
            return run_law(cmd, &config, law);
        }
        Some(LawArg::Position) => {
            anyhow::bail!("--law position is a structure law: drtk design --structure")
        }
        _ if cmd.window.is_some() => {
            anyhow::bail!("--window belongs to --law distributed")
        }
        _ => {}
    }
    let (config, inp) = cmd.inputs()?;
    if cmd.sampled {
        return run_sampled(cmd, &config, &inp);
    }
    let settings = cmd.integration();
    let r = run_experiment(&inp.design, &inp.experiment(cmd.scenario()), &settings)?;
    let name = cmd.scenario().name();
    let path = cmd
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/{name}.csv")));
    crate::tables::write_run(&path, &r)?;
    if cmd.json {
        let summary = Summary {
            integration: Some(settings),
            ..Summary::new(cmd, &inp, &r, &path)
        };
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(());
    }
    match r.oscillation {
        Some(o) => println!(
            "{name}: {} samples; over [{}, {}] s (the last 40 %, after any switch-on): peak {} m, frequency {} rad/s, envelope growth {} per s",
            r.rows.len(),
            sig(r.window[0], 6),
            sig(r.window[1], 6),
            sig(o.amplitude, 10),
            sig(o.omega, 10),
            sig(o.growth_rate, 3)
        ),
        None => println!(
            "{name}: {} samples; no oscillation over [{}, {}] s (the last 40 %, after any switch-on)",
            r.rows.len(),
            sig(r.window[0], 6),
            sig(r.window[1], 6)
        ),
    }
    println!("written: {}", path.display());
    Ok(())
}
