//! Writing a file whole, and only over what may be replaced.
//!
//! A regular file (or a missing one) is written to a temporary sibling (`NAME.tmp.HOST.PID`) and
//! renamed over the target when complete, so a reader or a killed process sees the whole file or
//! none; the target's permissions are kept. What is not a regular file is never replaced by one:
//! a symbolic link is followed (the link stays, its target is written as above), a character
//! device (`/dev/null`, a terminal) and a FIFO are written through, and a FIFO without a reader
//! is refused at once rather than waited on. A block device, a socket or a directory is refused.

use crate::layout::RunError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// What stands at a path that is about to be written.
enum Target {
    /// Nothing yet, or a regular file with these permissions.
    Regular(Option<std::fs::Permissions>),
    /// A character device or a FIFO: written through.
    Stream { fifo: bool },
}

fn refused(path: &Path, why: &str) -> RunError {
    RunError::Io {
        path: path.to_path_buf(),
        cause: std::io::Error::new(std::io::ErrorKind::InvalidInput, why.to_string()),
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |cause| RunError::Io {
        path: path.to_path_buf(),
        cause,
    }
}

/// The path to write (a symbolic link resolved to its target) and what is there.
fn target(path: &Path) -> Result<(PathBuf, Target), RunError> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Ok((path.to_path_buf(), Target::Regular(None)));
        }
        Err(e) => return Err(io(path)(e)),
    };
    let kind = meta.file_type();
    if kind.is_symlink() {
        let resolved = std::fs::canonicalize(path)
            .map_err(|_| refused(path, "a symbolic link whose target does not exist"))?;
        let (_, t) = target(&resolved)?;
        return Ok((resolved, t));
    }
    if kind.is_file() {
        return Ok((
            path.to_path_buf(),
            Target::Regular(Some(meta.permissions())),
        ));
    }
    if kind.is_dir() {
        return Err(refused(path, "a directory, not a file"));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_char_device() {
            return Ok((path.to_path_buf(), Target::Stream { fifo: false }));
        }
        if kind.is_fifo() {
            return Ok((path.to_path_buf(), Target::Stream { fifo: true }));
        }
        if kind.is_block_device() {
            return Err(refused(
                path,
                "a block device: drtk writes regular files, character devices and FIFOs only",
            ));
        }
    }
    Err(refused(
        path,
        "not a regular file, character device or FIFO (a socket?)",
    ))
}

/// Opens a character device or FIFO for writing, without creating or truncating anything; a
/// FIFO is opened non-blocking (so that one without a reader fails at once with ENXIO) and then
/// switched back to blocking writes.
fn open_stream(path: &Path, fifo: bool) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.write(true);
    #[cfg(unix)]
    if fifo {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| {
        if fifo && e.raw_os_error() == Some(libc_enxio()) {
            std::io::Error::new(e.kind(), "a FIFO with no reader")
        } else {
            e
        }
    })?;
    #[cfg(unix)]
    if fifo {
        use std::os::fd::AsRawFd;
        // SAFETY: fcntl on a descriptor this function owns; no memory is passed
        let fd = file.as_raw_fd();
        let flags = unsafe { libc::fcntl(fd, libc::F_GETFL) };
        if flags < 0 || unsafe { libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK) } < 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(file)
}

#[cfg(unix)]
fn libc_enxio() -> i32 {
    libc::ENXIO
}

#[cfg(not(unix))]
fn libc_enxio() -> i32 {
    -1
}

/// This machine's name (for temporaries: a sweep's directory may be shared by the nodes of a
/// cluster, whose process ids are not comparable), `unknown` if it cannot be read; read once.
fn host() -> &'static str {
    static HOST: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    HOST.get_or_init(read_host)
}

fn read_host() -> String {
    #[cfg(unix)]
    {
        let mut buf = [0u8; 256];
        // SAFETY: gethostname writes at most `buf.len()` bytes into the buffer it is given
        if unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) } == 0 {
            let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
            let name: String = String::from_utf8_lossy(&buf[..end])
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            if !name.is_empty() {
                return name;
            }
        }
    }
    "unknown".into()
}

/// The extension of this process's temporaries: `tmp.HOST.PID`.
pub fn temporary_extension() -> String {
    format!("tmp.{}.{}", host(), std::process::id())
}

/// Whether a file named like a temporary (`NAME.tmp.HOST.PID`) belongs to a process of this
/// machine that no longer exists: such a file can never be completed and may go at once.
pub fn temporary_of_a_dead_process(name: &str) -> bool {
    let Some((_, owner)) = name.rsplit_once(".tmp.") else {
        return false;
    };
    let Some((h, pid)) = owner.rsplit_once('.') else {
        return false;
    };
    let Ok(pid) = pid.parse::<i32>() else {
        return false;
    };
    if h != host() || pid <= 0 {
        return false;
    }
    #[cfg(unix)]
    {
        // SAFETY: signal 0 only checks that the process exists; nothing is sent
        (unsafe { libc::kill(pid, 0) }) != 0
            && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH)
    }
    #[cfg(not(unix))]
    {
        false
    }
}

/// Writes `bytes` to `path` (see the module docs): atomically for a regular file, keeping its
/// permissions; through to a character device or FIFO; through a symbolic link to its target.
/// (No fsync: a chunk is cheap to recompute, and syncing every chunk costs more than the
/// sweep's own work on small chunks; after a power loss, check with `drtk sweep merge`, which
/// verifies every chunk's rows.)
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    let mut w = AtomicWriter::create(path)?;
    w.write_all(bytes).map_err(io(&w.written))?;
    w.commit()
}

/// A file written in pieces and made visible whole ([`AtomicWriter::commit`]), with the rules
/// of [`write_atomic`]: a regular target is written to a temporary sibling (buffered) that
/// `commit` renames over it with the target's permissions, and that is removed if the writer is
/// dropped uncommitted (an error, a panic, an interrupted run); a character device or FIFO is
/// written through as the pieces come. Memory is the buffer's, whatever the file's size, which
/// is what lets a map of 1e8 rows stream to disk.
pub struct AtomicWriter {
    /// The open file: the temporary sibling, or the stream itself.
    file: std::io::BufWriter<std::fs::File>,
    /// The path the bytes go to now (the temporary, or the stream).
    written: PathBuf,
    /// For a regular target: the final path and the permissions to keep.
    regular: Option<(PathBuf, Option<std::fs::Permissions>)>,
}

impl AtomicWriter {
    /// Opens `path` for writing (see the type's docs); nothing is visible at `path` until
    /// [`Self::commit`] for a regular file.
    pub fn create(path: &Path) -> Result<Self, RunError> {
        let (path, target) = target(path)?;
        match target {
            Target::Stream { fifo } => {
                let file = open_stream(&path, fifo).map_err(io(&path))?;
                Ok(Self {
                    file: std::io::BufWriter::new(file),
                    written: path,
                    regular: None,
                })
            }
            Target::Regular(permissions) => {
                let tmp = path.with_extension(temporary_extension());
                let file = std::fs::File::create(&tmp).map_err(io(&tmp))?;
                Ok(Self {
                    file: std::io::BufWriter::with_capacity(1 << 16, file),
                    written: tmp,
                    regular: Some((path, permissions)),
                })
            }
        }
    }

    /// Flushes the pieces and, for a regular file, renames the temporary over the target with
    /// its permissions; on failure the temporary is removed and the error names the file.
    pub fn commit(mut self) -> Result<(), RunError> {
        let flushed = self.file.flush().map_err(io(&self.written));
        let Some((path, permissions)) = self.regular.take() else {
            return flushed;
        };
        let tmp = self.written.clone();
        let done = flushed
            .and_then(|()| match permissions {
                Some(p) => self.file.get_ref().set_permissions(p).map_err(io(&tmp)),
                None => Ok(()),
            })
            .and_then(|()| std::fs::rename(&tmp, &path).map_err(io(&path)));
        if done.is_err() {
            // a full disk must not leave the temporary behind
            std::fs::remove_file(&tmp).ok();
        }
        done
    }
}

impl Write for AtomicWriter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl Drop for AtomicWriter {
    fn drop(&mut self) {
        // not committed: the temporary is not the file, and must not stay behind
        if self.regular.is_some() {
            std::fs::remove_file(&self.written).ok();
        }
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    use std::os::unix::fs::{FileTypeExt, PermissionsExt};

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("drtk-write-{name}-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn c_path(p: &Path) -> CString {
        CString::new(p.as_os_str().as_bytes()).unwrap()
    }

    /// A device node of `kind` (`S_IFCHR`, `S_IFBLK`) at `p`; false without the right to
    /// mknod.
    fn mknod(p: &Path, kind: libc::mode_t, major: u32, minor: u32) -> bool {
        unsafe {
            libc::mknod(
                c_path(p).as_ptr(),
                kind | 0o600,
                libc::makedev(major, minor),
            ) == 0
        }
    }

    #[test]
    fn a_streamed_file_appears_whole_on_commit_and_not_at_all_when_dropped() {
        let d = dir("stream");
        let f = d.join("rows.csv");
        let mut w = AtomicWriter::create(&f).unwrap();
        for i in 0..1000 {
            writeln!(w, "{i}").unwrap();
        }
        // nothing at the target until the commit
        assert!(!f.exists());
        w.commit().unwrap();
        let text = std::fs::read_to_string(&f).unwrap();
        assert_eq!(text.lines().count(), 1000);
        // an uncommitted writer (an error halfway) leaves the old file and no temporary
        let mut w = AtomicWriter::create(&f).unwrap();
        w.write_all(b"half").unwrap();
        drop(w);
        assert_eq!(std::fs::read_to_string(&f).unwrap(), text);
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn a_dead_process_temporary_is_known_as_such_and_a_live_one_is_not() {
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let host = host();
        assert!(temporary_of_a_dead_process(&format!(
            "chunk-000001.tmp.{host}.{dead}"
        )));
        let mine = format!("chunk-000001.{}", temporary_extension());
        assert!(!temporary_of_a_dead_process(&mine));
        // another machine's process cannot be checked from here
        assert!(!temporary_of_a_dead_process(&format!(
            "chunk-000001.tmp.other-node.{dead}"
        )));
        assert!(!temporary_of_a_dead_process("chunk-000001.csv"));
    }

    #[test]
    fn a_regular_file_keeps_its_mode() {
        let d = dir("mode");
        let f = d.join("private.csv");
        std::fs::write(&f, b"old").unwrap();
        std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o600)).unwrap();
        write_atomic(&f, b"new").unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"new");
        let mode = std::fs::metadata(&f).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600);
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn a_symlink_stays_a_symlink_and_its_target_is_written() {
        let d = dir("link");
        let target = d.join("target.csv");
        std::fs::write(&target, b"old").unwrap();
        let link = d.join("link.csv");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        // a dangling link is refused, naming what it is
        let dangling = d.join("dangling.csv");
        std::os::unix::fs::symlink(d.join("missing/x.csv"), &dangling).unwrap();
        let e = write_atomic(&dangling, b"x").unwrap_err().to_string();
        assert!(
            e.contains("symbolic link whose target does not exist"),
            "{e}"
        );
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn a_fifo_is_written_through_or_refused_without_a_reader() {
        let d = dir("fifo");
        let fifo = d.join("pipe");
        assert_eq!(unsafe { libc::mkfifo(c_path(&fifo).as_ptr(), 0o600) }, 0);
        // no reader: refused at once, not waited on, and the FIFO is still there
        let e = write_atomic(&fifo, b"x").unwrap_err().to_string();
        assert!(e.contains("no reader"), "{e}");
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(&fifo).unwrap())
        };
        // the reader opens the FIFO; retry until it has
        let mut result = write_atomic(&fifo, b"through");
        for _ in 0..200 {
            if result.is_ok() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
            result = write_atomic(&fifo, b"through");
        }
        result.unwrap();
        assert_eq!(reader.join().unwrap(), b"through");
        assert!(
            std::fs::symlink_metadata(&fifo)
                .unwrap()
                .file_type()
                .is_fifo()
        );
        std::fs::remove_dir_all(&d).ok();
    }

    /// A private character device (a copy of /dev/null, major 1 minor 3) is written through
    /// and stays a device. Needs the right to mknod (root, as CI runs): without it the test
    /// says so and checks /dev/null itself.
    #[test]
    fn a_character_device_is_written_through_not_replaced() {
        let d = dir("dev");
        let dev = d.join("null");
        let made = mknod(&dev, libc::S_IFCHR, 1, 3);
        let path = if made {
            dev.clone()
        } else {
            eprintln!("mknod not permitted here: checking /dev/null");
            PathBuf::from("/dev/null")
        };
        write_atomic(&path, b"discarded").unwrap();
        assert!(
            std::fs::symlink_metadata(&path)
                .unwrap()
                .file_type()
                .is_char_device()
        );
        let leftovers = std::fs::read_dir(&d).unwrap().count();
        assert_eq!(
            leftovers,
            usize::from(made),
            "no temporary left beside the device"
        );
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn a_directory_and_a_block_device_are_refused() {
        let d = dir("refused");
        let e = write_atomic(&d, b"x").unwrap_err().to_string();
        assert!(e.contains("a directory, not a file"), "{e}");
        let block = d.join("block");
        if mknod(&block, libc::S_IFBLK, 7, 200) {
            let e = write_atomic(&block, b"x").unwrap_err().to_string();
            assert!(e.contains("a block device"), "{e}");
            assert!(
                std::fs::symlink_metadata(&block)
                    .unwrap()
                    .file_type()
                    .is_block_device()
            );
        }
        std::fs::remove_dir_all(&d).ok();
    }
}
