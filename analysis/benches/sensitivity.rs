//! Monte Carlo of 10^5 perturbed designs, each with its certified spectrum above the nominal
//! decay margin (growth rate, frequency, decay margin).

use analysis::design::{DesignInput, design};
use analysis::plant::Plant;
use analysis::sensitivity::{ErrorDistribution, MonteCarloSettings, monte_carlo};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let d = design(
        &Plant::new(1.861, 2.495, 355.6).unwrap(),
        &DesignInput::new(0.012, 13.823),
    )
    .unwrap();
    let settings = MonteCarloSettings::new(
        100_000,
        analysis::parameter::Parameter::LOOP
            .iter()
            .map(|&p| (p, ErrorDistribution::Normal { percent: 1.0 }))
            .collect(),
    );
    let mut group = c.benchmark_group("monte_carlo");
    group.sample_size(10);
    group.bench_function("paper_design_1e5_samples", |b| {
        b.iter(|| monte_carlo(&d, &settings).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
