//! Monte Carlo of the true loop under random parameter errors.

use super::{Reference, Response, check_parameters, response, with_errors};
use crate::design::Design;
use crate::model::ClosedLoop;
use crate::parameter::Parameter;
use crate::plant::{DrLaw, Plant};
use crate::roots::{RootSettings, Status};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// A parameter error's distribution, relative to the nominal value, in percent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ErrorDistribution {
    /// Uniform on `[-percent, +percent]` %.
    Uniform {
        /// Half-width, %.
        percent: f64,
    },
    /// Normal with standard deviation `percent` %.
    Normal {
        /// Standard deviation, %.
        percent: f64,
    },
}

impl ErrorDistribution {
    /// Its width parameter, %.
    pub fn percent(&self) -> f64 {
        match *self {
            Self::Uniform { percent } | Self::Normal { percent } => percent,
        }
    }
}

/// The absorber set-up (experiment 2): the DR's plant is the absorber on a primary driven at
/// `omega`; each sample then also gets the primary's steady-state amplitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AbsorberForcing {
    /// The primary structure.
    pub primary: Plant,
    /// Force amplitude, N.
    pub force: f64,
    /// Forcing frequency, rad/s (the design's `wd` in the paper).
    pub omega: f64,
}

impl AbsorberForcing {
    /// The primary's steady-state amplitude `F |A / (P A - ka^2)|` at `i omega`, with `A` the
    /// DR loop's characteristic function (4) (`ma` times the monic [`ClosedLoop::characteristic`] of the absorber alone) and `P A - ka^2` the
    /// coupled loop's ([`crate::model::coupled_quasipolynomial`], `docs/theory.md` (12)): zero
    /// when `A(i omega) = 0`, the perfect absorber. NaN for a loop that cannot be built (a
    /// parameter error beyond -100 %).
    pub fn residual_amplitude(&self, absorber: &Plant, law: &DrLaw) -> f64 {
        let s = Complex64::new(0.0, self.omega);
        let Ok(cl) = ClosedLoop::absorber(self.primary, *absorber, *law) else {
            return f64::NAN;
        };
        let (Ok(a), Ok(coupled)) = (
            ClosedLoop::sdof(*absorber, *law).and_then(|dr| Ok(dr.characteristic()?)),
            cl.characteristic(),
        ) else {
            return f64::NAN;
        };
        self.force * (absorber.m * a.eval(s) / coupled.eval(s)).norm()
    }

    /// The primary's amplitude without the absorber, `F / |kp - mp omega^2 + i cp omega|`.
    pub fn primary_alone_amplitude(&self) -> f64 {
        let Plant { m, c, k } = self.primary;
        self.force / Complex64::new(k - m * self.omega * self.omega, c * self.omega).norm()
    }
}

/// Settings of [`monte_carlo`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloSettings {
    /// Number of perturbed designs.
    pub samples: usize,
    /// Seed: sample `i` draws from the ChaCha8 stream `i` of this seed, so results do not depend
    /// on the thread count.
    pub seed: u64,
    /// The parameters in error (of [`Parameter::LOOP`]) and their distributions.
    pub errors: Vec<(Parameter, ErrorDistribution)>,
    /// Root-finder settings for the re-solved roots.
    pub roots: RootSettings,
    /// The absorber set-up, for the residual-amplitude distribution (`None`: the DR alone).
    pub absorber: Option<AbsorberForcing>,
}

impl MonteCarloSettings {
    /// `samples` draws of the given errors, seed 1, default root settings, no absorber.
    pub fn new(samples: usize, errors: Vec<(Parameter, ErrorDistribution)>) -> Self {
        Self {
            samples,
            seed: 1,
            errors,
            roots: RootSettings::default(),
            absorber: None,
        }
    }

    /// Checks the settings before any sample is drawn: `samples` in `[1, MAX_SAMPLES]`, the
    /// parameters loop parameters listed once, percentages finite in `[0, 1e3]`, the absorber's
    /// primary, force and frequency, and the root settings. [`monte_carlo`] calls it; sweeps
    /// call it when a spec is read.
    pub fn validate(&self) -> Result<(), super::SensitivityError> {
        if self.samples == 0 {
            return Err(crate::check::ParameterError::NotPositive {
                name: "samples",
                value: 0.0,
            }
            .into());
        }
        crate::check::at_most(
            "samples",
            self.samples,
            MAX_SAMPLES,
            "every sample is kept in memory; split a larger study over seeds or sweep points",
        )?;
        check_parameters(self.errors.iter().map(|(n, _)| *n))?;
        for (_, dist) in &self.errors {
            crate::check::within(
                "percent",
                dist.percent(),
                crate::check::Range { lo: 0.0, hi: 1e3 },
            )?;
        }
        if let Some(a) = &self.absorber {
            a.primary.validate()?;
            crate::check::within("force", a.force, crate::check::FORCE)?;
            crate::check::within("omega", a.omega, crate::check::FREQUENCY)?;
        }
        self.roots.validate()?;
        Ok(())
    }
}

/// The most samples of one Monte Carlo run: every sample is kept (about 200 bytes, and a row
/// of `monte_carlo.csv`); 10^6 samples take some 10 s on two cores.
pub const MAX_SAMPLES: usize = 1_000_000;

/// Quantiles of a sample (sorted order statistics, nearest rank).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    /// Smallest value.
    pub min: f64,
    /// 5 % quantile.
    pub p05: f64,
    /// Median.
    pub p50: f64,
    /// 95 % quantile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Standard deviation (divisor `n - 1`; 0 for one value).
    pub sd: f64,
}

impl Quantiles {
    /// The quantiles of `v` (`None` when empty).
    pub fn of(mut v: Vec<f64>) -> Option<Self> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let at = |p: f64| v[((p * (n - 1) as f64).round() as usize).min(n - 1)];
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n.max(2) - 1) as f64;
        Some(Self {
            min: v[0],
            p05: at(0.05),
            p50: at(0.5),
            p95: at(0.95),
            max: v[n - 1],
            mean,
            sd: var.sqrt(),
        })
    }
}

/// How one Monte Carlo sample ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SampleStatus {
    /// The perturbed spectrum above the floor is certified: the sample counts in the statistics.
    Verified,
    /// A root continues the designed pair, but the spectrum could not be certified.
    Unverified,
    /// No root lies within `0.1 wd` of the first-order prediction.
    NoRootNearPrediction,
    /// The perturbed loop cannot be built (an error beyond -100 % makes a parameter invalid).
    InvalidLoop,
}

impl std::fmt::Display for SampleStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SampleStatus::Verified => "verified",
            SampleStatus::Unverified => "unverified",
            SampleStatus::NoRootNearPrediction => "no_root_near_prediction",
            SampleStatus::InvalidLoop => "invalid_loop",
        })
    }
}

/// One perturbed design of a Monte Carlo run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Its index (and ChaCha8 stream).
    pub index: usize,
    /// The errors drawn, %, in the order of the settings' `errors`.
    pub errors: Vec<f64>,
    /// The true loop's response (`None`: no root near `i wd` was found).
    pub response: Option<Response>,
    /// The primary's steady-state amplitude at the forcing frequency, m (absorber set-up only).
    pub residual_amplitude: Option<f64>,
    /// Whether the coupled primary-absorber loop is stable (certified right-half-plane count
    /// zero; absorber set-up only). The residual amplitude is a steady state only when it is.
    pub coupled_stable: Option<bool>,
    /// How the sample ended; only `verified` samples count in the statistics.
    pub status: SampleStatus,
}

impl Sample {
    /// A sample counts in the statistics when its spectrum is verified.
    pub fn verified(&self) -> bool {
        self.status == SampleStatus::Verified
    }
}

/// The distribution of the true loop's behaviour under random parameter errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarlo {
    /// Samples drawn.
    pub samples: usize,
    /// Samples whose spectrum could not be verified (left out of the statistics).
    pub failed: usize,
    /// Growth rate `Re s*`, 1/s.
    pub growth_rate: Option<Quantiles>,
    /// Frequency `Im s*`, rad/s.
    pub frequency: Option<Quantiles>,
    /// Decay margin of the other roots, 1/s (samples with another root above the floor).
    pub decay_margin: Option<Quantiles>,
    /// Fraction of the verified samples whose oscillation grows (`Re s* > 0`).
    pub probability_of_growth: f64,
    /// Fraction of the verified samples with some root in the right half-plane other than the
    /// designed pair (the design's other roots crossing: a failure of a different kind).
    pub probability_other_unstable: f64,
    /// The primary's residual amplitude, m (absorber set-up only).
    pub residual_amplitude: Option<Quantiles>,
    /// The primary's amplitude without absorber, m (absorber set-up only), for scale.
    pub primary_alone_amplitude: Option<f64>,
    /// Fraction of the absorber samples whose coupled loop is stable.
    pub probability_coupled_stable: Option<f64>,
    /// The nominal design's decay margin, 1/s.
    pub nominal_decay_margin: Option<f64>,
    /// Every sample, in index order.
    pub sample: Vec<Sample>,
}

/// Monte Carlo of the true loop: each sample perturbs the listed parameters (gains of the
/// nominal design otherwise) and re-solves the certified spectrum above the nominal decay margin
/// (see [`Reference`] and [`response`]); samples run in parallel (rayon) and come back in index
/// order, so the result does not depend on the thread count.
pub fn monte_carlo(
    design: &Design,
    settings: &MonteCarloSettings,
) -> Result<MonteCarlo, super::SensitivityError> {
    use rand::{Rng, SeedableRng};
    use rand_distr::{Distribution, StandardNormal};
    use rayon::prelude::*;
    settings.validate()?;
    let reference = Reference::of(design, &settings.roots)?;
    let roots = RootSettings {
        parallel: false,
        ..settings.roots.clone()
    };
    let sample: Vec<Sample> = (0..settings.samples)
        .into_par_iter()
        .map(|index| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(settings.seed);
            rng.set_stream(index as u64);
            let errors: Vec<f64> = settings
                .errors
                .iter()
                .map(|(_, dist)| match *dist {
                    ErrorDistribution::Uniform { percent } => {
                        percent * (2.0 * rng.random::<f64>() - 1.0)
                    }
                    ErrorDistribution::Normal { percent } => {
                        let z: f64 = StandardNormal.sample(&mut rng);
                        percent * z
                    }
                })
                .collect();
            let (plant, law) = with_errors(
                design,
                settings
                    .errors
                    .iter()
                    .zip(&errors)
                    .map(|((n, _), &e)| (*n, e)),
            );
            // invalid perturbed plants (an error beyond -100 %) count as failed samples; after
            // an interrupt the rest are skipped (the run then returns no result)
            let solved = if crate::interrupt::requested() {
                Err(crate::roots::RootError::Interrupted.into())
            } else {
                response(&plant, &law, &reference, &roots)
            };
            let (response, status) = match solved {
                Err(_) => (None, SampleStatus::InvalidLoop),
                Ok(None) => (None, SampleStatus::NoRootNearPrediction),
                Ok(Some(r)) if r.status.is(crate::record::Verdict::Verified) => {
                    (Some(r), SampleStatus::Verified)
                }
                Ok(Some(r)) => (Some(r), SampleStatus::Unverified),
            };
            let (residual_amplitude, coupled_stable) = match &settings.absorber {
                Some(a) => (
                    Some(a.residual_amplitude(&plant, &law)).filter(|x| x.is_finite()),
                    coupled_stable(a, &plant, &law, &roots),
                ),
                None => (None, None),
            };
            Sample {
                index,
                errors,
                response,
                residual_amplitude,
                coupled_stable,
                status,
            }
        })
        .collect();
    if crate::interrupt::requested() {
        return Err(crate::roots::RootError::Interrupted.into());
    }
    let ok: Vec<&Response> = sample
        .iter()
        .filter(|s| s.verified())
        .filter_map(|s| s.response.as_ref())
        .collect();
    let fraction = |n: usize| {
        if ok.is_empty() {
            0.0
        } else {
            n as f64 / ok.len() as f64
        }
    };
    let growing = ok.iter().filter(|r| r.growth_rate > 0.0).count();
    let others = ok
        .iter()
        .filter(|r| r.decay_margin.is_some_and(|m| m >= 0.0))
        .count();
    let absorber = settings.absorber.as_ref();
    let coupled: Vec<bool> = sample.iter().filter_map(|s| s.coupled_stable).collect();
    Ok(MonteCarlo {
        samples: settings.samples,
        failed: sample.len() - ok.len(),
        growth_rate: Quantiles::of(ok.iter().map(|r| r.growth_rate).collect()),
        frequency: Quantiles::of(ok.iter().map(|r| r.frequency).collect()),
        decay_margin: Quantiles::of(ok.iter().filter_map(|r| r.decay_margin).collect()),
        probability_of_growth: fraction(growing),
        probability_other_unstable: fraction(others),
        residual_amplitude: absorber.and_then(|_| {
            Quantiles::of(sample.iter().filter_map(|s| s.residual_amplitude).collect())
        }),
        primary_alone_amplitude: absorber.map(AbsorberForcing::primary_alone_amplitude),
        probability_coupled_stable: absorber
            .map(|_| coupled.iter().filter(|&&b| b).count() as f64 / coupled.len().max(1) as f64),
        nominal_decay_margin: reference.decay_margin,
        sample,
    })
}

/// Whether the coupled loop (12) of `docs/theory.md` has no root in the closed right half-plane
/// (certified count); `None` when it cannot be certified.
fn coupled_stable(
    a: &AbsorberForcing,
    absorber: &Plant,
    law: &DrLaw,
    roots: &RootSettings,
) -> Option<bool> {
    let q = ClosedLoop::absorber(a.primary, *absorber, *law)
        .ok()?
        .characteristic()
        .ok()?;
    let sp = crate::roots::spectrum_above(&q, 0.0, roots, &[]).ok()?;
    (sp.status == Status::Verified).then_some(sp.roots.is_empty())
}
