//! Static stiffness from step tests.

use super::{IdentifyError, Record};
use crate::check::positive;
use serde::{Deserialize, Serialize};

/// One step test's steady state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepLevel {
    /// Mean force over the settled window, N.
    pub force: f64,
    /// Mean displacement over the settled window, m.
    pub displacement: f64,
    /// Standard deviation of the displacement over the window, m.
    pub spread: f64,
}

/// Static stiffness from step tests.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stiffness {
    /// `k` minimising `sum (F_i - k x_i)^2` over the steady states (a line through the origin:
    /// records start at rest at `x = 0`), N/m.
    pub k: f64,
    /// Its standard error, N/m (`None` with a single step).
    pub std_error: Option<f64>,
    /// The steady states used.
    pub levels: Vec<StepLevel>,
}

/// `k` by least squares over the steady states of step tests: the means of `u` and `x` over the
/// last `settle_fraction` of each record's duration.
pub fn static_stiffness(
    records: &[Record],
    settle_fraction: f64,
) -> Result<Stiffness, IdentifyError> {
    positive("settle_fraction", settle_fraction)?;
    if records.is_empty() {
        return Err(IdentifyError::TooFew {
            what: "step records",
            need: 1,
            got: 0,
        });
    }
    let levels: Vec<StepLevel> = records
        .iter()
        .map(|r| {
            let w = r.tail(settle_fraction.min(1.0));
            let n = w.len() as f64;
            let force = r.u[w.clone()].iter().sum::<f64>() / n;
            let displacement = r.x[w.clone()].iter().sum::<f64>() / n;
            let spread = (r.x[w]
                .iter()
                .map(|x| (x - displacement).powi(2))
                .sum::<f64>()
                / n)
                .sqrt();
            StepLevel {
                force,
                displacement,
                spread,
            }
        })
        .collect();
    let sxx: f64 = levels.iter().map(|l| l.displacement.powi(2)).sum();
    if sxx == 0.0 {
        return Err(IdentifyError::Fit(
            "every step record has zero steady displacement".into(),
        ));
    }
    let k = levels.iter().map(|l| l.force * l.displacement).sum::<f64>() / sxx;
    let std_error = (levels.len() > 1).then(|| {
        let rss: f64 = levels
            .iter()
            .map(|l| (l.force - k * l.displacement).powi(2))
            .sum();
        (rss / (levels.len() - 1) as f64 / sxx).sqrt()
    });
    Ok(Stiffness {
        k,
        std_error,
        levels,
    })
}
