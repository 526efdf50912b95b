//! The `optimise` analysis: at each point's plant and frequency, the paper's DR with the
//! largest decay margin over its free choices `(h, kd)` (`drtk design --optimise`,
//! `docs/theory.md` 18.3), beside the nominal design the point's `h` and `kd` (or `zeta_bar`,
//! or the minimal `kd`) give. Many plants, frequencies or seeds on a cluster.

use super::{AnalysisError, PointAnalysis, State};
use crate::cell::{Cell, Outcome};
use crate::point::Point;
use analysis::design::{DesignInput, design};
use analysis::optimise::{DesignBox, OptimiseSettings, design_box, free_choices, optimise_design};
use analysis::plant::Plant;
use serde::Deserialize;

/// The spec's `[settings]` of an `optimise` sweep.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct OptimiseSweepSettings {
    /// The free choices, `"h"` and/or `"kd"` (default both).
    #[serde(default = "both")]
    free: Vec<String>,
    /// `[lo, hi]` of `h` instead of the plant's design box.
    h_range: Option<[f64; 2]>,
    /// `[lo, hi]` of `kd` instead of the plant's design box.
    kd_range: Option<[f64; 2]>,
    #[serde(default = "default_starts")]
    starts: usize,
    #[serde(default = "default_seed")]
    seed: u64,
    #[serde(default = "default_evaluations")]
    max_evaluations: usize,
    /// The lowest floor of each spectrum.
    #[serde(default = "default_sigma_min")]
    sigma_min: f64,
}

fn both() -> Vec<String> {
    vec!["h".into(), "kd".into()]
}

fn default_starts() -> usize {
    OptimiseSettings::default().starts
}

fn default_seed() -> u64 {
    OptimiseSettings::default().seed
}

fn default_evaluations() -> usize {
    OptimiseSettings::default().max_evaluations
}

fn default_sigma_min() -> f64 {
    -1e5
}

/// See [`crate::spec::AnalysisKind::Optimise`]: the settings, checked when the spec is read.
#[derive(Debug, Clone)]
pub struct OptimiseSweep {
    free: [bool; 2],
    h_range: Option<[f64; 2]>,
    kd_range: Option<[f64; 2]>,
    settings: OptimiseSettings,
    sigma_min: f64,
}

impl OptimiseSweep {
    /// From the spec's `[settings]`: `free` (`h` and/or `kd`), `h_range`, `kd_range`,
    /// `starts`, `seed`, `max_evaluations` and `sigma_min`.
    pub fn new(table: &toml::Table) -> Result<Self, AnalysisError> {
        Self::from_settings(super::settings(table)?).map_err(AnalysisError::Settings)
    }

    fn from_settings(s: OptimiseSweepSettings) -> Result<Self, String> {
        let free = free_choices(&s.free).map_err(|e| format!("free = {e}"))?;
        for (name, r) in [("h_range", s.h_range), ("kd_range", s.kd_range)] {
            if let Some([lo, hi]) = r
                && !(lo.is_finite() && hi.is_finite() && lo < hi)
            {
                return Err(format!("{name} = [{lo}, {hi}]: need finite lo < hi"));
            }
        }
        let settings = OptimiseSettings {
            starts: s.starts,
            seed: s.seed,
            max_evaluations: s.max_evaluations,
            ..OptimiseSettings::default()
        };
        settings.validate().map_err(|e| e.to_string())?;
        analysis::optimise::check_floor(s.sigma_min).map_err(|e| e.to_string())?;
        Ok(Self {
            free,
            h_range: s.h_range,
            kd_range: s.kd_range,
            settings,
            sigma_min: s.sigma_min,
        })
    }

    /// The optimum at the plant `plant` and frequency `wd` from the nominal `input`; the
    /// record's status is the search's (`converged` or `not_converged`, its value certified
    /// either way).
    fn optimum(&self, plant: &Plant, input: DesignInput) -> Result<Outcome, String> {
        let nominal = design(
            plant,
            &DesignInput {
                allow_outside_theorem: true,
                ..input
            },
        )
        .map_err(|e| e.to_string())?;
        let mut bounds: DesignBox = design_box(plant);
        if let Some(r) = self.h_range {
            bounds.h = r;
        }
        if let Some(r) = self.kd_range {
            bounds.kd = r;
        }
        let r = optimise_design(
            plant,
            input.wd,
            [nominal.h, nominal.kd],
            self.free,
            &bounds,
            &self.settings,
            self.sigma_min,
        )
        .map_err(|e| e.to_string())?;
        let o = &r.optimum;
        // the free parameters in order h, kd; a fixed one is never at a bound
        let mut at_bound = r.search.at_bound.iter();
        let mut bound = |free: bool| free && at_bound.next().copied().unwrap_or(false);
        let (h_bound, kd_bound) = (bound(self.free[0]), bound(self.free[1]));
        let evaluations = r.search.starts.iter().map(|s| s.evaluations).sum();
        Ok(Outcome {
            values: vec![
                Cell::Maybe(r.nominal.map(|n| n.decay_margin)),
                Cell::Number(o.h),
                Cell::Number(o.kd),
                Cell::Number(o.g1),
                Cell::Number(o.g2),
                Cell::Number(o.decay_margin),
                Cell::Flag(h_bound),
                Cell::Flag(kd_bound),
                Cell::Count(evaluations),
            ],
            status: r.search.status.name().into(),
        })
    }
}

impl PointAnalysis for OptimiseSweep {
    fn columns(&self) -> Vec<String> {
        [
            "nominal_margin",
            "h_opt",
            "kd_opt",
            "g1_opt",
            "g2_opt",
            "decay_margin",
            "h_at_bound",
            "kd_at_bound",
            "evaluations",
        ]
        .map(String::from)
        .to_vec()
    }

    fn evaluate(&self, p: &Point, _: &mut State) -> Result<Outcome, String> {
        let plant = p.plant()?;
        self.optimum(&plant, p.design_input(&plant)?)
    }
}
