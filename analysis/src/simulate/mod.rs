//! Time-domain simulation of linear delay differential systems (`docs/theory.md` section 8):
//!
//! ```text
//! y'(t) = A0 y(t) + sum_j A_j y(t - tau_j) + b f(t)
//! ```
//!
//! in phases with their own matrices and input (the control law switched on at an exact time),
//! from a zero history or a given one. The method of steps with the classical Runge-Kutta scheme (order 4) and
//! a step `dt` that divides every delay: the delayed states at the stage times are grid values
//! or interval midpoints, the latter from the cubic Hermite interpolant of the stored solution
//! and derivatives (order 4 as well). At a switch, the derivative from the left ends the last
//! interval of one phase and the derivative from the right starts the first of the next, so
//! the interpolant never straddles the jump.

mod envelope;
mod experiments;
mod exponential;
mod signal;

pub use envelope::{Oscillation, amplitude, oscillation};
pub use experiments::{
    AbsorberSetup, Experiment, ExperimentRun, Scenario, absorber_experiment, primary_alone,
    run_experiment, sdof_experiment, summary_window,
};
pub use signal::Signal;

use crate::check::{ParameterError, positive};
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

/// Why a simulation cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulateError {
    /// Stopped by [`crate::interrupt::request`] before it finished: no trajectory.
    #[error("interrupted")]
    Interrupted,
    /// A setting or parameter broke its bound.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// A delay is not a whole number of steps.
    #[error(
        "delay {tau} s is not a whole number of steps dt = {dt} s: choose dt dividing every delay (rk4 also takes any delay of at least one step, except a neutral one)"
    )]
    StepDoesNotDivideDelay {
        /// The delay.
        tau: f64,
        /// The step.
        dt: f64,
    },
    /// The exponential scheme was asked for a neutral loop.
    #[error("the exponential scheme takes retarded loops only: simulate a neutral one with rk4")]
    NeutralNotExponential,
    /// A switch time is not on the step grid, or phases are out of order.
    #[error("phase end {t} s is not a multiple of dt = {dt} s after the previous one")]
    SwitchOffGrid {
        /// The phase end.
        t: f64,
        /// The step.
        dt: f64,
    },
    /// A size the inputs imply is above its documented limit (checked before allocating).
    #[error("{what} = {value} is above the limit {limit}: {hint}")]
    TooLarge {
        /// What is counted.
        what: &'static str,
        /// The count the inputs imply.
        value: usize,
        /// The limit.
        limit: usize,
        /// What to change.
        hint: &'static str,
    },
    /// A phase or switch time is not after the previous one.
    #[error("{what} = {t} s comes before {before} s: {hint}", t = crate::check::Short(*t), before = crate::check::Short(*before))]
    OutOfOrder {
        /// Which time.
        what: &'static str,
        /// Its value.
        t: f64,
        /// The time it must not precede.
        before: f64,
        /// What to change.
        hint: &'static str,
    },
    /// The solution overflowed (an unstable loop run for long, or a huge input): stopped at the
    /// first stored sample that is not finite, never returned as a trajectory.
    #[error(
        "the simulation left the floating-point range: state {state} = {value} at t = {t} s (an unstable loop or a large input: shorten the run or reduce the input)",
        t = crate::check::Short(*t)
    )]
    Diverged {
        /// The first non-finite state component, from 1.
        state: usize,
        /// Its value (NaN or an infinity).
        value: f64,
        /// The sample's time, s.
        t: f64,
    },
    /// The eigenvalue solver failed.
    #[error("the eigenvalues of the sampled loop could not be computed")]
    Eigenvalues,
    /// The loop could not be built (a primary or absorber parameter out of bounds).
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// An absorber scenario without the primary structure it is mounted on.
    #[error("the {scenario} scenario needs the primary structure (Table II)")]
    MissingPrimary {
        /// The scenario's name.
        scenario: &'static str,
    },
    /// A scenario without a DR law (the passive absorber, the primary alone) asked for one.
    #[error("the {scenario} scenario has no law (it is passive): give sdof or absorber")]
    NoLaw {
        /// The scenario's name.
        scenario: &'static str,
    },
    /// A scenario without a sampled model (only experiment 1 has one).
    #[error(
        "the {scenario} scenario has no sampled model: --sampled simulates experiment 1 (sdof)"
    )]
    NotSampled {
        /// The scenario's name.
        scenario: &'static str,
    },
    /// The control column reads the stored samples `h` earlier: `h` must be a whole number of
    /// output steps `dt x stride`.
    #[error(
        "{name} = {value}: the delay h = {h} s is not a whole number of {unit} = {step} s, and the control column reads the samples h earlier; {hint}",
        value = crate::check::Short(*value),
        h = crate::check::Short(*h),
        step = crate::check::Short(*step)
    )]
    ControlOffGrid {
        /// The setting to change (`stride` or `dt`).
        name: &'static str,
        /// Its value.
        value: f64,
        /// The step h must be a multiple of, in words (`steps dt`, `output steps dt x stride`).
        unit: &'static str,
        /// The delay.
        h: f64,
        /// That step, s.
        step: f64,
        /// What to change.
        hint: String,
    },
    /// Matrices of mismatched sizes (or, for the exponential scheme, a state of more than 8).
    #[error(
        "matrix sizes do not match the state dimension {n} (the exponential scheme takes up to 8)"
    )]
    Dimension {
        /// State dimension.
        n: usize,
    },
}

/// The most steps one simulation may take (`t_end / dt`): 1e8, about a minute of RK4 on the
/// 4-state absorber.
pub const MAX_STEPS: usize = 100_000_000;

/// The most rows a trajectory may hold (`steps / stride`): 1e7 (a few hundred MB as CSV).
pub const MAX_OUTPUT_ROWS: usize = 10_000_000;

/// The most history values a simulation keeps (states and both one-sided derivatives over the
/// longest delay): 400 MB.
pub const MAX_HISTORY_VALUES: usize = 50_000_000;

/// The integration scheme.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The classical Runge-Kutta scheme, order 4, with Hermite midpoints for the delayed state
    /// (the scheme of the reference simulations).
    #[default]
    Rk4,
    /// Exponential integration: over each step the undelayed part is propagated exactly
    /// (`e^{A0 dt}` and its integrals, from one matrix exponential per phase), and the delayed
    /// states and the input enter as the cubic Hermite interpolant of their stored values and
    /// derivatives. One affine map per step, no stages: several times faster than `Rk4` at the
    /// same step, and accurate enough at 10 times the step.
    Exponential,
}

/// One phase: `y' + sum_k H_k y'(t - g_k) = A0 y + sum_j A_j y(t - tau_j) + b f(t)` until
/// `until` (retarded when `neutral` is empty; TDS-CONTROL's sign, as [`crate::model::Tds`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// End of the phase, s.
    pub until: f64,
    /// `A0`.
    pub a0: Array2<f64>,
    /// `(tau_j, A_j)`.
    pub delayed: Vec<(f64, Array2<f64>)>,
    /// `(g_k, H_k)`: the delayed derivative terms of a neutral loop (each delay a whole number
    /// of steps).
    pub neutral: Vec<(f64, Array2<f64>)>,
    /// Input vector `b`.
    pub b: Array1<f64>,
    /// Input signal `f`.
    pub input: Signal,
}

impl Phase {
    /// Checks that every matrix and input entry is finite and the input signal in its bounds
    /// ([`Signal::validate`]): a NaN here would come back as a NaN trajectory.
    pub fn validate(&self) -> Result<(), SimulateError> {
        fn finite<'a>(
            name: &'static str,
            mut values: impl Iterator<Item = &'a f64>,
        ) -> Result<(), ParameterError> {
            values.find(|v| !v.is_finite()).map_or(Ok(()), |&value| {
                Err(ParameterError::NotFinite { name, value })
            })
        }
        finite("A0 entry", self.a0.iter())?;
        for (_, a) in &self.delayed {
            finite("delayed matrix entry", a.iter())?;
        }
        for (_, h) in &self.neutral {
            finite("neutral matrix entry", h.iter())?;
        }
        finite("input vector entry", self.b.iter())?;
        self.input.validate()?;
        Ok(())
    }

    /// The phase that runs `tds` (its delayed terms and input vector) with the input `input`
    /// until `until`.
    pub fn of(tds: crate::model::Tds, until: f64, input: Signal) -> Self {
        Self {
            until,
            a0: tds.a0,
            delayed: tds.delayed,
            neutral: tds.neutral,
            b: tds.b,
            input,
        }
    }
}

/// A simulated trajectory on the step grid (every `stride` steps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Times, s.
    pub t: Vec<f64>,
    /// States, one row per time.
    pub y: Vec<Vec<f64>>,
    /// The step used, s.
    pub dt: f64,
}

impl Trajectory {
    /// Component `i` of the state at every time.
    pub fn component(&self, i: usize) -> Vec<f64> {
        self.y.iter().map(|y| y[i]).collect()
    }
}

/// Settings of [`simulate`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Step in s; must divide every delay and every phase length (default: 1e-4, the step of
    /// the reference simulations).
    pub dt: f64,
    /// Keep every `stride`-th step in the trajectory (default: 10, i.e. 1 kHz output).
    pub stride: usize,
    /// The scheme (default: `Rk4`).
    pub method: Method,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt: 1e-4,
            stride: 10,
            method: Method::Rk4,
        }
    }
}

/// `Err(Diverged)` at the first non-finite component of the sample `y` at `t`.
pub(crate) fn finite_sample(t: f64, y: &[f64]) -> Result<(), SimulateError> {
    match y.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(SimulateError::Diverged {
            state: i + 1,
            value: y[i],
            t,
        }),
    }
}

impl SimSettings {
    /// Checks `dt` in [1e-9, 1] s and `stride >= 1` (the step counts they imply are checked
    /// against the phases by [`simulate_from`]).
    pub fn validate(&self) -> Result<(), SimulateError> {
        positive("dt", self.dt)?;
        crate::check::within("dt", self.dt, crate::check::Range { lo: 1e-9, hi: 1.0 })?;
        positive("stride", self.stride as f64)?;
        Ok(())
    }
}

/// A delay in steps: a whole number (the delayed state is a stored node), or a fraction of
/// at least one step (the delayed state interpolated in its interval).
#[derive(Clone, Copy)]
enum Lag {
    Whole(usize),
    Fraction(f64),
}

impl Lag {
    fn of(tau: f64, dt: f64) -> Self {
        match steps_in(tau, dt) {
            Some(l) => Self::Whole(l),
            None => Self::Fraction(tau / dt),
        }
    }
}

/// Whole number of steps in `x` (within 1e-9 relative), if it is one.
fn steps_in(x: f64, dt: f64) -> Option<usize> {
    let n = (x / dt).round();
    ((x / dt - n).abs() <= 1e-9 * n.max(1.0) && n >= 0.0).then_some(n as usize)
}

/// Where node `k` lives in the ring buffers of the stored solution.
#[derive(Clone, Copy)]
struct Slots {
    mask: usize,
    n: usize,
}

impl Slots {
    fn at(self, k: usize) -> usize {
        (k & self.mask) * self.n
    }
}

/// Ring buffers of `ring` nodes ([`ring_len`]: a power of two, so that the slot is a mask):
/// the states, and the derivatives from the left (ending the interval before a node) and from
/// the right (starting the interval after it), which differ at a switch.
fn ring_buffers(ring: usize, n: usize) -> (Slots, Vec<f64>, Vec<f64>, Vec<f64>) {
    let buffer = || vec![0.0; ring * n];
    (Slots { mask: ring - 1, n }, buffer(), buffer(), buffer())
}

/// The nodes the ring buffers hold: the longest delay in steps (rounded up) plus two, rounded
/// up to a power of two (`None` if that overflows).
fn ring_len(phases: &[Phase], dt: f64) -> Option<usize> {
    let max_lag = phases
        .iter()
        .flat_map(|p| p.delayed.iter().chain(&p.neutral))
        .map(|(tau, _)| (tau / dt).ceil())
        .fold(0.0, f64::max);
    if max_lag >= usize::MAX as f64 / 2.0 {
        return None;
    }
    let max_lag = max_lag as usize;
    (max_lag + 2).checked_next_power_of_two()
}

/// The history `t -> (y(t), y'(t))` for `t <= 0`.
pub type History<'a> = &'a dyn Fn(f64) -> (Vec<f64>, Vec<f64>);

/// Checks the phases against `settings` (finite, ordered ends on the step grid, matching
/// sizes, delays the scheme can take) and the sizes they imply against [`MAX_STEPS`],
/// [`MAX_OUTPUT_ROWS`] and [`MAX_HISTORY_VALUES`], before anything is allocated: the step at
/// which each phase ends, and the ring buffers' length.
fn checked_steps(
    phases: &[Phase],
    settings: &SimSettings,
) -> Result<(Vec<usize>, usize), SimulateError> {
    settings.validate()?;
    let dt = settings.dt;
    let n = phases.first().map_or(0, |p| p.b.len());
    let mut ends = Vec::with_capacity(phases.len());
    let mut prev = 0usize;
    let mut prev_t = 0.0;
    for p in phases {
        p.validate()?;
        crate::check::finite("phase end", p.until)?;
        if p.until < prev_t {
            return Err(SimulateError::OutOfOrder {
                what: "phase end",
                t: p.until,
                before: prev_t,
                hint: "the end time must be after the switch-on",
            });
        }
        prev_t = p.until;
        let steps = p.until / dt;
        if steps > MAX_STEPS as f64 {
            return Err(SimulateError::TooLarge {
                what: "steps (t_end / dt)",
                value: steps.min(usize::MAX as f64) as usize,
                limit: MAX_STEPS,
                hint: "shorten t_end or enlarge dt",
            });
        }
        if p.a0.dim() != (n, n)
            || p.b.len() != n
            || p.delayed
                .iter()
                .chain(&p.neutral)
                .any(|(_, a)| a.dim() != (n, n))
        {
            return Err(SimulateError::Dimension { n });
        }
        let end = steps_in(p.until, dt)
            .filter(|&e| e >= prev)
            .ok_or(SimulateError::SwitchOffGrid { t: p.until, dt })?;
        for (tau, _) in &p.delayed {
            positive("tau", *tau)?;
            // RK4 interpolates a delay of at least one step that is not a whole number of
            // steps; the exponential scheme's affine step needs whole ones
            let whole = steps_in(*tau, dt);
            if whole.is_none() && (settings.method == Method::Exponential || *tau < dt) {
                return Err(SimulateError::StepDoesNotDivideDelay { tau: *tau, dt });
            }
        }
        for (tau, _) in &p.neutral {
            positive("neutral delay", *tau)?;
            if settings.method == Method::Exponential {
                return Err(SimulateError::NeutralNotExponential);
            }
            steps_in(*tau, dt).ok_or(SimulateError::StepDoesNotDivideDelay { tau: *tau, dt })?;
        }
        ends.push(end);
        prev = end;
    }
    let total = prev;
    if total / settings.stride > MAX_OUTPUT_ROWS {
        return Err(SimulateError::TooLarge {
            what: "output rows (steps / stride)",
            value: total / settings.stride,
            limit: MAX_OUTPUT_ROWS,
            hint: "enlarge the stride, or shorten t_end",
        });
    }
    // the history the longest delay needs, checked before it is allocated
    let ring = ring_len(phases, dt);
    let values = ring
        .and_then(|r| r.checked_mul(3 * n.max(1)))
        .unwrap_or(usize::MAX);
    if values > MAX_HISTORY_VALUES {
        return Err(SimulateError::TooLarge {
            what: "history values (3 n x the longest delay / dt, rounded up to a power of two)",
            value: values,
            limit: MAX_HISTORY_VALUES,
            hint: "enlarge dt or shorten the delay",
        });
    }
    Ok((ends, ring.expect("bounded by MAX_HISTORY_VALUES above")))
}

/// Simulates the phases in order from `y = 0` (and a zero history) at `t = 0`.
///
/// Accuracy: the scheme is of order 4 in `dt` away from switches; at `dt = 1e-4` s the paper's
/// experiments agree with the reference simulations to about 1e-10 m.
pub fn simulate(phases: &[Phase], settings: &SimSettings) -> Result<Trajectory, SimulateError> {
    let n = phases.first().map_or(0, |p| p.b.len());
    simulate_from(phases, &|_| (vec![0.0; n], vec![0.0; n]), settings)
}

/// Simulates the phases in order from the history `t -> (y(t), y'(t))`, `t <= 0` (which must
/// return vectors of the state's dimension; `y(0)` is the initial state).
///
/// ```
/// use analysis::simulate::{Phase, SimSettings, Signal, simulate_from};
/// use ndarray::array;
/// // y'(t) = -y(t - 1), y = 1 for t <= 0: y(t) = 1 - t on [0, 1]
/// let p = Phase { until: 1.0, a0: array![[0.0]], delayed: vec![(1.0, array![[-1.0]])], neutral: vec![], b: array![0.0], input: Signal::Zero };
/// let traj = simulate_from(&[p], &|_| (vec![1.0], vec![0.0]), &SimSettings::default()).unwrap();
/// assert!((traj.y.last().unwrap()[0] - 0.0).abs() < 1e-12);
/// ```
pub fn simulate_from(
    phases: &[Phase],
    history: History,
    settings: &SimSettings,
) -> Result<Trajectory, SimulateError> {
    let (ends, ring) = checked_steps(phases, settings)?;
    let (dt, n) = (settings.dt, phases.first().map_or(0, |p| p.b.len()));
    let total = ends.last().copied().unwrap_or(0);
    if settings.method == Method::Exponential {
        let stride = settings.stride;
        return match n {
            1 => exponential::exponential::<1>(phases, history, &ends, total, dt, stride),
            2 => exponential::exponential::<2>(phases, history, &ends, total, dt, stride),
            3 => exponential::exponential::<3>(phases, history, &ends, total, dt, stride),
            4 => exponential::exponential::<4>(phases, history, &ends, total, dt, stride),
            5 => exponential::exponential::<5>(phases, history, &ends, total, dt, stride),
            6 => exponential::exponential::<6>(phases, history, &ends, total, dt, stride),
            7 => exponential::exponential::<7>(phases, history, &ends, total, dt, stride),
            8 => exponential::exponential::<8>(phases, history, &ends, total, dt, stride),
            _ => Err(SimulateError::Dimension { n }),
        };
    }
    rk4(phases, history, &ends, ring, settings)
}

/// The classical Runge-Kutta scheme on the method of steps (the module's documentation), over
/// the phases ending at the steps `ends`, with ring buffers of `ring` nodes. One function: the
/// stage values, the delayed states and derivatives at the stage times and the buffers they
/// are read from live in one scope, and each step is the same short sequence of stages.
fn rk4(
    phases: &[Phase],
    history: History,
    ends: &[usize],
    ring: usize,
    settings: &SimSettings,
) -> Result<Trajectory, SimulateError> {
    let (dt, n) = (settings.dt, phases.first().map_or(0, |p| p.b.len()));
    let total = ends.last().copied().unwrap_or(0);
    let (slots, mut y, mut fl, mut fr) = ring_buffers(ring, n);
    let slot = |k: usize| slots.at(k);
    let y0 = history(0.0).0;
    if y0.len() != n {
        return Err(SimulateError::Dimension { n });
    }
    y[..n].copy_from_slice(&y0);
    let mut out = Trajectory {
        t: vec![0.0],
        y: vec![y0],
        dt,
    };
    let mut k = 0usize;
    let mut stage = vec![0.0; n];
    let width = |p: &Phase| p.delayed.len().max(p.neutral.len());
    let mut mid = vec![0.0; n * phases.iter().map(width).max().unwrap_or(0)];
    let mut mid_d = mid.clone();
    let mut at_node_d = mid.clone();
    let (mut k2, mut k3, mut k4, mut d) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut d_right = vec![0.0; n];
    for (phase, &end) in phases.iter().zip(ends) {
        // sparse rows (the models' matrices are mostly zeros), summed in registers
        let rows = |a: &Array2<f64>| -> Vec<Vec<(usize, f64)>> {
            (0..n)
                .map(|r| {
                    (0..n)
                        .filter(|&c| a[[r, c]] != 0.0)
                        .map(|c| (c, a[[r, c]]))
                        .collect()
                })
                .collect()
        };
        let a0 = rows(&phase.a0);
        let lags: Vec<Lag> = phase
            .delayed
            .iter()
            .map(|(tau, _)| Lag::of(*tau, dt))
            .collect();
        let ad: Vec<Vec<Vec<(usize, f64)>>> = phase.delayed.iter().map(|(_, a)| rows(a)).collect();
        let neutral_lags: Vec<usize> = phase
            .neutral
            .iter()
            .map(|(tau, _)| steps_in(*tau, dt).expect("checked"))
            .collect();
        let hn: Vec<Vec<Vec<(usize, f64)>>> = phase.neutral.iter().map(|(_, h)| rows(h)).collect();
        let bv = phase.b.to_vec();
        // d = A0 s + sum_j A_j yd[j] - sum_k H_k dd[k] + b f, with yd[j n .. (j + 1) n] the
        // state delayed by lag j and dd[k n ..] the derivative delayed by neutral lag k
        let rhs = |s: &[f64], yd: &[f64], dd: &[f64], f: f64, d: &mut [f64]| {
            for r in 0..n {
                let mut acc = bv[r] * f;
                for &(c, v) in &a0[r] {
                    acc += v * s[c];
                }
                for (j, aj) in ad.iter().enumerate() {
                    for &(c, v) in &aj[r] {
                        acc += v * yd[j * n + c];
                    }
                }
                for (j, hj) in hn.iter().enumerate() {
                    for &(c, v) in &hj[r] {
                        acc -= v * dd[j * n + c];
                    }
                }
                d[r] = acc;
            }
        };
        // the state at `steps` (a node count, possibly fractional) before the present: the
        // history before t = 0, a node, or the cubic Hermite interpolant of its interval
        let state_at = |y: &[f64], fl: &[f64], fr: &[f64], position: f64, out: &mut [f64]| {
            if position < 0.0 {
                out.copy_from_slice(&history(position * dt).0);
                return;
            }
            let i = position.floor();
            let phi = position - i;
            let i = i as usize;
            let (a, b) = (slot(i), slot(i + 1));
            if phi == 0.0 {
                out.copy_from_slice(&y[a..a + n]);
                return;
            }
            let (p2, p3) = (phi * phi, phi * phi * phi);
            let (h00, h10) = (2.0 * p3 - 3.0 * p2 + 1.0, p3 - 2.0 * p2 + phi);
            let (h01, h11) = (-2.0 * p3 + 3.0 * p2, p3 - p2);
            for c in 0..n {
                out[c] =
                    h00 * y[a + c] + h10 * dt * fr[a + c] + h01 * y[b + c] + h11 * dt * fl[b + c];
            }
        };
        // y(t_node - lag) for every lag, from the history before t = 0
        let node_values = |y: &[f64], fl: &[f64], fr: &[f64], node: usize, out: &mut [f64]| {
            for (j, lag) in lags.iter().enumerate() {
                let block = &mut out[j * n..(j + 1) * n];
                match *lag {
                    Lag::Whole(l) if node < l => {
                        block.copy_from_slice(&history((node as f64 - l as f64) * dt).0)
                    }
                    Lag::Whole(l) => block.copy_from_slice(&y[slot(node - l)..slot(node - l) + n]),
                    Lag::Fraction(x) => state_at(y, fl, fr, node as f64 - x, block),
                }
            }
        };
        // y'(t_node - lag) for every neutral lag: from the left or the right of a node (they
        // differ where a switch put a jump, and a neutral loop carries the jump on)
        let node_derivatives =
            |fl: &[f64], fr: &[f64], node: usize, right: bool, out: &mut [f64]| {
                for (j, &l) in neutral_lags.iter().enumerate() {
                    let block = &mut out[j * n..(j + 1) * n];
                    if node < l || (node == l && !right) {
                        block.copy_from_slice(&history((node as f64 - l as f64) * dt).1);
                    } else {
                        let from = if right { fr } else { fl };
                        block.copy_from_slice(&from[slot(node - l)..slot(node - l) + n]);
                    }
                }
            };
        let mut at_node = vec![0.0; n * lags.len()];
        // the derivative from the right at the phase's first node (a switch)
        {
            let s0 = y[slot(k)..slot(k) + n].to_vec();
            node_values(&y, &fl, &fr, k, &mut at_node);
            node_derivatives(&fl, &fr, k, true, &mut at_node_d);
            rhs(
                &s0,
                &at_node,
                &at_node_d,
                phase.input.at(k as f64 * dt),
                &mut d,
            );
            fr[slot(k)..slot(k) + n].copy_from_slice(&d);
            if k == 0 {
                fl[..n].copy_from_slice(&d);
            }
        }
        while k < end {
            if k % 65_536 == 0 && crate::interrupt::requested() {
                return Err(SimulateError::Interrupted);
            }
            let t = k as f64 * dt;
            let (lo, hi) = (slot(k), slot(k + 1));
            // the delayed states at t + dt/2: midpoints of [node - lag, node - lag + 1] by
            // cubic Hermite interpolation (from the history itself before t = 0)
            for (j, lag) in lags.iter().enumerate() {
                match *lag {
                    Lag::Whole(l) if k < l => {
                        let past = history(t + 0.5 * dt - l as f64 * dt).0;
                        mid[j * n..(j + 1) * n].copy_from_slice(&past);
                    }
                    Lag::Whole(l) => {
                        for c in 0..n {
                            let (i0, i1) = (slot(k - l), slot(k + 1 - l));
                            mid[j * n + c] = 0.5 * (y[i0 + c] + y[i1 + c])
                                + dt * (fr[i0 + c] - fl[i1 + c]) / 8.0;
                        }
                    }
                    Lag::Fraction(x) => state_at(
                        &y,
                        &fl,
                        &fr,
                        k as f64 + 0.5 - x,
                        &mut mid[j * n..(j + 1) * n],
                    ),
                }
            }
            // the delayed derivatives at t + dt/2: the Hermite interpolant's slope there
            for (j, &l) in neutral_lags.iter().enumerate() {
                if k < l {
                    let past = history(t + 0.5 * dt - l as f64 * dt).1;
                    mid_d[j * n..(j + 1) * n].copy_from_slice(&past);
                } else {
                    let (i0, i1) = (slot(k - l), slot(k + 1 - l));
                    for c in 0..n {
                        mid_d[j * n + c] =
                            1.5 * (y[i1 + c] - y[i0 + c]) / dt - 0.25 * (fr[i0 + c] + fl[i1 + c]);
                    }
                }
            }
            node_values(&y, &fl, &fr, k + 1, &mut at_node);
            node_derivatives(&fl, &fr, k + 1, false, &mut at_node_d);
            let (f_mid, f_end) = (phase.input.at(t + 0.5 * dt), phase.input.at(t + dt));
            for c in 0..n {
                stage[c] = y[lo + c] + 0.5 * dt * fr[lo + c];
            }
            rhs(&stage, &mid, &mid_d, f_mid, &mut k2);
            for c in 0..n {
                stage[c] = y[lo + c] + 0.5 * dt * k2[c];
            }
            rhs(&stage, &mid, &mid_d, f_mid, &mut k3);
            for c in 0..n {
                stage[c] = y[lo + c] + dt * k3[c];
            }
            rhs(&stage, &at_node, &at_node_d, f_end, &mut k4);
            for c in 0..n {
                stage[c] = y[lo + c] + dt / 6.0 * (fr[lo + c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
            }
            // the derivative at the new node from the left, and from the right (until a
            // switch overrides it): they differ only where a neutral term sees a jump
            rhs(&stage, &at_node, &at_node_d, f_end, &mut d);
            if neutral_lags.is_empty() {
                d_right.copy_from_slice(&d);
            } else {
                node_derivatives(&fl, &fr, k + 1, true, &mut at_node_d);
                rhs(&stage, &at_node, &at_node_d, f_end, &mut d_right);
            }
            y[hi..hi + n].copy_from_slice(&stage);
            fl[hi..hi + n].copy_from_slice(&d);
            fr[hi..hi + n].copy_from_slice(&d_right);
            k += 1;
            if k % settings.stride == 0 || k == total {
                // a stored sample that overflowed ends the run (every later one would too)
                finite_sample(k as f64 * dt, &stage)?;
                out.t.push(k as f64 * dt);
                out.y.push(stage.clone());
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {

    #[test]
    fn chirp_derivative_is_the_slope_and_the_sweep_is_tapered() {
        let c = Signal::Chirp {
            amplitude: 0.772,
            f0_hz: 0.1,
            f1_hz: 6.0,
            duration: 90.0,
            ramp: 2.0,
        };
        for t in [0.3, 1.7, 2.5, 45.0, 88.9, 89.99] {
            let h = 1e-6;
            let fd = (c.at(t + h) - c.at(t - h)) / (2.0 * h);
            assert!((fd - c.derivative_at(t)).abs() < 1e-6, "t = {t}");
        }
        // it starts and ends at rest, with zero slope, and is zero after the sweep
        for t in [0.0, 90.0, 95.0] {
            assert!(
                c.at(t).abs() < 1e-15 && c.derivative_at(t).abs() < 1e-12,
                "t = {t}"
            );
        }
    }
    use super::*;
    use ndarray::array;

    /// `y' = -y(t - 1)`, `y = 1` for `t <= 0`: `y = 1 - t` on `[0, 1]`,
    /// `y = t^2/2 - 2 t + 3/2` on `[1, 2]` (method of steps by hand).
    #[test]
    fn both_schemes_are_exact_on_a_polynomial_solution_with_a_given_history() {
        let p = Phase {
            until: 2.0,
            a0: array![[0.0]],
            delayed: vec![(1.0, array![[-1.0]])],
            neutral: vec![],
            b: array![0.0],
            input: Signal::Zero,
        };
        for method in [Method::Rk4, Method::Exponential] {
            let settings = SimSettings {
                dt: 0.01,
                stride: 50,
                method,
            };
            let traj = simulate_from(
                std::slice::from_ref(&p),
                &|_| (vec![1.0], vec![0.0]),
                &settings,
            )
            .unwrap();
            for (t, y) in traj.t.iter().zip(&traj.y) {
                let want = if *t <= 1.0 {
                    1.0 - t
                } else {
                    t * t / 2.0 - 2.0 * t + 1.5
                };
                assert!(
                    (y[0] - want).abs() < 1e-12,
                    "{method:?} at {t}: {} vs {want}",
                    y[0]
                );
            }
        }
    }

    #[test]
    fn steps_must_divide_delays_and_switches() {
        let p = Phase {
            until: 1.0,
            a0: array![[0.0]],
            delayed: vec![(0.25, array![[-1.0]])],
            neutral: vec![],
            b: array![0.0],
            input: Signal::Zero,
        };
        let bad = SimSettings {
            dt: 0.3,
            ..SimSettings::default()
        };
        assert!(matches!(
            simulate(&[p], &bad),
            Err(SimulateError::SwitchOffGrid { .. })
        ));
    }
}
