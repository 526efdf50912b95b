//! Synthetic experiments and their measurement errors, for tests and demonstrations.

use super::{IdentifyError, Record};
use crate::plant::Plant;

/// A synthetic experiment: the plant driven by `input` from rest, sampled every `period` s up
/// to `t_end` (RK4 with 10 steps per sample: 1e-12 relative for the paper's plant at 1 kHz).
pub fn synthetic(
    plant: &Plant,
    input: crate::simulate::Signal,
    period: f64,
    t_end: f64,
) -> Result<Record, IdentifyError> {
    use crate::simulate::{Phase, SimSettings, simulate};
    plant.validate()?;
    let tds = crate::model::Tds::plant(plant);
    let phases = [Phase {
        until: t_end,
        a0: tds.a0,
        delayed: tds.delayed,
        b: tds.b,
        input,
    }];
    let settings = SimSettings {
        dt: period / 10.0,
        stride: 10,
        ..SimSettings::default()
    };
    let traj = simulate(&phases, &settings)?;
    let u = traj.t.iter().map(|&t| input.at(t)).collect();
    let x = traj.component(0);
    Record::new(traj.t, u, x)
}

/// Measurement errors of a synthetic experiment: Gaussian noise of standard deviation `sd` (m)
/// on the displacement, then encoder quantisation to multiples of `quantum` (m; 0: none); the
/// ChaCha8 stream of `seed`.
pub fn measured(r: &Record, sd: f64, quantum: f64, seed: u64) -> Record {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let x =
        r.x.iter()
            .map(|&x| {
                let z: f64 = StandardNormal.sample(&mut rng);
                let y = x + sd * z;
                if quantum > 0.0 {
                    quantum * (y / quantum).round()
                } else {
                    y
                }
            })
            .collect();
    Record {
        t: r.t.clone(),
        u: r.u.clone(),
        x,
    }
}
