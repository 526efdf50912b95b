//! Gains compensated for the implementation: Newton's method on `(g1, g2)` so that the sampled
//! loop's designed root is exactly `e^{i wd T}` (`docs/theory.md` 9.4).

use super::controller::SampledLoop;
use super::polynomial::compensate_z;
use super::transition::{SampledPair, sampled_pair};
use crate::design::Design;
use crate::simulate::SimulateError;
use serde::{Deserialize, Serialize};

/// How a compensation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CompensationStatus {
    /// Growth rate within 1e-10 per s of 0 and frequency within 1e-8 rad/s of `wd`.
    Converged,
    /// Newton's method stopped short of that tolerance.
    NotConverged,
}

impl std::fmt::Display for CompensationStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CompensationStatus::Converged => "converged",
            CompensationStatus::NotConverged => "not_converged",
        })
    }
}

/// Gains chosen for the sampled loop itself, so that the implemented oscillation is exactly
/// sustained at `wd`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Compensated {
    /// Compensated `g1`, N/m.
    pub g1: f64,
    /// Compensated `g2`, N s/m.
    pub g2: f64,
    /// The sampled pair with the design's gains.
    pub before: SampledPair,
    /// The sampled pair with the compensated gains.
    pub after: SampledPair,
    /// Newton iterations on the gains (0 when Newton on the polynomial failed: the design's
    /// gains are then reported, not converged).
    pub iterations: usize,
    /// Whether the growth rate is within 1e-10 per s of 0 and the frequency within 1e-8 rad/s
    /// of `wd`.
    pub converged: bool,
    /// The same as a status.
    pub status: CompensationStatus,
}

/// Compensates `design` for its implementation `lp`: Newton's method on `(g1, g2)` on the
/// loop's characteristic polynomial in factored form
/// ([`compensate_z`], `docs/theory.md` 9.4), for the root near
/// `e^{i wd T}` to be exactly `e^{i wd T}` (growth rate 0, frequency `wd`). The polynomial keeps
/// its accuracy at any rate where the loop matrix's eigenvalues lose it with `N = h / T`: the
/// compensated pair's growth rate is below 1e-10 per s from 500 Hz to 20 kHz (tested). `after`
/// reports that root (`max_growth_rate` over the loop matrix's eigenvalues). Converged means a
/// growth rate below 1e-10 per s and a frequency error below 1e-8 rad/s in magnitude.
pub fn compensate(design: &Design, lp: &SampledLoop) -> Result<Compensated, SimulateError> {
    lp.validate()?;
    let t = lp.period;
    let before = sampled_pair(design, lp)?;
    let (g1, g2, z, iterations) =
        compensate_z(design, lp).unwrap_or((design.g1, design.g2, before.z, 0));
    let compensated = Design {
        g1,
        g2,
        ..design.clone()
    };
    let eigen = sampled_pair(&compensated, lp)?;
    let after = SampledPair {
        z,
        growth_rate: z.norm().ln() / t,
        omega: z.arg().abs() / t,
        max_growth_rate: eigen.max_growth_rate.max(z.norm().ln() / t),
    };
    let converged = after.growth_rate.abs() <= 1e-10 && (after.omega - design.wd).abs() <= 1e-8;
    Ok(Compensated {
        g1,
        g2,
        before,
        after,
        iterations,
        converged,
        status: if converged {
            CompensationStatus::Converged
        } else {
            CompensationStatus::NotConverged
        },
    })
}
