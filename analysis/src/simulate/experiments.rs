//! The paper's experiments as phases of a closed loop's time-domain model
//! (`docs/theory.md` section 8): each phase is the loop's [`Tds`](crate::model::Tds), passive
//! or with the law, with its input and end time.

use super::{Phase, Signal};
use crate::model::{ClosedLoop, Tds};
use crate::plant::Plant;

/// Experiment 1: the loop's structure from rest under a constant force `step_force` on
/// `[0, t_on)`; at `t_on` the force is removed and the law switched on, its delay line holding
/// the real trajectory. State `(x, v)` for the SDOF loop.
pub fn sdof_experiment(cl: &ClosedLoop, step_force: f64, t_on: f64, t_end: f64) -> Vec<Phase> {
    vec![
        Phase::of(
            cl.passive_tds(),
            t_on,
            Signal::Constant { value: step_force },
        ),
        Phase::of(cl.tds(), t_end, Signal::Zero),
    ]
}

/// Experiment 2's forcing and timing: `F(t) = force sin(omega t)` on the primary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AbsorberSetup {
    /// Force amplitude, N.
    pub force: f64,
    /// Forcing frequency, rad/s.
    pub omega: f64,
    /// Switch-on time of the DR law, s (`None`: passive absorber throughout).
    pub t_on: Option<f64>,
    /// End of the experiment, s.
    pub t_end: f64,
}

/// Experiment 2 on the absorber loop `cl` (state `(xp, vp, xa, va)`): `u = 0` before `t_on`,
/// then the DR law on `xa`.
pub fn absorber_experiment(cl: &ClosedLoop, setup: &AbsorberSetup) -> Vec<Phase> {
    let input = Signal::Sine {
        amplitude: setup.force,
        omega: setup.omega,
    };
    let mut phases = vec![Phase::of(
        cl.passive_tds(),
        setup.t_on.unwrap_or(setup.t_end),
        input,
    )];
    if setup.t_on.is_some() {
        phases.push(Phase::of(cl.tds(), setup.t_end, input));
    }
    phases
}

/// The primary alone (no absorber attached) under `F(t) = force sin(omega t)`: state `(x, v)`.
pub fn primary_alone(primary: &Plant, force: f64, omega: f64, t_end: f64) -> Vec<Phase> {
    vec![Phase::of(
        Tds::plant(primary),
        t_end,
        Signal::Sine {
            amplitude: force,
            omega,
        },
    )]
}
