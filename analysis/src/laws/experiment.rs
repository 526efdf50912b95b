//! The paper's experiments with the acceleration or distributed-delay law (`docs/theory.md`
//! section 14): experiment 1 (a step, then the law) and experiment 2 (the law on the absorber),
//! ideal, and experiment 1 as the 1 kHz controller implements it, as runs with the same columns
//! as the position-velocity law's ([`crate::simulate::run_experiment`]).

use super::sampled::{LawSampling, simulate_sampled_law};
use super::{Law, LawError};
use crate::plant::Plant;
use crate::simulate::{Experiment, ExperimentRun, Scenario, SimSettings, SimulateError, simulate};

impl Law {
    /// `experiment` with this law on `plant` (the DR's own mass; the absorber scenario forces
    /// the primary at `wd`), ideal: columns `t, x, v, f` (sdof) or `t, xp, vp, xa, va, f`
    /// (absorber). The step is `settings.dt`, or for the acceleration law the nearest below it
    /// that divides its neutral delay ([`Law::simulation_step`]); the switch and the end are put
    /// on that step grid.
    pub fn run_experiment(
        &self,
        plant: &Plant,
        wd: f64,
        experiment: &Experiment,
        settings: &SimSettings,
    ) -> Result<ExperimentRun, SimulateError> {
        experiment.validate()?;
        let settings = SimSettings {
            dt: self.simulation_step(settings.dt),
            ..*settings
        };
        let on_grid = |t: f64| (t / settings.dt).round() * settings.dt;
        let Experiment { force, .. } = *experiment;
        let (t_on, t_end) = (on_grid(experiment.t_on), on_grid(experiment.t_end));
        let (phases, columns): (_, &[&str]) = match (experiment.scenario, experiment.primary) {
            (Scenario::Sdof, _) => (
                self.sdof_experiment(plant, force, t_on, t_end),
                &["t", "x", "v", "f"],
            ),
            (Scenario::Absorber, Some(primary)) => (
                self.absorber_experiment(&primary, plant, force, wd, t_on, t_end),
                &["t", "xp", "vp", "xa", "va", "f"],
            ),
            (other, _) => {
                return Err(SimulateError::NoLaw {
                    scenario: other.name(),
                });
            }
        };
        let traj = simulate(&phases, &settings)?;
        let absorber = experiment.scenario == Scenario::Absorber;
        let rows = traj
            .t
            .iter()
            .zip(&traj.y)
            .map(|(&t, y)| {
                if absorber {
                    vec![t, y[0], y[1], y[2], y[3], force * (wd * t).sin()]
                } else {
                    vec![t, y[0], y[1], if t < t_on { force } else { 0.0 }]
                }
            })
            .collect();
        ExperimentRun::measured(columns, rows, true, t_on, t_end)
    }
}

/// Experiment 1 with the law `law` on `plant` as the sampled controller implements it
/// ([`simulate_sampled_law`]): columns `t, x, v, u`, the switch and the end on the sample
/// grid. Only the sdof scenario has a sampled model.
pub fn sampled_law_experiment(
    plant: &Plant,
    law: &Law,
    sampling: &LawSampling,
    experiment: &Experiment,
) -> Result<ExperimentRun, LawError> {
    experiment.validate().map_err(LawError::Sampled)?;
    if experiment.scenario != Scenario::Sdof {
        return Err(LawError::Sampled(SimulateError::NotSampled {
            scenario: experiment.scenario.name(),
        }));
    }
    let Experiment {
        force, t_on, t_end, ..
    } = *experiment;
    let traj = simulate_sampled_law(plant, law, sampling, force, t_on, t_end)?;
    let (t_on, t_end) = (
        (t_on / traj.dt).round() * traj.dt,
        (t_end / traj.dt).round() * traj.dt,
    );
    let rows = traj
        .t
        .iter()
        .zip(&traj.y)
        .map(|(&t, y)| vec![t, y[0], y[1], y[2]])
        .collect();
    ExperimentRun::measured(&["t", "x", "v", "u"], rows, true, t_on, t_end)
        .map_err(LawError::Sampled)
}
