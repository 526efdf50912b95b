//! What makes a sweep's files trustworthy: each complete chunk has a receipt (its SHA-256, row
//! count and spec hash, `chunk-NNNNNN-HASH.csv.receipt`) written after the chunk itself, and
//! `sweep.json` must be what its own spec expands to.
//!
//! A chunk is *complete* only when its receipt matches its bytes; a chunk without a receipt
//! (killed between the two renames, or written by an older drtk) is *incomplete*; a chunk whose
//! bytes or receipt disagree (edited, truncated, emptied) is *damaged*. `run` recomputes both,
//! `status` lists them with their id ranges, and `merge` refuses them by name. Per-chunk receipts
//! rather than one manifest, so that shards on different nodes never write the same file.

use crate::analyses::Analysis;
use crate::layout::{Layout, RunError, SweepFile};
use crate::plan::Plan;
use crate::write::write_atomic;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The receipt of a complete chunk.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Receipt {
    /// The spec's hash.
    pub spec_hash: String,
    /// The chunk index.
    pub chunk: usize,
    /// Data rows (the header excluded).
    pub rows: usize,
    /// SHA-256 of the chunk's bytes, hex.
    pub sha256: String,
}

/// What a chunk file is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ChunkState {
    /// Bytes and receipt agree.
    Complete,
    /// No chunk file, or a chunk without its receipt.
    Incomplete,
    /// Bytes and receipt disagree, or the receipt is not this chunk's: why.
    Damaged(String),
}

/// SHA-256 of `bytes`, hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The receipt file of chunk file `chunk`.
pub fn receipt_path(chunk: &Path) -> PathBuf {
    let mut name = chunk.as_os_str().to_owned();
    name.push(".receipt");
    PathBuf::from(name)
}

/// Writes chunk `c` and then its receipt, both atomically: a reader that finds the receipt finds
/// the whole chunk.
pub fn write_chunk(
    layout: &Layout,
    file: &SweepFile,
    c: usize,
    rows: usize,
    bytes: &[u8],
) -> Result<(), RunError> {
    let path = layout.chunk(c);
    // a stale receipt must not vouch for the new bytes while they are renamed into place
    match std::fs::remove_file(receipt_path(&path)) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(cause) => {
            return Err(RunError::Io {
                path: receipt_path(&path),
                cause,
            });
        }
    }
    write_atomic(&path, bytes)?;
    let receipt = Receipt {
        spec_hash: file.spec_hash.clone(),
        chunk: c,
        rows,
        sha256: sha256_hex(bytes),
    };
    let json = serde_json::to_vec(&receipt).expect("serialises");
    write_atomic(&receipt_path(&path), &json)
}

/// The state of chunk `c`, reading its bytes and its receipt.
pub fn chunk_state(layout: &Layout, file: &SweepFile, c: usize) -> ChunkState {
    let path = layout.chunk(c);
    let receipt_file = receipt_path(&path);
    let (bytes, receipt) = match (std::fs::read(&path), std::fs::read(&receipt_file)) {
        (Err(_), _) | (Ok(_), Err(_)) => return ChunkState::Incomplete,
        (Ok(b), Ok(r)) => (b, r),
    };
    let receipt: Receipt = match serde_json::from_slice(&receipt) {
        Ok(r) => r,
        Err(e) => return ChunkState::Damaged(format!("its receipt is unreadable: {e}")),
    };
    let expected_rows = chunk_rows(file, c);
    if receipt.spec_hash != file.spec_hash || receipt.chunk != c {
        return ChunkState::Damaged("its receipt is of another spec or chunk".into());
    }
    if receipt.rows != expected_rows {
        return ChunkState::Damaged(format!(
            "its receipt counts {} rows, the chunk has {expected_rows} ids",
            receipt.rows
        ));
    }
    let actual = sha256_hex(&bytes);
    if actual != receipt.sha256 {
        return ChunkState::Damaged(format!(
            "its bytes changed since it was written (SHA-256 {} recorded, {} found)",
            &receipt.sha256[..12.min(receipt.sha256.len())],
            &actual[..12]
        ));
    }
    ChunkState::Complete
}

/// The number of ids of chunk `c`.
pub fn chunk_rows(file: &SweepFile, c: usize) -> usize {
    let b = file.spec.output.chunk_size;
    ((c + 1) * b).min(file.points).saturating_sub(c * b)
}

/// Checks that `sweep.json` is what its own spec expands to: the hash, the columns, the point
/// and chunk counts; names the first field that differs.
pub fn verify_sweep_file(dir: &Path, file: &SweepFile) -> Result<(), RunError> {
    let corrupt = |field: &str, why: String| RunError::Corrupt {
        path: dir.join("sweep.json"),
        why: format!("field {field}: {why}"),
    };
    let hash = file.spec.hash();
    if hash != file.spec_hash {
        return Err(corrupt(
            "spec_hash",
            format!("{} recorded, the spec hashes to {hash}", file.spec_hash),
        ));
    }
    let plan = Plan::new(&file.spec);
    if plan.len() != file.points {
        return Err(corrupt(
            "points",
            format!("{} recorded, the spec has {}", file.points, plan.len()),
        ));
    }
    if plan.chunks() != file.chunks {
        return Err(corrupt(
            "chunks",
            format!("{} recorded, the spec has {}", file.chunks, plan.chunks()),
        ));
    }
    let analysis = Analysis::new(&file.spec)?;
    let mut columns: Vec<String> = vec!["id".into()];
    columns.extend(plan.names.iter().cloned());
    columns.extend(analysis.columns());
    columns.extend(["status".into(), "error".into()]);
    if columns != file.columns {
        return Err(corrupt(
            "columns",
            "they are not the columns of the spec's analysis".into(),
        ));
    }
    Ok(())
}

/// Removes temporary files (`*.tmp.HOST.PID`) from the sweep's directories that belong to a
/// process of this machine that has died (a kill, a full disk), and any older than a minute: a
/// chunk is written in one go, so a temporary that old is dead wherever its process ran, while
/// a younger one of another machine may be its shard's, being renamed.
pub fn remove_stale_temporaries(layout: &Layout) {
    let cutoff = std::time::Duration::from_secs(60);
    for dir in [layout.dir.clone(), layout.chunk_dir(), layout.shard_dir()] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name();
            let name = name.to_string_lossy();
            let stale = name.contains(".tmp.")
                && (crate::write::temporary_of_a_dead_process(&name)
                    || e.metadata()
                        .and_then(|m| m.modified())
                        .ok()
                        .and_then(|t| t.elapsed().ok())
                        .is_some_and(|age| age > cutoff));
            if stale {
                std::fs::remove_file(e.path()).ok();
            }
        }
    }
}
