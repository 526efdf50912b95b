//! `drtk roots`: characteristic roots of a quasipolynomial file, of a matrix time-delay system
//! (`--tds`, the determinant of its characteristic matrix) or of a DR design.

use crate::inputs::DesignArgs;
use crate::io::{read_matrix_system, read_quasipolynomial};
use crate::report::{Table, sig};
use analysis::quasipoly::{Layout, Quasipolynomial};
use analysis::record::Verdict;
use analysis::roots::{
    Characteristic, MatrixFacts, MatrixSystem, Region, RootSettings, RootsSummary, Search, Status,
    search,
};
use anyhow::{Context, anyhow, bail};
use clap::Args;
use std::path::PathBuf;

/// `drtk roots` flags.
#[derive(Debug, Clone, Args)]
pub struct RootsCommand {
    /// Quasipolynomial file (.json or .toml), as for `drtk qp`.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["design", "tds"])]
    qp: Option<PathBuf>,
    /// Matrix time-delay system file (.json or .toml): `A`, `hA` (and `H`, `hH` for a neutral
    /// system) in TDS-CONTROL's layout, or `M`, `C`, `K` with `feedback` terms.
    #[arg(long, value_name = "FILE", conflicts_with = "design")]
    tds: Option<PathBuf>,
    /// Read the file's rows in QPmR's layout (descending powers).
    #[arg(long, requires = "qp")]
    qpmr_layout: bool,
    /// The closed loop of a DR design instead of a file (give the flags of `drtk design`).
    #[arg(long)]
    design: bool,
    #[command(flatten)]
    design_args: DesignArgs,
    /// Region re_min,re_max,im_min,im_max. Without it: every root with Re s >= --above, or
    /// (without that too) the rightmost roots, for a design down to the decay margin.
    #[arg(
        long,
        value_name = "RE_MIN,RE_MAX,IM_MIN,IM_MAX",
        allow_hyphen_values = true
    )]
    region: Option<String>,
    /// Find every root with Re s >= SIGMA, in a region proved to hold them all (retarded).
    #[arg(
        long,
        value_name = "SIGMA",
        allow_negative_numbers = true,
        conflicts_with = "region"
    )]
    above: Option<f64>,
    /// Lowest floor for the rightmost-root search, in 1/s (default: -1000 / max delay).
    #[arg(long, value_name = "SIGMA", allow_negative_numbers = true)]
    sigma_min: Option<f64>,
    /// Grid step (default: the documented heuristic).
    #[arg(long, value_name = "STEP")]
    grid_step: Option<f64>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Also write DIR/roots.json (the JSON output) and DIR/zero_levels.csv (segments of the
    /// zero-level curves of Re q and Im q over the region: columns level, re0, im0, re1, im1),
    /// which `drtk figures` draws as a root map.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

fn parse_region(text: &str) -> anyhow::Result<Region> {
    let v: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            anyhow!("--region '{text}': expected four numbers re_min,re_max,im_min,im_max")
        })?;
    let [a, b, c, d] = v[..] else {
        bail!("--region '{text}': expected four numbers re_min,re_max,im_min,im_max");
    };
    Region::new(a, b, c, d).with_context(|| format!("--region '{text}'"))
}

/// What `drtk roots` solves: a quasipolynomial (from a file or a design) or a matrix system.
enum Problem {
    Scalar(Quasipolynomial, Option<f64>),
    /// A system file, by the path that fits it.
    Matrix(MatrixSystem),
}

/// Runs `drtk roots`; returns whether the result is verified.
pub fn run(cmd: &RootsCommand) -> anyhow::Result<bool> {
    let problem = match (&cmd.qp, &cmd.tds, cmd.design) {
        (Some(path), _, _) => {
            let layout = if cmd.qpmr_layout {
                Layout::Qpmr
            } else {
                Layout::Ascending
            };
            Problem::Scalar(read_quasipolynomial(path, layout)?, None)
        }
        (None, Some(path), _) => Problem::Matrix(read_matrix_system(path)?),
        (None, None, true) => {
            let designs = cmd.design_args.designs()?;
            let [d] = designs.as_slice() else {
                bail!("drtk roots --design needs a single design: give one --wd");
            };
            Problem::Scalar(d.quasipolynomial(), Some(d.wd))
        }
        (None, None, false) => {
            bail!("give --qp FILE, --tds FILE or --design with the flags of drtk design")
        }
    };
    // the input's hash, for `drtk check` (a design has no file: its result is checked from
    // the quasipolynomial that `drtk qp` writes)
    let input = match (&cmd.qp, &cmd.tds) {
        (Some(path), _) | (None, Some(path)) => Some(crate::io::file_sha256(path)?),
        (None, None) => None,
    };
    match &problem {
        Problem::Scalar(q, wd) => solve(cmd, q, *wd, None, input),
        Problem::Matrix(m) => solve(cmd, m, None, Some(m.facts()), input),
    }
}

/// Solves, reports and writes for any characteristic function; `wd` (a design's frequency)
/// asks for the decay margin, `matrix` adds the matrix system's fields.
fn solve<F: Characteristic>(
    cmd: &RootsCommand,
    q: &F,
    wd: Option<f64>,
    matrix: Option<MatrixFacts>,
    input_sha256: Option<String>,
) -> anyhow::Result<bool> {
    let settings = RootSettings {
        grid_step: cmd.grid_step,
        ..RootSettings::default()
    };
    let sigma_min = cmd.sigma_min.unwrap_or(Search::default_floor(q));
    let question = if let Some(text) = &cmd.region {
        Search::Region(parse_region(text)?)
    } else if let Some(sigma) = cmd.above {
        Search::Above(sigma)
    } else if let Some(wd) = wd {
        Search::DecayMargin { wd, sigma_min }
    } else {
        Search::Rightmost { sigma_min }
    };
    let searched = search(q, &question, &settings)?;
    let report = &searched.report;
    let out = searched.summary(matrix, input_sha256);
    if let Some(dir) = &cmd.out {
        let path = dir.join("roots.json");
        crate::output::write_file(&path, serde_json::to_string_pretty(&out)?.as_bytes())?;
        let r = report.region;
        // 1000 cells along the longer side: smooth curves for a figure (the roots come from
        // the certified search, not from this grid)
        let step = (r.re_max - r.re_min).max(r.im_max - r.im_min) / 1000.0;
        let z = analysis::roots::zero_levels(q, &r, step)?;
        let path = dir.join("zero_levels.csv");
        let mut w = crate::output::csv_writer();
        w.write_record(["level", "re0", "im0", "re1", "im1"])?;
        for (level, segs) in [("re", &z.re), ("im", &z.im)] {
            for s in segs.iter() {
                w.write_record(
                    std::iter::once(level.to_string()).chain(s.iter().map(|x| x.to_string())),
                )?;
            }
        }
        crate::output::finish_csv(&path, w)?;
    }
    if cmd.json {
        println!("{}", serde_json::to_string(&out)?);
    } else {
        print!("{}", render(&out));
    }
    Ok(report.status == Status::Verified)
}

fn render(out: &RootsSummary) -> String {
    let r = out.region;
    let mut s = format!(
        "{} roots in [{}, {}] x [{}, {}] ({:?} quasipolynomial): status {}",
        out.count, r.re_min, r.re_max, r.im_min, r.im_max, out.kind, out.status
    );
    if let (Some(e), Some(f)) = (out.expected, out.found) {
        s.push_str(&format!(
            " (argument principle {e}, found {f}: SOME ROOTS ARE MISSING)"
        ));
    }
    if let Some(reason) = out.reason {
        s.push_str(&format!(" ({reason})"));
    }
    s.push('\n');
    if let Some(sigma) = out.complete_above {
        // only a verified count certifies completeness
        if out.status.is(Verdict::Verified) {
            s.push_str(&format!(
                "every root with Re s >= {} is listed\n",
                sig(sigma, 6)
            ));
        } else {
            s.push_str(&format!(
                "NOT every root with Re s >= {} is certain to be listed ({})\n",
                sig(sigma, 6),
                out.status
            ));
        }
    }
    if let Some(strip) = out.neutral_strip {
        s.push_str(&format!(
            "neutral: root chains accumulate in {} <= Re s <= {}\n",
            sig(strip[0], 6),
            sig(strip[1], 6)
        ));
        if let Some(chains) = &out.exact_chains {
            let lines: Vec<String> = chains.iter().map(|c| sig(*c, 6)).collect();
            s.push_str(&format!(
                "commensurate delays: for the exact delays the chains approach Re s = {}\n",
                lines.join(", ")
            ));
        }
        if strip[1] >= 0.0 {
            s.push_str(&format!(
                "not strongly stable: the difference operator's strong abscissa {} >= 0 (arbitrarily small changes of the delays can destabilise the chains)\n",
                sig(strip[1], 6)
            ));
        }
        if let (Some(sigma), None, true) = (
            out.complete_above,
            out.spectral_abscissa,
            out.status.is(Verdict::Verified),
        ) {
            s.push_str(&format!(
                "no root with Re s >= {}; left of it begin the strip's chains (infinitely many roots), which the search does not resolve: no spectral abscissa\n",
                sig(sigma, 6)
            ));
        }
    }
    let mut t =
        Table::new(&["re", "im", "mult.", "|q| / terms", "condition", ""]).right(&[0, 1, 2, 3, 4]);
    for root in out.roots {
        t.row(vec![
            sig(root.re, 15),
            sig(root.im, 15),
            root.multiplicity.to_string(),
            format!("{:.1e}", root.relative_residual),
            root.condition
                .map_or_else(|| "-".into(), |c| format!("{c:.1e}")),
            if root.conjugate { "(conjugate)" } else { "" }.into(),
        ]);
    }
    s.push('\n');
    s.push_str(&t.render());
    if let Some(a) = out.spectral_abscissa {
        s.push_str(&format!("\nspectral abscissa: {}\n", sig(a, 15)));
    }
    if let Some(d) = out.designed_root {
        s.push_str(&format!(
            "\ndesigned root: {:.6e} + {:.12} i (|Re s| shows how exactly the pair sits on the axis)\n",
            d.re, d.im
        ));
    }
    if let Some(m) = out.decay_margin {
        s.push_str(&format!(
            "decay margin (largest Re s of the other roots): {}\n",
            sig(m, 15)
        ));
    }
    s
}
