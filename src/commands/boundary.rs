//! `drtk boundary`: trace dGamma for (a, d, h), or for a plant and a delay.

use crate::config::Config;
use crate::inputs::DesignArgs;
use crate::report::sig;
use analysis::boundary::{Boundary, BoundaryPoint, DrFamily, TraceSettings, TraceStatus};
use analysis::roots::RootSettings;
use anyhow::{anyhow, bail};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// `drtk boundary` flags.
#[derive(Debug, Clone, Args)]
pub struct BoundaryCommand {
    /// a = wn of (5), rad/s (instead of --m/--c/--k).
    #[arg(long, allow_negative_numbers = true)]
    a: Option<f64>,
    /// d = 2 zeta_bar of (5) (instead of --m/--c/--k).
    #[arg(long, allow_negative_numbers = true)]
    d: Option<f64>,
    #[command(flatten)]
    design: DesignArgs,
    /// Further D-subdivision branches beyond w_hat (one per 2 pi / h), for a full chart.
    #[arg(long, default_value_t = 0)]
    branches: usize,
    /// Decide whether b1,b2 is inside Gamma, by the polygon and by counting roots.
    #[arg(long, value_name = "B1,B2", allow_hyphen_values = true)]
    point: Option<String>,
    /// Write the vertices as CSV (columns branch, w, b1, b2, rhp_side).
    #[arg(long, value_name = "FILE", conflicts_with = "json")]
    csv: Option<PathBuf>,
    /// Print the whole boundary as JSON.
    #[arg(long)]
    json: bool,
}

fn family(cmd: &BoundaryCommand) -> anyhow::Result<DrFamily> {
    if let (Some(a), Some(d)) = (cmd.a, cmd.d) {
        let plant_flags = [
            ("--m", cmd.design.m),
            ("--c", cmd.design.c),
            ("--k", cmd.design.k),
        ];
        if let Some((flag, _)) = plant_flags.iter().find(|(_, v)| v.is_some()) {
            bail!("{flag} cannot be combined with --a and --d: give (a, d) or the plant, not both");
        }
        let h = cmd.design.h.ok_or_else(|| anyhow!("missing --h"))?;
        return Ok(DrFamily::new(a, d, h)?);
    }
    if cmd.a.is_some() || cmd.d.is_some() {
        bail!("give both --a and --d, or the plant (--m --c --k [--kd]) and --h");
    }
    // a plant, a delay and the virtual damping: the family (5), without designing at any wd
    let config = cmd.design.config_or(Config::default)?;
    let (plant, h, virtual_damping) = cmd.design.loop_in(&config)?;
    Ok(analysis::design::family(&plant, h, virtual_damping)?)
}

/// `--json` output.
#[derive(Debug, Serialize)]
struct Output<'a> {
    boundary: &'a Boundary,
    /// `resolved`, or `vertex_cap` when the vertex cap coarsened a branch.
    status: TraceStatus,
    #[serde(skip_serializing_if = "Option::is_none")]
    membership: Option<&'a Membership>,
}

/// Membership of a point, decided two ways.
#[derive(Debug, Serialize)]
struct Membership {
    b1: f64,
    b2: f64,
    inside_polygon: bool,
    distance_to_boundary: f64,
    rhp_count: usize,
    status: &'static str,
    agree: bool,
}

/// Runs `drtk boundary`; returns false if the two membership answers disagree or the vertex
/// cap stopped the refinement.
pub fn run(cmd: &BoundaryCommand) -> anyhow::Result<bool> {
    let fam = family(cmd)?;
    let settings = TraceSettings {
        branches: cmd.branches,
        ..TraceSettings::default()
    };
    let b = fam.trace(&settings)?;
    let membership = match &cmd.point {
        Some(text) => {
            let bad = || anyhow!("--point '{text}': expected B1,B2");
            let (x, y) = text.split_once(',').ok_or_else(bad)?;
            let p = BoundaryPoint {
                b1: x.trim().parse().map_err(|_| bad())?,
                b2: y.trim().parse().map_err(|_| bad())?,
            };
            if !p.b1.is_finite() || !p.b2.is_finite() {
                return Err(bad());
            }
            let (rhp, status) = fam.rhp_count(p, &RootSettings::default())?;
            let inside = b.contains(p);
            Some(Membership {
                b1: p.b1,
                b2: p.b2,
                inside_polygon: inside,
                distance_to_boundary: b.distance(p),
                rhp_count: rhp,
                status: status.name(),
                agree: inside == (rhp == 0),
            })
        }
        None => None,
    };
    if let Some(path) = &cmd.csv {
        crate::tables::write_boundary(path, &b)?;
    }
    if cmd.json {
        let out = Output {
            boundary: &b,
            status: b.status(),
            membership: membership.as_ref(),
        };
        println!("{}", serde_json::to_string(&out)?);
    } else {
        let v = &b.curve.vertices;
        println!(
            "dGamma for a = {}, d = {}, h = {}: w_hat = {} rad/s, {} vertices",
            sig(fam.a, 8),
            sig(fam.d, 8),
            fam.h,
            sig(b.w_hat, 10),
            v.len()
        );
        println!(
            "  curve from (b1, b2) = ({}, {}) at w = 0 to ({}, {}) at w_hat, closed by b1 = {}",
            sig(v[0].b1, 8),
            sig(v[0].b2, 8),
            sig(v[v.len() - 1].b1, 8),
            sig(v[v.len() - 1].b2, 8),
            sig(b.line_b1, 8)
        );
        for br in &b.branches {
            println!(
                "  branch {}: w in [{}, {}], {} vertices, crossing moves {} roots",
                br.index,
                sig(br.w_range[0], 6),
                sig(br.w_range[1], 6),
                br.vertices.len(),
                br.crossing_roots
            );
        }
        if let Some(m) = &membership {
            println!(
                "  point ({}, {}): {} by the polygon (distance {} to the boundary); {} roots in the right half-plane ({}): {}",
                m.b1,
                m.b2,
                if m.inside_polygon {
                    "inside"
                } else {
                    "outside"
                },
                sig(m.distance_to_boundary, 4),
                m.rhp_count,
                m.status,
                if m.agree { "agree" } else { "DISAGREE" }
            );
        }
        if b.status() == TraceStatus::VertexCap {
            println!(
                "  VERTEX CAP: the cap of {} vertices stopped the refinement; parts of the curve are coarser than asked",
                settings.max_vertices
            );
        }
        if let Some(path) = &cmd.csv {
            println!("  written: {}", path.display());
        }
    }
    Ok(membership.is_none_or(|m| m.agree) && b.status() == TraceStatus::Resolved)
}
