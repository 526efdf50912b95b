//! Where each law makes a delayed resonator: its design, certified, over a grid of frequencies
//! (and windows), one row per point.

use super::{LawError, LawSpec, design_law};
use crate::check::at_most;
use crate::plant::Plant;
use crate::record::RecordStatus;
use crate::roots::RootSettings;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The most points of one law map (each certifies up to [`super::MAX_LAW_BRANCHES`]
/// branches, a few milliseconds per point).
pub const MAX_LAW_MAP_POINTS: usize = 1_000_000;

/// The grid: every frequency, with every window for the distributed law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawMapGrid {
    /// `acceleration` or `distributed` (its window is taken from `windows`).
    pub distributed: bool,
    /// Design frequencies, rad/s.
    pub wd: Vec<f64>,
    /// Windows, s (distributed law; ignored otherwise).
    pub windows: Vec<f64>,
    /// Delay branches per point (1 to 100).
    pub branches: usize,
}

impl LawMapGrid {
    /// The number of points.
    pub fn len(&self) -> usize {
        if self.distributed {
            self.wd.len().saturating_mul(self.windows.len())
        } else {
            self.wd.len()
        }
    }

    /// Whether the grid has no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Checks the size (at most [`MAX_LAW_MAP_POINTS`], at least one frequency, and a
    /// distributed map at least one window); each point's values are checked by its design and reported in its row.
    pub fn validate(&self) -> Result<(), LawError> {
        at_most(
            "law map points",
            self.len(),
            MAX_LAW_MAP_POINTS,
            "split the map, or sweep it (drtk sweep)",
        )?;
        if self.wd.is_empty() {
            return Err(LawError::EmptyGrid { what: "wd" });
        }
        if self.distributed && self.windows.is_empty() {
            return Err(LawError::EmptyGrid { what: "window" });
        }
        Ok(())
    }
}

/// One point of a law map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LawMapRow {
    /// Design frequency, rad/s.
    pub wd: f64,
    /// Window, s (distributed law).
    pub window: Option<f64>,
    /// The gain `g` (`None` where the law cannot be tuned).
    pub g: Option<f64>,
    /// The chosen branch's delay, s.
    pub tau: Option<f64>,
    /// The chosen branch.
    pub branch: Option<usize>,
    /// Its decay margin, 1/s (`None`: none above the floor, or no design).
    pub decay_margin: Option<f64>,
    /// `|g| < m` (acceleration), true for the distributed law.
    pub strongly_stable: Option<bool>,
    /// The acceleration law's neutral chain, 1/s.
    pub chain_abscissa: Option<f64>,
    /// `verified`, `not_strongly_stable`, `no_stable_branch`, `not_certified`, or `invalid:
    /// <why>` where the law cannot be tuned at this point.
    pub status: RecordStatus,
}

/// The map, in grid order (frequency outer, window inner), the same for any thread count.
pub fn law_map(
    plant: &Plant,
    grid: &LawMapGrid,
    settings: &RootSettings,
) -> Result<Vec<LawMapRow>, LawError> {
    grid.validate()?;
    plant.validate()?;
    settings.validate()?;
    let points: Vec<(f64, Option<f64>)> = if grid.distributed {
        grid.wd
            .iter()
            .flat_map(|&wd| grid.windows.iter().map(move |&w| (wd, Some(w))))
            .collect()
    } else {
        grid.wd.iter().map(|&wd| (wd, None)).collect()
    };
    points
        .into_par_iter()
        .map(|(wd, window)| {
            let spec = match window {
                Some(window) => LawSpec::Distributed { window },
                None => LawSpec::Acceleration,
            };
            if crate::interrupt::requested() {
                return Err(LawError::Roots(crate::roots::RootError::Interrupted));
            }
            Ok(match design_law(plant, spec, wd, grid.branches, settings) {
                Ok(d) => LawMapRow {
                    wd,
                    window,
                    g: Some(d.law.g),
                    tau: Some(d.law.tau),
                    branch: Some(d.chosen),
                    decay_margin: d.decay_margin,
                    strongly_stable: Some(d.strongly_stable),
                    chain_abscissa: d.chain_abscissa,
                    status: RecordStatus::new(d.status.verdict()),
                },
                Err(e @ LawError::Roots(crate::roots::RootError::Interrupted)) => return Err(e),
                Err(e) => LawMapRow {
                    wd,
                    window,
                    g: None,
                    tau: None,
                    branch: None,
                    decay_margin: None,
                    strongly_stable: None,
                    chain_abscissa: None,
                    status: RecordStatus::invalid(e),
                },
            })
        })
        .collect()
}
