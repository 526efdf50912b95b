//! The `admissible` analysis (Theorem 1 against the computed roots at each `(h, zeta_bar, wd)`,
//! `drtk map`) and `sampled_admissible` (the same point as the sampled controller implements
//! it, `drtk map --sampled`).

use super::{AnalysisError, PointAnalysis, State, settings};
use crate::cell::{Cell, Outcome, count, flag, maybe, number};
use crate::point::Point;
use analysis::admissible::{MapPoint, MapSettings, evaluate_point};
use analysis::design::{DesignInput, VirtualDamping, design};
use analysis::parameter::Parameter;
use analysis::plant::Plant;
use analysis::record::Verdict;
use analysis::sampled::{SampledPoint, SampledSpec, VelocityEstimate, evaluate_sampled};
use serde::Deserialize;

/// The ideal map's result columns, in the order of [`cells`].
const COLUMNS: [&str; 24] = [
    "kd",
    "d",
    "margin_d",
    "margin_upper",
    "margin_lower",
    "theorem_applies",
    "w_hat",
    "wd_below_w_hat",
    "b1",
    "b2",
    "g1",
    "g2",
    "in_band",
    "gains_ok",
    "rhp_count",
    "pair_simple",
    "pair_re",
    "decay_margin",
    "floor",
    "is_dr",
    "contradicts_theorem",
    "roots_found",
    "grid_nodes",
    "contour_evaluations",
];

/// A map point's result cells, in the order of [`COLUMNS`].
fn cells(m: &MapPoint) -> Vec<Cell> {
    vec![
        number(m.kd),
        number(m.d),
        number(m.margin_d),
        number(m.margin_upper),
        number(m.margin_lower),
        flag(m.theorem_applies),
        maybe(m.w_hat),
        flag(m.wd_below_w_hat),
        number(m.b1),
        number(m.b2),
        number(m.g1),
        number(m.g2),
        flag(m.in_band),
        flag(m.gains_ok),
        count(m.rhp_count),
        flag(m.pair_simple),
        maybe(m.pair_re),
        maybe(m.decay_margin),
        number(m.floor),
        flag(m.is_dr),
        flag(m.contradicts_theorem),
        count(m.roots_found),
        count(m.grid_nodes),
        count(m.contour_evaluations),
    ]
}

/// The map's point at `(h, zeta_bar, wd)`, continued from the chunk's previous point on the same
/// `(h, zeta_bar)` line.
fn map_point(
    plant: &Plant,
    p: &Point,
    settings: &MapSettings,
    state: &mut State,
) -> Result<MapPoint, String> {
    let (h, zb, wd) = (
        p.need(Parameter::H)?,
        p.need(Parameter::ZetaBar)?,
        p.need(Parameter::Wd)?,
    );
    let previous = state
        .neighbour
        .as_ref()
        .filter(|(key, _)| *key == (h, zb))
        .map(|(_, n)| n);
    let (m, next) =
        evaluate_point(plant, h, zb, wd, settings, previous).map_err(|e| e.to_string())?;
    state.neighbour = Some(((h, zb), next));
    Ok(m)
}

/// See [`crate::spec::AnalysisKind::Admissible`].
#[derive(Debug, Clone)]
pub struct Admissible(MapSettings);

impl Admissible {
    /// From the spec's `[settings]` (the fields of `MapSettings`).
    pub fn new(table: &toml::Table) -> Result<Self, AnalysisError> {
        Ok(Self(settings(table)?))
    }
}

impl PointAnalysis for Admissible {
    fn columns(&self) -> Vec<String> {
        COLUMNS.map(String::from).to_vec()
    }

    fn evaluate(&self, p: &Point, state: &mut State) -> Result<Outcome, String> {
        let m = map_point(&p.plant()?, p, &self.0, state)?;
        Ok(Outcome {
            values: cells(&m),
            status: m.status.to_string(),
        })
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SampledAdmissibleSettings {
    fs: f64,
    #[serde(default = "hundred")]
    fc: f64,
    #[serde(default = "filter")]
    velocity: String,
    #[serde(default)]
    latency: usize,
    #[serde(default)]
    map: MapSettings,
}

fn hundred() -> f64 {
    100.0
}

fn filter() -> String {
    "filter".into()
}

/// See [`crate::spec::AnalysisKind::SampledAdmissible`].
#[derive(Debug, Clone)]
pub struct SampledAdmissible {
    /// The ideal map's settings.
    map: MapSettings,
    /// The implementation.
    spec: SampledSpec,
}

impl SampledAdmissible {
    /// From the spec's `[settings]`: `fs` (1 to 1e7 Hz), `fc` (> 0 Hz, default 100),
    /// `velocity` (`filter`, `difference` or `exact`), `latency` (at most 1000 samples) and
    /// the ideal map's `map` table.
    pub fn new(table: &toml::Table) -> Result<Self, AnalysisError> {
        let s: SampledAdmissibleSettings = settings(table)?;
        if !(s.fs.is_finite() && (1.0..=1e7).contains(&s.fs)) {
            return Err(AnalysisError::Settings(format!(
                "fs = {}: must be 1 to 1e7 Hz",
                s.fs
            )));
        }
        if !(s.fc.is_finite() && s.fc > 0.0) {
            return Err(AnalysisError::Settings(format!(
                "fc = {}: must be > 0 Hz",
                s.fc
            )));
        }
        if s.latency > 1000 {
            return Err(AnalysisError::Settings(format!(
                "latency = {}: at most 1000",
                s.latency
            )));
        }
        let velocity = match s.velocity.as_str() {
            "filter" => VelocityEstimate::Filtered { cutoff_hz: s.fc },
            "difference" => VelocityEstimate::Difference,
            "exact" => VelocityEstimate::Exact,
            other => {
                return Err(AnalysisError::Settings(format!(
                    "velocity = '{other}': filter, difference or exact"
                )));
            }
        };
        let spec = SampledSpec {
            fs: s.fs,
            velocity,
            latency: s.latency,
        };
        spec.validate()
            .map_err(|e| AnalysisError::Settings(e.to_string()))?;
        Ok(Self { map: s.map, spec })
    }
}

impl PointAnalysis for SampledAdmissible {
    fn columns(&self) -> Vec<String> {
        COLUMNS
            .iter()
            .chain(SampledPoint::COLUMNS.iter())
            .map(|c| c.to_string())
            .collect()
    }

    fn evaluate(&self, p: &Point, state: &mut State) -> Result<Outcome, String> {
        let plant = p.plant()?;
        let m = map_point(&plant, p, &self.map, state)?;
        let s = if m.status.is(Verdict::Invalid) {
            SampledPoint::invalid("not a design")
        } else {
            let input = DesignInput {
                h: m.h,
                wd: m.wd,
                virtual_damping: VirtualDamping::Given(m.kd),
                allow_outside_theorem: true,
            };
            match design(&plant, &input) {
                Ok(d) => evaluate_sampled(&d, &self.spec),
                Err(e) => SampledPoint::invalid(e),
            }
        };
        let mut values = cells(&m);
        values.extend([
            maybe(s.sampled_growth_rate),
            maybe(s.sampled_frequency),
            maybe(s.sampled_decay_margin),
            s.sampled_outside_count.map_or(maybe(None), count),
            flag(s.sampled_is_dr),
            flag(s.compensable),
            Cell::Text(s.sampled_status.to_string()),
        ]);
        Ok(Outcome {
            values,
            status: m.status.to_string(),
        })
    }
}
