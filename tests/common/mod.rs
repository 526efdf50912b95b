//! Shared helpers of the end-to-end tests: running the binary and reading its output (one
//! helper for the run-and-parse pattern), scratch directories, and the reference data under
//! data/reference.

#![allow(dead_code)]

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs `drtk ARGS` from the repository root with extra environment variables.
pub fn drtk_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_drtk"));
    c.args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

/// Runs `drtk ARGS` from the repository root.
pub fn drtk(args: &[&str]) -> Output {
    drtk_env(args, &[])
}

/// The standard output of a run that must succeed (else the test fails showing both streams).
pub fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout {}\nstderr {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The one JSON object a successful run prints.
pub fn ok_json(out: &Output) -> Value {
    let text = ok(out);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("not one JSON object ({e}): {text}"))
}

/// A fresh scratch directory named after the test and the process.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("drtk-test-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Path of a file in the repository.
pub fn repo_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// A JSON file of data/reference.
pub fn reference_json(name: &str) -> Value {
    let path = repo_path(&format!("data/reference/{name}"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// A 30-digit decimal string as the nearest f64.
pub fn num(v: &Value) -> f64 {
    match v {
        Value::String(s) => s.parse().unwrap(),
        Value::Number(n) => n.as_f64().unwrap(),
        other => panic!("not a number: {other}"),
    }
}

/// The roots.json case with this name.
pub fn roots_case(name: &str) -> Value {
    let all = reference_json("roots.json");
    all["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no case {name}"))
        .clone()
}

/// The Table I plant.
pub fn table_one() -> analysis::plant::Plant {
    analysis::plant::Plant::new(1.861, 2.495, 355.6).unwrap()
}

/// A quasipolynomial from a reference JSON object with `delays` and `coefs_ascending`
/// (30-digit strings), as in roots.json and multiple_root.json.
pub fn quasipolynomial(case: &Value) -> analysis::quasipoly::Quasipolynomial {
    let delays = case["delays"].as_array().unwrap().iter().map(num).collect();
    let coefs = case["coefs_ascending"]
        .as_array()
        .unwrap()
        .iter()
        .map(|row| row.as_array().unwrap().iter().map(num).collect())
        .collect();
    analysis::quasipoly::Quasipolynomial::new(delays, coefs).unwrap()
}
