//! How a law's designed pair moves with errors in the plant and the law (`docs/theory.md`
//! section 14.5): first order, exact by implicit differentiation, and Monte Carlo with every
//! sample's root certified.

use super::{Law, LawError, LawSpec};
use crate::Complex64;
use crate::check::{Range, at_most, positive, within};
use crate::plant::Plant;
use crate::roots::{Region, RootSettings, Status, find_roots};
use crate::sensitivity::Quantiles;
use serde::{Deserialize, Serialize};

/// A parameter of a law's loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawParameter {
    /// Mass `m`.
    M,
    /// Damping `c`.
    C,
    /// Stiffness `k`.
    K,
    /// The gain `g`.
    G,
    /// The delay `tau`.
    Tau,
    /// The distributed law's window `T`.
    Window,
}

impl LawParameter {
    /// The parameters of `law`: `m, c, k, g, tau` and, for the distributed law, `window`.
    pub fn of(law: &Law) -> Vec<Self> {
        let mut all = vec![Self::M, Self::C, Self::K, Self::G, Self::Tau];
        if matches!(law.spec, LawSpec::Distributed { .. }) {
            all.push(Self::Window);
        }
        all
    }

    /// The name as written in the output.
    pub fn name(self) -> &'static str {
        match self {
            Self::M => "m",
            Self::C => "c",
            Self::K => "k",
            Self::G => "g",
            Self::Tau => "tau",
            Self::Window => "window",
        }
    }

    fn value(self, plant: &Plant, law: &Law) -> f64 {
        match self {
            Self::M => plant.m,
            Self::C => plant.c,
            Self::K => plant.k,
            Self::G => law.g,
            Self::Tau => law.tau,
            Self::Window => match law.spec {
                LawSpec::Distributed { window } => window,
                LawSpec::Acceleration => 0.0,
            },
        }
    }

    /// The plant and law with this parameter scaled by `1 + relative`.
    fn scaled(self, plant: &Plant, law: &Law, relative: f64) -> (Plant, Law) {
        let (mut p, mut l) = (*plant, *law);
        let f = 1.0 + relative;
        match self {
            Self::M => p.m *= f,
            Self::C => p.c *= f,
            Self::K => p.k *= f,
            Self::G => l.g *= f,
            Self::Tau => l.tau *= f,
            Self::Window => {
                if let LawSpec::Distributed { window } = l.spec {
                    l.spec = LawSpec::Distributed { window: window * f };
                }
            }
        }
        (p, l)
    }
}

/// The first-order motion of the designed root with one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LawSensitivity {
    /// The parameter.
    pub parameter: LawParameter,
    /// Its nominal value.
    pub value: f64,
    /// `ds/dp` at the root, `[re, im]`.
    pub derivative: [f64; 2],
    /// The root's real part per 1 % of the parameter, 1/s: `0.01 p Re(ds/dp)`.
    pub growth_per_percent: f64,
    /// Its imaginary part per 1 %, rad/s.
    pub frequency_per_percent: f64,
}

/// `q(s) = m s^2 + c s + k - g K(s) e^{-s tau}` and its derivatives in `s` and in each
/// parameter, at `s`.
fn partials(plant: &Plant, law: &Law, s: Complex64) -> (Complex64, Vec<(LawParameter, Complex64)>) {
    let e = (-s * law.tau).exp();
    let kernel = law.spec.kernel(s);
    let (dkernel, dkernel_dwindow) = match law.spec {
        LawSpec::Acceleration => (2.0 * s, Complex64::new(0.0, 0.0)),
        LawSpec::Distributed { window } => {
            // K = s (1 - e^{-sT}) / T
            let et = (-s * window).exp();
            let dk_ds = (1.0 - et) / window + s * et;
            let dk_dt = s * (s * et * window - (1.0 - et)) / (window * window);
            (dk_ds, dk_dt)
        }
    };
    let dq_ds = 2.0 * plant.m * s + plant.c - law.g * e * (dkernel - law.tau * kernel);
    let params = LawParameter::of(law)
        .into_iter()
        .map(|p| {
            let d = match p {
                LawParameter::M => s * s,
                LawParameter::C => s,
                LawParameter::K => Complex64::new(1.0, 0.0),
                LawParameter::G => -kernel * e,
                LawParameter::Tau => law.g * s * kernel * e,
                LawParameter::Window => -law.g * e * dkernel_dwindow,
            };
            (p, d)
        })
        .collect();
    (dq_ds, params)
}

/// The first-order sensitivities of the root `s0` (the designed `i wd`, or any simple root) to
/// each parameter: `ds/dp = -(dq/dp) / (dq/ds)`.
pub fn law_sensitivities(
    plant: &Plant,
    law: &Law,
    s0: Complex64,
) -> Result<Vec<LawSensitivity>, LawError> {
    plant.validate()?;
    law.validate()?;
    let (dq_ds, params) = partials(plant, law, s0);
    Ok(params
        .into_iter()
        .map(|(parameter, dq_dp)| {
            let ds = -dq_dp / dq_ds;
            let value = parameter.value(plant, law);
            LawSensitivity {
                parameter,
                value,
                derivative: [ds.re, ds.im],
                growth_per_percent: 0.01 * value * ds.re,
                frequency_per_percent: 0.01 * value * ds.im,
            }
        })
        .collect())
}

/// The certified root of `law` on `plant` nearest `i wd`, from the rectangle `[-1, 1] x [0.5 wd,
/// 1.5 wd]` (`None` when that count is not verified or holds no root).
pub fn root_near_pair(
    plant: &Plant,
    law: &Law,
    wd: f64,
    settings: &RootSettings,
) -> Result<Option<crate::roots::Root>, LawError> {
    let q = law.characteristic(plant)?;
    let region = Region::new(-1.0, 1.0, 0.5 * wd, 1.5 * wd)?;
    let r = find_roots(&q, &region, settings)?;
    if r.status != Status::Verified {
        return Ok(None);
    }
    let target = Complex64::new(0.0, wd);
    Ok(r.roots
        .into_iter()
        .min_by(|a, b| (a.s() - target).norm().total_cmp(&(b.s() - target).norm())))
}

/// A Monte Carlo study of a law design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawMonteCarloSettings {
    /// Samples (1 to 1e6).
    pub samples: usize,
    /// Every parameter drawn uniformly in `[-percent, percent]` % of its value (0 to 1e3).
    pub percent: f64,
    /// Seed: sample `i` uses the ChaCha8 stream `i` of it, so any thread count gives the same
    /// study.
    pub seed: u64,
    /// The root computations.
    pub roots: RootSettings,
}

impl LawMonteCarloSettings {
    /// Checks the sizes and the percentage.
    pub fn validate(&self) -> Result<(), LawError> {
        positive("samples", self.samples as f64)?;
        at_most(
            "samples",
            self.samples,
            crate::sensitivity::MAX_SAMPLES,
            "split a larger study over seeds",
        )?;
        within("percent", self.percent, Range { lo: 0.0, hi: 1e3 })?;
        self.roots.validate()?;
        Ok(())
    }
}

/// What the Monte Carlo study found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawMonteCarlo {
    /// Samples drawn.
    pub samples: usize,
    /// Samples whose root near `i wd` could not be certified (excluded below).
    pub failed: usize,
    /// Samples of the acceleration law with `|g| >= m` (not strongly stable: counted as
    /// failing the design, excluded from the quantiles).
    pub not_strongly_stable: usize,
    /// The pair's real part over the certified samples, 1/s.
    pub growth_rate: Option<Quantiles>,
    /// Its imaginary part, rad/s.
    pub frequency: Option<Quantiles>,
    /// The fraction of certified samples whose pair grows (`Re s > 0`).
    pub probability_of_growth: f64,
}

/// Monte Carlo over every parameter of the law and the plant at once (uniform errors), each
/// sample's root near `i wd` certified by [`root_near_pair`].
pub fn law_monte_carlo(
    plant: &Plant,
    law: &Law,
    wd: f64,
    settings: &LawMonteCarloSettings,
) -> Result<LawMonteCarlo, LawError> {
    use rand::{Rng, SeedableRng};
    use rayon::prelude::*;
    settings.validate()?;
    plant.validate()?;
    law.validate()?;
    let params = LawParameter::of(law);
    let roots = RootSettings {
        parallel: false,
        ..settings.roots.clone()
    };
    enum Outcome {
        Root(Complex64),
        Weak,
        Failed,
    }
    let outcomes: Vec<Outcome> = (0..settings.samples)
        .into_par_iter()
        .map(|index| {
            if crate::interrupt::requested() {
                return Err(LawError::Roots(crate::roots::RootError::Interrupted));
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(settings.seed);
            rng.set_stream(index as u64);
            let (mut p, mut l) = (*plant, *law);
            for &param in &params {
                let e = settings.percent / 100.0 * (2.0 * rng.random::<f64>() - 1.0);
                (p, l) = param.scaled(&p, &l, e);
            }
            if p.validate().is_err() || l.validate().is_err() {
                return Ok(Outcome::Failed);
            }
            if !l.strongly_stable(&p) {
                return Ok(Outcome::Weak);
            }
            Ok(match root_near_pair(&p, &l, wd, &roots) {
                Ok(Some(r)) => Outcome::Root(r.s()),
                Err(LawError::Roots(crate::roots::RootError::Interrupted)) => {
                    return Err(LawError::Roots(crate::roots::RootError::Interrupted));
                }
                _ => Outcome::Failed,
            })
        })
        .collect::<Result<_, _>>()?;
    let found: Vec<Complex64> = outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Root(s) => Some(*s),
            _ => None,
        })
        .collect();
    let failed = outcomes
        .iter()
        .filter(|o| matches!(o, Outcome::Failed))
        .count();
    let weak = outcomes
        .iter()
        .filter(|o| matches!(o, Outcome::Weak))
        .count();
    let growing = found.iter().filter(|s| s.re > 0.0).count();
    Ok(LawMonteCarlo {
        samples: settings.samples,
        failed,
        not_strongly_stable: weak,
        growth_rate: Quantiles::of(found.iter().map(|s| s.re).collect()),
        frequency: Quantiles::of(found.iter().map(|s| s.im).collect()),
        probability_of_growth: if found.is_empty() {
            0.0
        } else {
            growing as f64 / found.len() as f64
        },
    })
}
