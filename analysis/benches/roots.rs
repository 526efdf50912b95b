//! Root finding on the reference cases of data/reference/roots.json, on the matrix systems
//! of data/reference/tds_roots.json (same regions as the peers of scripts/bench-peers.sh) and
//! on a structure (data/systems/chain16.json: 16 masses, 32 states, one delayed feedback) by
//! the determinant and through its undamped modes, single-threaded and with all cores.

use analysis::model::SystemSpec;
use analysis::quasipoly::Quasipolynomial;
use analysis::roots::{
    Characteristic, Determinant, Region, RootSettings, SecondOrder, Status, find_roots,
};
use criterion::{Criterion, criterion_group, criterion_main};
use serde_json::Value;
use std::hint::black_box;

fn num(v: &Value) -> f64 {
    match v {
        Value::String(s) => s.parse().unwrap(),
        other => other.as_f64().unwrap(),
    }
}

/// The reference cases: (name, quasipolynomial, region).
pub fn cases() -> Vec<(String, Quasipolynomial, Region)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/reference/roots.json");
    let all: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    all["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let delays = c["delays"].as_array().unwrap().iter().map(num).collect();
            let coefs = c["coefs_ascending"]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| r.as_array().unwrap().iter().map(num).collect())
                .collect();
            let r: Vec<f64> = c["region"].as_array().unwrap().iter().map(num).collect();
            (
                c["name"].as_str().unwrap().to_string(),
                Quasipolynomial::new(delays, coefs).unwrap(),
                Region::new(r[0], r[1], r[2], r[3]).unwrap(),
            )
        })
        .collect()
}

/// The matrix systems of tds_roots.json: (`tds_` + file stem, determinant, upper half of the
/// reference region).
pub fn matrix_cases() -> Vec<(String, Determinant, Region)> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let read = |file: &str| -> Determinant {
        let text = std::fs::read_to_string(format!("{root}/{file}")).unwrap();
        let spec: SystemSpec = if file.ends_with(".toml") {
            toml::from_str(&text).unwrap()
        } else {
            serde_json::from_str(&text).unwrap()
        };
        Determinant::new(&spec.to_tds().unwrap())
    };
    let path = format!("{root}/data/reference/tds_roots.json");
    let all: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    all["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let file = c["system"].as_str().unwrap();
            let r: Vec<f64> = c["region"].as_array().unwrap().iter().map(num).collect();
            let stem = file.rsplit('/').next().unwrap().split('.').next().unwrap();
            (
                format!("tds_{stem}"),
                read(file),
                Region::new(r[0], r[1], 0.0, r[3]).unwrap(),
            )
        })
        .chain(std::iter::once((
            "structure_chain16".to_string(),
            read("data/systems/chain16.json"),
            Region::new(-30.0, 5.0, 0.0, 500.0).unwrap(),
        )))
        .collect()
}

fn bench_one<F: Characteristic>(c: &mut Criterion, name: &str, q: &F, region: &Region) {
    let settings = RootSettings::default();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let all = rayon::ThreadPoolBuilder::new().build().unwrap();
    let report = find_roots(q, region, &settings).unwrap();
    assert_eq!(report.status, Status::Verified, "{name}");
    let mut group = c.benchmark_group(format!("find_roots/{name}"));
    group.sample_size(20);
    group.bench_function("1 thread", |b| {
        one.install(|| b.iter(|| find_roots(black_box(q), region, &settings).unwrap()))
    });
    group.bench_function(format!("{} threads", all.current_num_threads()), |b| {
        all.install(|| b.iter(|| find_roots(black_box(q), region, &settings).unwrap()))
    });
    group.finish();
}

/// data/systems/chain16.json through its undamped modes (theory 12.7), the same region as the
/// determinant's `structure_chain16`.
fn structure_modal() -> SecondOrder {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/systems/chain16.json");
    let spec: SystemSpec = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    SecondOrder::new(&spec.to_second_order().unwrap()).unwrap()
}

fn bench(c: &mut Criterion) {
    for (name, q, region) in cases() {
        bench_one(c, &name, &q, &region);
    }
    for (name, d, region) in matrix_cases() {
        bench_one(c, &name, &d, &region);
    }
    bench_one(
        c,
        "structure_chain16_modal",
        &structure_modal(),
        &Region::new(-30.0, 5.0, 0.0, 500.0).unwrap(),
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
