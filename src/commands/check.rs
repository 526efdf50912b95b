//! `drtk check`: re-proves a saved `drtk roots --json` result from its input with the
//! certificates alone (`analysis::roots::prove`, `docs/theory.md` 16.6): the count on the
//! verification region's contour, every enclosure, their disjointness. The root finder is not
//! run; a result edited by hand, or checked against another input, fails.

use crate::io::{read_matrix_system, read_quasipolynomial};
use analysis::quasipoly::Layout;
use analysis::roots::{SavedResult, prove_saved};
use anyhow::{Context, bail};
use clap::Args;
use std::path::PathBuf;

/// `drtk check` flags.
#[derive(Debug, Clone, Args)]
pub struct CheckCommand {
    /// The result: the JSON that `drtk roots --json` printed (or wrote with `--out`).
    #[arg(value_name = "RESULT.json")]
    result: PathBuf,
    /// The quasipolynomial file the result was computed from.
    #[arg(long, value_name = "FILE", conflicts_with = "tds")]
    qp: Option<PathBuf>,
    /// The matrix system file the result was computed from.
    #[arg(long, value_name = "FILE")]
    tds: Option<PathBuf>,
    /// The quasipolynomial file is in QPmR's layout.
    #[arg(long, requires = "qp")]
    qpmr_layout: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// The largest result file read (100,000 entries of about 250 bytes, with room).
const MAX_RESULT_BYTES: u64 = 64 << 20;

/// Runs `drtk check`; returns whether the result was proved.
pub fn run(cmd: &CheckCommand) -> anyhow::Result<bool> {
    // a result of the largest size allowed is a few tens of megabytes: refuse more unread
    let size = std::fs::metadata(&cmd.result)
        .with_context(|| format!("cannot read result {}", cmd.result.display()))?
        .len();
    if size > MAX_RESULT_BYTES {
        bail!(
            "{}: {size} bytes, a result has at most {MAX_RESULT_BYTES}",
            cmd.result.display()
        );
    }
    let text = std::fs::read_to_string(&cmd.result)
        .with_context(|| format!("cannot read result {}", cmd.result.display()))?;
    let saved: SavedResult = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a roots result", cmd.result.display()))?;
    saved.validate()?;
    let (path, matrix) = match (&cmd.qp, &cmd.tds) {
        (Some(p), _) => (p, false),
        (None, Some(p)) => (p, true),
        (None, None) => bail!("give the input: --qp FILE or --tds FILE"),
    };
    let mut failures = Vec::new();
    let hash = crate::io::file_sha256(path)?;
    match &saved.input_sha256 {
        Some(h) if *h == hash => {}
        Some(_) => failures.push(format!(
            "the result was computed from another input than {} (its SHA-256 differs)",
            path.display()
        )),
        None => failures.push("the result records no input hash".into()),
    }
    let proof = if matrix {
        prove_saved(&read_matrix_system(path)?, &saved)?
    } else {
        let layout = if cmd.qpmr_layout {
            Layout::Qpmr
        } else {
            Layout::Ascending
        };
        prove_saved(&read_quasipolynomial(path, layout)?, &saved)?
    };
    let vregion = saved.verification_region;
    failures.extend(proof.failures.iter().cloned());
    let proved = failures.is_empty();
    if cmd.json {
        let out = serde_json::json!({
            "status": if proved { "proved" } else { "not_proved" },
            "counted": proof.counted,
            "claimed": proof.claimed,
            "failures": failures,
        });
        println!("{out}");
    } else if proved {
        println!(
            "proved: {} roots in [{}, {}] x [{}, {}], every enclosure and the count",
            proof.claimed, vregion.re_min, vregion.re_max, vregion.im_min, vregion.im_max
        );
    } else {
        println!("NOT proved:");
        for f in &failures {
            println!("  {f}");
        }
    }
    Ok(proved)
}
