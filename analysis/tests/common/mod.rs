//! Shared helpers of the integration tests: reading the reference data under data/reference.

#![allow(dead_code)]

use serde_json::Value;
use std::path::PathBuf;

/// Path of a file in the repository.
pub fn repo_path(rel: &str) -> PathBuf {
    // the library lives one level below the repository root
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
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
