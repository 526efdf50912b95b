//! `drtk sensitivity`: how the designed root moves with parameter errors, first order and
//! exactly (Monte Carlo, worst case), and how the sampled implementation detunes it.

use crate::config::Config;
use crate::config::LawArg;
use crate::inputs::DesignArgs;
use crate::report::{Table, sig};
use analysis::design::Design;
use analysis::parameter::Parameter;
use analysis::plant::Plant;
use analysis::roots::RootSettings;
use analysis::sampled::VelocityEstimate;
use analysis::sensitivity::implementation::{
    ImplementationEffect, ImplementationGrid, implementation_effects,
};
use analysis::sensitivity::{
    AbsorberForcing, ErrorDistribution, MAX_SAMPLES, MonteCarlo, MonteCarloSettings, Quantiles,
    RootSensitivity, WorstCase, WorstCaseSettings, check_parameter, monte_carlo,
    root_sensitivities, worst_case,
};
use anyhow::{anyhow, bail};
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// `drtk sensitivity` flags.
#[derive(Debug, Clone, Args)]
pub struct SensitivityCommand {
    #[command(flatten)]
    design: DesignArgs,
    /// Study another DR law: acceleration or distributed (with --window), designed at wd as
    /// `drtk design --law` does: the pair's sensitivities to m, c, k, g, tau (and the window)
    /// and, with --monte-carlo N, uniform errors of --percent on all of them at once.
    #[arg(long, value_enum)]
    law: Option<crate::config::LawArg>,
    /// The distributed law's averaging window T, s.
    #[arg(long, allow_negative_numbers = true, requires = "law")]
    window: Option<f64>,
    /// Half-width of the uniform errors of a law's Monte Carlo, percent (default 1).
    #[arg(long, allow_negative_numbers = true, requires = "law")]
    percent: Option<f64>,
    /// Monte Carlo of N perturbed designs (errors from --errors), each re-solved exactly.
    #[arg(long, value_name = "N")]
    monte_carlo: Option<usize>,
    /// Parameter errors in percent: `m=1%,k=2%` (normal, standard deviation 1 % and 2 % in a
    /// Monte Carlo; half-widths of the box for --worst-case), or per parameter
    /// `m=uniform:1%`, `k=normal:2%`.
    #[arg(long, value_name = "LIST")]
    errors: Option<String>,
    /// Seed of the Monte Carlo (same seed, same samples, whatever the thread count).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Also the primary's residual amplitude at wd in the absorber set-up (primary from
    /// --primary or the config's [primary]; force from --force, the config or 1 N).
    #[arg(long)]
    absorber: bool,
    /// The primary structure for --absorber: `m,c,k` (SI units).
    #[arg(long, value_name = "M,C,K")]
    primary: Option<String>,
    /// Force amplitude for --absorber, N.
    #[arg(long)]
    force: Option<f64>,
    /// The worst growth rate and frequency shift over the box of --errors.
    #[arg(long)]
    worst_case: bool,
    /// Sampled-data implementations: `fs=1000,fc=100,latency=0`; each key takes a list
    /// separated by `/` (`fs=500/1000/2000,fc=50/100/none/exact`): every combination.
    /// `fc=none` is the plain backward difference, `fc=exact` the exact velocity (or
    /// `velocity=filter|difference|exact`, as for `drtk map --sampled`). Repeatable.
    #[arg(long, value_name = "SETTINGS")]
    sampled: Vec<String>,
    /// Print JSON (every computed part in one object) instead of tables.
    #[arg(long)]
    json: bool,
    /// Also write the results as files into DIR: sensitivity.csv, monte_carlo.csv (one row per
    /// sample) and monte_carlo.json (summary), worst_case.json, sampled.csv.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Parses `--errors`: `name=P%` with `default` distribution, or `name=uniform:P%` /
/// `name=normal:P%`.
pub fn parse_errors(
    text: &str,
    default: fn(f64) -> ErrorDistribution,
) -> anyhow::Result<Vec<(Parameter, ErrorDistribution)>> {
    let mut out = Vec::new();
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| anyhow!("--errors: '{item}' is not name=percent (e.g. m=1%)"))?;
        let name: Parameter = name.trim().parse().map_err(|e| anyhow!("--errors: {e}"))?;
        check_parameter(name).map_err(|e| anyhow!("--errors: {e}"))?;
        let value = value.trim();
        let (make, inner): (fn(f64) -> ErrorDistribution, &str) =
            if let Some(v) = value.strip_prefix("uniform:") {
                (|p| ErrorDistribution::Uniform { percent: p }, v)
            } else if let Some(v) = value.strip_prefix("normal:") {
                (|p| ErrorDistribution::Normal { percent: p }, v)
            } else {
                (default, value)
            };
        let number = inner.trim().strip_suffix('%').unwrap_or(inner.trim());
        let percent: f64 = number
            .parse()
            .map_err(|_| anyhow!("--errors: '{inner}' in '{item}' is not a percentage"))?;
        if !(percent.is_finite() && percent >= 0.0) {
            bail!("--errors: {name} = {percent} %: must be a finite number >= 0");
        }
        out.push((name, make(percent)));
    }
    if out.is_empty() {
        bail!("--errors: no parameter given (e.g. --errors m=1%,k=2%)");
    }
    Ok(out)
}

/// Parses one `--sampled` value into the grid of implementations it lists
/// ([`crate::implementation`]; the plain backward difference when no estimate is named).
pub fn parse_sampled(text: &str) -> anyhow::Result<ImplementationGrid> {
    crate::implementation::parse(text, VelocityEstimate::Difference)
}

fn parse_plant(text: &str) -> anyhow::Result<Plant> {
    let v: Vec<f64> = text
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow!("--primary '{text}': expected three numbers m,c,k"))?;
    let [m, c, k] = v.as_slice() else {
        bail!("--primary '{text}': expected three numbers m,c,k");
    };
    Plant::new(*m, *c, *k).map_err(|e| anyhow!("--primary: {e}"))
}

/// Everything `drtk sensitivity` computed, as its JSON output.
#[derive(serde::Serialize)]
struct Output<'a> {
    wd: f64,
    sensitivities: &'a [RootSensitivity],
    #[serde(skip_serializing_if = "Option::is_none")]
    monte_carlo: Option<MonteCarloSummary<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    worst_case: Option<&'a WorstCase>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sampled: Option<&'a [ImplementationEffect]>,
}

/// The Monte Carlo result without its samples (those go to monte_carlo.csv).
#[derive(serde::Serialize)]
struct MonteCarloSummary<'a> {
    seed: u64,
    errors: &'a [(Parameter, ErrorDistribution)],
    samples: usize,
    failed: usize,
    growth_rate: Option<Quantiles>,
    frequency: Option<Quantiles>,
    decay_margin: Option<Quantiles>,
    probability_of_growth: f64,
    probability_other_unstable: f64,
    residual_amplitude: Option<Quantiles>,
    primary_alone_amplitude: Option<f64>,
    probability_coupled_stable: Option<f64>,
    nominal_decay_margin: Option<f64>,
}

impl<'a> MonteCarloSummary<'a> {
    fn of(mc: &'a MonteCarlo, settings: &'a MonteCarloSettings) -> Self {
        Self {
            seed: settings.seed,
            errors: &settings.errors,
            samples: mc.samples,
            failed: mc.failed,
            growth_rate: mc.growth_rate,
            frequency: mc.frequency,
            decay_margin: mc.decay_margin,
            probability_of_growth: mc.probability_of_growth,
            probability_other_unstable: mc.probability_other_unstable,
            residual_amplitude: mc.residual_amplitude,
            primary_alone_amplitude: mc.primary_alone_amplitude,
            probability_coupled_stable: mc.probability_coupled_stable,
            nominal_decay_margin: mc.nominal_decay_margin,
        }
    }
}

/// Runs `drtk sensitivity`.
/// Runs `drtk sensitivity`; returns false when every Monte Carlo sample failed (nothing to
/// report but the reason).
pub fn run(cmd: &SensitivityCommand) -> anyhow::Result<bool> {
    let config = cmd.design.config_or(Config::default)?;
    let file_law = config.design.as_ref().and_then(|d| d.law);
    match cmd.law.or(file_law) {
        Some(law @ (LawArg::Acceleration | LawArg::Distributed)) => {
            return run_law(cmd, &config, law);
        }
        Some(LawArg::Position) => {
            bail!("--law position is a structure law: drtk design --structure")
        }
        _ => {}
    }
    let designs = cmd.design.designs_in(&config)?;
    let [d] = designs.as_slice() else {
        bail!("drtk sensitivity takes a single design: give one --wd");
    };
    let rows = root_sensitivities(d);
    let needs_errors = cmd.monte_carlo.is_some() || cmd.worst_case;
    if cmd.errors.is_some() && !needs_errors {
        bail!("--errors is used by --monte-carlo N and --worst-case: give one of them");
    }
    if cmd.absorber && cmd.monte_carlo.is_none() {
        bail!("--absorber adds the residual amplitude to a Monte Carlo: give --monte-carlo N");
    }
    let errors = match (&cmd.errors, needs_errors) {
        (Some(text), _) => parse_errors(text, |p| ErrorDistribution::Normal { percent: p })?,
        (None, true) => bail!("--monte-carlo and --worst-case need --errors (e.g. m=1%,k=2%)"),
        (None, false) => Vec::new(),
    };
    let mc = match cmd.monte_carlo {
        Some(n) if !(1..=MAX_SAMPLES).contains(&n) => {
            bail!(
                "--monte-carlo = {n}: must be in [1, {MAX_SAMPLES}] (every sample is kept; larger studies belong to `drtk sweep`)"
            )
        }
        Some(n) => {
            let mut settings = MonteCarloSettings::new(n, errors.clone());
            settings.seed = cmd.seed;
            if cmd.absorber {
                settings.absorber = Some(absorber_forcing(cmd, d)?);
            }
            let result = monte_carlo(d, &settings)?;
            Some((settings, result))
        }
        None => None,
    };
    // every sample failed: the statistics are empty; the run says why and exits 1
    let all_failed = mc.as_ref().and_then(|(_, r)| {
        (r.failed == r.samples).then(|| {
            let first = r
                .sample
                .first()
                .map_or("no samples".to_string(), |s| s.status.to_string());
            format!(
                "{} of {} samples are not verified (first: {first})",
                r.failed, r.samples
            )
        })
    });
    let wc = if cmd.worst_case {
        let bounds = errors.iter().map(|(n, e)| (*n, e.percent())).collect();
        Some(worst_case(d, &WorstCaseSettings::new(bounds))?)
    } else {
        None
    };
    let mut sampled = Vec::new();
    for text in &cmd.sampled {
        sampled.extend(implementation_effects(d, &parse_sampled(text)?)?);
    }
    if let Some(dir) = &cmd.out {
        write_files(dir, &rows, mc.as_ref(), wc.as_ref(), &sampled)?;
    }
    if cmd.json {
        let out = Output {
            wd: d.wd,
            sensitivities: &rows,
            monte_carlo: mc.as_ref().map(|(s, r)| MonteCarloSummary::of(r, s)),
            worst_case: wc.as_ref(),
            sampled: (!cmd.sampled.is_empty()).then_some(sampled.as_slice()),
        };
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(all_failed.is_none());
    }
    print_sensitivities(d, &rows);
    if let Some((settings, result)) = &mc {
        print_monte_carlo(settings, result);
    }
    if let Some(wc) = &wc {
        print_worst_case(wc);
    }
    if !sampled.is_empty() {
        print_sampled(d, &sampled);
    }
    if let Some(dir) = &cmd.out {
        println!("\nfiles written to {}", dir.display());
    }
    if let Some(why) = &all_failed {
        eprintln!("drtk: every Monte Carlo sample failed: {why}");
    }
    Ok(all_failed.is_none())
}

fn absorber_forcing(cmd: &SensitivityCommand, d: &Design) -> anyhow::Result<AbsorberForcing> {
    let config = match &cmd.design.config {
        Some(path) => Config::load(path)?,
        None => Config::default(),
    };
    let primary = match &cmd.primary {
        Some(text) => parse_plant(text)?,
        None => config.primary.ok_or_else(|| {
            anyhow!(
                "--absorber needs the primary structure: --primary m,c,k or [primary] in --config"
            )
        })?,
    };
    let force = cmd
        .force
        .or(config.experiment.map(|e| e.absorber.force_amplitude))
        .unwrap_or(1.0);
    Ok(AbsorberForcing {
        primary,
        force,
        omega: d.wd,
    })
}

fn print_sensitivities(d: &Design, rows: &[RootSensitivity]) {
    println!(
        "First-order motion of the designed root s* = i {} (gains fixed, one parameter in error)\n",
        d.wd
    );
    let mut t = Table::new(&[
        "parameter",
        "value",
        "d Re s*/dp",
        "d Im s*/dp",
        "growth per +1 % (1/s)",
        "frequency shift per +1 % (rad/s)",
    ])
    .right(&[1, 2, 3, 4, 5]);
    for r in rows {
        t.row(vec![
            r.parameter.to_string(),
            sig(r.value, 8),
            sig(r.d_re, 5),
            sig(r.d_im, 5),
            sig(r.d_re_per_percent, 4),
            sig(r.d_im_per_percent, 4),
        ]);
    }
    print!("{}", t.render());
}

fn describe(errors: &[(Parameter, ErrorDistribution)]) -> String {
    errors
        .iter()
        .map(|(n, e)| match e {
            ErrorDistribution::Uniform { percent } => format!("{n} uniform +-{percent} %"),
            ErrorDistribution::Normal { percent } => format!("{n} normal sd {percent} %"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn print_monte_carlo(settings: &MonteCarloSettings, mc: &MonteCarlo) {
    println!(
        "\nMonte Carlo: {} samples (seed {}), errors {}; {} not verified\n",
        mc.samples,
        settings.seed,
        describe(&settings.errors),
        mc.failed
    );
    let mut t = Table::new(&[
        "quantity", "min", "5 %", "median", "95 %", "max", "mean", "sd",
    ])
    .right(&[1, 2, 3, 4, 5, 6, 7]);
    let mut add = |name: &str, q: &Option<Quantiles>| {
        if let Some(q) = q {
            t.row(
                std::iter::once(name.to_string())
                    .chain([q.min, q.p05, q.p50, q.p95, q.max, q.mean, q.sd].map(|x| sig(x, 4)))
                    .collect(),
            );
        }
    };
    add("growth rate (1/s)", &mc.growth_rate);
    add("frequency (rad/s)", &mc.frequency);
    add("decay margin (1/s)", &mc.decay_margin);
    add("residual amplitude (m)", &mc.residual_amplitude);
    print!("{}", t.render());
    println!(
        "probability of growth {}; other roots unstable {}",
        sig(mc.probability_of_growth, 4),
        sig(mc.probability_other_unstable, 4)
    );
    if let (Some(alone), Some(p)) = (mc.primary_alone_amplitude, mc.probability_coupled_stable) {
        println!(
            "absorber: primary alone {} m; coupled loop stable in {} of the samples",
            sig(alone, 4),
            sig(p, 4)
        );
    }
}

fn print_worst_case(wc: &WorstCase) {
    println!(
        "\nWorst case over the box ({} vertices checked, {} without a verified root, then local ascent)\n",
        wc.vertices, wc.failed_vertices
    );
    let mut t = Table::new(&[
        "objective",
        "worst value",
        "first-order estimate",
        "growth rate (1/s)",
        "frequency (rad/s)",
        "stable",
        "errors (%)",
    ])
    .right(&[1, 2, 3, 4]);
    for (name, e) in [
        ("growth rate (1/s)", &wc.growth),
        ("|frequency - wd| (rad/s)", &wc.frequency_shift),
    ] {
        let errors = e
            .errors
            .iter()
            .map(|(n, v)| format!("{n} {:+}", sig(*v, 4)))
            .collect::<Vec<_>>()
            .join(" ");
        t.row(vec![
            name.into(),
            sig(e.value, 4),
            sig(e.linear_estimate, 4),
            sig(e.growth_rate, 4),
            sig(e.frequency, 7),
            e.response
                .as_ref()
                .map_or("unverified".into(), |r| r.stable.to_string()),
            format!("{errors}{}", if e.at_vertex { " (vertex)" } else { "" }),
        ]);
    }
    print!("{}", t.render());
}

fn print_sampled(d: &Design, rows: &[ImplementationEffect]) {
    println!(
        "\nSampled-data implementation of wd = {}: growth rate of the implemented oscillation\n",
        d.wd
    );
    let mut t = Table::new(&[
        "fs (Hz)",
        "velocity",
        "latency",
        "growth (1/s)",
        "lag model (1/s)",
        "lag pos (ms)",
        "lag vel (ms)",
        "compensated g1",
        "compensated g2",
        "growth after",
        "status",
    ])
    .right(&[0, 2, 3, 4, 5, 6, 7, 8, 9]);
    let o = |x: Option<f64>, n: usize| x.map_or("-".into(), |x| sig(x, n));
    for r in rows {
        t.row(vec![
            sig(r.fs_hz, 6),
            match r.cutoff_hz {
                Some(fc) => format!("filter {fc} Hz"),
                None => r.velocity.clone(),
            },
            r.latency.to_string(),
            o(r.growth_rate, 3),
            o(r.predicted_growth_rate, 3),
            o(r.delay_position.map(|d| 1e3 * d), 3),
            o(r.delay_velocity.map(|d| 1e3 * d), 3),
            o(r.compensated_g1, 8),
            o(r.compensated_g2, 8),
            o(r.compensated_growth_rate, 2),
            r.status.to_string(),
        ]);
    }
    print!("{}", t.render());
}

fn write_files(
    dir: &Path,
    rows: &[RootSensitivity],
    mc: Option<&(MonteCarloSettings, MonteCarlo)>,
    wc: Option<&WorstCase>,
    sampled: &[ImplementationEffect],
) -> anyhow::Result<()> {
    use crate::output::{csv_writer, finish_csv, write_file};
    let mut w = csv_writer();
    for r in rows {
        w.serialize(r)?;
    }
    finish_csv(&dir.join("sensitivity.csv"), w)?;
    if let Some((settings, result)) = mc {
        let mut w = csv_writer();
        let mut header: Vec<String> = vec!["index".into()];
        header.extend(
            settings
                .errors
                .iter()
                .map(|(n, _)| format!("error_{n}_percent")),
        );
        header.extend(
            [
                "growth_rate",
                "frequency",
                "decay_margin",
                "rhp_count",
                "stable",
                "status",
                "residual_amplitude",
                "coupled_stable",
            ]
            .map(String::from),
        );
        w.write_record(&header)?;
        let opt = |x: Option<String>| x.unwrap_or_default();
        for s in &result.sample {
            let mut rec: Vec<String> = vec![s.index.to_string()];
            rec.extend(s.errors.iter().map(|e| format!("{e:e}")));
            let r = s.response.as_ref();
            rec.push(opt(r.map(|r| format!("{:e}", r.growth_rate))));
            rec.push(opt(r.map(|r| format!("{:e}", r.frequency))));
            rec.push(opt(r
                .and_then(|r| r.decay_margin)
                .map(|m| format!("{m:e}"))));
            rec.push(opt(r.map(|r| r.rhp_count.to_string())));
            rec.push(opt(r.map(|r| r.stable.to_string())));
            rec.push(s.status.to_string());
            rec.push(opt(s.residual_amplitude.map(|a| format!("{a:e}"))));
            rec.push(opt(s.coupled_stable.map(|b| b.to_string())));
            w.write_record(&rec)?;
        }
        finish_csv(&dir.join("monte_carlo.csv"), w)?;
        let summary = serde_json::to_vec_pretty(&MonteCarloSummary::of(result, settings))?;
        write_file(&dir.join("monte_carlo.json"), &summary)?;
    }
    if let Some(wc) = wc {
        write_file(
            &dir.join("worst_case.json"),
            &serde_json::to_vec_pretty(wc)?,
        )?;
    }
    if !sampled.is_empty() {
        let mut w = csv_writer();
        for r in sampled {
            w.serialize(r)?;
        }
        finish_csv(&dir.join("sampled.csv"), w)?;
    }
    Ok(())
}

/// What `drtk sensitivity --law ... --json` prints.
#[derive(Serialize)]
struct LawOutput<'a> {
    design: &'a analysis::laws::LawDesign,
    /// The certified root the sensitivities are taken at (the designed pair).
    root: [f64; 2],
    sensitivities: Vec<analysis::laws::LawSensitivity>,
    monte_carlo: Option<analysis::laws::LawMonteCarlo>,
}

/// `drtk sensitivity --law acceleration|distributed`: the law's design, its pair's first-order
/// sensitivities and, with `--monte-carlo N`, uniform errors on every parameter at once.
fn run_law(
    cmd: &SensitivityCommand,
    config: &crate::config::Config,
    law: LawArg,
) -> anyhow::Result<bool> {
    use analysis::laws::{
        LawMonteCarloSettings, design_law, law_monte_carlo, law_sensitivities, root_near_pair,
    };
    let a = &cmd.design;
    let spec = a.law_spec(config, law, cmd.window)?;
    if cmd.errors.is_some() || cmd.worst_case || cmd.absorber || !cmd.sampled.is_empty() {
        bail!(
            "--errors, --worst-case, --absorber and --sampled belong to the position-velocity law; with --law give --monte-carlo N and --percent P"
        );
    }
    let file = config.design.clone().unwrap_or_default();
    let plant = a.plant_in(config)?;
    let wds = a.frequencies_in(config)?;
    let [wd] = wds.as_slice() else {
        bail!("drtk sensitivity takes a single design: give one --wd");
    };
    let settings = RootSettings::default();
    let branches = file
        .branches
        .unwrap_or(analysis::absorption::DEFAULT_BRANCHES);
    let d = design_law(&plant, spec, *wd, branches, &settings)?;
    let root = root_near_pair(&plant, &d.law, *wd, &settings)?
        .ok_or_else(|| anyhow::anyhow!("the designed pair could not be certified"))?;
    let sensitivities = law_sensitivities(&plant, &d.law, root.s())?;
    let mc = cmd
        .monte_carlo
        .map(|samples| {
            law_monte_carlo(
                &plant,
                &d.law,
                *wd,
                &LawMonteCarloSettings {
                    samples,
                    percent: cmd.percent.unwrap_or(1.0),
                    seed: cmd.seed,
                    roots: settings.clone(),
                },
            )
        })
        .transpose()?;
    if cmd.json {
        let out = LawOutput {
            design: &d,
            root: [root.re, root.im],
            sensitivities,
            monte_carlo: mc.clone(),
        };
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "The {} law at wd = {} rad/s: g = {}, tau = {} s (design {}); the pair at {} + {}i",
            law.name(),
            wd,
            sig(d.law.g, 10),
            sig(d.law.tau, 10),
            d.status.name(),
            sig(root.re, 3),
            sig(root.im, 10)
        );
        let mut t = Table::new(&[
            "parameter",
            "value",
            "d Re s per 1 % (1/s)",
            "d Im s per 1 % (rad/s)",
        ])
        .right(&[1, 2, 3]);
        for x in &sensitivities {
            t.row(vec![
                x.parameter.name().into(),
                sig(x.value, 8),
                sig(x.growth_per_percent, 4),
                sig(x.frequency_per_percent, 4),
            ]);
        }
        print!("\n{}", t.render());
        if let Some(mc) = &mc {
            println!(
                "\nMonte Carlo, {} samples, every parameter uniform within {} %: {} failed, {} not strongly stable; growth {}; probability of growth {}",
                mc.samples,
                cmd.percent.unwrap_or(1.0),
                mc.failed,
                mc.not_strongly_stable,
                mc.growth_rate.map_or("-".into(), |q| format!(
                    "5 % {} / median {} / 95 % {} per s",
                    sig(q.p05, 3),
                    sig(q.p50, 3),
                    sig(q.p95, 3)
                )),
                sig(mc.probability_of_growth, 3)
            );
        }
    }
    Ok(d.status == analysis::laws::LawDesignStatus::Verified
        && mc.is_none_or(|m| m.failed == 0 && m.growth_rate.is_some()))
}
