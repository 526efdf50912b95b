//! The `structure` analysis: a matrix system file (`drtk roots --tds`, JSON or TOML) whose
//! placeholders take the point's values and its design's gains, certified above
//! `-floor_factor / h`.

use super::{AnalysisError, PointAnalysis, State, settings};
use crate::cell::{Outcome, count, maybe, number};
use crate::family::substitute_values;
use crate::point::Point;
use analysis::design::Design;
use analysis::roots::{Determinant, RootSettings, spectrum_above};
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StructureSettings {
    system: String,
    #[serde(default = "super::five")]
    floor_factor: f64,
    #[serde(default = "super::sequential")]
    roots: RootSettings,
}

/// The system text with its placeholders replaced by the design's numbers (shortest decimal
/// forms that read back to the same `f64`); an unknown `{name}` is an error.
fn substitute(text: &str, d: &Design) -> Result<String, String> {
    let values = [
        ("m", d.plant.m),
        ("c", d.plant.c),
        ("k", d.plant.k),
        ("h", d.h),
        ("wd", d.wd),
        ("g1", d.g1),
        ("g2", d.g2),
        ("kd", d.kd),
    ];
    substitute_values(text, &values)
}

/// See [`crate::spec::AnalysisKind::Structure`].
#[derive(Debug, Clone)]
pub struct Structure {
    /// The system file's name (for messages).
    path: String,
    /// Its text, with placeholders.
    text: String,
    /// Floor `-floor_factor / h`.
    floor_factor: f64,
    /// Root-finder settings.
    roots: RootSettings,
}

impl Structure {
    /// From the spec's `[settings]`: `system` (the file, read now), `floor_factor` (> 0,
    /// default 5) and `roots`.
    pub fn new(table: &toml::Table) -> Result<Self, AnalysisError> {
        let s: StructureSettings = settings(table)?;
        super::check_floor_factor(s.floor_factor)?;
        let text = std::fs::read_to_string(&s.system)
            .map_err(|e| AnalysisError::Settings(format!("system = {}: {e}", s.system)))?;
        Ok(Self {
            path: s.system,
            text,
            floor_factor: s.floor_factor,
            roots: s.roots,
        })
    }
}

impl PointAnalysis for Structure {
    fn columns(&self) -> Vec<String> {
        [
            "g1",
            "g2",
            "kd",
            "spectral_abscissa",
            "rhp_count",
            "roots_found",
        ]
        .map(String::from)
        .to_vec()
    }

    fn evaluate(&self, p: &Point, _: &mut State) -> Result<Outcome, String> {
        let path = &self.path;
        let d = p.design()?;
        let system = substitute(&self.text, &d).map_err(|e| format!("{path}: {e}"))?;
        let spec: analysis::model::SystemSpec = if path.ends_with(".toml") {
            toml::from_str(&system).map_err(|e| format!("{path}: {}", e.message()))?
        } else {
            serde_json::from_str(&system).map_err(|e| format!("{path}: {e}"))?
        };
        let tds = spec.to_tds().map_err(|e| format!("{path}: {e}"))?;
        let sp = spectrum_above(
            &Determinant::new(&tds),
            -self.floor_factor / d.h,
            &self.roots,
            &[],
        )
        .map_err(|e| e.to_string())?;
        let values = vec![
            number(d.g1),
            number(d.g2),
            number(d.kd),
            maybe(sp.roots.first().map(|r| r.re)),
            count(sp.rhp_count),
            count(sp.roots.len()),
        ];
        Ok(Outcome {
            values,
            status: sp.status.to_string(),
        })
    }
}
