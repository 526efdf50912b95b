//! Certified design points per second: the admissible-space map of the paper's plant, ideal
//! and as the sampled controller implements it.

use analysis::admissible::{MapGrid, MapSettings, map};
use analysis::plant::Plant;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
    let settings = MapSettings::default();
    // 1000 points: 5 delays up to the paper's, zeta_bar from 0.2 to 0.6 (below and at the
    // theorem), 40 frequencies across the platform's band 0 to 50.26 rad/s
    let grid = MapGrid {
        h: (1..=5).map(|i| 0.0024 * i as f64).collect(),
        zeta_bar: (0..5).map(|i| 0.2 + 0.1 * i as f64).collect(),
        wd: (1..=40).map(|i| 1.25 * i as f64).collect(),
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let all = rayon::ThreadPoolBuilder::new().build().unwrap();
    let mut group = c.benchmark_group("map/paper_plant_1000_points");
    group.throughput(Throughput::Elements(grid.len() as u64));
    group.sample_size(10);
    group.bench_function("1 thread", |b| {
        one.install(|| b.iter(|| map(&plant, &grid, &settings).unwrap()))
    });
    group.bench_function(format!("{} threads", all.current_num_threads()), |b| {
        all.install(|| b.iter(|| map(&plant, &grid, &settings).unwrap()))
    });
    group.finish();

    // as the sampled controller implements it (1 kHz, 100 Hz filter; delays of 2 to 50
    // samples): every root of each point's characteristic polynomial enclosed, nominal and
    // compensated
    let sampled_grid = MapGrid {
        h: [2, 6, 12, 25, 50]
            .iter()
            .map(|&n| n as f64 * 1e-3)
            .collect(),
        ..grid.clone()
    };
    let points = map(&plant, &sampled_grid, &settings).unwrap();
    let spec = analysis::sampled::SampledSpec {
        fs: 1000.0,
        velocity: analysis::sampled::VelocityEstimate::Filtered { cutoff_hz: 100.0 },
        latency: 0,
    };
    let mut group = c.benchmark_group("map/sampled_1khz_1000_points");
    group.throughput(Throughput::Elements(points.len() as u64));
    group.sample_size(10);
    group.bench_function(format!("{} threads", all.current_num_threads()), |b| {
        all.install(|| b.iter(|| analysis::admissible::sampled_map(&plant, &points, &spec)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
