//! Sensitivity of a DR design to parameter errors: how the designed root `s* = i wd` moves.
//!
//! The design fixes the gains; the true loop's characteristic function
//! `Q(s) = m s^2 + (c + kd) s + k + (g1 + g2 s) e^{-h s}` (4) has its root `s*` move, to first
//! order, by `ds*/dp = -(dQ/dp) / (dQ/ds)` at `s*`, for each parameter `p` in
//! `{m, c, k, h, g1, g2, kd}`. `d(Re s*)/dp` is the growth rate per unit error,
//! `d(Im s*)/dp` the frequency shift.
//!
//! Beyond first order: [`response`] re-solves the true loop (certified roots), [`monte_carlo`]
//! draws random errors, [`worst_case`] searches a box of errors, and [`implementation`] treats
//! the sampled-data implementation as an error of its own.

mod monte_carlo;
mod worst_case;

pub mod implementation;

pub use monte_carlo::{
    AbsorberForcing, ErrorDistribution, MAX_SAMPLES, MonteCarlo, MonteCarloSettings, Quantiles,
    Sample, SampleStatus, monte_carlo,
};
pub use worst_case::{Extreme, WorstCase, WorstCaseSettings, worst_case};

use crate::design::Design;
use crate::model::{ClosedLoop, ModelError};
use crate::parameter::Parameter;
use crate::plant::{DrLaw, Plant};
use crate::record::RecordStatus;
use crate::roots::{Region, RootSettings, Status, decay_margin, find_roots_near, spectrum_above};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Why a sensitivity study cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// A value or setting broke its bound.
    #[error(transparent)]
    Parameter(#[from] crate::check::ParameterError),
    /// A perturbed loop has a coefficient that is not finite.
    #[error(transparent)]
    Quasipoly(#[from] crate::quasipoly::QuasipolyError),
    /// A perturbed loop cannot be built.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A root computation could not start.
    #[error(transparent)]
    Roots(#[from] crate::roots::RootError),
    /// A parameter that is not one of the closed loop's ([`Parameter::LOOP`]).
    #[error("parameter '{parameter}' is not one of the closed loop's: m, c, k, h, g1, g2, kd")]
    NotALoopParameter {
        /// The parameter given.
        parameter: Parameter,
    },
    /// The same parameter listed twice.
    #[error("parameter '{name}' is listed twice")]
    DuplicateParameter {
        /// The parameter given twice.
        name: Parameter,
    },
    /// A study that needs at least one parameter in error got none.
    #[error("no parameter errors given: name at least one of m, c, k, h, g1, g2, kd")]
    NoParameters,
    /// The nominal design's own spectrum could not be certified, so perturbed spectra have no
    /// reference.
    #[error(
        "the nominal design's roots could not be verified ({status}): no reference for perturbed designs"
    )]
    NominalUnverified {
        /// The root finder's status.
        status: String,
    },
}

/// Checks that `p` is one of the closed loop's parameters ([`Parameter::LOOP`]).
pub fn check_parameter(p: Parameter) -> Result<(), SensitivityError> {
    match p.loop_index() {
        Some(_) => Ok(()),
        None => Err(SensitivityError::NotALoopParameter { parameter: p }),
    }
}

/// Checks a list of parameters: the loop's own, none twice, at least one.
fn check_parameters(names: impl IntoIterator<Item = Parameter>) -> Result<(), SensitivityError> {
    let mut seen: Vec<Parameter> = Vec::new();
    for name in names {
        check_parameter(name)?;
        if seen.contains(&name) {
            return Err(SensitivityError::DuplicateParameter { name });
        }
        seen.push(name);
    }
    if seen.is_empty() {
        return Err(SensitivityError::NoParameters);
    }
    Ok(())
}

/// First-order motion of the designed root for one parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RootSensitivity {
    /// One of [`Parameter::LOOP`].
    pub parameter: Parameter,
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

/// The field of `plant` or `law` that a loop parameter denotes (`None` for the design inputs
/// `wd` and `zeta_bar`, which are not fields of the loop).
fn field<'a>(plant: &'a mut Plant, law: &'a mut DrLaw, p: Parameter) -> Option<&'a mut f64> {
    Some(match p {
        Parameter::M => &mut plant.m,
        Parameter::C => &mut plant.c,
        Parameter::K => &mut plant.k,
        Parameter::H => &mut law.h,
        Parameter::G1 => &mut law.g1,
        Parameter::G2 => &mut law.g2,
        Parameter::Kd => &mut law.kd,
        Parameter::Wd | Parameter::ZetaBar => return None,
    })
}

/// The plant and law of a design with one parameter replaced.
fn with_parameter(design: &Design, name: Parameter, value: f64) -> (Plant, DrLaw) {
    let (mut plant, mut law) = (design.plant, design.law());
    if let Some(f) = field(&mut plant, &mut law, name) {
        *f = value;
    }
    (plant, law)
}

/// The plant and law of a design with relative errors (in %) on the named parameters.
pub fn with_errors(
    design: &Design,
    errors: impl IntoIterator<Item = (Parameter, f64)>,
) -> (Plant, DrLaw) {
    let (mut plant, mut law) = (design.plant, design.law());
    for (name, percent) in errors {
        if let Some(f) = field(&mut plant, &mut law, name) {
            *f *= 1.0 + percent / 100.0;
        }
    }
    (plant, law)
}

/// The nominal value of a parameter of `design`.
pub fn nominal(design: &Design, name: Parameter) -> f64 {
    let (mut plant, mut law) = (design.plant, design.law());
    match name {
        Parameter::Wd => design.wd,
        Parameter::ZetaBar => design.zeta_bar,
        _ => field(&mut plant, &mut law, name).map_or(f64::NAN, |f| *f),
    }
}

/// `ds/dp` at a simple root `s` of the loop `(plant, law)`, for each of [`Parameter::LOOP`] in
/// order: `-(dQ/dp) / (dQ/ds)` with `Q` of (4).
pub fn root_gradient(plant: &Plant, law: &DrLaw, s: Complex64) -> [Complex64; 7] {
    let Plant { m, c, k: _ } = *plant;
    let DrLaw { g1, g2, kd, h } = *law;
    let e = (-h * s).exp();
    let dq_ds = 2.0 * m * s + c + kd + (g2 - h * (g1 + g2 * s)) * e;
    Parameter::LOOP.map(|name| {
        let dq_dp = match name {
            Parameter::M => s * s,
            Parameter::C | Parameter::Kd => s,
            Parameter::K => Complex64::new(1.0, 0.0),
            Parameter::H => -s * (g1 + g2 * s) * e,
            Parameter::G1 => e,
            Parameter::G2 => s * e,
            // not parameters of the loop: the loop does not depend on them
            Parameter::Wd | Parameter::ZetaBar => Complex64::new(0.0, 0.0),
        };
        -dq_dp / dq_ds
    })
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
    let grad = root_gradient(&design.plant, &design.law(), s);
    Parameter::LOOP
        .iter()
        .zip(grad)
        .map(|(&name, ds)| {
            let value = nominal(design, name);
            RootSensitivity {
                parameter: name,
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
    parameter: Parameter,
    value: f64,
    settings: &RootSettings,
) -> Result<Option<Complex64>, SensitivityError> {
    check_parameter(parameter)?;
    let (plant, law) = with_parameter(design, parameter, value);
    root_near(&plant, &law, design.wd, settings)
}

/// The certified root of the loop `(plant, law)` in the box `|Re s| <= 0.05 wd`,
/// `|Im s - wd| <= 0.1 wd` around `i wd`; `None` unless exactly one simple root is verified
/// there.
pub fn root_near(
    plant: &Plant,
    law: &DrLaw,
    wd: f64,
    settings: &RootSettings,
) -> Result<Option<Complex64>, SensitivityError> {
    let q = ClosedLoop::sdof(*plant, *law)?.characteristic()?;
    let region = Region::new(-0.05 * wd, 0.05 * wd, 0.9 * wd, 1.1 * wd)?;
    let settings = RootSettings {
        conjugates: false,
        parallel: false,
        ..settings.clone()
    };
    let report = find_roots_near(&q, &region, &settings, &[Complex64::new(0.0, wd)])?;
    Ok(match (&report.status, report.roots.as_slice()) {
        (Status::Verified, [r]) if r.multiplicity == 1 => Some(r.s()),
        _ => None,
    })
}

/// What the nominal design's spectrum tells the perturbed ones: where to look and where to
/// start Newton's method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// The designed frequency, rad/s.
    pub wd: f64,
    /// The floor of the perturbed spectra: half of `1/h` below the nominal decay margin
    /// (`-5/h` when no other root lies above it), 1/s.
    pub floor: f64,
    /// The nominal roots with `Re s >= floor` (upper half-plane).
    pub roots: Vec<Complex64>,
    /// The nominal decay margin (largest real part of the other roots), 1/s.
    pub decay_margin: Option<f64>,
    /// The nominal parameters, in [`Parameter::LOOP`] order.
    pub nominal: [f64; 7],
    /// `ds*/dp` at the nominal design, in [`Parameter::LOOP`] order.
    pub gradient: [Complex64; 7],
}

impl Reference {
    /// The first-order position of the designed root for the loop `(plant, law)`:
    /// `i wd + sum_p ds*/dp (p - p_nominal)`.
    pub fn predicted(&self, plant: &Plant, law: &DrLaw) -> Complex64 {
        let (mut plant, mut law) = (*plant, *law);
        let mut s = Complex64::new(0.0, self.wd);
        for (i, &name) in Parameter::LOOP.iter().enumerate() {
            if let Some(f) = field(&mut plant, &mut law, name) {
                s += self.gradient[i] * (*f - self.nominal[i]);
            }
        }
        s
    }
}

impl Reference {
    /// The nominal spectrum of `design` down to `-5/h` (certified).
    pub fn of(design: &Design, settings: &RootSettings) -> Result<Self, SensitivityError> {
        let q = design.closed_loop().characteristic()?;
        let lowest = -5.0 / design.h;
        let dm = decay_margin(&q, design.wd, lowest, settings)?;
        if dm.rightmost.report.status != Status::Verified {
            return Err(SensitivityError::NominalUnverified {
                status: dm.rightmost.report.status.name().into(),
            });
        }
        let floor = dm
            .margin
            .map_or(lowest, |m| (m - 0.5 / design.h).max(lowest));
        Ok(Self {
            wd: design.wd,
            floor,
            roots: dm.rightmost.roots.iter().map(|r| r.s()).collect(),
            decay_margin: dm.margin,
            nominal: Parameter::LOOP.map(|p| nominal(design, p)),
            gradient: root_gradient(&design.plant, &design.law(), Complex64::new(0.0, design.wd)),
        })
    }
}

/// The true loop's behaviour: the design's gains on a plant and law with errors, re-solved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Response {
    /// `Re` of the root that continues the designed pair: the oscillation's growth rate, 1/s.
    pub growth_rate: f64,
    /// `Im` of that root: the oscillation's frequency, rad/s.
    pub frequency: f64,
    /// The largest real part of the other roots above the floor (`None`: none above it), 1/s.
    pub decay_margin: Option<f64>,
    /// The floor down to which the spectrum is complete (when `status` is verified), 1/s.
    pub floor: f64,
    /// Roots in the open right half-plane, conjugates counted (see
    /// [`crate::admissible::ON_AXIS`]).
    pub rhp_count: usize,
    /// Verified, no root in the closed right half-plane: every free motion decays.
    pub stable: bool,
    /// The root finder's status (`verified`, `count_mismatch`, `not_converged`).
    pub status: RecordStatus,
}

/// The spectrum of the loop `(plant, law)` above the reference's floor, from the nominal roots
/// and the first-order prediction of the designed root ([`Reference::predicted`]): the root
/// nearest the prediction continues the designed pair when it lies within `0.1 wd` of it.
/// `Ok(None)` when no root lies that near.
pub fn response(
    plant: &Plant,
    law: &DrLaw,
    reference: &Reference,
    settings: &RootSettings,
) -> Result<Option<Response>, SensitivityError> {
    let q = ClosedLoop::sdof(*plant, *law)?.characteristic()?;
    let target = reference.predicted(plant, law);
    let mut guesses = reference.roots.clone();
    guesses.push(target);
    let sp = spectrum_above(&q, reference.floor, settings, &guesses)?;
    let Some((ip, pair)) = sp
        .roots
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1.s() - target)
                .norm()
                .total_cmp(&(b.1.s() - target).norm())
        })
        .filter(|(_, r)| (r.s() - target).norm() <= 0.1 * reference.wd)
    else {
        return Ok(None);
    };
    let decay_margin = sp
        .roots
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != ip)
        .map(|(_, r)| r.re)
        .reduce(f64::max);
    let verified = sp.status == Status::Verified;
    Ok(Some(Response {
        growth_rate: pair.re,
        frequency: pair.im,
        decay_margin,
        floor: reference.floor,
        rhp_count: sp.rhp_count,
        stable: verified && pair.re < 0.0 && decay_margin.is_none_or(|m| m < 0.0),
        status: RecordStatus::from(&sp.status),
    }))
}
