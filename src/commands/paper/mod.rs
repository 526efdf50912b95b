//! `drtk paper`: the main job. Reproduces the paper's numbers (`docs/theory.md` section 6) and writes
//! them under `out/paper/`.

mod experiments;
mod identification;
mod laws;
mod receptance;
mod table;

use experiments::paper_experiments;
use table::{Row, computed_values, rows};

use crate::config::{Config, Experiment};
use crate::inputs::DesignArgs;
use crate::report::{Table, sig};
use analysis::boundary::BoundaryPoint;
use analysis::design::Design;
use analysis::roots::{DecayMargin, Region, RootSettings, Status, decay_margin, find_roots};
use anyhow::{Context, anyhow};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// `drtk paper` flags.
#[derive(Debug, Clone, Args)]
pub struct PaperCommand {
    /// Output directory; results go to DIR/paper/.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Parameter file to use instead of the built-in data/paper.toml.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Figure size: one-column (640 px wide), two-column (1280 px wide) or WxH pixels; by
    /// default each figure's own.
    #[arg(long, value_name = "one-column|two-column|WxH")]
    size: Option<crate::figures::figure::FigureSize>,
}

/// Everything `drtk paper` writes to `design.json`.
#[derive(Debug, Serialize)]
struct PaperOutput {
    tool_version: &'static str,
    experiment: Option<Experiment>,
    designs: Vec<Design>,
    /// Per design: the designed root, the decay margin and the roots above it.
    roots: Vec<DecayMargin>,
    /// The identification step on synthetic records (Sec. IV-A), when the parameter file has
    /// an `[experiment]`.
    identification: Option<identification::PaperIdentification>,
    /// The paper's Gamma (Fig. 1) and where the designs sit on it.
    gamma: Gamma,
    table: Vec<Row>,
    /// Beyond the paper: the acceleration and distributed laws at each `wd` (acceleration,
    /// then distributed).
    laws: Vec<analysis::laws::LawDesign>,
    /// Beyond the paper: the worst-case receptances of experiment 2 at each design, DR on and
    /// off.
    receptances: Vec<receptance::DesignReceptances>,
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
    crate::tables::write_boundary(&path, &boundary)?;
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

/// The paper's designs from a parameter file: the same resolver as every other command, with
/// no flags.
fn paper_designs(config: &Config) -> anyhow::Result<Vec<Design>> {
    DesignArgs::default().designs_in(config)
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
    let table = rows(&values)?;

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
    let identified = match &config.experiment {
        Some(_) => {
            let (lines, id) = identification::paper_identification(&config, &designs)?;
            println!("\nThe identification step (Sec. IV-A), on");
            for line in &lines {
                println!("  {line}");
            }
            Some(id)
        }
        None => None,
    };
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
    let (laws, laws_ok) = laws::laws_table(&config, &designs, &margins)?;
    let (receptances, receptances_ok) = receptance::receptance_table(&config, &designs, &dir)?;
    let structure_ok = paper_structure(&dir.join("structure"), cmd.size.unwrap_or_default())?;
    let output = PaperOutput {
        tool_version: env!("CARGO_PKG_VERSION"),
        experiment: config.experiment.clone(),
        designs,
        roots: margins,
        identification: identified,
        gamma,
        table,
        laws,
        receptances,
    };
    crate::output::write_file(
        &path,
        (serde_json::to_string_pretty(&output)? + "\n").as_bytes(),
    )?;
    let drawn = draw(
        &crate::figures::paper_figures(&dir)?,
        &dir,
        cmd.size.unwrap_or_default(),
    )?;
    println!(
        "\nFigures (Fig. 1, Figs. 4 to 7) in {}: {drawn}",
        dir.display()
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
    Ok(all_agree && platform_ok && roots_ok && structure_ok && laws_ok && receptances_ok)
}

/// Draws `figures` at `size` into `dir` (SVG, PNG and the data CSV); the file names written,
/// comma-separated.
fn draw(
    figures: &[crate::figures::figure::Figure],
    dir: &std::path::Path,
    size: crate::figures::figure::FigureSize,
) -> anyhow::Result<String> {
    use crate::figures::figure::Format;
    let mut drawn = Vec::new();
    for f in figures {
        drawn.extend(crate::figures::render::render(
            &f.resized(size),
            dir,
            &[Format::Svg, Format::Png],
        )?);
    }
    Ok(drawn
        .iter()
        .filter_map(|p| p.file_name().and_then(|n| n.to_str()))
        .collect::<Vec<_>>()
        .join(", "))
}

/// The shipped non-collocated example (data/structures/three_carts.toml, embedded so that the
/// command runs from anywhere): design, certified branches, the target's residual in the
/// frequency response and in simulation, and its two figures.
fn paper_structure(
    dir: &std::path::Path,
    size: crate::figures::figure::FigureSize,
) -> anyhow::Result<bool> {
    use crate::structure_study::{StructureArgs, design_with, write_study};
    let name = std::path::Path::new("data/structures/three_carts.toml");
    let text = include_str!("../../../data/structures/three_carts.toml");
    let (st, spec) = crate::io::parse_structure(name.display(), text, false)?;
    let (st, d) = design_with(st, &spec, name, &StructureArgs::default(), None, None)?;
    let summary = write_study(dir, &st, &d, &StructureArgs::default())?;
    let b = d.design();
    println!(
        "\nBeyond the paper: non-collocated absorption ({}, docs/theory.md section 13)",
        name.display()
    );
    println!(
        "  target q{} held at w = {} rad/s by g = {} N/m, tau = {} s (branch {} of {}; status {}); spectral abscissa {}",
        d.target,
        d.w,
        sig(b.g.unwrap_or(f64::NAN), 10),
        sig(b.tau, 10),
        d.chosen,
        d.branches.len(),
        d.status.name(),
        sig(d.spectral_abscissa.unwrap_or(f64::NAN), 6)
    );
    println!(
        "  target amplitude at w: {} of passive (frequency response), {} after {} s of simulation",
        sig(
            d.residual_amplitudes[d.target] / d.passive_amplitudes[d.target],
            3
        ),
        sig(summary.ratio, 3),
        sig(summary.t_end, 4)
    );
    let drawn = draw(&crate::figures::structure_figures(dir)?, dir, size)?;
    println!(
        "  written to {}: structure.json, structure_response.csv, structure_time.csv, {drawn}",
        dir.display()
    );
    Ok(d.status == analysis::absorption::DesignStatus::Verified && summary.ratio < 1e-6)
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
