//! The file layer of a sweep's output directory: its layout, the records it holds
//! (`sweep.json`, shard statistics) and the error of every file operation. The run, the
//! integrity checks and the merge all read and write through it.

use crate::plan::Shard;
use crate::spec::Spec;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Why a run, merge or status cannot proceed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A file could not be read or written. (The cause is part of the message, not a
    /// separate source: a chain printed whole would say it twice.)
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
    /// A file is not what the sweep wrote.
    #[error("{path}: {why}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// The output directory holds results of another spec.
    #[error(
        "{dir} holds results of spec {theirs}, not of this spec ({ours}): use another output directory"
    )]
    DifferentSpec {
        /// The directory.
        dir: PathBuf,
        /// This spec's hash.
        ours: String,
        /// The directory's.
        theirs: String,
    },
    /// The spec's analysis cannot run.
    #[error(transparent)]
    Analysis(#[from] crate::analyses::AnalysisError),
    /// A shard of another spec, or missing chunks, at merge.
    #[error("{0}")]
    Incomplete(String),
}

pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |cause| RunError::Io {
        path: path.to_path_buf(),
        cause,
    }
}

/// What `sweep.json` records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepFile {
    /// The spec, parsed.
    pub spec: Spec,
    /// Its hash ([`Spec::hash`]).
    pub spec_hash: String,
    /// The CSV columns.
    pub columns: Vec<String>,
    /// Points.
    pub points: usize,
    /// Chunks.
    pub chunks: usize,
    /// The version of drtk that wrote it.
    pub tool_version: String,
}

/// Statistics of one run of a shard (`shards/shard-<k>-of-<n>.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardStats {
    /// The spec's hash.
    pub spec_hash: String,
    /// Shard index.
    pub k: usize,
    /// Shard count.
    pub n: usize,
    /// Chunks of this shard.
    pub chunks: usize,
    /// Chunks computed by this run.
    pub chunks_computed: usize,
    /// Chunks found complete and skipped.
    pub chunks_skipped: usize,
    /// Points of this shard.
    pub points: usize,
    /// Points computed by this run.
    pub points_computed: usize,
    /// Points of this shard whose analysis failed (in all its chunks).
    pub failed: usize,
    /// Wall time of this run, s.
    pub seconds: f64,
    /// Points computed per second.
    pub points_per_second: f64,
    /// Threads used.
    pub threads: usize,
    /// The version of drtk.
    pub tool_version: String,
}

/// The directory layout of a sweep's output.
#[derive(Debug, Clone)]
pub struct Layout {
    /// The output directory.
    pub dir: PathBuf,
    hash12: String,
}

impl Layout {
    /// The layout of `dir` for the spec hash `hash`.
    pub fn new(dir: &Path, hash: &str) -> Self {
        Self {
            dir: dir.to_path_buf(),
            hash12: hash[..12].to_string(),
        }
    }

    /// `sweep.json`.
    pub fn sweep_file(&self) -> PathBuf {
        self.dir.join("sweep.json")
    }

    /// The chunk directory.
    pub fn chunk_dir(&self) -> PathBuf {
        self.dir.join("chunks")
    }

    /// The file of chunk `c`.
    pub fn chunk(&self, c: usize) -> PathBuf {
        self.chunk_dir()
            .join(format!("chunk-{c:06}-{}.csv", self.hash12))
    }

    /// The shard statistics directory.
    pub fn shard_dir(&self) -> PathBuf {
        self.dir.join("shards")
    }

    /// The statistics file of a shard.
    pub fn shard(&self, s: Shard) -> PathBuf {
        self.shard_dir()
            .join(format!("shard-{}-of-{}.json", s.k, s.n))
    }
}

/// Reads `sweep.json` of a directory.
pub fn read_sweep_file(dir: &Path) -> Result<SweepFile, RunError> {
    let path = dir.join("sweep.json");
    let text = std::fs::read_to_string(&path).map_err(io(&path))?;
    serde_json::from_str(&text).map_err(|e| RunError::Corrupt {
        path,
        why: e.to_string(),
    })
}
