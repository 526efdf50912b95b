//! Monte Carlo of 10^5 perturbed designs, each with its certified root near i wd.

use analysis::design::{DesignInput, design};
use analysis::plant::Plant;
use analysis::roots::RootSettings;
use analysis::sensitivity::{ErrorDistribution, MonteCarloSettings, monte_carlo};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let d = design(
        &Plant::new(1.861, 2.495, 355.6).unwrap(),
        &DesignInput::new(0.012, 13.823),
    )
    .unwrap();
    let settings = MonteCarloSettings {
        samples: 100_000,
        seed: 1,
        errors: ["m", "c", "k", "h", "g1", "g2", "kd"]
            .iter()
            .map(|p| (p.to_string(), ErrorDistribution::Normal { percent: 1.0 }))
            .collect(),
        roots: RootSettings::default(),
    };
    let mut group = c.benchmark_group("monte_carlo");
    group.sample_size(10);
    group.bench_function("paper_design_1e5_samples", |b| {
        b.iter(|| monte_carlo(&d, &settings).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
