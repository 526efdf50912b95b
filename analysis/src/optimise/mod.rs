//! Design by optimisation: the spectral abscissa or the decay margin of a family of systems
//! minimised over named parameters in a box, every accepted iterate's value from a verified
//! spectrum (`docs/theory.md` section 18).
//!
//! At a minimum of the spectral abscissa several roots usually share the largest real part,
//! so the objective is not differentiable there and plain BFGS stalls. Each start runs BFGS
//! with a weak Wolfe line search (which makes progress on non-smooth functions, Lewis and
//! Overton), then gradient sampling with shrinking radii (Burke, Lewis and Overton), whose
//! shortest convex combination of nearby gradients both gives the descent direction and
//! measures stationarity. Starts run in parallel; each draws from its own random stream of the
//! seed, so the result does not depend on the thread count.

mod controller;
mod design;
mod hull;
mod objective;
mod scaled;
mod search;

pub use controller::{
    Controller, ControllerError, ControllerOptimum, MAX_ORDER, optimise_controller,
};
pub use design::{
    DesignBox, DesignFamily, DesignOptimum, DesignPoint, design_box, free_choices, optimise_design,
};
pub use hull::minimum_norm;
pub use objective::{
    Constraint, DecayMarginObjective, Evaluation, HinfObjective, Objective, Rejection,
    SpectralAbscissa,
};

use crate::check::{ParameterError, Short, at_most, finite};
use crate::roots::Root;
use rayon::prelude::*;
use scaled::Scaled;
use search::Search;
use serde::{Deserialize, Serialize};

/// One optimised parameter: its name, range and optional start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// The name (a placeholder of the file, `h`, `kd`).
    pub name: String,
    /// Lower end of its range.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// The first start's value (default: the middle of the range).
    pub start: Option<f64>,
}

impl Parameter {
    /// A parameter over `[lo, hi]` starting at `start`.
    pub fn new(name: &str, lo: f64, hi: f64, start: Option<f64>) -> Self {
        Self {
            name: name.into(),
            lo,
            hi,
            start,
        }
    }

    /// Finite `lo < hi`, the start inside.
    pub fn validate(&self) -> Result<(), OptimiseError> {
        finite("lo", self.lo)?;
        finite("hi", self.hi)?;
        if self.lo.partial_cmp(&self.hi) != Some(std::cmp::Ordering::Less) {
            return Err(OptimiseError::EmptyRange {
                name: self.name.clone(),
                lo: self.lo,
                hi: self.hi,
            });
        }
        if let Some(s) = self.start {
            finite("start", s)?;
            if s < self.lo || s > self.hi {
                return Err(OptimiseError::StartOutside {
                    name: self.name.clone(),
                    start: s,
                    lo: self.lo,
                    hi: self.hi,
                });
            }
        }
        Ok(())
    }
}

/// Settings of [`optimise`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OptimiseSettings {
    /// Starts: the given point (or the box's middle), then random points of the box.
    pub starts: usize,
    /// Seed of the random starts and samples: start `i` draws from stream `i`.
    pub seed: u64,
    /// BFGS iterations per start, and gradient-sampling iterations per radius.
    pub max_iterations: usize,
    /// Objective evaluations per start (each a certified spectrum).
    pub max_evaluations: usize,
    /// Stationarity tolerance: a start has converged when the shortest convex combination of
    /// the gradients sampled within the last radius is at most this long (objective units per
    /// unit of the scaled coordinates, each parameter's range being about 2).
    pub tolerance: f64,
    /// The first and last sampling radius, in the scaled coordinates (radians of the map
    /// `x = lo + (hi - lo)(1 + sin y) / 2`: about a fraction of each range).
    pub radii: [f64; 2],
    /// Roots within this of the optimum's real part (relative to `max(1, |value|)`) are
    /// reported as active.
    pub active: f64,
}

impl Default for OptimiseSettings {
    fn default() -> Self {
        Self {
            starts: 4,
            seed: 1,
            max_iterations: 200,
            max_evaluations: 4000,
            tolerance: 1e-6,
            radii: [1e-2, 1e-6],
            active: 1e-5,
        }
    }
}

/// The floor every spectrum is searched down to, `sigma_min`: finite and negative, in `[-1e9,
/// 0)` (the root regions' bound).
pub fn check_floor(sigma_min: f64) -> Result<f64, ParameterError> {
    let name = "sigma_min";
    finite(name, sigma_min)?;
    if sigma_min >= 0.0 {
        return Err(ParameterError::NotNegative {
            name,
            value: sigma_min,
        });
    }
    if sigma_min < -1e9 {
        return Err(ParameterError::OutOfRange {
            name,
            value: sigma_min,
            lo: -1e9,
            hi: 0.0,
        });
    }
    Ok(sigma_min)
}

/// Most starts of one optimisation.
pub const MAX_STARTS: usize = 1024;
/// Most evaluations of one start.
pub const MAX_EVALUATIONS: usize = 1_000_000;
/// Most parameters.
pub const MAX_PARAMETERS: usize = 64;

impl OptimiseSettings {
    /// `starts` in `[1, 1024]`, iterations in `[1, 1e5]`, evaluations in `[1, 1e6]`, a
    /// positive tolerance, radii `0 < last <= first <= 1`, `active` in `[0, 1]`.
    pub fn validate(&self) -> Result<(), OptimiseError> {
        at_least_one("starts", self.starts)?;
        at_most(
            "starts",
            self.starts,
            MAX_STARTS,
            "run more seeds as a sweep",
        )?;
        at_least_one("max_iterations", self.max_iterations)?;
        at_most("max_iterations", self.max_iterations, 100_000, "iterations")?;
        at_least_one("max_evaluations", self.max_evaluations)?;
        at_most(
            "max_evaluations",
            self.max_evaluations,
            MAX_EVALUATIONS,
            "each evaluation is a certified spectrum",
        )?;
        positive_below("tolerance", self.tolerance, 1.0)?;
        positive_below("radii[0]", self.radii[0], 1.0)?;
        positive_below("radii[1]", self.radii[1], self.radii[0])?;
        finite("active", self.active)?;
        if !(0.0..=1.0).contains(&self.active) {
            return Err(ParameterError::OutOfRange {
                name: "active",
                value: self.active,
                lo: 0.0,
                hi: 1.0,
            }
            .into());
        }
        Ok(())
    }
}

fn at_least_one(what: &'static str, v: usize) -> Result<(), OptimiseError> {
    if v == 0 {
        return Err(ParameterError::OutOfRange {
            name: what,
            value: 0.0,
            lo: 1.0,
            hi: f64::INFINITY,
        }
        .into());
    }
    Ok(())
}

fn positive_below(name: &'static str, v: f64, hi: f64) -> Result<(), OptimiseError> {
    finite(name, v)?;
    if !(v > 0.0 && v <= hi) {
        return Err(ParameterError::OutOfRange {
            name,
            value: v,
            lo: 0.0,
            hi,
        }
        .into());
    }
    Ok(())
}

/// Errors of [`optimise`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimiseError {
    /// A setting out of range.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// No parameters, or more than [`MAX_PARAMETERS`], or two with one name.
    #[error("parameters: {0}")]
    Parameters(String),
    /// A parameter range with `lo >= hi`.
    #[error("{name}: the range [{lo}, {hi}] is empty (lo must be below hi)", lo = Short(*lo), hi = Short(*hi))]
    EmptyRange {
        /// The parameter.
        name: String,
        /// Its lower end.
        lo: f64,
        /// Its upper end.
        hi: f64,
    },
    /// A start outside its parameter's range.
    #[error("{name}: the start {start} is outside [{lo}, {hi}]", start = Short(*start), lo = Short(*lo), hi = Short(*hi))]
    StartOutside {
        /// The parameter.
        name: String,
        /// The start.
        start: f64,
        /// Its range's lower end.
        lo: f64,
        /// Its upper end.
        hi: f64,
    },
    /// A controller that cannot close the plant, or a parameter that is not its entry.
    #[error(transparent)]
    Controller(#[from] controller::ControllerError),
    /// No start could be evaluated (each start's last rejection).
    #[error("no start has a certified objective: {0}")]
    NoFeasibleStart(String),
    /// Stopped by [`crate::interrupt::request`].
    #[error("interrupted")]
    Interrupted,
}

/// The phase an iterate was accepted in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// The start.
    Start,
    /// A BFGS step.
    Bfgs,
    /// A gradient-sampling step.
    Sampling,
}

/// One accepted iterate (the iteration history).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Iterate {
    /// The start it belongs to.
    pub start: usize,
    /// Its index within the start.
    pub iteration: usize,
    /// How it was reached.
    pub phase: Phase,
    /// The objective (certified).
    pub value: f64,
    /// The parameters.
    pub parameters: Vec<f64>,
    /// Evaluations spent by this start so far.
    pub evaluations: usize,
    /// The sampling radius (gradient sampling only).
    pub radius: Option<f64>,
}

/// How one start ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartStatus {
    /// Stationary to the tolerance at the last sampling radius.
    Converged,
    /// The evaluation budget ran out first.
    EvaluationLimit,
    /// The iterations at some radius ran out, or no sample could be evaluated.
    NotConverged,
    /// No point of the start could be evaluated.
    Infeasible,
}

impl StartStatus {
    /// The status as a record field.
    pub fn name(self) -> &'static str {
        match self {
            StartStatus::Converged => "converged",
            StartStatus::EvaluationLimit => "evaluation_limit",
            StartStatus::NotConverged => "not_converged",
            StartStatus::Infeasible => "infeasible",
        }
    }
}

/// One start's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartResult {
    /// The start's index (0: the given point).
    pub index: usize,
    /// Where it started (`None` when no point was accepted).
    pub start: Option<Vec<f64>>,
    /// Where it ended.
    pub parameters: Option<Vec<f64>>,
    /// The objective there (certified).
    pub value: Option<f64>,
    /// How it ended.
    pub status: StartStatus,
    /// The last stationarity measure (length of the shortest sampled convex combination).
    pub stationarity: Option<f64>,
    /// The last sampling radius.
    pub radius: Option<f64>,
    /// Accepted iterates.
    pub iterations: usize,
    /// Evaluations (each a certified spectrum or a rejection).
    pub evaluations: usize,
    /// Evaluations rejected (infeasible, not verified, no gradient).
    pub rejected: usize,
    /// Why the start itself was rejected, for an infeasible start.
    pub rejection: Option<Rejection>,
}

/// Whether the best start converged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OptimumStatus {
    /// The best start is stationary to the tolerance at the last radius; its value is from a
    /// verified spectrum.
    Converged,
    /// The best start stopped at a limit; its value is still certified, its optimality is not.
    NotConverged,
}

impl OptimumStatus {
    /// The status as a record field.
    pub fn name(self) -> &'static str {
        match self {
            OptimumStatus::Converged => "converged",
            OptimumStatus::NotConverged => "not_converged",
        }
    }
}

/// The result of [`optimise`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Optimum {
    /// Whether the best start converged.
    pub status: OptimumStatus,
    /// The parameters' names.
    pub names: Vec<String>,
    /// The best parameters found.
    pub parameters: Vec<f64>,
    /// Which of them sit on a bound of their range (within `1e-6` of its width): the optimum
    /// of the box, not a stationary point of the objective, in those coordinates.
    pub at_bound: Vec<bool>,
    /// The objective there, from a verified spectrum.
    pub value: f64,
    /// The roots within `active` of the value (conjugates not repeated).
    pub active: Vec<Root>,
    /// The certified evaluation at the optimum (its spectrum above the floor).
    pub evaluation: Evaluation,
    /// The start the optimum came from.
    pub best_start: usize,
    /// Every start's outcome, in order.
    pub starts: Vec<StartResult>,
    /// Every accepted iterate of every start, in start order.
    pub history: Vec<Iterate>,
}

/// The spectral abscissa of `family` or, with `wd`, its decay margin around `+-i wd` (the
/// family keeping that pair), minimised over `parameters`: every spectrum verified down to at
/// most `sigma_min` ([`check_floor`]) and computed serially, the starts being the parallel work.
pub fn optimise_spectrum<F: crate::chart::Family>(
    family: &F,
    parameters: &[Parameter],
    wd: Option<f64>,
    settings: &OptimiseSettings,
    sigma_min: f64,
) -> Result<Optimum, OptimiseError> {
    check_floor(sigma_min)?;
    let spans = parameters.iter().map(|p| p.hi - p.lo).collect();
    let roots = crate::roots::RootSettings {
        parallel: false,
        ..crate::roots::RootSettings::default()
    };
    match wd {
        Some(wd) => {
            crate::check::within("wd", wd, crate::check::FREQUENCY)?;
            let objective = DecayMarginObjective {
                family,
                wd,
                spans,
                roots,
                sigma_min,
                constraint: None,
            };
            optimise(&objective, parameters, settings)
        }
        None => {
            let objective = SpectralAbscissa {
                family,
                spans,
                roots,
                sigma_min,
                constraint: None,
            };
            optimise(&objective, parameters, settings)
        }
    }
}

/// Minimises `objective` over the box of `parameters` from `settings.starts` starts (the first
/// at the given start values, or the box's middle; the others uniformly random, each redrawn
/// until the objective accepts it), in parallel. The lowest certified value wins (then the
/// lowest index); the status says whether that start converged. Errors: invalid parameters or settings, or no
/// start with a certified objective.
pub fn optimise<O: Objective + ?Sized>(
    objective: &O,
    parameters: &[Parameter],
    settings: &OptimiseSettings,
) -> Result<Optimum, OptimiseError> {
    settings.validate()?;
    if parameters.is_empty() || parameters.len() > MAX_PARAMETERS {
        return Err(OptimiseError::Parameters(format!(
            "{} given: must be 1 to {MAX_PARAMETERS}",
            parameters.len()
        )));
    }
    for (i, p) in parameters.iter().enumerate() {
        p.validate()?;
        if parameters[..i].iter().any(|q| q.name == p.name) {
            return Err(OptimiseError::Parameters(format!(
                "{} is named twice",
                p.name
            )));
        }
    }
    let scaled = Scaled {
        lo: parameters.iter().map(|p| p.lo).collect(),
        hi: parameters.iter().map(|p| p.hi).collect(),
    };
    let first: Vec<f64> = parameters
        .iter()
        .map(|p| p.start.unwrap_or(0.5 * (p.lo + p.hi)))
        .collect();
    let runs: Vec<(StartResult, Option<search::Ended>, Vec<Iterate>)> = (0..settings.starts)
        .into_par_iter()
        .map(|index| {
            let mut search = Search::new(objective, &scaled, settings, index);
            let start = if index == 0 {
                search.evaluate(&scaled.coordinates_of(&first))
            } else {
                search.random_start()
            };
            match start {
                Err(why) => (
                    StartResult {
                        index,
                        start: None,
                        parameters: None,
                        value: None,
                        status: StartStatus::Infeasible,
                        stationarity: None,
                        radius: None,
                        iterations: 0,
                        evaluations: search.evaluations,
                        rejected: search.rejected,
                        rejection: Some(why),
                    },
                    None,
                    Vec::new(),
                ),
                Ok(point) => {
                    let from = point.x.clone();
                    let after = search.bfgs(point);
                    let ended = search.sample(after);
                    let result = StartResult {
                        index,
                        start: Some(from),
                        parameters: Some(ended.best.x.clone()),
                        value: Some(ended.best.value),
                        status: ended.status,
                        stationarity: ended.stationarity,
                        radius: ended.radius,
                        iterations: search.history.len(),
                        evaluations: search.evaluations,
                        rejected: search.rejected,
                        rejection: None,
                    };
                    let history = std::mem::take(&mut search.history);
                    (result, Some(ended), history)
                }
            }
        })
        .collect();
    let best = runs
        .iter()
        .filter_map(|(r, e, _)| e.as_ref().map(|e| (r, e)))
        .min_by(|(ra, ea), (rb, eb)| {
            ea.best
                .value
                .total_cmp(&eb.best.value)
                .then(ra.index.cmp(&rb.index))
        });
    if crate::interrupt::requested() {
        return Err(OptimiseError::Interrupted);
    }
    let Some((best_result, ended)) = best else {
        let why: Vec<String> = runs
            .iter()
            .filter_map(|(r, _, _)| {
                r.rejection
                    .as_ref()
                    .map(|e| format!("start {} (from 1): {e}", r.index + 1))
            })
            .collect();
        return Err(OptimiseError::NoFeasibleStart(why.join("; ")));
    };
    let value = ended.best.value;
    let tol = settings.active * value.abs().max(1.0);
    let active = ended
        .best
        .evaluation
        .roots
        .iter()
        .filter(|r| r.re >= value - tol && !r.conjugate)
        .copied()
        .collect();
    Ok(Optimum {
        status: if best_result.status == StartStatus::Converged {
            OptimumStatus::Converged
        } else {
            OptimumStatus::NotConverged
        },
        names: parameters.iter().map(|p| p.name.clone()).collect(),
        at_bound: ended
            .best
            .x
            .iter()
            .zip(parameters)
            .map(|(&x, p)| {
                let tol = 1e-6 * (p.hi - p.lo);
                x <= p.lo + tol || x >= p.hi - tol
            })
            .collect(),
        parameters: ended.best.x.clone(),
        value,
        active,
        evaluation: ended.best.evaluation.clone(),
        best_start: best_result.index,
        starts: runs.iter().map(|(r, _, _)| r.clone()).collect(),
        history: runs.into_iter().flat_map(|(_, _, h)| h).collect(),
    })
}
