//! `drtk figures`: draws every figure that saved results allow (it never recomputes).

use crate::figures::figure::Format;
use crate::figures::render::render;
use anyhow::{Context, bail};
use clap::Args;
use std::path::PathBuf;

/// `drtk figures` flags.
#[derive(Debug, Clone, Args)]
pub struct FiguresCommand {
    /// Where the results are (searched recursively: drtk paper's directory, --out directories of
    /// drtk sensitivity and drtk identify, drtk map CSVs, merged sweeps).
    #[arg(long, value_name = "DIR", default_value = "out")]
    from: PathBuf,
    /// Where the figures go, mirroring the directories of their inputs.
    #[arg(long, value_name = "DIR", default_value = "out/figures")]
    out: PathBuf,
    /// Formats, comma-separated: svg, png.
    #[arg(long, default_value = "svg,png")]
    format: String,
    /// Figure size: one-column (640 px wide), two-column (1280 px wide) or WxH pixels; by
    /// default each figure's own. Every figure's data is also written as <name>.data.csv.
    #[arg(long, value_name = "one-column|two-column|WxH")]
    size: Option<crate::figures::figure::FigureSize>,
}

/// Parses `svg,png`.
pub fn parse_formats(text: &str) -> anyhow::Result<Vec<Format>> {
    text.split(',')
        .map(|s| match s.trim() {
            "svg" => Ok(Format::Svg),
            "png" => Ok(Format::Png),
            other => bail!("--format: unknown format '{other}' (expected svg, png)"),
        })
        .collect()
}

/// Runs `drtk figures`.
pub fn run(cmd: &FiguresCommand) -> anyhow::Result<bool> {
    let formats = parse_formats(&cmd.format)?;
    if !cmd.from.is_dir() {
        bail!("--from {}: not a directory", cmd.from.display());
    }
    let figures = crate::figures::discover(&cmd.from)
        .with_context(|| format!("reading results under {}", cmd.from.display()))?;
    if figures.is_empty() {
        println!(
            "no results under {} that a figure is drawn from (run drtk paper, or drtk sensitivity / identify with --out)",
            cmd.from.display()
        );
        return Ok(true);
    }
    for (rel, fig) in &figures {
        let fig = fig.resized(cmd.size.unwrap_or_default());
        let drawn = render(&fig, &cmd.out.join(rel), &formats).with_context(|| {
            format!("figure {} from {}", fig.name, cmd.from.join(rel).display())
        })?;
        for path in drawn {
            println!("{}", path.display());
        }
    }
    Ok(true)
}
