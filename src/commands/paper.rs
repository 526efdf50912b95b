//! `drtk paper`: the main job. Reproduces the paper's numbers (`docs/theory.md` section 6) and writes
//! them under `out/paper/`.

use crate::config::{Config, Experiment};
use crate::report::{Table, sig};
use analysis::boundary::BoundaryPoint;
use analysis::design::{Design, DesignInput, design};
use analysis::roots::{DecayMargin, Region, RootSettings, Status, decay_margin, find_roots};
use anyhow::{Context, anyhow};
use clap::Args;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The paper's printed numbers, `data/reference/paper_numbers.toml`.
const PAPER_NUMBERS: &str = include_str!("../../data/reference/paper_numbers.toml");

/// `drtk paper` flags.
#[derive(Debug, Clone, Args)]
pub struct PaperCommand {
    /// Output directory; results go to DIR/paper/.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Parameter file to use instead of the built-in data/paper.toml.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
}

/// One row of `paper_numbers.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Reference {
    id: String,
    quantity: String,
    unit: String,
    paper: Option<String>,
    recomputed: Option<String>,
    paper_rel_tol: Option<f64>,
    recomputed_rel_tol: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct References {
    row: Vec<Reference>,
}

/// One reproduced number, as written to `design.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Key of the quantity (as in `data/reference/paper_numbers.toml`).
    pub id: String,
    /// What it is.
    pub quantity: String,
    /// Unit.
    pub unit: String,
    /// The paper's printed value, if it prints one.
    pub paper: Option<String>,
    /// The recomputed value of `docs/theory.md` section 6, if listed.
    pub recomputed: Option<String>,
    /// drtk's value, full precision.
    pub computed: f64,
    /// `(computed - paper) / |paper|`.
    pub rel_diff_paper: Option<f64>,
    /// `(computed - recomputed) / |recomputed|`.
    pub rel_diff_recomputed: Option<f64>,
    /// Whether `computed` agrees with the paper within its printed rounding (or its stated
    /// relative tolerance).
    pub agrees_with_paper: Option<bool>,
    /// Whether `computed` agrees with the recomputed value within its printed rounding.
    pub agrees_with_recomputed: Option<bool>,
}

/// Everything `drtk paper` writes to `design.json`.
#[derive(Debug, Serialize)]
struct PaperOutput {
    tool_version: &'static str,
    experiment: Option<Experiment>,
    designs: Vec<Design>,
    /// Per design: the designed root, the decay margin and the roots above it.
    roots: Vec<DecayMargin>,
    /// The paper's Gamma (Fig. 1) and where the designs sit on it.
    gamma: Gamma,
    table: Vec<Row>,
}

/// The paper's stability region, as written to `gamma.csv`, and the designs on its boundary.
#[derive(Debug, Serialize)]
struct Gamma {
    a: f64,
    d: f64,
    h: f64,
    w_hat: f64,
    vertices: usize,
    csv: String,
    designs: Vec<GammaDesign>,
}

/// A design's point `(b1, b2)`: on dGamma by construction.
#[derive(Debug, Serialize)]
struct GammaDesign {
    wd: f64,
    b1: f64,
    b2: f64,
    distance_to_polygon: f64,
}

/// Traces the paper's Gamma, writes it as CSV into `dir`, and locates the designs on it.
fn paper_gamma(designs: &[Design], dir: &std::path::Path) -> anyhow::Result<Gamma> {
    let fam = designs[0].family();
    let boundary = fam.trace(&analysis::boundary::TraceSettings {
        branches: 2,
        ..Default::default()
    })?;
    let path = dir.join("gamma.csv");
    crate::commands::boundary::write_csv(&path, &boundary)?;
    let designs = designs
        .iter()
        .map(|d| GammaDesign {
            wd: d.wd,
            b1: d.b1,
            b2: d.b2,
            distance_to_polygon: boundary.distance(BoundaryPoint { b1: d.b1, b2: d.b2 }),
        })
        .collect();
    Ok(Gamma {
        a: fam.a,
        d: fam.d,
        h: fam.h,
        w_hat: boundary.w_hat,
        vertices: boundary.curve.vertices.len(),
        csv: path.display().to_string(),
        designs,
    })
}

/// Half a unit of the last printed digit of a decimal string: "58.70" -> 0.005.
fn half_unit(printed: &str) -> f64 {
    let decimals = printed.split_once('.').map_or(0, |(_, f)| f.len());
    0.5 * 10f64.powi(-(decimals as i32))
}

/// Whether `x` rounds to `printed`, allowing for the binary representation of both.
fn agrees(x: f64, printed: &str, rel_tol: Option<f64>) -> anyhow::Result<bool> {
    let v: f64 = printed
        .parse()
        .map_err(|_| anyhow!("paper_numbers.toml: '{printed}' is not a number"))?;
    let slack = 1e-12 * v.abs().max(1.0);
    Ok(match rel_tol {
        Some(tol) => (x - v).abs() <= tol * v.abs() + slack,
        None => (x - v).abs() <= half_unit(printed) + slack,
    })
}

/// The roots of each design down to its decay margin (certified), and the pair's real part
/// under the paper's printed gains.
fn paper_roots(designs: &[Design]) -> anyhow::Result<(Vec<DecayMargin>, f64)> {
    let settings = RootSettings::default();
    let margins = designs
        .iter()
        .map(|d| decay_margin(&d.quasipolynomial(), d.wd, -1e5, &settings))
        .collect::<Result<Vec<_>, _>>()?;
    let d = &designs[0];
    let (g1, g2) = printed_gains(d);
    let rounded = d.family().quasipolynomial(BoundaryPoint {
        b1: g1 / d.plant.m,
        b2: g2 / d.plant.m,
    });
    let around = Region::new(-1.0, 1.0, 0.5 * d.wd, 1.5 * d.wd)?;
    let report = find_roots(&rounded, &around, &settings)?;
    let pair = match (&report.status, report.roots.as_slice()) {
        (Status::Verified, [r]) => r.re,
        _ => return Err(anyhow!("the root of the rounded design was not verified")),
    };
    Ok((margins, pair))
}

/// The gains as printed: the paper's (58.70, -25.37) for its own first design, which they
/// round, and otherwise the design's gains rounded to two decimals the same way.
fn printed_gains(d: &Design) -> (f64, f64) {
    let paper = (58.70, -25.37);
    if (d.g1 - paper.0).abs() < 0.01 && (d.g2 - paper.1).abs() < 0.01 {
        paper
    } else {
        (
            (d.g1 * 100.0).round() / 100.0,
            (d.g2 * 100.0).round() / 100.0,
        )
    }
}

/// A computed value with the id of its row in `paper_numbers.toml`.
type Value = (&'static str, f64);

/// The paper's experiments, simulated (ideal, continuous time): CSV files in `dir`, the
/// numbers compared in the table, and one summary line per run.
fn paper_experiments(
    config: &Config,
    designs: &[Design],
    dir: &std::path::Path,
) -> anyhow::Result<(Vec<Value>, Vec<String>)> {
    use crate::commands::simulate::{Inputs, Scenario, run_scenario, write_run};
    use analysis::simulate::{SimSettings, amplitude};
    let e = config
        .experiment
        .as_ref()
        .ok_or_else(|| anyhow!("missing [experiment]"))?;
    let primary = config
        .primary
        .ok_or_else(|| anyhow!("missing [primary] (Table II)"))?;
    let settings = SimSettings::default();
    let mut values = Vec::new();
    let mut lines = Vec::new();
    for (i, d) in designs.iter().enumerate() {
        let inp = Inputs::for_design(
            d,
            Some(primary),
            e.sdof.step_force,
            e.sdof.switch_on,
            e.sdof.duration,
        );
        let run = run_scenario(Scenario::Sdof, &inp, &settings)?;
        write_run(&dir.join(format!("experiment1_wd{}.csv", d.wd)), &run)?;
        // the same experiment as implemented: 1 kHz, difference and low-pass velocity
        {
            use analysis::simulate::{SampledLoop, VelocityEstimate, simulate_sampled};
            let lp = SampledLoop::for_design(
                d,
                e.sampling_period,
                VelocityEstimate::Filtered {
                    cutoff_hz: e.velocity_cutoff_hz,
                },
            )?;
            let traj =
                simulate_sampled(d, &lp, e.sdof.step_force, e.sdof.switch_on, e.sdof.duration)?;
            let path = dir.join(format!("experiment1_wd{}_sampled.csv", d.wd));
            let mut w = csv::Writer::from_path(&path)
                .with_context(|| format!("cannot write {}", path.display()))?;
            w.write_record(["t", "x", "v", "u"])?;
            for (t, y) in traj.t.iter().zip(&traj.y) {
                w.write_record([*t, y[0], y[1], y[2]].map(|x| x.to_string()))?;
            }
            w.flush()?;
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
    let column = |run: &crate::commands::simulate::Run, c: usize| -> (Vec<f64>, Vec<f64>) {
        (
            run.rows.iter().map(|r| r[0]).collect(),
            run.rows.iter().map(|r| r[c]).collect(),
        )
    };
    // experiment 2 at both forcing frequencies, the DR absorber tuned to each; the references
    // are for the first
    for (i, d) in designs.iter().enumerate() {
        let inp = Inputs::for_design(
            d,
            Some(primary),
            e.absorber.force_amplitude,
            e.absorber.switch_on,
            e.absorber.duration,
        );
        let mut passive_window = f64::NAN;
        for (scenario, name) in [
            (Scenario::Primary, "primary_alone"),
            (Scenario::Passive, "passive"),
            (Scenario::Absorber, "dr"),
        ] {
            let run = run_scenario(scenario, &inp, &settings)?;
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
    let d = &designs[0];
    // the experiment as implemented: 1 kHz, ZOH, delay as samples, three velocity estimates
    {
        use analysis::simulate::{SampledLoop, VelocityEstimate, sampled_pair};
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
            let c = analysis::simulate::compensate(d, &lp)?;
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
        }
    }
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
    Ok((values, lines))
}

/// The values of every quantity, by id.
fn computed_values(
    config: &Config,
    designs: &[Design],
    margins: &[DecayMargin],
    rounded_pair_re: f64,
) -> anyhow::Result<BTreeMap<String, f64>> {
    let [d1, d2] = designs else {
        return Err(anyhow!(
            "the paper has two designs: [design] wd must list two frequencies"
        ));
    };
    let primary = config
        .primary
        .ok_or_else(|| anyhow!("missing [primary] (Table II) in the parameter file"))?;
    primary.validate().context("[primary]")?;
    let p = d1.plant;
    let mut v = BTreeMap::new();
    let mut put = |k: &str, x: f64| {
        v.insert(k.to_string(), x);
    };
    put("m", p.m);
    put("c", p.c);
    put("k", p.k);
    put("wn", d1.wn);
    put("zeta", d1.zeta);
    put("kd", d1.kd);
    put("a", d1.a);
    put("d", d1.d);
    put("h_bound_1", d1.h_bounds[0]);
    put("h_bound_2", d1.h_bounds[1]);
    put("h", d1.h);
    put("w_hat", d1.w_hat);
    for (tag, d) in [("wd1", d1), ("wd2", d2)] {
        put(&format!("{tag}_b1"), d.b1);
        put(&format!("{tag}_b2"), d.b2);
        put(&format!("{tag}_g1"), d.g1);
        put(&format!("{tag}_g2"), d.g2);
    }
    put("b2_0", d1.boundary_b2_ends[0]);
    put("b2_w_hat", d1.boundary_b2_ends[1]);
    put("mp", primary.m);
    put("cp", primary.c);
    put("kp", primary.k);
    put("wp", primary.wn());
    put("zeta_p", primary.zeta());
    for (tag, m) in ["wd1", "wd2"].iter().zip(margins) {
        let next = m
            .others
            .first()
            .ok_or_else(|| anyhow!("{tag}: no root besides the designed pair"))?;
        put(&format!("{tag}_decay_margin"), next.re);
        put(&format!("{tag}_next_root_im"), next.im);
    }
    put("rounded_gains_root_re", rounded_pair_re);
    Ok(v)
}

/// The paper's two designs from a parameter file.
fn paper_designs(config: &Config) -> anyhow::Result<Vec<Design>> {
    let plant = config
        .plant
        .ok_or_else(|| anyhow!("missing [plant] (Table I) in the parameter file"))?;
    let dc = config.design.clone().unwrap_or_default();
    let h = dc.h.ok_or_else(|| anyhow!("missing [design] h"))?;
    let wds = dc
        .wd
        .ok_or_else(|| anyhow!("missing [design] wd"))?
        .values();
    wds.iter()
        .map(|&wd| {
            let input = DesignInput {
                virtual_damping: dc.virtual_damping.map(Into::into).unwrap_or_default(),
                ..DesignInput::new(h, wd)
            };
            design(&plant, &input).with_context(|| format!("design for wd = {wd}"))
        })
        .collect()
}

/// Runs `drtk paper`; returns whether every number agrees with the paper.
pub fn run(cmd: &PaperCommand) -> anyhow::Result<bool> {
    let config = match &cmd.config {
        Some(path) => Config::load(path)?,
        None => Config::paper(),
    };
    let designs = paper_designs(&config)?;
    let (margins, rounded_pair_re) = paper_roots(&designs)?;
    let mut values = computed_values(&config, &designs, &margins, rounded_pair_re)?;
    let dir = cmd.out.join("paper");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let (experiment_values, experiment_lines) = paper_experiments(&config, &designs, &dir)?;
    values.extend(
        experiment_values
            .into_iter()
            .map(|(k, v)| (k.to_string(), v)),
    );
    let refs: References =
        toml::from_str(PAPER_NUMBERS).context("built-in data/reference/paper_numbers.toml")?;
    let mut table = Vec::with_capacity(refs.row.len());
    for r in refs.row {
        let computed = *values
            .get(&r.id)
            .ok_or_else(|| anyhow!("no computed value for '{}'", r.id))?;
        let paper_value = r.paper.as_deref().map(str::parse::<f64>).transpose()?;
        let recomputed_value = r.recomputed.as_deref().map(str::parse::<f64>).transpose()?;
        table.push(Row {
            rel_diff_paper: paper_value.map(|p| (computed - p) / p.abs()),
            rel_diff_recomputed: recomputed_value.map(|p| (computed - p) / p.abs()),
            agrees_with_paper: r
                .paper
                .as_deref()
                .map(|p| agrees(computed, p, r.paper_rel_tol))
                .transpose()?,
            agrees_with_recomputed: r
                .recomputed
                .as_deref()
                .map(|p| agrees(computed, p, r.recomputed_rel_tol))
                .transpose()?,
            id: r.id,
            quantity: r.quantity,
            unit: r.unit,
            paper: r.paper,
            recomputed: r.recomputed,
            computed,
        });
    }

    let mut t = Table::new(&[
        "quantity",
        "unit",
        "paper",
        "recomputed",
        "computed",
        "rel. diff",
        "agrees",
    ])
    .right(&[2, 3, 4, 5]);
    for r in &table {
        let ok = [r.agrees_with_paper, r.agrees_with_recomputed]
            .into_iter()
            .flatten()
            .all(|b| b);
        t.row(vec![
            r.quantity.clone(),
            r.unit.clone(),
            r.paper.clone().unwrap_or_else(|| "-".into()),
            r.recomputed
                .as_deref()
                .map_or_else(|| "-".into(), |p| p.chars().take(12).collect()),
            sig(r.computed, 9),
            // against the paper where it prints the number, else against the recomputed value
            r.rel_diff_paper
                .or(r.rel_diff_recomputed)
                .map_or_else(|| "-".into(), |x| format!("{x:+.1e}")),
            if ok { "yes" } else { "NO" }.into(),
        ]);
    }
    println!(
        "The paper's design numbers (`docs/theory.md` section 6), recomputed in full precision\n"
    );
    print!("{}", t.render());

    println!("\nThe experiments, simulated (CSV in {})", dir.display());
    for line in &experiment_lines {
        println!("  {line}");
    }
    let path = dir.join("design.json");
    let all_agree = table
        .iter()
        .all(|r| r.agrees_with_paper.unwrap_or(true) && r.agrees_with_recomputed.unwrap_or(true));
    let roots_ok = print_roots(&margins);
    let platform_ok = match &config.experiment {
        Some(e) => check_platform(e, &designs),
        None => true,
    };
    let gamma = paper_gamma(&designs, &dir)?;
    println!(
        "\nGamma (Fig. 1) for a = {}, d = {}, h = {}: {} vertices up to w_hat = {} rad/s, written to {}",
        sig(gamma.a, 8),
        gamma.d,
        gamma.h,
        gamma.vertices,
        sig(gamma.w_hat, 9),
        gamma.csv
    );
    for g in &gamma.designs {
        println!(
            "  design wd = {}: (b1, b2) = ({}, {}) lies on dGamma (distance {} to the traced polygon)",
            g.wd,
            sig(g.b1, 8),
            sig(g.b2, 8),
            sig(g.distance_to_polygon, 2)
        );
    }
    let output = PaperOutput {
        tool_version: env!("CARGO_PKG_VERSION"),
        experiment: config.experiment.clone(),
        designs,
        roots: margins,
        gamma,
        table,
    };
    std::fs::write(&path, serde_json::to_string_pretty(&output)? + "\n")
        .with_context(|| format!("cannot write {}", path.display()))?;
    let figures = crate::figures::paper_figures(&dir)?;
    let mut drawn = Vec::new();
    for f in &figures {
        use crate::figures::render::{Format, render};
        drawn.extend(render(f, &dir, &[Format::Svg, Format::Png])?);
    }
    println!(
        "\nFigures (Fig. 1, Figs. 4 to 7) in {}: {}",
        dir.display(),
        drawn
            .iter()
            .filter_map(|p| p.file_name().and_then(|n| n.to_str()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let n = output.table.len();
    if all_agree {
        println!(
            "\nAll {n} numbers agree with the paper within its printed rounding. Written: {}",
            path.display()
        );
    } else {
        println!(
            "\nSOME NUMBERS DISAGREE with the paper (rows marked NO). Written: {}",
            path.display()
        );
    }
    Ok(all_agree && platform_ok && roots_ok)
}

/// The roots of each design, as found and certified; returns whether every count verified.
fn print_roots(margins: &[DecayMargin]) -> bool {
    println!(
        "\nCharacteristic roots of the designs (every root with Re s above the floor is listed)\n"
    );
    let mut t = Table::new(&["design", "re", "im", "note"]).right(&[1, 2]);
    let mut ok = true;
    for (tag, m) in ["wd1", "wd2"].iter().zip(margins) {
        let report = &m.rightmost.report;
        ok &= report.status == Status::Verified;
        for r in m.designed.iter().chain(m.others.iter().take(3)) {
            let note = if Some(*r) == m.designed {
                "designed pair"
            } else if Some(r.re) == m.margin {
                "decay margin"
            } else {
                ""
            };
            t.row(vec![
                tag.to_string(),
                sig(r.re, 12),
                sig(r.im, 12),
                note.into(),
            ]);
        }
        t.row(vec![
            tag.to_string(),
            format!(">= {}", sig(m.rightmost.sigma, 6)),
            "".into(),
            format!("floor; status {:?}", report.status),
        ]);
    }
    print!("{}", t.render());
    ok
}

/// The designs as the platform runs them (section 5): `h` is a whole number of samples and
/// `wd` lies in the platform's bandwidth. Prints one line per check; returns whether all hold.
fn check_platform(e: &Experiment, designs: &[Design]) -> bool {
    let mut ok = true;
    for d in designs {
        let samples = d.h / e.sampling_period;
        let whole = (samples - f64::from(e.delay_samples)).abs() <= 1e-9 * samples;
        let [lo, hi] = e.bandwidth;
        let in_band = lo <= d.wd && d.wd <= hi;
        println!(
            "platform, wd = {}: h = {} samples of {} s ({}); wd in the bandwidth [{lo}, {hi}] rad/s ({})",
            d.wd,
            sig(samples, 6),
            e.sampling_period,
            if whole {
                "as the experiment"
            } else {
                "NOT the experiment's delay"
            },
            if in_band { "yes" } else { "NO" },
        );
        ok &= whole && in_band;
    }
    ok
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_rule() {
        assert!((half_unit("58.70") - 0.005).abs() < 1e-18);
        assert!((half_unit("1") - 0.5).abs() < 1e-18);
        assert!(agrees(139.997_930_9, "139.998", None).unwrap());
        assert!(!agrees(139.997_4, "139.998", None).unwrap());
        assert!(agrees(234.1905, "234.22", Some(2e-4)).unwrap());
        assert!(!agrees(234.1905, "234.22", None).unwrap());
    }
}
