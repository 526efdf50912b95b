//! Merging the shards' chunks into one table, and the status of a sweep directory.

use crate::integrity::{ChunkState, chunk_state, verify_sweep_file};
use crate::layout::{Layout, RunError, ShardStats, SweepFile, read_sweep_file};
use crate::write::write_atomic;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The sidecar of a merged sweep (`results.json` beside `results.csv`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Sidecar {
    /// The spec and what it expands to.
    pub sweep: SweepFile,
    /// The drtk version that merged.
    pub tool_version: String,
    /// Points whose analysis failed.
    pub failed: usize,
    /// Statistics of the last run of every shard found.
    pub shards: Vec<ShardStats>,
}

/// What a sweep directory holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Status {
    /// The spec's hash.
    pub spec_hash: String,
    /// Points.
    pub points: usize,
    /// Chunks.
    pub chunks: usize,
    /// Complete chunks.
    pub complete: usize,
    /// Missing chunks (no file, or no receipt) with their id ranges `[start, end)`.
    pub missing: Vec<(usize, [usize; 2])>,
    /// Damaged chunks (bytes and receipt disagree) with their id ranges and what is wrong.
    pub damaged: Vec<(usize, [usize; 2], String)>,
    /// Shard statistics found.
    pub shards: Vec<ShardStats>,
    /// Shard files of another spec (refused by merge).
    pub foreign: Vec<PathBuf>,
    /// Whether a merged `results.csv` exists.
    pub merged: bool,
}

fn chunk_ids(file: &SweepFile, c: usize) -> [usize; 2] {
    let b = file.spec.output.chunk_size;
    [c * b, ((c + 1) * b).min(file.points)]
}

fn shard_files(layout: &Layout) -> Result<Vec<PathBuf>, RunError> {
    let dir = layout.shard_dir();
    let mut v: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(cause) => return Err(RunError::Io { path: dir, cause }),
    };
    v.sort();
    Ok(v)
}

/// The status of the sweep in `dir`.
pub fn status(dir: &Path) -> Result<Status, RunError> {
    let file = read_sweep_file(dir)?;
    verify_sweep_file(dir, &file)?;
    let layout = Layout::new(dir, &file.spec_hash);
    let mut missing = Vec::new();
    let mut damaged = Vec::new();
    for c in 0..file.chunks {
        match chunk_state(&layout, &file, c) {
            ChunkState::Complete => {}
            ChunkState::Incomplete => missing.push((c, chunk_ids(&file, c))),
            ChunkState::Damaged(why) => damaged.push((c, chunk_ids(&file, c), why)),
        }
    }
    let mut shards = Vec::new();
    let mut foreign = Vec::new();
    for path in shard_files(&layout)? {
        let text = std::fs::read_to_string(&path).map_err(|cause| RunError::Io {
            path: path.clone(),
            cause,
        })?;
        let s: ShardStats = serde_json::from_str(&text).map_err(|e| RunError::Corrupt {
            path: path.clone(),
            why: e.to_string(),
        })?;
        if s.spec_hash == file.spec_hash {
            shards.push(s);
        } else {
            foreign.push(path);
        }
    }
    shards.sort_by_key(|s| (s.n, s.k));
    Ok(Status {
        spec_hash: file.spec_hash.clone(),
        points: file.points,
        chunks: file.chunks,
        complete: file.chunks - missing.len() - damaged.len(),
        missing,
        damaged,
        shards,
        foreign,
        merged: dir.join("results.csv").exists(),
    })
}

/// Merges the chunks in `dir` into `results.csv` (id order, one header) and `results.json`.
/// Refuses shard files of another spec and missing chunks, naming them, and checks every
/// chunk's header and ids.
pub fn merge(dir: &Path) -> Result<Sidecar, RunError> {
    let st = status(dir)?;
    if !st.foreign.is_empty() {
        let names: Vec<String> = st.foreign.iter().map(|p| p.display().to_string()).collect();
        return Err(RunError::Incomplete(format!(
            "refusing to merge: shard files of another spec (hash differs from {}): {}",
            &st.spec_hash[..12],
            names.join(", ")
        )));
    }
    if let Some((c, [a, b], why)) = st.damaged.first() {
        return Err(RunError::Incomplete(format!(
            "refusing to merge: chunk {c} (ids {a}..{}) is damaged: {why} ({} damaged in all; `drtk sweep run` recomputes them)",
            b - 1,
            st.damaged.len()
        )));
    }
    if !st.missing.is_empty() {
        let list: Vec<String> = st
            .missing
            .iter()
            .take(20)
            .map(|(c, [a, b])| format!("chunk {c} (ids {a}..{})", b - 1))
            .collect();
        return Err(RunError::Incomplete(format!(
            "refusing to merge: {} of {} chunks missing: {}{}",
            st.missing.len(),
            st.chunks,
            list.join(", "),
            if st.missing.len() > 20 { ", ..." } else { "" }
        )));
    }
    let file = read_sweep_file(dir)?;
    let layout = Layout::new(dir, &file.spec_hash);
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(&file.columns).expect("in memory");
    let mut failed = 0;
    let status_col = file.columns.len() - 2;
    for c in 0..file.chunks {
        let path = layout.chunk(c);
        let corrupt = |why: String| RunError::Corrupt {
            path: path.clone(),
            why,
        };
        let mut r = csv::Reader::from_path(&path).map_err(|e| corrupt(e.to_string()))?;
        let header: Vec<String> = r
            .headers()
            .map_err(|e| corrupt(e.to_string()))?
            .iter()
            .map(String::from)
            .collect();
        if header != file.columns {
            return Err(corrupt("its columns are not the sweep's".into()));
        }
        let [a, b] = chunk_ids(&file, c);
        let mut expect = a;
        for rec in r.records() {
            let rec = rec.map_err(|e| corrupt(e.to_string()))?;
            if rec.get(0) != Some(expect.to_string().as_str()) {
                return Err(corrupt(format!(
                    "expected id {expect}, found {:?}",
                    rec.get(0)
                )));
            }
            failed += usize::from(rec.get(status_col) == Some("failed"));
            out.write_record(&rec).expect("in memory");
            expect += 1;
        }
        if expect != b {
            return Err(corrupt(format!("ids {expect}..{} missing", b - 1)));
        }
    }
    let bytes = out.into_inner().expect("in memory");
    write_atomic(&dir.join("results.csv"), &bytes)?;
    let sidecar = Sidecar {
        sweep: file,
        tool_version: env!("CARGO_PKG_VERSION").into(),
        failed,
        shards: st.shards,
    };
    let json = serde_json::to_vec_pretty(&sidecar).expect("serialises");
    write_atomic(&dir.join("results.json"), &json)?;
    Ok(sidecar)
}
