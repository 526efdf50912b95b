//! The `roots` analysis: the paper's design at each point and its certified decay margin above
//! `-floor_factor / h` (`drtk roots` of a design).

use super::{AnalysisError, PointAnalysis, State, settings};
use crate::cell::{Outcome, count, maybe, number};
use crate::point::Point;
use analysis::roots::{RootSettings, decay_margin};
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct RootsSettings {
    floor_factor: f64,
    roots: RootSettings,
}

impl Default for RootsSettings {
    fn default() -> Self {
        Self {
            floor_factor: 5.0,
            roots: super::sequential(),
        }
    }
}

/// See [`crate::spec::AnalysisKind::Roots`].
#[derive(Debug, Clone)]
pub struct Roots {
    /// Floor `-floor_factor / h`.
    floor_factor: f64,
    /// Root-finder settings.
    roots: RootSettings,
}

impl Roots {
    /// From the spec's `[settings]`: `floor_factor` (> 0, default 5) and `roots`.
    pub fn new(table: &toml::Table) -> Result<Self, AnalysisError> {
        let s: RootsSettings = settings(table)?;
        super::check_floor_factor(s.floor_factor)?;
        Ok(Self {
            floor_factor: s.floor_factor,
            roots: s.roots,
        })
    }
}

impl PointAnalysis for Roots {
    fn columns(&self) -> Vec<String> {
        [
            "kd",
            "g1",
            "g2",
            "w_hat",
            "pair_re",
            "decay_margin",
            "other_re",
            "other_im",
            "roots_found",
        ]
        .map(String::from)
        .to_vec()
    }

    fn evaluate(&self, p: &Point, _: &mut State) -> Result<Outcome, String> {
        let d = p.design()?;
        let dm = decay_margin(
            &d.quasipolynomial(),
            d.wd,
            -self.floor_factor / d.h,
            &self.roots,
        )
        .map_err(|e| e.to_string())?;
        let other = dm.others.first();
        let values = vec![
            number(d.kd),
            number(d.g1),
            number(d.g2),
            number(d.w_hat),
            maybe(dm.designed.map(|r| r.re)),
            maybe(dm.margin),
            maybe(other.map(|r| r.re)),
            maybe(other.map(|r| r.im)),
            count(dm.rightmost.roots.len()),
        ];
        Ok(Outcome {
            values,
            status: dm.rightmost.report.status.to_string(),
        })
    }
}
