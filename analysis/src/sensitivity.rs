//! Sensitivity of a DR design to parameter errors: how the designed root `s* = i wd` moves.
//!
//! The design fixes the gains; the true loop's characteristic function
//! `Q(s) = m s^2 + (c + kd) s + k + (g1 + g2 s) e^{-h s}` (4) has its root `s*` move, to first
//! order, by `ds*/dp = -(dQ/dp) / (dQ/ds)` at `s*`, for each parameter `p` in
//! `{m, c, k, h, g1, g2, kd}`. `d(Re s*)/dp` is the growth rate per unit error,
//! `d(Im s*)/dp` the frequency shift.

use crate::design::Design;
use crate::plant::{DrLaw, Plant};
use crate::roots::{Region, RootSettings, Status, find_roots_near};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Why a sensitivity study cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// A parameter name that is not one of [`PARAMETERS`].
    #[error("unknown parameter '{name}': expected one of m, c, k, h, g1, g2, kd")]
    UnknownParameter {
        /// The name given.
        name: String,
    },
}

/// The parameters a DR design depends on.
pub const PARAMETERS: [&str; 7] = ["m", "c", "k", "h", "g1", "g2", "kd"];

/// First-order motion of the designed root for one parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RootSensitivity {
    /// `m`, `c`, `k`, `h`, `g1`, `g2` or `kd`.
    pub parameter: String,
    /// Its nominal value (SI units).
    pub value: f64,
    /// `d(Re s*)/dp`: growth rate per unit of the parameter, 1/s per unit.
    pub d_re: f64,
    /// `d(Im s*)/dp`: frequency shift per unit, rad/s per unit.
    pub d_im: f64,
    /// Growth rate for a +1 % error, 1/s.
    pub d_re_per_percent: f64,
    /// Frequency shift for a +1 % error, rad/s.
    pub d_im_per_percent: f64,
}

/// The field of `plant` or `law` that a parameter name (one of [`PARAMETERS`]) denotes.
fn field<'a>(plant: &'a mut Plant, law: &'a mut DrLaw, name: &str) -> &'a mut f64 {
    match name {
        "m" => &mut plant.m,
        "c" => &mut plant.c,
        "k" => &mut plant.k,
        "h" => &mut law.h,
        "g1" => &mut law.g1,
        "g2" => &mut law.g2,
        "kd" => &mut law.kd,
        _ => unreachable!("one of PARAMETERS"),
    }
}

/// The plant and law of a design with one parameter replaced.
fn with_parameter(design: &Design, name: &str, value: f64) -> (Plant, DrLaw) {
    let (mut plant, mut law) = (design.plant, design.law());
    *field(&mut plant, &mut law, name) = value;
    (plant, law)
}

fn nominal(design: &Design, name: &str) -> f64 {
    let (mut plant, mut law) = (design.plant, design.law());
    *field(&mut plant, &mut law, name)
}

/// `ds*/dp` for every parameter, at `s* = i wd` (exact: no finite differences).
///
/// ```
/// use analysis::design::{design, DesignInput};
/// use analysis::plant::Plant;
/// let d = design(&Plant::new(1.861, 2.495, 355.6).unwrap(), &DesignInput::new(0.012, 13.823)).unwrap();
/// let s = analysis::sensitivity::root_sensitivities(&d);
/// assert_eq!(s.len(), 7);
/// ```
pub fn root_sensitivities(design: &Design) -> Vec<RootSensitivity> {
    let s = Complex64::new(0.0, design.wd);
    let Plant { m, c, k: _ } = design.plant;
    let DrLaw { g1, g2, kd, h } = design.law();
    let e = (-h * s).exp();
    let dq_ds = 2.0 * m * s + c + kd + (g2 - h * (g1 + g2 * s)) * e;
    PARAMETERS
        .iter()
        .map(|&name| {
            let dq_dp = match name {
                "m" => s * s,
                "c" | "kd" => s,
                "k" => Complex64::new(1.0, 0.0),
                "h" => -s * (g1 + g2 * s) * e,
                "g1" => e,
                "g2" => s * e,
                _ => unreachable!(),
            };
            let ds = -dq_dp / dq_ds;
            let value = nominal(design, name);
            RootSensitivity {
                parameter: name.to_string(),
                value,
                d_re: ds.re,
                d_im: ds.im,
                d_re_per_percent: ds.re * 0.01 * value,
                d_im_per_percent: ds.im * 0.01 * value,
            }
        })
        .collect()
}

/// The root near `i wd` of the loop with `parameter` set to `value` (design gains otherwise),
/// re-solved and certified in a box around the designed root; `None` unless exactly one root
/// is verified there.
pub fn perturbed_root(
    design: &Design,
    parameter: &str,
    value: f64,
    settings: &RootSettings,
) -> Result<Option<Complex64>, crate::Error> {
    let (plant, law) = with_parameter(design, parameter, value);
    root_near(&plant, &law, design.wd, settings)
}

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

/// Settings of [`monte_carlo`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloSettings {
    /// Number of perturbed designs.
    pub samples: usize,
    /// Seed: sample `i` draws from the ChaCha8 stream `i` of this seed, so results do not depend
    /// on the thread count.
    pub seed: u64,
    /// The parameters in error (names of [`PARAMETERS`]) and their distributions.
    pub errors: Vec<(String, ErrorDistribution)>,
    /// Root-finder settings for the re-solved roots.
    pub roots: RootSettings,
}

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
}

impl Quantiles {
    fn of(mut v: Vec<f64>) -> Option<Self> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let at = |p: f64| v[((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)];
        Some(Self {
            min: v[0],
            p05: at(0.05),
            p50: at(0.5),
            p95: at(0.95),
            max: v[v.len() - 1],
            mean: v.iter().sum::<f64>() / v.len() as f64,
        })
    }
}

/// The distribution of the designed root under random parameter errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarlo {
    /// Samples drawn.
    pub samples: usize,
    /// Samples whose root near `i wd` could not be verified (left out of the statistics).
    pub failed: usize,
    /// Growth rate `Re s*`, 1/s.
    pub growth_rate: Option<Quantiles>,
    /// Frequency `Im s*`, rad/s.
    pub frequency: Option<Quantiles>,
    /// Fraction of the verified samples whose oscillation grows (`Re s* > 0`).
    pub probability_of_growth: f64,
}

/// Monte Carlo of the designed root: each sample perturbs the listed parameters (gains of the
/// nominal design otherwise) and re-solves the certified root near `i wd`; samples run in
/// parallel (rayon) and come back in index order.
pub fn monte_carlo(
    design: &Design,
    settings: &MonteCarloSettings,
) -> Result<MonteCarlo, crate::Error> {
    use rand::{Rng, SeedableRng};
    use rand_distr::{Distribution, StandardNormal};
    use rayon::prelude::*;
    for (name, dist) in &settings.errors {
        if !PARAMETERS.contains(&name.as_str()) {
            return Err(SensitivityError::UnknownParameter { name: name.clone() }.into());
        }
        let (ErrorDistribution::Uniform { percent } | ErrorDistribution::Normal { percent }) =
            *dist;
        crate::error::nonnegative("percent", percent)?;
    }
    let results: Vec<Result<Option<Complex64>, crate::Error>> = (0..settings.samples)
        .into_par_iter()
        .map(|i| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(settings.seed);
            rng.set_stream(i as u64);
            let mut plant = design.plant;
            let mut law = design.law();
            for (name, dist) in &settings.errors {
                let delta = match *dist {
                    ErrorDistribution::Uniform { percent } => {
                        percent * (2.0 * rng.random::<f64>() - 1.0)
                    }
                    ErrorDistribution::Normal { percent } => {
                        let z: f64 = StandardNormal.sample(&mut rng);
                        percent * z
                    }
                };
                *field(&mut plant, &mut law, name) *= 1.0 + delta / 100.0;
            }
            root_near(&plant, &law, design.wd, &settings.roots)
        })
        .collect();
    let mut roots = Vec::with_capacity(results.len());
    let mut failed = 0;
    for r in results {
        match r {
            Ok(Some(s)) => roots.push(s),
            Ok(None) | Err(_) => failed += 1,
        }
    }
    let growing = roots.iter().filter(|s| s.re > 0.0).count();
    Ok(MonteCarlo {
        samples: settings.samples,
        failed,
        probability_of_growth: if roots.is_empty() {
            0.0
        } else {
            growing as f64 / roots.len() as f64
        },
        growth_rate: Quantiles::of(roots.iter().map(|s| s.re).collect()),
        frequency: Quantiles::of(roots.iter().map(|s| s.im).collect()),
    })
}

/// The certified root of the loop `(plant, law)` in a box around `i wd`.
fn root_near(
    plant: &Plant,
    law: &DrLaw,
    wd: f64,
    settings: &RootSettings,
) -> Result<Option<Complex64>, crate::Error> {
    let q = plant.closed_loop(law)?;
    let region = Region::new(-0.05 * wd, 0.05 * wd, 0.9 * wd, 1.1 * wd)?;
    let settings = RootSettings {
        conjugates: false,
        parallel: false,
        ..settings.clone()
    };
    let report = find_roots_near(&q, &region, &settings, &[Complex64::new(0.0, wd)])?;
    Ok(match (&report.status, report.roots.as_slice()) {
        (Status::Verified, [r]) => Some(r.s()),
        _ => None,
    })
}
