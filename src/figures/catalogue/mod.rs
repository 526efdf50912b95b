//! The catalogue of figures, one file per family, and the index that finds them: every figure
//! the files of a directory allow ([`discover`]), the paper's ([`paper_figures`]) and a
//! structure study's ([`structure_figures`]).

mod admissible;
mod chart;
mod experiments;
mod gamma;
mod identification;
mod optimisation;
mod receptance;
mod roots;
mod sampled;
mod sensitivity;
mod structure;

use admissible::admissible;
use chart::stability_chart;
use experiments::{experiment1, experiment2};
use gamma::gamma;
use identification::frf;
use optimisation::optimisation;
use receptance::receptance;
use roots::root_map;
use sampled::sampled;
use sensitivity::{monte_carlo, sensitivity};
pub use structure::structure_figures;

use crate::figures::figure::Figure;
use anyhow::Context;
use std::path::{Path, PathBuf};

/// Points `(a_i, b_i)` of two columns.
pub(crate) fn zip(a: &[f64], b: &[f64]) -> Vec<(f64, f64)> {
    a.iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (*x, *y))
        .collect()
}

/// The paper's figures from a directory `drtk paper` wrote (gamma, experiments 1 and 2, the
/// receptances).
pub fn paper_figures(dir: &Path) -> anyhow::Result<Vec<Figure>> {
    let design = dir.join("design.json");
    let design = design.exists().then_some(design);
    let settings: Option<serde_json::Value> = design
        .as_ref()
        .and_then(|p| std::fs::read_to_string(p).ok())
        .and_then(|t| serde_json::from_str(&t).ok());
    let switch = |key: &str| {
        settings
            .as_ref()
            .and_then(|v| v["experiment"][key]["switch_on"].as_f64())
    };
    let mut figs = Vec::new();
    if dir.join("gamma.csv").exists() {
        figs.push(gamma(&dir.join("gamma.csv"), design.as_deref())?);
    }
    let mut exp1 = Vec::new();
    let mut exp2 = Vec::new();
    let mut receptances = Vec::new();
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for p in &entries {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if let Some(wd) = name
            .strip_prefix("experiment1_wd")
            .and_then(|s| s.strip_suffix(".csv"))
            .filter(|s| s.parse::<f64>().is_ok())
        {
            exp1.push((wd.to_string(), p.clone()));
        }
        if let Some(wd) = name
            .strip_prefix("receptance_wd")
            .and_then(|s| s.strip_suffix(".csv"))
            .filter(|s| s.parse::<f64>().is_ok())
        {
            receptances.push((wd.to_string(), p.clone()));
        }
        if let Some(w) = name
            .strip_prefix("experiment2_w")
            .and_then(|s| s.strip_suffix("_dr.csv"))
            .filter(|s| s.parse::<f64>().is_ok())
        {
            exp2.push(w.to_string());
        }
    }
    if !exp1.is_empty() {
        figs.extend(experiment1(&exp1, switch("sdof"))?);
    }
    for w in exp2 {
        let f = |kind: &str| dir.join(format!("experiment2_w{w}_{kind}.csv"));
        let alone = f("primary_alone");
        figs.push(experiment2(
            &w,
            alone.exists().then_some(alone.as_path()),
            &f("passive"),
            &f("dr"),
            switch("absorber"),
        )?);
    }
    for (wd, p) in receptances {
        figs.push(receptance(&p, &wd)?);
    }
    Ok(figs)
}

/// Every figure that the files under `from` allow, each with the directory (relative to
/// `from`) it belongs in.
pub fn discover(from: &Path) -> anyhow::Result<Vec<(PathBuf, Figure)>> {
    let mut dirs = vec![from.to_path_buf()];
    let mut out = Vec::new();
    while let Some(dir) = dirs.pop() {
        let rel = dir
            .strip_prefix(from)
            .unwrap_or(Path::new(""))
            .to_path_buf();
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
            .with_context(|| format!("cannot read {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        entries.sort();
        for p in &entries {
            if p.is_dir() {
                // chunks of unmerged sweeps and the bench's scratch are not results
                let skip = p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                    matches!(n, "chunks" | "shards" | "slurm" | "bench-venv" | "figures")
                });
                if !skip {
                    dirs.push(p.clone());
                }
            }
        }
        for f in paper_figures(&dir)?
            .into_iter()
            .chain(structure_figures(&dir)?)
        {
            out.push((rel.clone(), f));
        }
        for p in entries
            .iter()
            // a figure's own data (`<name>.data.csv`) is not a result
            .filter(|p| {
                p.extension().is_some_and(|x| x == "csv")
                    && !p.to_string_lossy().ends_with(".data.csv")
            })
        {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            let stem = p.file_stem().and_then(|n| n.to_str()).unwrap_or("map");
            match name {
                "sensitivity.csv" => out.push((rel.clone(), sensitivity(p)?)),
                "monte_carlo.csv" => out.push((rel.clone(), monte_carlo(p)?)),
                "sampled.csv" => out.push((rel.clone(), sampled(p)?)),
                "frf.csv" => out.push((rel.clone(), frf(p)?)),
                "chart_cells.csv" => out.push((rel.clone(), stability_chart(&dir)?)),
                "history.csv" if dir.join("spectrum.csv").is_file() => {
                    out.push((rel.clone(), optimisation(p, &dir.join("spectrum.csv"))?))
                }
                "zero_levels.csv" => {
                    out.push((rel.clone(), root_map(p, &p.with_file_name("roots.json"))?))
                }
                _ => {
                    // an admissible map (drtk map, or a merged admissible sweep) by its columns
                    let header = csv::Reader::from_path(p)
                        .ok()
                        .and_then(|mut r| r.headers().ok().cloned());
                    let is_map = header.is_some_and(|h| {
                        ["h", "zeta_bar", "wd", "decay_margin", "rhp_count", "w_hat"]
                            .iter()
                            .all(|c| h.iter().any(|n| n == *c))
                    });
                    if is_map {
                        for f in admissible(p, stem)? {
                            out.push((rel.clone(), f));
                        }
                    }
                }
            }
        }
    }
    out.sort_by(|a, b| (&a.0, &a.1.name).cmp(&(&b.0, &b.1.name)));
    Ok(out)
}
