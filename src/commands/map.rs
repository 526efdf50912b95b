//! `drtk map`: the admissible design space over a grid of (h, zeta_bar, wd).

use analysis::admissible::{MapGrid, MapPoint, MapSettings, map, sampled_map};
use analysis::plant::Plant;
use analysis::simulate::{SampledPoint, SampledSpec, VelocityEstimate};
use anyhow::{Context, anyhow, bail};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use sweeps::axis::Axis;

/// `drtk map` flags.
#[derive(Debug, Clone, Args)]
pub struct MapCommand {
    /// Mass m in kg.
    #[arg(long, allow_negative_numbers = true)]
    m: f64,
    /// Damping c in N s/m.
    #[arg(long, allow_negative_numbers = true)]
    c: f64,
    /// Stiffness k in N/m.
    #[arg(long, allow_negative_numbers = true)]
    k: f64,
    /// Delays h in s: start:stop:count, log:start:stop:count or a list.
    #[arg(long, value_name = "AXIS", allow_hyphen_values = true)]
    h: String,
    /// Closed-loop damping ratios zeta_bar (kd = 2 (zeta_bar - zeta) m wn); default 0.5.
    #[arg(
        long,
        value_name = "AXIS",
        default_value = "0.5",
        allow_hyphen_values = true
    )]
    zeta_bar: String,
    /// Design frequencies wd in rad/s.
    #[arg(long, value_name = "AXIS", allow_hyphen_values = true)]
    wd: String,
    /// Floor of the certified root search: every root with Re s >= -F/h is found.
    #[arg(long, value_name = "F", default_value_t = 5.0)]
    floor_factor: f64,
    /// Frequency band LO,HI in rad/s for wd (the paper's platform: 0,50.26).
    #[arg(long, value_name = "LO,HI")]
    band: Option<String>,
    /// Largest |g1| in N/m.
    #[arg(long)]
    max_g1: Option<f64>,
    /// Largest |g2| in N s/m.
    #[arg(long)]
    max_g2: Option<f64>,
    /// Refuse grids with more points (large maps belong to `drtk sweep`).
    #[arg(long, default_value_t = 10_000_000)]
    max_points: usize,
    /// Output CSV, one row per point; a JSON sidecar FILE.json records inputs and settings.
    #[arg(long, value_name = "FILE", default_value = "out/map.csv")]
    out: PathBuf,
    /// Also evaluate every point as the sampled controller implements it:
    /// `fs=HZ[,fc=HZ|none|exact][,velocity=filter|difference|exact][,latency=N]` (default
    /// fc=100, velocity=filter, latency=0; docs/theory.md 9.5). Adds the columns sampled_growth_rate,
    /// sampled_frequency, sampled_decay_margin, sampled_outside_count, sampled_is_dr,
    /// compensable, sampled_status.
    #[arg(long, value_name = "SPEC")]
    sampled: Option<String>,
}

/// The sidecar: everything needed to reproduce the CSV.
#[derive(Debug, Serialize)]
struct Sidecar<'a> {
    tool: &'static str,
    tool_version: &'static str,
    plant: Plant,
    axes: [(&'static str, &'a str); 3],
    grid_points: usize,
    settings: &'a MapSettings,
    columns: &'static str,
    summary: Summary,
}

/// Counts over the map.
#[derive(Debug, Default, Serialize)]
struct Summary {
    points: usize,
    verified: usize,
    delayed_resonators: usize,
    theorem_applies: usize,
    contradicts_theorem: usize,
    dr_below_theorem: usize,
    invalid: usize,
    seconds: f64,
}

/// Parses `fs=1000,fc=100,velocity=filter,latency=0`: one implementation
/// ([`crate::implementation`], the paper's 100 Hz filter by default).
pub fn parse_sampled(text: &str) -> anyhow::Result<SampledSpec> {
    let grid = crate::implementation::parse(text, VelocityEstimate::Filtered { cutoff_hz: 100.0 })?;
    crate::implementation::single(&grid, text)
}

fn axis(name: &str, text: &str) -> anyhow::Result<Axis> {
    Axis::parse(text).with_context(|| format!("--{name}"))
}

/// The hard limit on `--max-points`: a map holds every point in memory (a few hundred bytes
/// each), so larger studies belong to `drtk sweep`, which streams them to disk in chunks.
const MAX_POINTS_LIMIT: usize = 100_000_000;

/// Runs `drtk map`; returns false if some point could not be verified.
pub fn run(cmd: &MapCommand) -> anyhow::Result<bool> {
    let plant = Plant::new(cmd.m, cmd.c, cmd.k)?;
    let sampled = cmd.sampled.as_deref().map(parse_sampled).transpose()?;
    if cmd.max_points > MAX_POINTS_LIMIT {
        bail!(
            "--max-points = {}: must be <= {MAX_POINTS_LIMIT}",
            cmd.max_points
        );
    }
    let (h, zeta_bar, wd) = (
        axis("h", &cmd.h)?,
        axis("zeta-bar", &cmd.zeta_bar)?,
        axis("wd", &cmd.wd)?,
    );
    // sizes before work: the product is checked before any axis is expanded
    let points = h
        .len()
        .checked_mul(zeta_bar.len())
        .and_then(|n| n.checked_mul(wd.len()))
        .filter(|&n| n <= cmd.max_points)
        .ok_or_else(|| {
            anyhow!(
                "the grid has {} x {} x {} points, more than --max-points {}",
                h.len(),
                zeta_bar.len(),
                wd.len(),
                cmd.max_points
            )
        })?;
    let grid = MapGrid {
        h: h.values(),
        zeta_bar: zeta_bar.values(),
        wd: wd.values(),
    };
    debug_assert_eq!(grid.len(), points);
    let band = match &cmd.band {
        Some(text) => {
            let bad = || anyhow!("--band '{text}': expected LO,HI with LO < HI");
            let (lo, hi) = text.split_once(',').ok_or_else(bad)?;
            let (lo, hi): (f64, f64) = (
                lo.trim().parse().map_err(|_| bad())?,
                hi.trim().parse().map_err(|_| bad())?,
            );
            if !lo.is_finite() || !hi.is_finite() || lo >= hi {
                return Err(bad());
            }
            Some([lo, hi])
        }
        None => None,
    };
    let settings = MapSettings {
        floor_factor: cmd.floor_factor,
        band,
        max_g1: cmd.max_g1,
        max_g2: cmd.max_g2,
        ..MapSettings::default()
    };
    let start = std::time::Instant::now();
    let points = map(&plant, &grid, &settings)?;
    let seconds = start.elapsed().as_secs_f64();
    let mut s = Summary {
        points: points.len(),
        seconds,
        ..Summary::default()
    };
    for p in &points {
        s.verified += usize::from(p.status == "verified");
        s.delayed_resonators += usize::from(p.is_dr);
        s.theorem_applies += usize::from(p.theorem_applies);
        s.contradicts_theorem += usize::from(p.contradicts_theorem);
        s.dr_below_theorem += usize::from(p.is_dr && p.zeta_bar < 0.5);
        s.invalid += usize::from(p.status.starts_with("invalid"));
    }
    if let Some(dir) = cmd.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let sampled_points = match &sampled {
        Some(spec) => {
            let start = std::time::Instant::now();
            let sp = sampled_map(&plant, &points, spec);
            let ok: Vec<&SampledPoint> = sp.iter().filter(|p| p.sampled_status == "ok").collect();
            println!(
                "sampled at {} Hz ({:?}, latency {}): {} points in {:.2} s, {} resonators with the nominal gains, {} compensable, {} invalid",
                spec.fs,
                spec.velocity,
                spec.latency,
                sp.len(),
                start.elapsed().as_secs_f64(),
                ok.iter().filter(|p| p.sampled_is_dr).count(),
                ok.iter().filter(|p| p.compensable).count(),
                sp.len() - ok.len()
            );
            Some(sp)
        }
        None => None,
    };
    match &sampled_points {
        Some(sp) => write_sampled_points(&cmd.out, &points, sp)?,
        None => write_points(&cmd.out, &points)?,
    }
    let sidecar_path = cmd.out.with_extension("json");
    let all_verified = s.verified + s.invalid == s.points;
    println!(
        "{} points in {:.2} s ({:.0} points/s): {} verified, {} delayed resonators ({} with zeta_bar < 0.5), Theorem 1 applies at {}, contradicted at {}, {} invalid",
        s.points,
        seconds,
        s.points as f64 / seconds.max(1e-9),
        s.verified,
        s.delayed_resonators,
        s.dr_below_theorem,
        s.theorem_applies,
        s.contradicts_theorem,
        s.invalid
    );
    let sidecar = Sidecar {
        tool: "drtk map",
        tool_version: env!("CARGO_PKG_VERSION"),
        plant,
        axes: [("h", &cmd.h), ("zeta_bar", &cmd.zeta_bar), ("wd", &cmd.wd)],
        grid_points: grid.len(),
        settings: &settings,
        columns: "see analysis::admissible::MapPoint",
        summary: s,
    };
    crate::output::write_file(
        &sidecar_path,
        (serde_json::to_string_pretty(&sidecar)? + "\n").as_bytes(),
    )?;
    println!(
        "written: {} and {}",
        cmd.out.display(),
        sidecar_path.display()
    );
    Ok(all_verified)
}

/// The map's CSV with the sampled columns appended to every row.
fn write_sampled_points(
    path: &std::path::Path,
    points: &[MapPoint],
    sampled: &[SampledPoint],
) -> anyhow::Result<()> {
    // the map's own columns as serde writes them, then the sampled ones
    let mut base = csv::Writer::from_writer(Vec::new());
    for p in points {
        base.serialize(p)?;
    }
    let bytes = base.into_inner().map_err(|e| anyhow!("{e}"))?;
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let mut w = crate::output::csv_writer();
    let mut header: Vec<String> = reader.headers()?.iter().map(String::from).collect();
    header.extend(SampledPoint::COLUMNS.map(String::from));
    w.write_record(&header)?;
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    for (record, s) in reader.records().zip(sampled) {
        let mut row: Vec<String> = record?.iter().map(String::from).collect();
        row.extend([
            opt(s.sampled_growth_rate),
            opt(s.sampled_frequency),
            opt(s.sampled_decay_margin),
            s.sampled_outside_count
                .map_or(String::new(), |n| n.to_string()),
            s.sampled_is_dr.to_string(),
            s.compensable.to_string(),
            s.sampled_status.clone(),
        ]);
        w.write_record(&row)?;
    }
    crate::output::finish_csv(path, w)
}

/// Writes map points as CSV, one row per point, in grid order.
pub fn write_points(path: &std::path::Path, points: &[MapPoint]) -> anyhow::Result<()> {
    let mut w = crate::output::csv_writer();
    for p in points {
        w.serialize(p)?;
    }
    crate::output::finish_csv(path, w)
}
