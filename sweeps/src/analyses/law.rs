//! The `law` analysis: the acceleration or distributed-delay DR tuned at each point's plant and
//! frequency, its delay branches certified (`drtk design --law`).

use super::{AnalysisError, PointAnalysis, State, settings};
use crate::cell::{Cell, Outcome, count, maybe, number};
use crate::point::Point;
use analysis::laws::{LawSpec, MAX_LAW_BRANCHES, design_law};
use analysis::parameter::Parameter;
use analysis::roots::RootSettings;
use serde::Deserialize;

/// `[settings]` of the `law` analysis.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct LawSettings {
    /// `acceleration` or `distributed`.
    law: String,
    /// The distributed law's averaging window `T`, s.
    #[serde(default)]
    window: Option<f64>,
    /// Delay branches `tau + 2 pi l / wd` certified per point.
    #[serde(default = "default_branches")]
    branches: usize,
    #[serde(default = "super::sequential")]
    roots: RootSettings,
}

fn default_branches() -> usize {
    analysis::absorption::DEFAULT_BRANCHES
}

/// See [`crate::spec::AnalysisKind::Law`].
#[derive(Debug, Clone)]
pub struct Law {
    /// The law (and the window).
    spec: LawSpec,
    /// Delay branches per point.
    branches: usize,
    /// Root-finder settings.
    roots: RootSettings,
}

impl Law {
    /// From the spec's `[settings]`: `law` (`acceleration`, or `distributed` with its
    /// `window`), `branches` (1 to [`MAX_LAW_BRANCHES`]) and `roots`.
    pub fn new(table: &toml::Table) -> Result<Self, AnalysisError> {
        let s: LawSettings = settings(table)?;
        let spec = match (s.law.as_str(), s.window) {
            ("acceleration", None) => LawSpec::Acceleration,
            ("acceleration", Some(_)) => {
                return Err(AnalysisError::Settings(
                    "window is the distributed law's: remove it".into(),
                ));
            }
            ("distributed", Some(window)) => LawSpec::Distributed { window },
            ("distributed", None) => {
                return Err(AnalysisError::Settings(
                    "the distributed law needs window (s)".into(),
                ));
            }
            (other, _) => {
                return Err(AnalysisError::Settings(format!(
                    "law = {other:?}: expected \"acceleration\" or \"distributed\""
                )));
            }
        };
        spec.validate()
            .map_err(|e| AnalysisError::Settings(e.to_string()))?;
        if !(1..=MAX_LAW_BRANCHES).contains(&s.branches) {
            return Err(AnalysisError::Settings(format!(
                "branches = {}: must be in [1, {MAX_LAW_BRANCHES}]",
                s.branches
            )));
        }
        s.roots
            .validate()
            .map_err(|e| AnalysisError::Settings(e.to_string()))?;
        Ok(Self {
            spec,
            branches: s.branches,
            roots: s.roots,
        })
    }
}

impl PointAnalysis for Law {
    fn columns(&self) -> Vec<String> {
        [
            "g",
            "tau",
            "branch",
            "strongly_stable",
            "min_frequency",
            "chain_abscissa",
            "decay_margin",
        ]
        .map(String::from)
        .to_vec()
    }

    fn evaluate(&self, p: &Point, _: &mut State) -> Result<Outcome, String> {
        let d = design_law(
            &p.plant()?,
            self.spec,
            p.need(Parameter::Wd)?,
            self.branches,
            &self.roots,
        )
        .map_err(|e| e.to_string())?;
        let values = vec![
            number(d.law.g),
            number(d.law.tau),
            count(d.chosen),
            Cell::Flag(d.strongly_stable),
            maybe(d.min_frequency),
            maybe(d.chain_abscissa),
            maybe(d.decay_margin),
        ];
        Ok(Outcome {
            values,
            status: d.status.name().into(),
        })
    }
}
