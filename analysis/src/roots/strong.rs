//! Strong stability (`docs/theory.md` 17.7): whether a system is stable, and for a neutral
//! one whether it stays stable under small changes of its delays.
//!
//! A neutral system is strongly stable (stable for every small change of the delays) when its
//! roots lie in the open left half-plane and the strong abscissa `C_D` of its difference
//! operator is negative (Hale and Verduyn Lunel). With `C_D >= 0` it can be stable only for
//! the exact delays: when its rightmost roots and the exact delays' chains (commensurate
//! delays, 16.8) all lie in the open left half-plane.

use super::function::Characteristic;
use super::{RootError, RootSettings, Status, rightmost};
use crate::quasipoly::Kind;
use crate::record::RecordStatus;
use serde::{Deserialize, Serialize};

/// The verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// A retarded system with every root in the open left half-plane.
    Stable,
    /// A neutral system with every root in the open left half-plane and `C_D < 0`.
    StronglyStable,
    /// Neutral, `C_D >= 0`, but the roots right of the chains and the exact delays' chains
    /// lie in the open left half-plane: arbitrarily small changes of the delays destabilise
    /// it.
    StableOnlyForExactDelays,
    /// A root in the closed right half-plane (certified).
    Unstable,
    /// Not decided: the roots were not verified, or the chains of the exact delays are not
    /// located (`C_D >= 0` or only bounded, delays without a common base).
    Undetermined,
}

impl Verdict {
    /// The words of the report.
    pub fn words(self) -> &'static str {
        match self {
            Self::Stable => "stable",
            Self::StronglyStable => "strongly stable",
            Self::StableOnlyForExactDelays => "stable only for exact delays",
            Self::Unstable => "unstable",
            Self::Undetermined => "undetermined",
        }
    }
}

/// A stability summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrongStability {
    /// Retarded or neutral.
    pub kind: Kind,
    /// The spectral abscissa (`None`: no root right of `floor`).
    pub spectral_abscissa: Option<f64>,
    /// Every root with `Re s >= floor` was found.
    pub floor: f64,
    /// The root finder's status.
    pub status: RecordStatus,
    /// The strong abscissa `C_D` of the difference operator (neutral), or its upper bound.
    pub strong_abscissa: Option<f64>,
    /// Whether `strong_abscissa` is `C_D` itself (a scalar operator or one neutral delay)
    /// rather than a bound.
    pub strong_exact: bool,
    /// The lines the exact delays' chains approach (commensurate neutral delays).
    pub exact_chains: Option<Vec<f64>>,
    /// The verdict.
    pub verdict: Verdict,
}

/// The stability of `q` (`docs/theory.md` 17.7): its rightmost roots down to `sigma_min`
/// (certified), the strong abscissa, the exact chains, and the verdict.
pub fn strong_stability<F: Characteristic + ?Sized>(
    q: &F,
    sigma_min: f64,
    settings: &RootSettings,
) -> Result<StrongStability, RootError> {
    let r = rightmost(q, sigma_min, settings)?;
    let kind = q.kind();
    let (strong_abscissa, strong_exact) = match (q.neutral_strip(), q.strong_abscissa_bound()) {
        (Some(strip), _) => (Some(strip[1]), true),
        (None, Some(bound)) => (Some(bound), false),
        (None, None) => (None, false),
    };
    let exact_chains = q.exact_chains();
    // where the exact delays' chains lie: the commensurate lines, or for one neutral delay
    // the exact strip's lines (its right end the rightmost)
    let rightmost_chain = match (&exact_chains, q.neutral_strip()) {
        (Some(c), _) => c.iter().copied().reduce(f64::max),
        (None, Some(strip)) if strong_exact => Some(strip[1]),
        _ => None,
    };
    let verified = r.report.status == Status::Verified;
    let right = r.abscissa.is_some_and(|a| a >= 0.0);
    let verdict = if !verified {
        Verdict::Undetermined
    } else if right {
        Verdict::Unstable
    } else if kind == Kind::Retarded {
        Verdict::Stable
    } else if strong_abscissa.is_some_and(|c| c < 0.0) {
        Verdict::StronglyStable
    } else if rightmost_chain.is_some_and(|c| c >= 0.0) {
        // infinitely many roots approach a line in the closed right half-plane
        Verdict::Unstable
    } else if strong_exact && r.sigma < 0.0 && rightmost_chain.is_some() {
        Verdict::StableOnlyForExactDelays
    } else {
        Verdict::Undetermined
    };
    Ok(StrongStability {
        kind,
        spectral_abscissa: r.abscissa,
        floor: r.sigma,
        status: RecordStatus::from(&r.report.status),
        strong_abscissa,
        strong_exact,
        exact_chains,
        verdict,
    })
}
