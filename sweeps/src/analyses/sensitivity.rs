//! The `sensitivity` analysis: the first-order motion of the designed root per percent error of
//! each loop parameter (`drtk sensitivity`).

use super::{AnalysisError, PointAnalysis, State, settings};
use crate::cell::{Outcome, number};
use crate::point::Point;
use analysis::parameter::Parameter;
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Empty {}

/// See [`crate::spec::AnalysisKind::Sensitivity`].
#[derive(Debug, Clone)]
pub struct Sensitivity;

impl Sensitivity {
    /// The analysis takes no settings: an empty `[settings]`.
    pub fn new(table: &toml::Table) -> Result<Self, AnalysisError> {
        let _: Empty = settings(table)?;
        Ok(Self)
    }
}

impl PointAnalysis for Sensitivity {
    fn columns(&self) -> Vec<String> {
        ["g1", "g2", "kd"]
            .iter()
            .map(|s| s.to_string())
            .chain(
                Parameter::LOOP
                    .iter()
                    .map(|p| format!("growth_per_percent_{p}")),
            )
            .chain(
                Parameter::LOOP
                    .iter()
                    .map(|p| format!("shift_per_percent_{p}")),
            )
            .collect()
    }

    fn evaluate(&self, p: &Point, _: &mut State) -> Result<Outcome, String> {
        let d = p.design()?;
        let s = analysis::sensitivity::root_sensitivities(&d);
        Ok(Outcome::ok(
            [d.g1, d.g2, d.kd]
                .into_iter()
                .chain(s.iter().map(|r| r.d_re_per_percent))
                .chain(s.iter().map(|r| r.d_im_per_percent))
                .map(number)
                .collect(),
        ))
    }
}
