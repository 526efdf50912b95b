//! The delayed resonator's other laws (`docs/theory.md` section 14): Olgac's acceleration
//! feedback `u = g x''(t - tau)`, whose closed loop is neutral, and the distributed-delay law
//! `u = (g / T) (x'(t - tau) - x'(t - tau - T))` of Vyhlidal and Pilbauer, the acceleration
//! averaged over a window `T`, whose loop is retarded.
//!
//! Both are `u = g K(s) e^{-s tau} x` with a kernel `K` (`s^2`, or `s (1 - e^{-s T}) / T`), so
//! one closed form tunes both ([`tune`]) and one certification ([`design_law`]) checks every
//! delay branch `tau + 2 pi l / wd`. The paper's position-velocity law is [`crate::design`].

mod certify;
mod experiment;
mod map;
mod robustness;
mod sampled;
mod tuning;

pub use certify::{BranchVerdict, LawBranch, LawDesign, LawDesignStatus, design_law};
pub use experiment::sampled_law_experiment;
pub use map::{LawMapGrid, LawMapRow, MAX_LAW_MAP_POINTS, law_map};
pub use robustness::{
    LawMonteCarlo, LawMonteCarloSettings, LawParameter, LawSensitivity, law_monte_carlo,
    law_sensitivities, root_near_pair,
};
pub use sampled::{
    LawSampledPair, LawSampling, law_transition_matrix, sampled_law_pair, simulate_sampled_law,
};
pub use tuning::{MAX_LAW_BRANCHES, tune};

use crate::Complex64;
use crate::check::{DELAY, GAIN, ParameterError, Range, positive, within};
use crate::plant::Plant;
use crate::quasipoly::{QuasipolyError, Quasipolynomial};
use serde::{Deserialize, Serialize};

/// Which law, with what it needs besides `g` and `tau` (the distributed law's window).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case")]
pub enum LawSpec {
    /// `u = g x''(t - tau)`.
    Acceleration,
    /// `u = (g / T) (x'(t - tau) - x'(t - tau - T))`.
    Distributed {
        /// The averaging window `T`, s (1e-6 to 1e3).
        window: f64,
    },
}

impl LawSpec {
    /// Checks the window of the distributed law (finite, in `[1e-6, 1e3]` s).
    pub fn validate(&self) -> Result<(), ParameterError> {
        if let Self::Distributed { window } = *self {
            positive("window", window)?;
            within("window", window, DELAY)?;
        }
        Ok(())
    }

    /// `K(s)`: `s^2` or `s (1 - e^{-s T}) / T`.
    pub fn kernel(&self, s: Complex64) -> Complex64 {
        match *self {
            Self::Acceleration => s * s,
            Self::Distributed { window } => {
                // (1 - e^{-sT}) / T = -expm1(-sT) / T, kept accurate for |s T| small
                let x = -s * window;
                let one_minus = if x.norm() < 1e-3 {
                    // -(x + x^2/2 + x^3/6 + x^4/24), error below |x|^5 / 100
                    -(x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x / 24.0))))
                } else {
                    1.0 - x.exp()
                };
                s * one_minus / window
            }
        }
    }

    /// The law's name as written in files and flags.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Acceleration => "acceleration",
            Self::Distributed { .. } => "distributed",
        }
    }
}

/// A tuned law: the spec with its gain and delay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Law {
    /// Which law (and the window).
    #[serde(flatten)]
    pub spec: LawSpec,
    /// The gain `g`: kg for the acceleration law (N per m/s^2), and for the distributed law
    /// (N per m/s^2 of averaged acceleration).
    pub g: f64,
    /// The delay `tau`, s.
    pub tau: f64,
}

impl Law {
    /// Checks the spec, `|g| <= 1e12` finite and `tau` in `[0, 1e3]` s.
    pub fn validate(&self) -> Result<(), ParameterError> {
        self.spec.validate()?;
        within("g", self.g.abs(), GAIN)?;
        within("tau", self.tau, Range { lo: 0.0, hi: 1e3 })?;
        Ok(())
    }

    /// The feedback `G(s) = g K(s) e^{-s tau}`: `u = G(s) x`.
    pub fn transfer(&self, s: Complex64) -> Complex64 {
        self.g * self.spec.kernel(s) * (-s * self.tau).exp()
    }

    /// The closed loop's characteristic quasipolynomial `(m s^2 + c s + k - G(s)) / m`
    /// (`docs/theory.md` (40)): neutral for the acceleration law, retarded for the distributed
    /// one.
    pub fn characteristic(&self, plant: &Plant) -> Result<Quasipolynomial, QuasipolyError> {
        let Plant { m, c, k } = *plant;
        let own = vec![k / m, c / m, 1.0];
        match self.spec {
            LawSpec::Acceleration => {
                Quasipolynomial::new(vec![0.0, self.tau], vec![own, vec![0.0, 0.0, -self.g / m]])
            }
            LawSpec::Distributed { window } => {
                let b = self.g / (m * window);
                Quasipolynomial::new(
                    vec![0.0, self.tau, self.tau + window],
                    vec![own, vec![0.0, -b], vec![0.0, b]],
                )
            }
        }
    }

    /// The acceleration law's difference operator `1 - (g / m) e^{-s tau}`: its roots, and the
    /// chain of the loop's roots they attract, have the real part `ln(|g| / m) / tau`
    /// (`docs/theory.md` (42)). `None` for the retarded distributed law.
    pub fn chain_abscissa(&self, plant: &Plant) -> Option<f64> {
        match self.spec {
            LawSpec::Acceleration if self.tau > 0.0 => {
                Some((self.g.abs() / plant.m).ln() / self.tau)
            }
            _ => None,
        }
    }

    /// Strongly stable: the difference operator's roots are in the open left half-plane, so
    /// arbitrarily small delay changes cannot push infinitely many roots right (`|g| < m` for
    /// the acceleration law; always for the retarded distributed law).
    pub fn strongly_stable(&self, plant: &Plant) -> bool {
        match self.spec {
            LawSpec::Acceleration => self.g.abs() < plant.m,
            LawSpec::Distributed { .. } => true,
        }
    }
}

/// The lowest frequency at which the acceleration law is strongly stable:
/// `|g| = |m w^2 - k - i c w| / w^2 < m` holds exactly for `w > k / sqrt(2 m k - c^2)`
/// (`docs/theory.md` (43)); `None` where `c^2 >= 2 m k` (never).
pub fn acceleration_min_frequency(plant: &Plant) -> Option<f64> {
    let Plant { m, c, k } = *plant;
    let d = 2.0 * m * k - c * c;
    (d > 0.0).then(|| k / d.sqrt())
}

/// Why a law cannot be tuned or certified.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LawError {
    /// A plant, frequency or law parameter broke its bound.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The law's kernel vanishes at `i wd` (the window holds whole periods: `wd T = 2 pi j`),
    /// so no gain puts a root there.
    #[error(
        "the distributed law cannot act at wd = {wd} rad/s: its window T = {window} s holds a whole number of periods (wd T = 2 pi j), where the averaged acceleration vanishes; choose another window"
    )]
    KernelVanishes {
        /// The frequency.
        wd: f64,
        /// The window.
        window: f64,
    },
    /// `m s^2 + c s + k` vanishes at `i wd` (an undamped plant at its own frequency): the pair
    /// is already there and the gain would be 0.
    #[error(
        "the plant alone has the pair +-i wd (c = 0 and wd = sqrt(k/m)): no feedback is needed"
    )]
    AlreadyResonant,
    /// A closed loop's quasipolynomial could not be built.
    #[error(transparent)]
    Quasipoly(#[from] QuasipolyError),
    /// A root computation could not start.
    #[error(transparent)]
    Roots(#[from] crate::roots::RootError),
    /// A map axis without values.
    #[error("the map needs at least one {what}")]
    EmptyGrid {
        /// The empty axis.
        what: &'static str,
    },
    /// The sampled loop's eigenvalues could not be computed.
    #[error(transparent)]
    Sampled(crate::simulate::SimulateError),
}

impl Law {
    /// The loop in state space, state `(x, v)`, force input (`docs/theory.md` (39)): the
    /// acceleration law as the neutral term `H = [[0, 0], [0, -g/m]]` at `tau`, the
    /// distributed law as `+-g / (m T)` on the velocity at `tau` and `tau + T` (at `tau = 0` the
    /// first is undelayed).
    pub fn tds(&self, plant: &Plant) -> crate::model::Tds {
        self.tds_on(&crate::model::Structure::Sdof { plant: *plant })
    }

    /// The loop on `structure`: the law on the DR's own velocity row (the SDOF plant, or the
    /// absorber of experiment 2, as the paper's law acts in `docs/theory.md` (11)).
    pub fn tds_on(&self, structure: &crate::model::Structure) -> crate::model::Tds {
        use ndarray::Array2;
        let mut t = structure.passive_tds();
        let n = t.dimension();
        let row = structure.dr_coordinate() + 1;
        let plant = &structure.dr_plant();
        let on_velocity = |x: f64| {
            let mut a = Array2::zeros((n, n));
            a[[row, row]] = x;
            a
        };
        match self.spec {
            LawSpec::Acceleration => t.neutral.push((self.tau, on_velocity(-self.g / plant.m))),
            LawSpec::Distributed { window } => {
                let b = self.g / (plant.m * window);
                if self.tau > 0.0 {
                    t.delayed.push((self.tau, on_velocity(b)));
                } else {
                    t.a0[[row, row]] += b;
                }
                t.delayed.push((self.tau + window, on_velocity(-b)));
            }
        }
        t
    }

    /// A simulation step for this law: `tau / N <= max_step` with `N` whole, so the neutral
    /// delay of the acceleration law falls on the grid (the distributed law's delays are
    /// interpolated by the RK4 scheme when they do not; it takes `max_step` unless `tau` is
    /// shorter).
    pub fn simulation_step(&self, max_step: f64) -> f64 {
        match self.spec {
            LawSpec::Acceleration if self.tau > 0.0 => self.tau / (self.tau / max_step).ceil(),
            _ => max_step,
        }
    }

    /// Experiment 2 with this law on the absorber: `force sin(omega t)` on the primary from
    /// rest, the law on from `t_on` (the delay line holding the real trajectory) to `t_end`;
    /// state `(xp, vp, xa, va)`.
    pub fn absorber_experiment(
        &self,
        primary: &Plant,
        absorber: &Plant,
        force: f64,
        omega: f64,
        t_on: f64,
        t_end: f64,
    ) -> Vec<crate::simulate::Phase> {
        use crate::simulate::{Phase, Signal};
        let structure = crate::model::Structure::Absorber {
            primary: *primary,
            absorber: *absorber,
        };
        let input = Signal::Sine {
            amplitude: force,
            omega,
        };
        vec![
            Phase::of(structure.passive_tds(), t_on, input),
            Phase::of(self.tds_on(&structure), t_end, input),
        ]
    }

    /// Experiment 1 with this law: a step force `step_force` from rest with the loop open, the
    /// law on from `t_on` (the force removed, the delay line holding the real trajectory) to
    /// `t_end`.
    pub fn sdof_experiment(
        &self,
        plant: &Plant,
        step_force: f64,
        t_on: f64,
        t_end: f64,
    ) -> Vec<crate::simulate::Phase> {
        use crate::simulate::{Phase, Signal};
        vec![
            Phase::of(
                crate::model::Tds::plant(plant),
                t_on,
                Signal::Constant { value: step_force },
            ),
            Phase::of(self.tds(plant), t_end, Signal::Zero),
        ]
    }
}
