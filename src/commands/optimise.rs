//! `drtk optimise`: the spectral abscissa, the decay margin or the H-infinity norm of a file's
//! system minimised over named parameters, every accepted iterate certified
//! (`docs/theory.md` section 18).

use crate::family::{
    Binding, FileKind, QpFamily, StructureFamily, StructureTemplate, TdsFamily, file_kind,
    parse_setting,
};
use crate::report::{Table, sig};
use analysis::chart::Family;
use analysis::hinf::{HinfSettings, IoSystem};
use analysis::optimise::{
    ControllerOptimum, HinfObjective, Objective, OptimiseSettings, Optimum, OptimumStatus,
    Parameter, optimise, optimise_controller, optimise_spectrum,
};
use analysis::quasipoly::Layout;
use analysis::roots::RootSettings;
use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What `drtk optimise` minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveArg {
    /// The spectral abscissa (largest real part of a root).
    Abscissa,
    /// The largest real part of the roots other than the pair at +-i wd (--wd), which the
    /// family must keep (points where i wd is not a root are rejected).
    DecayMargin,
    /// The H-infinity norm of an input-output file (or a --tds file with --output).
    Hinf,
}

/// `drtk optimise` flags.
#[derive(Debug, Clone, Args)]
pub struct OptimiseCommand {
    /// A quasipolynomial file (`roots --qp`), a matrix-system file (`roots --tds`), a
    /// structure file (`design --structure`) or, for --objective hinf, an input-output file
    /// (`drtk hinf`), with placeholders for the parameters.
    file: PathBuf,
    /// A parameter, its range and optionally the first start: a placeholder of the file
    /// (`g` for `{g}`), a delay by index (`tau[1]`) or a structure's law parameter
    /// (repeatable).
    /// With --order: `K[i,j]=LO:HI[:START]` frees that entry of the controller (the others held
    /// at 0); without any, every entry is free in --gain-range from 0.
    #[arg(
        long = "param",
        value_name = "NAME=LO:HI[:START]",
        allow_hyphen_values = true
    )]
    params: Vec<String>,
    /// Design a controller of order NC for an input-output file (`drtk hinf`'s form, or a
    /// `roots --tds` file with --output): `u = K y` for 0, else `xc' = Ac xc + Bc y`,
    /// `u = Cc xc + Dc y` with `K = [[Dc, Cc], [Bc, Ac]]`; the spectral abscissa of the closed
    /// loop is minimised over K's entries `K[i,j]`.
    #[arg(long, value_name = "NC")]
    order: Option<usize>,
    /// With --order: the range of every free entry of K.
    #[arg(
        long,
        value_name = "LO:HI",
        default_value = "-10:10",
        allow_hyphen_values = true
    )]
    gain_range: String,
    /// What is minimised.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Abscissa)]
    objective: ObjectiveArg,
    /// The designed frequency of --objective decay-margin, rad per time unit.
    #[arg(long, value_name = "W")]
    wd: Option<f64>,
    /// For --objective hinf on a `roots --tds` file: the states observed (comma-separated).
    #[arg(long, value_name = "K,..", value_delimiter = ',')]
    output: Vec<usize>,
    /// With --output: without the file's feedback terms.
    #[arg(long, requires = "output")]
    passive: bool,
    /// Starts: the given point (or the box's middle), then random points of the box.
    #[arg(long, default_value_t = OptimiseSettings::default().starts)]
    starts: usize,
    /// Seed of the random starts and samples.
    #[arg(long, default_value_t = OptimiseSettings::default().seed)]
    seed: u64,
    /// Objective evaluations per start (each a certified spectrum).
    #[arg(long, default_value_t = OptimiseSettings::default().max_evaluations)]
    max_evaluations: usize,
    /// Stationarity tolerance: converged when the shortest convex combination of the gradients
    /// sampled within the last radius is at most this long (objective units per half-range of
    /// each parameter).
    #[arg(long, default_value_t = OptimiseSettings::default().tolerance)]
    tolerance: f64,
    /// The lowest floor of each spectrum: a point with no root above it is rejected.
    #[arg(long, default_value_t = -1e4, allow_negative_numbers = true)]
    sigma_min: f64,
    /// A value for another placeholder of the file (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    /// Read a quasipolynomial's rows in QPmR's layout.
    #[arg(long)]
    qpmr_layout: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Write DIR/optimum.json, DIR/history.csv (every accepted iterate of every start) and
    /// DIR/spectrum.csv (the optimum's certified roots), which `drtk figures` draws.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// `NAME=LO:HI[:START]`.
pub fn parse_param(text: &str) -> anyhow::Result<Parameter> {
    let usage = || format!("--param '{text}': expected NAME=LO:HI or NAME=LO:HI:START");
    let (name, range) = text.split_once('=').with_context(usage)?;
    let parts: Vec<&str> = range.split(':').collect();
    if !(2..=3).contains(&parts.len()) || name.trim().is_empty() {
        bail!(usage());
    }
    let num = |s: &str| -> anyhow::Result<f64> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .with_context(|| format!("--param '{text}': '{s}' is not a finite number"))
    };
    let p = Parameter::new(
        name.trim(),
        num(parts[0])?,
        num(parts[1])?,
        parts.get(2).map(|s| num(s)).transpose()?,
    );
    p.validate()?;
    Ok(p)
}

/// The optimum with what was minimised, as printed and saved.
#[derive(Debug, Serialize)]
struct Report<'a> {
    objective: ObjectiveArg,
    #[serde(skip_serializing_if = "Option::is_none")]
    wd: Option<f64>,
    /// With --order: the controller at the optimum.
    #[serde(skip_serializing_if = "Option::is_none")]
    controller: Option<ControllerReport>,
    #[serde(flatten)]
    optimum: &'a Optimum,
}

/// The designed controller: its order and `K = [[Dc, Cc], [Bc, Ac]]` row by row.
#[derive(Debug, Serialize)]
struct ControllerReport {
    order: usize,
    #[serde(rename = "K")]
    k: Vec<Vec<f64>>,
}

/// Runs `drtk optimise`; returns whether the best start converged (its value is certified
/// either way).
pub fn run(cmd: &OptimiseCommand) -> anyhow::Result<bool> {
    let params = cmd
        .params
        .iter()
        .map(|p| parse_param(p))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let settings = OptimiseSettings {
        starts: cmd.starts,
        seed: cmd.seed,
        max_evaluations: cmd.max_evaluations,
        tolerance: cmd.tolerance,
        ..OptimiseSettings::default()
    };
    settings.validate()?;
    analysis::optimise::check_floor(cmd.sigma_min)
        .map_err(|e| anyhow::anyhow!("--sigma-min: {e}"))?;
    match (cmd.objective, cmd.wd) {
        (ObjectiveArg::DecayMargin, None) => bail!("--objective decay-margin needs --wd W"),
        (ObjectiveArg::DecayMargin, Some(w)) => {
            analysis::check::within("wd", w, analysis::check::FREQUENCY)?;
        }
        (_, Some(_)) => bail!("--wd belongs to --objective decay-margin"),
        _ => {}
    }
    if cmd.objective != ObjectiveArg::Hinf && cmd.order.is_none() && !cmd.output.is_empty() {
        bail!("--output belongs to --objective hinf or --order");
    }
    let fixed = cmd
        .set
        .iter()
        .map(|s| parse_setting(s))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mut controller = None;
    let names: Vec<String> = params.iter().map(|p| p.name.clone()).collect();
    let optimum = if let Some(order) = cmd.order {
        let designed = run_controller(cmd, order, &params, &fixed, &settings)?;
        controller = Some(ControllerReport {
            order: designed.order,
            k: designed.k,
        });
        designed.optimum
    } else if params.is_empty() {
        bail!("--param: give at least one parameter (NAME=LO:HI[:START])");
    } else if cmd.objective == ObjectiveArg::Hinf {
        let (template, text) = io_template(cmd)?;
        for n in &names {
            if !text.contains(&format!("{{{n}}}")) && !text.contains(&format!("{{-{n}}}")) {
                bail!("--param {n}: not a placeholder of {}", cmd.file.display());
            }
        }
        let system = |p: &[f64]| -> Result<IoSystem, String> {
            let mut values: Vec<(&str, f64)> =
                fixed.iter().map(|(n, v)| (n.as_str(), *v)).collect();
            values.extend(names.iter().map(String::as_str).zip(p.iter().copied()));
            template.system(&values)
        };
        let objective = HinfObjective {
            system: &system,
            spans: params.iter().map(|p| p.hi - p.lo).collect(),
            settings: HinfSettings {
                sigma_min: cmd.sigma_min,
                rtol: 1e-7,
                roots: serial_roots(),
                ..HinfSettings::default()
            },
            constraint: None,
        };
        solve(&objective, &params, &settings)?
    } else if file_kind(&cmd.file)? == FileKind::Structure {
        let template = StructureTemplate::read(&cmd.file, names, fixed)?;
        by_family(cmd, &StructureFamily(&template), &params, &settings)?
    } else {
        let layout = if cmd.qpmr_layout {
            Layout::Qpmr
        } else {
            Layout::Ascending
        };
        let qp = file_kind(&cmd.file)? == FileKind::Quasipolynomial;
        let bindings = names
            .iter()
            .map(|n| crate::family::binding(n))
            .collect::<anyhow::Result<Vec<_>>>()?;
        if bindings.contains(&Binding::ScaleAll) {
            bail!("--param: a parameter is a placeholder or a delay by index");
        }
        let template = crate::family::read_template(&cmd.file, qp, layout, bindings, fixed)?;
        if template.is_qp() {
            by_family(cmd, &QpFamily(&template), &params, &settings)?
        } else {
            by_family(cmd, &TdsFamily(&template), &params, &settings)?
        }
    };
    let report = Report {
        objective: cmd.objective,
        wd: cmd.wd,
        controller,
        optimum: &optimum,
    };
    if let Some(dir) = &cmd.out {
        write(dir, &report)?;
    }
    if cmd.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", render(&report));
    }
    Ok(optimum.status == OptimumStatus::Converged)
}

/// FILE as an input-output template (or a `--tds` file observed at `--output`), with its text.
fn io_template(cmd: &OptimiseCommand) -> anyhow::Result<(sweeps::family::IoTemplate, String)> {
    let text = std::fs::read_to_string(&cmd.file)
        .with_context(|| format!("cannot read {}", cmd.file.display()))?;
    let template = sweeps::family::IoTemplate::from_text(
        &cmd.file.display().to_string(),
        &text,
        crate::io::is_json(&cmd.file)?,
        (!cmd.output.is_empty()).then(|| cmd.output.clone()),
        cmd.passive,
    );
    Ok((template, text))
}

/// `drtk optimise --order NC`: the controller's free entries (all, in --gain-range from 0,
/// or those of --param) minimising the closed loop's spectral abscissa.
fn run_controller(
    cmd: &OptimiseCommand,
    order: usize,
    params: &[Parameter],
    fixed: &[(String, f64)],
    settings: &OptimiseSettings,
) -> anyhow::Result<ControllerOptimum> {
    if cmd.objective != ObjectiveArg::Abscissa {
        bail!("--order designs a controller for --objective abscissa");
    }
    let (template, _) = io_template(cmd)?;
    let values: Vec<(&str, f64)> = fixed.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let plant = template.system(&values).map_err(anyhow::Error::msg)?;
    let range = crate::inputs::parse_range("--gain-range", &cmd.gain_range)?;
    Ok(optimise_controller(
        &plant,
        order,
        params,
        range,
        settings,
        cmd.sigma_min,
    )?)
}

/// Root settings inside the parallel starts: each spectrum serial (the starts are the
/// parallel work).
fn serial_roots() -> RootSettings {
    RootSettings {
        parallel: false,
        ..RootSettings::default()
    }
}

fn by_family<F: Family>(
    cmd: &OptimiseCommand,
    family: &F,
    params: &[Parameter],
    settings: &OptimiseSettings,
) -> anyhow::Result<Optimum> {
    let wd = (cmd.objective == ObjectiveArg::DecayMargin)
        .then_some(cmd.wd)
        .flatten();
    Ok(optimise_spectrum(
        family,
        params,
        wd,
        settings,
        cmd.sigma_min,
    )?)
}

/// The optimisation with the library's error as the message.
pub fn solve<O: Objective + ?Sized>(
    objective: &O,
    params: &[Parameter],
    settings: &OptimiseSettings,
) -> anyhow::Result<Optimum> {
    Ok(optimise(objective, params, settings)?)
}

/// DIR/optimum.json, DIR/history.csv and DIR/spectrum.csv.
fn write(dir: &Path, report: &Report<'_>) -> anyhow::Result<()> {
    crate::optimum::write_optimum(dir, report.optimum, &serde_json::to_string_pretty(report)?)
}

/// The roots above the floor, counted with multiplicity, a non-real listed root (upper half-plane)
/// standing for its conjugate pair; the designed pair counts two.
fn spectrum_count(e: &analysis::optimise::Evaluation) -> usize {
    let pairs = e
        .roots
        .iter()
        .map(|r| r.multiplicity * if r.im > r.radius.unwrap_or(0.0) { 2 } else { 1 })
        .sum::<usize>();
    pairs + 2 * usize::from(e.designed.is_some())
}

fn render(r: &Report<'_>) -> String {
    let o = r.optimum;
    let what = match r.objective {
        ObjectiveArg::Abscissa => "spectral abscissa".to_string(),
        ObjectiveArg::DecayMargin => {
            format!("decay margin around +-{} i", sig(r.wd.unwrap_or(0.0), 10))
        }
        ObjectiveArg::Hinf => "H-infinity norm".to_string(),
    };
    let mut s = format!(
        "{what}: {} ({}; every iterate certified), start {} of {}\n",
        sig(o.value, 12),
        o.status.name(),
        // counted from 1 for people; `best_start` and the history's `start` from 0
        o.best_start + 1,
        o.starts.len()
    );
    let mut t = Table::new(&["parameter", "optimum", "at bound"]).right(&[1]);
    for ((n, v), b) in o.names.iter().zip(&o.parameters).zip(&o.at_bound) {
        t.row(vec![
            n.clone(),
            sig(*v, 12),
            if *b { "yes" } else { "" }.into(),
        ]);
    }
    s.push_str(&t.render());
    if let Some(w) = o.evaluation.frequency {
        s.push_str(&format!("peak at w = {}\n", sig(w, 10)));
    }
    if !o.active.is_empty() {
        s.push_str("active roots (within the tolerance of the optimum):\n");
        for a in &o.active {
            s.push_str(&format!(
                "  {} {} {}i (multiplicity {})\n",
                sig(a.re, 12),
                // the rightmost searches list the upper half-plane: a non-real root is a pair
                if a.im > a.radius.unwrap_or(0.0) {
                    "+-"
                } else {
                    "+"
                },
                sig(a.im.abs(), 12),
                a.multiplicity
            ));
        }
    }
    if r.objective != ObjectiveArg::Hinf {
        s.push_str(&format!(
            "spectrum verified above Re s = {}: {} roots, counted with multiplicity and \
             conjugates\n",
            sig(o.evaluation.floor, 8),
            spectrum_count(&o.evaluation)
        ));
    }
    let mut t = Table::new(&[
        "start",
        "value",
        "status",
        "iterates",
        "evaluations",
        "rejected",
    ])
    .right(&[1, 3, 4, 5]);
    for st in &o.starts {
        t.row(vec![
            st.index.to_string(),
            st.value.map(|v| sig(v, 10)).unwrap_or_else(|| "-".into()),
            st.status.name().into(),
            st.iterations.to_string(),
            st.evaluations.to_string(),
            st.rejected.to_string(),
        ]);
    }
    s.push_str(&t.render());
    s
}
