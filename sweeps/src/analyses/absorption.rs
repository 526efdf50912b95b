//! The `absorption` analysis: a structure file (`drtk design --structure`) with the point's
//! values, the DR designed at `w = wd` (or the file's `w`), its chosen delay branch, the
//! target's residual ratio and, when asked, the chosen design's delay margins
//! (`docs/theory.md` section 15.3).

use super::{AnalysisError, PointAnalysis, State, settings};
use crate::cell::{Cell, Outcome, count, maybe, number};
use crate::family::substitute_values;
use crate::point::Point;
use analysis::absorption::{Branch, MdofStructure, StructureFile, design_structure};
use analysis::parameter::Parameter;
use analysis::roots::{Determinant, RootSettings};
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct AbsorptionSettings {
    structure: String,
    #[serde(default)]
    branches: Option<usize>,
    /// With it, the chosen design's delay margins (`drtk margin` along `tau` up to this).
    #[serde(default)]
    margin_up_to: Option<f64>,
    #[serde(default = "super::sequential")]
    roots: RootSettings,
}

/// See [`crate::spec::AnalysisKind::Absorption`].
#[derive(Debug, Clone)]
pub struct Absorption {
    /// The structure file's name (for messages).
    path: String,
    /// Its text, with placeholders.
    text: String,
    /// Delay branches per sign (position law).
    branches: Option<usize>,
    /// The delay margins of the chosen design along its delay up to this value, when given.
    margin_up_to: Option<f64>,
    /// Root-finder settings.
    roots: RootSettings,
}

impl Absorption {
    /// From the spec's `[settings]`: `structure` (the file, read now), `branches`,
    /// `margin_up_to` (in `(0, 1e6]` s) and `roots`.
    pub fn new(table: &toml::Table) -> Result<Self, AnalysisError> {
        let s: AbsorptionSettings = settings(table)?;
        if let Some(u) = s.margin_up_to
            && !(u.is_finite() && u > 0.0 && u <= 1e6)
        {
            return Err(AnalysisError::Settings(format!(
                "margin_up_to = {u}: must be in (0, 1e6] s"
            )));
        }
        let text = std::fs::read_to_string(&s.structure)
            .map_err(|e| AnalysisError::Settings(format!("structure = {}: {e}", s.structure)))?;
        Ok(Self {
            path: s.structure,
            text,
            branches: s.branches,
            margin_up_to: s.margin_up_to,
            roots: s.roots,
        })
    }
}

impl PointAnalysis for Absorption {
    fn columns(&self) -> Vec<String> {
        [
            "w",
            "g",
            "tau",
            "g1",
            "g2",
            "kd_used",
            "branch",
            "stable",
            "spectral_abscissa",
            "decay_margin",
            "target_ratio",
        ]
        .into_iter()
        .chain(
            self.margin_up_to
                .iter()
                .flat_map(|_| ["tau_down", "tau_up", "margin_frequency", "margin_status"]),
        )
        .map(String::from)
        .collect()
    }

    fn evaluate(&self, p: &Point, _: &mut State) -> Result<Outcome, String> {
        let path = &self.path;
        let filled =
            substitute_values(&self.text, &p.values()).map_err(|e| format!("{path}: {e}"))?;
        let file: StructureFile = if path.ends_with(".json") {
            serde_json::from_str(&filled).map_err(|e| format!("{path}: {e}"))?
        } else {
            toml::from_str(&filled).map_err(|e| format!("{path}: {}", e.message()))?
        };
        let st = file.structure.build().map_err(|e| format!("{path}: {e}"))?;
        let spec = file.design;
        let w = p
            .get(Parameter::Wd)
            .or(spec.w)
            .ok_or_else(|| format!("{path}: no frequency (a wd axis or [design] w)"))?;
        let law = spec
            .law_choice(
                &st,
                None,
                p.get(Parameter::H),
                p.get(Parameter::Kd),
                self.branches,
            )
            .map_err(|e| format!("{path}: {e}"))?;
        let d = design_structure(&st, w, law, spec.amplitude.unwrap_or(1.0), &self.roots)
            .map_err(|e| e.to_string())?;
        let b = d.design();
        let ratio = d.residual_amplitudes[d.target] / d.passive_amplitudes[d.target];
        let mut values = vec![
            number(w),
            maybe(b.g),
            number(b.tau),
            maybe(b.g1),
            maybe(b.g2),
            maybe(b.kd),
            count(d.chosen),
            count(usize::from(b.stable)),
            maybe(d.spectral_abscissa),
            maybe(d.decay_margin),
            number(ratio),
        ];
        if let Some(up_to) = self.margin_up_to {
            values.extend(delay_margins(&st, b, up_to, &self.roots)?);
        }
        Ok(Outcome {
            values,
            status: d.status.name().into(),
        })
    }
}

/// How far the chosen branch's delay can move down and up with every root kept in the open
/// left half-plane (empty: stable to 0, or to `up_to`), the frequency of the pair lost above,
/// and the margin's status (`drtk margin` along `tau` from 0 to `up_to`).
fn delay_margins(
    st: &MdofStructure,
    b: &Branch,
    up_to: f64,
    roots: &RootSettings,
) -> Result<Vec<Cell>, String> {
    use analysis::chart::{MarginSettings, delay_margin};
    let family = |p: &[f64]| -> Result<Determinant, String> {
        let mut branch = b.clone();
        branch.tau = p[0];
        let tds = st.tds(branch.terms(st)).map_err(|e| e.to_string())?;
        Ok(Determinant::new(&tds))
    };
    let settings = MarginSettings {
        lo: 0.0,
        up_to,
        nominal: b.tau,
        roots: roots.clone(),
        ..MarginSettings::default()
    };
    let m = delay_margin(&family, &settings).map_err(|e| e.to_string())?;
    let at = m
        .intervals
        .iter()
        .position(|i| b.tau < i.hi || i.hi >= up_to)
        .unwrap_or(m.intervals.len() - 1);
    let stable = m.nominal_count == 0;
    // the stable stretch below the nominal: back over intervals with no unstable root
    let mut first = at;
    while first > 0 && m.intervals[first - 1].rhp_count == 0 {
        first -= 1;
    }
    let down = (stable && m.intervals[first].lo > 0.0).then(|| b.tau - m.intervals[first].lo);
    let up = if stable {
        m.margin.map(|x| x - b.tau)
    } else {
        None
    };
    let status = m.status.name();
    Ok(vec![
        maybe(down),
        maybe(up),
        maybe(if stable { m.margin_frequency } else { None }),
        Cell::Text(status.into()),
    ])
}
