//! The sampled-data implementation as an error of its own: its growth rate as a function of the
//! sampling rate, the velocity filter and the latency, the lags that explain it, and the
//! compensated gains.

use crate::design::Design;
use crate::record::{RecordStatus, Verdict};
use crate::sampled::{SampledLoop, VelocityEstimate, compensate, equivalent_loop, sampled_pair};
use serde::{Deserialize, Serialize};

/// The implementations to compare: every combination of the listed settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImplementationGrid {
    /// Sampling rates, Hz (each must make `h fs` a whole number of samples).
    pub sample_rates_hz: Vec<f64>,
    /// Velocity estimates.
    pub velocity: Vec<VelocityEstimate>,
    /// Extra samples of latency.
    pub latencies: Vec<usize>,
    /// Also compute the compensated gains of each implementation.
    pub compensate: bool,
}

/// The most implementations compared in one study (each is an eigenvalue problem of the
/// sampled loop, and with `compensate` a Newton solve).
pub const MAX_IMPLEMENTATIONS: usize = 10_000;

impl ImplementationGrid {
    /// Checks the number of combinations (at most [`MAX_IMPLEMENTATIONS`], before any is
    /// built) and every rate, cut-off and latency ([`crate::sampled::SampledSpec::validate`]).
    pub fn validate(&self) -> Result<(), crate::simulate::SimulateError> {
        let count = self
            .sample_rates_hz
            .len()
            .saturating_mul(self.velocity.len())
            .saturating_mul(self.latencies.len());
        crate::check::at_most(
            "implementations (rates x velocity estimates x latencies)",
            count,
            MAX_IMPLEMENTATIONS,
            "compare fewer combinations per study",
        )?;
        self.specs().iter().try_for_each(|s| s.validate())
    }

    /// Every combination of rate, velocity estimate and latency, rate first.
    pub fn specs(&self) -> Vec<crate::sampled::SampledSpec> {
        self.sample_rates_hz
            .iter()
            .flat_map(|&fs| {
                self.velocity.iter().flat_map(move |&velocity| {
                    self.latencies
                        .iter()
                        .map(move |&latency| crate::sampled::SampledSpec {
                            fs,
                            velocity,
                            latency,
                        })
                })
            })
            .collect()
    }
}

/// One implementation of the design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImplementationEffect {
    /// Sampling rate, Hz.
    pub fs_hz: f64,
    /// Velocity estimate: `exact`, `difference` or `filtered`.
    pub velocity: String,
    /// Filter cut-off, Hz (filtered only).
    pub cutoff_hz: Option<f64>,
    /// Extra samples of latency.
    pub latency: usize,
    /// Growth rate of the implemented oscillation (eigenvalues of the sampled loop), 1/s.
    pub growth_rate: Option<f64>,
    /// Its frequency, rad/s.
    pub frequency: Option<f64>,
    /// The largest growth rate over all eigenvalues of the sampled loop, 1/s.
    pub max_growth_rate: Option<f64>,
    /// Lag on every channel at `wd` (ZOH `T/2` + latency), s.
    pub delay_position: Option<f64>,
    /// Lag on the velocity channels at `wd`, s.
    pub delay_velocity: Option<f64>,
    /// Growth rate that the lagged continuous loop predicts, 1/s.
    pub predicted_growth_rate: Option<f64>,
    /// Its frequency, rad/s.
    pub predicted_frequency: Option<f64>,
    /// Compensated `g1`, N/m (the best reached when `status` says it did not converge).
    pub compensated_g1: Option<f64>,
    /// Compensated `g2`, N s/m.
    pub compensated_g2: Option<f64>,
    /// The implemented growth rate with the compensated gains, 1/s.
    pub compensated_growth_rate: Option<f64>,
    /// `ok`, or why this implementation could not be analysed.
    pub status: RecordStatus,
}

/// Every implementation of `grid` for `design`, in the order rates, velocity, latency
/// (latency innermost). A rate that does not divide the delay gives a row with its error as
/// status, not an error of the whole study.
pub fn implementation_effects(
    design: &Design,
    grid: &ImplementationGrid,
) -> Result<Vec<ImplementationEffect>, crate::simulate::SimulateError> {
    use rayon::prelude::*;
    grid.validate()?;
    Ok(grid
        .specs()
        .into_par_iter()
        .map(
            |crate::sampled::SampledSpec {
                 fs,
                 velocity,
                 latency,
             }| {
                let (kind, cutoff_hz) = match velocity {
                    VelocityEstimate::Exact => ("exact", None),
                    VelocityEstimate::Difference => ("difference", None),
                    VelocityEstimate::Filtered { cutoff_hz } => ("filtered", Some(cutoff_hz)),
                };
                let mut row = ImplementationEffect {
                    fs_hz: fs,
                    velocity: kind.into(),
                    cutoff_hz,
                    latency,
                    growth_rate: None,
                    frequency: None,
                    max_growth_rate: None,
                    delay_position: None,
                    delay_velocity: None,
                    predicted_growth_rate: None,
                    predicted_frequency: None,
                    compensated_g1: None,
                    compensated_g2: None,
                    compensated_growth_rate: None,
                    status: RecordStatus::new(Verdict::Ok),
                };
                let lp = match SampledLoop::for_design(design, 1.0 / fs, velocity) {
                    Ok(lp) => SampledLoop { latency, ..lp },
                    Err(e) => {
                        row.status = RecordStatus::with_reason(Verdict::Error, e);
                        return row;
                    }
                };
                let eq = equivalent_loop(design, &lp);
                row.delay_position = Some(eq.delays.position);
                row.delay_velocity = Some(eq.delays.velocity);
                if eq.converged {
                    row.predicted_growth_rate = Some(eq.root.re);
                    row.predicted_frequency = Some(eq.root.im);
                }
                match sampled_pair(design, &lp) {
                    Ok(p) => {
                        row.growth_rate = Some(p.growth_rate);
                        row.frequency = Some(p.omega);
                        row.max_growth_rate = Some(p.max_growth_rate);
                    }
                    Err(e) => row.status = RecordStatus::with_reason(Verdict::Error, e),
                }
                if grid.compensate && row.status.is(Verdict::Ok) {
                    match compensate(design, &lp) {
                        Ok(c) => {
                            row.compensated_g1 = Some(c.g1);
                            row.compensated_g2 = Some(c.g2);
                            row.compensated_growth_rate = Some(c.after.growth_rate);
                            if !c.converged {
                                row.status = RecordStatus::new(Verdict::CompensationNotConverged);
                            }
                        }
                        Err(e) => row.status = RecordStatus::with_reason(Verdict::Error, e),
                    }
                }
                row
            },
        )
        .collect())
}
