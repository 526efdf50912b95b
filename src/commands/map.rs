//! `drtk map`: the admissible design space over a grid of (h, zeta_bar, wd).

use analysis::admissible::{
    MAX_MAP_POINTS, MapGrid, MapPoint, MapSettings, Streamed, map_streamed, sampled_map,
};
use analysis::plant::Plant;
use analysis::record::Verdict;
use analysis::sampled::{SampledPoint, SampledSpec, VelocityEstimate};
use anyhow::{Context, anyhow, bail};
use clap::Args;
use serde::Serialize;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;
use sweeps::axis::Axis;
use sweeps::run::{Progress, spawn_progress};
use sweeps::write::AtomicWriter;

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
    /// Delays h in s: start:stop:count, log:start:stop:count or a list (the paper's law).
    #[arg(
        long,
        value_name = "AXIS",
        allow_hyphen_values = true,
        required_unless_present = "law"
    )]
    h: Option<String>,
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
    /// Map another DR law instead of the paper's: acceleration or distributed (with
    /// --window), designed and certified at every wd as `drtk design --law` does (columns wd,
    /// window, g, tau, branch, decay_margin, strongly_stable, chain_abscissa, status).
    #[arg(long, value_enum, conflicts_with_all = ["h", "sampled"])]
    law: Option<crate::config::LawArg>,
    /// The distributed law's windows T in s (an axis, as --wd).
    #[arg(
        long,
        value_name = "AXIS",
        allow_hyphen_values = true,
        requires = "law"
    )]
    window: Option<String>,
    /// Delay branches certified per point (--law; default 5, at most 100).
    #[arg(long, requires = "law")]
    branches: Option<usize>,
}

/// `drtk map --law acceleration|distributed`: every point's design as CSV (in memory: at
/// most [`analysis::laws::MAX_LAW_MAP_POINTS`] rows); false if some point is not a verified
/// resonator or could not be tuned.
fn run_law(cmd: &MapCommand, plant: &Plant, law: crate::config::LawArg) -> anyhow::Result<bool> {
    use crate::config::LawArg;
    use analysis::laws::{LawMapGrid, law_map};
    let distributed = match law {
        LawArg::Acceleration => {
            if cmd.window.is_some() {
                bail!("--window belongs to --law distributed");
            }
            false
        }
        LawArg::Distributed => true,
        other => bail!(
            "--law {}: drtk map maps the paper's law with --h, or --law acceleration or distributed",
            other.name()
        ),
    };
    let wd = axis("wd", &cmd.wd)?;
    let windows = match (&cmd.window, distributed) {
        (Some(text), _) => axis("window", text)?,
        (None, true) => bail!("missing --window: the distributed law's averaging windows, s"),
        (None, false) => axis("window", "0")?,
    };
    let points = if distributed {
        wd.len().checked_mul(windows.len())
    } else {
        Some(wd.len())
    }
    .filter(|&n| n <= cmd.max_points)
    .ok_or_else(|| {
        anyhow!(
            "the grid has more points than --max-points {}",
            cmd.max_points
        )
    })?;
    let grid = LawMapGrid {
        distributed,
        wd: wd.values(),
        windows: if distributed {
            windows.values()
        } else {
            Vec::new()
        },
        branches: cmd
            .branches
            .unwrap_or(analysis::absorption::DEFAULT_BRANCHES),
    };
    grid.validate()?;
    debug_assert_eq!(grid.len(), points);
    let rows = law_map(plant, &grid, &analysis::roots::RootSettings::default())?;
    if let Some(dir) = cmd.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut csv = csv::Writer::from_writer(Vec::new());
    for r in &rows {
        csv.serialize(r)?;
    }
    let bytes = csv.into_inner().map_err(|e| anyhow!("{e}"))?;
    crate::output::write_file(&cmd.out, &bytes)?;
    let verified = rows
        .iter()
        .filter(|r| r.status.is(Verdict::Verified))
        .count();
    let weak = rows
        .iter()
        .filter(|r| r.status.is(Verdict::NotStronglyStable))
        .count();
    println!(
        "{} law: {} points, {verified} verified resonators, {weak} not strongly stable, {} otherwise; written: {}",
        law.name(),
        rows.len(),
        rows.len() - verified - weak,
        cmd.out.display()
    );
    Ok(rows.iter().all(|r| !r.status.is(Verdict::Invalid)) && verified > 0)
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

/// Runs `drtk map`; returns false if some point could not be verified or every point (or,
/// with `--sampled`, every sampled verdict) is invalid. Rows stream to the output as batches
/// finish (memory does not grow with the grid); a map of more than 1e5 points shows its
/// progress on standard error.
pub fn run(cmd: &MapCommand) -> anyhow::Result<bool> {
    let plant = Plant::new(cmd.m, cmd.c, cmd.k)?;
    if let Some(law) = cmd.law {
        return run_law(cmd, &plant, law);
    }
    let (sampled, grid, settings) = map_inputs(cmd)?;
    let start = std::time::Instant::now();
    let (mut s, sampled_count) = stream_map(cmd, &plant, &grid, &settings, sampled.as_ref())?;
    s.seconds = start.elapsed().as_secs_f64();
    if let Some(spec) = &sampled {
        println!(
            "sampled at {} Hz ({:?}, latency {}): {} points, {} resonators with the nominal gains, {} compensable, {} invalid",
            spec.fs,
            spec.velocity,
            spec.latency,
            sampled_count.points,
            sampled_count.resonators,
            sampled_count.compensable,
            sampled_count.invalid
        );
    }
    let sidecar_path = cmd.out.with_extension("json");
    let all_verified = s.verified + s.invalid == s.points
        && s.invalid < s.points
        && sampled_count.invalid < sampled_count.points.max(1);
    println!(
        "{} points in {:.2} s ({:.0} points/s): {} verified, {} delayed resonators ({} with zeta_bar < 0.5), Theorem 1 applies at {}, contradicted at {}, {} invalid",
        s.points,
        s.seconds,
        s.points as f64 / s.seconds.max(1e-9),
        s.verified,
        s.delayed_resonators,
        s.dr_below_theorem,
        s.theorem_applies,
        s.contradicts_theorem,
        s.invalid
    );
    if s.invalid == s.points {
        println!("every point is invalid: no design to map");
    } else if sampled_count.points > 0 && sampled_count.invalid == sampled_count.points {
        println!("every sampled verdict is invalid: the implementation fits no design of the grid");
    }
    let sidecar = Sidecar {
        tool: "drtk map",
        tool_version: env!("CARGO_PKG_VERSION"),
        plant,
        axes: [
            ("h", cmd.h.as_deref().unwrap_or_default()),
            ("zeta_bar", &cmd.zeta_bar),
            ("wd", &cmd.wd),
        ],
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

/// The map's inputs from the flags, every one checked before the output file is opened: the
/// sampled implementation, the grid (its size checked before any axis is expanded) and the
/// settings.
fn map_inputs(cmd: &MapCommand) -> anyhow::Result<(Option<SampledSpec>, MapGrid, MapSettings)> {
    let sampled = cmd.sampled.as_deref().map(parse_sampled).transpose()?;
    if let Some(spec) = &sampled {
        spec.validate().context("--sampled")?;
    }
    if cmd.max_points > MAX_MAP_POINTS {
        bail!(
            "--max-points = {}: must be <= {MAX_MAP_POINTS}",
            cmd.max_points
        );
    }
    let (h, zeta_bar, wd) = (
        axis("h", cmd.h.as_deref().unwrap_or_default())?,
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
    // every input is checked before the output file is opened
    settings.validate()?;
    grid.validate()?;
    Ok((sampled, grid, settings))
}

/// Evaluates the grid and streams its rows to the output as batches finish (atomically: an
/// interrupt or a failed write leaves the target as it was), with progress on standard error
/// for large maps; the summary counts.
fn stream_map(
    cmd: &MapCommand,
    plant: &Plant,
    grid: &MapGrid,
    settings: &MapSettings,
    sampled: Option<&SampledSpec>,
) -> anyhow::Result<(Summary, SampledCount)> {
    let points = grid.len();
    if let Some(dir) = cmd.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    stop_on_interrupt();
    let mut s = Summary::default();
    let mut sampled_count = SampledCount::default();
    let file = AtomicWriter::create(&cmd.out)
        .map_err(anyhow::Error::new)
        .with_context(|| format!("cannot write {}", cmd.out.display()))?;
    // without sampled columns serde writes the header with the first row; with them the
    // header is extended by hand (`write_batch`)
    let mut csv = csv::WriterBuilder::new()
        .has_headers(sampled.is_none())
        .from_writer(file);
    let mut failure: Option<anyhow::Error> = None;
    let done = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let label = format!("map {}", cmd.out.display());
    let ended = std::thread::scope(|scope| {
        let reporter = (points > PROGRESS_POINTS).then(|| {
            spawn_progress(
                scope,
                Progress::Auto,
                Duration::from_secs(10),
                &label,
                points,
                &done,
                &stop,
            )
        });
        let ended = map_streamed(plant, grid, settings, |batch| {
            if analysis::interrupt::requested() {
                return ControlFlow::Break(());
            }
            let written = write_batch(
                &mut csv,
                plant,
                batch,
                sampled,
                done.load(Ordering::Relaxed) == 0,
                &mut sampled_count,
            );
            if let Err(e) = written {
                failure = Some(e);
                return ControlFlow::Break(());
            }
            for p in batch {
                s.count(p);
            }
            done.fetch_add(batch.len(), Ordering::Relaxed);
            ControlFlow::Continue(())
        });
        stop.store(true, Ordering::Relaxed);
        if let Some(Some(r)) = reporter {
            r.join().ok();
        }
        ended
    });
    // an interrupt stops the map at its next check; the writer goes with its temporary
    if analysis::interrupt::requested() {
        bail!(
            "interrupted: nothing written ({} is left as it was)",
            cmd.out.display()
        );
    }
    let ended = ended?;
    if let Some(e) = failure {
        return Err(e.context(format!("cannot write {}", cmd.out.display())));
    }
    debug_assert_eq!(ended, Streamed::Complete);
    let file = csv
        .into_inner()
        .map_err(|e| anyhow!("cannot write {}: {}", cmd.out.display(), e.error()))?;
    file.commit()
        .map_err(anyhow::Error::new)
        .with_context(|| format!("cannot write {}", cmd.out.display()))?;
    Ok((s, sampled_count))
}

/// Ctrl-C (SIGINT) or SIGTERM during a map asks the library to stop
/// ([`analysis::interrupt`]) instead of killing the process, so that the unfinished CSV's
/// temporary is removed and the target is left as it was. Only `drtk map` does this: a sweep
/// must not record interrupted points as results (it resumes instead).
fn stop_on_interrupt() {
    #[cfg(unix)]
    {
        extern "C" fn on_signal(_: libc::c_int) {
            // a relaxed atomic store: async-signal-safe
            analysis::interrupt::request();
        }
        let handler = on_signal as extern "C" fn(libc::c_int);
        // SAFETY: installs a handler that only stores to an atomic
        unsafe {
            libc::signal(libc::SIGINT, handler as libc::sighandler_t);
            libc::signal(libc::SIGTERM, handler as libc::sighandler_t);
        }
    }
}

/// Maps larger than this show their progress.
const PROGRESS_POINTS: usize = 100_000;

/// Counts of the sampled verdicts.
#[derive(Debug, Default)]
struct SampledCount {
    points: usize,
    resonators: usize,
    compensable: usize,
    invalid: usize,
}

impl Summary {
    fn count(&mut self, p: &MapPoint) {
        self.points += 1;
        self.verified += usize::from(p.status.is(Verdict::Verified));
        self.delayed_resonators += usize::from(p.is_dr);
        self.theorem_applies += usize::from(p.theorem_applies);
        self.contradicts_theorem += usize::from(p.contradicts_theorem);
        self.dr_below_theorem += usize::from(p.is_dr && p.zeta_bar < 0.5);
        self.invalid += usize::from(p.status.is(Verdict::Invalid));
    }
}

/// Writes one batch of rows, the sampled columns appended (and the header extended before the
/// first batch) when `sampled` is given.
fn write_batch(
    csv: &mut csv::Writer<AtomicWriter>,
    plant: &Plant,
    batch: &[MapPoint],
    sampled: Option<&SampledSpec>,
    first: bool,
    count: &mut SampledCount,
) -> anyhow::Result<()> {
    let Some(spec) = sampled else {
        for p in batch {
            csv.serialize(p)?;
        }
        return Ok(());
    };
    // the map's own columns as serde writes them (header included), then the sampled ones
    let mut base = csv::Writer::from_writer(Vec::new());
    for p in batch {
        base.serialize(p)?;
    }
    let bytes = base.into_inner().map_err(|e| anyhow!("{}", e.error()))?;
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let mut header: Vec<String> = reader.headers()?.iter().map(String::from).collect();
    if first {
        header.extend(SampledPoint::COLUMNS.map(String::from));
        csv.write_record(&header)?;
    }
    let sp = sampled_map(plant, batch, spec)?;
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    for (record, s) in reader.records().zip(&sp) {
        count.points += 1;
        count.resonators += usize::from(s.sampled_is_dr && s.sampled_status.is(Verdict::Ok));
        count.compensable += usize::from(s.compensable && s.sampled_status.is(Verdict::Ok));
        count.invalid += usize::from(s.sampled_status.is(Verdict::Invalid));
        let mut row: Vec<String> = record?.iter().map(String::from).collect();
        row.extend([
            opt(s.sampled_growth_rate),
            opt(s.sampled_frequency),
            opt(s.sampled_decay_margin),
            s.sampled_outside_count
                .map_or(String::new(), |n| n.to_string()),
            s.sampled_is_dr.to_string(),
            s.compensable.to_string(),
            s.sampled_status.to_string(),
        ]);
        csv.write_record(&row)?;
    }
    Ok(())
}
