//! A sweep's output as the library writes it: the same bytes whatever the shard and thread
//! counts, a damaged or missing chunk found by `status`, refused by `merge` and recomputed by
//! the next run, and a directory of another spec refused.

use std::path::{Path, PathBuf};
use sweeps::layout::{Layout, RunError};
use sweeps::merge::{merge, status};
use sweeps::plan::Shard;
use sweeps::run::{Progress, RunOptions, run};
use sweeps::spec::Spec;

/// 12 points of the `roots` analysis in chunks of 4.
const SPEC: &str = "analysis = \"roots\"\n[fixed]\nm = 1.861\nc = 2.495\nk = 355.6\n\
    [[axis]]\nname = \"h\"\nvalues = \"0.006:0.012:3\"\n[[axis]]\nname = \"wd\"\n\
    values = \"8:16:4\"\n[output]\ndir = \"out/x\"\nchunk_size = 4\n";

/// A fresh directory under the system's temporary directory, unique to the test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("drtk-sweeps-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run_into(text: &str, dir: &Path, shard: Shard, threads: usize) -> Result<(), RunError> {
    let spec = Spec::parse(text, "test.toml").unwrap();
    let options = RunOptions {
        shard,
        threads: Some(threads),
        progress: Progress::Quiet,
        dir: Some(dir.to_path_buf()),
        ..RunOptions::default()
    };
    run(&spec, text, &options).map(|_| ())
}

fn merged(dir: &Path) -> Vec<u8> {
    merge(dir).unwrap();
    std::fs::read(dir.join("results.csv")).unwrap()
}

#[test]
fn shards_and_threads_give_the_same_bytes() {
    let one = scratch("one");
    run_into(SPEC, &one, Shard::ALL, 1).unwrap();
    let three = scratch("three");
    for k in 0..3 {
        run_into(SPEC, &three, Shard::new(k, 3).unwrap(), 2).unwrap();
    }
    let a = merged(&one);
    assert_eq!(a, merged(&three));
    let text = String::from_utf8(a).unwrap();
    assert_eq!(text.lines().count(), 13, "a header and 12 points");
    assert!(
        text.lines().skip(1).all(|l| l.contains(",verified,")),
        "{text}"
    );
    for d in [one, three] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn a_damaged_or_missing_chunk_is_found_refused_and_recomputed() {
    let dir = scratch("damaged");
    run_into(SPEC, &dir, Shard::ALL, 2).unwrap();
    let reference = merged(&dir);
    let spec = Spec::parse(SPEC, "test.toml").unwrap();
    let layout = Layout::new(&dir, &spec.hash());
    // one flipped digit in chunk 1, chunk 2 gone
    let c1 = layout.chunk(1);
    let mut bytes = std::fs::read(&c1).unwrap();
    let i = bytes.iter().rposition(u8::is_ascii_digit).unwrap();
    bytes[i] = if bytes[i] == b'7' { b'8' } else { b'7' };
    std::fs::write(&c1, bytes).unwrap();
    std::fs::remove_file(layout.chunk(2)).unwrap();
    let st = status(&dir).unwrap();
    assert_eq!(st.complete, 1);
    assert_eq!(st.damaged.len(), 1);
    assert_eq!((st.damaged[0].0, st.damaged[0].1), (1, [4, 8]));
    assert_eq!(st.missing, vec![(2, [8, 12])]);
    let refused = merge(&dir).unwrap_err().to_string();
    assert!(
        refused.contains("chunk 1 (ids 4..7) is damaged"),
        "{refused}"
    );
    // the next run computes exactly those again, and the merge is the original's bytes
    run_into(SPEC, &dir, Shard::ALL, 1).unwrap();
    let st = status(&dir).unwrap();
    assert_eq!((st.complete, st.damaged.len(), st.missing.len()), (3, 0, 0));
    assert_eq!(merged(&dir), reference);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_directory_of_another_spec_is_refused() {
    let dir = scratch("foreign");
    run_into(SPEC, &dir, Shard::ALL, 1).unwrap();
    let other = SPEC.replace("values = \"8:16:4\"", "values = \"8:16:5\"");
    let e = run_into(&other, &dir, Shard::ALL, 1).unwrap_err();
    assert!(matches!(e, RunError::DifferentSpec { .. }), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}
