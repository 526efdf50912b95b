//! The paper's experiments as phases of a closed loop's time-domain model
//! (`docs/theory.md` section 8): each phase is the loop's [`Tds`](crate::model::Tds), passive
//! or with the law, with its input and end time; and a whole scenario run ([`run_experiment`]):
//! the trajectory with the force and the control force as columns and its oscillation, the one
//! pipeline of `drtk simulate`, `drtk paper` and the Python package.

use super::{Oscillation, Phase, Signal, SimSettings, SimulateError, oscillation, simulate};
use crate::check::{FORCE, Range, magnitude_within, within};
use crate::design::Design;
use crate::model::{ClosedLoop, Tds};
use crate::plant::Plant;
use serde::{Deserialize, Serialize};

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

/// The paper's scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scenario {
    /// Experiment 1: a step force on `[0, t_on)`, then the DR law (columns t, x, v, f, u).
    Sdof,
    /// Experiment 2: `force sin(wd t)` on the primary, the DR absorber on from `t_on`
    /// (t, xp, vp, xa, va, f, u).
    Absorber,
    /// Experiment 2 with the passive absorber throughout (`u = 0`).
    Passive,
    /// The primary alone under the same force (t, x, v, f).
    Primary,
}

impl Scenario {
    /// Every scenario, in the order of the documentation.
    pub const ALL: [Scenario; 4] = [
        Scenario::Sdof,
        Scenario::Absorber,
        Scenario::Passive,
        Scenario::Primary,
    ];

    /// The name in files, flags and the Python package.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Sdof => "sdof",
            Scenario::Absorber => "absorber",
            Scenario::Passive => "passive",
            Scenario::Primary => "primary",
        }
    }

    /// Whether the DR law switches on at `t_on` (experiment 1 and the active absorber).
    pub fn switches(self) -> bool {
        matches!(self, Scenario::Sdof | Scenario::Absorber)
    }

    /// Whether the scenario runs on the primary structure.
    pub fn on_primary(self) -> bool {
        !matches!(self, Scenario::Sdof)
    }

    /// The columns of a run, time first.
    pub fn columns(self) -> &'static [&'static str] {
        match self {
            Scenario::Sdof => &["t", "x", "v", "f", "u"],
            Scenario::Absorber | Scenario::Passive => &["t", "xp", "vp", "xa", "va", "f", "u"],
            Scenario::Primary => &["t", "x", "v", "f"],
        }
    }
}

impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Scenario {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Scenario::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                format!("scenario '{s}': expected one of sdof, absorber, passive, primary")
            })
    }
}

/// One scenario's inputs: the force (step or amplitude), the switch-on and end times, and the
/// primary the absorber scenarios run on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Experiment {
    /// Which experiment.
    pub scenario: Scenario,
    /// The step force (experiment 1) or the amplitude of `force sin(wd t)`, N.
    pub force: f64,
    /// Switch-on time of the DR law, s (read by the switching scenarios).
    pub t_on: f64,
    /// End time, s.
    pub t_end: f64,
    /// The primary structure (Table II) of the absorber scenarios.
    pub primary: Option<Plant>,
}

impl Experiment {
    /// Checks the force (magnitude within [`FORCE`]), `t_on` and `t_end` in `[0, 1e9]` s, and
    /// that an absorber scenario has its primary.
    pub fn validate(&self) -> Result<(), SimulateError> {
        magnitude_within("force", self.force, FORCE)?;
        within("t_on", self.t_on, Range { lo: 0.0, hi: 1e9 })?;
        within("t_end", self.t_end, Range { lo: 0.0, hi: 1e9 })?;
        if self.scenario.on_primary() && self.primary.is_none() {
            return Err(SimulateError::MissingPrimary {
                scenario: self.scenario.name(),
            });
        }
        Ok(())
    }
}

/// A finished scenario: its rows under [`Scenario::columns`] and the oscillation of the main
/// displacement (`x` or `xp`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentRun {
    /// Column names ([`Scenario::columns`]).
    pub columns: Vec<String>,
    /// Rows, one per stored sample: the time, the state, the force and (switching and
    /// absorber scenarios) the control force, all finite.
    pub rows: Vec<Vec<f64>>,
    /// The oscillation of the main displacement over `window`.
    pub oscillation: Option<Oscillation>,
    /// The time window the oscillation is measured over, s ([`summary_window`]).
    pub window: [f64; 2],
    /// The switch-on time as run (on the step grid), s.
    pub t_on: f64,
    /// The end time as run, s.
    pub t_end: f64,
}

impl ExperimentRun {
    /// A run from its rows (time first, the main displacement second, all finite): the
    /// oscillation of the displacement over [`summary_window`].
    pub fn measured(
        columns: &[&str],
        rows: Vec<Vec<f64>>,
        switches: bool,
        t_on: f64,
        t_end: f64,
    ) -> Result<Self, SimulateError> {
        for r in &rows {
            if let Some(j) = r.iter().position(|v| !v.is_finite()) {
                return Err(SimulateError::Diverged {
                    state: j,
                    value: r[j],
                    t: r[0],
                });
            }
        }
        let window = summary_window(switches, t_on, t_end);
        let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let x: Vec<f64> = rows.iter().map(|r| r[1]).collect();
        Ok(Self {
            columns: columns.iter().map(|c| c.to_string()).collect(),
            oscillation: oscillation(&t, &x, window[0], window[1]),
            rows,
            window,
            t_on,
            t_end,
        })
    }
}

/// The window a run's oscillation is measured over: the last 40 % of the run, but never
/// before the switch-on of a law (`t_on`, when the run switches), so that a step's static
/// phase is not read as part of the oscillation (a mirrored force gives the mirrored answer).
pub fn summary_window(switches: bool, t_on: f64, t_end: f64) -> [f64; 2] {
    let last = 0.6 * t_end;
    let start = if switches && t_on < t_end {
        last.max(t_on)
    } else {
        last
    };
    [start, t_end]
}

/// Runs one scenario of `design` with the integration `settings`: the phases of the
/// experiment ([`sdof_experiment`], [`absorber_experiment`], [`primary_alone`]) simulated, the
/// force and the control force `u = -g1 xd - g2 vd - kd v` added as columns (the latter read
/// from the stored samples `h` earlier, so `h` must be a whole number of output steps in the
/// switching scenarios), and the oscillation over [`summary_window`]. Every value is finite
/// (a diverging run is [`SimulateError::Diverged`]).
pub fn run_experiment(
    design: &Design,
    experiment: &Experiment,
    settings: &SimSettings,
) -> Result<ExperimentRun, SimulateError> {
    experiment.validate()?;
    settings.validate()?;
    let Experiment {
        scenario,
        force,
        t_on,
        t_end,
        primary,
    } = *experiment;
    let d = design;
    // the absorber scenarios have their primary (checked by `validate`)
    let on_primary = || {
        primary.ok_or(SimulateError::MissingPrimary {
            scenario: scenario.name(),
        })
    };
    let (cl, phases) = match scenario {
        Scenario::Sdof => {
            let cl = d.closed_loop();
            let phases = sdof_experiment(&cl, force, t_on, t_end);
            (cl, phases)
        }
        Scenario::Primary => (
            d.closed_loop(),
            primary_alone(&on_primary()?, force, d.wd, t_end),
        ),
        Scenario::Absorber | Scenario::Passive => {
            let cl = d.on_primary(on_primary()?)?;
            let setup = AbsorberSetup {
                force,
                omega: d.wd,
                t_on: (scenario == Scenario::Absorber).then_some(t_on),
                t_end,
            };
            let phases = absorber_experiment(&cl, &setup);
            (cl, phases)
        }
    };
    let step = settings.dt * settings.stride as f64;
    let whole = |x: f64| (x - x.round()).abs() < 1e-9 * x.abs().max(1.0);
    let lag = (d.h / step).round() as usize;
    // the control column reads the stored rows h earlier: h must be a whole number of them
    // (a delay that is no whole number of steps dt is the simulation's own error, below)
    if scenario.switches() && whole(d.h / settings.dt) && !whole(d.h / step) {
        return Err(SimulateError::ControlOffGrid {
            name: "stride",
            value: settings.stride as f64,
            unit: "output steps dt x stride",
            h: d.h,
            step,
            hint: format!(
                "choose a stride that divides h / dt = {}",
                crate::check::Short(d.h / settings.dt)
            ),
        });
    }
    let traj = simulate(&phases, settings)?;
    if scenario.switches() && !whole(d.h / settings.dt) {
        // the library interpolates such a delay, but the control column could not be read
        // (checked after the run so that the simulation's own checks, e.g. of the switch time,
        // speak first)
        return Err(SimulateError::ControlOffGrid {
            name: "dt",
            value: settings.dt,
            unit: "steps dt",
            h: d.h,
            step: settings.dt,
            hint: "choose a dt that divides h".to_string(),
        });
    }
    // the law acts on the DR's own displacement: (x, v) alone, (xa, va) on the primary
    let (xi, vi) = if scenario == Scenario::Sdof {
        (0, 1)
    } else {
        (2, 3)
    };
    let control = |i: usize, t: f64| -> f64 {
        if !(scenario.switches() && t >= t_on - 1e-12) {
            return 0.0;
        }
        let (xd, vd) = if i >= lag {
            (traj.y[i - lag][xi], traj.y[i - lag][vi])
        } else {
            (0.0, 0.0)
        };
        cl.control(traj.y[i][vi], xd, vd)
    };
    let forcing = |t: f64| match scenario {
        Scenario::Sdof if t < t_on => force,
        Scenario::Sdof => 0.0,
        _ => force * (d.wd * t).sin(),
    };
    let with_control = scenario != Scenario::Primary;
    let rows = traj
        .t
        .iter()
        .zip(&traj.y)
        .enumerate()
        .map(|(i, (&t, y))| {
            let mut row = Vec::with_capacity(y.len() + 3);
            row.push(t);
            row.extend_from_slice(y);
            row.push(forcing(t));
            if with_control {
                row.push(control(i, t));
            }
            row
        })
        .collect::<Vec<_>>();
    ExperimentRun::measured(scenario.columns(), rows, scenario.switches(), t_on, t_end)
}
