//! The analyses a sweep runs per point, their settings (the spec's `[settings]`) and their
//! result columns.
//!
//! | analysis      | parameters                              | settings                                  |
//! |---------------|-----------------------------------------|-------------------------------------------|
//! | `admissible`  | m, c, k, h, zeta_bar, wd                | `analysis::admissible::MapSettings` fields |
//! | `roots`       | m, c, k, h, wd; kd or zeta_bar optional | `floor_factor` (5)                        |
//! | `sensitivity` | as `roots`                              | none                                      |
//! | `monte_carlo` | as `roots`                              | `samples`, `seed`, `errors`               |
//! | `simulation`  | as `roots`                              | `step_force`, `t_on`, `t_end`, `dt`       |
//! | `structure`   | as `roots`                              | `system` (a file), `floor_factor` (5)     |
//! | `law`         | m, c, k, wd                             | `law`, `window`, `branches` (5)           |
//! | `chart`       | the file's placeholders                 | `qp` or `tds` (a file), `x`, `y`, chart settings |
//! | `hinf`        | the file's placeholders                 | `system` or `tds` with `output`, `passive`, `rtol` |
//! | `optimise`    | as `roots` (the nominal design)         | `free`, `h_range`, `kd_range`, `starts`, `seed`, `max_evaluations`, `sigma_min` |
//!
//! Without `kd` or `zeta_bar` a design takes the minimal virtual damping.
//!
//! `structure` sweeps a matrix system (`drtk roots --tds` files, JSON or TOML): the text of
//! `system` may contain the placeholders `{m}`, `{c}`, `{k}`, `{h}`, `{wd}` (the point's
//! values) and `{g1}`, `{g2}`, `{kd}` (the design's), each replaced by the number's shortest
//! exact decimal form before the file is parsed (`{-g1}` for the negated value); the spectrum above `-floor_factor / h` of
//! `det M(s)` is certified at every point.

pub use crate::cell::{Cell, Outcome, write_number};
use crate::family::{Binding, QpFamily, TdsFamily, Template, parse_axis, substitute_values};
use crate::spec::{AnalysisKind, POINT_PARAMETERS, Spec};
use analysis::admissible::{MapPoint, MapSettings, Neighbour, evaluate_point};
use analysis::chart::{Axis, ChartSettings, chart};
use analysis::design::{Design, DesignInput, VirtualDamping, design};
use analysis::laws::{LawSpec, MAX_LAW_BRANCHES, design_law};
use analysis::parameter::Parameter;
use analysis::plant::Plant;
use analysis::quasipoly::Layout;
use analysis::record::Verdict;
use analysis::roots::{Determinant, RootSettings, decay_margin, spectrum_above};
use analysis::sensitivity::{ErrorDistribution, MonteCarloSettings, monte_carlo};
use analysis::simulate::{Method, SimSettings, oscillation, sdof_experiment, simulate};
use serde::Deserialize;

/// Why a spec's analysis cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// A parameter the analysis needs is neither fixed nor an axis.
    #[error("the {analysis} analysis needs parameter '{name}' (fixed or as an axis)")]
    Missing {
        /// The analysis.
        analysis: &'static str,
        /// The parameter.
        name: &'static str,
    },
    /// A parameter the analysis does not take, or two that conflict.
    #[error("{0}")]
    Conflict(String),
    /// The `[settings]` table does not fit the analysis.
    #[error("{0}")]
    Settings(String),
}

impl AnalysisError {
    /// The spec field the error is about.
    pub fn field(&self) -> &'static str {
        match self {
            Self::Missing { .. } | Self::Conflict(_) => "fixed/axis",
            Self::Settings(_) => "settings",
        }
    }
}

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
            roots: RootSettings {
                parallel: false,
                ..RootSettings::default()
            },
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Empty {}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StructureSettings {
    system: String,
    #[serde(default = "five")]
    floor_factor: f64,
    #[serde(default = "sequential")]
    roots: RootSettings,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChartSweepSettings {
    qp: Option<String>,
    tds: Option<String>,
    #[serde(default)]
    qpmr_layout: bool,
    x: String,
    y: String,
    w_max: Option<f64>,
    #[serde(default = "chart_lines")]
    lines: usize,
    #[serde(default = "chart_raster")]
    raster: usize,
    #[serde(default = "chart_refinements")]
    refinements: usize,
    #[serde(default = "sequential")]
    roots: RootSettings,
}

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

fn chart_lines() -> usize {
    ChartSettings::default().lines
}

fn chart_raster() -> usize {
    ChartSettings::default().raster
}

fn chart_refinements() -> usize {
    ChartSettings::default().refinements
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

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct AbsorptionSettings {
    structure: String,
    #[serde(default)]
    branches: Option<usize>,
    /// With it, the chosen design's delay margins (`drtk margin` along `tau` up to this).
    #[serde(default)]
    margin_up_to: Option<f64>,
    #[serde(default = "sequential")]
    roots: RootSettings,
}

fn five() -> f64 {
    5.0
}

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
    #[serde(default = "sequential")]
    roots: RootSettings,
}

fn default_branches() -> usize {
    analysis::absorption::DEFAULT_BRANCHES
}

fn sequential() -> RootSettings {
    RootSettings {
        parallel: false,
        ..RootSettings::default()
    }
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

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct SimulationSettings {
    step_force: f64,
    t_on: f64,
    t_end: f64,
    dt: f64,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        // experiment 1 of the paper, with the exponential scheme at its 1 kHz step
        Self {
            step_force: 5.0,
            t_on: 3.0,
            t_end: 20.0,
            dt: 1e-3,
        }
    }
}

/// A spec's analysis with its settings, ready to evaluate points.
#[derive(Debug, Clone)]
pub enum Analysis {
    /// See [`AnalysisKind::Admissible`].
    Admissible(MapSettings),
    /// See [`AnalysisKind::SampledAdmissible`].
    SampledAdmissible {
        /// The ideal map's settings.
        map: MapSettings,
        /// The implementation.
        spec: analysis::sampled::SampledSpec,
    },
    /// See [`AnalysisKind::Roots`].
    Roots {
        /// Floor `-floor_factor / h`.
        floor_factor: f64,
        /// Root-finder settings.
        roots: RootSettings,
    },
    /// See [`AnalysisKind::Sensitivity`].
    Sensitivity,
    /// See [`AnalysisKind::MonteCarlo`] (the same seed at every point: common random numbers).
    MonteCarlo(MonteCarloSettings),
    /// See [`AnalysisKind::Structure`].
    Structure {
        /// The system file's name (for messages).
        path: String,
        /// Its text, with placeholders.
        text: String,
        /// Floor `-floor_factor / h`.
        floor_factor: f64,
        /// Root-finder settings.
        roots: RootSettings,
    },
    /// See [`AnalysisKind::Absorption`].
    Absorption {
        /// The structure file's name (for messages).
        path: String,
        /// Its text, with placeholders.
        text: String,
        /// Delay branches per sign (position law).
        branches: Option<usize>,
        /// The delay margins of the chosen design along its delay up to this value, when
        /// given (`docs/theory.md` section 15.3).
        margin_up_to: Option<f64>,
        /// Root-finder settings.
        roots: RootSettings,
    },
    /// See [`AnalysisKind::Law`].
    Law {
        /// The law (and the window).
        spec: LawSpec,
        /// Delay branches per point.
        branches: usize,
        /// Root-finder settings.
        roots: RootSettings,
    },
    /// See [`AnalysisKind::Chart`].
    Chart(Box<ChartSweep>),
    /// See [`AnalysisKind::Hinf`].
    Hinf(Box<HinfSweep>),
    /// See [`AnalysisKind::Optimise`].
    Optimise(Box<crate::optimise::OptimiseSweep>),
    /// See [`AnalysisKind::Simulation`].
    Simulation {
        /// Step force before the switch-on, N.
        step_force: f64,
        /// Switch-on time, s.
        t_on: f64,
        /// End, s.
        t_end: f64,
        /// Step (exponential scheme), s.
        dt: f64,
    },
}

/// A chart sweep's file and axes, checked when the spec is read.
#[derive(Debug, Clone)]
pub struct ChartSweep {
    /// The file's name (for messages).
    path: String,
    /// Its text, with placeholders.
    text: String,
    /// Whether it is JSON (else TOML).
    json: bool,
    /// Whether it is a quasipolynomial file (else a matrix system).
    qp: bool,
    /// The quasipolynomial's row layout.
    layout: Layout,
    /// The axes' parameters.
    bindings: [Binding; 2],
    /// The axes.
    x: Axis,
    /// The second axis.
    y: Axis,
    /// The chart's settings.
    settings: ChartSettings,
}

impl ChartSweep {
    /// From the spec's settings and its first point's parameters (which the file's
    /// placeholders must cover, with the axes).
    fn new(s: ChartSweepSettings, first: Vec<(String, f64)>) -> Result<Self, AnalysisError> {
        let bad = AnalysisError::Settings;
        let (path, qp) = match (s.qp, s.tds) {
            (Some(p), None) => (p, true),
            (None, Some(p)) => (p, false),
            _ => return Err(bad("give one file: qp = \"FILE\" or tds = \"FILE\"".into())),
        };
        if s.qpmr_layout && !qp {
            return Err(bad("qpmr_layout belongs to a qp file".into()));
        }
        let (bx, x) = parse_axis("x", &s.x).map_err(bad)?;
        let (by, y) = parse_axis("y", &s.y).map_err(bad)?;
        if bx == by {
            return Err(bad(format!("x and y name the same parameter '{}'", x.name)));
        }
        for (b, a) in [(&bx, &x), (&by, &y)] {
            match b {
                Binding::ScaleAll => {
                    return Err(bad(
                        "a chart's axes are placeholders or delays by index".into()
                    ));
                }
                Binding::Placeholder(n) if first.iter().any(|(f, _)| f == n) => {
                    return Err(AnalysisError::Conflict(format!(
                        "{} is both a chart axis and a sweep parameter: give it one role",
                        a.name
                    )));
                }
                _ => {}
            }
        }
        let settings = ChartSettings {
            w_max: s.w_max,
            lines: s.lines,
            raster: s.raster,
            refinements: s.refinements,
            roots: s.roots,
        };
        settings.validate().map_err(|e| bad(e.to_string()))?;
        let text = std::fs::read_to_string(&path)
            .map_err(|e| bad(format!("{} = {path}: {e}", if qp { "qp" } else { "tds" })))?;
        let json = path.ends_with(".json");
        let layout = if s.qpmr_layout {
            Layout::Qpmr
        } else {
            Layout::Ascending
        };
        let chart = Self {
            path,
            text,
            json,
            qp,
            layout,
            bindings: [bx, by],
            x,
            y,
            settings,
        };
        // every placeholder of the file is an axis or a sweep parameter, and the file gives
        // a system at the first point and the box's centre
        let centre = [
            0.5 * (chart.x.lo + chart.x.hi),
            0.5 * (chart.y.lo + chart.y.hi),
        ];
        chart
            .template(first)
            .and_then(|t| t.check(&centre))
            .map_err(bad)?;
        Ok(chart)
    }

    /// The file with the point's values fixed and the axes free.
    fn template(&self, fixed: Vec<(String, f64)>) -> Result<Template, String> {
        Template::from_text(
            &self.path,
            &self.text,
            self.json,
            self.qp,
            self.layout,
            self.bindings.to_vec(),
            fixed,
        )
    }

    fn columns() -> Vec<&'static str> {
        vec![
            "curves",
            "regions",
            "stable_regions",
            "stable_fraction",
            "max_rhp_count",
            "w_max",
        ]
    }

    /// The chart at the point whose set parameters are `fixed`.
    fn evaluate(&self, fixed: Vec<(String, f64)>) -> Result<Outcome, String> {
        let template = self.template(fixed)?;
        let c = if self.qp {
            chart(&QpFamily(&template), &self.x, &self.y, &self.settings)
        } else {
            chart(&TdsFamily(&template), &self.x, &self.y, &self.settings)
        }
        .map_err(|e| e.to_string())?;
        let stable = c.regions.iter().filter(|r| r.rhp_count == 0);
        let cells: usize = c.regions.iter().map(|r| r.cells).sum();
        let stable_cells: usize = stable.clone().map(|r| r.cells).sum();
        let values = vec![
            count(c.curves.len()),
            count(c.regions.len()),
            count(stable.count()),
            cell(if cells > 0 {
                stable_cells as f64 / cells as f64
            } else {
                0.0
            }),
            count(c.regions.iter().map(|r| r.rhp_count).max().unwrap_or(0)),
            cell(c.w_max),
        ];
        Ok(Outcome {
            values,
            status: c.status.name().into(),
        })
    }
}

/// An H-infinity sweep's file, checked when the spec is read.
#[derive(Debug, Clone)]
pub struct HinfSweep {
    /// The file with its placeholders.
    template: crate::family::IoTemplate,
    /// The norm's settings.
    settings: analysis::hinf::HinfSettings,
}

impl HinfSweep {
    fn new(s: HinfSweepSettings, first: Vec<(String, f64)>) -> Result<Self, AnalysisError> {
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

    fn columns() -> Vec<&'static str> {
        vec![
            "norm",
            "frequency",
            "lower",
            "upper",
            "strong",
            "spectral_abscissa",
        ]
    }

    /// The norm at the point whose set parameters are `values`; an unstable system's row has
    /// empty norms (no infinite number is written) and the status `unstable`.
    fn evaluate(&self, values: Vec<(String, f64)>) -> Result<Outcome, String> {
        use analysis::hinf::{HinfStatus, hinf_norm};
        let sys = self.system(&values)?;
        let r = hinf_norm(&sys, &self.settings).map_err(|e| e.to_string())?;
        let finite = r.status != HinfStatus::Unstable;
        let keep = |x: f64| if finite { Some(x) } else { None };
        Ok(Outcome {
            values: vec![
                opt(keep(r.norm)),
                opt(r.frequency),
                opt(keep(r.lower)),
                opt(keep(r.upper)),
                opt(keep(r.strong)),
                opt(r.stability.spectral_abscissa),
            ],
            status: r.status.name().into(),
        })
    }
}

/// Per-chunk state: what the previous point passes on (continuation along the last axis).
#[derive(Debug, Default)]
pub struct State {
    neighbour: Option<((f64, f64), Neighbour)>,
}

/// A point's parameters: `POINT_PARAMETERS` order, `None` where unset.
pub type Params = [Option<f64>; 7];

fn get(p: &Params, name: &str) -> Option<f64> {
    POINT_PARAMETERS
        .iter()
        .position(|n| *n == name)
        .and_then(|i| p[i])
}

/// The first point's values (the fixed ones and each axis's first), to check a file with.
fn first_point(spec: &Spec) -> Vec<(String, f64)> {
    spec.fixed
        .iter()
        .map(|(n, v)| (n.clone(), *v))
        .chain(
            spec.axes
                .iter()
                .filter_map(|a| a.axis.first().map(|v| (a.name.clone(), v))),
        )
        .collect()
}

/// A point's set parameters with their names.
fn set_values(p: &Params) -> Vec<(String, f64)> {
    POINT_PARAMETERS
        .iter()
        .zip(p)
        .filter_map(|(n, v)| v.map(|v| (n.to_string(), v)))
        .collect()
}

fn settings<T: serde::de::DeserializeOwned>(table: &toml::Table) -> Result<T, AnalysisError> {
    toml::Value::Table(table.clone())
        .try_into()
        .map_err(|e: toml::de::Error| AnalysisError::Settings(e.message().to_string()))
}

/// The admissible map's point at `(h, zeta_bar, wd)`, continued from the chunk's previous point
/// on the same `(h, zeta_bar)` line.
fn admissible_point(
    plant: &analysis::plant::Plant,
    need: &dyn Fn(&str) -> Result<f64, String>,
    settings: &MapSettings,
    state: &mut State,
) -> Result<MapPoint, String> {
    let (h, zb, wd) = (need("h")?, need("zeta_bar")?, need("wd")?);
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

/// The admissible map's result cells of a point, in its column order.
fn admissible_cells(m: &MapPoint) -> Vec<Cell> {
    vec![
        cell(m.kd),
        cell(m.d),
        cell(m.margin_d),
        cell(m.margin_upper),
        cell(m.margin_lower),
        flag(m.theorem_applies),
        opt(m.w_hat),
        flag(m.wd_below_w_hat),
        cell(m.b1),
        cell(m.b2),
        cell(m.g1),
        cell(m.g2),
        flag(m.in_band),
        flag(m.gains_ok),
        count(m.rhp_count),
        flag(m.pair_simple),
        opt(m.pair_re),
        opt(m.decay_margin),
        cell(m.floor),
        flag(m.is_dr),
        flag(m.contradicts_theorem),
        count(m.roots_found),
        count(m.grid_nodes),
        count(m.contour_evaluations),
    ]
}

fn cell(x: f64) -> Cell {
    Cell::Number(x)
}

fn opt(x: Option<f64>) -> Cell {
    Cell::Maybe(x)
}

fn flag(b: bool) -> Cell {
    Cell::Flag(b)
}

fn count(n: usize) -> Cell {
    Cell::Count(n)
}

const DESIGN_PARAMETERS: [&str; 5] = ["m", "c", "k", "h", "wd"];

impl Analysis {
    /// The analysis of `spec`, its settings and parameters checked.
    pub fn new(spec: &Spec) -> Result<Self, AnalysisError> {
        let set: Vec<&str> = spec
            .fixed
            .keys()
            .map(String::as_str)
            .chain(spec.axes.iter().map(|a| a.name.as_str()))
            .collect();
        let name = match spec.analysis {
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
        };
        let needs: &[&'static str] = match spec.analysis {
            AnalysisKind::Admissible | AnalysisKind::SampledAdmissible => {
                &["m", "c", "k", "h", "zeta_bar", "wd"]
            }
            // the structure file says what it needs (its placeholders and [design])
            AnalysisKind::Absorption | AnalysisKind::Chart | AnalysisKind::Hinf => &[],
            AnalysisKind::Law => &["m", "c", "k", "wd"],
            _ => &DESIGN_PARAMETERS,
        };
        for n in needs {
            if !set.contains(n) {
                return Err(AnalysisError::Missing {
                    analysis: name,
                    name: n,
                });
            }
        }
        if spec.analysis == AnalysisKind::Admissible && set.contains(&"kd") {
            return Err(AnalysisError::Conflict(
                "the admissible analysis sets kd from zeta_bar: remove kd".into(),
            ));
        }
        if set.contains(&"kd") && set.contains(&"zeta_bar") {
            return Err(AnalysisError::Conflict(
                "kd and zeta_bar both set the virtual damping: give one".into(),
            ));
        }
        let t = &spec.settings;
        Ok(match spec.analysis {
            AnalysisKind::Admissible => Analysis::Admissible(settings(t)?),
            AnalysisKind::SampledAdmissible => {
                use analysis::sampled::{SampledSpec, VelocityEstimate};
                let s: SampledAdmissibleSettings = settings(t)?;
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
                Analysis::SampledAdmissible { map: s.map, spec }
            }
            AnalysisKind::Roots => {
                let s: RootsSettings = settings(t)?;
                if !(s.floor_factor.is_finite() && s.floor_factor > 0.0) {
                    return Err(AnalysisError::Settings("floor_factor must be > 0".into()));
                }
                Analysis::Roots {
                    floor_factor: s.floor_factor,
                    roots: s.roots,
                }
            }
            AnalysisKind::Sensitivity => {
                let _: Empty = settings(t)?;
                Analysis::Sensitivity
            }
            AnalysisKind::MonteCarlo => {
                let s: McSettings = settings(t)?;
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
                Analysis::MonteCarlo(mc)
            }
            AnalysisKind::Structure => {
                let s: StructureSettings = settings(t)?;
                if !(s.floor_factor.is_finite() && s.floor_factor > 0.0) {
                    return Err(AnalysisError::Settings("floor_factor must be > 0".into()));
                }
                let text = std::fs::read_to_string(&s.system)
                    .map_err(|e| AnalysisError::Settings(format!("system = {}: {e}", s.system)))?;
                Analysis::Structure {
                    path: s.system,
                    text,
                    floor_factor: s.floor_factor,
                    roots: s.roots,
                }
            }
            AnalysisKind::Absorption => {
                let s: AbsorptionSettings = settings(t)?;
                if let Some(u) = s.margin_up_to
                    && !(u.is_finite() && u > 0.0 && u <= 1e6)
                {
                    return Err(AnalysisError::Settings(format!(
                        "margin_up_to = {u}: must be in (0, 1e6] s"
                    )));
                }
                let text = std::fs::read_to_string(&s.structure).map_err(|e| {
                    AnalysisError::Settings(format!("structure = {}: {e}", s.structure))
                })?;
                Analysis::Absorption {
                    path: s.structure,
                    text,
                    branches: s.branches,
                    margin_up_to: s.margin_up_to,
                    roots: s.roots,
                }
            }
            AnalysisKind::Law => {
                let s: LawSettings = settings(t)?;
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
                Analysis::Law {
                    spec,
                    branches: s.branches,
                    roots: s.roots,
                }
            }
            AnalysisKind::Hinf => {
                Analysis::Hinf(Box::new(HinfSweep::new(settings(t)?, first_point(spec))?))
            }
            AnalysisKind::Optimise => Analysis::Optimise(Box::new(
                crate::optimise::OptimiseSweep::new(settings(t)?)
                    .map_err(AnalysisError::Settings)?,
            )),
            AnalysisKind::Chart => {
                Analysis::Chart(Box::new(ChartSweep::new(settings(t)?, first_point(spec))?))
            }
            AnalysisKind::Simulation => {
                let s: SimulationSettings = settings(t)?;
                if !(s.dt > 0.0 && s.t_on >= 0.0 && s.t_end > s.t_on) {
                    return Err(AnalysisError::Settings(
                        "need dt > 0 and 0 <= t_on < t_end".into(),
                    ));
                }
                Analysis::Simulation {
                    step_force: s.step_force,
                    t_on: s.t_on,
                    t_end: s.t_end,
                    dt: s.dt,
                }
            }
        })
    }

    /// The result columns, after the parameters and before `status`, `error`.
    pub fn columns(&self) -> Vec<String> {
        let v: Vec<&str> = match self {
            Analysis::Admissible(_) => vec![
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
            ],
            Analysis::SampledAdmissible { map, .. } => {
                let mut v = Analysis::Admissible(map.clone()).columns();
                v.extend(analysis::sampled::SampledPoint::COLUMNS.map(String::from));
                return v;
            }
            Analysis::Roots { .. } => vec![
                "kd",
                "g1",
                "g2",
                "w_hat",
                "pair_re",
                "decay_margin",
                "other_re",
                "other_im",
                "roots_found",
            ],
            Analysis::Sensitivity => {
                return ["g1", "g2", "kd"]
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
                    .collect();
            }
            Analysis::MonteCarlo(_) => vec![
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
            ],
            Analysis::Structure { .. } => vec![
                "g1",
                "g2",
                "kd",
                "spectral_abscissa",
                "rhp_count",
                "roots_found",
            ],
            Analysis::Law { .. } => vec![
                "g",
                "tau",
                "branch",
                "strongly_stable",
                "min_frequency",
                "chain_abscissa",
                "decay_margin",
            ],
            Analysis::Absorption { margin_up_to, .. } => vec![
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
                margin_up_to
                    .iter()
                    .flat_map(|_| ["tau_down", "tau_up", "margin_frequency", "margin_status"]),
            )
            .collect(),
            Analysis::Chart(_) => ChartSweep::columns(),
            Analysis::Hinf(_) => HinfSweep::columns(),
            Analysis::Optimise(_) => crate::optimise::OptimiseSweep::columns(),
            Analysis::Simulation { .. } => vec![
                "g1",
                "g2",
                "kd",
                "growth_rate",
                "frequency",
                "amplitude",
                "peaks",
            ],
        };
        v.into_iter().map(String::from).collect()
    }

    /// Evaluates one point; an `Err` is the point's recorded failure.
    pub fn evaluate(&self, p: &Params, state: &mut State) -> Result<Outcome, String> {
        let ok = |values: Vec<Cell>| Outcome {
            values,
            status: "ok".into(),
        };
        let need = |name: &str| get(p, name).ok_or_else(|| format!("{name} is not set"));
        let plant = || -> Result<Plant, String> {
            Plant::new(need("m")?, need("c")?, need("k")?).map_err(|e| e.to_string())
        };
        // a point's design input: kd given, or from zeta_bar, or the minimal one
        let design_input = |plant: &Plant| -> Result<DesignInput, String> {
            let mut input = DesignInput::new(need("h")?, need("wd")?);
            if let Some(kd) = get(p, "kd") {
                input.virtual_damping = VirtualDamping::Given(kd);
            } else if let Some(zb) = get(p, "zeta_bar") {
                let kd = plant.virtual_damping_for(zb);
                input.virtual_damping = VirtualDamping::Given(kd);
            }
            Ok(input)
        };
        let designed = || -> Result<Design, String> {
            let plant = plant()?;
            design(&plant, &design_input(&plant)?).map_err(|e| e.to_string())
        };
        match self {
            Analysis::Admissible(settings) => {
                let m = admissible_point(&plant()?, &need, settings, state)?;
                Ok(Outcome {
                    values: admissible_cells(&m),
                    status: m.status.to_string(),
                })
            }
            Analysis::SampledAdmissible { map, spec } => {
                let plant = plant()?;
                let m = admissible_point(&plant, &need, map, state)?;
                let s = if m.status.is(Verdict::Invalid) {
                    analysis::sampled::SampledPoint::invalid("not a design")
                } else {
                    let input = DesignInput {
                        h: m.h,
                        wd: m.wd,
                        virtual_damping: VirtualDamping::Given(m.kd),
                        allow_outside_theorem: true,
                    };
                    match design(&plant, &input) {
                        Ok(d) => analysis::sampled::evaluate_sampled(&d, spec),
                        Err(e) => analysis::sampled::SampledPoint::invalid(e),
                    }
                };
                let mut values = admissible_cells(&m);
                values.extend([
                    opt(s.sampled_growth_rate),
                    opt(s.sampled_frequency),
                    opt(s.sampled_decay_margin),
                    s.sampled_outside_count.map_or(opt(None), count),
                    flag(s.sampled_is_dr),
                    flag(s.compensable),
                    Cell::Text(s.sampled_status.to_string()),
                ]);
                Ok(Outcome {
                    values,
                    status: m.status.to_string(),
                })
            }
            Analysis::Roots {
                floor_factor,
                roots,
            } => {
                let d = designed()?;
                let dm = decay_margin(&d.quasipolynomial(), d.wd, -floor_factor / d.h, roots)
                    .map_err(|e| e.to_string())?;
                let other = dm.others.first();
                let values = vec![
                    cell(d.kd),
                    cell(d.g1),
                    cell(d.g2),
                    cell(d.w_hat),
                    opt(dm.designed.map(|r| r.re)),
                    opt(dm.margin),
                    opt(other.map(|r| r.re)),
                    opt(other.map(|r| r.im)),
                    count(dm.rightmost.roots.len()),
                ];
                Ok(Outcome {
                    values,
                    status: dm.rightmost.report.status.to_string(),
                })
            }
            Analysis::Structure {
                path,
                text,
                floor_factor,
                roots,
            } => {
                let d = designed()?;
                let system = substitute(text, &d).map_err(|e| format!("{path}: {e}"))?;
                let spec: analysis::model::SystemSpec = if path.ends_with(".toml") {
                    toml::from_str(&system).map_err(|e| format!("{path}: {}", e.message()))?
                } else {
                    serde_json::from_str(&system).map_err(|e| format!("{path}: {e}"))?
                };
                let tds = spec.to_tds().map_err(|e| format!("{path}: {e}"))?;
                let sp = spectrum_above(&Determinant::new(&tds), -floor_factor / d.h, roots, &[])
                    .map_err(|e| e.to_string())?;
                let values = vec![
                    cell(d.g1),
                    cell(d.g2),
                    cell(d.kd),
                    opt(sp.roots.first().map(|r| r.re)),
                    count(sp.rhp_count),
                    count(sp.roots.len()),
                ];
                Ok(Outcome {
                    values,
                    status: sp.status.to_string(),
                })
            }
            Analysis::Absorption {
                path,
                text,
                branches,
                margin_up_to,
                roots,
            } => absorption_point(p, path, text, *branches, *margin_up_to, roots),
            Analysis::Law {
                spec,
                branches,
                roots,
            } => {
                let d = design_law(&plant()?, *spec, need("wd")?, *branches, roots)
                    .map_err(|e| e.to_string())?;
                let values = vec![
                    cell(d.law.g),
                    cell(d.law.tau),
                    count(d.chosen),
                    Cell::Flag(d.strongly_stable),
                    opt(d.min_frequency),
                    opt(d.chain_abscissa),
                    opt(d.decay_margin),
                ];
                Ok(Outcome {
                    values,
                    status: d.status.name().into(),
                })
            }
            Analysis::Chart(c) => c.evaluate(set_values(p)),
            Analysis::Hinf(h) => h.evaluate(set_values(p)),
            Analysis::Optimise(o) => {
                let plant = plant()?;
                o.evaluate(&plant, design_input(&plant)?)
            }
            Analysis::Sensitivity => {
                let d = designed()?;
                let s = analysis::sensitivity::root_sensitivities(&d);
                Ok(ok([d.g1, d.g2, d.kd]
                    .into_iter()
                    .chain(s.iter().map(|r| r.d_re_per_percent))
                    .chain(s.iter().map(|r| r.d_im_per_percent))
                    .map(cell)
                    .collect()))
            }
            Analysis::MonteCarlo(settings) => {
                let d = designed()?;
                let r = monte_carlo(&d, settings).map_err(|e| e.to_string())?;
                let g = r.growth_rate;
                Ok(ok(vec![
                    cell(d.g1),
                    cell(d.g2),
                    cell(d.kd),
                    count(r.samples),
                    count(r.failed),
                    opt(g.map(|q| q.p05)),
                    opt(g.map(|q| q.p50)),
                    opt(g.map(|q| q.p95)),
                    opt(g.map(|q| q.mean)),
                    opt(g.map(|q| q.sd)),
                    opt(r.frequency.map(|q| q.p50)),
                    cell(r.probability_of_growth),
                    opt(r.decay_margin.map(|q| q.p50)),
                ]))
            }
            Analysis::Simulation {
                step_force,
                t_on,
                t_end,
                dt,
            } => {
                let d = designed()?;
                let sim = SimSettings {
                    dt: *dt,
                    stride: 1,
                    method: Method::Exponential,
                };
                let traj = simulate(
                    &sdof_experiment(&d.closed_loop(), *step_force, *t_on, *t_end),
                    &sim,
                )
                .map_err(|e| e.to_string())?;
                let x = traj.component(0);
                // the envelope after one second of settling of the faster roots
                let osc = oscillation(&traj.t, &x, (t_on + 1.0).min(*t_end), *t_end)
                    .ok_or("fewer than three peaks after the switch-on")?;
                Ok(ok(vec![
                    cell(d.g1),
                    cell(d.g2),
                    cell(d.kd),
                    cell(osc.growth_rate),
                    cell(osc.omega),
                    cell(osc.amplitude),
                    count(osc.peaks),
                ]))
            }
        }
    }
}

/// One point of the `absorption` analysis: the structure file with the point's values, the
/// design at `w = wd` (or the file's `w`), its chosen branch and the target's residual ratio.
fn absorption_point(
    p: &Params,
    path: &str,
    text: &str,
    branches: Option<usize>,
    margin_up_to: Option<f64>,
    roots: &RootSettings,
) -> Result<Outcome, String> {
    use analysis::absorption::{StructureFile, design_structure};
    let values: Vec<(&str, f64)> = POINT_PARAMETERS
        .iter()
        .zip(p)
        .filter_map(|(n, v)| v.map(|v| (*n, v)))
        .collect();
    let filled = substitute_values(text, &values).map_err(|e| format!("{path}: {e}"))?;
    let file: StructureFile = if path.ends_with(".json") {
        serde_json::from_str(&filled).map_err(|e| format!("{path}: {e}"))?
    } else {
        toml::from_str(&filled).map_err(|e| format!("{path}: {}", e.message()))?
    };
    let st = file.structure.build().map_err(|e| format!("{path}: {e}"))?;
    let spec = file.design;
    let w = get(p, "wd")
        .or(spec.w)
        .ok_or_else(|| format!("{path}: no frequency (a wd axis or [design] w)"))?;
    let law = spec
        .law_choice(&st, None, get(p, "h"), get(p, "kd"), branches)
        .map_err(|e| format!("{path}: {e}"))?;
    let d = design_structure(&st, w, law, spec.amplitude.unwrap_or(1.0), roots)
        .map_err(|e| e.to_string())?;
    let b = d.design();
    let ratio = d.residual_amplitudes[d.target] / d.passive_amplitudes[d.target];
    let mut values = vec![
        cell(w),
        opt(b.g),
        cell(b.tau),
        opt(b.g1),
        opt(b.g2),
        opt(b.kd),
        count(d.chosen),
        count(usize::from(b.stable)),
        opt(d.spectral_abscissa),
        opt(d.decay_margin),
        cell(ratio),
    ];
    if let Some(up_to) = margin_up_to {
        values.extend(delay_margins(&st, b, up_to, roots)?);
    }
    Ok(Outcome {
        values,
        status: d.status.name().into(),
    })
}

/// How far the chosen branch's delay can move down and up with every root kept in the open
/// left half-plane (empty: stable to 0, or to `up_to`), the frequency of the pair lost above,
/// and the margin's status (`drtk margin` along `tau` from 0 to `up_to`).
fn delay_margins(
    st: &analysis::absorption::MdofStructure,
    b: &analysis::absorption::Branch,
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
        opt(down),
        opt(up),
        opt(if stable { m.margin_frequency } else { None }),
        Cell::Text(status.into()),
    ])
}
