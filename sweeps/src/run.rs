//! Running a shard: chunks in parallel, each written to a temporary file and renamed into place
//! when complete, finished chunks skipped (resume), a point's failure recorded in its row.
//!
//! The output directory holds
//! - `sweep.json`: the spec, its hash, the columns and the number of points and chunks;
//! - `spec.toml`: the spec's text as given;
//! - `chunks/chunk-<c>-<hash12>.csv`: chunk `c` (6 digits), header and one row per id;
//! - `shards/shard-<k>-of-<n>.json`: statistics of the last run of each shard.

use crate::analyses::{Analysis, State, write_number};
use crate::layout::io;
pub use crate::layout::{Layout, RunError, ShardStats, SweepFile, read_sweep_file};
use crate::plan::{Plan, Shard};
use crate::spec::Spec;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Progress {
    /// A progress bar on a terminal, log lines otherwise.
    #[default]
    Auto,
    /// Log lines on stderr every interval (Slurm logs).
    Log,
    /// Nothing.
    Quiet,
}

/// Options of [`run`].
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The shard to run.
    pub shard: Shard,
    /// Threads (default: rayon's, i.e. the number of cores).
    pub threads: Option<usize>,
    /// Progress display.
    pub progress: Progress,
    /// Interval of log lines.
    pub log_interval: Duration,
    /// The output directory (default: the spec's).
    pub dir: Option<PathBuf>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            shard: Shard::ALL,
            threads: None,
            progress: Progress::Auto,
            log_interval: Duration::from_secs(30),
            dir: None,
        }
    }
}

pub use crate::write::write_atomic;

/// The output directory of a spec, and its `sweep.json` content (written when absent; a
/// different spec's directory is refused).
pub fn prepare(spec: &Spec, text: &str, dir: &Path) -> Result<(Layout, SweepFile), RunError> {
    let analysis = Analysis::new(spec)?;
    let plan = Plan::new(spec);
    let hash = spec.hash();
    let mut columns: Vec<String> = vec!["id".into()];
    columns.extend(plan.names.iter().cloned());
    columns.extend(analysis.columns());
    columns.extend(["status".into(), "error".into()]);
    let file = SweepFile {
        spec: spec.clone(),
        spec_hash: hash.clone(),
        columns,
        points: plan.len(),
        chunks: plan.chunks(),
        tool_version: env!("CARGO_PKG_VERSION").into(),
    };
    let layout = Layout::new(dir, &hash);
    for d in [layout.dir.clone(), layout.chunk_dir(), layout.shard_dir()] {
        std::fs::create_dir_all(&d).map_err(io(&d))?;
    }
    if layout.sweep_file().exists() {
        let theirs = read_sweep_file(dir)?;
        crate::integrity::verify_sweep_file(dir, &theirs)?;
        if theirs.spec_hash != hash {
            return Err(RunError::DifferentSpec {
                dir: dir.to_path_buf(),
                ours: hash,
                theirs: theirs.spec_hash,
            });
        }
    } else {
        let json = serde_json::to_vec_pretty(&file).expect("serialises");
        write_atomic(&layout.sweep_file(), &json)?;
        write_atomic(&dir.join("spec.toml"), text.as_bytes())?;
    }
    Ok((layout, file))
}

/// The status of a point whose analysis failed (its `error` cell says why).
const FAILED: &str = analysis::record::Verdict::Failed.name();

/// The CSV bytes of chunk `c` (header and rows), its number of failed points and of rows. A
/// point whose results are not all finite is recorded as failed: a record never holds NaN or inf.
fn compute_chunk(
    plan: &Plan,
    analysis: &Analysis,
    columns: &[String],
    c: usize,
    done: &AtomicUsize,
) -> (Vec<u8>, usize, usize) {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut rows = 0;
    w.write_record(columns).expect("in memory");
    let mut state = State::default();
    let mut failed = 0;
    let results = columns.len() - 2 - 1 - plan.names.len();
    for id in plan.chunk_ids(c) {
        let put = |w: &mut csv::Writer<Vec<u8>>| -> csv::Result<()> {
            w.write_field(id.to_string())?;
            for x in plan.values(id) {
                write_number(w, x)?;
            }
            Ok(())
        };
        put(&mut w).expect("in memory");
        rows += 1;
        let evaluated = analysis
            .evaluate(&plan.params(id), &mut state)
            .and_then(|o| {
                if o.values.iter().all(crate::analyses::Cell::is_finite) {
                    Ok(o)
                } else {
                    Err("a result is not finite (NaN or infinite)".into())
                }
            });
        match evaluated {
            Ok(outcome) => {
                debug_assert_eq!(outcome.values.len(), results);
                for v in &outcome.values {
                    v.write(&mut w).expect("in memory");
                }
                w.write_record([outcome.status.as_str(), ""])
                    .expect("in memory");
            }
            Err(e) => {
                failed += 1;
                for _ in 0..results {
                    w.write_field("").expect("in memory");
                }
                w.write_record([FAILED, e.as_str()]).expect("in memory");
            }
        }
        done.fetch_add(1, Ordering::Relaxed);
    }
    (w.into_inner().expect("in memory"), failed, rows)
}

/// Failed points recorded in a complete chunk file.
fn failures_in(path: &Path) -> Result<usize, RunError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| RunError::Corrupt {
        path: path.into(),
        why: e.to_string(),
    })?;
    let headers = r.headers().map_err(|e| RunError::Corrupt {
        path: path.into(),
        why: e.to_string(),
    })?;
    let status = headers.len().saturating_sub(2);
    let mut failed = 0;
    for rec in r.records() {
        let rec = rec.map_err(|e| RunError::Corrupt {
            path: path.into(),
            why: e.to_string(),
        })?;
        failed += usize::from(rec.get(status) == Some(FAILED));
    }
    Ok(failed)
}

/// Runs one shard of `spec` (its `text` is stored beside the results) and returns its
/// statistics, also written to `shards/`.
pub fn run(spec: &Spec, text: &str, options: &RunOptions) -> Result<ShardStats, RunError> {
    let dir = options
        .dir
        .clone()
        .unwrap_or_else(|| PathBuf::from(&spec.output.dir));
    let (layout, file) = prepare(spec, text, &dir)?;
    crate::integrity::remove_stale_temporaries(&layout);
    let analysis = Analysis::new(spec)?;
    let plan = Plan::new(spec);
    let mine = plan.shard_chunks(options.shard);
    // only chunks whose receipt matches their bytes are skipped: damaged or incomplete ones
    // are computed again
    let (done_chunks, todo): (Vec<usize>, Vec<usize>) = mine.iter().partition(|&&c| {
        crate::integrity::chunk_state(&layout, &file, c) == crate::integrity::ChunkState::Complete
    });
    let points: usize = mine.iter().map(|&c| plan.chunk_ids(c).len()).sum();
    let todo_points: usize = todo.iter().map(|&c| plan.chunk_ids(c).len()).sum();
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(t) = options.threads {
            b = b.num_threads(t);
        }
        b.build().expect("a thread pool")
    };
    let threads = pool.current_num_threads();
    let done = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let start = Instant::now();
    let label = format!("shard {}", options.shard);
    let results: Vec<Result<usize, RunError>> = std::thread::scope(|scope| {
        let reporter = spawn_progress(
            scope,
            options.progress,
            options.log_interval,
            &label,
            todo_points,
            &done,
            &stop,
        );
        let results = pool.install(|| {
            use rayon::prelude::*;
            todo.par_iter()
                .map(|&c| {
                    let (bytes, failed, rows) =
                        compute_chunk(&plan, &analysis, &file.columns, c, &done);
                    crate::integrity::write_chunk(&layout, &file, c, rows, &bytes)?;
                    Ok(failed)
                })
                .collect()
        });
        stop.store(true, Ordering::Relaxed);
        if let Some(r) = reporter {
            r.join().ok();
        }
        results
    });
    let mut failed = 0;
    for r in results {
        failed += r?;
    }
    for &c in &done_chunks {
        failed += failures_in(&layout.chunk(c))?;
    }
    let seconds = start.elapsed().as_secs_f64();
    let stats = ShardStats {
        spec_hash: file.spec_hash.clone(),
        k: options.shard.k,
        n: options.shard.n,
        chunks: mine.len(),
        chunks_computed: todo.len(),
        chunks_skipped: done_chunks.len(),
        points,
        points_computed: todo_points,
        failed,
        seconds,
        points_per_second: if seconds > 0.0 {
            todo_points as f64 / seconds
        } else {
            0.0
        },
        threads,
        tool_version: env!("CARGO_PKG_VERSION").into(),
    };
    let json = serde_json::to_vec_pretty(&stats).expect("serialises");
    write_atomic(&layout.shard(options.shard), &json)?;
    Ok(stats)
}

/// Shows the progress of `done` out of `total` points on standard error until `stop` is set
/// (a bar on a terminal, a log line every `interval` otherwise, and a last line at the end), on
/// a thread of `scope`; `None` for [`Progress::Quiet`]. Shared by sweeps and `drtk map`.
pub fn spawn_progress<'s>(
    scope: &'s std::thread::Scope<'s, '_>,
    progress: Progress,
    interval: Duration,
    label: &'s str,
    total: usize,
    done: &'s AtomicUsize,
    stop: &'s AtomicBool,
) -> Option<std::thread::ScopedJoinHandle<'s, ()>> {
    let bar = match progress {
        Progress::Quiet => return None,
        Progress::Auto => std::io::stderr().is_terminal(),
        Progress::Log => false,
    };
    Some(scope.spawn(move || {
        let start = Instant::now();
        if bar {
            let pb = indicatif::ProgressBar::new(total as u64);
            pb.set_style(
                indicatif::ProgressStyle::with_template(
                    "{prefix} [{bar:40}] {pos}/{len} points, {per_sec}, {eta} left",
                )
                .expect("a valid template")
                .progress_chars("=> "),
            );
            pb.set_prefix(label.to_string());
            while !stop.load(Ordering::Relaxed) {
                pb.set_position(done.load(Ordering::Relaxed) as u64);
                std::thread::sleep(Duration::from_millis(100));
            }
            pb.set_position(done.load(Ordering::Relaxed) as u64);
            pb.finish();
        } else {
            let mut last = Instant::now();
            let line = |n: usize| {
                let t = start.elapsed().as_secs_f64();
                let rate = n as f64 / t.max(1e-9);
                let left = (total - n.min(total)) as f64 / rate.max(1e-9);
                eprintln!(
                    "{label}: {n}/{total} points ({:.1} %), {rate:.0} points/s, {left:.0} s left",
                    100.0 * n as f64 / total.max(1) as f64
                );
            };
            while !stop.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(50));
                if last.elapsed() >= interval {
                    line(done.load(Ordering::Relaxed));
                    last = Instant::now();
                }
            }
            line(done.load(Ordering::Relaxed));
        }
    }))
}
