//! `drtk sweep`: parameter studies from a spec file, on a laptop (rayon) or as a Slurm job array.

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};
use std::time::Duration;
use sweeps::plan::Shard;
use sweeps::run::{Progress, RunOptions};
use sweeps::slurm::SlurmOptions;
use sweeps::spec::Spec;

/// `drtk sweep` subcommands.
#[derive(Debug, Clone, Args)]
pub struct SweepCommand {
    #[command(subcommand)]
    action: Action,
}

#[derive(Debug, Clone, Subcommand)]
enum Action {
    /// Run a spec (or shard k/n of it); finished chunks are skipped, so a rerun resumes.
    Run(RunArgs),
    /// Merge every chunk of DIR into DIR/results.csv with the sidecar DIR/results.json.
    Merge {
        /// The sweep's output directory.
        dir: PathBuf,
    },
    /// Which chunks (id ranges) of DIR are complete, missing or damaged, and the shards'
    /// statistics.
    Status {
        /// The sweep's output directory.
        dir: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write Slurm scripts for SPEC: a job array of `drtk sweep run` and a dependent merge.
    Slurm(SlurmArgs),
}

#[derive(Debug, Clone, Args)]
struct RunArgs {
    /// The spec file (TOML).
    spec: PathBuf,
    /// Run shard k of n (0 <= k < n); default from SLURM_ARRAY_TASK_ID/COUNT/MIN, else 0/1.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Threads; default SLURM_CPUS_PER_TASK, else every core.
    #[arg(long)]
    threads: Option<usize>,
    /// Output directory instead of the spec's output.dir.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Progress as log lines every S seconds (default: a bar on a terminal, lines every 30 s
    /// otherwise).
    #[arg(long, value_name = "S")]
    log_every: Option<f64>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Clone, Args)]
struct SlurmArgs {
    /// The spec file (TOML).
    spec: PathBuf,
    /// Array tasks (shards).
    #[arg(long)]
    tasks: usize,
    /// CPUs per task (threads of each shard).
    #[arg(long, default_value_t = 1)]
    cpus_per_task: usize,
    /// Time limit per task, e.g. 01:00:00.
    #[arg(long)]
    time: Option<String>,
    /// Partition.
    #[arg(long)]
    partition: Option<String>,
    /// Job name.
    #[arg(long, default_value = "drtk-sweep")]
    job_name: String,
    /// Also submit: run the generated submit.sh (needs sbatch).
    #[arg(long)]
    submit: bool,
    /// Output directory instead of the spec's output.dir (the tasks write and the merge
    /// reads there; the scripts go to DIR/slurm/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

fn load(path: &Path) -> anyhow::Result<(Spec, String)> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the spec {}", path.display()))?;
    let spec = Spec::parse(&text, &path.display().to_string())?;
    Ok((spec, text))
}

/// The most threads a shard runs (far above any node's cores; a larger number is a typo).
const MAX_THREADS: usize = 1024;

fn env(name: &str) -> Option<String> {
    std::env::var(name).ok().filter(|v| !v.is_empty())
}

/// Runs `drtk sweep`.
pub fn run(cmd: &SweepCommand) -> anyhow::Result<bool> {
    match &cmd.action {
        Action::Run(a) => run_shard(a),
        Action::Merge { dir } => {
            let s = sweeps::merge::merge(dir)?;
            println!(
                "merged {} points ({} failed) of spec {} into {}",
                s.sweep.points,
                s.failed,
                &s.sweep.spec_hash[..12],
                dir.join("results.csv").display()
            );
            Ok(s.failed == 0)
        }
        Action::Status { dir, json } => {
            let s = sweeps::merge::status(dir)?;
            if *json {
                println!("{}", serde_json::to_string_pretty(&s)?);
            } else {
                println!(
                    "spec {}: {} points in {} chunks, {} complete, {} missing, {} damaged{}",
                    &s.spec_hash[..12],
                    s.points,
                    s.chunks,
                    s.complete,
                    s.missing.len(),
                    s.damaged.len(),
                    if s.merged { "; merged" } else { "" }
                );
                for (c, [a, b], why) in s.damaged.iter().take(50) {
                    println!("  damaged chunk {c}: ids {a}..{}: {why}", b - 1);
                }
                for (c, [a, b]) in s.missing.iter().take(50) {
                    let owners: Vec<String> = s
                        .shards
                        .iter()
                        .filter(|sh| c % sh.n == sh.k)
                        .map(|sh| format!("{}/{}", sh.k, sh.n))
                        .collect();
                    println!(
                        "  missing chunk {c}: ids {a}..{}{}",
                        b - 1,
                        if owners.is_empty() {
                            String::new()
                        } else {
                            format!(" (shard {})", owners.join(", "))
                        }
                    );
                }
                for sh in &s.shards {
                    println!(
                        "  shard {}/{}: {} chunks, {} computed in the last run ({:.1} s, {:.0} points/s, {} threads), {} failed points",
                        sh.k,
                        sh.n,
                        sh.chunks,
                        sh.chunks_computed,
                        sh.seconds,
                        sh.points_per_second,
                        sh.threads,
                        sh.failed
                    );
                }
                for f in &s.foreign {
                    println!("  shard file of another spec: {}", f.display());
                }
            }
            Ok(s.missing.is_empty() && s.damaged.is_empty() && s.foreign.is_empty())
        }
        Action::Slurm(a) => slurm(a),
    }
}

fn run_shard(a: &RunArgs) -> anyhow::Result<bool> {
    let (spec, text) = load(&a.spec)?;
    let shard = match &a.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::from_slurm(env)?.unwrap_or(Shard::ALL),
    };
    let threads = match (a.threads, env("SLURM_CPUS_PER_TASK")) {
        (Some(t), _) if !(1..=MAX_THREADS).contains(&t) => {
            bail!("--threads = {t}: must be in [1, {MAX_THREADS}]")
        }
        (Some(t), _) => Some(t),
        (None, Some(c)) => Some(
            c.parse()
                .with_context(|| format!("SLURM_CPUS_PER_TASK = '{c}' is not a number"))?,
        ),
        (None, None) => None,
    };
    let progress = match (a.quiet, a.log_every) {
        (true, _) => Progress::Quiet,
        (false, Some(_)) => Progress::Log,
        (false, None) => Progress::Auto,
    };
    let log_interval = match a.log_every {
        Some(s) if (0.1..=86_400.0).contains(&s) => Duration::from_secs_f64(s),
        Some(s) => bail!(
            "--log-every = {}: must be in [0.1, 86400] s",
            analysis::check::Short(s)
        ),
        None => Duration::from_secs(30),
    };
    let options = RunOptions {
        shard,
        threads,
        progress,
        log_interval,
        dir: a.out.clone(),
    };
    let stats = sweeps::run::run(&spec, &text, &options)?;
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(&spec.output.dir));
    println!(
        "shard {shard}: {} points in {} chunks ({} computed, {} already complete) in {:.2} s, {:.0} points/s on {} threads; {} failed; results in {}",
        stats.points,
        stats.chunks,
        stats.chunks_computed,
        stats.chunks_skipped,
        stats.seconds,
        stats.points_per_second,
        stats.threads,
        stats.failed,
        dir.display()
    );
    if stats.failed > 0 {
        eprintln!(
            "drtk: {} points failed: their rows have status 'failed' and the error",
            stats.failed
        );
    }
    Ok(stats.failed == 0)
}

fn slurm(a: &SlurmArgs) -> anyhow::Result<bool> {
    let (spec, _) = load(&a.spec)?;
    let cwd = std::env::current_dir().context("no working directory")?;
    let exe = std::env::current_exe().context("cannot locate the drtk binary")?;
    let spec_path = std::fs::canonicalize(&a.spec)
        .with_context(|| format!("cannot resolve {}", a.spec.display()))?;
    let out_dir = cwd.join(a.out.as_deref().unwrap_or(Path::new(&spec.output.dir)));
    let options = SlurmOptions {
        tasks: a.tasks,
        cpus_per_task: a.cpus_per_task,
        time: a.time.clone(),
        partition: a.partition.clone(),
        job_name: a.job_name.clone(),
    };
    options.validate()?;
    let scripts = sweeps::slurm::write_scripts(&exe, &spec_path, &cwd, &out_dir, &options)
        .with_context(|| format!("cannot write the scripts under {}", out_dir.display()))?;
    println!(
        "wrote {} ({} tasks of {} CPUs), {} and {}",
        scripts.array.display(),
        a.tasks,
        a.cpus_per_task,
        scripts.merge.display(),
        scripts.submit.display()
    );
    if a.submit {
        let out = std::process::Command::new("bash")
            .arg(&scripts.submit)
            .output()
            .context("cannot run bash for submit.sh")?;
        if !out.status.success() {
            bail!(
                "submission failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            );
        }
        print!("{}", String::from_utf8_lossy(&out.stdout));
    }
    Ok(true)
}
