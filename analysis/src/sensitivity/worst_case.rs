//! The worst case over a box of parameter errors.

use super::{
    Reference, Response, check_parameters, nominal, response, root_gradient, root_near, with_errors,
};
use crate::design::Design;
use crate::parameter::Parameter;
use crate::roots::RootSettings;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Settings of [`worst_case`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorstCaseSettings {
    /// The box: each named parameter's error lies in `[-percent, +percent]` %.
    pub bounds: Vec<(Parameter, f64)>,
    /// How many of the worst vertices start a local optimisation (default 3).
    pub starts: usize,
    /// Iterations of each local optimisation (default 100).
    pub max_iterations: usize,
    /// Root-finder settings.
    pub roots: RootSettings,
}

impl WorstCaseSettings {
    /// Checks the settings before any root is computed: the parameters loop parameters listed
    /// once, percentages finite in `[0, 1e3]`, `starts` in `[1, 1000]`, `max_iterations` in
    /// `[1, 1e4]` (each iteration re-solves the root), and the root settings. [`worst_case`]
    /// calls it.
    pub fn validate(&self) -> Result<(), super::SensitivityError> {
        use crate::check::{ParameterError, Range, at_most, within};
        check_parameters(self.bounds.iter().map(|(n, _)| *n))?;
        for (_, w) in &self.bounds {
            within("percent", *w, Range { lo: 0.0, hi: 1e3 })?;
        }
        for (name, value, limit) in [
            ("starts", self.starts, 1000),
            ("max_iterations", self.max_iterations, 10_000),
        ] {
            if value == 0 {
                return Err(ParameterError::NotPositive { name, value: 0.0 }.into());
            }
            at_most(name, value, limit, "each one re-solves the designed root")?;
        }
        self.roots.validate()?;
        Ok(())
    }

    /// The box `bounds` with 3 starts of at most 100 iterations, default root settings.
    pub fn new(bounds: Vec<(Parameter, f64)>) -> Self {
        Self {
            bounds,
            starts: 3,
            max_iterations: 100,
            roots: RootSettings::default(),
        }
    }
}

/// The worst point found for one objective.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Extreme {
    /// The errors, %, in the order of the box.
    pub errors: Vec<(Parameter, f64)>,
    /// The objective's value there: growth rate (1/s) or `|frequency - wd|` (rad/s).
    pub value: f64,
    /// Growth rate of the designed pair's root there, 1/s.
    pub growth_rate: f64,
    /// Its frequency, rad/s.
    pub frequency: f64,
    /// Whether the point is a vertex of the box (every error at a bound).
    pub at_vertex: bool,
    /// Local-optimisation steps taken from the best vertex start.
    pub iterations: usize,
    /// The first-order estimate of the objective's maximum over the box,
    /// `sum_p |d(obj)/dp| |delta_p|` at the nominal design.
    pub linear_estimate: f64,
    /// The full spectrum there (decay margin, stability, status).
    pub response: Option<Response>,
}

/// The worst cases over a box of errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorstCase {
    /// The largest growth rate.
    pub growth: Extreme,
    /// The largest frequency shift.
    pub frequency_shift: Extreme,
    /// Vertices checked (`2^n` for `n` parameters).
    pub vertices: usize,
    /// Vertices where no root near `i wd` could be verified.
    pub failed_vertices: usize,
}

#[derive(Clone, Copy)]
enum Objective {
    Growth,
    FrequencyShift,
}

impl Objective {
    fn value(self, s: Complex64, wd: f64) -> f64 {
        match self {
            Self::Growth => s.re,
            Self::FrequencyShift => (s.im - wd).abs(),
        }
    }

    fn derivative(self, ds: Complex64, s: Complex64, wd: f64) -> f64 {
        match self {
            Self::Growth => ds.re,
            Self::FrequencyShift => (s.im - wd).signum() * ds.im,
        }
    }
}

/// The worst growth rate and frequency shift of the designed pair over a box of errors (gains
/// of the nominal design): every vertex of the box is checked (certified root near `i wd`),
/// then projected-gradient ascent (exact gradients [`root_gradient`], step halving from a full
/// box width down to `2^-30`) starts from the `starts` worst vertices and keeps the best point.
/// A near-linear response has its maximum at a vertex; the ascent confirms it or finds a better
/// interior or edge point.
pub fn worst_case(
    design: &Design,
    settings: &WorstCaseSettings,
) -> Result<WorstCase, super::SensitivityError> {
    settings.validate()?;
    let n = settings.bounds.len();
    let names: Vec<Parameter> = settings.bounds.iter().map(|(n, _)| *n).collect();
    let widths: Vec<f64> = settings.bounds.iter().map(|(_, w)| *w).collect();
    let wd = design.wd;
    // the loop and its root at u in [-1, 1]^n (errors u_i w_i %)
    let perturbed = |u: &[f64]| {
        with_errors(
            design,
            names
                .iter()
                .zip(u)
                .zip(&widths)
                .map(|((&n, &u), &w)| (n, u * w)),
        )
    };
    let root_at = |u: &[f64]| -> Option<Complex64> {
        let (plant, law) = perturbed(u);
        root_near(&plant, &law, wd, &settings.roots).ok().flatten()
    };
    let vertices: Vec<(Vec<f64>, Option<Complex64>)> = {
        use rayon::prelude::*;
        (0..1usize << n)
            .into_par_iter()
            .map(|bits| {
                let u: Vec<f64> = (0..n)
                    .map(|i| if bits >> i & 1 == 1 { 1.0 } else { -1.0 })
                    .collect();
                let s = root_at(&u);
                (u, s)
            })
            .collect()
    };
    let failed_vertices = vertices.iter().filter(|v| v.1.is_none()).count();
    let reference = Reference::of(design, &settings.roots)?;
    let nominal_grad = root_gradient(&design.plant, &design.law(), Complex64::new(0.0, wd));
    let index: Vec<usize> = names.iter().filter_map(|n| n.loop_index()).collect();
    let extreme = |obj: Objective| -> Result<Extreme, super::SensitivityError> {
        let mut ranked: Vec<(f64, &Vec<f64>, Complex64)> = vertices
            .iter()
            .filter_map(|(u, s)| s.map(|s| (obj.value(s, wd), u, s)))
            .collect();
        ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut best: Option<(f64, Vec<f64>, Complex64, usize)> = None;
        for &(v0, u0, s0) in ranked.iter().take(settings.starts.max(1)) {
            let (mut v, mut u, mut s) = (v0, u0.clone(), s0);
            let mut iterations = 0;
            while iterations < settings.max_iterations {
                let (plant, law) = perturbed(&u);
                let grad = root_gradient(&plant, &law, s);
                let g: Vec<f64> = (0..n)
                    .map(|i| {
                        obj.derivative(grad[index[i]], s, wd)
                            * nominal(design, names[i])
                            * widths[i]
                            / 100.0
                    })
                    .collect();
                let gmax = g.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                if gmax == 0.0 || !gmax.is_finite() {
                    break;
                }
                let mut t = 2.0;
                let mut improved = None;
                while t > 2f64.powi(-30) {
                    let trial: Vec<f64> = u
                        .iter()
                        .zip(&g)
                        .map(|(ui, gi)| (ui + t * gi / gmax).clamp(-1.0, 1.0))
                        .collect();
                    if trial == u {
                        break; // every coordinate pushes against its bound: a KKT point
                    }
                    if let Some(st) = root_at(&trial) {
                        let vt = obj.value(st, wd);
                        if vt > v {
                            improved = Some((vt, trial, st));
                            break;
                        }
                    }
                    t *= 0.5;
                }
                let Some((vt, ut, st)) = improved else { break };
                (v, u, s) = (vt, ut, st);
                iterations += 1;
            }
            if best.as_ref().is_none_or(|b| v > b.0) {
                best = Some((v, u, s, iterations));
            }
        }
        let linear_estimate = (0..n)
            .map(|i| {
                let ds = nominal_grad[index[i]];
                let d = match obj {
                    Objective::Growth => ds.re,
                    Objective::FrequencyShift => ds.im,
                };
                (d * nominal(design, names[i]) * widths[i] / 100.0).abs()
            })
            .sum();
        let Some((value, u, s, iterations)) = best else {
            return Err(super::SensitivityError::NominalUnverified {
                status: "no vertex of the box has a verified root near i wd".into(),
            });
        };
        let (plant, law) = perturbed(&u);
        Ok(Extreme {
            errors: names
                .iter()
                .zip(&u)
                .zip(&widths)
                .map(|((n, u), w)| (*n, u * w))
                .collect(),
            value,
            growth_rate: s.re,
            frequency: s.im,
            // clamping puts a coordinate at its bound exactly
            at_vertex: u.iter().all(|x| x.abs() >= 1.0),
            iterations,
            linear_estimate,
            response: response(&plant, &law, &reference, &settings.roots)?,
        })
    };
    Ok(WorstCase {
        growth: extreme(Objective::Growth)?,
        frequency_shift: extreme(Objective::FrequencyShift)?,
        vertices: vertices.len(),
        failed_vertices,
    })
}
