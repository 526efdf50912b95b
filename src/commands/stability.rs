//! `drtk stability`: is a quasipolynomial or matrix system stable, and for a neutral one,
//! strongly stable (`docs/theory.md` 17.7)?

use crate::report::sig;
use analysis::quasipoly::Layout;
use analysis::roots::{RootSettings, StrongStability, strong_stability};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// `drtk stability` flags.
#[derive(Debug, Clone, Args)]
pub struct StabilityCommand {
    /// Quasipolynomial file, as for `drtk roots --qp`.
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with = "tds",
        required_unless_present = "tds"
    )]
    qp: Option<PathBuf>,
    /// Matrix time-delay system file, as for `drtk roots --tds`.
    #[arg(long, value_name = "FILE")]
    tds: Option<PathBuf>,
    /// Read the quasipolynomial's rows in QPmR's layout.
    #[arg(long, requires = "qp")]
    qpmr_layout: bool,
    /// The lowest floor of the rightmost-root search.
    #[arg(long, default_value_t = -1000.0, allow_negative_numbers = true)]
    sigma_min: f64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// What `drtk stability --json` prints.
#[derive(Debug, Serialize)]
struct Output<'a> {
    #[serde(flatten)]
    stability: &'a StrongStability,
    /// `gamma(0) = sum |c_j|` of a scalar difference operator (strongly stable iff below 1).
    gamma_0: Option<f64>,
    input_sha256: String,
}

/// Runs `drtk stability`; whether the verdict is decided (exit 1 when undetermined).
pub fn run(cmd: &StabilityCommand) -> anyhow::Result<bool> {
    let settings = RootSettings::default();
    let (stability, gamma_0, path) = match (&cmd.qp, &cmd.tds) {
        (Some(path), _) => {
            let layout = if cmd.qpmr_layout {
                Layout::Qpmr
            } else {
                Layout::Ascending
            };
            let q = crate::io::read_quasipolynomial(path, layout)?;
            let gamma_0 = q.difference_operator().map(|d| d.gamma(0.0));
            (
                strong_stability(&q, cmd.sigma_min, &settings)?,
                gamma_0,
                path,
            )
        }
        (None, Some(path)) => {
            let system = crate::io::read_matrix_system(path)?;
            (
                strong_stability(&system, cmd.sigma_min, &settings)?,
                None,
                path,
            )
        }
        (None, None) => anyhow::bail!("give --qp FILE or --tds FILE"),
    };
    let decided = stability.verdict != analysis::roots::Verdict::Undetermined;
    if cmd.json {
        let out = Output {
            stability: &stability,
            gamma_0,
            input_sha256: crate::io::file_sha256(path)?,
        };
        println!("{}", serde_json::to_string(&out)?);
    } else {
        print!("{}", render(&stability, gamma_0));
    }
    Ok(decided)
}

fn render(s: &StrongStability, gamma_0: Option<f64>) -> String {
    let mut out = format!("{} ({:?})\n", s.verdict.words(), s.kind);
    match s.spectral_abscissa {
        Some(a) => out.push_str(&format!(
            "spectral abscissa {} (every root with Re s >= {} found: {})\n",
            sig(a, 12),
            sig(s.floor, 6),
            s.status
        )),
        None => out.push_str(&format!(
            "no root with Re s >= {} ({})\n",
            sig(s.floor, 6),
            s.status
        )),
    }
    if let Some(c) = s.strong_abscissa {
        out.push_str(&format!(
            "strong abscissa of the difference operator C_D {} {}\n",
            if s.strong_exact { "=" } else { "<=" },
            sig(c, 12)
        ));
    }
    if let Some(g) = gamma_0 {
        out.push_str(&format!("gamma(0) = sum |c_j| = {}\n", sig(g, 12)));
    }
    if let Some(chains) = &s.exact_chains {
        let lines: Vec<String> = chains.iter().map(|c| sig(*c, 10)).collect();
        out.push_str(&format!(
            "the exact delays' chains approach Re s = {}\n",
            lines.join(", ")
        ));
    }
    out
}
