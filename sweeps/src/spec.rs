//! Sweep specs: the TOML file a user edits (examples under `sweeps/`).
//!
//! ```toml
//! analysis = "admissible"   # admissible | roots | sensitivity | monte_carlo | simulation
//! mode = "grid"             # grid: every combination, the last axis innermost; zip: in step
//! max_points = 10000000     # refuse larger sweeps (default 10^7)
//!
//! [fixed]                   # parameters that do not vary
//! m = 1.861
//!
//! [[axis]]                  # in order; values "start:stop:count", "log:start:stop:count",
//! name = "wd"               # "v1,v2,..." or an array of numbers
//! values = "1:50:100"
//!
//! [settings]                # the analysis's own settings (see `crate::analyses`)
//!
//! [output]
//! dir = "out/sweeps/admissible"
//! format = "csv"
//! chunk_size = 1000         # points per chunk file: the unit of resumption
//! ```
//!
//! Errors name the field and the line.

use crate::axis::Axis;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use toml::Spanned;

/// Why a spec is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// The file is not valid TOML or does not fit the spec's fields (the message names the line).
    #[error("{origin}: {message}")]
    Syntax {
        /// The file.
        origin: String,
        /// The parser's message, with its line and column.
        message: String,
    },
    /// A field's value is invalid.
    #[error("{origin}, line {line}: {field}: {why}")]
    Invalid {
        /// The file.
        origin: String,
        /// 1-based line of the field.
        line: usize,
        /// The field.
        field: String,
        /// What is wrong.
        why: String,
    },
}

/// The analysis run at each point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AnalysisKind {
    /// One point of the admissible map: Theorem 1 and the certified roots
    /// (`analysis::admissible::evaluate_point`); needs m, c, k, h, zeta_bar, wd.
    Admissible,
    /// The admissible map's point and its verdict on the sampled controller
    /// (`analysis::sampled::evaluate_sampled`, `drtk map --sampled`); needs m, c, k, h,
    /// zeta_bar, wd.
    SampledAdmissible,
    /// The designed loop's gains, decay margin and rightmost other root; needs m, c, k, h, wd.
    Roots,
    /// First-order growth rate and frequency shift per +1 % of each parameter.
    Sensitivity,
    /// A Monte Carlo batch of the designed loop under parameter errors.
    MonteCarlo,
    /// Experiment 1 simulated: envelope growth rate, frequency and amplitude.
    Simulation,
    /// The DR designed for its own plant (needs m, c, k, h, wd) placed in a matrix system file
    /// through placeholders: the certified spectrum of the structure with the DR.
    Structure,
    /// A DR designed on a structure file (`docs/theory.md` section 13) whose placeholders
    /// `{m} {c} {k} {h} {wd} {kd}` take the point's values, absorbing at `w = wd` (else the
    /// file's `[design] w`): the chosen branch's gains and delay, its certified stability and
    /// the target's residual; with `margin_up_to` in `[settings]` also how far its delay can
    /// move down and up with the loop kept stable (`docs/theory.md` section 15.3).
    Absorption,
    /// The acceleration or distributed-delay resonator (`docs/theory.md` section 14) tuned on
    /// the point's plant at `wd` (needs m, c, k, wd; `[settings] law`, `window`, `branches`):
    /// the chosen branch's gain and delay, strong stability, decay margin and status.
    Law,
    /// The stability chart (`drtk chart`, `docs/theory.md` section 15) of a quasipolynomial
    /// or matrix-system file whose placeholders `{m}` ... `{kd}` take the point's values, in
    /// two parameters of `[settings]` (`x`, `y`: `NAME=LO:HI`, a placeholder of the file or
    /// a delay by index `tau[K]`): its curves, regions, stable regions, the stable share of
    /// the box and the largest count, with the chart's status.
    Chart,
    /// The H-infinity norm (`drtk hinf`, `docs/theory.md` section 17) of an input-output file
    /// (`[settings] system`) or of a `roots --tds` file's force input to the states `output`
    /// (`[settings] tds`, `output`, `passive`), placeholders `{m}` ... `{kd}` taking the
    /// point's values: the norm, its frequency, proved bounds, the strong norm and the
    /// spectral abscissa, with the norm's status.
    Hinf,
    /// The paper's DR with the largest decay margin over `h` and/or `kd` (`[settings] free`)
    /// at the point's plant and `wd` (`drtk design --optimise`, `docs/theory.md` 18.3), beside
    /// the nominal design of the point's `h`, `kd`: the optimum's choices, gains and certified
    /// margin, with the search's status.
    Optimise,
}

impl AnalysisKind {
    /// The name in spec files.
    pub fn name(self) -> &'static str {
        match self {
            AnalysisKind::Admissible => "admissible",
            AnalysisKind::SampledAdmissible => "sampled_admissible",
            AnalysisKind::Roots => "roots",
            AnalysisKind::Sensitivity => "sensitivity",
            AnalysisKind::MonteCarlo => "monte_carlo",
            AnalysisKind::Simulation => "simulation",
            AnalysisKind::Structure => "structure",
            AnalysisKind::Absorption => "absorption",
            AnalysisKind::Law => "law",
            AnalysisKind::Chart => "chart",
            AnalysisKind::Hinf => "hinf",
            AnalysisKind::Optimise => "optimise",
        }
    }
}

/// How the axes combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Every combination (product), the last axis innermost.
    #[default]
    Grid,
    /// The axes in step: point `i` takes value `i` of every axis (equal lengths).
    Zip,
}

/// The largest `max_points` a spec may set: 10^10 points are 10^7 chunks of the default size,
/// whose plan and manifest stay within memory; at 10^5 points/s that is a day on 1000 cores.
pub const MAX_SWEEP_POINTS: usize = 10_000_000_000;

/// Output format of the chunk and merged files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Format {
    /// Comma-separated values with a header row.
    #[default]
    Csv,
}

/// An axis's values as written: a text form or an array.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
enum RawValues {
    Text(String),
    List(Vec<f64>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    name: Spanned<String>,
    values: Spanned<RawValues>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    dir: Spanned<String>,
    #[serde(default)]
    format: Format,
    chunk_size: Option<Spanned<i64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    analysis: AnalysisKind,
    #[serde(default)]
    mode: Mode,
    max_points: Option<Spanned<i64>>,
    #[serde(default)]
    fixed: BTreeMap<Spanned<String>, Spanned<f64>>,
    #[serde(default)]
    axis: Vec<RawAxis>,
    settings: Option<Spanned<toml::Table>>,
    output: Spanned<RawOutput>,
}

/// One swept parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisSpec {
    /// One of [`crate::point::POINT_PARAMETERS`].
    pub name: String,
    /// Its values.
    pub axis: Axis,
}

/// Where and how results are written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Output {
    /// Output directory (relative paths are relative to the working directory of the run).
    pub dir: String,
    /// File format.
    pub format: Format,
    /// Points per chunk (default 1000).
    pub chunk_size: usize,
}

/// A validated sweep spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    /// The analysis per point.
    pub analysis: AnalysisKind,
    /// How the axes combine.
    pub mode: Mode,
    /// The largest number of points accepted.
    pub max_points: usize,
    /// Fixed parameters.
    pub fixed: BTreeMap<String, f64>,
    /// The axes, outermost first.
    pub axes: Vec<AxisSpec>,
    /// The analysis's settings (validated by the analysis when the spec is parsed).
    pub settings: toml::Table,
    /// Output.
    pub output: Output,
}

/// The 1-based line of byte offset `at` in `text`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].matches('\n').count() + 1
}

/// A spec error at byte range `span` of `text` (its line is reported).
pub(crate) fn invalid_at(
    text: &str,
    origin: &str,
    span: std::ops::Range<usize>,
    field: &str,
    why: String,
) -> SpecError {
    SpecError::Invalid {
        origin: origin.into(),
        line: line_of(text, span.start),
        field: field.into(),
        why,
    }
}

impl Spec {
    /// Parses a spec and validates its structure (axes, parameters, output); `origin` names
    /// the file in errors. Returns the byte range of `[settings]` too, for the analysis's own
    /// check ([`Spec::parse`], in `checked.rs`, which runs both).
    pub(crate) fn parse_structure(
        text: &str,
        origin: &str,
    ) -> Result<(Self, std::ops::Range<usize>), SpecError> {
        let raw: RawSpec = toml::from_str(text).map_err(|e| SpecError::Syntax {
            origin: origin.into(),
            message: e.to_string().trim_end().replace('\n', " | "),
        })?;
        let invalid = |span: std::ops::Range<usize>, field: &str, why: String| {
            invalid_at(text, origin, span, field, why)
        };
        let known = |name: &Spanned<String>, field: &str| {
            if crate::point::slot(name.get_ref()).is_some() {
                Ok(())
            } else {
                Err(invalid(
                    name.span(),
                    field,
                    format!(
                        "unknown parameter '{}': expected one of {}",
                        name.get_ref(),
                        crate::point::point_parameter_names()
                    ),
                ))
            }
        };
        let mut fixed = BTreeMap::new();
        for (name, value) in &raw.fixed {
            known(name, &format!("fixed.{}", name.get_ref()))?;
            if !value.get_ref().is_finite() {
                return Err(invalid(
                    value.span(),
                    &format!("fixed.{}", name.get_ref()),
                    "must be a finite number".into(),
                ));
            }
            fixed.insert(name.get_ref().clone(), *value.get_ref());
        }
        let mut axes: Vec<AxisSpec> = Vec::new();
        for (i, a) in raw.axis.iter().enumerate() {
            let field = format!("axis[{i}]");
            known(&a.name, &format!("{field}.name"))?;
            let name = a.name.get_ref().clone();
            if fixed.contains_key(&name) {
                return Err(invalid(
                    a.name.span(),
                    &format!("{field}.name"),
                    format!("'{name}' is both fixed and an axis"),
                ));
            }
            if axes.iter().any(|x| x.name == name) {
                return Err(invalid(
                    a.name.span(),
                    &format!("{field}.name"),
                    format!("'{name}' is swept by two axes"),
                ));
            }
            let axis = match a.values.get_ref() {
                RawValues::Text(t) => Axis::parse(t),
                RawValues::List(v) => Axis::list(v.clone()),
            }
            .map_err(|e| invalid(a.values.span(), &format!("{field}.values"), e.to_string()))?;
            axes.push(AxisSpec { name, axis });
        }
        let max_points = match &raw.max_points {
            Some(m) if *m.get_ref() < 1 || *m.get_ref() as u64 > MAX_SWEEP_POINTS as u64 => {
                return Err(invalid(
                    m.span(),
                    "max_points",
                    format!("must be in [1, {MAX_SWEEP_POINTS}]"),
                ));
            }
            Some(m) => *m.get_ref() as usize,
            None => 10_000_000,
        };
        let lens: Vec<usize> = axes.iter().map(|a| a.axis.len()).collect();
        let count = match raw.mode {
            Mode::Grid => lens
                .iter()
                .try_fold(1usize, |acc, &n| acc.checked_mul(n))
                .unwrap_or(usize::MAX),
            Mode::Zip => {
                if let Some((i, _)) = lens.iter().enumerate().find(|&(_, &n)| n != lens[0]) {
                    return Err(invalid(
                        raw.axis[i].values.span(),
                        &format!("axis[{i}].values"),
                        format!(
                            "zipped axes need equal lengths: '{}' has {} values, '{}' has {}",
                            axes[i].name, lens[i], axes[0].name, lens[0]
                        ),
                    ));
                }
                lens.first().copied().unwrap_or(1)
            }
        };
        if count > max_points {
            let span = raw
                .max_points
                .as_ref()
                .map_or(raw.output.span(), |m| m.span());
            return Err(invalid(
                span,
                "max_points",
                format!("the sweep has {count} points, more than max_points = {max_points}"),
            ));
        }
        let out = raw.output.get_ref();
        if out.dir.get_ref().trim().is_empty() {
            return Err(invalid(
                out.dir.span(),
                "output.dir",
                "must not be empty".into(),
            ));
        }
        let chunk_size = match &out.chunk_size {
            Some(c) if *c.get_ref() < 1 => {
                return Err(invalid(
                    c.span(),
                    "output.chunk_size",
                    "must be >= 1".into(),
                ));
            }
            Some(c) => *c.get_ref() as usize,
            None => 1000,
        };
        let spec = Spec {
            analysis: raw.analysis,
            mode: raw.mode,
            max_points,
            fixed,
            axes,
            settings: raw
                .settings
                .as_ref()
                .map(|s| s.get_ref().clone())
                .unwrap_or_default(),
            output: Output {
                dir: out.dir.get_ref().clone(),
                format: out.format,
                chunk_size,
            },
        };
        let settings_span = raw.settings.as_ref().map_or(0..0, |s| s.span());
        Ok((spec, settings_span))
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        let lens = self.axes.iter().map(|a| a.axis.len());
        match self.mode {
            Mode::Grid => lens.product(),
            Mode::Zip => self.axes.first().map_or(1, |a| a.axis.len()),
        }
    }

    /// Whether the sweep has no points (never, for a validated spec: an empty axis is refused).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The spec's hash: SHA-256 of its canonical JSON without the output directory (moving
    /// the results does not change what they are), as 64 hex digits. For the `structure` and
    /// `absorption` analyses the bytes of their system or structure file are hashed too: an
    /// edited file makes the results computed from the old one foreign.
    pub fn hash(&self) -> String {
        use sha2::{Digest, Sha256};
        let mut canonical = self.clone();
        canonical.output.dir = String::new();
        let mut json = serde_json::to_string(&canonical).expect("a spec serialises");
        let file_key = match self.analysis {
            AnalysisKind::Structure => Some("system"),
            AnalysisKind::Absorption => Some("structure"),
            _ => None,
        };
        if let Some(key) = file_key {
            if let Some(toml::Value::String(path)) = self.settings.get(key) {
                // an unreadable file hashes as absent; the analysis then refuses to start
                let bytes = std::fs::read(path).unwrap_or_default();
                json.push('\n');
                json.extend(Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")));
            }
        }
        Sha256::digest(json.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }
}
