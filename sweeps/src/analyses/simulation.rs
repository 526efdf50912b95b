//! The `simulation` analysis: experiment 1 of each point's design (exponential scheme) and the
//! envelope of the sustained oscillation after the switch-on.

use super::{AnalysisError, PointAnalysis, State, settings};
use crate::cell::{Outcome, count, number};
use crate::point::Point;
use analysis::simulate::{Method, SimSettings, oscillation, sdof_experiment, simulate};
use serde::Deserialize;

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

/// See [`crate::spec::AnalysisKind::Simulation`].
#[derive(Debug, Clone)]
pub struct Simulation {
    /// Step force before the switch-on, N.
    step_force: f64,
    /// Switch-on time, s.
    t_on: f64,
    /// End, s.
    t_end: f64,
    /// Step (exponential scheme), s.
    dt: f64,
}

impl Simulation {
    /// From the spec's `[settings]`: `step_force`, `t_on`, `t_end`, `dt` (experiment 1 at 1 kHz
    /// by default), with `dt > 0` and `0 <= t_on < t_end`.
    pub fn new(table: &toml::Table) -> Result<Self, AnalysisError> {
        let s: SimulationSettings = settings(table)?;
        if !(s.dt > 0.0 && s.t_on >= 0.0 && s.t_end > s.t_on) {
            return Err(AnalysisError::Settings(
                "need dt > 0 and 0 <= t_on < t_end".into(),
            ));
        }
        Ok(Self {
            step_force: s.step_force,
            t_on: s.t_on,
            t_end: s.t_end,
            dt: s.dt,
        })
    }
}

impl PointAnalysis for Simulation {
    fn columns(&self) -> Vec<String> {
        [
            "g1",
            "g2",
            "kd",
            "growth_rate",
            "frequency",
            "amplitude",
            "peaks",
        ]
        .map(String::from)
        .to_vec()
    }

    fn evaluate(&self, p: &Point, _: &mut State) -> Result<Outcome, String> {
        let d = p.design()?;
        let sim = SimSettings {
            dt: self.dt,
            stride: 1,
            method: Method::Exponential,
        };
        let traj = simulate(
            &sdof_experiment(&d.closed_loop(), self.step_force, self.t_on, self.t_end),
            &sim,
        )
        .map_err(|e| e.to_string())?;
        let x = traj.component(0);
        // the envelope after one second of settling of the faster roots
        let osc = oscillation(&traj.t, &x, (self.t_on + 1.0).min(self.t_end), self.t_end)
            .ok_or("fewer than three peaks after the switch-on")?;
        Ok(Outcome::ok(vec![
            number(d.g1),
            number(d.g2),
            number(d.kd),
            number(osc.growth_rate),
            number(osc.omega),
            number(osc.amplitude),
            count(osc.peaks),
        ]))
    }
}
