//! `drtk qp`: read a quasipolynomial file, classify it, and evaluate it where asked.

use crate::io::read_quasipolynomial;
use analysis::Complex64;
use analysis::quasipoly::{Kind, Layout};
use anyhow::anyhow;
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// `drtk qp` flags.
#[derive(Debug, Clone, Args)]
pub struct QpCommand {
    /// Quasipolynomial file (.json or .toml): {"delays": [...], "coefs": [[...], ...]}.
    #[arg(long, value_name = "FILE")]
    qp: PathBuf,
    /// Read the rows in QPmR's layout (descending powers) instead of ascending.
    #[arg(long)]
    qpmr_layout: bool,
    /// Evaluate q(s) and q'(s) at s = RE,IM (repeatable).
    #[arg(long, value_name = "RE,IM", allow_hyphen_values = true)]
    at: Vec<String>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct Evaluation {
    s: [f64; 2],
    q: [f64; 2],
    dq: [f64; 2],
    relative_residual: f64,
}

#[derive(Debug, Serialize)]
struct QpReport {
    kind: Kind,
    degree: usize,
    delays: Vec<f64>,
    coefs: Vec<Vec<f64>>,
    difference_operator: Option<analysis::quasipoly::DifferenceOperator>,
    evaluations: Vec<Evaluation>,
}

fn parse_point(text: &str) -> anyhow::Result<Complex64> {
    let bad = || anyhow!("--at '{text}': expected RE,IM (two finite numbers)");
    let (re, im) = text.split_once(',').ok_or_else(bad)?;
    let re: f64 = re.trim().parse().map_err(|_| bad())?;
    let im: f64 = im.trim().parse().map_err(|_| bad())?;
    if !re.is_finite() || !im.is_finite() {
        return Err(bad());
    }
    Ok(Complex64::new(re, im))
}

/// Runs `drtk qp`.
pub fn run(cmd: &QpCommand) -> anyhow::Result<()> {
    let layout = if cmd.qpmr_layout {
        Layout::Qpmr
    } else {
        Layout::Ascending
    };
    let q = read_quasipolynomial(&cmd.qp, layout)?;
    let points = cmd
        .at
        .iter()
        .map(|t| parse_point(t))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let spec = q.to_spec();
    let report = QpReport {
        kind: q.kind(),
        degree: q.degree(),
        delays: spec.delays,
        coefs: spec.coefs,
        difference_operator: q.difference_operator(),
        evaluations: points
            .iter()
            .map(|&s| {
                let (v, dv) = q.eval_with_derivative(s);
                let relative_residual = v.norm() / q.term_scale(s);
                // a value beyond the floating-point range is an input it cannot be given at,
                // never a NaN printed with exit 0
                if !(v.is_finite() && dv.is_finite() && relative_residual.is_finite()) {
                    anyhow::bail!(
                        "--at {},{}: q or q' leaves the floating-point range there (e^(-tau s) \
                         overflows): choose a point with a smaller real part's magnitude",
                        s.re,
                        s.im
                    );
                }
                Ok(Evaluation {
                    s: [s.re, s.im],
                    q: [v.re, v.im],
                    dq: [dv.re, dv.im],
                    relative_residual,
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?,
    };
    if cmd.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
        "{:?} quasipolynomial, principal degree {}, delays {:?}",
        report.kind, report.degree, report.delays
    );
    for (tau, c) in report.delays.iter().zip(&report.coefs) {
        println!("  e^(-{tau} s): ascending coefficients {c:?}");
    }
    if let Some(d) = &report.difference_operator {
        println!(
            "  neutral difference operator: relative delays {:?}, coefficients {:?}",
            d.delays, d.coefs
        );
    }
    for e in &report.evaluations {
        println!(
            "  q({} {:+} i) = {:e} {:+e} i,  q' = {:e} {:+e} i,  |q| / term size = {:.2e}",
            e.s[0], e.s[1], e.q[0], e.q[1], e.dq[0], e.dq[1], e.relative_residual
        );
    }
    Ok(())
}
