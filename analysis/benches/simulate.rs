//! One 20 s run of the paper's experiment 2 (the DR absorber), ideal simulation at dt = 1e-4 s,
//! the accuracy of the reference (4e-10 m); and experiment 1.

use analysis::design::{DesignInput, design};
use analysis::plant::Plant;
use analysis::simulate::{
    AbsorberSetup, Method, SimSettings, absorber_experiment, sdof_experiment, simulate,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
    let d = design(&plant, &DesignInput::new(0.012, 13.823)).unwrap();
    let setup = AbsorberSetup {
        force: 4.0,
        omega: 13.823,
        t_on: Some(5.0),
        t_end: 20.0,
    };
    let settings = SimSettings::default();
    let exp2 = absorber_experiment(
        &d.on_primary(Plant::new(2.793, 4.325, 763.8).unwrap())
            .unwrap(),
        &setup,
    );
    let exp1 = sdof_experiment(&d.closed_loop(), 5.0, 3.0, 20.0);
    let mut group = c.benchmark_group("simulate");
    group.sample_size(20);
    group.bench_function("experiment_2_absorber_20s", |b| {
        b.iter(|| simulate(black_box(&exp2), &settings).unwrap())
    });
    group.bench_function("experiment_1_sdof_20s", |b| {
        b.iter(|| simulate(black_box(&exp1), &settings).unwrap())
    });
    // the exponential scheme at dt = 1e-3 s: 1.5e-13 m from the reference (tests)
    let fast = SimSettings {
        dt: 1e-3,
        stride: 1,
        method: Method::Exponential,
    };
    group.bench_function("experiment_2_absorber_20s_exponential_dt1e-3", |b| {
        b.iter(|| simulate(black_box(&exp2), &fast).unwrap())
    });
    let sparse_out = SimSettings {
        stride: 1000,
        ..fast
    };
    group.bench_function("experiment_2_exponential_dt1e-3_output_1hz", |b| {
        b.iter(|| simulate(black_box(&exp2), &sparse_out).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
