//! Root finding on the reference cases of data/reference/roots.json (same regions as the peers
//! of scripts/bench-peers.sh), single-threaded and with all cores.

use analysis::quasipoly::Quasipolynomial;
use analysis::roots::{Region, RootSettings, Status, find_roots};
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

fn bench(c: &mut Criterion) {
    let settings = RootSettings::default();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let all = rayon::ThreadPoolBuilder::new().build().unwrap();
    for (name, q, region) in cases() {
        let report = find_roots(&q, &region, &settings).unwrap();
        assert_eq!(report.status, Status::Verified, "{name}");
        let mut group = c.benchmark_group(format!("find_roots/{name}"));
        group.sample_size(20);
        group.bench_function("1 thread", |b| {
            one.install(|| b.iter(|| find_roots(black_box(&q), &region, &settings).unwrap()))
        });
        group.bench_function(format!("{} threads", all.current_num_threads()), |b| {
            all.install(|| b.iter(|| find_roots(black_box(&q), &region, &settings).unwrap()))
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
