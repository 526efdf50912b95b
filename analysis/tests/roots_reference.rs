//! Every case of data/reference/roots.json: all listed roots found to 1e-10 (relative to
//! max(1, |s|)), nothing spurious, status Verified, the count equal to the certified one.

mod common;

use analysis::Complex64;
use analysis::roots::{Region, RootSettings, Status, find_roots};
use common::*;
use serde_json::Value;

fn case_region(c: &Value) -> Region {
    let r: Vec<f64> = c["region"].as_array().unwrap().iter().map(num).collect();
    Region::new(r[0], r[1], r[2], r[3]).unwrap()
}

fn check_case(name: &str) {
    let c = roots_case(name);
    let q = quasipolynomial(&c);
    let region = case_region(&c);
    let t = std::time::Instant::now();
    let report = find_roots(&q, &region, &RootSettings::default()).unwrap();
    let elapsed = t.elapsed();
    eprintln!(
        "{name}: {:?}, {} roots, {:?} in {elapsed:?}",
        report.status, report.count, report.counters
    );
    assert_eq!(report.status, Status::Verified, "{name}");
    let want: Vec<Complex64> = c["roots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| Complex64::new(num(&r[0]), num(&r[1])))
        .collect();
    let got: Vec<Complex64> = report
        .roots
        .iter()
        .filter(|r| !r.conjugate)
        .map(|r| r.s())
        .collect();
    assert_eq!(
        report.count,
        c["completeness"]["count_in_region"].as_u64().unwrap() as usize,
        "{name}"
    );
    assert_eq!(got.len(), want.len(), "{name}: found {got:?}");
    for w in &want {
        let best = got
            .iter()
            .map(|g| (g - w).norm() / w.norm().max(1.0))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best <= 1e-10,
            "{name}: root {w} missed (nearest at relative distance {best:e})"
        );
    }
}

#[test]
fn dr_wd_13_823() {
    check_case("DR_wd13.823");
}

#[test]
fn dr_wd_16_537() {
    check_case("DR_wd16.537");
}

#[test]
fn dr_at_w_hat_with_a_root_on_the_edge() {
    check_case("DR_what");
}

#[test]
fn vz2009_example_1() {
    check_case("VZ2009_ex1_s+exp(-s)");
}

#[test]
fn vz2009_example_2() {
    check_case("VZ2009_ex2_9delays");
}

#[test]
fn vz2009_example_3_neutral() {
    check_case("VZ2009_ex3_neutral");
}
