//! Output files respect what is already there (issue: writes that never replace what they
//! should not): a FIFO without a reader is refused at once with exit 2 and stays a FIFO, a
//! symbolic link stays a link while its target is written, a mode-600 file keeps its mode, a
//! full device is an error naming the file.

#![cfg(unix)]

mod common;

use common::{drtk, table_one, tmp};
use std::os::unix::fs::{FileTypeExt, PermissionsExt};

fn boundary_csv(path: &std::path::Path) -> std::process::Output {
    drtk(&table_one(
        "boundary",
        &["--h", "0.012", "--csv", path.to_str().unwrap()],
    ))
}

#[test]
fn special_files_are_written_through_or_refused_never_replaced() {
    let d = tmp("writes");
    // a FIFO with no reader: exit 2 at once, one line naming it, still a FIFO
    let fifo = d.join("pipe.csv");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let out = boundary_csv(&fifo);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("pipe.csv") && err.contains("a FIFO with no reader"),
        "{err}"
    );
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    // a symlink to a mode-600 file: the link stays, the file gets the rows and keeps its mode
    let target = d.join("private.csv");
    std::fs::write(&target, "old").unwrap();
    std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o600)).unwrap();
    let link = d.join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let out = boundary_csv(&link);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let text = std::fs::read_to_string(&target).unwrap();
    assert!(
        text.starts_with("branch,w,b1,b2"),
        "{}",
        &text[..40.min(text.len())]
    );
    let mode = std::fs::metadata(&target).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600);
    // a full device: an error naming it, and it is still a character device
    let out = boundary_csv(std::path::Path::new("/dev/full"));
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot write /dev/full"), "{err}");
    assert!(
        std::fs::metadata("/dev/full")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    std::fs::remove_dir_all(&d).ok();
}
