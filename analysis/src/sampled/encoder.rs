//! What the encoder does to the sustained oscillation (`docs/theory.md` 9.7): experiment 1 on
//! the sampled loop with the position measured as an incremental encoder counts it, over many
//! seeds, beside the linear loop's amplitude (exact measurement).
//!
//! An incremental encoder is zeroed where it is switched on and counts the edges it crosses,
//! so it reads `q floor((x + o) / q)` with `o` the unknown position of the rest point between
//! two edges: uniform in `[0, q)`, one draw per run (the seed). Optional white noise of standard
//! deviation `noise` is added to `x` before counting (vibration of the read head).

use super::controller::SampledLoop;
use super::simulation::{run_sampled, simulate_sampled};
use crate::check::{Range, within};
use crate::design::Design;
use crate::simulate::{SimulateError, amplitude};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The encoder study's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EncoderStudy {
    /// Encoder resolution `q`, m, in `[1e-12, 1]`.
    pub quantum: f64,
    /// Standard deviation of white noise on the position before counting, m, in `[0, 1]`.
    pub noise: f64,
    /// Runs (encoder offsets), `1..=10000`.
    pub seeds: usize,
    /// The first run's seed; run `i` uses `seed + i` (ChaCha8), so any thread count gives the
    /// same numbers.
    pub seed: u64,
    /// Experiment 1's step force, N.
    pub step_force: f64,
    /// Switch-on time of the DR law, s.
    pub t_on: f64,
    /// End of the run, s.
    pub t_end: f64,
    /// The amplitude is half of `max - min` of `x` over the last `window` seconds.
    pub window: f64,
}

impl Default for EncoderStudy {
    /// 32 runs of the paper's experiment 1 (5 N, on at 3 s, to 20 s) with a `1e-5` m encoder,
    /// amplitude over the last 2 s.
    fn default() -> Self {
        Self {
            quantum: 1e-5,
            noise: 0.0,
            seeds: 32,
            seed: 1,
            step_force: 5.0,
            t_on: 3.0,
            t_end: 20.0,
            window: 2.0,
        }
    }
}

/// The most samples the study simulates in all (`seeds * t_end / T`): about 20 s on 2 cores.
pub const MAX_ENCODER_SAMPLES: usize = 1_000_000_000;

impl EncoderStudy {
    /// Checks the documented bounds, and the total number of samples against
    /// [`MAX_ENCODER_SAMPLES`] at period `period`.
    pub fn validate(&self, period: f64) -> Result<(), SimulateError> {
        within("quantum", self.quantum, Range { lo: 1e-12, hi: 1.0 })?;
        within("noise", self.noise, Range { lo: 0.0, hi: 1.0 })?;
        within(
            "seeds",
            self.seeds as f64,
            Range {
                lo: 1.0,
                hi: 10000.0,
            },
        )?;
        within("t_on", self.t_on, Range { lo: 0.0, hi: 1e9 })?;
        crate::check::finite("t_end", self.t_end)?;
        if self.t_end <= self.t_on {
            return Err(SimulateError::OutOfOrder {
                what: "t_end",
                t: self.t_end,
                before: self.t_on,
                hint: "the run must go on after the switch-on",
            });
        }
        within(
            "window",
            self.window,
            Range {
                lo: 0.0,
                hi: self.t_end - self.t_on,
            },
        )?;
        let samples = self.seeds as f64 * (self.t_end / period).ceil();
        if samples > MAX_ENCODER_SAMPLES as f64 {
            return Err(SimulateError::TooLarge {
                what: "samples over all runs (seeds * t_end / T)",
                value: samples.min(usize::MAX as f64) as usize,
                limit: MAX_ENCODER_SAMPLES,
                hint: "fewer seeds or a shorter run",
            });
        }
        Ok(())
    }
}

/// The sustained amplitude with the encoder, over the runs, beside the linear loop's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EncoderSpread {
    /// The linear loop's amplitude (exact measurement), m: the prediction.
    pub linear_amplitude: f64,
    /// Each run's amplitude, m, in seed order.
    pub amplitudes: Vec<f64>,
    /// Their mean, m.
    pub mean: f64,
    /// Their sample standard deviation, m (0 for one run).
    pub std: f64,
    /// The smallest, m.
    pub min: f64,
    /// The largest, m.
    pub max: f64,
    /// `(mean - linear) / linear`.
    pub relative_deviation: f64,
    /// `std / linear`.
    pub relative_spread: f64,
}

/// Experiment 1 of `design` on the sampled loop `lp` (its own `quantum` ignored) with the
/// encoder of `study`, every run in parallel (`docs/theory.md` 9.7).
pub fn encoder_spread(
    design: &Design,
    lp: &SampledLoop,
    study: &EncoderStudy,
) -> Result<EncoderSpread, SimulateError> {
    use rand::{Rng, SeedableRng};
    use rand_distr::{Distribution, StandardNormal};
    let exact = SampledLoop {
        quantum: None,
        ..*lp
    };
    study.validate(lp.period)?;
    // the linear run checks the loop and the times
    let linear = simulate_sampled(design, &exact, study.step_force, study.t_on, study.t_end)?;
    let from = study.t_end - study.window;
    let amp = |traj: &crate::simulate::Trajectory| {
        amplitude(&traj.t, &traj.component(0), from, study.t_end)
    };
    let linear_amplitude = amp(&linear);
    let (q, sd) = (study.quantum, study.noise);
    let amplitudes: Vec<f64> = (0..study.seeds)
        .into_par_iter()
        .map(|i| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(study.seed.wrapping_add(i as u64));
            let offset = q * rng.random::<f64>();
            let traj = run_sampled(
                design,
                &exact,
                study.step_force,
                study.t_on,
                study.t_end,
                |x| {
                    let z: f64 = if sd > 0.0 {
                        StandardNormal.sample(&mut rng)
                    } else {
                        0.0
                    };
                    q * ((x + sd * z + offset) / q).floor()
                },
            );
            amp(&traj)
        })
        .collect();
    let n = amplitudes.len() as f64;
    let mean = amplitudes.iter().sum::<f64>() / n;
    let std = if amplitudes.len() > 1 {
        (amplitudes.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    let min = amplitudes.iter().copied().fold(f64::INFINITY, f64::min);
    let max = amplitudes.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok(EncoderSpread {
        linear_amplitude,
        mean,
        std,
        min,
        max,
        relative_deviation: (mean - linear_amplitude) / linear_amplitude,
        relative_spread: std / linear_amplitude,
        amplitudes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{DesignInput, design};
    use crate::plant::Plant;
    use crate::sampled::{VelocityEstimate, compensate};

    fn paper_compensated() -> (Design, SampledLoop) {
        let p = Plant::new(1.861, 2.495, 355.6).unwrap();
        let d = design(&p, &DesignInput::new(0.012, 13.823)).unwrap();
        let lp = SampledLoop::for_design(&d, 1e-3, VelocityEstimate::Filtered { cutoff_hz: 100.0 })
            .unwrap();
        let c = compensate(&d, &lp).unwrap();
        (
            Design {
                g1: c.g1,
                g2: c.g2,
                ..d
            },
            lp,
        )
    }

    #[test]
    fn a_fine_encoder_approaches_the_linear_amplitude() {
        let (d, lp) = paper_compensated();
        let mut last = f64::INFINITY;
        for q in [1e-5, 1e-7, 1e-9] {
            let s = encoder_spread(
                &d,
                &lp,
                &EncoderStudy {
                    quantum: q,
                    seeds: 8,
                    t_end: 10.0,
                    ..EncoderStudy::default()
                },
            )
            .unwrap();
            let err = s.relative_deviation.abs() + s.relative_spread;
            // the quantisation error is of the order q / amplitude (14 mm here) or smaller
            assert!(err < 10.0 * q / s.linear_amplitude, "{q}: {s:?}");
            assert!(err < last || err < 1e-12, "{q}: {err} after {last}");
            last = err;
        }
    }

    #[test]
    fn the_runs_are_the_same_whatever_the_thread_count() {
        let (d, lp) = paper_compensated();
        let study = EncoderStudy {
            seeds: 4,
            t_end: 6.0,
            noise: 1e-6,
            ..EncoderStudy::default()
        };
        let a = encoder_spread(&d, &lp, &study).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let b = pool.install(|| encoder_spread(&d, &lp, &study).unwrap());
        assert_eq!(a, b);
        assert!(a.std > 0.0);
    }

    #[test]
    fn bounds_are_named() {
        let (d, lp) = paper_compensated();
        for (study, name) in [
            (
                EncoderStudy {
                    seeds: 0,
                    ..EncoderStudy::default()
                },
                "seeds",
            ),
            (
                EncoderStudy {
                    quantum: 0.0,
                    ..EncoderStudy::default()
                },
                "quantum",
            ),
            (
                EncoderStudy {
                    window: 30.0,
                    ..EncoderStudy::default()
                },
                "window",
            ),
        ] {
            let e = encoder_spread(&d, &lp, &study).unwrap_err().to_string();
            assert!(e.starts_with(name), "{e}");
        }
    }
}
