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

//!
//! One file per analysis, each a type that reads its `[settings]` once (`new`) and implements
//! [`PointAnalysis`]; [`Analysis`] is the spec's analysis behind that trait.

mod absorption;
mod admissible;
mod chart;
mod hinf;
mod law;
mod monte_carlo;
mod optimise;
mod roots;
mod sensitivity;
mod simulation;
mod structure;

pub use crate::cell::{Cell, Outcome, write_number};
pub use crate::point::Point;
pub use absorption::Absorption;
pub use admissible::{Admissible, SampledAdmissible};
pub use chart::ChartSweep;
pub use hinf::HinfSweep;
pub use law::Law;
pub use monte_carlo::MonteCarlo;
pub use optimise::OptimiseSweep;
pub use roots::Roots;
pub use sensitivity::Sensitivity;
pub use simulation::Simulation;
pub use structure::Structure;

use crate::spec::{AnalysisKind, Spec};
use analysis::admissible::Neighbour;
use analysis::roots::RootSettings;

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

/// One analysis of a sweep: its result columns and the evaluation of a point.
pub trait PointAnalysis: std::fmt::Debug + Send + Sync {
    /// The result columns, after the parameters and before `status`, `error`.
    fn columns(&self) -> Vec<String>;

    /// Evaluates one point (the chunk's `state` carries what the previous point passes on);
    /// an `Err` is the point's recorded failure.
    fn evaluate(&self, point: &Point, state: &mut State) -> Result<Outcome, String>;
}

/// Per-chunk state: what the previous point passes on (continuation along the last axis).
#[derive(Debug, Default)]
pub struct State {
    neighbour: Option<((f64, f64), Neighbour)>,
}

/// A spec's analysis with its settings, ready to evaluate points.
#[derive(Debug)]
pub struct Analysis(Box<dyn PointAnalysis>);

/// The parameters the design-based analyses need.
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
        let kind = spec.analysis;
        let needs: &[&'static str] = match kind {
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
                    analysis: kind.name(),
                    name: n,
                });
            }
        }
        if kind == AnalysisKind::Admissible && set.contains(&"kd") {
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
        let inner: Box<dyn PointAnalysis> = match kind {
            AnalysisKind::Admissible => Box::new(Admissible::new(t)?),
            AnalysisKind::SampledAdmissible => Box::new(SampledAdmissible::new(t)?),
            AnalysisKind::Roots => Box::new(Roots::new(t)?),
            AnalysisKind::Sensitivity => Box::new(Sensitivity::new(t)?),
            AnalysisKind::MonteCarlo => Box::new(MonteCarlo::new(t)?),
            AnalysisKind::Structure => Box::new(Structure::new(t)?),
            AnalysisKind::Absorption => Box::new(Absorption::new(t)?),
            AnalysisKind::Law => Box::new(Law::new(t)?),
            AnalysisKind::Hinf => Box::new(HinfSweep::new(t, first_point(spec))?),
            AnalysisKind::Optimise => Box::new(OptimiseSweep::new(t)?),
            AnalysisKind::Chart => Box::new(ChartSweep::new(t, first_point(spec))?),
            AnalysisKind::Simulation => Box::new(Simulation::new(t)?),
        };
        Ok(Self(inner))
    }

    /// The result columns, after the parameters and before `status`, `error`.
    pub fn columns(&self) -> Vec<String> {
        self.0.columns()
    }

    /// Evaluates one point; an `Err` is the point's recorded failure.
    pub fn evaluate(&self, point: &Point, state: &mut State) -> Result<Outcome, String> {
        self.0.evaluate(point, state)
    }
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

/// A point's set parameters with their names, for the files whose placeholders they fill.
fn named(p: &Point) -> Vec<(String, f64)> {
    p.values()
        .into_iter()
        .map(|(n, v)| (n.to_string(), v))
        .collect()
}

/// The spec's `[settings]` as an analysis's settings type (unknown fields refused).
fn settings<T: serde::de::DeserializeOwned>(table: &toml::Table) -> Result<T, AnalysisError> {
    toml::Value::Table(table.clone())
        .try_into()
        .map_err(|e: toml::de::Error| AnalysisError::Settings(e.message().to_string()))
}

/// A floor factor: the spectrum is certified above `-floor_factor / h`.
fn check_floor_factor(f: f64) -> Result<(), AnalysisError> {
    if f.is_finite() && f > 0.0 {
        Ok(())
    } else {
        Err(AnalysisError::Settings("floor_factor must be > 0".into()))
    }
}

fn five() -> f64 {
    5.0
}

/// The root finder on the calling thread: a sweep parallelises over points, not inside one.
fn sequential() -> RootSettings {
    RootSettings {
        parallel: false,
        ..RootSettings::default()
    }
}
