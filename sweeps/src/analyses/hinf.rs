//! The `hinf` analysis: the certified H-infinity norm of an input-output system file at each
//! point (`drtk hinf`).

use super::{AnalysisError, PointAnalysis, State};
use crate::cell::{Outcome, maybe};
use crate::point::Point;
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct HinfSweepSettings {
    system: Option<String>,
    tds: Option<String>,
    #[serde(default)]
    output: Vec<usize>,
    #[serde(default)]
    passive: bool,
    #[serde(default = "hinf_rtol")]
    rtol: f64,
}

fn hinf_rtol() -> f64 {
    analysis::hinf::HinfSettings::default().rtol
}

/// See [`crate::spec::AnalysisKind::Hinf`]: the file, checked when the spec is read.
#[derive(Debug, Clone)]
pub struct HinfSweep {
    /// The file with its placeholders.
    template: crate::family::IoTemplate,
    /// The norm's settings.
    settings: analysis::hinf::HinfSettings,
}

impl HinfSweep {
    /// From the spec's `[settings]`: `system` (an input-output file) or `tds` with `output`
    /// (and `passive`), `rtol`; the file is read now and checked at the first point `first`.
    pub fn new(table: &toml::Table, first: Vec<(String, f64)>) -> Result<Self, AnalysisError> {
        let s: HinfSweepSettings = super::settings(table)?;
        let bad = AnalysisError::Settings;
        let (path, output) = match (s.system, s.tds) {
            (Some(p), None) if s.output.is_empty() && !s.passive => (p, None),
            (None, Some(p)) if !s.output.is_empty() => (p, Some(s.output)),
            (Some(_), None) => {
                return Err(bad("output and passive belong to a tds file".into()));
            }
            (None, Some(_)) => return Err(bad("a tds file needs output = [K, ...]".into())),
            _ => {
                return Err(bad(
                    "give one file: system = \"FILE\" (input-output) or tds = \"FILE\"".into(),
                ));
            }
        };
        let settings = analysis::hinf::HinfSettings {
            rtol: s.rtol,
            ..analysis::hinf::HinfSettings::default()
        };
        settings.validate().map_err(|e| bad(e.to_string()))?;
        let text = std::fs::read_to_string(&path).map_err(|e| bad(format!("{path}: {e}")))?;
        let json = path.ends_with(".json");
        let sweep = Self {
            template: crate::family::IoTemplate::from_text(&path, &text, json, output, s.passive),
            settings,
        };
        sweep.system(&first).map_err(bad)?;
        Ok(sweep)
    }

    /// The system at the point whose set parameters are `values`.
    fn system(&self, values: &[(String, f64)]) -> Result<analysis::hinf::IoSystem, String> {
        let values: Vec<(&str, f64)> = values.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        self.template.system(&values)
    }
}

impl PointAnalysis for HinfSweep {
    fn columns(&self) -> Vec<String> {
        [
            "norm",
            "frequency",
            "lower",
            "upper",
            "strong",
            "spectral_abscissa",
        ]
        .map(String::from)
        .to_vec()
    }

    /// The norm at the point; an unstable system's row has
    /// empty norms (no infinite number is written) and the status `unstable`.
    fn evaluate(&self, p: &Point, _: &mut State) -> Result<Outcome, String> {
        use analysis::hinf::{HinfStatus, hinf_norm};
        let sys = self.system(&super::named(p))?;
        let r = hinf_norm(&sys, &self.settings).map_err(|e| e.to_string())?;
        let finite = r.status != HinfStatus::Unstable;
        let keep = |x: f64| if finite { Some(x) } else { None };
        Ok(Outcome {
            values: vec![
                maybe(keep(r.norm)),
                maybe(r.frequency),
                maybe(keep(r.lower)),
                maybe(keep(r.upper)),
                maybe(keep(r.strong)),
                maybe(r.stability.spectral_abscissa),
            ],
            status: r.status.name().into(),
        })
    }
}
