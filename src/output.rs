//! Every file drtk writes, and its standard output: written whole or not at all.
//!
//! A file is written to a temporary file in its own directory (`NAME.tmp.HOST.PID`) and renamed over
//! the target when complete, so a reader never sees half a file and a failed write (a full disk,
//! a missing directory) leaves nothing behind but an error naming the file; the target's mode is
//! kept, and what is not a regular file is never replaced by one (a symbolic link is followed, a
//! character device or FIFO written through, anything else refused: `sweeps::write`). Standard output goes
//! through [`print_out`]: a failed write (a full device, a closed pipe) is an error naming
//! "standard output", exit 2, never a panic.

use anyhow::Context;
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically, creating the directory: the sweeps' own
/// [`sweeps::write::write_atomic`] (temporary sibling, rename, the temporary removed on
/// failure; special files written through or refused, never replaced).
pub fn write_file(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create directory {}", dir.display()))?;
    }
    // the context names the file; the error's own text would name it again
    sweeps::write::write_atomic(path, bytes)
        .map_err(|e| match e {
            sweeps::run::RunError::Io { cause, .. } => anyhow::Error::new(cause),
            other => anyhow::Error::new(other),
        })
        .with_context(|| format!("cannot write {}", path.display()))
}

/// A CSV writer into memory, for [`finish_csv`].
pub fn csv_writer() -> csv::Writer<Vec<u8>> {
    csv::Writer::from_writer(Vec::new())
}

/// Writes the CSV built in `w` to `path` atomically.
pub fn finish_csv(path: &Path, w: csv::Writer<Vec<u8>>) -> anyhow::Result<()> {
    let bytes = w
        .into_inner()
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    write_file(path, &bytes)
}

/// Writes `text` to standard output; an error names "standard output".
pub fn print_out(text: std::fmt::Arguments) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(text)
        .and_then(|()| out.flush())
        .context("cannot write standard output")
}

/// Writes `text` to standard output, or ends the process with exit 2 and one line on standard
/// error naming "standard output" (what `println!` and `print!` do throughout the binary).
pub fn print_or_exit(text: std::fmt::Arguments) {
    if let Err(e) = print_out(text) {
        let _ = writeln!(std::io::stderr(), "drtk: error: {e:#}");
        std::process::exit(2);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_names_the_file_and_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("drtk-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ok = dir.join("a.csv");
        write_file(&ok, b"x\n").unwrap();
        assert_eq!(std::fs::read(&ok).unwrap(), b"x\n");
        // a directory where the file should be: the rename fails
        let blocked = dir.join("blocked");
        std::fs::create_dir_all(blocked.join("inside")).unwrap();
        let err = write_file(&blocked, b"y").unwrap_err();
        assert!(format!("{err:#}").contains("cannot write"), "{err:#}");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp."))
            .collect();
        assert!(left.is_empty(), "{left:?}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
