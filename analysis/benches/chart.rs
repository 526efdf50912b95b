//! A stability chart of the 3 x 3 two-delay system `data/systems/two_delay3.json` over
//! `(tau1, tau2)` in `[0, 2]^2` (ten crossing curves, seventeen regions, every count certified),
//! against the gridded alternative timed in the same run: the certified right-half-plane count
//! at the centre of every cell of a 40 x 40 and of a 240 x 240 grid of the box (TDS-CONTROL's
//! way, there with the spectral abscissa), which places a boundary only to a cell and gives
//! no crossing frequencies or directions.

use analysis::chart::{Axis, ChartSettings, ChartStatus, chart};
use analysis::model::SystemSpec;
use analysis::roots::{Determinant, RootSettings, Status, rhp_count};
use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;

fn system(spec: &SystemSpec, tau: &[f64]) -> Result<Determinant, String> {
    let mut spec = spec.clone();
    let h = spec.ha.as_mut().ok_or("no hA")?;
    h[1] = tau[0];
    h[2] = tau[1];
    Ok(Determinant::new(&spec.to_tds().map_err(|e| e.to_string())?))
}

fn bench(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/systems/two_delay3.json"
    );
    let spec: SystemSpec = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let family = |p: &[f64]| system(&spec, p);
    let axis = |name: &str| Axis {
        name: name.into(),
        lo: 0.0,
        hi: 2.0,
    };
    let settings = ChartSettings::default();
    let first = chart(&family, &axis("tau1"), &axis("tau2"), &settings).unwrap();
    assert_eq!(first.status, ChartStatus::Verified);
    assert_eq!(first.curves.len(), 10);
    let mut group = c.benchmark_group("chart");
    group.sample_size(10);
    group.bench_function("two_delay3_curves_and_regions", |b| {
        b.iter(|| chart(&family, &axis("tau1"), &axis("tau2"), &settings).unwrap())
    });
    // a coarse grid, and one as fine as the chart's raster (240 x 240)
    let roots = RootSettings::default();
    for n in [40usize, 240] {
        group.bench_function(format!("two_delay3_grid_{n}x{n}_counts"), |b| {
            b.iter(|| {
                let counts: Vec<(usize, Status)> = (0..n * n)
                    .into_par_iter()
                    .map(|k| {
                        let node = |i: usize| 2.0 * (i as f64 + 0.5) / n as f64;
                        let p = [node(k % n), node(k / n)];
                        rhp_count(&family(&p).unwrap(), &roots).unwrap()
                    })
                    .collect();
                counts
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
