//! Every delay branch of a tuned law certified by its roots, and the choice of the smallest
//! stable delay (`docs/theory.md` section 14.3).

use super::{Law, LawError, LawSpec, acceleration_min_frequency, tune};
use crate::Complex64;
use crate::plant::Plant;
use crate::record::Verdict;
use crate::roots::{ON_AXIS, Root, RootSettings, Status, roots_above};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// What the roots say about one branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BranchVerdict {
    /// Certified: `+-i wd` is a simple root and every other root has `Re s < 0` (below
    /// `-ON_AXIS max(1, |s|)`), the loop strongly stable: a delayed resonator.
    Resonator,
    /// Certified: some other root is on or right of the axis.
    Unstable,
    /// The acceleration law with `|g| >= m`: its neutral chain is on or right of the axis.
    NotStronglyStable,
    /// The roots above the floor could not be certified (their status says why).
    NotCertified,
}

impl BranchVerdict {
    /// The name written in the output.
    pub fn name(self) -> &'static str {
        self.verdict().name()
    }

    /// The record's verdict.
    pub fn verdict(self) -> Verdict {
        match self {
            Self::Resonator => Verdict::Resonator,
            Self::Unstable => Verdict::Unstable,
            Self::NotStronglyStable => Verdict::NotStronglyStable,
            Self::NotCertified => Verdict::NotCertified,
        }
    }
}

/// One delay branch `tau_l = tau_0 + 2 pi l / wd` and its certified roots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawBranch {
    /// The branch number `l`.
    pub l: usize,
    /// The tuned law (the same `g` on every branch).
    pub law: Law,
    /// The root found at `i wd`: its real part shows how exactly the pair sits on the axis,
    /// its radius encloses the exact root.
    pub pair: Option<Root>,
    /// The largest real part of the other roots with `Re s >= sigma` (`None`: none there, so
    /// every other root has `Re s < sigma`).
    pub spectral_abscissa: Option<f64>,
    /// `-spectral_abscissa`, 1/s: how fast everything but the designed oscillation decays
    /// (`None`: faster than `-sigma`).
    pub decay_margin: Option<f64>,
    /// Every root with `Re s >= sigma` was found when `status` is verified.
    pub sigma: f64,
    /// The other roots with `Re s >= sigma`, upper half-plane, rightmost first.
    pub others: Vec<Root>,
    /// The root finder's status (`None`: not computed, the law not strongly stable).
    pub status: Option<Status>,
    /// What the branch is.
    pub verdict: BranchVerdict,
    /// Why the roots were not computed, when a derived region could not be mapped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// The outcome of a law design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawDesignStatus {
    /// A branch is a certified resonator; the smallest such delay is the design.
    Verified,
    /// The acceleration law is not strongly stable at this frequency (`|g| >= m`: below the
    /// minimum frequency): no branch is a resonator.
    NotStronglyStable,
    /// Every branch was certified and none is a resonator.
    NoStableBranch,
    /// No branch is a certified resonator and some root computation was not verified.
    NotCertified,
}

impl LawDesignStatus {
    /// The name written in the output.
    pub fn name(self) -> &'static str {
        self.verdict().name()
    }

    /// The record's verdict.
    pub fn verdict(self) -> Verdict {
        match self {
            Self::Verified => Verdict::Verified,
            Self::NotStronglyStable => Verdict::NotStronglyStable,
            Self::NoStableBranch => Verdict::NoStableBranch,
            Self::NotCertified => Verdict::NotCertified,
        }
    }
}

/// A delayed resonator with the acceleration or distributed law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawDesign {
    /// The plant.
    pub plant: Plant,
    /// The designed frequency, rad/s.
    pub wd: f64,
    /// The chosen branch's law (`g`, `tau`, the window).
    pub law: Law,
    /// Index of the chosen branch in `branches`: the smallest delay that is a resonator
    /// (without one, branch 0, reported with the status).
    pub chosen: usize,
    /// The chosen branch's decay margin, 1/s.
    pub decay_margin: Option<f64>,
    /// `|g| < m` for the acceleration law (always for the distributed law).
    pub strongly_stable: bool,
    /// The acceleration law's neutral chain, `ln(|g| / m) / tau` of the chosen branch, 1/s.
    pub chain_abscissa: Option<f64>,
    /// The acceleration law's minimum frequency `k / sqrt(2 m k - c^2)`, rad/s: strongly
    /// stable exactly above it.
    pub min_frequency: Option<f64>,
    /// Every branch, by increasing delay.
    pub branches: Vec<LawBranch>,
    /// The outcome.
    pub status: LawDesignStatus,
}

impl LawDesign {
    /// The chosen branch.
    pub fn design(&self) -> &LawBranch {
        &self.branches[self.chosen]
    }
}

/// The floor of the certified spectrum: the plant's own roots lie right of
/// `-(2 sqrt(k/m) + c/m) - 1`, and the search stops at 1000 / (longest delay) left of the axis;
/// for a neutral loop it stays half-way between its chain and the axis (a region must lie
/// right of the chain).
fn floor(plant: &Plant, law: &Law) -> f64 {
    let own = -(2.0 * (plant.k / plant.m).sqrt() + plant.c / plant.m) - 1.0;
    let longest = law.tau
        + match law.spec {
            LawSpec::Distributed { window } => window,
            LawSpec::Acceleration => 0.0,
        };
    let floor = own.max(-1000.0 / longest.max(1e-3));
    match law.chain_abscissa(plant) {
        Some(chain) => floor.max(0.5 * chain),
        None => floor,
    }
}

fn certify(
    plant: &Plant,
    wd: f64,
    l: usize,
    law: Law,
    settings: &RootSettings,
) -> Result<LawBranch, LawError> {
    let mut b = LawBranch {
        l,
        law,
        pair: None,
        spectral_abscissa: None,
        decay_margin: None,
        sigma: 0.0,
        others: Vec::new(),
        status: None,
        verdict: BranchVerdict::NotStronglyStable,
        reason: None,
    };
    if !law.strongly_stable(plant) {
        return Ok(b);
    }
    let q = law.characteristic(plant)?;
    let sigma_min = floor(plant, &law);
    // the pair, and the roots other than it, as decay_margin tells them apart; the search
    // starts at -1, or at the floor where a neutral chain lies right of -1
    let target = Complex64::new(0.0, wd);
    let near = move |r: &Root| (r.s() - target).norm() <= 1e-6 * wd.max(1.0);
    let r = match roots_above(&q, sigma_min.max(-1.0), sigma_min, settings, |roots| {
        roots.iter().any(|r| !near(r))
    }) {
        Ok(r) => r,
        // a huge gain or a long delay can ask for a region beyond the grid or the floating-point
        // range: that branch is not certified, the others still are (the settings were checked
        // before; these regions are derived, not given)
        Err(e) if e.is_unmappable_region() => {
            b.verdict = BranchVerdict::NotCertified;
            b.reason = Some(e.to_string());
            return Ok(b);
        }
        Err(e) => return Err(e.into()),
    };
    let verified = r.report.status == Status::Verified;
    let off_axis = |r: &Root| r.re < -ON_AXIS * r.s().norm().max(1.0);
    let (pairs, others): (Vec<Root>, Vec<Root>) = r.roots.iter().partition(|r| near(r));
    b.pair = pairs.first().copied();
    b.spectral_abscissa = others.first().map(|r| r.re);
    b.decay_margin = b.spectral_abscissa.map(|a| -a);
    b.sigma = r.sigma;
    b.verdict = if !verified {
        BranchVerdict::NotCertified
    } else if pairs.len() == 1 && pairs[0].multiplicity == 1 && others.iter().all(off_axis) {
        BranchVerdict::Resonator
    } else {
        BranchVerdict::Unstable
    };
    b.others = others;
    b.status = Some(r.report.status);
    Ok(b)
}

/// Designs a delayed resonator with the law `spec` at `wd` on `plant`: the first `branches`
/// delay branches ([`tune`]), each certified by its roots above a floor (the argument-principle
/// root finder with `settings`), and the smallest delay `tau > 0` whose loop is a resonator.
/// The acceleration law is first checked for strong stability (`|g| < m`); below its minimum
/// frequency no branch is certified and the status is `not_strongly_stable`.
///
/// ```
/// use analysis::laws::{LawDesignStatus, LawSpec, design_law};
/// use analysis::plant::Plant;
/// use analysis::roots::RootSettings;
/// let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
/// let d = design_law(&plant, LawSpec::Acceleration, 5.0, 3, &RootSettings::default()).unwrap();
/// assert_eq!(d.status, LawDesignStatus::NotStronglyStable);
/// assert!((d.min_frequency.unwrap() - 9.7976).abs() < 1e-3);
/// ```
pub fn design_law(
    plant: &Plant,
    spec: LawSpec,
    wd: f64,
    branches: usize,
    settings: &RootSettings,
) -> Result<LawDesign, LawError> {
    settings.validate()?;
    let laws = tune(plant, spec, wd, branches)?;
    let branches = laws
        .into_par_iter()
        .enumerate()
        .map(|(l, law)| certify(plant, wd, l, law, settings))
        .collect::<Result<Vec<_>, _>>()?;
    // a tau = 0 branch is undelayed feedback, not a resonator
    let resonator = branches
        .iter()
        .position(|b| b.verdict == BranchVerdict::Resonator && b.law.tau > 0.0);
    let strongly_stable = branches[0].law.strongly_stable(plant);
    let status = match resonator {
        Some(_) => LawDesignStatus::Verified,
        None if !strongly_stable => LawDesignStatus::NotStronglyStable,
        None if branches
            .iter()
            .all(|b| b.verdict != BranchVerdict::NotCertified) =>
        {
            LawDesignStatus::NoStableBranch
        }
        None => LawDesignStatus::NotCertified,
    };
    let chosen = resonator.unwrap_or(0);
    let b = &branches[chosen];
    Ok(LawDesign {
        plant: *plant,
        wd,
        law: b.law,
        chosen,
        decay_margin: b.decay_margin,
        strongly_stable,
        chain_abscissa: b.law.chain_abscissa(plant),
        min_frequency: match spec {
            LawSpec::Acceleration => acceleration_min_frequency(plant),
            LawSpec::Distributed { .. } => None,
        },
        status,
        branches,
    })
}
