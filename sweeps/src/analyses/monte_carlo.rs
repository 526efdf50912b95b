//! The `monte_carlo` analysis: the designed pair's growth rate under random parameter errors,
//! the same seed at every point (common random numbers, `drtk sensitivity --monte-carlo`).

use super::{AnalysisError, PointAnalysis, State, settings};
use crate::cell::{Outcome, count, maybe, number};
use crate::point::Point;
use analysis::parameter::Parameter;
use analysis::sensitivity::{ErrorDistribution, MonteCarloSettings, monte_carlo};
use serde::Deserialize;

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum ErrorKind {
    Uniform,
    Normal,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ErrorSpec {
    parameter: Parameter,
    kind: ErrorKind,
    percent: f64,
}

impl ErrorSpec {
    fn distribution(&self) -> ErrorDistribution {
        match self.kind {
            ErrorKind::Uniform => ErrorDistribution::Uniform {
                percent: self.percent,
            },
            ErrorKind::Normal => ErrorDistribution::Normal {
                percent: self.percent,
            },
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct McSettings {
    samples: usize,
    #[serde(default = "one")]
    seed: u64,
    errors: Vec<ErrorSpec>,
}

fn one() -> u64 {
    1
}

/// See [`crate::spec::AnalysisKind::MonteCarlo`].
#[derive(Debug, Clone)]
pub struct MonteCarlo(MonteCarloSettings);

impl MonteCarlo {
    /// From the spec's `[settings]`: `samples` (at least 1), `seed` (default 1) and `errors`
    /// (`parameter`, `kind` uniform or normal, `percent` >= 0), within the library's limits.
    pub fn new(table: &toml::Table) -> Result<Self, AnalysisError> {
        let s: McSettings = settings(table)?;
        if s.samples == 0 {
            return Err(AnalysisError::Settings("samples must be >= 1".into()));
        }
        for e in &s.errors {
            analysis::sensitivity::check_parameter(e.parameter)
                .map_err(|e| AnalysisError::Settings(e.to_string()))?;
            if !(e.percent.is_finite() && e.percent >= 0.0) {
                return Err(AnalysisError::Settings(format!(
                    "errors: {} percent = {}: must be a finite number >= 0",
                    e.parameter, e.percent
                )));
            }
        }
        let mut mc = MonteCarloSettings::new(
            s.samples,
            s.errors
                .into_iter()
                .map(|e| (e.parameter, e.distribution()))
                .collect(),
        );
        mc.seed = s.seed;
        mc.roots.parallel = false;
        // the library's limits, checked when the spec is read rather than per point
        mc.validate()
            .map_err(|e| AnalysisError::Settings(e.to_string()))?;
        Ok(Self(mc))
    }
}

impl PointAnalysis for MonteCarlo {
    fn columns(&self) -> Vec<String> {
        [
            "g1",
            "g2",
            "kd",
            "samples",
            "failed",
            "growth_p05",
            "growth_p50",
            "growth_p95",
            "growth_mean",
            "growth_sd",
            "frequency_p50",
            "probability_of_growth",
            "decay_margin_p50",
        ]
        .map(String::from)
        .to_vec()
    }

    fn evaluate(&self, p: &Point, _: &mut State) -> Result<Outcome, String> {
        let d = p.design()?;
        let r = monte_carlo(&d, &self.0).map_err(|e| e.to_string())?;
        let g = r.growth_rate;
        Ok(Outcome::ok(vec![
            number(d.g1),
            number(d.g2),
            number(d.kd),
            count(r.samples),
            count(r.failed),
            maybe(g.map(|q| q.p05)),
            maybe(g.map(|q| q.p50)),
            maybe(g.map(|q| q.p95)),
            maybe(g.map(|q| q.mean)),
            maybe(g.map(|q| q.sd)),
            maybe(r.frequency.map(|q| q.p50)),
            number(r.probability_of_growth),
            maybe(r.decay_margin.map(|q| q.p50)),
        ]))
    }
}
