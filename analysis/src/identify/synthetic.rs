//! Synthetic experiments and their measurement errors, for tests and demonstrations.

use super::{IdentifyError, InputHold, Record};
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
    let phases = [Phase::of(tds, t_end, input)];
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

/// A synthetic experiment as a rig makes it: the input sampled every `period` s and applied
/// as `hold` says (held over each sample by a DAC: [`InputHold::Zoh`]; linear between samples:
/// `Foh`; or the continuous signal itself: `Continuous`, as [`synthetic`]), the displacement
/// sampled, from rest to `t_end`. Integrated by RK4 with 50 steps per sample on the applied
/// force, independently of the estimator's matrix exponential (1e-12 relative at 1 kHz for
/// the paper's plant).
pub fn synthetic_held(
    plant: &Plant,
    input: crate::simulate::Signal,
    period: f64,
    t_end: f64,
    hold: InputHold,
) -> Result<Record, IdentifyError> {
    plant.validate()?;
    crate::check::within("period", period, crate::check::Range { lo: 1e-6, hi: 1.0 })?;
    crate::check::within(
        "t_end",
        t_end,
        crate::check::Range {
            lo: 3.0 * period,
            hi: 1e6,
        },
    )?;
    let n = (t_end / period).round() as usize;
    if n > crate::simulate::MAX_STEPS / 50 {
        return Err(crate::simulate::SimulateError::TooLarge {
            what: "samples (t_end / period)",
            value: n,
            limit: crate::simulate::MAX_STEPS / 50,
            hint: "shorten t_end",
        }
        .into());
    }
    let sub = 50;
    let h = period / sub as f64;
    let Plant { m, c, k } = *plant;
    let f = |x: f64, v: f64, u: f64| (v, (u - c * v - k * x) / m);
    let (mut x, mut v) = (0.0, 0.0);
    let (mut t, mut us, mut xs) = (
        Vec::with_capacity(n + 1),
        Vec::with_capacity(n + 1),
        Vec::with_capacity(n + 1),
    );
    for i in 0..=n {
        let ti = i as f64 * period;
        let (u0, u1) = (input.at(ti), input.at(ti + period));
        t.push(ti);
        us.push(u0);
        xs.push(x);
        // the force at a time s into the sample
        let force = |s: f64| match hold {
            InputHold::Zoh => u0,
            InputHold::Foh => u0 + (u1 - u0) * s / period,
            InputHold::Continuous => input.at(ti + s),
        };
        for j in 0..sub {
            let s0 = j as f64 * h;
            let (fa, fm, fb) = (force(s0), force(s0 + 0.5 * h), force(s0 + h));
            let (k1x, k1v) = f(x, v, fa);
            let (k2x, k2v) = f(x + 0.5 * h * k1x, v + 0.5 * h * k1v, fm);
            let (k3x, k3v) = f(x + 0.5 * h * k2x, v + 0.5 * h * k2v, fm);
            let (k4x, k4v) = f(x + h * k3x, v + h * k3v, fb);
            x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
    }
    Record::new(t, us, xs)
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
